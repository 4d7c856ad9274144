"""The pressure Poisson equation (paper Eqs 10, 16) on a disordered particle set around a
curtain (its tip band's weighted pairs included): the matrix is symmetric positive definite, the preconditioned CG agrees with a direct sparse
solve (and its iterations do not grow with resolution), the corrected pressure gradient
is exact for a linear field, and a curtain's Neumann condition holds back only the water
that its faces and underside bound."""
import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

import solver
from solver.kernel import CUBIC, KERNELS, kernel_dwdr
from solver.neighbours import build_neighbours, neighbour_table
from solver.operators import ANCHOR_RAMP, pressure_gradient, summation_density, surface_degree
from solver.particles import FLUID, build_particles
from solver.pressure import assemble_ppe, coarse_aggregates, coarse_work, ppe_work, solve_pcg

D = 0.2


@pytest.fixture(scope="module", params=list(KERNELS))
def disordered(request):
    """A 1 m tank of still water at draft with a curtain half-way down at its middle, the
    fluid shaken by up to 0.2 l0, and the fields the PPE is assembled from (densities,
    surface flags, unknowns, the tip band's pair weights), with each kernel."""
    scene = solver.Scene(depth=D, wave=None, structure=solver.Curtain(0.5, 0.5), length=1.0, fidelity="draft",
                         numerics=solver.Numerics(kernel=request.param))
    num, l0 = scene.numerics, scene.spacing
    h = num.h_over_l0 * l0
    kern = num.kernel_kind
    p = build_particles(scene)
    rng = np.random.default_rng(7)
    x, y = p.x.copy(), p.y.copy()
    x[:p.n_fluid] += rng.uniform(-0.2, 0.2, p.n_fluid) * l0
    y[:p.n_fluid] += rng.uniform(-0.2, 0.2, p.n_fluid) * l0
    table, weight = neighbour_table(p.n_active, num.h_over_l0)
    count, ok = build_neighbours(x, y, p.side, p.n_active, p.curtain_x, p.curtain_tip, num.tip_band * l0,
                                 num.tip_crossing * l0, 2 * h, table, weight)
    assert ok
    mirrored = p.kind != FLUID
    wet = np.ones(p.size)
    rho = np.full(p.size, num.rho0)
    summation_density(x, y, p.m, p.n_active, table, count, weight, h, kern, wet, rho, False, x, y, rho)
    surface = rho[:p.n_active] < (1 - num.surface_threshold) * num.rho0
    surface[p.n_fluid:] = True
    interior = np.flatnonzero(~surface)
    unknown = np.full(p.size, -1, np.int64)
    unknown[interior] = np.arange(interior.size)
    assert np.any((weight.values > 0) & (weight.values < 1))
    return dict(scene=scene, p=p, x=x, y=y, table=table, count=count, weight=weight, rho=rho, mirrored=mirrored,
                wet=wet, h=h, kernel=kern, interior=interior, unknown=unknown)


def ppe_matrix(s, dt=1e-3, velocity=None, div=None):
    """The PPE of the state ``s`` at u* = ``velocity`` (still water's -g dt by default),
    its divergence summed into ``div`` when given."""
    p, num = s["p"], s["scene"].numerics
    gx = np.zeros(p.n_fluid)
    gy = np.full(p.n_fluid, -num.gravity)
    us, vs = velocity if velocity is not None else (np.zeros(p.size), np.full(p.size, -num.gravity * dt))
    known = num.rho0 * num.gravity * np.clip(D - s["y"], 0, None)
    start, stop, indices, data, bc = assemble_ppe(
        s["x"], s["y"], us, vs, gx, gy, p.m, s["rho"], s["mirrored"], p.normal, p.side, p.curtain, s["wet"],
        p.n_active, s["table"], s["count"], s["weight"], s["h"], s["kernel"], s["unknown"], s["interior"].size, known,
        num.rho0 / dt, num.rho0, ppe_work(s["interior"].size + int(s["count"].sum())), num.rho0,
        np.zeros(0) if div is None else div)
    n = s["interior"].size
    row_of = np.repeat(np.arange(n), stop - start)  # each entry's row (rows have room between them)
    entries = np.concatenate([np.arange(a, b) for a, b in zip(start, stop)])
    matrix = sp.csr_matrix((data[entries], (row_of, indices[entries])), shape=(n, n))
    return matrix, (start, stop, indices, data), bc


def test_ppe_matrix_is_symmetric_positive_definite(disordered):
    a, *_ = ppe_matrix(disordered)
    assert a.shape[0] > 200
    asym = abs(a - a.T).max()
    assert asym <= 1e-12 * abs(a).max()
    eig_min = spla.eigsh(a, k=1, which="SA", return_eigenvectors=False, tol=1e-8, maxiter=20000)[0]
    assert eig_min > 0.0
    dense = a.toarray()
    np.linalg.cholesky(dense)                      # raises unless positive definite


def test_pcg_agrees_with_a_direct_sparse_solve(disordered):
    a, rows, bc = ppe_matrix(disordered)
    rng = np.random.default_rng(3)
    b = bc + rng.normal(size=bc.size) * np.abs(bc).max()
    x = np.zeros(b.size)
    s = disordered
    interior = s["interior"]
    agg, n_coarse = coarse_aggregates(s["x"][interior], s["y"][interior], s["p"].curtain_x, 2 * s["h"])
    its, res = solve_pcg(*rows, b, x, 1e-12, 5000, agg, n_coarse, coarse_work(b.size))
    assert its <= 5000 and res < 1e-12
    exact = spla.spsolve(a.tocsc(), b)
    assert np.max(np.abs(x - exact)) <= 1e-9 * np.max(np.abs(exact))


def lattice_poisson(n):
    """5-point Laplacian on an n x n lattice of spacing 1/n, Dirichlet (0) on the top row's
    far side and Neumann elsewhere, as a diagonal-first CSR matrix; and the lattice points."""
    idx = np.arange(n * n).reshape(n, n)        # idx[i, j]: column i, row j
    indptr, indices, data = [0], [], []
    for i in range(n):
        for j in range(n):
            nb = [idx[i + di, j + dj] for di, dj in ((-1, 0), (1, 0), (0, -1), (0, 1))
                  if 0 <= i + di < n and 0 <= j + dj < n]
            diag = len(nb) + (2.0 if j == n - 1 else 0.0)     # the surface above the top row
            indices += [idx[i, j]] + nb
            data += [diag] + [-1.0] * len(nb)
            indptr.append(len(indices))
    xs, ys = np.meshgrid((np.arange(n) + 0.5) / n, (np.arange(n) + 0.5) / n, indexing="ij")
    return (np.array(indptr, np.int64), np.array(indices, np.int32), np.array(data), xs.ravel(), ys.ravel())


def test_pcg_iterations_do_not_grow_with_resolution():
    """The coarse level (aggregates of 4 x 4 spacings) keeps the iterations of a cold solve
    flat as the lattice is refined four times over (35, 37, 37 to 1e-8; Jacobi with
    a single aggregate, one level: 148, 300, 601)."""
    iterations = []
    for n in (32, 64, 128):
        indptr, indices, data, x, y = lattice_poisson(n)
        b = np.sin(3.0 * x) * np.cos(2.0 * y) / n**2
        agg, n_coarse = coarse_aggregates(x, y, np.inf, 4.0 / n)
        assert n_coarse == (n // 4) ** 2
        its, res = solve_pcg(indptr[:-1], indptr[1:], indices, data, b, np.zeros(b.size), 1e-8, 2000, agg, n_coarse,
                             coarse_work(b.size))
        assert res < 1e-8
        iterations.append(its)
    assert max(iterations) <= 1.5 * min(iterations), iterations


def test_corrected_gradient_is_exact_for_a_linear_pressure(disordered):
    """Away from walls, the renormalised difference gradient reproduces grad P of a linear
    field on shaken particles, the truncated kernel at the free surface included."""
    s = disordered
    p, num = s["p"], s["scene"].numerics
    b, c = 1234.5, -9810.0
    pressure = 500.0 + b * s["x"] + c * s["y"]
    gx, gy = np.zeros(p.n_fluid), np.zeros(p.n_fluid)
    none = np.zeros(p.size, bool)
    zero = np.zeros(p.size)
    pressure_gradient(s["x"], s["y"], pressure, p.m, s["rho"], p.n_fluid, s["table"], s["count"], s["weight"], s["h"],
                      s["kernel"], True, num.rho0, none, p.normal, p.side, p.curtain, zero, zero, 0.0, 0.0,
                      np.ones(p.size), gx, gy)
    fluid = np.arange(p.n_fluid)
    only_fluid = np.array([np.all(s["table"][a, :s["count"][a]] < p.n_fluid) for a in fluid])
    assert only_fluid.sum() > 50 and (s["y"][fluid[only_fluid]] > D - 2 * s["scene"].spacing).any()
    np.testing.assert_allclose(gx[only_fluid] * num.rho0, b, rtol=1e-9)
    np.testing.assert_allclose(gy[only_fluid] * num.rho0, c, rtol=1e-9)
    # the paper's symmetric form (14) is not exact there: the check can fail
    sx, sy = np.zeros(p.n_fluid), np.zeros(p.n_fluid)
    pressure_gradient(s["x"], s["y"], pressure, p.m, s["rho"], p.n_fluid, s["table"], s["count"], s["weight"], s["h"],
                      s["kernel"], False, num.rho0, none, p.normal, p.side, p.curtain, zero, zero, 0.0, 0.0,
                      np.ones(p.size), sx, sy)
    assert np.max(np.abs(sy[only_fluid] * num.rho0 - c)) > 0.01 * abs(c)


def test_the_assembly_sums_the_divergence_of_a_linear_flow(disordered):
    """The mixed source's divergence, summed by ``assemble_ppe`` over the pairs of each
    unknown row: pair by pair here (numpy over the same table) it is
    sum_b (m_b/rho0)(u*_b - u*_a) . grad_a W_ab without the mirrored wall particles; for
    u* = (A x, B y) on the shaken particles it reads A + B where a row sees water only
    (the kernel's first moment about 1 there; not exact, unlike the renormalised
    gradient); the rows that are not unknowns are left as they were."""
    s = disordered
    p, num = s["p"], s["scene"].numerics
    A, B = 0.8, -0.3
    velocity = (A * s["x"], B * s["y"])
    div = np.full(p.n_active, np.nan)
    ppe_matrix(s, velocity=velocity, div=div)
    interior = s["interior"]
    assert np.isnan(np.delete(div, interior)).all()
    table, count, x, y = s["table"], s["count"], s["x"], s["y"]
    rows = np.repeat(interior, count[interior])
    cols = np.concatenate([table[a, :count[a]] for a in interior])
    weights = np.concatenate([s["weight"].values[a, :count[a]] if s["weight"].partial[a] else np.ones(count[a])
                              for a in interior])
    dx, dy = x[rows] - x[cols], y[rows] - y[cols]
    r = np.hypot(dx, dy)
    dwdr = np.array([kernel_dwdr(rk, s["h"], s["kernel"]) for rk in r])
    term = np.where(s["mirrored"][cols], 0.0, weights * p.m[cols] / num.rho0 * dwdr / r
                    * ((velocity[0][cols] - velocity[0][rows]) * dx + (velocity[1][cols] - velocity[1][rows]) * dy))
    expected = np.bincount(np.searchsorted(interior, rows), term, interior.size)
    np.testing.assert_allclose(div[interior], expected, rtol=1e-12, atol=1e-12 * (abs(A) + abs(B)))
    only_fluid = np.array([np.all(table[a, :count[a]] < p.n_fluid) and s["rho"][a] > 0.999 * num.rho0
                           for a in interior])
    assert only_fluid.sum() > 50
    ratio = div[interior[only_fluid]] / (A + B)
    # shaken by 0.2 l0 the rows' moments scatter: each within 11-13% of 1, their mean within 0.4%
    assert abs(ratio.mean() - 1.0) < 0.01 and np.abs(ratio - 1.0).max() < 0.2


def test_curtain_walls_hold_back_only_the_water_they_bound(disordered):
    """Water streaming at U past a curtain in hydrostatic pressure: the projection's Neumann
    condition dP/dn = rho0 u*.n/dt must stop the flow into the seaward face (fluid beside
    it feels ~rho0 U/dt) but not the flow passing under the tip (below it, and at the
    corner, grad P stays hydrostatic). Taking each face particle's own x axis from every
    side pushed the water under the tip back by a share of rho0 U/dt each step, a drag
    that grew as the step shrank (Kt 0.63 -> 0.44 from Courant 0.2 to 0.025, d/10)."""
    s = disordered
    p, num = s["p"], s["scene"].numerics
    dt, speed, g = 1e-3, 0.3, num.gravity
    x, y, h = s["x"], s["y"], s["h"]
    pressure = num.rho0 * g * (D - y)
    us, vs = np.full(p.size, speed), np.full(p.size, -g * dt)
    gx, gy = np.zeros(p.n_fluid), np.full(p.n_fluid, -g)
    pressure_gradient(x, y, pressure, p.m, s["rho"], p.n_fluid, s["table"], s["count"], s["weight"], h,
                      s["kernel"], True, num.rho0, s["mirrored"], p.normal, p.side, p.curtain, us, vs, num.rho0 / dt,
                      num.rho0, s["wet"], gx, gy)
    fluid = np.arange(p.n_fluid)
    sees_curtain = np.array([np.any(p.side[s["table"][a, :s["count"][a]]] != 0) for a in fluid])
    clear_of_ends = (x[fluid] > 2 * h) & (x[fluid] < 1.0 - 2 * h)
    below = sees_curtain & clear_of_ends & (y[fluid] < p.curtain_tip - p.spacing / 2)  # under wall_axes' ramp
    next_to_face = (x[fluid] < p.curtain_x) & (x[fluid] > p.curtain_x - 1.2 * h)  # the first column
    beside = sees_curtain & (y[fluid] > p.curtain_tip + h / 2) & next_to_face
    assert below.sum() > 20 and beside.sum() >= 5
    stop = speed / dt  # the deceleration that halts the stream in one step
    np.testing.assert_allclose(gx[below], 0.0, atol=1e-6 * stop)
    np.testing.assert_allclose(gy[below], -g, rtol=1e-6)
    assert np.all(gx[beside] > 0.05 * stop)


@pytest.mark.parametrize("ramp", [0.0, 0.002])
def test_free_surface_flags_the_top_three_layers_and_not_light_water_deep_down(ramp):
    """operators.surface_degree: on a still lattice the top three layers are Dirichlet
    particles (33%, 9% and 0.8% light); a particle deep down drawn 1% light stays an
    unknown, as the density test alone (surface_anchor = surface_threshold) would not;
    with a ramp as with the switch."""
    scene = solver.Scene(depth=D, wave=None, length=1.0, fidelity="draft")
    num, l0 = scene.numerics, scene.spacing
    h = num.h_over_l0 * l0
    p = build_particles(scene)
    table, weight = neighbour_table(p.n_active, num.h_over_l0)
    count, ok = build_neighbours(p.x, p.y, p.side, p.n_active, p.curtain_x, p.curtain_tip, 0.0, 0.0, 2 * h, table, weight)
    rho = np.full(p.size, num.rho0)
    summation_density(p.x, p.y, p.m, p.n_active, table, count, weight, h, CUBIC, np.ones(p.size), rho, False, p.x, p.y,
                      rho)
    loose, anchor = (1 - num.surface_threshold) * num.rho0, (1 - num.surface_anchor) * num.rho0
    degree = np.zeros(p.n_fluid)

    def flags(anchor_level):
        surface_degree(p.x, p.y, rho, p.n_fluid, table, count, p.kind != FLUID, loose, anchor_level, ramp * num.rho0,
                       ANCHOR_RAMP * num.rho0, l0, degree)
        return degree
    fluid_y = p.y[:p.n_fluid]
    np.testing.assert_array_equal(flags(anchor), np.where(fluid_y > D - 3 * l0, 1.0, 0.0))
    deep = int(np.argmin(np.abs(p.x[:p.n_fluid] - 0.5) + np.abs(fluid_y - 0.3 * D)))
    rho[deep] = 0.99 * num.rho0
    assert flags(anchor)[deep] == 0.0
    assert flags(loose)[deep] == 1.0


def test_spray_that_sees_only_the_wall_is_a_surface_particle():
    """operators.surface_degree: a particle on a wall's face with no water within 2h is a
    Dirichlet particle even at the bulk's density (the wall particles count in it): as an
    unknown its PPE row would hold no coefficient, its wall neighbours going to the
    right-hand side, and the PCG would divide by its zero diagonal."""
    scene = solver.Scene(depth=D, wave=None, length=1.0, fidelity="draft")
    num, l0 = scene.numerics, scene.spacing
    h = num.h_over_l0 * l0
    p = build_particles(scene)
    fluid_x, fluid_y = p.x[:p.n_fluid], p.y[:p.n_fluid]
    spray = int(np.argmin(fluid_x - 10.0 * fluid_y))   # the top particle beside the left wall
    y = p.y.copy()
    y[spray] += 3.0 * h                                  # thrown up the wall's face
    table, weight = neighbour_table(p.n_active, num.h_over_l0)
    count, ok = build_neighbours(p.x, y, p.side, p.n_active, p.curtain_x, p.curtain_tip, 0.0, 0.0, 2 * h, table,
                                 weight)
    mirrored = p.kind != FLUID
    assert count[spray] > 0 and mirrored[table[spray, :count[spray]]].all()
    rho = np.full(p.size, num.rho0)
    loose, anchor = (1 - num.surface_threshold) * num.rho0, (1 - num.surface_anchor) * num.rho0
    degree = np.zeros(p.n_fluid)
    surface_degree(p.x, y, rho, p.n_fluid, table, count, mirrored, loose, anchor, num.surface_ramp * num.rho0,
                   ANCHOR_RAMP * num.rho0, l0, degree)
    assert degree[spray] == 1.0
    assert degree[(fluid_y < D - 3 * l0)].max() == 0.0


def test_a_particle_becomes_a_surface_particle_by_degrees_with_its_density():
    """With a ramp the surface degree of a third-layer particle follows its density
    linearly from 0 a ramp above (1 - surface_threshold) rho0 to 1 at it, where the switch
    jumps from 0 to 1; and it fades as its light neighbour moves away."""
    scene = solver.Scene(depth=D, wave=None, length=1.0, fidelity="draft")
    num, l0 = scene.numerics, scene.spacing
    p = build_particles(scene)
    h = num.h_over_l0 * l0
    table, weight = neighbour_table(p.n_active, num.h_over_l0)
    count, ok = build_neighbours(p.x, p.y, p.side, p.n_active, p.curtain_x, p.curtain_tip, 0.0, 0.0, 2 * h, table, weight)
    fluid_y = p.y[:p.n_fluid]
    third = int(np.argmin(np.abs(p.x[:p.n_fluid] - 0.5) + np.abs(fluid_y - (D - 2.5 * l0))))
    loose, anchor = (1 - num.surface_threshold) * num.rho0, (1 - num.surface_anchor) * num.rho0
    ramp = num.surface_ramp * num.rho0
    degree = np.zeros(p.n_fluid)
    rho = np.full(p.size, num.rho0)
    rho[:p.n_fluid][fluid_y > D - 2 * l0] = 0.9 * num.rho0          # the two top layers: anchors
    for step_ramp in (ramp, 0.0):
        for frac in (-0.5, 0.25, 0.5, 0.75, 1.5):
            rho[third] = loose + ramp - frac * ramp
            surface_degree(p.x, p.y, rho, p.n_fluid, table, count, p.kind != FLUID, loose, anchor, step_ramp,
                           ANCHOR_RAMP * num.rho0, l0, degree)
            want = min(1.0, max(0.0, frac)) if step_ramp > 0.0 else float(frac > 1.0)
            assert degree[third] == pytest.approx(want, abs=1e-9)
    # its neighbours above drift away: 1.5 l0 still counts fully, 2 l0 half, 2.5 l0 not at all
    rho[third] = loose - ramp
    for lift, expected in ((0.5, 1.0), (1.0, 0.5), (1.5, 0.0)):
        y = p.y.copy()
        y[:p.n_fluid][fluid_y > D - 2 * l0] += lift * l0
        surface_degree(p.x, y, rho, p.n_fluid, table, count, p.kind != FLUID, loose, anchor, ramp, ANCHOR_RAMP * num.rho0,
                       l0, degree)
        assert degree[third] == pytest.approx(expected, abs=1e-9)
