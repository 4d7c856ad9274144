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
from .conservation import ENERGY_RISE_LIMIT, VOLUME_LIMIT, case_name, within_limits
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
    lines += missing_lines(cases, lambda c: c.label(), "none: every case of the grid has a result")
    md = folder / "summary.md"
    md.write_text("\n".join(lines) + "\n")
    return [csv, md]


def missing_lines(cases: list[StoredCase], describe, none: str) -> list[str]:
    """The section naming every case without a result: its id, ``describe(case)``, its status
    and the reason its record gives; ``none`` when there is no such case."""
    lines = [f"- `{c.case.case_id}` {describe(c)}: {c.status}"
             + (f" ({c.record.get('reason', '')[:160]})" if c.record.get("reason") else "")
             for c in cases if c.result is None]
    return ["", "## Cases without a result", ""] + (lines or [none])


def conservation_lines(cases: list[StoredCase], heading: str = "## Conservation") -> list[str]:
    """The conservation section: each finished case's energy rise and loss and volume
    change (``conservation``), and whether it holds the limits."""
    lines = ["", heading, "",
             f"Energy in % of the wave's energy (rise: the largest excess over the start, limit "
             f"{100 * ENERGY_RISE_LIMIT:g}%; lost: start less end), volume change start to end (limit "
             f"{100 * VOLUME_LIMIT:g}%); a study's `conservation.png` draws its cases' energy over time.", "",
             _md_row(["case", "study", "scene", "ran to", "energy rise", "energy lost", "volume change",
                      "within the limits"]),
             _md_row(["---"] * 8)]
    for c in cases:
        if c.result is None:
            continue
        lines.append(_md_row([c.case.case_id, c.case.study, case_name(c), f"t = {c.result.t.values[-1] / c.tau:.1f} τ",
                              f"{100 * c.metric('energy_rise'):.2f}%",
                              f"{100 * c.metric('energy_loss'):.1f}%", f"{100 * c.metric('volume_change'):+.2f}%",
                              "yes" if within_limits(c) else "no"]))
    return lines


def write_conservation_table(cases: list[StoredCase], folder: Path, name: str) -> list[Path]:
    """conservation.md over a suite's parts: each case's energy and volume against the limits."""
    path = folder / "conservation.md"
    folder.mkdir(parents=True, exist_ok=True)
    lines = conservation_lines(cases, f"# Conservation of suite `{name}`")[1:]
    lines += missing_lines(cases, lambda c: f"({c.case.study}, {c.label() or '-'})", "none")
    path.write_text("\n".join(lines) + "\n")
    return [path]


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
