"""Neighbour table: the cell list finds every pair within 2h, and nothing passes through a
curtain (paper section 5; issue #3)."""
import numpy as np

import solver
from solver.neighbours import build_neighbours
from solver.particles import build_particles
from solver.step import MAX_NEIGHBOURS

D = 0.2


def curtain_particles(immersion):
    scene = solver.Scene(depth=D, wave=None, structure=solver.Curtain(x=1.0, immersion=immersion), length=2.0,
                         fidelity="draft")
    return scene, build_particles(scene)


def neighbour_pairs(scene, p):
    radius = 2.0 * scene.numerics.h_over_l0 * scene.spacing
    table = np.zeros((p.x.size, MAX_NEIGHBOURS), np.int64)
    count, ok = build_neighbours(p.x, p.y, p.side, p.n_active, p.curtain_x, p.curtain_tip, radius, table)
    assert ok
    return radius, {(a, int(b)) for a in range(p.n_active) for b in table[a, :count[a]]}


def test_cell_list_finds_every_pair_within_the_kernel_away_from_the_curtain():
    scene, p = curtain_particles(0.5)
    radius, pairs = neighbour_pairs(scene, p)
    far = np.flatnonzero((np.abs(p.x[:p.n_fluid] - p.curtain_x) > 3 * radius))
    for a in far[::97]:
        r = np.hypot(p.x - p.x[a], p.y - p.y[a])
        brute = set(np.flatnonzero((r < radius) & (np.arange(p.x.size) != a)).tolist())
        assert {b for (i, b) in pairs if i == a} == brute


def test_no_fluid_pair_reaches_through_the_curtain():
    scene, p = curtain_particles(0.5)
    _, pairs = neighbour_pairs(scene, p)
    fluid = p.n_fluid
    across_above, across_below = 0, 0
    for a, b in pairs:
        if a < fluid and b < fluid and (p.x[a] - p.curtain_x) * (p.x[b] - p.curtain_x) < 0:
            y_cross = p.y[a] + (p.y[b] - p.y[a]) * (p.curtain_x - p.x[a]) / (p.x[b] - p.x[a])
            across_above += y_cross > p.curtain_tip
            across_below += y_cross < p.curtain_tip
    assert p.curtain_tip == scene.curtain_tip
    assert across_above == 0
    assert across_below > 20                   # water under the curtain stays one fluid
    # and a fluid particle sees only its own face's wall particles
    for a, b in pairs:
        if a < fluid and p.side[b] != 0:
            assert (p.x[a] - p.curtain_x) * p.side[b] > 0
