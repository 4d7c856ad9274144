"""Probes: wave gauges, run-up on a structure's face, pressure force on a structure.

At a gauge the free surface on a vertical line is where the fluid's kernel sum
sum_b (m_b/rho0) W falls to half its value in the bulk (the 0.5 level of a smoothed step
sits on the interface), which resolves the surface to a fraction of l0. On a wall's face
the run-up sheet is often thinner than the kernel, whose sum then never reaches that
level: the waterline is read from the particle touching the face highest up instead,
plus its depth below a flat surface of its density (half a spacing on a lattice, less
for a particle lifted off its neighbours or in a thin sheet). A particle belongs to the
sheet while it lies within the kernel's support of the one below it.
"""
import math

import numba
import numpy as np

from .kernel import kernel_w

HALF_LEVEL_BISECTIONS = 30


# a particle this far above or below a probe point (in h) is beyond the kernel's support
# 2h even after the rounding of r / h: its term of a column sum is exactly 0
BEYOND_SUPPORT = 2.0 * (1.0 + 1e-9)


@numba.njit(cache=True)
def _column_sum(xc, yc, vol, x0, y0, h, kernel):
    """sum_b V_b W(r_b - (x0, y0)) over the column's particles, in their order; those
    beyond the support in y are skipped, not evaluated (their terms are exactly 0, so the
    sum is the same to the bit): a column 20 particles deep has ~8 within it."""
    s = 0.0
    cut = BEYOND_SUPPORT * h
    for i in range(xc.size):
        dy = yc[i] - y0
        if abs(dy) >= cut:
            continue
        dx = xc[i] - x0
        s += vol[i] * kernel_w(math.sqrt(dx * dx + dy * dy), h, kernel)
    return s


@numba.njit(cache=True)
def surface_height(x, y, m, n_fluid, x0, h, kernel, rho0, bulk, dy):
    """Height of the free surface above the bed on the line x = x0: the highest y where the
    fluid kernel sum equals bulk/2 (bisection). Returns NaN when no fluid is near."""
    near = np.empty(n_fluid, np.int64)
    k = 0
    for i in range(n_fluid):
        if abs(x[i] - x0) < 2.0 * h:
            near[k] = i
            k += 1
    return _column_height(x, y, m, near[:k], x0, h, kernel, rho0, bulk, dy)


@numba.njit(cache=True)
def _column_height(x, y, m, idx, x0, h, kernel, rho0, bulk, dy):
    """``surface_height`` on the line x = x0 from the particles ``idx`` (those within 2h of
    it, in index order)."""
    if idx.size == 0:
        return np.nan
    xc, yc, vol = np.empty(idx.size), np.empty(idx.size), np.empty(idx.size)
    top = -np.inf
    for q in range(idx.size):  # gathered in loops: numba's fancy indexing compiled for ~2 s
        xc[q], yc[q], vol[q] = x[idx[q]], y[idx[q]], m[idx[q]] / rho0
        top = max(top, yc[q])
    half = 0.5 * bulk
    hi = top + 2.0 * h
    lo = hi - dy
    while _column_sum(xc, yc, vol, x0, lo, h, kernel) < half:
        hi = lo
        lo -= dy
        if lo < -2.0 * h:
            return np.nan
    for _ in range(HALF_LEVEL_BISECTIONS):
        mid = 0.5 * (lo + hi)
        if _column_sum(xc, yc, vol, x0, mid, h, kernel) < half:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


@numba.njit(cache=True)
def _column_heights(x, y, m, n_fluid, cols, h, kernel, rho0, bulk, dy):
    """``surface_height`` at each of ``cols`` (ascending), the particles near each line found
    in bins of width 2h along x, filled once in index order: the same particles, in the
    same order, as a scan finds (plain loops: numba's sort routines compiled for ~4 s)."""
    reach = 2.0 * h
    heights = np.empty(cols.size)
    if cols.size == 0:
        return heights
    xlo = cols[0] - 2.0 * reach
    n_bins = int((cols[-1] + 2.0 * reach - xlo) / reach) + 1
    start = np.zeros(n_bins + 1, np.int64)
    bins = np.full(n_fluid, -1, np.int64)
    for i in range(n_fluid):
        b = int((x[i] - xlo) / reach) if x[i] >= xlo else -1
        if 0 <= b < n_bins:
            bins[i] = b
            start[b + 1] += 1
    for b in range(n_bins):
        start[b + 1] += start[b]
    fill = start[:-1].copy()
    members = np.empty(start[-1], np.int64)
    for i in range(n_fluid):
        if bins[i] >= 0:
            members[fill[bins[i]]] = i
            fill[bins[i]] += 1
    near = np.empty(n_fluid, np.int64)
    for c in range(cols.size):
        # the line's bins and one more each side (x - xlo rounded either way at a bin's edge)
        first = max(int((cols[c] - reach - xlo) / reach) - 1, 0)
        last = min(int((cols[c] + reach - xlo) / reach) + 1, n_bins - 1)
        k = 0
        for q in range(start[first], start[last + 1]):
            i = members[q]
            if abs(x[i] - cols[c]) < reach:  # the scan's own test
                # insert in index order (the bins' runs are each in index order already)
                j = k
                while j > 0 and near[j - 1] > i:
                    near[j] = near[j - 1]
                    j -= 1
                near[j] = i
                k += 1
        heights[c] = _column_height(x, y, m, near[:k], cols[c], h, kernel, rho0, bulk, dy)
    return heights


@numba.njit(cache=True)
def waterline_particle(x, y, n_fluid, face, l0, reach):
    """The particle at the waterline on a wall face at x = face, fluid on the seaward side
    (run-up, paper Fig 2): the highest particle within 1.5 l0 of the face that is joined
    to the bed through the particles within 3 l0 of it, each less than ``reach`` (the
    kernel's support 2h: SPH's own notion of touching) above the one below. A drop
    thrown off the sheet by more than that does not count; a rising sheet that gravity
    stretches does, though its particles draw apart: at eps = 0.5 (paper fidelity) the
    top particle rose another 0.024 d, 1.0 l0 from the face, after it had drawn 2.4 l0
    away from the one below (the rule of 2 l0 before cut the run-up there). -1 when no
    water touches the face. The particles are walked up in y, those at one height in
    index order (an insertion sort: a few tens of particles)."""
    order = np.empty(n_fluid, np.int64)
    n = 0
    for i in range(n_fluid):
        if face - 3.0 * l0 < x[i] < face:
            j = n
            while j > 0 and y[order[j - 1]] > y[i]:
                order[j] = order[j - 1]
                j -= 1
            order[j] = i
            n += 1
    below = 0.0
    top = -1
    for q in range(n):
        k = order[q]
        if y[k] - below >= reach:
            break
        below = y[k]
        if x[k] > face - 1.5 * l0:
            top = k
    return top


def lattice_sum(l0: float, h: float, kernel: int, mass: float, rho0: float) -> float:
    """Bulk kernel sum sum_b (m_b/rho0) W of a square lattice on a line through it,
    averaged over the line."""
    n = int(np.ceil(2 * h / l0)) + 1
    cols = np.arange(-n, n + 1) * l0
    sums = []
    for oy in np.linspace(0.0, l0, 8, endpoint=False):
        rows = np.arange(-n - 1, n + 2) * l0 + oy
        xx, yy = np.meshgrid(cols, rows, indexing="ij")
        sums.append(sum(kernel_w(r, h, kernel) for r in np.hypot(xx, yy).ravel()))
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


def fluid_volume(x, y, m, n_fluid, length, h, kernel, rho0, bulk, l0):
    """Volume of water per unit width (m2): the free-surface height (``surface_height``)
    integrated over the flume on columns l0 apart. Within 2h of an end wall the kernel is
    truncated and the half level sinks: there the height of the column 2h from the wall
    stands in. Unlike the particles' mass, which is constant by construction, it moves when
    particles crowd or spread."""
    cols = np.arange(0.5 * l0, length, l0)
    inner = cols[(cols >= 2.0 * h) & (cols <= length - 2.0 * h)]
    heights = _column_heights(x, y, m, n_fluid, inner, h, kernel, rho0, bulk, 0.25 * l0)
    heights = np.interp(cols, inner, heights)  # constant beyond the first and last inner column
    return float(np.mean(heights) * length)
