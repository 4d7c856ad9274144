"""How steady is the force on a curtain from one step to the next? (structures issue #11)

    python benchmarks/face_loads.py [--l0-fraction 12] [--epsilon 0.6] [--immersion 0.75]
                                    [--start 1.4] [--end 2.6] [key=value ...]

Runs the paper's curtain scene (d = 0.2 m, 10 m flume, curtain at 4 m) at l0 = d / fraction
and, every step from ``start`` to ``end`` seconds, sums each face's wall pressures (the
stored force, ``probes.face_force``). Prints, in rho g d^2, the step-to-step noise (std of
successive differences / sqrt 2) of the seaward and lee loads and of the net force, the
net force's raw maximum and tau/4 running-mean maximum and their ratio, and its
lattice-rate oscillation: the rms of the net force less its tau-wide running mean, smoothed
over tau/20 (the knob screen's measure, docs/curtain_cases.md "The oscillation is the curtain's"), and
that rms over the running-mean maximum. ``key=value`` pairs change ``solver.Numerics``
(e.g. ``tip_crossing=0 surface_ramp=0``: the switches at the tip and at the free surface
that the defaults replaced). A scratch change of the solver is tried by running this with
``PYTHONPATH`` on a worktree that holds it (``benchmarks/results/oscillation_tries/``).
About a minute at draft.
"""
from __future__ import annotations

import argparse

import numpy as np

import solver
from solver.particles import LEE_FACE, SEAWARD_FACE, build_particles
from solver.step import ISPHState
from workbench.analysis import running_mean
from workbench.study import numerics_changes

D, G, RHO = 0.2, 9.81, 1000.0


def curtain_state(l0_fraction, epsilon, immersion, changes):
    """(state at t = 0, its particles, the seaward face's and the lee face's wall
    particles) of the paper's curtain scene at l0 = d / ``l0_fraction``."""
    l0 = D / l0_fraction
    scene = solver.Scene(depth=D, wave=solver.SolitaryWave(epsilon), length=10.0, l0=l0,
                         structure=solver.Curtain(x=4.0, immersion=immersion), numerics=solver.Numerics(**changes))
    parts = build_particles(scene)
    face = parts.face[:parts.n_active]
    return (ISPHState(parts, scene.numerics, l0), parts, np.flatnonzero(face == SEAWARD_FACE),
            np.flatnonzero(face == LEE_FACE))


def face_loads(l0_fraction, epsilon, immersion, start, end, changes):
    """(times, seaward load, lee load) in N/m, every step from ``start`` to ``end``."""
    state, parts, seaward, lee = curtain_state(l0_fraction, epsilon, immersion, changes)
    l0 = parts.spacing
    t, rows = 0.0, []
    while t < end:
        dt = state.time_step()
        state.advance(dt)
        t += dt
        if t >= start:
            rows.append((t, state.p[seaward].sum() * l0, state.p[lee].sum() * l0))
    return np.array(rows).T


def wobble(t, net):
    """The lattice-rate oscillation of the series ``net`` at times ``t``: less its tau-wide
    running mean, smoothed over tau/20 (the knob screen's measure; its std is the rms printed)."""
    tau = np.sqrt(D / G)
    return running_mean(t, net - running_mean(t, net, tau), 0.05 * tau)


def noise(series):
    return float(np.std(np.diff(series)) / np.sqrt(2.0))


def scene_parser(description, epsilon=0.6, start=1.4):
    """The command line of a curtain benchmark run over a time window: spacing, wave,
    immersion, window and ``key=value`` Numerics changes."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--l0-fraction", type=float, default=12.0, help="d / l0 (default 12: draft)")
    ap.add_argument("--epsilon", type=float, default=epsilon)
    ap.add_argument("--immersion", type=float, default=0.75)
    ap.add_argument("--start", type=float, default=start, help="s; the wave reaches the curtain at ~1.3 s")
    ap.add_argument("--end", type=float, default=2.6, help="s")
    ap.add_argument("changes", nargs="*", help="Numerics changes, key=value")
    return ap


def main():
    args = scene_parser(__doc__.splitlines()[0]).parse_args()
    changes = numerics_changes(args.changes)
    t, sea, lee = face_loads(args.l0_fraction, args.epsilon, args.immersion, args.start, args.end, changes)
    unit = RHO * G * D * D
    sea, lee = sea / unit, lee / unit
    net = sea - lee
    tau = np.sqrt(D / G)
    mean = running_mean(t, net, 0.25 * tau)
    oscillation = wobble(t, net)
    print(f"curtain eps {args.epsilon:g}, d_immer/d {args.immersion:g}, l0 = d/{args.l0_fraction:g}, "
          f"t = {args.start:g}-{args.end:g} s, {t.size} steps, {' '.join(args.changes) or 'defaults'} "
          f"(forces in rho g d^2)")
    print(f"step-to-step noise: seaward {noise(sea):.4f}, lee {noise(lee):.4f}, net {noise(net):.4f} "
          f"({100 * noise(net) / mean.max():.1f}% of the running-mean maximum)")
    print(f"net force: raw maximum {net.max():.3f}, tau/4 running-mean maximum {mean.max():.3f}, "
          f"raw/mean {net.max() / mean.max():.2f}")
    print(f"oscillation about the tau-wide running mean (smoothed over tau/20): rms {oscillation.std():.4f}, "
          f"{oscillation.std() / mean.max():.4f} of the running-mean maximum")


if __name__ == "__main__":
    main()
