"""``summary.csv`` and ``summary.md`` of a report: every metric of every case, with the
reference value and the relative difference where one exists, l0, particles, steps and
wall time; the cases without results listed with their status."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .. import store
from ..convergence import stored_rows
from ..references import PAPER_EPSILON, PAPER_KT, exact_froude, runup_su_mirie, wiegel_kt
from ..tables import case_table
from .conservation import conservation_lines
from .stored import StoredCase


def references(c: StoredCase) -> list[tuple[str, float, float, str]]:
    """(metric, computed, reference, source) for one finished case, in d, tau, rho g d^2."""
    v = c.case.values
    eps = v["epsilon"]
    c0 = np.sqrt(c.gravity * c.depth)
    out = [("celerity / sqrt(g d)", c.metric("celerity") / c0, exact_froude(eps), "exact solitary wave")]
    if c.case.kind == "wall":
        out.append(("run-up / d", c.metric("runup_max") / c.depth, float(runup_su_mirie(eps)),
                    "Su & Mirie (1980)"))
    if c.case.kind == "curtain":
        imm = v["immersion"]
        paper = PAPER_KT.get(imm) if abs(eps - PAPER_EPSILON) < 1e-9 else None
        if paper is not None:
            out.append(("Kt", c.metric("Kt"), paper, "Shao (paper)"))
        out.append(("Kt (long-wave estimate)", c.metric("Kt"), float(wiegel_kt(imm)), "Wiegel (1960)"))
        out.append(("transmitted celerity (m/s)", c.metric("celerity_transmitted"),
                    c.metric("celerity_long_wave_transmitted"), "sqrt(g (d + H_t)), paper Fig 5"))
    return out


def write_summary(root, study, cases: list[StoredCase], folder: Path) -> list[Path]:
    csv = folder / "summary.csv"
    folder.mkdir(parents=True, exist_ok=True)
    case_table(root, study, every_metric=True).to_csv(csv, index=False)
    frame = case_table(root, study)
    lines = [f"# Report of study `{study.name}` ({study.fidelity} fidelity)", "",
             study.description, "", "Every metric in SI units is in `summary.csv`; below, the key metrics "
             "(lengths in d, forces in ρ g d²) and their references.", "", "## Cases", ""]
    key_cols = [k for k in frame.columns if k != "note"]
    lines += [_md_row(key_cols), _md_row(["---"] * len(key_cols))]
    for _, row in frame.iterrows():
        lines.append(_md_row([_fmt(row[k]) for k in key_cols]))
    lines += ["", "## Against the references", "", _md_row(["case", "metric", "computed", "reference", "difference",
                                                             "source"]), _md_row(["---"] * 6)]
    for c in cases:
        if not c.complete:
            continue
        for name, got, ref, source in references(c):
            diff = (got - ref) / ref if np.isfinite(got) and ref else np.nan
            lines.append(_md_row([f"{c.case.case_id} ({c.label()})", name, _fmt(got), _fmt(ref),
                                  "-" if not np.isfinite(diff) else f"{100 * diff:+.1f}%", source]))
    lines += conservation_lines(cases)
    lines += _convergence_lines(root, study)
    missing = [c for c in cases if c.result is None]
    lines += ["", "## Cases without a result", ""]
    lines += [f"- `{c.case.case_id}` {c.label()}: {c.status}"
              + (f" ({c.record.get('reason', '')[:160]})" if c.record.get("reason") else "") for c in missing]
    if not missing:
        lines.append("none: every case of the grid has a result")
    md = folder / "summary.md"
    md.write_text("\n".join(lines) + "\n")
    return [csv, md]


def _convergence_lines(root, study) -> list[str]:
    """The section of ``workbench converge``'s estimates, where it has been run."""
    ds = store.open_result(root / study.name / store.CONVERGENCE_FILE)
    if ds is None:
        return []
    lines = ["", f"## Convergence (`workbench converge`, tolerance {float(ds.attrs['tolerance']):g})", "",
             _md_row(["case", "metric", "finest value", "at d/l0", "estimate", "error bar", "observed order",
                      "verdict"]), _md_row(["---"] * 8)]
    for r in stored_rows(ds, study):
        lines.append(_md_row([r["case"].case_id, r["metric"], _fmt(r["finest"]), f"{r['finest_layers']:.0f}",
                              _fmt(r["estimate"]), _fmt(r["error_bar"]),
                              "none" if not np.isfinite(r["order"]) else f"{r['order']:.2f}",
                              "converged" if r["converged"] else "not converged"]))
    return lines


def _md_row(cells) -> str:
    return "| " + " | ".join(str(c) for c in cells) + " |"


def _fmt(v) -> str:
    if isinstance(v, (float, np.floating)):
        return "-" if not np.isfinite(v) else f"{v:.4g}"
    if v is None or (isinstance(v, float) and pd.isna(v)):
        return "-"
    return str(v)
