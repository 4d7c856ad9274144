"""The report of a study, drawn from stored results only (no solver call): the paper's
figures in its normalisation (eta/d, F/(rho g d^2), t/tau, x/d) beside the references,
an animation, and summary.md / summary.csv. A half-finished or partly failed study draws
what exists and names what is missing.

    every study       conservation (the fluid's energy over time against its start, the
                      limits a run must hold)
    wall studies      fig2_wall_runup, fig3_wall_force
    curtain studies   fig4_curtain_snapshots, fig5_transmitted_profiles, fig6_coefficients,
                      fig7_curtain_force (eps = 0.3), fig8_curtain_force (eps = 0.6)
    a suite           trade (error against cost over its parts' ladders and knobs),
                      trade.md, trade.csv, convergence.csv; conservation.md (every part's
                      cases against the limits)
"""
from __future__ import annotations

import os
from pathlib import Path

import joblib

from .. import store
from .animation import animate_case
from .conservation import fig_conservation
from .curtain import (epsilons, fig4_curtain_snapshots, fig5_transmitted_profiles, fig6_coefficients,
                      fig_curtain_force)
from .stored import stored_cases
from .style import save
from .summary import write_conservation_table, write_summary
from .trade import write_trade_report
from .wall import fig2_wall_runup, fig3_wall_force

__all__ = ["write_report", "write_suite_report", "fig_conservation", "fig2_wall_runup", "fig3_wall_force",
           "fig4_curtain_snapshots", "fig5_transmitted_profiles", "fig6_coefficients", "fig_curtain_force"]


def drawings(study, cases) -> dict:
    """file stem -> a function drawing that Figure, for the study's scene kind, and the
    conservation of its cases."""
    out = {"conservation": lambda: fig_conservation(cases)}
    if study.kind == "wall":
        return dict(out, fig2_wall_runup=lambda: fig2_wall_runup(cases), fig3_wall_force=lambda: fig3_wall_force(cases))
    if study.kind != "curtain":
        return out
    out |= {"fig4_curtain_snapshots": lambda: fig4_curtain_snapshots(cases, study.report.get("snapshots")),
            "fig5_transmitted_profiles": lambda: fig5_transmitted_profiles(cases),
            "fig6_coefficients": lambda: fig6_coefficients(cases)}
    eps = epsilons(cases)
    for number, e in zip((7, 8), (0.3, 0.6)):
        if any(abs(e - x) < 1e-9 for x in eps):
            out[f"fig{number}_curtain_force"] = lambda e=e, number=number: fig_curtain_force(cases, e, number)
    return out


def provenance(name: str, cases) -> dict:
    """What a saved figure carries: the study, the drawing commit, the results' commits
    and the case ids."""
    commits = sorted({(c.record.get("provenance") or {}).get("git", {}).get("commit", "unknown")[:10]
                      for c in cases if c.result is not None}) or ["none"]
    git = store.git_state()
    return {"study": name, "commit": f"{git['commit'][:10]}{' (dirty)' if git['dirty'] else ''}",
            "result_commits": commits, "cases": [c.case.case_id for c in cases if c.result is not None]}


def write_suite_report(root: Path, name: str, studies, folder: Path) -> list[Path]:
    """The trade figure and tables of a suite's parts together (``report.trade``), and the
    conservation of every part's cases."""
    cases = [c for study in studies for c in stored_cases(root, study)]
    return write_trade_report(cases, folder, provenance(name, cases)) + write_conservation_table(cases, folder, name)


ANIMATION = "animation"  # the item of a report that draws the GIF
ANIMATION_WEIGHT = 3  # the quick start's animation drew in 2.7 s, each of its figures in 0.4-1.6 s


def write_report(root: Path, study, folder: Path, jobs: int | None = None) -> list[Path]:
    """Draw every figure of the study into ``folder`` (PDF and PNG), its animation (GIF)
    and its summary; returns the files written. The animation and the figures are shared
    out between ``jobs`` processes (joblib; default every core), each reading the stored
    results once: on two cores the quick start's report took 13 s one after another."""
    root, folder = Path(root).resolve(), Path(folder).resolve()  # a worker may sit in another directory
    cases = stored_cases(root, study)
    meta = provenance(study.name, cases)
    items = ([ANIMATION] if _animated(study, cases) else []) + list(drawings(study, cases))
    n_jobs = max(1, min(jobs or os.cpu_count() or 1, len(items)))
    groups, load = [[] for _ in range(n_jobs)], [0] * n_jobs
    for item in items:  # the animation first, then each figure to the least loaded process
        k = load.index(min(load))
        groups[k].append(item)
        load[k] += ANIMATION_WEIGHT if item == ANIMATION else 1
    tasks = [joblib.delayed(_draw)(root, study, folder, group, meta) for group in groups]
    written = [path for paths in joblib.Parallel(n_jobs=n_jobs)(tasks) for path in paths]
    return written + write_summary(root, study, cases, folder)


def _animated(study, cases):
    """The stored case the study animates, or None."""
    return next((c for c in cases if c.case.case_id == study.report.get("animate")), None)


def _draw(root: Path, study, folder: Path, items: list[str], meta: dict) -> list[Path]:
    """Draw and save these figures (file stems) of the study, and its animation among
    them, from its stored results."""
    cases = stored_cases(root, study)
    figs, written = drawings(study, cases), []
    for item in items:
        if item == ANIMATION:
            case = _animated(study, cases)
            name = "animation_" + "_".join(f"{k}{x:g}" if isinstance(x, float) else f"{k}{x}"
                                           for k, x in case.case.grid_point.items())
            gif = animate_case(case, folder / f"{name}.gif")
            written += [gif] if gif else []
        else:
            written += save(figs[item](), folder, item, dict(meta, title=f"{item} of study {study.name}"))
    return written
