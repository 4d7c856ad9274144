"""Analysis functions on synthetic records with known answers."""
import numpy as np
import pytest

from workbench.analysis import (RecordTooShort, case_metrics, celerity, coefficients, crest, force_oscillation,
                                force_peaks, long_wave_speed, wall_metrics)

D = 0.2
G = 9.81


def pulse(t, x, x0, h, c, t0=0.0):
    """sech^2 solitary pulse of height h, speed c (c<0: travelling left)."""
    k = np.sqrt(0.75 * h / D**3)
    return h / np.cosh(k * (x - x0 - c * (t - t0))) ** 2


def test_crest_refines_between_samples():
    t = np.linspace(0, 10, 101)
    eta = 0.05 / np.cosh(2.0 * (t - 4.333)) ** 2
    tc, hc = crest(t, eta)
    assert tc == pytest.approx(4.333, abs=2e-3)
    assert hc == pytest.approx(0.05, rel=2e-3)


def test_celerity_from_two_gauges():
    t = np.linspace(0, 12, 2401)
    c = 1.55
    a = pulse(t, 1.0, 0.0, 0.06, c)
    b = pulse(t, 5.0, 0.0, 0.06, c)
    assert celerity(t, a, b, 1.0, 5.0) == pytest.approx(c, rel=1e-3)


def test_coefficients_separate_incident_reflected_and_transmitted():
    t = np.linspace(0, 14, 5601)
    hi, hr, ht = 0.06, 0.03, 0.04
    xs, xl, xc = 2.8, 6.0, 4.0
    ci = long_wave_speed(D, hi)
    t_hit = (xc - 1.0) / ci                       # incident crest starts at x = 1 m
    sea = pulse(t, xs, 1.0, hi, ci) + pulse(t, xs, xc, hr, -long_wave_speed(D, hr), t_hit)
    lee = pulse(t, xl, xc, ht, long_wave_speed(D, ht), t_hit)
    k = coefficients(t, sea, lee, xs, xl, xc, D)
    assert k.H_i == pytest.approx(hi, rel=1e-3)
    assert k.Kt == pytest.approx(ht / hi, abs=0.01)
    assert k.Kr == pytest.approx(hr / hi, abs=0.01)
    # energy of a sech^2 pulse at a gauge ~ c h^2 / (k c) ~ h^1.5: the energy coefficients differ
    assert k.Kt_energy == pytest.approx((ht / hi) ** 0.75, abs=0.03)
    assert k.Kr_energy == pytest.approx((hr / hi) ** 0.75, abs=0.03)
    assert k.Kd_energy == pytest.approx(np.sqrt(1 - (ht / hi) ** 1.5 - (hr / hi) ** 1.5), abs=0.03)


def test_later_higher_waves_are_not_taken_for_the_reflected_or_transmitted_crest():
    """A wave reflected back off the wavemaker reaches the seaward gauge after the reflected
    crest, one reflected off the far wall reaches the lee gauge after the transmitted crest,
    both higher than the crest they follow (as in the paper curtain runs at d_immer/d = 0,
    where the long record shows such a wave ~1.2 s after the reflected one): Kr and Kt are
    still those of the first passages."""
    t = np.linspace(0, 14, 5601)
    hi, hr, ht = 0.06, 0.012, 0.05
    xs, xl, xc = 2.8, 6.0, 4.0
    ci, cr, ct = (long_wave_speed(D, h) for h in (hi, hr, ht))
    t_hit = (xc - 1.0) / ci
    t_back = t_hit + (xc - xs) / cr + 1.2            # back at the seaward gauge 1.2 s after the reflected crest
    sea = (pulse(t, xs, 1.0, hi, ci) + pulse(t, xs, xc, hr, -cr, t_hit)
           + pulse(t, xs, xs, 0.03, long_wave_speed(D, 0.03), t_back))
    t_far = t_hit + (xl - xc) / ct + 1.5
    lee = pulse(t, xl, xc, ht, ct, t_hit) + pulse(t, xl, xl, 0.055, -long_wave_speed(D, 0.055), t_far)
    k = coefficients(t, sea, lee, xs, xl, xc, D)
    assert k.Kr == pytest.approx(hr / hi, abs=0.01)
    assert k.Kt == pytest.approx(ht / hi, abs=0.01)


def test_curtain_case_metrics_from_four_gauges():
    """The curtain scene's gauge layout (x_c - 8d, x_c - 6d | x_c + 10d, x_c + 12d): heights,
    coefficients, both celerities with sqrt(g (d + H)) beside them, the peak force."""
    t = np.linspace(0, 14, 7001)
    hi, hr, ht = 0.06, 0.02, 0.045
    xc = 4.0
    gx = np.array([xc - 8 * D, xc - 6 * D, xc + 10 * D, xc + 12 * D])
    ci, ct = long_wave_speed(D, hi), 0.97 * long_wave_speed(D, ht)   # a slowed transmitted wave
    t_hit = (xc - 1.0) / ci
    eta = np.array([pulse(t, x, 1.0, hi, ci) + pulse(t, x, xc, hr, -long_wave_speed(D, hr), t_hit) for x in gx[:2]]
                   + [pulse(t, x, xc, ht, ct, t_hit) for x in gx[2:]])
    force = 50.0 * np.exp(-((t - t_hit) / 0.1) ** 2)
    runup = pulse(t, xc, 1.0, 1.8 * hi, ci)
    m = case_metrics("curtain", t, gx, eta, force, runup, D, xc)
    assert m["H_i"] == pytest.approx(hi, rel=5e-3) and m["H_t"] == pytest.approx(ht, rel=5e-3)  # pulses overlap a little
    assert m["Kt"] == pytest.approx(ht / hi, abs=0.01) and m["Kr"] == pytest.approx(hr / hi, abs=0.01)
    assert m["celerity"] == pytest.approx(ci, rel=2e-3)
    assert m["celerity_transmitted"] == pytest.approx(ct, rel=2e-3)
    assert m["celerity_long_wave"] == pytest.approx(np.sqrt(G * (D + hi)), rel=1e-3)
    assert m["celerity_long_wave_transmitted"] == pytest.approx(np.sqrt(G * (D + ht)), rel=1e-3)
    assert m["force_max"] == pytest.approx(50.0, rel=0.02) and m["force_peaks"] == 1
    assert m["runup_max"] == pytest.approx(1.8 * hi, rel=1e-3)


def test_no_structure_transmits_everything():
    t = np.linspace(0, 14, 5601)
    c = long_wave_speed(D, 0.06)
    sea = pulse(t, 2.8, 1.0, 0.06, c)
    lee = pulse(t, 6.0, 1.0, 0.06, c)
    k = coefficients(t, sea, lee, 2.8, 6.0, 4.0, D)
    assert k.Kt == pytest.approx(1.0, abs=1e-3)
    assert k.Kr < 0.01


def test_short_record_is_an_error():
    t = np.linspace(0, 3, 301)
    c = long_wave_speed(D, 0.06)
    with pytest.raises(RecordTooShort, match="run longer"):
        coefficients(t, pulse(t, 2.8, 1.0, 0.06, c), pulse(t, 6.0, 1.0, 0.06, c), 2.8, 6.0, 4.0, D)


def test_wall_attachment_maximum_detachment_order():
    t = np.linspace(0, 4, 801)
    # the crest approaches the wall (x = 0), stands there, leaves
    xs = -np.array([3.0, 2.0, 1.0, 0.5, 0.25]) * D
    crest_x = np.clip(-1.5 * np.abs(t - 2.0) + 0.6, None, 0.0)  # at the wall for |t-2| < 0.4
    amp = 0.06 + 0.06 * np.exp(-((t - 2.0) / 0.3) ** 2)
    width = 0.4
    near = amp * np.exp(-((xs[:, None] - crest_x) / width) ** 2)
    runup = amp * np.exp(-((0.0 - crest_x) / width) ** 2)
    m = wall_metrics(t, runup, near)
    assert m.t_attach < m.t_runup_max < m.t_detach
    # the crest is counted at the wall once it is nearer the last gauge (d/4 out) than the
    # one before: |t - 2| < 0.45 here; it truly touches the wall for |t - 2| < 0.4
    assert m.t_attach == pytest.approx(1.55, abs=0.02)
    assert m.t_detach == pytest.approx(2.45, abs=0.02)
    assert m.runup_max == pytest.approx(0.12, rel=1e-3)
    assert m.residence_time == pytest.approx(0.9, abs=0.04)


def test_a_crest_too_flat_to_place_at_the_wall_has_no_residence_time():
    """A low, broad crest whose surface half a depth out reads a little above the wall's
    run-up (the noise of a wave ~1 l0 high) at every sample but the maximum's: the line
    cannot say when the crest sits at the wall, so the times are NaN, not 0 apart."""
    t = np.linspace(0, 4, 801)
    runup = 0.05 * np.exp(-((t - 2.0) / 0.8) ** 2)
    near = np.vstack([0.9 * runup, runup + 0.004 * (np.abs(t - 2.0) > 0.003), 0.95 * runup])
    m = wall_metrics(t, runup, near)
    assert m.runup_max == pytest.approx(0.05, rel=1e-3)
    assert np.isnan(m.residence_time) and np.isnan(m.t_attach) and np.isnan(m.eta_detach)


def test_force_single_and_double_peaks():
    t = np.linspace(0, 2, 2001)
    single = np.exp(-((t - 1) / 0.1) ** 2)
    double = np.exp(-((t - 0.8) / 0.08) ** 2) + 0.9 * np.exp(-((t - 1.2) / 0.08) ** 2)
    assert len(force_peaks(t, single)) == 1
    peaks = force_peaks(t, double)
    assert len(peaks) == 2
    assert peaks[0][0] == pytest.approx(0.8, abs=0.01) and peaks[1][0] == pytest.approx(1.2, abs=0.01)
    # a record that starts on a settling still-water load: the start is no peak of the wave
    settling = 0.5 + 0.05 * np.exp(-t / 0.05) + 0.3 * np.exp(-((t - 1) / 0.1) ** 2)
    assert [round(tp, 2) for tp, _ in force_peaks(t, settling, prominence=0.02)] == [1.0]


def test_force_oscillation_reads_the_wobble_on_the_peak_and_not_the_peak():
    """A load peak 3 tau wide (a solitary wave's load lasts ~10 tau) with an oscillation of
    period tau/6 riding on it (the curtain's lattice-rate one), on an uneven time grid: the
    rms is the sinusoid's amplitude over sqrt 2 and the period its own; the peak alone
    reads under a tenth of that, and an oscillation slower than tau is mostly not counted."""
    tau = np.sqrt(D / G)
    t = np.cumsum(np.r_[0.0, np.full(3999, 0.002) * (1 + 0.3 * np.sin(np.arange(3999)))])
    load = 400.0 * np.exp(-((t - 4.0) / (3.0 * tau)) ** 2)
    rms, period = force_oscillation(t, load + 20.0 * np.sin(2.0 * np.pi * t / (tau / 6.0)), tau)
    assert rms == pytest.approx(20.0 / np.sqrt(2.0), rel=0.05)
    assert period == pytest.approx(tau / 6.0, rel=0.05)
    assert force_oscillation(t, load, tau)[0] < 0.1 * rms
    assert force_oscillation(t, load + 20.0 * np.sin(2.0 * np.pi * t / (4.0 * tau)), tau)[0] < 0.2 * rms
    assert np.isnan(force_oscillation(t[:10], load[:10], tau)[0])


def test_running_mean_removes_step_noise_and_keeps_the_signal():
    from workbench.analysis import running_mean
    t = np.cumsum(np.r_[0.0, np.full(999, 0.002) * (1 + 0.3 * np.sin(np.arange(999)))])
    signal = np.exp(-((t - 1.0) / 0.2) ** 2)
    noisy = signal + 0.3 * (-1.0) ** np.arange(t.size)
    smooth = running_mean(t, noisy, 0.05)
    inner = (t > 0.1) & (t < t[-1] - 0.1)
    assert np.max(np.abs(smooth - signal)[inner]) < 0.05
    assert np.max(np.abs(noisy - signal)[inner]) > 0.25


def test_wall_celerity_is_timed_from_the_start_not_where_the_crest_meets_its_reflection():
    """A broad crest (eps = 0.05) reflecting off a wall at x = L: at the gauge 3 d before
    the wall the highest level is the incident crest's and its reflection's sum, whose
    timing between the 6 d and the 3 d gauges is far off; timed from the crest's start to
    the 6 d gauge it is 1.1% slow (the reflection's front still leans on that gauge's
    crest at this eps)."""
    h, x0, wall = 0.05 * D, 1.0, 6.0
    c = long_wave_speed(D, h)
    t = np.linspace(0.0, 2.0 * (wall - x0) / c, 8001)
    gx = np.array([wall - 6 * D] + [wall - k * 0.25 * D for k in range(12, 0, -1)])
    image = 2.0 * wall - x0  # the reflection: the crest's mirror image about the wall, travelling back
    eta = np.array([pulse(t, x, x0, h, c) + pulse(t, x, image, h, -c) for x in gx])
    runup = 2.0 * pulse(t, wall, x0, h, c)
    force = 100.0 * runup / h
    m = case_metrics("wall", t, gx, eta, force, runup, D, wall, crest_x=x0)
    assert m["celerity"] == pytest.approx(c, rel=0.015)
    window = (t[0], m["t_runup_max"])
    assert abs(celerity(t, eta[0], eta[1], gx[0], gx[1], window, window) / c - 1.0) > 0.1
    with pytest.raises(ValueError, match="crest_x"):
        case_metrics("wall", t, gx, eta, force, runup, D, wall)
