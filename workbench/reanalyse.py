"""Recompute the metrics of a study's stored cases from their recorded series, with this
version's analysis, without running the solver: after a fix to ``analysis`` the stored
runs give the new numbers at once.

The budget metrics (energy rise and loss, volume change) need series the result does not
store (the volume's), so they are kept as computed at run time. Every case whose metrics
change gets its result.nc and record.json rewritten (atomically), its history and record
saying when and by which commit the metrics were recomputed; then summary.nc is rebuilt
(left as it is when no case changed). Every case's record gets this analysis's version
(``analysis.VERSION``), changed or not.
"""
from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np

from . import store
from .analysis import VERSION
from .runner import structure_metrics, write_summary
from .study import Study

BUDGET_METRICS = ("energy_rise", "energy_loss", "volume_change")


def _same(a: float | None, b: float | None) -> bool:
    if a is None or b is None:
        return a is b
    return bool(np.isclose(a, b, rtol=1e-12, atol=0.0) or (np.isnan(a) and np.isnan(b)))


def reanalyse(root: Path, study: Study) -> list[dict]:
    """Recompute every done case's metrics; returns, for each case whose metrics changed,
    ``{"case_id", "grid_point", "changed": {metric: (old, new)}, "metrics_error"}`` (a
    metric the record can no longer give is new = None)."""
    changes = []
    with store.StudyLock(root, study.name):
        for case in study.cases:
            if store.case_status(root, study.name, case.case_id) != "done":
                continue
            folder = store.case_dir(root, study.name, case.case_id)
            ds = store.open_result(folder / "result.nc")
            record = store.read_json(folder / "record.json")
            series = SimpleNamespace(time=ds.t.values, gauge_x=ds.x_gauge.values, eta=ds.eta.values,
                                     force=ds.force.values, runup=ds.runup.values)
            found, error = structure_metrics(case, case.scene(), series)
            old = {k: float(ds[k]) for k in store.METRIC_ATTRS if k in ds and k not in BUDGET_METRICS}
            changed = {k: (old.get(k), found.get(k)) for k in sorted(set(old) | set(found))
                       if not _same(old.get(k), found.get(k))}
            if not changed and error == record.get("metrics_error"):
                if record.get("analysis_version", 1) < VERSION:
                    store.write_json(folder / "record.json", dict(record, analysis_version=VERSION))
                continue
            stamp, git = store.now(), store.provenance()["git"]
            ds = ds.drop_vars(list(old))
            store.set_metrics(ds, found)
            ds.attrs["history"] += (f"\n{stamp}: metrics recomputed from the stored series by workbench reanalyse "
                                    f"(git {git['commit']}{' dirty' if git['dirty'] else ''})")
            record["metrics"] = {k: v for k, v in record["metrics"].items() if k in BUDGET_METRICS} | found
            record["metrics_error"] = error
            record["metrics_recomputed"] = {"time": stamp, "git": git}
            record["analysis_version"] = VERSION
            store.write_result(folder / "result.nc", ds)
            store.write_json(folder / "record.json", record)
            changes.append({"case_id": case.case_id, "grid_point": case.grid_point, "changed": changed,
                            "metrics_error": error})
    if changes:
        write_summary(root, study)
    return changes
