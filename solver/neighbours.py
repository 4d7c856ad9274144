"""Cell linked list (Monaghan & Lattanzio 1985; paper section 5) into a flat neighbour table.

Cells have side ``radius`` / 2 = h (no skin); a particle's candidates are those of the 5 x 5
cells about its own. The step builds the table at the
predicted positions r* (every pass of the step after the predictor reads it; shifting
and the surface filter read it at r(t+1), where a pair that has just come within 2h is
missed), and the next step's predictor reuses it; a table at r(t) is built only on the
first step and after each re-sort of the particles. A curtain's two
particle groups are mutually invisible, and each is visible only from its own side, so
fluid on one face never feels the other face's wall or dummies; nor does it feel the fluid
on the other face (a pair whose line crosses the curtain above its tip), which would
otherwise couple the two faces' densities and pressures through the wall. Across the tip
that cut is not a switch: a pair whose line crosses the curtain's plane within ``band``
above the tip has a weight falling linearly from 1 at the tip to 0 at tip + band, stored
beside it in ``weight`` (1 for every other pair), and every operator scales the pair's
mass by it. With a sharp cut, a particle beside the tip saw a neighbour across the curtain
appear and vanish from one step to the next, and both faces' pressures jumped with it
(``Numerics.tip_band``). Water passing under the tip crosses the curtain's plane, where
the group of curtain particles it sees changes from the seaward one to the lee one; that
hand-over is linear over ``crossing`` (``Numerics.tip_crossing``). Each group's dummies
reach past the curtain's body into the other face's water; water under the tip, which sees
that water, would count both, unless the dummies there are weighted as the body they stand
for (``solid``, ``Numerics.curtain_dummies``).
"""
import math
from typing import NamedTuple

import numba
import numpy as np

from .rows import block_rows, n_blocks
from .threads import threaded

# a row's room: twice the lattice's neighbours within 2h, pi (2h/l0)^2 (50 at the paper's
# h = 2 l0; the fullest row of a whole draft curtain case at eps 0.6, d_immer/d 0.75 held 70)
ROOM = 2.0
# cells of side radius/2: the 5 x 5 about a particle's own, 6.25 radius^2, hold its candidates
# (3 x 3 cells of side radius: 9 radius^2)
CELLS_PER_RADIUS = 2


class PairWeights(NamedTuple):
    """The pairs' weights (``pair_weight``) of the neighbour table's rows: ``partial[a]``
    says whether a's row holds a weight below 1, and only those rows' ``values[a, k]``
    are written and read (``row_weight``); every other pair weighs 1. The flags are an
    array of their own, which each pass reads row after row: as a last column of the
    weights (161 a row) they took a cache line of each 1,288-byte row. A pass unpacks the
    two arrays before its loop: written through the tuple inside numba's parallel loop,
    they were left unchanged (the parallel form's rows all read as weight 1)."""
    partial: np.ndarray  # bool, one per row
    values: np.ndarray  # (rows, the table's width)


def neighbour_table(n_rows, h_over_l0):
    """Empty (table, PairWeights) for ``build_neighbours``: int32 indices (half the bytes of
    int64 that every operator's pass over the pairs reads), ``ROOM`` times the lattice's
    neighbours within 2h a row. (A fixed 160, with the flags in the weights' last column,
    made the two 34 MB on a paper curtain, every page of the weights touched each step by
    the flag written into every row; the wall's d/40 rung of ``benchmarks/speed.py
    --ladder`` ran 5-7% slower than with 100.)"""
    width = int(math.ceil(ROOM * math.pi * (2.0 * h_over_l0) ** 2))
    return np.zeros((n_rows, width), np.int32), PairWeights(np.zeros(n_rows, np.bool_), np.zeros((n_rows, width)))


@numba.njit(cache=True, inline="always")
def pair_weight(xa, ya, sa, xb, yb, sb, curtain_x, curtain_tip, band, crossing, solid):
    """How much particles a and b see of each other, 0 to 1 (0: not at all). ``s`` is 0, or
    the side (-1 seaward, +1 lee) of a curtain particle group; a group is seen only from
    its own side of the curtain (handed over linearly across the curtain's plane over the
    width ``crossing``, which only water passing under the tip reaches), and two others
    not through the curtain (it reaches above any run-up), except within ``band`` above
    its tip, through which the weight falls linearly from 1 to 0 (a sharp cut at the tip
    when band = 0). A group's particle farther than ``solid`` from the plane (a dummy
    outside the curtain's body, in the other face's water) is also weighted by
    ``_behind_curtain``; ``solid`` = inf sees every dummy (``Numerics.curtain_dummies``)."""
    if sa == 0 and sb == 0:
        if (xa - curtain_x) * (xb - curtain_x) >= 0.0:
            return 1.0
        above = _above_tip(xa, ya, xb, yb, curtain_x, curtain_tip)
        if above < 0.0:
            return 1.0
        if above >= band:
            return 0.0
        return 1.0 - above / band
    if sa != 0 and sb != 0:
        return 1.0 if sa == sb else 0.0
    if sa == 0:
        return (_group_share((xa - curtain_x) * sb, crossing)
                * _behind_curtain(xa, ya, xb, yb, curtain_x, curtain_tip, band, solid))
    return (_group_share((xb - curtain_x) * sa, crossing)
            * _behind_curtain(xb, yb, xa, ya, curtain_x, curtain_tip, band, solid))


@numba.njit(cache=True, inline="always")
def _behind_curtain(xf, yf, xw, yw, curtain_x, curtain_tip, band, solid):
    """How much a curtain particle at (xw, yw) stands for the curtain's body as seen from
    fluid particle f: 1 inside the body (within ``solid`` of the plane: the wall
    particles and each group's first dummy column); a dummy outside it lies where the other
    face's water is, and stands for the body only where the body is between the two: 0 on
    f's own side of the plane, and across it by the height above the tip at which the line
    f-w crosses the plane, 0 below the tip rising to 1 at tip + ``band``: the complement of
    the weight of the water across the plane (``pair_weight``), so that the water under
    and beside the tip counts the other face's water or the dummies in its place, never
    both."""
    if abs(xw - curtain_x) < solid:
        return 1.0
    if (xf - curtain_x) * (xw - curtain_x) >= 0.0:
        return 0.0
    above = _above_tip(xf, yf, xw, yw, curtain_x, curtain_tip)
    if above <= 0.0:
        return 0.0
    if above >= band:
        return 1.0
    return above / band


@numba.njit(cache=True, inline="always")
def _above_tip(xa, ya, xb, yb, curtain_x, curtain_tip):
    """Height above the curtain's tip at which the line from a to b crosses its plane (a
    and b on the plane's two sides)."""
    return ya + (yb - ya) * (curtain_x - xa) / (xb - xa) - curtain_tip


@numba.njit(cache=True, inline="always")
def _group_share(offset, crossing):
    """How much a fluid particle ``offset`` from the curtain's plane (positive on the
    group's own side) sees of a curtain particle group: 1 on its side, 0 on the other,
    linear in between over a width ``crossing`` centred on the plane (a switch when 0)."""
    if crossing <= 0.0:
        return 1.0 if offset > 0.0 else 0.0
    return min(1.0, max(0.0, 0.5 + offset / crossing))


@numba.njit(cache=True, inline="always")
def row_weight(values, a, k, weighted):
    """The weight of a's k-th pair, where ``weighted`` = partial[a] says whether a's row
    holds any weight below 1 (``PairWeights``)."""
    return values[a, k] if weighted else 1.0


@threaded(parallel=True)
def build_neighbours(x, y, side, n_active, curtain_x, curtain_tip, band, crossing, radius, table, weight,
                     solid=np.inf):
    """Fill ``table[a, :count[a]]`` with the neighbours of each active particle a (fluid and
    wall) within ``radius`` and ``weight`` (``PairWeights``) with their ``pair_weight``:
    ``weight.partial[a]`` where a's row holds a weight below 1, and only those rows'
    ``weight.values``, so that the operators read the weights of those rows only
    (``row_weight``). Returns ``(count, ok)``, ok False when a row overflowed (particles
    clumped together: a blow-up).

    A row is found in two stages: its candidates within ``radius`` listed without a branch
    (in disordered water whether a candidate is in or out follows no pattern the branch
    predictor can learn: on a paper curtain's water at 1,500 steps the branch made the build
    8.7 ms against 6.1 on its initial lattice), then weighed; a row farther from the curtain's
    plane than the kernel's reach beyond the curtain's particles takes them all at weight 1
    (every row of a scene without a curtain). The same pairs in the same order either way:
    the build 6.1 -> 4.2 ms on the initial lattice, 8.7 -> 4.8 at 1,500 steps (one thread)."""
    n = x.size
    partial_rows, values = weight  # the arrays themselves (``PairWeights``)
    size = radius / CELLS_PER_RADIUS
    reach = CELLS_PER_RADIUS
    xmin, ymin = x.min(), y.min()
    ncx = int((x.max() - xmin) / size) + 1
    ncy = int((y.max() - ymin) / size) + 1
    cell = np.empty(n, np.int32)
    start = np.zeros(ncx * ncy + 1, np.int32)
    span = 0.0  # how far the curtain's particles lie from its plane
    for i in range(n):
        c = int((x[i] - xmin) / size) * ncy + int((y[i] - ymin) / size)
        cell[i] = c
        start[c + 1] += 1
        if side[i] != 0:
            span = max(span, abs(x[i] - curtain_x))
    for c in range(ncx * ncy):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, np.int32)
    xo = np.empty(n)  # the coordinates in cell order: the candidates of a cell column are read contiguously
    yo = np.empty(n)
    for i in range(n):
        j = fill[cell[i]]
        order[j] = i
        xo[j] = x[i]
        yo[j] = y[i]
        fill[cell[i]] += 1
    r2 = radius * radius
    max_nb = table.shape[1]
    widest = 0  # the most candidates a particle's cell column ranges hold, one column
    for ix in range(ncx):
        for cy in range(ncy):
            widest = max(widest, start[ix * ncy + min(cy + reach + 1, ncy)] - start[ix * ncy + max(cy - reach, 0)])
    count = np.zeros(n_active, np.int64)
    overflow = np.zeros(n_active, np.bool_)
    for block in numba.prange(n_blocks(n_active)):
        near = np.empty((2 * reach + 1) * widest, np.int32)  # a row's candidates within the radius
        for a in block_rows(block, 0, n_active):
            xa, ya = x[a], y[a]
            cx = int((xa - xmin) / size)
            cy = int((ya - ymin) / size)
            low, high = max(cy - reach, 0), min(cy + reach + 1, ncy)
            n_near = 0
            for ix in range(max(cx - reach, 0), min(cx + reach + 1, ncx)):
                # cells (ix, low..high-1) are consecutive in the cell index: one range of candidates
                for j in range(start[ix * ncy + low], start[ix * ncy + high]):
                    dx = xa - xo[j]
                    dy = ya - yo[j]
                    near[n_near] = j
                    n_near += dx * dx + dy * dy < r2  # no branch: disordered water's in/out defeats prediction
            k = 0
            partial = False
            if abs(xa - curtain_x) > radius * (1.0 + 1e-9) + span and n_near <= max_nb:  # (a margin for rounding)
                # no curtain particle within reach, nor a pair across its plane: every weight is 1
                for q in range(n_near):
                    b = order[near[q]]
                    table[a, k] = b
                    k += b != a
                count[a] = k
                partial_rows[a] = False
                continue
            for q in range(n_near):
                j = near[q]
                b = order[j]
                if b == a:
                    continue
                w = pair_weight(xa, ya, side[a], xo[j], yo[j], side[b], curtain_x, curtain_tip, band, crossing, solid)
                if w > 0.0:
                    if k == max_nb:
                        overflow[a] = True
                        break
                    table[a, k] = b
                    if w < 1.0 and not partial:
                        partial = True
                        values[a, :k] = 1.0  # the row's weights so far, written once it needs them
                    if partial:
                        values[a, k] = w
                    k += 1
            count[a] = k
            partial_rows[a] = partial
    return count, not overflow.any()
