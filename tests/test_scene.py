"""Scene validation: bad input names the field, the value and the valid range."""
import pytest

import solver
from solver.particles import DUMMY, FLUID, WALL, build_particles


def scene(**kw):
    base = dict(depth=0.2, wave=solver.SolitaryWave(0.3), fidelity="draft")
    base.update(kw)
    return solver.Scene(**base)


@pytest.mark.parametrize("kwargs, field", [
    (dict(wave=solver.SolitaryWave(0.3)), None),
    (dict(l0=0.05), "l0"),
    (dict(depth=-1.0), "depth"),
    (dict(fidelity="coarse"), "fidelity"),
    (dict(gauges=(-1.0,)), "gauges[0]"),
    (dict(length=10.0, wave=solver.SolitaryWave(0.3, crest_x=12.0)), "wave.crest_x"),
    (dict(structure=solver.Curtain(x=50.0, immersion=0.5), length=10.0), "structure.x"),
    (dict(structure=solver.Curtain(x=4.0, immersion=0.9), length=10.0, fidelity="draft"), "structure.immersion"),
])
def test_invalid_values_name_their_field(kwargs, field):
    if field is None:
        scene(**kwargs)
        return
    with pytest.raises(ValueError, match=field.replace("[", r"\[").replace("]", r"\]")):
        scene(**kwargs)


def test_wave_and_curtain_ranges():
    with pytest.raises(ValueError, match=r"wave.epsilon = 0.8.*\(0, 0.78\]"):
        solver.SolitaryWave(0.8)
    with pytest.raises(ValueError, match=r"structure.immersion = 1.0"):
        solver.Curtain(x=4.0, immersion=1.0)
    with pytest.raises(ValueError, match="numerics.courant"):
        solver.Numerics(courant=-1.0)
    with pytest.raises(ValueError, match=r"numerics.surface_filter = -1.0.*>= 0"):
        solver.Numerics(surface_filter=-1.0)
    with pytest.raises(ValueError, match=r"numerics.wall_jump = 1.5.*\[0, 1\]"):
        solver.Numerics(wall_jump=1.5)


def test_fidelity_presets_and_override():
    assert scene(fidelity="draft").spacing == pytest.approx(0.2 / 12)
    assert scene(fidelity="paper").spacing == pytest.approx(0.01)
    assert scene(fidelity="fine").spacing == pytest.approx(0.005)
    assert scene(l0=0.0125).spacing == pytest.approx(0.0125)


@pytest.mark.parametrize("fidelity", ["draft", "paper", "fine"])
def test_every_preset_models_the_papers_curtains_as_asked(fidelity):
    """The tip sits on the particle lattice at each of the paper's immersions, so the gap
    under it is d - d_immer exactly (at d/10 the tips of 0.25 and 0.75 moved by l0/2)."""
    for immersion in (0.25, 0.5, 0.75):
        s = scene(fidelity=fidelity, structure=solver.Curtain(x=4.0, immersion=immersion), length=10.0)
        assert s.curtain_tip == pytest.approx(0.2 * (1.0 - immersion), abs=1e-12)


@pytest.mark.parametrize("eps, toe", [(0.3, None), (0.1, 1e-3), (0.6, 1e-3)])
def test_crest_starts_with_the_waves_toe_at_the_wall(eps, toe):
    """The paper's rule (toe 1e-5 d at the wall at t = 0) and a nearer start: the exact
    wave's elevation at the wall is (a little below) the toe, and the flume sized by the
    wave holds its rear tail down to the same level (the crest in the middle)."""
    wave = solver.SolitaryWave(eps) if toe is None else solver.SolitaryWave(eps, toe=toe)
    s = scene(wave=wave, structure=solver.VerticalWall())
    exact = solver.exact_solitary_wave(eps)
    gap = (s.structure_x - s.crest_x) / s.depth
    assert 0.5 * wave.toe < exact.surface([gap])[0] <= wave.toe
    assert s.crest_x == pytest.approx(0.5 * s.flume_length, abs=s.spacing)


@pytest.mark.parametrize("eps, toe", [(0.3, 0.0), (0.3, -1e-3), (0.3, 0.02), (0.05, 0.008)])
def test_a_toe_out_of_range_names_its_field_and_limit(eps, toe):
    with pytest.raises(ValueError, match=r"wave\.toe = .* must lie in \(0, "):
        solver.SolitaryWave(eps, toe=toe)


def test_scene_builds_only_what_it_needs():
    flume = build_particles(scene(length=4.0, wave=solver.SolitaryWave(0.3, crest_x=2.0)))
    assert (flume.side != 0).sum() == 0                      # no curtain particles
    curtain = build_particles(scene(length=4.0, wave=solver.SolitaryWave(0.3, crest_x=1.5),
                                    structure=solver.Curtain(x=3.0, immersion=0.5)))
    assert (curtain.side != 0).sum() > 0
    assert curtain.n_fluid < flume.n_fluid                  # the curtain displaces water
    for p in (flume, curtain):
        assert set(p.kind[: p.n_fluid]) == {FLUID}
        assert set(p.kind[p.n_fluid: p.n_active]) == {WALL}
        assert set(p.kind[p.n_active:]) == {DUMMY}
        assert (p.mirror[p.n_active:] >= p.n_fluid).all() and (p.mirror[p.n_active:] < p.n_active).all()


def test_initial_particles_carry_the_wave():
    s = scene(length=6.0, wave=solver.SolitaryWave(0.3, crest_x=3.0))
    p = build_particles(s)
    fluid = slice(0, p.n_fluid)
    under = abs(p.x[fluid] - 3.01) < 0.011
    top = p.y[fluid][under].max()
    dy = top / (under.sum() - 0.5)
    assert top + 0.5 * dy == pytest.approx(0.2 * 1.3, rel=2e-3)      # column follows the surface
    assert p.u[fluid][under].max() == pytest.approx(0.3045 * (9.81 * 0.2) ** 0.5, rel=0.02)
    assert abs(p.u[fluid][p.x[fluid] < 0.5]).max() < 1e-3 * (9.81 * 0.2) ** 0.5


def test_a_curtain_gap_of_under_two_particles_says_what_would_work():
    """d = 0.2 m, d_immer/d = 0.95 leaves 1 cm under the tip: one particle at paper
    fidelity (refused, naming the immersion and the spacing that would do), two at fine."""
    with pytest.raises(solver.SceneError) as err:
        scene(structure=solver.Curtain(x=4.0, immersion=0.95), length=10.0, fidelity="paper")
    assert err.value.field == "structure.immersion" and err.value.value == 0.95
    assert "use immersion <= 0.9 at this spacing, or l0 <= 0.005 m" in str(err.value)
    fine = scene(structure=solver.Curtain(x=4.0, immersion=0.95), length=10.0, fidelity="fine")
    assert fine.curtain_tip == pytest.approx(2 * fine.spacing)
