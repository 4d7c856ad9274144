"""Neighbour table: the cell list finds every pair within 2h, and nothing passes through a
curtain (paper section 5; issue #3)."""
from dataclasses import replace

import numpy as np

import solver
from solver.neighbours import build_neighbours, neighbour_table, pair_weight
from solver.particles import build_particles
from solver.step import ISPHState

D = 0.2


def curtain_particles(immersion):
    scene = solver.Scene(depth=D, wave=None, structure=solver.Curtain(x=1.0, immersion=immersion), length=2.0,
                         fidelity="draft")
    return scene, build_particles(scene)


def neighbour_pairs(scene, p, band=None):
    """The neighbour pairs (a, b) and their weights as the operators read them
    (``row_weight``: a row without a weight below 1 reads 1), with the scene's tip band or
    ``band`` (m)."""
    radius = 2.0 * scene.numerics.h_over_l0 * scene.spacing
    band = scene.numerics.tip_band * scene.spacing if band is None else band
    table, weight = neighbour_table(p.x.size, scene.numerics.h_over_l0)
    count, ok = build_neighbours(p.x, p.y, p.side, p.n_active, p.curtain_x, p.curtain_tip, band,
                                 scene.numerics.tip_crossing * scene.spacing, radius, table, weight)
    assert ok
    return radius, {(a, int(table[a, k])): weight.values[a, k] if weight.partial[a] else 1.0
                    for a in range(p.n_active) for k in range(count[a])}


def test_cell_list_finds_every_pair_within_the_kernel_away_from_the_curtain():
    scene, p = curtain_particles(0.5)
    radius, pairs = neighbour_pairs(scene, p)
    far = np.flatnonzero((np.abs(p.x[:p.n_fluid] - p.curtain_x) > 3 * radius))
    for a in far[::97]:
        r = np.hypot(p.x - p.x[a], p.y - p.y[a])
        brute = set(np.flatnonzero((r < radius) & (np.arange(p.x.size) != a)).tolist())
        assert {b for (i, b) in pairs if i == a} == brute


def test_every_row_holds_exactly_its_pairs_within_reach_at_their_weights_in_disordered_water():
    """Each row, near the curtain (weighed pair by pair) or away from it (taken at weight 1
    without weighing), holds every particle within the kernel's reach at the weight
    ``pair_weight`` gives it, and nothing else, in water shaken off its lattice."""
    scene, p = curtain_particles(0.5)
    l0, nf = scene.spacing, p.n_fluid
    rng = np.random.default_rng(11)
    x, y = p.x.copy(), p.y.copy()
    x[:nf] += rng.uniform(-0.3, 0.3, nf) * l0
    y[:nf] += rng.uniform(-0.3, 0.3, nf) * l0
    shaken = replace(p, x=x, y=y)
    radius, pairs = neighbour_pairs(scene, shaken)
    num = scene.numerics
    rows = {}
    for (a, b), w in pairs.items():
        rows.setdefault(a, {})[b] = w
    near_curtain = 0
    for a in range(p.n_active):
        r2 = (x - x[a]) ** 2 + (y - y[a]) ** 2
        expected = {}
        for b in np.flatnonzero(r2 < radius * radius):
            w = pair_weight(x[a], y[a], p.side[a], x[b], y[b], p.side[b], p.curtain_x, p.curtain_tip,
                            num.tip_band * l0, num.tip_crossing * l0, np.inf)
            if b != a and w > 0.0:
                expected[int(b)] = w
        assert rows.get(a, {}) == expected, a
        near_curtain += abs(x[a] - p.curtain_x) < radius
    assert near_curtain > 100  # rows weighed pair by pair were among them


def crossing_heights(p, pairs):
    """Height above the tip at which each fluid pair's line crosses the curtain's plane,
    and the pair's weight, for the pairs that cross it."""
    out = []
    for (a, b), w in pairs.items():
        if a < p.n_fluid and b < p.n_fluid and (p.x[a] - p.curtain_x) * (p.x[b] - p.curtain_x) < 0:
            y_cross = p.y[a] + (p.y[b] - p.y[a]) * (p.curtain_x - p.x[a]) / (p.x[b] - p.x[a])
            out.append((y_cross - p.curtain_tip, w))
    return np.array(out)


def test_no_fluid_pair_reaches_through_the_curtain_above_the_tip_band():
    scene, p = curtain_particles(0.5)
    assert p.curtain_tip == scene.curtain_tip
    band = scene.numerics.tip_band * scene.spacing
    above, w = crossing_heights(p, neighbour_pairs(scene, p)[1]).T
    assert np.all(above < band)
    assert np.sum(above < 0) > 20                   # water under the curtain stays one fluid
    assert np.all(w[above < 0] == 1.0)
    # through the band the weight falls linearly from 1 at the tip to 0 at tip + band
    faded = above >= 0
    assert np.sum(faded) > 20
    np.testing.assert_allclose(w[faded], 1.0 - above[faded] / band, atol=1e-12)
    # with no band, the cut is sharp at the tip
    above0, w0 = crossing_heights(p, neighbour_pairs(scene, p, band=0.0)[1]).T
    assert np.all(above0 < 0) and np.all(w0 == 1.0)
    # and a fluid particle beside the curtain sees only its own face's wall particles (under
    # the tip, the other face's within tip_crossing / 2 of the plane)
    reach = 0.5 * scene.numerics.tip_crossing * scene.spacing * (1.0 + 1e-9)
    for a, b in neighbour_pairs(scene, p)[1]:
        if a < p.n_fluid and p.side[b] != 0:
            assert (p.x[a] - p.curtain_x) * p.side[b] > (0.0 if p.y[a] > p.curtain_tip else -reach)


def test_water_under_the_tip_hands_over_from_one_face_to_the_other_across_the_plane():
    """Water passing under the tip sees the seaward group of curtain particles on the
    seaward side of the plane and the lee group beyond it, handed over linearly within
    tip_crossing / 2 of the plane, the two shares adding to 1; a switch when 0."""
    scene, p = curtain_particles(0.5)
    l0 = scene.spacing
    crossing = scene.numerics.tip_crossing * l0
    under = np.flatnonzero((np.abs(p.x[:p.n_fluid] - p.curtain_x) < 2 * l0) & (p.y[:p.n_fluid] < p.curtain_tip))
    x = p.x.copy()
    x[under] = p.curtain_x + np.random.default_rng(3).uniform(-1.0, 1.0, under.size) * l0
    moved = replace(p, x=x)
    pairs = neighbour_pairs(scene, moved)[1]
    tested = 0
    for a in under:
        offset = x[a] - p.curtain_x
        for side in (-1, 1):
            group = [pairs[(a, b)] for b in np.flatnonzero(p.side == side) if (a, b) in pairs]
            expected = np.clip(0.5 + offset * side / crossing, 0.0, 1.0)
            assert len(group) == 0 if expected == 0.0 else np.allclose(group, expected, atol=1e-12)
            tested += 0.0 < expected < 1.0
    assert tested > 5
    switched = neighbour_pairs(replace(scene, numerics=replace(scene.numerics, tip_crossing=0.0)), moved)[1]
    for (a, b), w in switched.items():
        if a in under and p.side[b] != 0:
            assert w == 1.0 and (x[a] - p.curtain_x) * p.side[b] > 0


def test_water_under_the_tip_counts_the_curtains_body_once():
    """Each face's dummies reach past the curtain's body into the other face's water, which
    the water under the tip sees too: with ``curtain_dummies = "all"`` that water's
    summation density counts both (up to 2.8% above rho0 on still water's initial lattice
    at d_immer/d = 0.75, draft); with "behind" a dummy outside the body counts only where
    the body stands between it and the particle, and the lattice reads rho0 there as in
    the bulk."""
    def densities(setting):
        scene = solver.Scene(depth=D, wave=None, structure=solver.Curtain(x=1.0, immersion=0.75), length=2.0,
                             fidelity="draft", numerics=solver.Numerics(curtain_dummies=setting))
        p = build_particles(scene)
        state = ISPHState(p, scene.numerics, scene.spacing)
        state.advance(1e-9)  # one step that moves nothing: the summation density of the lattice
        l0, nf = scene.spacing, p.n_fluid
        x, y = state.x[:nf], state.y[:nf]  # the step sorted the fluid particles
        near = (np.abs(x - p.curtain_x) < 2.5 * l0) & (np.abs(y - p.curtain_tip) < 3 * l0)
        bulk = (np.abs(x - p.curtain_x) > 8 * l0) & (y > 3 * l0) & (y < D - 4 * l0)
        assert near.sum() >= 10
        return state.rho[:nf][near] / 1000.0, state.rho[:nf][bulk] / 1000.0

    near, bulk = densities("behind")
    np.testing.assert_allclose(bulk, 1.0, atol=1e-4)
    np.testing.assert_allclose(near, 1.0, atol=2e-4)
    near, _ = densities("all")
    assert near.max() > 1.02 and near.mean() > 1.003
