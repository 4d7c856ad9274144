"""Pressure Poisson equation, Eqs (10) and (16), and its preconditioned CG solve.

Unknowns are the fluid and wall particles that are not on the free surface (P = 0 there,
a Dirichlet condition). Row a of Eq. (16) times m_a reads

    sum_b A_ab (P_a - P_b) = m_a (rho*_a - rho0) / (rho0 dt^2),
    A_ab = -8 m_a m_b dW/dr / (|r_ab| (rho_a + rho_b)^2) > 0,

which is symmetric (A_ab = A_ba) and diagonally dominant: an SPD M-matrix. Boundary
particles outside the unknowns are "mirrored": seen from row a they carry P_a continued
by the Neumann condition of the projection, so their terms leave the matrix symmetric.
In the paper's treatment (section 4.1) wall particles are unknowns and only dummies are
mirrored, homogeneously (P_d = P_w ~ P_a). The solve is CG warm-started from the
previous pressure and stopped at a relative residual, preconditioned on two levels:
Jacobi takes the short wavelengths, and an exact solve of the Galerkin matrix P^T A P on
aggregates (the unknowns of one neighbour-search cell of side 2h on one side of a curtain,
piecewise-constant P) deflates the long ones, whose slow decay under a one-level
preconditioner makes the iterations grow with resolution. The two are combined as A-DEF2
(Tang, MacLachlan, Nabben & Vuik 2009: the coarse level corrects the residual the
smoother leaves, and the start is coarse-corrected first), not added: the additive
combination with the incomplete Cholesky factor (DIC) needed 7.8 / 9.4 iterations per step
on the paper / fine curtain, this one ~5.3 / 5.9 with Jacobi (DIC's ~4.3 / 5.0 did not pay
for its set-up and sweeps). The coarse matrix is banded in the cells' column-major order
(bandwidth ~ two columns of cells), so its Cholesky factorisation costs ~n_coarse bw^2
and is redone each step; it is summed from C = A P, whose rows (at most ``COARSE_WIDTH``
aggregates each) also give A P e and P^T A y without a product by A. No reduction
depends on the thread count (serial dot products and restrictions), so neither does the
solution.
"""
import math

import numba
import numpy as np

from .neighbours import row_weight
from .rows import block_rows, n_blocks, row_buffers, row_dwdr, row_offsets
from .threads import threaded

COARSE_WIDTH = 18  # aggregates a row of A can meet: 3 x 3 cells of side 2h, on two sides of a curtain


@numba.njit(cache=True, inline="always")
def wall_axes(nxb, nyb, sb, xa, ya, curtain):
    """How much (0 to 1) of boundary particle b's wall faces fluid particle a along x and
    along y: the masks ``normal`` of b for a flume wall. A curtain's depend on a's level,
    ``curtain`` = (x of its centre plane, y of its tip, l0): its faces bound the water
    above the tip's level (the x axis), its underside the water below it (the y axis),
    blended over l0 about the tip's level (a particle sitting at the level would otherwise
    flip its wall's pressure from one step to the next). Taken from b's own mask, the
    faces' x-Neumann reached the water passing under the tip and took a share (the kernel
    weight of the curtain's particles) of its horizontal velocity every step, a drag
    growing as 1/dt: Kt at d_immer/d = 0.5 fell from 0.63 to 0.44 as the Courant number
    went from 0.2 to 0.025 (eps = 0.3, draft), and the seaward pressure at the tip lost
    its dynamic part."""
    if sb == 0:
        return nxb, nyb
    beside = min(1.0, max(0.0, (ya - curtain[1]) / curtain[2] + 0.5))
    return beside, 1.0 - beside


@numba.njit(cache=True, inline="always")
def mirror_jump(usa, vsa, gxa, gya, dx, dy, nx, ny, neumann, tangent):
    """P_b - P_a for a mirrored boundary particle b seen from fluid particle a, with
    (dx, dy) = r_a - r_b: the projection's Neumann condition on the wall's normal axes
    (nx, ny: masks, or shares from 0 to 1 that blend the two conditions); along the wall's
    tangent, a's pressure gradient (gxa, gya) = grad P / rho0 of the step before, times
    ``tangent`` = rho0."""
    return (-neumann * (usa * dx * nx + vsa * dy * ny)
            - tangent * (gxa * dx * (1.0 - nx) + gya * dy * (1.0 - ny)))


@threaded(parallel=True)
def assemble_ppe(x, y, us, vs, gx, gy, m, rho, mirrored, normal, side, curtain, wet, n_active, table, count, weight,
                 h, kernel, unknown, n_unknown, known, neumann, tangent, work, rho0, div):
    """The matrix of Eq. (16) over the unknowns, (start, stop, indices, data): row i's
    entries are ``indices[start[i]:stop[i]]``, ``data[...]``, the diagonal first (CSR with
    room between the rows: row i has room for its particle's pairs and the diagonal, and
    the pairs that go to the right-hand side leave its tail unused); and the right-hand
    side's boundary terms. ``unknown[a]`` is the row of
    particle a, or -1. A ``mirrored`` neighbour b (a boundary particle) takes row a's
    pressure continued by the Neumann condition dP/dn = (rho0/dt) u* . n of the
    projection along its wall's normal axes and by a's pressure gradient of the step
    before along the wall (``mirror_jump``; ``wall_axes`` masks the axes; neumann = rho0/dt
    and tangent = rho0, or both 0 for the homogeneous condition of the paper's dummies);
    its known part moves to the right-hand side (on tangential axes u* would add a spurious
    (rho0/dt) u_t dx). Other known neighbours (the free surface) contribute A_ab known_b.
    A_ab carries the pair's weight (``neighbours.pair_weight``: below 1 only across a
    curtain's tip band), the same from either end, so the matrix stays symmetric.

    With ``div`` of size ``n_active``, the same pass sums the velocity divergence of the
    "mixed" PPE source into ``div[a]`` of each unknown a: the difference form sum_b
    (m_b/rho0)(u*_b - u*_a) . grad_a W_ab (exact for a uniform field, unlike the symmetric
    Eq. (15) near a free surface), over the pairs the row reads; the mirrored boundary
    particles move with a and drop out of it: the wall acts through the Neumann condition
    instead. (A pass of its own, beside the density, read the same pairs once more.)

    The rows are not packed after the pass: packing them into plain CSR copied every
    entry once more (``benchmarks/pass_times.py`` on a paper curtain, nine rounds in turn:
    the step's fastest 35.5-40.1 ms with it, 34.0-38.3 without; the assembly 9.2-10.1 ->
    7.1-7.9 ms, the PCG reading the rows where they lie no slower).

    ``work`` = (int32, float64) arrays of at least n_unknown + the rows' pair counts
    entries (``ppe_work``), kept from step to step (indices and data are these): fresh
    arrays of that size each step (~14 MB at paper fidelity, ~50 MB at fine) are
    page-faulted in again each step wherever glibc serves them from fresh pages, always
    above its 32 MiB ceiling for reusing freed blocks: a fine curtain run took 17,355
    minor faults a step, 104-131 with the arrays kept."""
    partial, values = weight  # the arrays themselves (``neighbours.PairWeights``)
    # one pass over the pairs into rows of room 1 + count[a] (the diagonal and every neighbour)
    room = np.zeros(n_unknown + 1, np.int64)
    for a in range(n_active):
        if unknown[a] >= 0:
            room[unknown[a] + 1] = count[a] + 1
    for i in range(n_unknown):
        room[i + 1] += room[i]
    indices, data = work
    start = room[:-1].copy()
    stop = np.empty(n_unknown, np.int64)
    bc = np.zeros(n_unknown)
    divergence = div.size == n_active
    for block in numba.prange(n_blocks(n_active)):
        dx, dy, r, dw = row_buffers(table)
        for a in block_rows(block, 0, n_active):
            weighted = partial[a]
            i = unknown[a]
            if i < 0:
                continue
            head = start[i]
            indices[head] = i
            pos = head + 1
            diag = 0.0
            # the tangent's pressure gradient is the fluid's; a wall unknown (paper walls) has none
            gxa = gx[a] if a < gx.size else 0.0
            gya = gy[a] if a < gy.size else 0.0
            row_offsets(a, x, y, table, count, dx, dy)
            row_dwdr(count[a], dx, dy, h, kernel, r, dw)
            dv = 0.0
            for k in range(count[a]):
                b = table[a, k]
                r2 = dx[k] * dx[k] + dy[k] * dy[k]
                if not 1e-24 < r2 < 4.0 * h * h:
                    continue
                rs = rho[a] + rho[b]
                wb = row_weight(values, a, k, weighted)
                coef = -8.0 * m[a] * wb * m[b] * dw[k] / (r[k] * rs * rs)
                if mirrored[b]:
                    nx, ny = wall_axes(normal[b, 0], normal[b, 1], side[b], x[a], y[a], curtain)
                    bc[i] += wet[b] * coef * mirror_jump(us[a], vs[a], gxa, gya, dx[k], dy[k], nx, ny, neumann,
                                                         tangent)
                    continue
                if divergence:
                    f = wb * m[b] * (1.0 / rho0) * dw[k] / r[k]
                    dv += f * ((us[b] - us[a]) * dx[k] + (vs[b] - vs[a]) * dy[k])
                diag += coef
                j = unknown[b]
                if j >= 0:
                    indices[pos] = j
                    data[pos] = -coef
                    pos += 1
                else:
                    bc[i] += coef * known[b]
            data[head] = diag
            stop[i] = pos
            if divergence:
                div[a] = dv
    return start, stop, indices, data, bc


def kept(work, size, make):
    """``work`` itself when its first array holds ``size`` rows, else ``make(rows)`` with a
    quarter to spare: arrays kept from step to step (``assemble_ppe``, ``solve_pcg``)."""
    if work is not None and work[0].shape[0] >= size:
        return work
    return make(int(1.25 * size))


def ppe_work(size, work=None):
    """``assemble_ppe``'s work arrays for ``size`` entries (``kept``)."""
    return kept(work, size, lambda n: (np.empty(n, np.int32), np.empty(n)))


def coarse_work(size, work=None):
    """``solve_pcg``'s arrays for the rows of C = A P over ``size`` unknowns (``kept``:
    ``_coarse_columns``)."""
    return kept(work, size, lambda n: (np.empty(n, np.int32), np.empty((n, COARSE_WIDTH), np.int32),
                                       np.empty((n, COARSE_WIDTH))))


@numba.njit(cache=True)
def dirichlet_nodes(degree, rho, n_fluid, count, dirichlet, wall_light, surface, unknown, p):
    """The PPE's Dirichlet nodes and unknowns of a step (Eq. 16, paper section 4.2), in one
    pass over the active particles.

    A fluid particle of surface degree (``operators.surface_degree``) >= ``dirichlet`` is a
    free-surface node, a wall particle one when its density is below ``wall_light`` (the
    paper's walls; inf: every wall particle is boundary). Fills ``surface`` (one per active
    particle), ``unknown`` (the row of each unknown, -1 for the rest of the active
    particles) and ``p`` (0 at a surface node). Returns the unknowns' particles, the
    entries the PPE's rows need, the fluid's surface nodes (whose surface pressure the
    caller sets) and the fluid particles of degree 0 < s < ``dirichlet`` that
    ``surface_penalty`` pulls. (Plain loops: numba's fancy indexing and np.interp
    compiled for ~6 s a process.)"""
    n_active = surface.size
    interior = np.empty(n_active, np.int64)
    top = np.empty(n_fluid, np.int64)
    pulled = np.empty(n_fluid, np.int64)
    n, entries, n_top, n_pulled = 0, 0, 0, 0
    for a in range(n_active):
        fluid = a < n_fluid
        s = degree[a] if fluid else 0.0  # a wall particle has no degree
        surface[a] = s >= dirichlet if fluid else rho[a] < wall_light
        if not surface[a]:
            unknown[a] = n
            interior[n] = a
            n += 1
            entries += count[a] + 1
            if s > 0.0:
                pulled[n_pulled] = a
                n_pulled += 1
            continue
        p[a] = 0.0
        unknown[a] = -1
        if fluid:
            top[n_top] = a
            n_top += 1
    return interior[:n], entries, top[:n_top], pulled[:n_pulled]


@numba.njit(cache=True)
def ppe_source(interior, m, rho, target, relaxation, scale, bc, div, dt, p, x, y):
    """The right-hand side of Eq. (16) at the unknowns ``interior``: relaxation m_a (rho_a -
    target) / scale + the boundary terms ``bc``, less m_a div_a / dt of the mixed source
    when ``div`` has a value per active particle (``Numerics.source``); with the warm
    start (the pressure of the step before) and the unknowns' positions (for
    ``coarse_aggregates``)."""
    n = interior.size
    rhs, start, xi, yi = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    mixed = div.size > 0
    for i in range(n):
        a = interior[i]
        rhs[i] = relaxation * m[a] * (rho[a] - target) / scale + bc[i]
        if mixed:
            rhs[i] -= m[a] * div[a] / dt
        start[i], xi[i], yi[i] = p[a], x[a], y[a]
    return rhs, start, xi, yi


def surface_penalty(start, data, bc, rows, degree, target):
    """Pull the unknowns ``rows`` of surface degree 0 < s < 1 (``operators.surface_degree``)
    towards their surface pressure ``target``: row i gains s/(1 - s) D_i (P_i - target), D_i
    its diagonal, so that it is an unknown at s = 0 and all but a Dirichlet node as s nears
    1. Only the diagonal grows: the matrix stays symmetric positive definite."""
    at = start[rows]
    pull = data[at] * degree / (1.0 - degree)
    data[at] += pull
    bc[rows] += pull * target


@threaded(parallel=True)
def _matvec(start, stop, indices, data, xv, out):
    """out = A xv, A's rows as ``assemble_ppe`` lays them out."""
    for i in numba.prange(start.size):
        s = 0.0
        for p in range(start[i], stop[i]):
            s += data[p] * xv[indices[p]]
        out[i] = s


@numba.njit(cache=True)
def coarse_aggregates(x, y, curtain_x, size):
    """Aggregate of each unknown at (x, y): its cell of side ``size`` and its side of the
    curtain's plane ``curtain_x`` (inf: none), numbered in column-major cell order so that
    the coarse matrix is banded. Returns (aggregate, number of aggregates). The numbers are
    the ranks of the occupied (cell, side) keys, counted over the key range (a sort of the
    keys gives the same numbers, and compiled numba's sort routines for ~2 s a process)."""
    n = x.size
    if n == 0:
        return np.zeros(0, np.int64), 0
    xmin, ymin = x.min(), y.min()
    ncy = int((y.max() - ymin) / size) + 1
    key = np.empty(n, np.int64)
    for i in range(n):
        key[i] = 2 * (int((x[i] - xmin) / size) * ncy + int((y[i] - ymin) / size)) + (x[i] > curtain_x)
    rank = np.zeros(key.max() + 1, np.int64)
    for i in range(n):
        rank[key[i]] = 1
    n_coarse = 0
    for k in range(rank.size):
        if rank[k]:
            rank[k] = n_coarse
            n_coarse += 1
    agg = np.empty(n, np.int64)
    for i in range(n):
        agg[i] = rank[key[i]]
    return agg, n_coarse


@threaded(parallel=True)
def _coarse_columns(start, stop, indices, data, agg, count, cols, vals):
    """C = A P by rows (P: 1 where unknown i is in aggregate I) into ``count``, ``cols``,
    ``vals`` (``coarse_work``; their first start.size rows): row i's entries summed by
    the aggregate of their column, in the order the row meets them, ``count[i]`` of them
    in ``cols[i]``, ``vals[i]`` (beyond ``count[i]`` unset). A row's neighbours lie within
    2h, one cell, so it meets at most ``COARSE_WIDTH`` aggregates. C gives A P e of a
    coarse vector e and P^T A y = C^T y without a product by A. A row meets its
    neighbours cell by cell, so an aggregate's entries mostly come in runs, summed in a
    register and stored at the run's end (summed in memory, each entry waited on the last
    one's store: 2.2-2.4 against 1.9-2.0 ms on a paper step). The arrays are kept from
    step to step: 216 bytes a row, 64 MB at the ladder's d/100 rung, fresh arrays were
    page-faulted in each step above glibc's 32 MiB ceiling for reusing freed blocks (10,359
    minor faults a step, all of the step's; the pass 55 ms against 26 with the arrays
    kept)."""
    n = start.size
    for i in numba.prange(n):
        k = 0
        q = 0
        last = -1
        total = 0.0  # the sum so far of aggregate ``last``, the run's
        for p in range(start[i], stop[i]):
            a = agg[indices[p]]
            if a != last:
                if last >= 0:
                    vals[i, q] = total
                last = a
                q = 0
                while q < k and cols[i, q] != a:
                    q += 1
                if q == k:
                    cols[i, k] = a
                    vals[i, k] = 0.0
                    k += 1
                total = vals[i, q]
            total += data[p]
        if last >= 0:
            vals[i, q] = total
        count[i] = k


@numba.njit(cache=True)
def _coarse_factor(agg, count, cols, vals, n_coarse):
    """Banded Cholesky factor of the Galerkin matrix P^T A P = P^T C, summed from C's rows:
    L[I, k] = L_(I, I-k), k <= bandwidth. SPD since A is and P has full rank."""
    bw = 0
    for i in range(agg.size):
        for k in range(count[i]):
            bw = max(bw, abs(agg[i] - cols[i, k]))
    lf = np.zeros((n_coarse, bw + 1))
    for i in range(agg.size):
        ai = agg[i]
        for k in range(count[i]):
            aj = cols[i, k]
            if aj <= ai:
                lf[ai, ai - aj] += vals[i, k]
    for i in range(n_coarse):
        for j in range(max(0, i - bw), i + 1):
            s = lf[i, i - j]
            for k in range(max(0, i - bw), j):
                s -= lf[i, i - k] * lf[j, j - k]
            lf[i, i - j] = math.sqrt(s) if j == i else s / lf[j, 0]
    return lf


@numba.njit(cache=True)
def _coarse_solve(lf, rc):
    """rc = (P^T A P)^-1 rc in place, by the banded factor ``lf``."""
    n_coarse, bw = lf.shape[0], lf.shape[1] - 1
    for i in range(n_coarse):
        s = rc[i]
        for k in range(1, min(bw, i) + 1):
            s -= lf[i, k] * rc[i - k]
        rc[i] = s / lf[i, 0]
    for i in range(n_coarse - 1, -1, -1):
        s = rc[i]
        for k in range(1, min(bw, n_coarse - 1 - i) + 1):
            s -= lf[i + k, k] * rc[i + k]
        rc[i] = s / lf[i, 0]


@numba.njit(cache=True)
def _precondition(dinv, lf, agg, count, cols, vals, r, rc, z):
    """z = D^-1 r + Q (r - A D^-1 r), Q = P (P^T A P)^-1 P^T: Jacobi, then the exact
    coarse correction of the residual Jacobi leaves (A-DEF2 of Tang et al. 2009)."""
    for i in range(r.size):
        z[i] = r[i] * dinv[i]
    rc[:] = 0.0
    for i in range(r.size):
        rc[agg[i]] += r[i]
        for k in range(count[i]):
            rc[cols[i, k]] -= vals[i, k] * z[i]
    _coarse_solve(lf, rc)
    for i in range(r.size):
        z[i] += rc[agg[i]]


@numba.njit(cache=True)
def _dot(a, b):
    """a . b as a plain loop: numba's np.dot calls BLAS, whose threads spin between calls
    and made two runs side by side, in separate processes on two cores, 3x slower each."""
    s = 0.0
    for i in range(a.size):
        s += a[i] * b[i]
    return s


@threaded()
def solve_pcg(start, stop, indices, data, b, xv, tol, max_iter, agg, n_coarse, work):
    """Solve A x = b in place (x holds the warm start; A's rows (start, stop, indices, data)
    as ``assemble_ppe`` lays them out), preconditioned by Jacobi deflated on
    the aggregates ``agg`` (``coarse_aggregates``; ``_precondition``), C = A P's rows in
    ``work`` (``coarse_work``, for at least b.size unknowns). Returns
    (iterations, relative residual); iterations == max_iter + 1 means no convergence.
    Plain loops: numba's array expressions would allocate a temporary per operation."""
    n = b.size
    bnorm = math.sqrt(_dot(b, b))
    if bnorm == 0.0:
        xv[:] = 0.0
        return 0, 0.0
    dinv = np.empty(n)
    for i in range(n):
        dinv[i] = 1.0 / data[start[i]]
    count, cols, vals = work[0][:n], work[1][:n], work[2][:n]
    _coarse_columns(start, stop, indices, data, agg, count, cols, vals)
    lf = _coarse_factor(agg, count, cols, vals, n_coarse)
    rc = np.zeros(n_coarse)
    r = np.empty(n)
    _matvec(start, stop, indices, data, xv, r)
    for i in range(n):
        r[i] = b[i] - r[i]
        rc[agg[i]] += r[i]
    # A-DEF2 starts from x + Q r, whose residual r - A Q r has no coarse part
    _coarse_solve(lf, rc)
    for i in range(n):
        xv[i] += rc[agg[i]]
        s = 0.0
        for k in range(count[i]):
            s += vals[i, k] * rc[cols[i, k]]
        r[i] -= s
    z = np.empty(n)
    _precondition(dinv, lf, agg, count, cols, vals, r, rc, z)
    pdir = z.copy()
    rz = _dot(r, z)
    q = np.empty(n)
    res = math.sqrt(_dot(r, r)) / bnorm
    for it in range(max_iter):
        if res < tol:
            return it, res
        _matvec(start, stop, indices, data, pdir, q)
        alpha = rz / _dot(pdir, q)
        rr = 0.0
        for i in range(n):
            xv[i] += alpha * pdir[i]
            r[i] -= alpha * q[i]
            rr += r[i] * r[i]
        res = math.sqrt(rr) / bnorm
        _precondition(dinv, lf, agg, count, cols, vals, r, rc, z)
        rz_new = _dot(r, z)
        beta = rz_new / rz
        for i in range(n):
            pdir[i] = z[i] + beta * pdir[i]
        rz = rz_new
    if res < tol:
        return max_iter, res
    return max_iter + 1, res
