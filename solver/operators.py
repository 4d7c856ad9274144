"""SPH operators of the paper, one numba loop over the neighbour table each.

Particle kinds: 0 fluid, 1 wall, 2 dummy (see ``particles``). Walls and dummies are at rest.
Each loop runs over the particles on numba's threads (``prange``); an iteration writes only
its own particle's values, so the result is the same, bit for bit, on any number of threads
(tests/test_threads.py). Two threads run the paper's curtain step 1.8-1.9x faster than one
(benchmarks/speed.py). The density, gradient and shifting passes (and the PPE assembly)
read each row in two stages, its offsets gathered and then its kernel values in a loop
that vectorises, blocks of rows a thread (``rows``): the same sums, bit for bit.
"""
import math

import numba
import numpy as np

from .kernel import kernel_dwdr, kernel_w
from .neighbours import row_weight
from .pressure import mirror_jump, wall_axes
from .rows import block_rows, n_blocks, row_buffers, row_dwdr, row_offsets, row_w
from .threads import threaded


@threaded(parallel=True)
def predictor(x, y, u, v, m, n_fluid, table, count, weight, h, kernel, nu, rho0, gravity, dt, us, vs, xs, ys):
    """Prediction step, Eqs (3)-(5): u* = u + (g + nu0 lap u) dt, r* = r + u* dt.

    The laminar viscous term is Eq. (17) with mu = rho0 nu0 and densities rho0 (its
    density factors differ from rho0 by the ~1% the projection allows; nu0 = 1e-6 m2/s
    makes the whole term small). Walls and dummies have u = 0 (no slip). With nu0 = 0 the
    pairs are not read (the term is zero): the step is cheaper by this pass."""
    partial, values = weight  # the arrays themselves (``neighbours.PairWeights``)
    for a in numba.prange(n_fluid):
        weighted = partial[a]
        ax = 0.0
        ay = -gravity
        for k in range(count[a] if nu > 0.0 else 0):
            b = table[a, k]
            dx = x[a] - x[b]
            dy = y[a] - y[b]
            r = math.sqrt(dx * dx + dy * dy)
            if r < 2.0 * h and r > 1e-12:
                f = 2.0 * nu * row_weight(values, a, k, weighted) * m[b] * (1.0 / rho0) * kernel_dwdr(r, h, kernel) / r
                ax += f * (u[a] - u[b])
                ay += f * (v[a] - v[b])
        us[a] = u[a] + ax * dt
        vs[a] = v[a] + ay * dt
        xs[a] = x[a] + us[a] * dt
        ys[a] = y[a] + vs[a] * dt


@threaded(parallel=True)
def summation_density(x, y, m, n_active, table, count, weight, h, kernel, wet, rho, now, x0, y0, rho_now):
    """The summation density, Eq. (12) (self term included), for fluid and wall particles;
    with ``now``, the same pass also sums the density at the positions (x0, y0) of r(t)
    into ``rho_now`` (the mixed source's density error, ``Numerics.source``), over the same
    pairs. A boundary particle counts with its wetness ``wet`` (1 for fluid): a dry wall
    above the waterline must not make the fluid at the wall look deeper than it is. (The
    mixed source's velocity divergence is summed by ``pressure.assemble_ppe``, over the
    pairs it reads already.)"""
    partial, values = weight  # the arrays themselves (``neighbours.PairWeights``)
    w0 = kernel_w(0.0, h, kernel)
    for block in numba.prange(n_blocks(n_active)):
        dx, dy, _, w = row_buffers(table)
        dx0, dy0, _, w_now = row_buffers(table)  # the same at r(t)
        for a in block_rows(block, 0, n_active):
            weighted = partial[a]
            row_offsets(a, x, y, table, count, dx, dy)
            row_w(count[a], dx, dy, h, kernel, w)
            if now:
                row_offsets(a, x0, y0, table, count, dx0, dy0)
                row_w(count[a], dx0, dy0, h, kernel, w_now)
            s = m[a] * w0
            s0 = s
            for k in range(count[a]):
                b = table[a, k]
                mb = row_weight(values, a, k, weighted) * m[b]
                s += wet[b] * mb * w[k]
                if now:
                    s0 += wet[b] * mb * w_now[k]
            rho[a] = s
            if now:
                rho_now[a] = s0


# A continuous surface degree (``surface_degree`` with ramp > 0) counts a neighbour as the
# anchor beside a particle over this interval of density above the anchor's threshold
# (fraction of rho0), and over these distances (in l0: fully within the first, not beyond
# the second; the third layer of a flat surface lies l0 below the second)
ANCHOR_RAMP = 0.01
ANCHOR_REACH = (1.5, 2.5)


@numba.njit(cache=True, inline="always")
def _sees_water(a, table, count, mirrored):
    """Whether a has a neighbour that is not a ``mirrored`` boundary particle."""
    for k in range(count[a]):
        if not mirrored[table[a, k]]:
            return True
    return False


@threaded(parallel=True)
def surface_degree(x, y, rho, n_fluid, table, count, mirrored, loose, anchor, ramp, anchor_ramp, l0, degree):
    """How much each fluid particle is a free-surface (Dirichlet) particle, paper section
    4.2, from 0 (a PPE unknown) to 1. A particle lighter than ``anchor`` is on the surface
    (the top two layers of a flat surface are 33% and 9% light at h = 2 l0); one lighter
    than ``loose`` only beside such a particle, as the third layer (0.8% light) lies beside
    the second. Water deep below the surface that the flow has drawn a little light
    (0.5-1%, beside a wall or a curtain's tip) stays unknown: flagged, it would pull the
    pressure around it to its density's surface value.

    With ``ramp`` = 0 the degree is 0 or 1 and "beside" is anywhere within 2h. With a
    density interval ``ramp`` > 0 it is continuous in the densities and positions, so that
    no particle switches from one kind to the other between two steps: the product of how
    far the particle's density lies below ``loose + ramp`` (over ``ramp``: 1 from ``loose``
    down, as the switch; the third layer beside a wall is only 0.6% light), how far its
    neighbour's lies below ``anchor + anchor_ramp`` (over ``anchor_ramp``) and how near
    that neighbour is (``ANCHOR_REACH``), for the neighbour that gives the most. Boundary particles are
    not rated here.

    A particle that sees no water, only ``mirrored`` boundary particles (spray on a wall's
    face), is on the surface whatever its density: as an unknown its PPE row would be
    empty, the mirrored neighbours going to its right-hand side, and the solve would
    divide by its zero diagonal (the wall at eps 0.5, h = 1.3 l0, l0 = d/20: a particle
    1.67 d up the wall, made 4% light by the wall particles' share of its density)."""
    r_near, r_far = ANCHOR_REACH[0] * l0, ANCHOR_REACH[1] * l0
    for a in numba.prange(n_fluid):
        if rho[a] < anchor or not _sees_water(a, table, count, mirrored):
            degree[a] = 1.0
            continue
        if rho[a] >= loose + ramp:
            degree[a] = 0.0
            continue
        beside = 0.0
        for k in range(count[a]):
            b = table[a, k]
            if b >= n_fluid:
                continue
            if ramp == 0.0:
                if rho[b] < anchor:
                    beside = 1.0
                    break
                continue
            light = min(1.0, (anchor + anchor_ramp - rho[b]) / anchor_ramp)
            if light <= 0.0:
                continue
            dx = x[a] - x[b]
            dy = y[a] - y[b]
            near = min(1.0, max(0.0, (r_far - math.sqrt(dx * dx + dy * dy)) / (r_far - r_near)))
            beside = max(beside, light * near)
        degree[a] = beside if ramp == 0.0 else beside * min(1.0, (loose + ramp - rho[a]) / ramp)


@threaded(parallel=True)
def wall_wetness(y, n_fluid, n_active, table, count, l0, mirror, wet):
    """Wetness of each wall particle from the highest fluid particle beside it: 1 up to
    the free surface (half a spacing above that particle), falling to 0 one spacing
    above it; dummies take their wall particle's."""
    for a in numba.prange(n_fluid, n_active):
        top = -1e300
        for k in range(count[a]):
            b = table[a, k]
            if b < n_fluid and y[b] > top:
                top = y[b]
        wet[a] = min(1.0, max(0.0, (top + 0.5 * l0 - y[a]) / l0 + 0.5))
    for a in numba.prange(n_active, y.size):
        wet[a] = wet[mirror[a]]


@numba.njit(cache=True, inline="always")
def renormalise(mxx, mxy, myx, myy, sx, sy):
    """M^-T (sx, sy) with M_ij = sum_b V_b (r_b - r_a)_i (grad_a W)_j (Bonet & Lok 1999),
    and whether M was well enough conditioned to use (det M > 0.25; else (sx, sy))."""
    det = mxx * myy - mxy * myx
    if det > 0.25:
        return (myy * sx - myx * sy) / det, (-mxy * sx + mxx * sy) / det, True
    return sx, sy, False


@threaded(parallel=True)
def pressure_gradient(x, y, p, m, rho, n_fluid, table, count, weight, h, kernel, corrected, rho0, mirrored, normal,
                      side, curtain, us, vs, neumann, tangent, wet, gx, gy):
    """(grad P / rho)_a for the fluid particles: the paper's symmetric form (14), or with
    ``corrected`` the difference form sum_b V_b (P_b - P_a) grad W renormalised by the
    kernel's first moment (Bonet & Lok 1999), with V_b = m_b/rho0 and divided by rho0.
    It is exact for linear pressure even where the kernel is truncated at the free
    surface, where (14) supplies only about half of the hydrostatic support and the
    summation density understates the water's. A ``mirrored`` boundary neighbour carries
    a's pressure continued by the PPE's boundary condition (``pressure.mirror_jump``)."""
    partial, values = weight  # the arrays themselves (``neighbours.PairWeights``)
    for block in numba.prange(n_blocks(n_fluid)):
        dx, dy, r, dw = row_buffers(table)
        for a in block_rows(block, 0, n_fluid):
            weighted = partial[a]
            pa = p[a] / (rho[a] * rho[a])
            gxa = gx[a]
            gya = gy[a]
            sx = sy = 0.0
            mxx = mxy = myx = myy = 0.0  # the kernel's first moment (``renormalise``)
            row_offsets(a, x, y, table, count, dx, dy)
            row_dwdr(count[a], dx, dy, h, kernel, r, dw)
            for k in range(count[a]):
                b = table[a, k]
                if r[k] < 2.0 * h and r[k] > 1e-12:
                    dwr = dw[k] / r[k]
                    pb = p[b]
                    if mirrored[b]:
                        nx, ny = wall_axes(normal[b, 0], normal[b, 1], side[b], x[a], y[a], curtain)
                        pb = p[a] + mirror_jump(us[a], vs[a], gxa, gya, dx[k], dy[k], nx, ny, neumann, tangent)
                    mb = row_weight(values, a, k, weighted) * m[b]
                    if corrected:
                        vb = wet[b] * mb * (1.0 / rho0)
                        f = vb * (pb - p[a]) * dwr
                        mxx -= vb * dx[k] * dx[k] * dwr
                        mxy -= vb * dx[k] * dy[k] * dwr
                        myx -= vb * dy[k] * dx[k] * dwr
                        myy -= vb * dy[k] * dy[k] * dwr
                    else:
                        f = mb * (pa + pb / (rho[b] * rho[b])) * dwr
                    sx += f * dx[k]
                    sy += f * dy[k]
            if corrected:
                sx, sy, _ = renormalise(mxx, mxy, myx, myy, sx, sy)
                sx /= rho0
                sy /= rho0
            gx[a] = sx
            gy[a] = sy


@threaded(parallel=True)
def corrector(xs, ys, x, y, u, v, us, vs, gx, gy, n_fluid, dt, centred):
    """Correction and position update, Eqs (6)-(8): u(t+1) = u* - dt (grad P / rho)_a with
    the gradient taken at the predicted positions r* = (xs, ys); then
    r(t+1) = r(t) + (u(t) + u(t+1)) dt/2 (Eq. 8, ``centred``) or r(t+1) = r* + dt (u(t+1) - u*),
    the displacement the PPE's density target assumes. ``x, y, u, v`` hold r(t), u(t) on
    entry and r(t+1), u(t+1) on return."""
    for a in numba.prange(n_fluid):
        un = us[a] - dt * gx[a]
        vn = vs[a] - dt * gy[a]
        if centred:
            x[a] += 0.5 * (u[a] + un) * dt
            y[a] += 0.5 * (v[a] + vn) * dt
        else:
            x[a] = xs[a] + (un - us[a]) * dt
            y[a] = ys[a] + (vn - vs[a]) * dt
        u[a] = un
        v[a] = vn


@threaded(parallel=True)
def wall_pressure(x, y, p, gx, gy, n_fluid, walls, side, curtain, table, count, weight, h, kernel, rho0, out):
    """Pressure of wall particles from their fluid neighbours: the Shepard average of
    P_f + grad P_f . (r_w - r_f) with the fluid's pressure gradient (rho0 gx, rho0 gy) of
    this step (Adami et al. 2012 take grad P = rho0 g, which misses the dynamic part);
    zero for a dry wall particle. A curtain's particles (the faces' loads, and so the
    force) average the water their faces bound, weighted by ``pressure.wall_axes``' share
    of the x axis: the water streaming under the tip, fast and low in pressure, is not
    pressing on a face."""
    partial, values = weight  # the arrays themselves (``neighbours.PairWeights``)
    for k in numba.prange(walls.size):
        a = walls[k]
        weighted = partial[a]
        s = 0.0
        ws = 0.0
        for j in range(count[a]):
            b = table[a, j]
            if b >= n_fluid:
                continue
            dx = x[a] - x[b]
            dy = y[a] - y[b]
            w = row_weight(values, a, j, weighted) * kernel_w(math.sqrt(dx * dx + dy * dy), h, kernel)
            if side[a] != 0:
                w *= wall_axes(0.0, 0.0, side[a], x[b], y[b], curtain)[0]
            s += w * (p[b] + rho0 * (gx[b] * dx + gy[b] * dy))
            ws += w
        out[k] = max(s / ws, 0.0) if ws > 0.0 else 0.0


@numba.njit(cache=True, inline="always")
def _beside_surface(a, table, count, n_fluid, surface):
    """Whether a has a free-surface fluid particle among its neighbours."""
    for k in range(count[a]):
        b = table[a, k]
        if b < n_fluid and surface[b]:
            return True
    return False


@threaded(parallel=True)
def shift_particles(x, y, m, n_fluid, table, count, weight, h, kernel, surface, coefficient, rho0):
    """Particle shifting (Lind et al. 2012): r_a -= D grad C_a with C the kernel sum
    sum_b (m_b/rho0) W_ab and D = coefficient * h^2, which moves particles from crowded to
    sparse regions and keeps the distribution regular. Particles on or next to the free
    surface, where grad C points out of the water, are left in place."""
    partial, values = weight  # the arrays themselves (``neighbours.PairWeights``)
    dx_out = np.zeros(n_fluid)
    dy_out = np.zeros(n_fluid)
    diff = coefficient * h * h
    for block in numba.prange(n_blocks(n_fluid)):
        dx, dy, r, dw = row_buffers(table)
        for a in block_rows(block, 0, n_fluid):
            weighted = partial[a]
            if surface[a] or _beside_surface(a, table, count, n_fluid, surface):
                continue
            gx = 0.0
            gy = 0.0
            row_offsets(a, x, y, table, count, dx, dy)
            row_dwdr(count[a], dx, dy, h, kernel, r, dw)
            for k in range(count[a]):
                if r[k] < 2.0 * h and r[k] > 1e-12:
                    f = row_weight(values, a, k, weighted) * m[table[a, k]] * (1.0 / rho0) * dw[k] / r[k]
                    gx += f * dx[k]
                    gy += f * dy[k]
            dx_out[a] = -diff * gx
            dy_out[a] = -diff * gy
    for a in range(n_fluid):
        x[a] += dx_out[a]
        y[a] += dy_out[a]


@threaded(parallel=True)
def filter_surface_velocity(x, y, u, v, m, n_fluid, table, count, weight, h, kernel, surface, strength, rho0):
    """Free-surface velocity filter: u_a += strength (u~_a - u_a) on the free-surface
    particles, with u~_a the value at r_a of the linear field that fits the fluid
    neighbours (their Shepard average, less the renormalised velocity gradient times the
    offset of their centroid). A linear flow, a jet's stretching included, passes
    unchanged; the particle-scale jitter that the free-surface pressure rule leaves
    undamped (its Dirichlet value follows the particle's own density, which gives a
    lone surface particle no restoring force) is relaxed away."""
    partial, values = weight  # the arrays themselves (``neighbours.PairWeights``)
    du = np.zeros(n_fluid)
    dv = np.zeros(n_fluid)
    for block in numba.prange(n_blocks(n_fluid)):
        dx, dy, r, dwdr = row_buffers(table)
        wk = np.empty(table.shape[1])
        for a in block_rows(block, 0, n_fluid):
            if not surface[a]:
                continue
            weighted = partial[a]
            su = sv = sw = 0.0  # the Shepard sums
            rx = ry = 0.0  # the offset of the neighbours' centroid
            gux = guy = gvx = gvy = 0.0  # the velocity gradient
            mxx = mxy = myx = myy = 0.0  # the kernel's first moment (``renormalise``)
            row_offsets(a, x, y, table, count, dx, dy)
            row_dwdr(count[a], dx, dy, h, kernel, r, dwdr)
            row_w(count[a], dx, dy, h, kernel, wk)
            for k in range(count[a]):
                b = table[a, k]
                if b >= n_fluid:
                    continue
                vb = row_weight(values, a, k, weighted) * m[b] * (1.0 / rho0)
                w = vb * wk[k]
                su += w * (u[b] - u[a])
                sv += w * (v[b] - v[a])
                sw += w
                rx -= w * dx[k]
                ry -= w * dy[k]
                if r[k] > 1e-12:
                    dw = vb * dwdr[k] / r[k]
                    gux += (u[b] - u[a]) * dw * dx[k]
                    guy += (u[b] - u[a]) * dw * dy[k]
                    gvx += (v[b] - v[a]) * dw * dx[k]
                    gvy += (v[b] - v[a]) * dw * dy[k]
                    mxx -= dx[k] * dx[k] * dw
                    mxy -= dx[k] * dy[k] * dw
                    myx -= dy[k] * dx[k] * dw
                    myy -= dy[k] * dy[k] * dw
            ux, uy, ok = renormalise(mxx, mxy, myx, myy, gux, guy)
            vx, vy, _ = renormalise(mxx, mxy, myx, myy, gvx, gvy)
            if sw > 0.0 and ok:
                du[a] = strength * (su - ux * rx - uy * ry) / sw
                dv[a] = strength * (sv - vx * rx - vy * ry) / sw
    for a in range(n_fluid):
        u[a] += du[a]
        v[a] += dv[a]
