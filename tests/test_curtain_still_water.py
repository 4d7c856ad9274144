"""Still water around a curtain (issue #11, check 1, at draft): each face carries the
hydrostatic thrust of its wetted depth, steadily from one step to the next, and the net
force is nil. With a sharp cut between the faces at the tip (``Numerics(tip_band=0)``) a
pair beside the tip flickers in and out of view and each face's thrust jumps by ~40% of
its value from step to step: the check fails there."""
import numpy as np
import pytest

import solver
from solver.particles import LEE_FACE, SEAWARD_FACE, WALL, build_particles
from solver.step import ISPHState

D, G, RHO = 0.2, 9.81, 1000.0
TAU = np.sqrt(D / G)


def still_faces(structure, numerics, duration=20 * TAU, fidelity="draft", length=2.0):
    """Per-step thrust on the structure's seaward and lee faces (N/m; the lee face's is
    zero for a wall) over the second half of a still-water run, the reference
    rho g h_w^2 / 2 of the wetted depth, and the mean pressure of the bed's wall particles
    within 3 l0 of the seaward face over its hydrostatic value (the bed row lies l0/2 below
    the bed line). Also run by ``benchmarks/still_structures.py`` at paper fidelity."""
    scene = solver.Scene(depth=D, wave=None, structure=structure, length=length, fidelity=fidelity, numerics=numerics)
    parts = build_particles(scene)
    state = ISPHState(parts, numerics, scene.spacing)
    l0 = scene.spacing
    sea, lee = np.flatnonzero(parts.face == SEAWARD_FACE), np.flatnonzero(parts.face == LEE_FACE)
    face_x = parts.x[sea].mean()
    bed = np.flatnonzero((parts.kind == WALL) & (parts.y < 0) & (np.abs(parts.x - face_x) < 3 * l0))
    t, rows = 0.0, []
    while t < duration:
        dt = state.time_step()
        state.advance(dt)
        t += dt
        if t > 0.5 * duration:
            rows.append((state.p[sea].sum() * l0, state.p[lee].sum() * l0, state.p[bed].mean()))
    sea_f, lee_f, bed_p = np.array(rows).T
    wetted = D - scene.curtain_tip if isinstance(structure, solver.Curtain) else D
    return sea_f, lee_f, RHO * G * wetted**2 / 2, bed_p.mean() / (RHO * G * (D + 0.5 * l0))


def step_scatter(f):
    return np.std(np.diff(f)) / np.sqrt(2)


@pytest.mark.parametrize("immersion", [0.25, 0.5, 0.75])  # 0.9 leaves one particle under the tip at draft
def test_each_face_carries_its_hydrostatic_thrust_steadily(immersion):
    sea, lee, ref, bed = still_faces(solver.Curtain(x=0.7, immersion=immersion), solver.Numerics())
    for face in (sea, lee):
        assert face.mean() == pytest.approx(ref, rel=0.02)
        assert step_scatter(face) <= 0.01 * ref
    net = np.abs(sea - lee) / (RHO * G * D**2)
    assert net.mean() <= 0.005 and net.max() <= 0.01   # 0.001-0.002 and 0.005-0.006 when written
    assert bed == pytest.approx(1.0, abs=0.02)


def test_a_sharp_cut_at_the_tip_makes_the_thrust_flicker():
    sea, lee, ref, _ = still_faces(solver.Curtain(x=0.7, immersion=0.75), solver.Numerics(tip_band=0.0),
                                   duration=10 * TAU)
    assert step_scatter(sea) > 0.1 * ref and step_scatter(lee) > 0.1 * ref
