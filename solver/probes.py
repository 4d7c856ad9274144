"""Probes: wave gauges, run-up on a structure's face, pressure force on a structure.

The free surface on a vertical line is where the fluid's kernel sum sum_b (m_b/rho0) W
falls to half its value in the bulk (the 0.5 level of a smoothed step sits on the
interface), which resolves the surface to a fraction of l0. Next to a wall the fluid is
mirrored in the wall's face.
"""
import math

import numba
import numpy as np

from .kernel import kernel_w

HALF_LEVEL_BISECTIONS = 30


@numba.njit(cache=True)
def _column_sum(xc, yc, vol, x0, y0, h):
    s = 0.0
    for i in range(xc.size):
        dx = xc[i] - x0
        dy = yc[i] - y0
        s += vol[i] * kernel_w(math.sqrt(dx * dx + dy * dy), h)
    return s


@numba.njit(cache=True)
def surface_height(x, y, m, n_fluid, x0, h, rho0, bulk, dy, mirror_x):
    """Height of the free surface above the bed on the line x = x0: the highest y where the
    fluid kernel sum equals bulk/2 (bisection). Returns NaN when no fluid is near.

    Beside a wall face at ``mirror_x`` (> x0; inf for none) only the fluid seaward of it
    counts, together with its mirror image, so the line sees a full kernel there too."""
    sel = np.zeros(n_fluid, np.bool_)
    top = -1e300
    for i in range(n_fluid):
        if abs(x[i] - x0) < 2.0 * h and x[i] < mirror_x:
            sel[i] = True
            if y[i] > top:
                top = y[i]
    idx = np.flatnonzero(sel)
    if idx.size == 0:
        return np.nan
    if np.isfinite(mirror_x):
        xc = np.concatenate((x[idx], 2.0 * mirror_x - x[idx]))
        yc = np.concatenate((y[idx], y[idx]))
        vol = np.concatenate((m[idx], m[idx])) / rho0
    else:
        xc, yc = x[idx], y[idx]
        vol = m[idx] / rho0
    half = 0.5 * bulk
    hi = top + 2.0 * h
    lo = hi - dy
    while _column_sum(xc, yc, vol, x0, lo, h) < half:
        hi = lo
        lo -= dy
        if lo < -2.0 * h:
            return np.nan
    for _ in range(HALF_LEVEL_BISECTIONS):
        mid = 0.5 * (lo + hi)
        if _column_sum(xc, yc, vol, x0, mid, h) < half:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def lattice_sum(l0: float, h: float, mass: float, rho0: float) -> float:
    """Bulk kernel sum sum_b (m_b/rho0) W of a square lattice on a line through it,
    averaged over the line."""
    n = int(np.ceil(2 * h / l0)) + 1
    cols = np.arange(-n, n + 1) * l0
    sums = []
    for oy in np.linspace(0.0, l0, 8, endpoint=False):
        rows = np.arange(-n - 1, n + 2) * l0 + oy
        xx, yy = np.meshgrid(cols, rows, indexing="ij")
        sums.append(sum(kernel_w(r, h) for r in np.hypot(xx, yy).ravel()))
    return mass / rho0 * float(np.mean(sums))


@numba.njit(cache=True)
def face_force(p, face, start, stop, l0, seaward, lee):
    """Horizontal pressure force per unit width: sum of P l0 over the seaward face's wall
    particles minus the lee face's (N/m, positive in the wave's direction)."""
    f = 0.0
    for i in range(start, stop):
        if face[i] == seaward:
            f += p[i] * l0
        elif face[i] == lee:
            f -= p[i] * l0
    return f
