"""Breakwater and wall metrics from recorded series: pure functions, no solver calls.

Inputs are SI (s, m, N/m); so are the outputs unless a name says otherwise. A record
that is too short to hold the wave a function looks for raises ``RecordTooShort``.

Paper quantities: Kt = H_t/H_i, Kr = H_r/H_i, Kd = sqrt(1 - Kt^2 - Kr^2) (Eq. 20);
run-up eta_0 at t_0, attachment (t_a, eta_a) and detachment (t_d, eta_d) after Cooker
et al. (1997), residence time t_r = t_d - t_a (section 6).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy.signal import find_peaks

GRAVITY = 9.81
# The metrics' definitions, raised whenever one changes, so that a case computed before says
# so (``tables.case_table``) and ``workbench reanalyse`` can recompute it from its series:
# 1: the reflected and transmitted crests searched to the end of the record;
# 2: searched in bounded windows (``coefficients``);
# 3: the wall's incident celerity from the crest's start to the gauge 6 d before the wall
#    (``celerity_from_start``), not between that gauge and the one 3 d before the wall;
# 4: a crest the gauge line places at the wall at no sample but the run-up maximum's has no
#    attachment, detachment or residence time (NaN; they were that one sample's, 0 apart);
# 5: the force's oscillation about its running mean and its period (``force_oscillation``).
VERSION = 5


class RecordTooShort(ValueError):
    """The record ends before the wave the analysis looks for has passed."""


def crest(time, eta, window=None, interior=False) -> tuple[float, float]:
    """(time, elevation) of the highest crest in ``window`` = (t_start, t_end), refined by
    a parabola through the three highest samples. With ``interior`` only a local maximum
    inside the window counts (a tail falling from the window's start is no crest); none
    gives (nan, 0)."""
    time = np.asarray(time, float)
    eta = np.asarray(eta, float)
    sel = np.ones(time.size, bool) if window is None else (time >= window[0]) & (time <= window[1])
    idx = np.flatnonzero(sel & np.isfinite(eta))
    if idx.size == 0:
        raise RecordTooShort(f"no samples in the window {window} s")
    if interior:
        peaks, _ = find_peaks(eta[idx])
        if peaks.size == 0:
            return float("nan"), 0.0
        i = idx[peaks[np.argmax(eta[idx][peaks])]]
    else:
        i = idx[np.argmax(eta[idx])]
    if i in (idx[0], idx[-1]) or i == 0 or i == time.size - 1:
        return float(time[i]), float(eta[i])
    t3, e3 = time[i - 1:i + 2], eta[i - 1:i + 2]
    a, b, c = np.polyfit(t3 - t3[1], e3, 2)
    if a >= 0.0:
        return float(time[i]), float(eta[i])
    tp = -b / (2.0 * a)
    return float(t3[1] + tp), float(c - b * b / (4.0 * a))


def _require(time, t_needed: float, what: str):
    if np.asarray(time)[-1] < t_needed:
        raise RecordTooShort(f"the record ends at t = {np.asarray(time)[-1]:.3f} s, before the {what} "
                             f"(expected by t = {t_needed:.3f} s): run longer")


def long_wave_speed(depth: float, height: float) -> float:
    """sqrt(g (d + H)), the paper's reference celerity (Fig. 5)."""
    return float(np.sqrt(GRAVITY * (depth + height)))


def celerity(time, eta_a, eta_b, x_a: float, x_b: float, window_a=None, window_b=None) -> float:
    """Celerity (m/s) of a crest from its arrival times at two gauges x_a < x_b."""
    ta, _ = crest(time, eta_a, window_a)
    tb, _ = crest(time, eta_b, window_b)
    if tb <= ta:
        raise RecordTooShort(f"the crest reaches x = {x_b} m before x = {x_a} m: gauges or windows are wrong")
    return float((x_b - x_a) / (tb - ta))


def celerity_from_start(time, eta, x_start: float, x_gauge: float, window=None) -> float:
    """Celerity (m/s) of a crest that stands at ``x_start`` at ``time[0]`` (the initial
    wave's crest) from its arrival time at the gauge ``x_gauge``. A wall's line of gauges
    3 d to d/4 before it cannot time the incident crest of a long wave: a crest wider than
    ~3 d above half its height (eps <= 0.2) meets its own reflection there, and the time
    of the highest level is the superposition's (-55% and -19% of the exact celerity at
    eps 0.05 and 0.1 at paper fidelity, timed between 6 d and 3 d)."""
    t, _ = crest(time, eta, window)
    if not t > time[0]:
        raise RecordTooShort(f"no crest arrives at x = {x_gauge} m after the start")
    return float((x_gauge - x_start) / (t - time[0]))


def passage_split(x_gauge: float, x_structure: float, t_incident: float, speed: float) -> float:
    """Time between the incident crest's and the reflected crest's passages at a seaward
    gauge: half the round trip to the structure after the incident crest."""
    return t_incident + (x_structure - x_gauge) / speed


@dataclass(frozen=True)
class Coefficients:
    """Height-based (paper Eq. 20) and energy-based transmission, reflection and
    dissipation coefficients, with the wave heights (m) they come from."""

    H_i: float
    H_r: float
    H_t: float
    Kt: float
    Kr: float
    Kd: float
    Kt_energy: float
    Kr_energy: float
    Kd_energy: float


def _energy(time, eta, window, depth, height) -> float:
    """Long-wave energy passing a gauge: rho g c int eta^2 dt per rho g (m^3/s * s)."""
    sel = (time >= window[0]) & (time <= window[1])
    e = np.where(np.isfinite(eta[sel]), eta[sel], 0.0)
    return float(long_wave_speed(depth, height) * np.trapezoid(e * e, time[sel]))


def coefficients(time, eta_seaward, eta_lee, x_seaward: float, x_lee: float, x_structure: float,
                 depth: float) -> Coefficients:
    """Kt, Kr, Kd from a seaward and a lee gauge (paper section 7.1, Eq. 20).

    The incident crest is the first at the seaward gauge; the reflected one is the highest
    after the split time (half the round trip to the structure later) and before as long
    again past its expected passage; the transmitted one the highest at the lee gauge from
    the structure's passage to as long again past the expected one. The bounds keep a later
    wave (one sent back by an end wall of the flume) out of the pick.
    Energy coefficients compare the long-wave energy fluxes c int eta^2 dt of the same
    separated passages.
    """
    time = np.asarray(time, float)
    eta_s = np.asarray(eta_seaward, float)
    eta_l = np.asarray(eta_lee, float)
    t_i, h_i = crest(time, eta_s)
    c_i = long_wave_speed(depth, h_i)
    t_split = passage_split(x_seaward, x_structure, t_i, c_i)
    t_reflect = passage_split(x_seaward, x_structure, t_split, c_i)
    _require(time, t_reflect + 0.5 * (t_reflect - t_i), "reflected wave's passage at the seaward gauge")
    t_r, h_r = crest(time, eta_s, (t_split, 2.0 * t_reflect - t_split), interior=True)
    h_r = max(h_r, 0.0)
    t_r = t_r if np.isfinite(t_r) else t_reflect
    t_lee_expected = t_i + (x_lee - x_seaward) / c_i
    _require(time, t_lee_expected + 0.5 * (t_reflect - t_i), "transmitted wave's passage at the lee gauge")
    lee_start = t_i + (x_structure - x_seaward) / c_i
    t_t, h_t = crest(time, eta_l, (lee_start, 2.0 * t_lee_expected - lee_start), interior=True)
    h_t = max(h_t, 0.0)
    t_t = t_t if np.isfinite(t_t) else t_lee_expected
    kt, kr = h_t / h_i, h_r / h_i
    kd = float(np.sqrt(max(0.0, 1.0 - kt * kt - kr * kr)))
    half = t_split - t_i
    e_i = _energy(time, eta_s, (t_i - half, t_split), depth, h_i)
    e_r = _energy(time, eta_s, (t_split, t_r + half), depth, h_r)
    e_t = _energy(time, eta_l, (lee_start, t_t + half), depth, h_t)
    kte, kre = np.sqrt(e_t / e_i), np.sqrt(e_r / e_i)
    kde = float(np.sqrt(max(0.0, 1.0 - kte**2 - kre**2)))
    return Coefficients(H_i=h_i, H_r=h_r, H_t=h_t, Kt=kt, Kr=kr, Kd=kd,
                        Kt_energy=float(kte), Kr_energy=float(kre), Kd_energy=kde)


@dataclass(frozen=True)
class WallMetrics:
    """Vertical-wall metrics (paper section 6), elevations in m above still water, times s."""

    runup_max: float
    t_runup_max: float
    eta_attach: float
    t_attach: float
    eta_detach: float
    t_detach: float
    residence_time: float


def wall_metrics(time, runup, eta_near) -> WallMetrics:
    """Run-up and crest attachment/detachment at a wall.

    ``eta_near[gauge, time]`` holds the surface on a line of gauges seaward of the wall,
    ordered towards it. The crest (the highest point of the surface) is attached to the
    wall while it is at the wall or at the last gauge before it (so the times are known to
    that gauge's distance over the celerity): attachment is the first such moment around
    the maximum run-up, detachment the last (Cooker et al. 1997). A crest the line places
    at the wall at no sample but the maximum's is too flat for it to locate (a gauge
    further out reads higher, within the surface's noise): its attachment, detachment and
    residence time are NaN. So at eps = 0.05, d = 1 m, l0 = d/20, where the gauge half a
    depth out read 0.004 d above the wall's run-up about its maximum.
    """
    time = np.asarray(time, float)
    runup = np.asarray(runup, float)
    near = np.atleast_2d(np.asarray(eta_near, float))
    t0, r0 = crest(time, runup)
    if not np.isfinite(r0) or r0 <= 0.0:
        raise RecordTooShort("no run-up on the wall in this record")
    # The crest is at the wall when the highest point of the line (gauges ordered towards
    # the wall, then the wall itself) is the wall or the gauge next to it.
    line = np.vstack([near, runup[None, :]])
    highest = np.nanargmax(np.where(np.isfinite(line), line, -np.inf), axis=0)
    attached = (highest >= line.shape[0] - 2) & (runup > 0.2 * r0)
    i0 = int(np.argmin(np.abs(time - t0)))
    if not attached[i0]:
        attached[i0] = True
    lo = i0
    while lo > 0 and attached[lo - 1]:
        lo -= 1
    hi = i0
    while hi < time.size - 1 and attached[hi + 1]:
        hi += 1
    if hi == time.size - 1:
        raise RecordTooShort("the crest is still at the wall when the record ends: run longer")
    if lo == hi:
        nan = float("nan")
        return WallMetrics(runup_max=r0, t_runup_max=t0, eta_attach=nan, t_attach=nan, eta_detach=nan, t_detach=nan,
                           residence_time=nan)
    return WallMetrics(runup_max=r0, t_runup_max=t0, eta_attach=float(runup[lo]), t_attach=float(time[lo]),
                       eta_detach=float(runup[hi]), t_detach=float(time[hi]),
                       residence_time=float(time[hi] - time[lo]))


def running_mean(time, values, window: float):
    """Centred running mean over ``window`` seconds of a record on any time grid. The ISPH
    pressure carries step-to-step noise (the projection's density source); forces are
    read from their running mean over a quarter of tau = sqrt(d/g)."""
    time = np.asarray(time, float)
    v = np.nan_to_num(np.asarray(values, float))
    area = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(time))])
    lo = np.clip(time - 0.5 * window, time[0], time[-1])
    hi = np.clip(time + 0.5 * window, time[0], time[-1])
    a_lo, a_hi = np.interp(lo, time, area), np.interp(hi, time, area)
    span = hi - lo
    return np.where(span > 0, (a_hi - a_lo) / np.where(span > 0, span, 1.0), v)


def force_oscillation(time, force, tau: float) -> tuple[float, float]:
    """(rms N/m, period s) of a force record's oscillation at periods of tau/20 to tau over
    the 4 tau about its tau/4 running mean's maximum: the record less its tau-wide running
    mean, resampled evenly, Hann-windowed for the spectrum; the period is the inverse of
    the spectrum's centroid frequency over that band. It is what lifts the raw peak above
    ``force_max`` (the tau/4 running mean's): on a curtain the water passing the particle
    lattice under the tip drives one at a period of ~3 l0/sqrt(g d), 7-15% of the peak in
    the paper runs (docs/curtain_cases.md "The oscillation is the curtain's"). A smooth peak reads some of
    its own curvature: a Gaussian load 3 tau wide alone reads 0.3% of its height, 2 tau wide
    0.9% (the paper runs' wall loads read 0.0-0.5% up to eps = 0.4). NaN where the 4 tau
    hold fewer than 16 samples."""
    time = np.asarray(time, float)
    f = np.nan_to_num(np.asarray(force, float))
    peak = time[np.argmax(running_mean(time, f, 0.25 * tau))]
    inside = np.abs(time - peak) < 2.0 * tau
    if np.count_nonzero(inside) < 16:
        return np.nan, np.nan
    even = np.linspace(time[inside][0], time[inside][-1], 2048)
    wobble = np.interp(even, time, f - running_mean(time, f, tau))
    wobble -= wobble.mean()
    power = np.abs(np.fft.rfft(wobble * np.hanning(even.size))) ** 2
    freq = np.fft.rfftfreq(even.size, even[1] - even[0])
    band = (freq >= 1.0 / tau) & (freq <= 20.0 / tau)
    return float(np.std(wobble)), float(power[band].sum() / (power[band] * freq[band]).sum())


def force_peaks(time, force, prominence: float = 0.05) -> list[tuple[float, float]]:
    """Maxima (time s, force N/m) of a force record, each standing out by at least
    ``prominence`` times the record's maximum (the paper's single/double peaks, Figs 3, 7, 8).
    The record's first and last samples are never maxima: a record starts on the still
    water's load and may end mid-rise, neither of which is a peak of the wave's load."""
    time = np.asarray(time, float)
    f = np.nan_to_num(np.asarray(force, float))
    if f.size < 3 or f.max() <= 0.0:
        raise RecordTooShort("the force record holds no positive load")
    idx, _ = find_peaks(f, prominence=prominence * f.max())
    return [(float(time[i]), float(f[i])) for i in idx]


def budget(energy, volume, still_energy: float) -> dict:
    """Conservation of a run, for every scene: the largest rise of the fluid's energy above
    its start and its loss by the end, both over the wave's energy (the start's less that of
    the same water at rest, ``still_energy``), and the relative change of the water's volume
    (surface-height integral, ``volume`` = [start, end]) from start to end."""
    energy = np.asarray(energy, float)
    wave = energy[0] - still_energy
    return {"energy_rise": float((np.max(energy) - energy[0]) / wave),
            "energy_loss": float((energy[0] - energy[-1]) / wave),
            "volume_change": float(volume[-1] / volume[0] - 1.0)}


def case_metrics(kind: str, time, gauge_x, eta, force, runup, depth: float, structure_x: float | None,
                 crest_x: float | None = None) -> dict:
    """The scalar metrics of one case, by scene kind, from its records (see
    ``study.default_gauges`` for the gauge layouts they expect); ``crest_x``: where the
    initial crest stands (the wall's celerity is timed from it)."""
    time = np.asarray(time, float)
    gx = np.asarray(gauge_x, float)
    eta = np.asarray(eta, float)
    out: dict = {}
    if kind == "flume":
        t0, h0 = crest(time, eta[0])
        t1, h1 = crest(time, eta[-1])
        _require(time, t1 + 0.1, "crest's passage at the last gauge")
        inner = slice(1, -1) if gx.size >= 4 else slice(0, None)
        first, last = np.arange(gx.size)[inner][[0, -1]]
        out["celerity"] = celerity(time, eta[first], eta[last], gx[first], gx[last])
        out["amplitude_ratio"] = h1 / h0
        return out
    tau = np.sqrt(depth / GRAVITY)
    out["force_oscillation"], out["force_oscillation_period"] = force_oscillation(time, force, tau)
    force = running_mean(time, force, 0.25 * tau)
    peaks = force_peaks(time, force, prominence=0.2)
    i = int(np.nanargmax(force))
    out["force_max"] = float(force[i])
    out["t_force_max"] = float(time[i])
    out["force_peaks"] = len(peaks)
    if kind == "wall":
        out.update(asdict(wall_metrics(time, runup, eta[1:])))
        if crest_x is None:
            raise ValueError("a wall case's celerity needs crest_x, where the initial crest stands")
        out["celerity"] = celerity_from_start(time, eta[0], crest_x, gx[0], (time[0], out["t_runup_max"]))
        return out
    # curtain: gauges are [incident pair..., seaward, lee, lee pair...]
    t_r, r0 = crest(time, runup)
    out["runup_max"], out["t_runup_max"] = r0, t_r
    out.update(asdict(coefficients(time, eta[1], eta[2], gx[1], gx[2], structure_x, depth)))
    t_in = out["t_runup_max"]
    out["celerity"] = celerity(time, eta[0], eta[1], gx[0], gx[1], (time[0], t_in), (time[0], t_in))
    out["celerity_transmitted"] = celerity(time, eta[2], eta[3], gx[2], gx[3], (t_in, time[-1]), (t_in, time[-1]))
    out["celerity_long_wave"] = long_wave_speed(depth, out["H_i"])
    out["celerity_long_wave_transmitted"] = long_wave_speed(depth, out["H_t"])
    return out
