"""Probes on synthetic particle sets with known answers: gauge level and run-up waterline."""
import numpy as np
import pytest

from solver.kernel import CUBIC
from solver.probes import _column_heights, lattice_sum, surface_height, waterline_particle

D, L0 = 0.2, 0.01


def lattice(width, depth, x0=0.0):
    """Particles at the cell centres of a square lattice of spacing L0 filling
    [x0, x0 + width] x [0, depth]."""
    xs = x0 + (np.arange(round(width / L0)) + 0.5) * L0
    ys = (np.arange(round(depth / L0)) + 0.5) * L0
    x, y = np.meshgrid(xs, ys, indexing="ij")
    return x.ravel(), y.ravel()


def test_gauge_finds_a_flat_surface_to_a_tenth_of_a_spacing():
    x, y = lattice(0.4, D)
    m = np.full(x.size, 1000.0 * L0 * L0)
    h = 2 * L0
    bulk = lattice_sum(L0, h, CUBIC, m[0], 1000.0)
    level = surface_height(x, y, m, x.size, 0.2, h, CUBIC, 1000.0, bulk, 0.25 * L0)
    assert level == pytest.approx(D, abs=0.1 * L0)


def test_the_volume_reads_each_column_as_the_gauge_does():
    """fluid_volume's columns find their particles in bins of 2h: on a jittered lattice under
    a wave, with columns on bin edges among them, each height equals the gauge's scan to
    the last bit (same particles, same order) and follows the wave to 0.15 l0 (its slopes
    shear the lattice)."""
    x, y = lattice(1.0, D)
    rng = np.random.default_rng(3)
    crest = 0.3 * D / np.cosh((x - 0.5) / 0.15) ** 2
    y = y + crest + rng.uniform(-0.2, 0.2, y.size) * L0  # each column lifted by the wave
    x = x + rng.uniform(-0.2, 0.2, x.size) * L0
    m = np.full(x.size, 1000.0 * L0 * L0)
    h = 2 * L0
    bulk = lattice_sum(L0, h, CUBIC, m[0], 1000.0)
    cols = np.concatenate([np.arange(0.1, 0.9, 0.013), 0.1 + 2 * h * np.arange(1, 10)])
    cols.sort()
    heights = _column_heights(x, y, m, x.size, cols, h, CUBIC, 1000.0, bulk, 0.25 * L0)
    scans = [surface_height(x, y, m, x.size, c, h, CUBIC, 1000.0, bulk, 0.25 * L0) for c in cols]
    assert np.array_equal(heights, scans)
    assert heights == pytest.approx(D + 0.3 * D / np.cosh((cols - 0.5) / 0.15) ** 2, abs=0.15 * L0)


def test_waterline_climbs_a_stretched_sheet_and_ignores_spray():
    face, reach = 0.4, 4 * L0                               # reach: the kernel's support 2h at h = 2 l0
    x, y = lattice(face, D)
    gaps = np.linspace(1.0, 3.5, 20) * L0                   # one particle wide, drawn apart towards its tip
    sheet_y = D - 0.5 * L0 + np.cumsum(gaps)
    spray_y = sheet_y[-1] + reach + 0.5 * L0                # a drop thrown off its tip
    x = np.concatenate([x, np.full(21, face - 0.5 * L0)])
    y = np.concatenate([y, sheet_y, [spray_y]])
    top = waterline_particle(x, y, x.size, face, L0, reach)
    assert y[top] == pytest.approx(sheet_y[-1])
    # the same sheet with its top particle off the face (2 l0) is read to the particle below
    x[-2] = face - 2 * L0
    assert y[waterline_particle(x, y, x.size, face, L0, reach)] == pytest.approx(sheet_y[-2])
    # still water: the top row beside the face
    xs, ys = lattice(face, D)
    top = waterline_particle(xs, ys, xs.size, face, L0, reach)
    assert ys[top] == pytest.approx(D - 0.5 * L0) and xs[top] == pytest.approx(face - 0.5 * L0)
    # no water at the face
    assert waterline_particle(xs, ys, xs.size, face + 10 * L0, L0, reach) == -1


def test_surface_filter_keeps_a_linear_flow_and_damps_jitter():
    """The free-surface velocity filter (solver.operators.filter_surface_velocity) leaves
    a linear velocity field, such as a stretching run-up sheet, exactly as it is and
    relaxes particle-scale noise on the surface layer."""
    from solver.neighbours import build_neighbours, neighbour_table
    from solver.operators import filter_surface_velocity

    x, y = lattice(0.4, D)
    n = x.size
    m = np.full(n, 1000.0 * L0 * L0)
    h = 2 * L0
    table, weight = neighbour_table(n, 2.0)
    count, ok = build_neighbours(x, y, np.zeros(n, np.int8), n, np.inf, np.inf, 0.0, 0.0, 2 * h, table, weight)
    assert ok
    surface = y > D - 2 * L0
    u, v = 0.3 + 2.0 * x - 1.0 * y, -0.1 + 0.5 * x + 3.0 * y          # linear flow, s^-1
    u1, v1 = u.copy(), v.copy()
    filter_surface_velocity(x, y, u1, v1, m, n, table, count, weight, h, CUBIC, surface, 1.0, 1000.0)
    inside = surface & (x > 3 * h) & (x < 0.4 - 3 * h)
    assert np.abs(u1 - u)[inside].max() < 1e-12 and np.abs(v1 - v)[inside].max() < 1e-12
    i, j = np.round(x / L0 - 0.5), np.round(y / L0 - 0.5)
    noise = 0.01 * np.cos(np.pi * i) * np.cos(np.pi * j)                # +-1 cm/s, particle to particle
    un, vn = noise.copy(), np.zeros(n)
    filter_surface_velocity(x, y, un, vn, m, n, table, count, weight, h, CUBIC, surface, 0.5, 1000.0)
    assert np.abs(un[inside]).max() < 0.7 * 0.01                        # 0.64 when written
    assert np.array_equal(un[~surface], noise[~surface])               # the bulk is untouched
