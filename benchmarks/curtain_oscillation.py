"""The curtain force's lattice-rate oscillation on one scene, for trying a setting or a
scratch change of the solver against it (README "The oscillation is the curtain's"):

    python benchmarks/curtain_oscillation.py [--spacing 12] [--eps 0.6] [--immersion 0.75] [key=value ...]

Curtain scene of the paper (d = 0.2 m, 10 m flume, curtain at 4 m), l0 = d/spacing, run to
2.6 s with ``solver.Numerics`` changed by ``key=value``. Over t = 1.4-2.6 s (the wave's
passage of the curtain) it prints, in rho g d^2, the rms of the net force less its
tau-wide running mean, smoothed over tau/20 (the knob screen's measure), that rms over
the tau/4 running mean's maximum in the window, the raw maximum over that maximum, and the
maximum itself. A scratch change is tried by running this with ``PYTHONPATH`` set to a
worktree that holds it (e.g. ``benchmarks/results/oscillation_tries/*.patch`` applied).
"""
from __future__ import annotations

import argparse

import numpy as np

import solver
from solver.particles import LEE_FACE, SEAWARD_FACE, build_particles
from solver.step import ISPHState
from workbench.analysis import running_mean
from workbench.study import numerics_changes

DEPTH, G, RHO = 0.2, 9.81, 1000.0
WINDOW = (1.4, 2.6)  # s


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--spacing", type=float, default=12.0, help="particles per depth d/l0 (default 12)")
    ap.add_argument("--eps", type=float, default=0.6)
    ap.add_argument("--immersion", type=float, default=0.75, help="d_immer/d")
    ap.add_argument("changes", nargs="*", help="Numerics changes, key=value")
    args = ap.parse_args()
    changes = numerics_changes(args.changes)
    l0 = DEPTH / args.spacing
    scene = solver.Scene(depth=DEPTH, wave=solver.SolitaryWave(args.eps), length=10.0, l0=l0,
                         structure=solver.Curtain(x=4.0, immersion=args.immersion),
                         numerics=solver.Numerics(**changes))
    particles = build_particles(scene)
    state = ISPHState(particles, scene.numerics, l0)
    face = particles.face[:particles.n_active]
    seaward, lee = np.flatnonzero(face == SEAWARD_FACE), np.flatnonzero(face == LEE_FACE)
    t, times, force = 0.0, [], []
    while t < WINDOW[1]:
        dt = state.time_step()
        state.advance(dt)
        t += dt
        if t >= WINDOW[0]:
            times.append(t)
            force.append((state.p[seaward].sum() - state.p[lee].sum()) * l0 / (RHO * G * DEPTH**2))
    times, force = np.array(times), np.array(force)
    tau = np.sqrt(DEPTH / G)
    wobble = running_mean(times, force - running_mean(times, force, tau), 0.05 * tau)
    peak = running_mean(times, force, 0.25 * tau).max()
    print(f"d/{args.spacing:g} eps {args.eps} d_immer/d {args.immersion} {changes}: oscillation rms "
          f"{wobble.std():.4f} rho g d^2, {wobble.std() / peak:.4f} of the tau/4 maximum {peak:.3f}; "
          f"raw/mean {force.max() / peak:.3f}")


if __name__ == "__main__":
    main()
