"""The speed-accuracy trade, read from stored cases: each metric's error against the best
reference there is, beside what the case cost.

Cases are grouped by their scene (kind, depth, eps, d_immer/d as modelled). In a group, the cases
whose numerics are all default and whose flume has the group's usual length form its ladder
of spacings; the others (a Courant number, a smoothing length, a PPE tolerance, a shorter
flume) are its knobs. Each metric's reference is exact theory
where there is one (a solitary wave's celerity, and its crest, which must not fall over a
flat bed) and otherwise the Richardson estimate of the group's ladder
(``convergence.richardson``), or, where the ladder shows no order of convergence, its
finest rung (the error is then a change, a lower bound); the wall's run-up is set against
Su & Mirie (1980) too.
Errors are absolute for the coefficients Kt and Kr and the crest ratio, relative for the
rest. Reads files only (no solver call).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from .convergence import Convergence, richardson
from .references import exact_froude, runup_su_mirie
from .store import numerics_defaults
from .study import LADDER_STEP_COST_US, OVERHEAD, step_cost_us
from .tables import scaled

NUMERIC_DEFAULTS = numerics_defaults()
KNOB_NAMES = {"courant": "C", "h_over_l0": "h/l0", "ppe_tolerance": "tol", "length": "L/m"}


@dataclass(frozen=True)
class Metric:
    """A metric of one scene kind: its stored name, its scale ("1"; "d", "F" as in
    ``tables.scaled``; "c0": over sqrt(g d)) and whether its error is absolute. ``exact``
    gives its exact value where theory has one (None: the ladder's Richardson estimate is
    the reference)."""

    name: str
    label: str
    stored: str
    scale: str = "1"
    absolute: bool = False

    def value(self, case) -> float:
        v = case.metric(self.stored)
        if self.scale == "c0":
            return v / np.sqrt(case.gravity * case.depth)
        return scaled(v, self.scale, case.depth, case.rho_g_d2 / case.depth**2)

    def exact(self, case) -> float | None:
        if self.name == "celerity":
            return exact_froude(case.case.values["epsilon"])
        if self.name == "crest":
            return 1.0
        return None


METRICS = {
    "flume": (Metric("celerity", "celerity / sqrt(g d)", "celerity", "c0"),
              Metric("crest", "crest ratio, last gauge / first", "amplitude_ratio", absolute=True)),
    "wall": (Metric("runup", "run-up / d", "runup_max", "d"),
             Metric("force", "F_max / (rho g d^2)", "force_max", "F")),
    "curtain": (Metric("Kt", "Kt", "Kt", absolute=True), Metric("Kr", "Kr", "Kr", absolute=True),
                Metric("force", "F_max / (rho g d^2)", "force_max", "F")),
}


def scene_key(case) -> tuple:
    """(kind, depth, eps, d_immer/d as modelled): a rung whose lattice moves the curtain's
    tip (``Case.lattice_note``) models another curtain, so it joins that one's group."""
    v = case.case.values
    immersion = case.settings.get("immersion_effective", v.get("immersion"))
    return (case.case.kind, round(float(v["depth"]), 9), round(float(v["epsilon"]), 9),
            None if immersion is None else round(float(immersion), 9))


def group_label(key: tuple) -> str:
    kind, depth, eps, imm = key
    return f"{kind} eps {eps:g}" + (f" d_immer/d {imm:.3g}" if imm is not None else "") + f" (d = {depth:g} m)"


def knobs(case, length=None) -> dict:
    """The numerics of a case that differ from the scheme its study measures
    (``solver.Numerics``' defaults under its suite's [numerics]), and its flume's length
    where it differs from ``length``, its group's usual one (``usual_length``)."""
    v = case.case.values
    scheme = {**NUMERIC_DEFAULTS, **case.case.scheme}
    out = {k: v[k] for k in scheme if k in v and v[k] != scheme[k]}
    if v.get("length") != length:
        out["length"] = v.get("length")
    return out


def usual_length(cases):
    """The flume length most of a group's cases share (None: sized by the scene), the
    longest of those tied: the ladder's, against which a shorter flume is a knob."""
    lengths = [c.case.values.get("length") for c in cases]
    return max(set(lengths), key=lambda L: (lengths.count(L), -1.0 if L is None else L))


def core_seconds(case) -> float:
    """The case's wall time times its solver threads, as it ran (a loaded machine inflates it)."""
    rec = case.record
    return float(rec.get("wall_seconds", np.nan)) * int(rec.get("threads", 1) or 1)


def nominal_core_seconds(case) -> float:
    """The case's work at the idle machine's cost per particle-step: particles x steps x
    ``study.step_cost_us`` at its spacing and smoothing length, of the solver the ladders
    ran (``study.LADDER_STEP_COST_US``), x ``study.OVERHEAD``; what the trade is drawn
    against, so that a run slowed by others on the machine does not move its point."""
    rec = case.record
    smoothing = case.case.values.get("h_over_l0", NUMERIC_DEFAULTS["h_over_l0"])
    us = step_cost_us(case.depth / rec["l0"], h_over_l0=smoothing, table=LADDER_STEP_COST_US)
    return rec["n_particles"] * rec["n_steps"] * us * 1e-6 * OVERHEAD


def groups(cases) -> dict:
    """scene key -> {"ladder": [cases], "knobs": [cases], "length": the group's usual flume
    length}: finished cases only, each case id once (a case on two parts' grids is the
    same run)."""
    out: dict = {}
    seen = set()
    for c in cases:
        if not c.complete or c.case.case_id in seen or c.case.kind not in METRICS:
            continue
        seen.add(c.case.case_id)
        out.setdefault(scene_key(c), []).append(c)
    for key, members in out.items():
        length = usual_length(members)
        entry = {"ladder": [], "knobs": [], "length": length}
        for c in members:
            entry["knobs" if knobs(c, length) else "ladder"].append(c)
        entry["ladder"].sort(key=lambda c: c.record.get("l0", np.inf))
        out[key] = entry
    return out


def ladder_convergence(ladder, metric: Metric) -> Convergence | None:
    """Richardson over a group's ladder for one metric (None without a finite value)."""
    h = [c.record["l0"] / c.depth for c in ladder]
    f = [metric.value(c) for c in ladder]
    if not np.isfinite(f).any():
        return None
    return richardson(h, f)


def _error(value: float, reference: float, absolute: bool) -> float:
    if not (np.isfinite(value) and np.isfinite(reference)):
        return float("nan")
    return value - reference if absolute else (value - reference) / reference


def trade_table(cases) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(errors, convergence): one row per case and metric (group, knob, d/l0, cost,
    value, reference, its source, error), and one row per group and metric (the ladder's
    spacings, Richardson estimate, error bar, observed order and fit residual)."""
    rows, conv_rows = [], []
    for key, entry in groups(cases).items():
        for metric in METRICS[key[0]]:
            conv = ladder_convergence(entry["ladder"], metric) if entry["ladder"] else None
            if conv is not None:
                conv_rows.append({"group": group_label(key), "metric": metric.label,
                                  "d/l0": ", ".join(f"{1 / h:.0f}" for h in conv.spacings),
                                  "estimate": conv.estimate, "error_bar": conv.error_bar, "order": conv.order,
                                  "fit_rms": conv.fit_rms, "finest_change": conv.change})
            for c in entry["ladder"] + entry["knobs"]:
                exact = metric.exact(c)
                ref, source = ((exact, "exact") if exact is not None else
                               (conv.estimate, "Richardson") if conv is not None and conv.observed else
                               (conv.values[0], "finest rung") if conv is not None and len(conv.values) > 1 else
                               (np.nan, "one spacing"))
                value = metric.value(c)
                knob = knobs(c, entry["length"])
                rows.append({"group": group_label(key), "kind": key[0], "metric": metric.label,
                             "case_id": c.case.case_id, "d/l0": c.depth / c.record["l0"],
                             "knob": ", ".join(f"{KNOB_NAMES.get(k, k)} {'sized' if v is None else format(v, 'g')}"
                                                  for k, v in knob.items()) or "ladder",
                             "core_s": nominal_core_seconds(c), "core_s_as_run": core_seconds(c),
                             "us": c.record.get("us_per_particle_step", np.nan),
                             "particles": c.record.get("n_particles"), "steps": c.record.get("n_steps"),
                             "value": value, "reference": ref, "source": source,
                             "error": _error(value, ref, metric.absolute), "absolute": metric.absolute})
                if metric.name == "runup":
                    su = float(runup_su_mirie(c.case.values["epsilon"]))
                    rows.append(dict(rows[-1], metric="run-up / d (Su & Mirie)", reference=su,
                                     source="Su & Mirie (1980)", error=_error(value, su, False)))
    return pd.DataFrame(rows), pd.DataFrame(conv_rows)
