"""Where the curtain force's spikes come from (#11): runs one curtain case step by step,
finds the steps where the net force jumps furthest above its level of the six steps
before (one per event), and draws, for each, the particles round the curtain coloured by
pressure (the free-surface particles ringed) and both faces' wall pressures, six steps
before the jump and at it.

    python benchmarks/force_spikes.py [--epsilon 0.6] [--immersion 0.5] [--fidelity draft]
                                      [--top 3] [--out benchmarks/results/force_spikes]

Prints each jump (t/tau, the force before and at it in rho g d^2, the time step, PCG
iterations) and writes ``spike<N>.png`` per jump into ``--out``. The scene is the
curtain_sweep study's (d = 0.2 m, 8.2 m flume, curtain at 4 m).
"""
from __future__ import annotations

import argparse
from collections import deque
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from solver.particles import LEE_FACE, SEAWARD_FACE, build_particles  # noqa: E402
from solver.probes import face_force  # noqa: E402
from solver.scene import FIDELITY_DEPTH_FRACTION  # noqa: E402
from solver.step import ISPHState  # noqa: E402
from workbench.study import PAPER_CURTAIN, build_scene, default_duration, default_gauges  # noqa: E402

WINDOW = 0.12  # m either side of the curtain's plane drawn and stored
LEVEL_STEPS = 6  # the force's level before a step: the median of this many steps before it
KEPT = 200  # candidate jumps held while running (the largest half kept when full)
SEPARATION = 0.1  # tau: jumps closer than this are one event


def run(values: dict):
    """(scene, particles, [(jump, before, at)], t, force): every step's net force and, for
    the largest jumps above its level (one per event, largest first), the particle state
    round the curtain LEVEL_STEPS steps before the jump and at it."""
    scene = build_scene("curtain", values, with_gauges=False)
    duration = default_duration("curtain", scene, default_gauges("curtain", values))
    parts = build_particles(scene)
    state = ISPHState(parts, scene.numerics, scene.spacing)
    nf, scale = parts.n_fluid, scene.numerics.rho0 * scene.numerics.gravity * scene.depth**2
    jumps, times, force, recent, t = [], [], [], deque(maxlen=LEVEL_STEPS), 0.0
    while t < duration:
        dt = state.time_step()
        info = state.advance(dt)
        t += dt
        f = face_force(state.p, parts.face, nf, state.na, scene.spacing, SEAWARD_FACE, LEE_FACE) / scale
        near = np.flatnonzero(np.abs(state.x[:nf] - scene.structure.x) < WINDOW)
        now = dict(t=t, f=f, dt=dt, its=info.ppe_iterations, x=state.x[near], y=state.y[near], p=state.p[near],
                   u=state.u[near], v=state.v[near], surface=state.surface[near], wall_p=state.p[nf:state.na].copy())
        if len(force) > LEVEL_STEPS:
            jumps.append((f - float(np.median(force[-LEVEL_STEPS:])), recent[0], now))
            if len(jumps) > KEPT:
                jumps = sorted(jumps, key=lambda j: -j[0])[:KEPT // 2]
        times.append(t)
        force.append(f)
        recent.append(now)
    events = []  # the largest jumps, one per event (steps of one event lie within SEPARATION)
    for jump in sorted(jumps, key=lambda j: -j[0]):
        if all(abs(jump[2]["t"] - e[2]["t"]) > SEPARATION * np.sqrt(scene.depth / scene.numerics.gravity)
               for e in events):
            events.append(jump)
    return scene, parts, events, np.array(times), np.array(force)


def draw(scene, parts, jump, path: Path):
    _, before, at = jump
    d, tau = scene.depth, np.sqrt(scene.depth / scene.numerics.gravity)
    rho_g_d = scene.numerics.rho0 * scene.numerics.gravity * d
    wall = slice(parts.n_fluid, parts.n_active)
    wall_y, face = parts.y[wall], parts.face[wall]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8))
    for ax, s, name in zip(axes[:2], (before, at), (f"{LEVEL_STEPS} steps before", "the jump")):
        dots = ax.scatter(s["x"] / d, s["y"] / d, c=s["p"] / rho_g_d, s=12, cmap="viridis", vmin=0, vmax=1.6)
        ax.scatter(s["x"][s["surface"]] / d, s["y"][s["surface"]] / d, s=28, facecolors="none", edgecolors="r",
                   lw=0.5)
        ax.axvline(scene.structure.x / d, color="k", lw=0.8)
        ax.set(title=f"{name}: t/τ {s['t'] / tau:.3f}, F {s['f']:.3f} ρgd²", xlabel="x / d", ylabel="y / d",
               aspect="equal")
        fig.colorbar(dots, ax=ax, label="p / (ρ g d)  (red rings: free surface)")
    for s, ls in ((before, "--"), (at, "-")):
        for which, colour, label in ((SEAWARD_FACE, "tab:blue", "seaward"), (LEE_FACE, "tab:green", "lee")):
            sel = np.flatnonzero(face == which)
            sel = sel[np.argsort(wall_y[sel])]
            axes[2].plot(s["wall_p"][sel] / rho_g_d, wall_y[sel] / d, ls, color=colour,
                         label=f"{label} face, t/τ {s['t'] / tau:.3f}")
    axes[2].set(xlabel="wall pressure p / (ρ g d)", ylabel="y / d", title="the curtain's faces")
    axes[2].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--epsilon", type=float, default=0.6)
    ap.add_argument("--immersion", type=float, default=0.5)
    ap.add_argument("--fidelity", default="draft", choices=sorted(FIDELITY_DEPTH_FRACTION))
    ap.add_argument("--top", type=int, default=3, help="jumps drawn (default 3)")
    ap.add_argument("--out", default="benchmarks/results/force_spikes")
    args = ap.parse_args()
    d = PAPER_CURTAIN["depth"]
    values = dict(PAPER_CURTAIN, length=8.2, epsilon=args.epsilon, immersion=args.immersion,
                  l0=d * FIDELITY_DEPTH_FRACTION[args.fidelity])
    scene, parts, jumps, t, force = run(values)
    tau = np.sqrt(d / scene.numerics.gravity)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"curtain eps {args.epsilon:g}, d_immer/d {args.immersion:g}, {args.fidelity} (l0 = d/"
          f"{1 / FIDELITY_DEPTH_FRACTION[args.fidelity]:.0f}): {t.size} steps, raw force max {force.max():.3f} "
          f"rho g d^2 at t/tau {t[force.argmax()] / tau:.3f}")
    for n, jump in enumerate(jumps[:args.top], 1):
        size, before, at = jump
        print(f"jump {n}: t/tau {at['t'] / tau:.3f}  force {before['f']:.3f} -> {at['f']:.3f} rho g d^2 "
              f"({size:+.3f} above its level)  dt {at['dt']:.2e} s  PCG its {at['its']}  -> {out}/spike{n}.png")
        draw(scene, parts, jump, out / f"spike{n}.png")


if __name__ == "__main__":
    main()
