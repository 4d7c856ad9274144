"""The table of a study's cases (pandas): grid values, status, key metrics in the paper's
normalisation, cost, and the reason of a failure. ``workbench status``, the table printed
when a study ends and the report's summary all read it."""
from __future__ import annotations

import numpy as np
import pandas as pd

from . import store
from .analysis import VERSION as ANALYSIS_VERSION
from .runner import statuses
from .study import Study

# key metrics by scene kind: (column, metric, scale) with scale "d" (divide by depth),
# "F" (by rho g d^2) or "1"
KEY_METRICS = {
    "curtain": [("Kt", "Kt", "1"), ("Kr", "Kr", "1"), ("Kd", "Kd", "1"), ("F_max/(rho g d^2)", "force_max", "F"),
                ("F_osc/(rho g d^2)", "force_oscillation", "F")],
    "wall": [("runup/d", "runup_max", "d"), ("F_max/(rho g d^2)", "force_max", "F"), ("peaks", "force_peaks", "1"),
             ("F_osc/(rho g d^2)", "force_oscillation", "F")],
    "flume": [("celerity m/s", "celerity", "1"), ("crest ratio", "amplitude_ratio", "1")],
}


def scaled(value: float, scale: str, depth: float, rho_g: float) -> float:
    return value / depth if scale == "d" else value / (rho_g * depth**2) if scale == "F" else value


def case_table(root, study: Study, every_metric: bool = False) -> pd.DataFrame:
    """One row per case. ``every_metric`` adds every stored metric (SI) after the key ones."""
    rows = []
    status = statuses(root, study)
    for case in study.cases:
        folder = store.case_dir(root, study.name, case.case_id)
        rec = store.read_json(folder / "record.json") or {}
        metrics = rec.get("metrics") or {}
        depth = case.values["depth"]
        rho_g = case.values.get("rho0", 1000.0) * case.values.get("gravity", 9.81)
        row = {"case_id": case.case_id, **case.grid_point, "status": status[case.case_id]}
        for column, name, scale in KEY_METRICS[study.kind]:
            row[column] = scaled(metrics[name], scale, depth, rho_g) if name in metrics else np.nan
        if every_metric:
            row.update(metrics)
        row["l0"] = rec.get("l0", case.scene().spacing)
        row["particles"] = rec.get("n_particles", np.nan)
        row["steps"] = rec.get("n_steps", np.nan)
        row["wall_s"] = rec.get("wall_seconds", np.nan)
        row["note"] = (rec.get("reason", "") if status[case.case_id] in ("failed", "interrupted")
                       else (rec.get("metrics_error") or ""))
        if rec.get("reused_from"):
            row["note"] = f"reused from {rec['reused_from']}"
        stale = (f"metrics of analysis version {rec.get('analysis_version', 1)} (now {ANALYSIS_VERSION}): "
                 f"workbench reanalyse {study.name}"
                 if status[case.case_id] == "done" and rec.get("analysis_version", 1) < ANALYSIS_VERSION else "")
        row["note"] = "; ".join(n for n in (case.lattice_note(), case.far_wall_note(), stale, row["note"]) if n)
        rows.append(row)
    return pd.DataFrame(rows)


def format_table(frame: pd.DataFrame) -> str:
    """Plain text: floats to 3 decimals (4 significant digits below 0.01: a PPE tolerance,
    an l0 of a few mm), wall time to 0.1 s, notes cut to 70 characters."""
    shown = frame.copy()
    shown["note"] = shown["note"].astype(str).str.slice(0, 70)
    formats = {c: (lambda v: "-" if pd.isna(v) else f"{v:.1f}") for c in ("wall_s",)}
    for c in ("particles", "steps"):
        formats[c] = lambda v: "-" if pd.isna(v) else f"{int(v)}"
    return shown.to_string(index=False, na_rep="-", float_format=_decimal, formatters=formats)


def _decimal(v: float) -> str:
    return f"{v:.3f}" if v == 0.0 or abs(v) >= 0.01 else f"{v:.4g}"
