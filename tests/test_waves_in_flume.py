"""A solitary wave in the numerical flume: propagation, wall reflection, extremes, curtain.

CI runs these at draft fidelity (l0 = d/12) on shortened flumes; the paper-fidelity
figures come from benchmarks/validate.py. Measured, eps = 0.3 over 20 d: celerity +0.4%
and crest -3.0% at draft (d/10 when written: -0.3%, -4.1%), +0.3% and -0.2% at paper
fidelity; run-up at eps = 0.1 -1.4% of Su & Mirie (1980) at draft (+0.4% before the free surface by
degrees, 207d083; d/10: -1.4%). The
run-up (0.2 d) is a few spacings: the waterline is the highest particle touching the wall
plus its depth below the surface
read from its density (+14% at draft and +2% to +8% at paper fidelity, by the flume's
length, with a fixed half spacing).
"""
import numpy as np
import pytest

import solver
from solver.waves import exact_solitary_wave, su_mirie_runup
from workbench.analysis import celerity, coefficients, crest, wall_metrics
from workbench.study import default_gauges

from conftest import volume

D, G = 0.2, 9.81
TAU = np.sqrt(D / G)


def test_solitary_wave_keeps_its_celerity_and_amplitude_over_20_depths():
    eps = 0.3
    x0 = 14.5 * D
    gauges = tuple(x0 + k * 5 * D for k in range(5))
    scene = solver.Scene(depth=D, wave=solver.SolitaryWave(eps, crest_x=x0), length=x0 + 34 * D,
                         fidelity="draft", gauges=gauges)
    c_exact = exact_solitary_wave(eps).froude * np.sqrt(G * D)
    r = solver.simulate(scene, 22 * D / c_exact, snapshot_times=(0.0, 22 * D / c_exact - 1e-3))
    c = celerity(r.time, r.eta[1], r.eta[4], gauges[1], gauges[4])
    assert c == pytest.approx(c_exact, rel=0.02)          # draft; paper fidelity: see benchmarks
    _, h_start = crest(r.time, r.eta[0])
    _, h_end = crest(r.time, r.eta[4])
    assert h_start == pytest.approx(eps * D, rel=0.01)
    assert h_end == pytest.approx(h_start, rel=0.05)
    # the water's volume (surface-height integral): still water plus the wave's mass at the
    # start (measured 3e-6), and kept over 20 d (measured -0.011% at draft)
    v0, v1 = (volume(scene, snap) for snap in r.snapshots)
    assert v0 == pytest.approx(D * scene.flume_length + exact_solitary_wave(eps).mass() * D**2, rel=1e-3)
    assert v1 == pytest.approx(v0, rel=2e-3)


def wall_case(eps, span=8.0, volumes=False):
    length = 2 * span * D
    gauges = default_gauges("wall", dict(depth=D, length_m=length))
    scene = solver.Scene(depth=D, wave=solver.SolitaryWave(eps, crest_x=span * D), structure=solver.VerticalWall(),
                         length=length, fidelity="draft", gauges=tuple(gauges))
    c = exact_solitary_wave(eps).froude * np.sqrt(G * D)
    duration = span * D / c + 10 * TAU
    r = solver.simulate(scene, duration, snapshot_times=(0.0, duration - 1e-3) if volumes else ())
    return (r, [volume(scene, snap) for snap in r.snapshots]) if volumes else r


def test_wall_run_up_and_crest_attachment_at_small_amplitude():
    eps = 0.1
    r = wall_case(eps)
    m = wall_metrics(r.time, r.runup, r.eta[1:])
    assert m.runup_max / D == pytest.approx(su_mirie_runup(eps), rel=0.05)   # draft: -1.4% measured
    assert m.t_attach < m.t_runup_max < m.t_detach
    assert m.eta_attach < m.runup_max and m.eta_detach < m.runup_max
    f = r.force / (1000 * G * D**2)
    assert f[0] == pytest.approx(0.5, abs=0.05)          # hydrostatic thrust before the wave
    assert f.max() < 0.5 * (1 + m.runup_max / D) ** 2    # below the run-up's hydrostatic value
    i = int(np.argmax(f))
    assert abs(r.time[i] - m.t_runup_max) < 2 * TAU       # a single maximum near maximum run-up


def test_large_wave_runs_up_the_wall_as_a_thin_sheet():
    """eps = 0.6: the run-up sheet is a few particles thick; the flow-following wall
    condition and the surface filter let it climb (-8.5% of Su & Mirie at draft, -4.9%
    before the free surface by degrees, -5.7% at d/10 when written; -16% with a
    hydrostatic wall tangent, -25% with a plain Shepard filter)."""
    eps = 0.6
    r = wall_case(eps)
    m = wall_metrics(r.time, r.runup, r.eta[1:])
    assert m.runup_max / D == pytest.approx(su_mirie_runup(eps), rel=0.1)
    assert m.t_attach < m.t_runup_max < m.t_detach
    assert m.eta_detach < m.eta_attach < m.runup_max


def test_highest_wave_runs_to_the_end_without_blow_up():
    r, (v0, v1) = wall_case(0.75, span=7.0, volumes=True)
    assert np.all(np.isfinite(r.runup)) and np.nanmax(r.runup) > 0.75 * D
    assert v1 == pytest.approx(v0, rel=5e-3)              # volume after the impact, the sheet back down


def curtain_case(immersion, per_depth=8):
    """eps = 0.3 at l0 = d/``per_depth`` on a short flume: gauges 8 d and 6 d before the
    curtain, 6 d and 8 d behind it, the far wall 12 d behind it."""
    crest_x, x_c = 1.2, 2.8
    gauges = (x_c - 8 * D, x_c - 6 * D, x_c + 6 * D, x_c + 8 * D)
    structure = None if immersion is None else solver.Curtain(x=x_c, immersion=immersion)
    scene = solver.Scene(depth=D, wave=solver.SolitaryWave(0.3, crest_x=crest_x), structure=structure,
                         length=x_c + 12 * D, l0=D / per_depth, gauges=gauges)
    r = solver.simulate(scene, 3.0)
    return r, coefficients(r.time, r.eta[1], r.eta[2], gauges[1], gauges[2], x_c, D)


def test_without_a_curtain_everything_is_transmitted():
    # at draft (d/12): Kt 0.997 (0.979 with the defaults before ef9188e); at d/8 the crest
    # loses more on its 12 d between the gauges, 0.931 (0.956 before: the weaker density term)
    _, k = curtain_case(None, per_depth=12)
    assert k.Kt == pytest.approx(1.0, abs=0.05)
    assert k.Kr < 0.05
    # the energy-flux balance closes without a structure: Kt_e^2 + Kr_e^2 = 1.030 at draft
    # (Kt_e 1.015, Kr_e 0.015; 1.019 before ef9188e), 0.981 at d/8
    assert k.Kt_energy**2 + k.Kr_energy**2 == pytest.approx(1.0, abs=0.04)


def test_immersion_orders_transmission_and_force():
    """0.25, 0.5 and 0.75 (the deepest curtain l0 = d/8 can model: 0.95 would leave no
    particle under the tip, a gap the scene refuses)."""
    results = {imm: curtain_case(imm) for imm in (0.25, 0.5, 0.75)}
    kt = {imm: k.Kt for imm, (_, k) in results.items()}
    assert kt[0.25] > kt[0.5] > kt[0.75]
    force = {imm: np.nanmax(r.force) for imm, (r, _) in results.items()}
    assert force[0.25] < force[0.5] < force[0.75]
    # the energy fluxes, read independently of the heights, never create energy and order
    # transmission as the heights do
    ke = {imm: k.Kt_energy for imm, (_, k) in results.items()}
    assert ke[0.25] > ke[0.5] > ke[0.75]
    for _, k in results.values():
        assert k.Kt_energy**2 + k.Kr_energy**2 < 1.02
