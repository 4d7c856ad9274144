"""Vertical-wall figures (paper section 6): Fig 2, run-up, attachment and detachment
against epsilon; Fig 3, the wall force about the time of maximum run-up."""
from __future__ import annotations

import numpy as np

from ..analysis import running_mean
from ..references import runup_su_mirie
from .stored import StoredCase, gaps
from .style import RAW_ALPHA, colours, figure, mark_gaps


def _finished(cases):
    return sorted((c for c in cases if c.complete), key=lambda c: c.case.values["epsilon"])


def fig2_wall_runup(cases: list[StoredCase]):
    """(a) eta_a/d, eta_d/d and maximum run-up eta_0/d against epsilon, with Su & Mirie's
    third-order run-up; (b) wall residence time t_r/tau."""
    done = _finished(cases)
    fig, (a, b) = figure(1, 2, figsize=(9.0, 3.6))
    eps = np.array([c.case.values["epsilon"] for c in done])
    for name, marker, label in (("runup_max", "o", "maximum run-up η0/d"), ("eta_attach", "^", "attachment ηa/d"),
                                ("eta_detach", "v", "detachment ηd/d")):
        a.plot(eps, [c.metric(name) / c.depth for c in done], marker, ls="-", lw=0.8, label=f"{label} (ISPH)",
               gid=name)
    grid = np.linspace(0.0, 0.78, 80)
    a.plot(grid, runup_su_mirie(grid), "k--", lw=1.0, label="run-up, Su & Mirie (1980), 3rd order", gid="su_mirie")
    a.set(xlabel="ε = a/d", ylabel="elevation at the wall / d", title="(a) run-up, attachment, detachment",
          xlim=(0, 0.8), ylim=(0, None))
    a.legend(loc="upper left")
    b.plot(eps, [c.metric("residence_time") / c.tau for c in done], "s-", lw=0.8, label="ISPH", gid="residence_time")
    b.set(xlabel="ε = a/d", ylabel="residence time t_r / τ,  τ = √(d/g)", title="(b) wall residence time t_d − t_a",
          xlim=(0, 0.8), ylim=(0, None))
    b.legend(loc="upper right")
    if done:
        fig.suptitle(f"Solitary wave reflecting from a vertical wall, d = {done[0].depth:g} m, "
                     f"l0 = d/{done[0].depth / done[0].settings['l0']:.0f} (paper Fig 2)", fontsize=9)
    mark_gaps(fig, gaps(cases))
    return fig


def fig3_wall_force(cases: list[StoredCase]):
    """Wall force F/(rho g d^2) against (t - t0)/tau, t0 = time of maximum run-up: the raw
    per-step series (thin) and its running mean over tau/4 (thick)."""
    done = _finished(cases)
    fig, ax = figure(figsize=(7.5, 4.2))
    for c, colour in zip(done, colours(len(done))):
        t = c.result.t.values
        f = c.result.force.values / c.rho_g_d2
        s = (t - c.metric("t_runup_max")) / c.tau
        eps = c.case.values["epsilon"]
        ax.plot(s, f, color=colour, lw=0.5, alpha=RAW_ALPHA, gid=f"raw eps={eps:g}")
        ax.plot(s, running_mean(t, f, 0.25 * c.tau), color=colour, lw=1.5, label=f"ε = {eps:g}",
                gid=f"mean eps={eps:g}")
    ax.plot([], [], color="grey", lw=0.5, alpha=RAW_ALPHA, label="raw, every step")
    ax.plot([], [], color="grey", lw=1.5, label="running mean over τ/4")
    ax.set(xlabel="(t − t0) / τ,  t0 = time of maximum run-up, τ = √(d/g)", ylabel="wall force F / (ρ g d²)",
           xlim=(-6, 6), ylim=(0, None), title="Force on a vertical wall about maximum run-up (paper Fig 3)")
    ax.legend(loc="upper left", ncol=2)
    mark_gaps(fig, gaps(cases))
    return fig
