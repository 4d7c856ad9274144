"""Conservation of every case of a study, for every scene kind: the fluid's energy over time
(drift and dissipation) and the water's volume, against the limits a run must hold
(the trade issue's extremes: the energy never more than 1% of the wave's energy above its
start, the volume within 0.5% of its start). The tables of it are ``summary``'s.

    conservation     (E(t) - E(0)) / E_wave against t/tau, one line per case, the rise
                     limit drawn; E = kinetic + potential energy of the fluid (bed datum),
                     E_wave = E(0) less the same water at rest
"""
from __future__ import annotations

import numpy as np

from .stored import StoredCase, gaps
from .style import colours, figure, mark_gaps

ENERGY_RISE_LIMIT = 0.01  # of the wave's energy: the largest rise of the fluid's energy above its start
VOLUME_LIMIT = 0.005      # relative change of the water's volume (surface-height integral), start to end
FLOOR = -60.0             # %: the energy axis's lower end when a case falls further


def wave_energy(c: StoredCase) -> float:
    """The wave's energy (J/m) of a stored case: its energy at the start less that of the
    same water at rest, recovered from the stored budget (``analysis.budget``: the loss is
    (E(0) - E(end)) / E_wave, the rise (max E - E(0)) / E_wave)."""
    e = c.result.energy.values
    loss, rise = c.metric("energy_loss"), c.metric("energy_rise")
    if abs(loss) >= abs(rise) and loss != 0.0:
        return float((e[0] - e[-1]) / loss)
    return float((e.max() - e[0]) / rise) if rise != 0.0 else float("nan")


def energy_drift(c: StoredCase) -> np.ndarray:
    """(E(t) - E(0)) / E_wave of a stored case."""
    e = c.result.energy.values
    return (e - e[0]) / wave_energy(c)


def case_name(c: StoredCase) -> str:
    """The scene of a case in a few words: kind, eps, immersion, spacing."""
    v = c.case.values
    imm = f", d_immer/d = {v['immersion']:g}" if c.case.kind == "curtain" else ""
    return f"{c.case.kind} ε = {v['epsilon']:g}{imm}, d/{c.depth / c.settings['l0']:.0f}"


def within_limits(c: StoredCase) -> bool:
    """Whether a case's energy rise and volume change hold ``ENERGY_RISE_LIMIT`` and ``VOLUME_LIMIT``."""
    return c.metric("energy_rise") <= ENERGY_RISE_LIMIT and abs(c.metric("volume_change")) <= VOLUME_LIMIT


def fig_conservation(cases: list[StoredCase]):
    """The fluid's energy over time in % of the wave's energy, every finished case, with the
    rise limit; each case's rise, loss and volume change in its label."""
    done = [c for c in cases if c.result is not None]
    fig, ax = figure(figsize=(7.5, 4.2))
    low = 0.0
    for c, colour in zip(done, colours(len(done))):
        drift = 100.0 * energy_drift(c)
        low = min(low, drift.min())
        ax.plot(c.result.t.values / c.tau, drift, color=colour, lw=1.1,
                label=f"{case_name(c)}: rise {100 * c.metric('energy_rise'):.1f}%, lost "
                      f"{100 * c.metric('energy_loss'):.0f}%, volume {100 * c.metric('volume_change'):+.2f}%",
                gid=f"energy {c.case.case_id}")
    ax.axhline(100.0 * ENERGY_RISE_LIMIT, color="firebrick", ls="--", lw=1.0,
               label=f"limit: a rise of {100 * ENERGY_RISE_LIMIT:g}% of the wave's energy", gid="rise_limit")
    ax.axhline(0.0, color="k", lw=0.6)
    # a small wave in a long flume can lose several times its energy (a fall of the level by
    # a tenth of a percent is worth that much): the axis stops at FLOOR, the label gives the loss
    ax.set_ylim(bottom=max(low * 1.05, FLOOR) if low < 0.0 else -1.0)
    ax.set(xlabel="t / τ,  τ = √(d/g)", ylabel="(E(t) − E(0)) / E_wave  (%)",
           title="Energy of the fluid (kinetic + potential) against its start: drift and dissipation")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), fontsize=7, ncol=2, frameon=False)
    mark_gaps(fig, gaps(cases))
    return fig
