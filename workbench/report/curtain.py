"""Curtain-breakwater figures (paper section 7): Fig 4 particle snapshots, Fig 5
transmitted wave profiles, Fig 6 Kt, Kd and Kr against immersion, Figs 7 and 8 the net
force on the curtain."""
from __future__ import annotations

import numpy as np
from matplotlib.patches import Rectangle

from solver.waves import boussinesq_surface, exact_solitary_wave

from ..analysis import crest, running_mean
from ..references import PAPER_KD, PAPER_KR, PAPER_KT, kriebel_bollmann, wiegel_kt
from .stored import StoredCase, gaps
from .style import RAW_ALPHA, colours, figure, mark_gaps, shared_legend

VERTICAL_EXAGGERATION = 4.0
WINDOW = 15.0       # d either side of the curtain in the particle plots
PRESSURE_MAX = 1.5  # colour scale top, rho g d
LEE_GAUGE = 2       # index of the gauge x_c + 10 d (study.default_gauges)


def _by(cases, **values):
    return [c for c in cases if all(abs(c.case.values.get(k, np.nan) - v) < 1e-9 for k, v in values.items())]


def epsilons(cases):
    return sorted({c.case.values["epsilon"] for c in cases})


def _immersions(cases):
    return sorted({c.case.values["immersion"] for c in cases})


def particle_field(c: StoredCase, frame, snaps):
    """(x - x_curtain)/d, y/d and p/(rho g d) of one snapshot's fluid particles within the
    plots' window about the curtain."""
    d = c.depth
    x = (snaps.x.values[frame] - c.settings["curtain_x"]) / d
    near = np.abs(x) < WINDOW + 1.0
    return x[near], snaps.y.values[frame][near] / d, snaps.p.values[frame][near] / (c.rho_g_d2 / d)


def draw_particles(ax, c: StoredCase, frame, snaps):
    """Fluid particles of one snapshot coloured by p/(rho g d), the curtain as modelled
    (its wall-particle band, from the effective tip to above any run-up)."""
    s = c.settings
    d, l0 = c.depth, s["l0"]
    x, y, p = particle_field(c, frame, snaps)
    art = ax.scatter(x, y, c=p, s=0.6, lw=0, cmap="viridis", vmin=0.0, vmax=PRESSURE_MAX, rasterized=True)
    tip = 1.0 - s["immersion_effective"]
    ax.add_patch(Rectangle((-l0 / d, tip), 2 * l0 / d, 3.0, color="0.25", zorder=3))
    ax.axhline(1.0, color="0.5", lw=0.5, ls=":", zorder=0)
    ax.set_xlim(-WINDOW, WINDOW)
    ax.set_ylim(0.0, 1.0 + 2.2 * s["epsilon"] + 0.1)
    ax.set_aspect(VERTICAL_EXAGGERATION)
    return art


def stage_frames(c: StoredCase, times) -> list[tuple[str, int]]:
    """The snapshots nearest the paper's four stages (Fig 4 a-d), from the maximum run-up
    time t0: incident wave t0 - 5 tau, maximum run-up t0, run-down t0 + 3 tau, reflected and
    transmitted waves apart t0 + 12 tau (or the last snapshot)."""
    t0, tau = c.metric("t_runup_max"), c.tau
    stages = [("(a) incident wave", t0 - 5 * tau), ("(b) maximum run-up", t0), ("(c) run-down", t0 + 3 * tau),
              ("(d) reflected and transmitted waves", min(t0 + 12 * tau, times[-1]))]
    return [(name, int(np.argmin(np.abs(times - t)))) for name, t in stages]


def fig4_curtain_snapshots(cases: list[StoredCase], case_id: str | None):
    """Particle snapshots at the four stages, coloured by pressure (paper Fig 4)."""
    pick = [c for c in cases if c.case.case_id == case_id]
    snaps = pick[0].snapshots() if pick and pick[0].complete else None
    fig, axes = figure(4, 1, figsize=(9.0, 8.6), sharex=True)
    if snaps is None:
        fig.text(0.5, 0.5, "no particle snapshots stored for the [report] snapshots case", ha="center")
        mark_gaps(fig, [f"{pick[0].label()} ({pick[0].status})" if pick else "no [report] snapshots case"])
        return fig
    c = pick[0]
    times = snaps.t.values
    for ax, (name, k) in zip(axes, stage_frames(c, times)):
        art = draw_particles(ax, c, k, snaps)
        ax.set_title(f"{name}: t = {times[k]:.2f} s, t/τ = {times[k] / c.tau:.1f}", loc="left")
        ax.set_ylabel("y / d")
        ax.set_gid(f"frame {k}")
    axes[-1].set_xlabel("(x − x_curtain) / d")
    fig.colorbar(art, ax=list(axes), shrink=0.6, label="pressure p / (ρ g d)")
    fig.suptitle(f"Solitary wave at a curtain, {c.label()}, l0 = d/{c.depth / c.settings['l0']:.0f}; "
                 f"vertical exaggeration {VERTICAL_EXAGGERATION:g}× (paper Fig 4)", fontsize=9)
    return fig


def transmitted_profile(c: StoredCase):
    """(xi, eta/d, H/d, c_t) of the transmitted wave at the lee gauge x_c + 10 d: the time
    series turned into a profile about its crest, xi = -c_t (t - t_crest)/d (a wave of
    permanent form), c_t the measured transmitted celerity."""
    r = c.result
    t = r.t.values
    eta = r.eta.values[LEE_GAUGE] / c.depth
    start = c.metric("t_runup_max")
    t_crest, h = crest(t, eta, (start, t[-1]), interior=True)
    speed = c.metric("celerity_transmitted")
    xi = -speed * (t - t_crest) / c.depth
    keep = np.abs(xi) < 10.0
    return xi[keep], eta[keep], h, speed


def fig5_transmitted_profiles(cases: list[StoredCase]):
    """The transmitted wave, one panel per immersion, against the Boussinesq sech^2 wave
    and the exact solitary wave of the same height; measured celerity beside sqrt(g(d+H))."""
    imms = _immersions(cases)
    fig, axes = figure(2, 2, figsize=(9.0, 6.0), sharex=True, sharey=True, squeeze=False)
    axes = axes.ravel()
    eps_list = epsilons(cases)
    for ax, imm in zip(axes, imms):
        for eps, colour in zip(eps_list, colours(len(eps_list))):
            hit = [c for c in _by(cases, epsilon=eps, immersion=imm) if c.complete]
            if not hit:
                continue
            c = hit[0]
            xi, eta, h, speed = transmitted_profile(c)
            ax.plot(xi, eta, color=colour, lw=1.5, gid=f"isph eps={eps:g}",
                    label=f"ISPH ε = {eps:g}: H/d = {h:.3f}, c = {speed:.3f} m/s "
                          f"(√(g(d+H)) = {np.sqrt(c.gravity * c.depth * (1 + h)):.3f})")
            ref = np.linspace(-10, 10, 401)
            ax.plot(ref, boussinesq_surface(ref, h), color=colour, ls="--", lw=0.9, gid=f"boussinesq eps={eps:g}",
                    label="Boussinesq sech² of the same H" if eps == eps_list[0] else None)
            if 0.0 < h <= 0.78:
                ax.plot(ref, exact_solitary_wave(round(float(h), 4)).surface(ref), color=colour, ls=":", lw=1.2,
                        gid=f"exact eps={eps:g}", label="exact solitary wave of the same H" if eps == eps_list[0]
                        else None)
        ax.set_title(f"d_immer/d = {imm:g}", loc="left")
        ax.legend(loc="upper left", fontsize=6.5)
    for ax in axes[len(imms):]:
        ax.set_visible(False)
    for ax in axes[-2:]:
        ax.set_xlabel("(x − x_crest) / d")
    for ax in axes[::2]:
        ax.set_ylabel("η / d")
    axes[0].set_xlim(-10, 10)
    fig.suptitle("Transmitted solitary waves behind the curtain (paper Fig 5): the lee gauge's record at x_c + 10 d "
                 "as a profile, x − x_crest = −c (t − t_crest)", fontsize=9)
    mark_gaps(fig, gaps(cases))
    return fig


def fig6_coefficients(cases: list[StoredCase]):
    """(a) Kt, (b) Kd, (c) Kr against d_immer/d for each epsilon, from crest heights (Eq.
    20) and from energy fluxes, with the paper's values and long-wave estimates."""
    fig, axes = figure(1, 3, figsize=(11.0, 3.8), sharex=True)
    eps_list = epsilons(cases)
    for eps, colour in zip(eps_list, colours(len(eps_list))):
        done = sorted((c for c in _by(cases, epsilon=eps) if c.complete),
                      key=lambda c: c.case.values["immersion"])
        imm = [c.case.values["immersion"] for c in done]
        for ax, k in zip(axes, ("Kt", "Kd", "Kr")):
            ax.plot(imm, [c.metric(k) for c in done], "o-", color=colour, label=f"ε = {eps:g}, heights (Eq. 20)",
                    gid=f"{k} eps={eps:g}")
            ax.plot(imm, [c.metric(f"{k}_energy") for c in done], "s--", mfc="none", color=colour, lw=0.9,
                    label=f"ε = {eps:g}, energy fluxes", gid=f"{k}_energy eps={eps:g}")
    grid = np.linspace(0.0, 0.95, 60)
    kt_kb, kr_kb = kriebel_bollmann(grid)
    axes[0].plot(grid, wiegel_kt(grid), "k-", lw=0.8, label="Wiegel (1960) √(1 − D/h)")
    axes[0].plot(grid, kt_kb, "k-.", lw=0.8, label="Kriebel & Bollmann (1996), long waves")
    axes[2].plot(grid, kr_kb, "k-.", lw=0.8, label="Kriebel & Bollmann (1996), long waves")
    for ax, ref in zip(axes, (PAPER_KT, PAPER_KD, PAPER_KR)):
        ax.plot(list(ref), list(ref.values()), "r*", ms=10, label="Shao (paper), ε = 0.3", zorder=5)
    for ax, name in zip(axes, ("(a) transmission Kt", "(b) dissipation Kd", "(c) reflection Kr")):
        ax.set(xlabel="d_immer / d", ylim=(0, 1.05), xlim=(-0.03, 0.95))
        ax.set_title(name, loc="left")
    axes[0].set_ylabel("coefficient")
    shared_legend(fig, axes)
    fig.suptitle("Transmission, dissipation and reflection by a curtain breakwater (paper Fig 6)", fontsize=9)
    mark_gaps(fig, gaps(cases))
    return fig


def fig_curtain_force(cases: list[StoredCase], epsilon: float, number: int):
    """Net horizontal force on the curtain F/(rho g d^2) against t/tau, one curve per
    immersion: the stored per-step series (thin) with its running mean over tau/4 on top
    (paper Figs 7 and 8)."""
    sel = sorted(_by(cases, epsilon=epsilon), key=lambda c: c.case.values["immersion"])
    done = [c for c in sel if c.complete]
    fig, ax = figure(figsize=(7.5, 4.2))
    for c, colour in zip(done, colours(len(done))):
        t = c.result.t.values
        f = c.result.force.values / c.rho_g_d2
        imm = c.case.values["immersion"]
        ax.plot(t / c.tau, f, color=colour, lw=0.5, alpha=RAW_ALPHA, gid=f"raw imm={imm:g}")
        ax.plot(t / c.tau, running_mean(t, f, 0.25 * c.tau), color=colour, lw=1.5, label=f"d_immer/d = {imm:g}",
                gid=f"mean imm={imm:g}")
    ax.plot([], [], color="grey", lw=0.5, alpha=RAW_ALPHA, label="raw, every step (as stored)")
    ax.plot([], [], color="grey", lw=1.5, label="running mean over τ/4")
    if done:
        t0 = np.nanmean([c.metric("t_runup_max") for c in done]) / done[0].tau
        ax.set_xlim(max(0.0, t0 - 12), t0 + 12)
    ax.set(xlabel="t / τ,  τ = √(d/g)", ylabel="net force on the curtain F / (ρ g d²)",
           title=f"Net horizontal force on the curtain, ε = {epsilon:g} (paper Fig {number})")
    ax.legend(loc="upper left", ncol=2)
    mark_gaps(fig, gaps(sel))
    return fig
