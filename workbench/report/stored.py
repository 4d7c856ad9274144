"""What a report draws from: each case of a study with its status, record and stored
datasets (result.nc, snapshots.nc). Reads files only; no solver call."""
from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import xarray as xr

from .. import store
from ..runner import SNAPSHOT_FILE, statuses
from ..study import Case, Study


@dataclass
class StoredCase:
    case: Case
    status: str
    record: dict
    result: xr.Dataset | None
    folder: Path

    @property
    def complete(self) -> bool:
        """A result with its metrics (a record too short for the analysis has none)."""
        return self.result is not None and not self.record.get("metrics_error")

    @property
    def depth(self) -> float:
        return float(self.case.values["depth"])

    @property
    def tau(self) -> float:
        """sqrt(d/g), the paper's time scale."""
        return float(np.sqrt(self.depth / self.gravity))

    @property
    def gravity(self) -> float:
        return float(self.case.values.get("gravity", 9.81))

    @property
    def rho_g_d2(self) -> float:
        """rho g d^2, the paper's force scale (N/m)."""
        return float(self.case.values.get("rho0", 1000.0)) * self.gravity * self.depth**2

    @cached_property
    def settings(self) -> dict:
        return json.loads(self.result.attrs["settings"]) if self.result is not None else {}

    def metric(self, name: str) -> float:
        if self.result is None or name not in self.result:
            return float("nan")
        return float(self.result[name])

    def snapshots(self) -> xr.Dataset | None:
        path = self.folder / SNAPSHOT_FILE
        return store.open_result(path) if path.is_file() else None

    def label(self) -> str:
        names = {"epsilon": "ε", "immersion": "d_immer/d"}
        return ", ".join(f"{names.get(k, k)} = {v:g}" if isinstance(v, float) else f"{k} = {v}"
                         for k, v in self.case.grid_point.items())


def stored_cases(root: Path, study: Study) -> list[StoredCase]:
    status = statuses(root, study)
    out = []
    for case in study.cases:
        folder = store.case_dir(root, study.name, case.case_id)
        result = store.open_result(folder / "result.nc") if (folder / "result.nc").is_file() else None
        out.append(StoredCase(case=case, status=status[case.case_id], record=store.read_json(folder / "record.json")
                              or {}, result=result, folder=folder))
    return out


def gaps(cases: list[StoredCase]) -> list[str]:
    """'<grid point> (<status>)' for every case without a result or without metrics."""
    return [f"{c.label()} ({c.status if c.result is None else 'no metrics: ' + c.record['metrics_error'][:60]})"
            for c in cases if not c.complete]
