"""The predictor, Eqs (3)-(5): gravity plus the laminar viscous term (17), which
approximates nu0 lap u away from walls, and is not evaluated at all at nu0 = 0."""
import numpy as np

import solver
from solver.kernel import CUBIC
from solver.neighbours import build_neighbours, neighbour_table
from solver.operators import predictor
from solver.particles import build_particles

D = 0.2
SCENE = solver.Scene(depth=D, wave=None, structure=None, length=0.6, fidelity="draft")


def _predict(nu, u):
    num, l0 = SCENE.numerics, SCENE.spacing
    h = num.h_over_l0 * l0
    p = build_particles(SCENE)
    table, weight = neighbour_table(p.n_active, num.h_over_l0)
    count, ok = build_neighbours(p.x, p.y, p.side, p.n_active, p.curtain_x, p.curtain_tip, 0.0, 0.0, 2 * h,
                                 table, weight)
    assert ok
    v = np.zeros(p.size)
    us, vs, xs, ys = (np.zeros(p.n_fluid) for _ in range(4))
    dt = 1e-3
    predictor(p.x, p.y, u, v, p.m, p.n_fluid, table, count, weight, h, CUBIC, nu, num.rho0, num.gravity, dt, us, vs, xs,
              ys)
    full = count[:p.n_fluid].max()  # a kernel support filled with fluid: away from walls and the surface
    interior = np.array([np.all(table[a, :count[a]] < p.n_fluid) and count[a] == full for a in range(p.n_fluid)])
    return p, dt, us, vs, xs, ys, interior


def test_the_viscous_term_approximates_nu_lap_u_and_vanishes_without_viscosity():
    p = build_particles(SCENE)
    U, nu = 0.5, 1e-2
    u = np.where(np.arange(p.size) < p.n_fluid, U * (p.y / D) ** 2, 0.0)  # lap u = 2 U / D^2
    p, dt, us, vs, xs, ys, interior = _predict(nu, u)
    assert interior.sum() >= 20
    lap = (us - u[:p.n_fluid]) / (dt * nu)
    np.testing.assert_allclose(lap[interior], 2 * U / D**2, rtol=0.01)
    # nu0 = 0: gravity alone, to the last bit, and the positions follow u*
    p, dt, us, vs, xs, ys, _ = _predict(0.0, u)
    assert np.array_equal(us, u[:p.n_fluid]) and np.array_equal(vs, np.full(p.n_fluid, -9.81 * dt))
    assert np.array_equal(xs, p.x[:p.n_fluid] + us * dt) and np.array_equal(ys, p.y[:p.n_fluid] + vs * dt)
