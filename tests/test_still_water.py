"""Still water for 20 tau: the scheme holds hydrostatic balance (issue #2, check 1 and 5).

Run at paper fidelity (l0 = d/20; a 1 m tank costs ~30 s): at draft the top particle layer
jiggles up to 1.9% of sqrt(g d) by 20 tau, above the 1% asked for (0.8% below it)."""
import numpy as np
import pytest

import solver
from conftest import volume

D, G = 0.2, 9.81
TAU = np.sqrt(D / G)


@pytest.fixture(scope="module")
def still():
    scene = solver.Scene(depth=D, wave=None, structure=solver.VerticalWall(), length=1.0, fidelity="paper",
                         gauges=(0.5,))
    reports = []
    result = solver.simulate(scene, 20 * TAU, snapshot_times=tuple(np.arange(16, 21) * TAU),
                             progress=lambda t, T: reports.append(t / T))
    assert len(reports) > 50 and reports[-1] == pytest.approx(1.0)   # progress is reported
    return scene, result


def test_still_water_stays_still(still):
    """The fastest particles are where the free surface meets a side wall: each corner's
    top particles slosh at up to 2.0% of sqrt(g d) at some instant of 10-20 tau (2.15% with
    the defaults before ef9188e, whose 0.6% at 20 tau alone was one lucky instant); away
    from the side walls the water keeps within 0.61% over 10-20 tau (0.60% before)."""
    scene, r = still
    speed = [np.hypot(s["u"], s["v"]) / np.sqrt(G * D) for s in r.snapshots]
    inner = [(s["x"] > 2 * scene.spacing) & (s["x"] < scene.flume_length - 2 * scene.spacing) for s in r.snapshots]
    assert np.sqrt(np.mean(speed[-1]**2)) < 0.005         # rms speed at 20 tau: 0.07% of sqrt(g d) measured
    assert max(v[k].max() for v, k in zip(speed, inner)) < 0.01   # 16-20 tau: 0.61% measured
    assert max(v.max() for v in speed) < 0.03             # the corners, 16-20 tau: 1.01% (2.15% before)
    assert np.nanmax(np.abs(r.eta[0])) < 0.02 * D


def test_hydrostatic_pressure_and_wall_force(still):
    """Pressures over the last 4 tau (a single step's field can sit a few per cent off:
    the density-invariance source makes ISPH pressure noisy from step to step)."""
    scene, r = still
    bed = []
    for snap in r.snapshots:
        near_bed = (snap["y"] < 1.5 * scene.spacing) & (np.abs(snap["x"] - 0.5) < 0.3)
        bed.append(np.mean(snap["p"][near_bed] / (1000 * G * (D - snap["y"][near_bed]))))
    assert np.mean(bed) == pytest.approx(1.0, abs=0.02)     # 1.005 measured (1.000 but the last, 1.026)
    # the wall carries the still water's hydrostatic thrust rho g d^2 / 2
    late = r.time > 16 * TAU
    assert np.mean(r.force[late]) / (0.5 * 1000 * G * D**2) == pytest.approx(1.0, abs=0.01)  # 0.9986


def test_no_particle_crosses_a_wall_and_the_volume_holds(still):
    scene, r = still
    snap = r.snapshots[-1]
    assert snap["x"].min() > 0.0 and snap["x"].max() < scene.flume_length and snap["y"].min() > 0.0
    assert len(snap["x"]) == r.n_fluid
    # the volume of water (surface-height integral), not the particles' constant mass
    assert volume(scene, snap) == pytest.approx(D * scene.flume_length, rel=1e-3)


def test_blow_up_stops_with_a_reason():
    scene = solver.Scene(depth=D, wave=solver.SolitaryWave(0.3, crest_x=0.6), length=1.2, fidelity="draft",
                         numerics=solver.Numerics(courant=8.0))
    with pytest.raises(solver.SimulationError) as err:
        solver.simulate(scene, 2.0)
    assert err.value.reason and err.value.time < 2.0


def test_duration_must_be_positive():
    scene = solver.Scene(depth=D, wave=None, length=1.0, fidelity="draft")
    with pytest.raises(ValueError, match="duration"):
        solver.simulate(scene, 0.0)


def test_the_papers_scheme_stays_available_and_the_defaults_are_far_quieter():
    """Numerics.paper() is the scheme as printed; in still water it is measurably noisier
    than the defaults (rms 8.5% against 0.3% of sqrt(g d) after 5 tau at draft when
    written), which is why the defaults depart from it."""
    rms = {}
    for name, num in (("paper", solver.Numerics.paper()), ("default", solver.Numerics())):
        scene = solver.Scene(depth=D, wave=None, structure=solver.VerticalWall(), length=1.0, fidelity="draft",
                             numerics=num)
        snap = solver.simulate(scene, 5 * TAU, snapshot_times=(5 * TAU,)).snapshots[-1]
        rms[name] = np.sqrt(np.mean(snap["u"] ** 2 + snap["v"] ** 2)) / np.sqrt(G * D)
    assert rms["default"] < 0.01
    assert rms["paper"] > 5 * rms["default"]


def test_a_short_spline_settles_where_the_wendland_kernel_holds_the_water():
    """``Numerics.kernel``: at h = 1.5 l0 the cubic spline's lattice settles (the pairing a
    short spline allows: -0.065% of the volume and -0.078% of the potential energy over
    10 tau, 2 m tank, paper fidelity), Wendland C2's holds (+0.015%, +0.004%)."""
    change = {}
    for kernel in ("cubic", "wendland"):
        scene = solver.Scene(depth=D, wave=None, length=2.0, fidelity="paper",
                             numerics=solver.Numerics(h_over_l0=1.5, kernel=kernel))
        r = solver.simulate(scene, 10 * TAU)
        change[kernel] = (r.volume[-1] / r.volume[0] - 1.0, r.energy[-1] / r.energy[0] - 1.0)
    assert change["cubic"][0] < -4e-4 and change["cubic"][1] < -5e-4
    assert abs(change["wendland"][0]) < 3e-4 and abs(change["wendland"][1]) < 1e-4
