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
previous pressure and stopped at a relative residual, preconditioned on two levels
(additive): the diagonal-based incomplete Cholesky factorisation (DIC) takes the short
wavelengths, and an exact solve of the Galerkin matrix P^T A P on aggregates (the unknowns
of one neighbour-search cell of side 2h on one side of a curtain, piecewise-constant P) the
long ones, whose slow decay under DIC alone made the iterations grow with resolution
(draft/paper/fine: 7/16/34 iterations per step with DIC, 6/8/9 with both levels, curtain
scene). The coarse matrix is banded in the cells' column-major order (bandwidth ~ two
columns of cells), so its Cholesky factorisation costs ~n_coarse bw^2 and is redone each
step. The DIC factor is block-diagonal over ``DIC_BLOCKS`` fixed ranges of unknowns (slabs
of the flume, the fluid being sorted by cell), swept in parallel, the couplings between
blocks left to the coarse level (paper curtain: 7.8 -> 8.1 iterations per step); their
number does not depend on the thread count, nor does any reduction (serial dot products),
so neither does the solution.
"""
import math

import numba
import numpy as np

from .kernel import kernel_dwdr
from .neighbours import row_weight

DIC_BLOCKS = 8  # diagonal blocks of the incomplete Cholesky factor, swept in parallel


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


@numba.njit(cache=True, parallel=True)
def assemble_ppe(x, y, us, vs, gx, gy, m, rho, mirrored, normal, side, curtain, wet, n_active, table, count, weight,
                 h, kernel, unknown, n_unknown, known, neumann, tangent):
    """CSR matrix (indptr, indices, data) of Eq. (16) over the unknowns, the diagonal first
    in each row, and the right-hand side's boundary terms. ``unknown[a]`` is the row of
    particle a, or -1. A ``mirrored`` neighbour b (a boundary particle) takes row a's
    pressure continued by the Neumann condition dP/dn = (rho0/dt) u* . n of the
    projection along its wall's normal axes and by a's pressure gradient of the step
    before along the wall (``mirror_jump``; ``wall_axes`` masks the axes; neumann = rho0/dt
    and tangent = rho0, or both 0 for the homogeneous condition of the paper's dummies);
    its known part moves to the right-hand side (on tangential axes u* would add a spurious
    (rho0/dt) u_t dx). Other known neighbours (the free surface) contribute A_ab known_b.
    A_ab carries the pair's weight (``neighbours.pair_weight``: below 1 only across a
    curtain's tip band), the same from either end, so the matrix stays symmetric."""
    # one pass over the pairs into rows of room 1 + count[a] (the diagonal and every
    # neighbour), then the rows packed into CSR
    room = np.zeros(n_unknown + 1, np.int64)
    for a in range(n_active):
        if unknown[a] >= 0:
            room[unknown[a] + 1] = count[a] + 1
    for i in range(n_unknown):
        room[i + 1] += room[i]
    loose_indices = np.empty(room[-1], np.int32)
    loose_data = np.empty(room[-1])
    filled = np.zeros(n_unknown, np.int64)
    bc = np.zeros(n_unknown)
    for a in numba.prange(n_active):
        weighted = weight[a, -1] != 0.0
        i = unknown[a]
        if i < 0:
            continue
        start = room[i]
        loose_indices[start] = i
        pos = start + 1
        diag = 0.0
        # the tangent's pressure gradient is the fluid's; a wall unknown (paper walls) has none
        gxa = gx[a] if a < gx.size else 0.0
        gya = gy[a] if a < gy.size else 0.0
        for k in range(count[a]):
            b = table[a, k]
            dx = x[a] - x[b]
            dy = y[a] - y[b]
            r2 = dx * dx + dy * dy
            if not 1e-24 < r2 < 4.0 * h * h:
                continue
            r = math.sqrt(r2)
            rs = rho[a] + rho[b]
            coef = -8.0 * m[a] * row_weight(weight, a, k, weighted) * m[b] * kernel_dwdr(r, h, kernel) / (r * rs * rs)
            if mirrored[b]:
                nx, ny = wall_axes(normal[b, 0], normal[b, 1], side[b], x[a], y[a], curtain)
                bc[i] += wet[b] * coef * mirror_jump(us[a], vs[a], gxa, gya, dx, dy, nx, ny, neumann, tangent)
                continue
            diag += coef
            j = unknown[b]
            if j >= 0:
                loose_indices[pos] = j
                loose_data[pos] = -coef
                pos += 1
            else:
                bc[i] += coef * known[b]
        loose_data[start] = diag
        filled[i] = pos - start
    indptr = np.zeros(n_unknown + 1, np.int64)
    for i in range(n_unknown):
        indptr[i + 1] = indptr[i] + filled[i]
    indices = np.empty(indptr[-1], np.int32)
    data = np.empty(indptr[-1])
    for i in numba.prange(n_unknown):
        for q in range(filled[i]):
            indices[indptr[i] + q] = loose_indices[room[i] + q]
            data[indptr[i] + q] = loose_data[room[i] + q]
    return indptr, indices, data, bc


def surface_penalty(indptr, data, bc, rows, degree, target):
    """Pull the unknowns ``rows`` of surface degree 0 < s < 1 (``operators.surface_degree``)
    towards their surface pressure ``target``: row i gains s/(1 - s) D_i (P_i - target), D_i
    its diagonal, so that it is an unknown at s = 0 and all but a Dirichlet node as s nears
    1. Only the diagonal grows: the matrix stays symmetric positive definite."""
    at = indptr[rows]
    pull = data[at] * degree / (1.0 - degree)
    data[at] += pull
    bc[rows] += pull * target


@numba.njit(cache=True)
def _block_bounds(n, blocks):
    """Row ranges [bounds[k], bounds[k+1]) of the preconditioner's diagonal blocks."""
    bounds = np.empty(blocks + 1, np.int64)
    for k in range(blocks + 1):
        bounds[k] = k * n // blocks
    return bounds


@numba.njit(cache=True, parallel=True)
def _triangles(indptr, indices, data, bounds):
    """The strictly lower and strictly upper parts of a diagonal-first CSR matrix within its
    diagonal blocks (``bounds``), as two CSR matrices (int32 indices, entries in their
    original order), so that each sweep of the preconditioner reads only its half of its
    block, without a branch per entry. Entries coupling two blocks are left to the matrix
    product and the coarse level; each block is then factorised and swept on its own."""
    n = indptr.size - 1
    lp = np.zeros(n + 1, np.int32)
    up = np.zeros(n + 1, np.int32)
    for k in numba.prange(bounds.size - 1):
        lo, hi = bounds[k], bounds[k + 1]
        for i in range(lo, hi):
            nl = 0
            nu = 0
            for p in range(indptr[i] + 1, indptr[i + 1]):
                j = indices[p]
                if lo <= j < i:
                    nl += 1
                elif i < j < hi:
                    nu += 1
            lp[i + 1] = nl
            up[i + 1] = nu
    for i in range(n):
        lp[i + 1] += lp[i]
        up[i + 1] += up[i]
    li = np.empty(lp[n], np.int32)
    ld = np.empty(lp[n])
    ui = np.empty(up[n], np.int32)
    ud = np.empty(up[n])
    for k in numba.prange(bounds.size - 1):
        lo, hi = bounds[k], bounds[k + 1]
        for i in range(lo, hi):
            a = lp[i]
            b = up[i]
            for p in range(indptr[i] + 1, indptr[i + 1]):
                j = indices[p]
                if lo <= j < i:
                    li[a] = j
                    ld[a] = data[p]
                    a += 1
                elif i < j < hi:
                    ui[b] = j
                    ud[b] = data[p]
                    b += 1
    return lp, li, ld, up, ui, ud


@numba.njit(cache=True, parallel=True)
def _dic_factor(indptr, data, up, ui, ud, bounds):
    n = indptr.size - 1
    dinv = np.empty(n)
    dd = np.empty(n)
    for i in range(n):
        dd[i] = data[indptr[i]]
    for k in numba.prange(bounds.size - 1):
        for i in range(bounds[k], bounds[k + 1]):
            dinv[i] = 1.0 / dd[i]
            for p in range(up[i], up[i + 1]):
                dd[ui[p]] -= ud[p] * ud[p] * dinv[i]
    return dinv


@numba.njit(cache=True, parallel=True)
def _dic_apply(lp, li, ld, up, ui, ud, dinv, bounds, r, z):
    """z = M^-1 r with M = (D + L) D^-1 (D + U), block by block."""
    for k in numba.prange(bounds.size - 1):
        lo, hi = bounds[k], bounds[k + 1]
        for i in range(lo, hi):
            s = r[i]
            for p in range(lp[i], lp[i + 1]):
                s -= ld[p] * z[li[p]]
            z[i] = s * dinv[i]
        for i in range(hi - 1, lo - 1, -1):
            s = 0.0
            for p in range(up[i], up[i + 1]):
                s += ud[p] * z[ui[p]]
            z[i] -= s * dinv[i]


@numba.njit(cache=True, parallel=True)
def _matvec(indptr, indices, data, xv, out):
    for i in numba.prange(indptr.size - 1):
        s = 0.0
        for p in range(indptr[i], indptr[i + 1]):
            s += data[p] * xv[indices[p]]
        out[i] = s


@numba.njit(cache=True)
def coarse_aggregates(x, y, curtain_x, size):
    """Aggregate of each unknown at (x, y): its cell of side ``size`` and its side of the
    curtain's plane ``curtain_x`` (inf: none), numbered in column-major cell order so that
    the coarse matrix is banded. Returns (aggregate, number of aggregates)."""
    n = x.size
    if n == 0:
        return np.zeros(0, np.int64), 0
    xmin, ymin = x.min(), y.min()
    ncy = int((y.max() - ymin) / size) + 1
    key = np.empty(n, np.int64)
    for i in range(n):
        key[i] = 2 * (int((x[i] - xmin) / size) * ncy + int((y[i] - ymin) / size)) + (x[i] > curtain_x)
    order = np.argsort(key)
    agg = np.empty(n, np.int64)
    n_coarse = 0
    for q in range(n):
        i = order[q]
        if q > 0 and key[i] != key[order[q - 1]]:
            n_coarse += 1
        agg[i] = n_coarse
    return agg, n_coarse + 1


@numba.njit(cache=True)
def _coarse_factor(indptr, indices, data, agg, n_coarse):
    """Banded Cholesky factor of the Galerkin matrix P^T A P (P: 1 where unknown i is in
    aggregate I): L[I, k] = L_(I, I-k), k <= bandwidth. SPD since A is and P has full rank."""
    bw = 0
    for i in range(indptr.size - 1):
        for p in range(indptr[i], indptr[i + 1]):
            bw = max(bw, abs(agg[i] - agg[indices[p]]))
    lf = np.zeros((n_coarse, bw + 1))
    for i in range(indptr.size - 1):
        ai = agg[i]
        for p in range(indptr[i], indptr[i + 1]):
            aj = agg[indices[p]]
            if aj <= ai:
                lf[ai, ai - aj] += data[p]
    for i in range(n_coarse):
        for j in range(max(0, i - bw), i + 1):
            s = lf[i, i - j]
            for k in range(max(0, i - bw), j):
                s -= lf[i, i - k] * lf[j, j - k]
            lf[i, i - j] = math.sqrt(s) if j == i else s / lf[j, 0]
    return lf


@numba.njit(cache=True)
def _coarse_correct(lf, agg, r, rc, z):
    """z += P (P^T A P)^-1 P^T r, by the banded factor ``lf``; rc is work space."""
    n_coarse, bw = lf.shape[0], lf.shape[1] - 1
    rc[:] = 0.0
    for i in range(r.size):
        rc[agg[i]] += r[i]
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
    for i in range(r.size):
        z[i] += rc[agg[i]]


@numba.njit(cache=True)
def _precondition(lp, li, ld, up, ui, ud, dinv, bounds, lf, agg, r, rc, z):
    """z = M^-1 r, the two levels added: DIC, then the coarse correction."""
    _dic_apply(lp, li, ld, up, ui, ud, dinv, bounds, r, z)
    _coarse_correct(lf, agg, r, rc, z)


@numba.njit(cache=True)
def _dot(a, b):
    """a . b as a plain loop: numba's np.dot calls BLAS, whose threads spin between calls
    and made two runs side by side, in separate processes on two cores, 3x slower each."""
    s = 0.0
    for i in range(a.size):
        s += a[i] * b[i]
    return s


@numba.njit(cache=True)
def solve_pcg(indptr, indices, data, b, xv, tol, max_iter, agg, n_coarse):
    """Solve A x = b in place (x holds the warm start), preconditioned by DIC plus the
    coarse correction on the aggregates ``agg`` (``coarse_aggregates``). Returns
    (iterations, relative residual); iterations == max_iter + 1 means no convergence.
    Plain loops: numba's array expressions would allocate a temporary per operation."""
    n = b.size
    bnorm = math.sqrt(_dot(b, b))
    if bnorm == 0.0:
        xv[:] = 0.0
        return 0, 0.0
    bounds = _block_bounds(n, DIC_BLOCKS)
    lp, li, ld, up, ui, ud = _triangles(indptr, indices, data, bounds)
    dinv = _dic_factor(indptr, data, up, ui, ud, bounds)
    lf = _coarse_factor(indptr, indices, data, agg, n_coarse)
    rc = np.empty(n_coarse)
    r = np.empty(n)
    _matvec(indptr, indices, data, xv, r)
    for i in range(n):
        r[i] = b[i] - r[i]
    z = np.empty(n)
    _precondition(lp, li, ld, up, ui, ud, dinv, bounds, lf, agg, r, rc, z)
    pdir = z.copy()
    rz = _dot(r, z)
    q = np.empty(n)
    res = math.sqrt(_dot(r, r)) / bnorm
    for it in range(max_iter):
        if res < tol:
            return it, res
        _matvec(indptr, indices, data, pdir, q)
        alpha = rz / _dot(pdir, q)
        rr = 0.0
        for i in range(n):
            xv[i] += alpha * pdir[i]
            r[i] -= alpha * q[i]
            rr += r[i] * r[i]
        res = math.sqrt(rr) / bnorm
        _precondition(lp, li, ld, up, ui, ud, dinv, bounds, lf, agg, r, rc, z)
        rz_new = _dot(r, z)
        beta = rz_new / rz
        for i in range(n):
            pdir[i] = z[i] + beta * pdir[i]
        rz = rz_new
    if res < tol:
        return max_iter, res
    return max_iter + 1, res
