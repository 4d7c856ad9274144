"""Is this metric converged? ``converge`` reruns a study's cases at finer spacings until
each chosen metric's error bar is within a tolerance, or the finest spacing allowed is
reached, and stores the Richardson estimate and its error bar beside the metric.

The ladder starts at the study's own spacing d/N0: the study is run (its missing cases)
and its results are reused by the ladder, not rerun.
Each next rung is the smallest whole N >= ``RATIO`` times the last that keeps every curtain
tip of the study on the particle lattice (N (1 - d_immer/d) whole: a rung that moved the
tip would model another curtain, see ``Case.lattice_note``). The rungs run as the study
``<name>-convergence``, each only for the grid points not yet converged. After each rung
``convergence.richardson`` fits each metric over the point's ladder; a point is converged
when every chosen metric's error bar (Roache's GCI) is within the tolerance, in the
paper's normalisation (Kt, Kr as they are; forces in rho g d^2; run-up in d; celerity in
sqrt(g d)).

Stored in the workspace: ``<study>/convergence.nc`` (on the study's grid: per metric the
finest value, the estimate, its error bar, the observed order and the finest d/l0), whose
variables summary.nc then carries too.
"""
from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import numpy as np
import xarray as xr

from . import store
from .report.stored import stored_cases
from .runner import run_study, write_summary
from .study import Study, StudyError, _toml, parse_doc
from .trade import METRICS, ladder_convergence

RATIO = 1.3          # the least refinement from one rung to the next


def metric_by_name(kind: str, name: str):
    """The ``trade.Metric`` called ``name`` for a scene kind; the error names the valid ones."""
    known = {m.name: m for m in METRICS[kind]}
    if name not in known:
        raise StudyError(f"--metric {name}: not a metric of a {kind} study; choose from {', '.join(known)}")
    return known[name]


def next_layers(layers: int, immersions) -> int:
    """The smallest N >= RATIO * ``layers`` with N (1 - d_immer/d) whole for every immersion."""
    n = math.ceil(RATIO * layers - 1e-9)
    while not all(abs(n * (1.0 - i) - round(n * (1.0 - i))) < 1e-6 for i in immersions):
        n += 1
    return n


def ladder_study(study: Study, layers: list[int]) -> Study:
    """The study ``<name>-convergence``: the study's grid crossed with l0 = d/N, N in ``layers``."""
    doc = _toml(study.text, study.path)
    if study.part is not None:
        doc = doc["part"][study.part]
    doc = copy.deepcopy(doc)
    grid = doc.setdefault("grid", {})
    if "l0" in grid or "depth" in grid or "fidelity" in grid:
        key = next(k for k in ("l0", "depth", "fidelity") if k in grid)
        raise StudyError(f"{study.name}: [grid] {key} varies: a convergence ladder needs one spacing and one "
                         f"depth per study (run converge on a study without {key} in its grid)")
    depth = study.cases[0].values["depth"]
    doc.setdefault("scene", {}).pop("l0", None)
    doc.pop("report", None)
    grid["l0"] = [depth / n for n in layers]
    doc.setdefault("study", {})["name"] = f"{study.name}-convergence"
    text = f"# the convergence ladder of study {study.name} (workbench converge)\n" + _toml_text(doc)
    return parse_doc(doc, text, study.path, where=" (convergence ladder)")


def _toml_text(doc: dict) -> str:
    """A study document (tables of plain values and lists) as TOML, kept with the ladder's
    results so that status and report rebuild it from the workspace."""
    lines = []
    for section, table in doc.items():
        lines.append(f"[{section}]")
        lines += [f"{k} = {json.dumps(v)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"


def _point_key(case, dims) -> tuple:
    return tuple(case.grid_point[k] for k in dims)


def assess(cases, dims, metrics) -> dict:
    """{grid point: {metric name: Convergence, or None without a finite value}} over the
    finished rungs of each point."""
    by_point: dict = {}
    for c in cases:
        if c.complete:
            by_point.setdefault(_point_key(c.case, dims), []).append(c)
    return {point: {m.name: ladder_convergence(done, m) for m in metrics} for point, done in by_point.items()}


def converge(root: Path, study: Study, names: list[str], tolerance: float, finest: int,
             jobs: int | None = None, out=None) -> xr.Dataset:
    """Refine until converged (module doc); returns the stored convergence dataset."""
    if not tolerance > 0.0:
        raise StudyError(f"--tolerance {tolerance!r}: must be > 0 (in the metric's normalised units)")
    metrics = [metric_by_name(study.kind, n) for n in names]
    scene = study.cases[0].scene()
    layers = [round(scene.depth / scene.spacing)]
    if finest < layers[0]:
        raise StudyError(f"--finest {finest}: must be >= the study's own d/l0 = {layers[0]}")
    immersions = sorted({c.values["immersion"] for c in study.cases if c.kind == "curtain"})
    dims = list(study.grid)
    run_study(study, root, jobs=jobs, out=out)  # the first rung is the study itself

    def unsettled(points, state) -> set:
        return {p for p in points if p not in state or any(c is None or not c.error_bar <= tolerance
                                                          for c in state[p].values())}

    while True:
        ladder = ladder_study(study, layers)
        state = assess(stored_cases(root, ladder), dims, metrics)
        pending = unsettled({_point_key(c, dims) for c in study.cases}, state)
        todo = [c for c in ladder.cases if _point_key(c, dims) in pending]
        if todo:
            ladder.cases = todo
            run_study(ladder, root, jobs=jobs, out=out)
            state = assess(stored_cases(root, ladder), dims, metrics)
            pending = unsettled(pending, state)
        if not pending or next_layers(layers[-1], immersions) > finest:
            break
        layers.append(next_layers(layers[-1], immersions))
    return _store(root, study, state, metrics, tolerance)


def _store(root: Path, study: Study, state: dict, metrics, tolerance: float) -> xr.Dataset:
    dims = list(study.grid)
    shape = tuple(len(v) for v in study.grid.values())
    data: dict = {}
    for m in metrics:
        for suffix, long_name in (("finest", "at the finest spacing run"), ("estimate", "Richardson estimate"),
                                  ("error_bar", "error bar of the estimate (Roache's GCI)"),
                                  ("order", "observed order of convergence (NaN: none observed)"),
                                  ("finest_layers", "d/l0 of the finest spacing run")):
            data[f"{m.name}_{suffix}"] = (np.full(shape, np.nan), {"long_name": f"{m.label}: {long_name}",
                                                                   "units": "1"})
    for point, convs in state.items():
        index = tuple(study.grid[k].index(v) for k, v in zip(dims, point))
        for m in metrics:
            conv = convs[m.name]
            if conv is None:
                continue
            for suffix, value in (("finest", conv.values[0]), ("estimate", conv.estimate),
                                  ("error_bar", conv.error_bar), ("order", conv.order),
                                  ("finest_layers", 1.0 / conv.spacings[0])):
                data[f"{m.name}_{suffix}"][0][index] = value
    ds = xr.Dataset({k: (dims, v, a) for k, (v, a) in data.items()},
                    coords={k: (k, np.asarray(v)) for k, v in study.grid.items()})
    ds.attrs = {"Conventions": "CF-1.10", "title": f"convergence of study {study.name}", "tolerance": tolerance,
                "metrics": ", ".join(m.name for m in metrics), "history": f"{store.now()}: workbench converge"}
    store.write_result(root / study.name / store.CONVERGENCE_FILE, ds)
    write_summary(root, study)  # summary.nc carries the estimates beside the metrics
    return ds
