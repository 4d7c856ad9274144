"""How far a metric is from its converged value: the Richardson extrapolation of a ladder
of spacings and Roache's grid convergence index (GCI) as its error bar.

A metric computed at spacings h_1 < h_2 < ... is taken to behave as f(h) = f0 + C h^p.
``richardson`` fits f0, C and the observed order p to the whole ladder (least squares in
f0 and C, a scan in p over ``ORDERS``), and bounds the finest value's distance to f0 by
the GCI (Roache 1994, *J. Fluids Eng.* 116): GCI = Fs |f_1 - f_2| / (r^p - 1), with r =
h_2/h_1 the ratio of the two finest spacings, Fs = 1.25 where three or more spacings show
an order (and never less than Fs |f_1 - f0|: where the last step flattens earlier than the
fitted order says, the GCI alone would understate the distance to f0), else Fs = 3 with
p = 1 (SPH's first-order floor; two spacings cannot show one).

An order is "observed" when the best p lies inside ``ORDERS`` (not at its ends) and the
fit leaves less than a tenth of the ladder's spread. Otherwise the ladder is not in its
asymptotic range (it oscillates, or the change grows as h shrinks) and the estimate is
the finest value with the two-spacing error bar.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

ORDERS = np.round(np.arange(0.3, 4.0001, 0.01), 2)  # the observed orders the fit can report
SAFETY_OBSERVED, SAFETY_ASSUMED, ASSUMED_ORDER = 1.25, 3.0, 1.0


@dataclass(frozen=True)
class Convergence:
    """One metric over a ladder of spacings, finest first."""

    spacings: tuple
    values: tuple
    estimate: float       # f0 where an order is observed, else the finest value
    error_bar: float      # GCI: the estimate's uncertainty, in the metric's units
    order: float          # observed p (nan where none is observed)
    fit_rms: float        # rms residual of f0 + C h^p over the ladder (nan for fewer than 3 spacings)

    @property
    def observed(self) -> bool:
        return bool(np.isfinite(self.order))

    @property
    def change(self) -> float:
        """The finest step's change |f_1 - f_2| (nan for one spacing)."""
        return abs(self.values[0] - self.values[1]) if len(self.values) > 1 else float("nan")


def richardson(spacings, values) -> Convergence:
    """Fit f = f0 + C h^p to a ladder (any order of the points; nan values dropped)."""
    h = np.asarray(spacings, float)
    f = np.asarray(values, float)
    keep = np.isfinite(h) & np.isfinite(f)
    order = np.argsort(h[keep])
    h, f = h[keep][order], f[keep][order]
    if h.size == 0:
        raise ValueError("richardson: no finite value on the ladder")
    if h.size == 1:
        return Convergence((h[0],), (f[0],), float(f[0]), float("nan"), float("nan"), float("nan"))
    if np.any(np.diff(h) <= 0):
        raise ValueError(f"richardson: spacings must differ, got {h.tolist()}")
    p, f0, rms = _fit(h, f) if h.size >= 3 else (float("nan"), float("nan"), float("nan"))
    spread = np.ptp(f)
    observed = np.isfinite(p) and ORDERS[0] < p < ORDERS[-1] and rms <= 0.1 * spread
    r = h[1] / h[0]
    delta = abs(f[0] - f[1])
    if observed:  # never less than the extrapolation itself: a last step that flattens early understates it
        estimate = f0
        gci = SAFETY_OBSERVED * max(delta / (r**p - 1.0), abs(f[0] - f0))
    else:
        p, estimate, gci = float("nan"), float(f[0]), SAFETY_ASSUMED * delta / (r**ASSUMED_ORDER - 1.0)
    return Convergence(tuple(h.tolist()), tuple(f.tolist()), float(estimate), float(gci), float(p), float(rms))


def _fit(h: np.ndarray, f: np.ndarray) -> tuple[float, float, float]:
    """(p, f0, rms) of the least-squares f0 + C h^p, p scanned over ORDERS."""
    best = (np.inf, np.nan, np.nan)
    for p in ORDERS:
        a = np.column_stack([np.ones_like(h), h**p])
        coef, *_ = np.linalg.lstsq(a, f, rcond=None)
        rms = float(np.sqrt(np.mean((a @ coef - f) ** 2)))
        if rms < best[0] - 1e-15 * max(1.0, abs(f).max()):
            best = (rms, float(p), float(coef[0]))
    return best[1], best[2], best[0]


def stored_rows(ds, study) -> list[dict]:
    """The rows of ``workbench converge``'s stored dataset (``<study>/convergence.nc``),
    a case and metric each: finest value and its d/l0, estimate, error bar, observed order
    and whether the error bar is within the stored tolerance. Grid points the dataset does
    not hold (a grid changed since) are left out."""
    tolerance = float(ds.attrs["tolerance"])
    dims = list(study.grid)
    out = []
    for case in study.cases:
        at = {k: case.grid_point[k] for k in dims}
        if any(v not in ds[k].values for k, v in at.items()):
            continue
        for name in ds.attrs["metrics"].split(", "):
            row = {s: float(ds[f"{name}_{s}"].sel(at)) for s in ("finest", "finest_layers", "estimate", "error_bar",
                                                                  "order")}
            if np.isfinite(row["finest"]):
                out.append(dict(row, case=case, metric=name, converged=bool(row["error_bar"] <= tolerance)))
    return out
