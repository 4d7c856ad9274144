"""Validation against exact theory (issue #2, checks 2-4), at a chosen fidelity.

    python benchmarks/validate.py [--fidelity paper] [--checks propagation,wall,extreme]

Prints, for each check, the measured numbers beside theory:
  propagation  eps = 0.3 over 20 d of flat flume: celerity vs the exact (Clamond-Dutykh)
               value, crest height after 20 d vs at the start
  wall         eps = 0.1 ... 0.7 against a vertical wall: maximum run-up vs Su & Mirie
               (1980), attachment < maximum < detachment, force maxima (running mean over
               tau/4, maxima standing out by 2% of the largest: single or double)
  extreme      eps = 0.75 against the wall: runs to the end without blow-up
Every line states the resolution (l0, particles) and cost (steps, wall seconds, us per
particle-step) it was made with.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

import solver
from solver.waves import exact_solitary_wave, su_mirie_runup
from workbench.analysis import celerity, crest, force_peaks, running_mean, wall_metrics
from workbench.study import default_gauges

D, G = 0.2, 9.81
TAU = np.sqrt(D / G)


def cost(r) -> str:
    return (f"[l0 = d/{D / r.settings['l0']:.0f}, {r.n_particles} particles, {r.n_steps} steps, "
            f"{r.wall_seconds:.0f} s, {r.us_per_particle_step:.2f} us/particle-step]")


def propagation(fidelity):
    eps = 0.3
    x0 = 14.5 * D
    gauges = tuple(x0 + k * 5 * D for k in range(5))
    scene = solver.Scene(depth=D, wave=solver.SolitaryWave(eps, crest_x=x0), length=x0 + 34 * D,
                         fidelity=fidelity, gauges=gauges)
    c_exact = exact_solitary_wave(eps).froude * np.sqrt(G * D)
    r = solver.simulate(scene, 22 * D / c_exact)
    c = celerity(r.time, r.eta[1], r.eta[4], gauges[1], gauges[4])
    _, h0 = crest(r.time, r.eta[0])
    _, h1 = crest(r.time, r.eta[4])
    print(f"propagation eps=0.3, 20 d: celerity {c:.4f} m/s vs exact {c_exact:.4f} ({100 * (c / c_exact - 1):+.2f}%), "
          f"crest {h1 / D:.4f} d after 20 d vs {h0 / D:.4f} d at start ({100 * (h1 / h0 - 1):+.2f}%) {cost(r)}")


def wall(fidelity, eps, span=10.0):
    length = 2 * span * D
    gauges = default_gauges("wall", dict(depth=D, length_m=length))
    scene = solver.Scene(depth=D, wave=solver.SolitaryWave(eps, crest_x=span * D), structure=solver.VerticalWall(),
                         length=length, fidelity=fidelity, gauges=tuple(gauges))
    c = exact_solitary_wave(eps).froude * np.sqrt(G * D)
    r = solver.simulate(scene, span * D / c + 10 * TAU)
    m = wall_metrics(r.time, r.runup, r.eta[1:])
    peaks = force_peaks(r.time, running_mean(r.time, r.force, 0.25 * TAU), prominence=0.02)
    f = ", ".join(f"{(t - m.t_runup_max) / TAU:+.2f} tau: {v / (1000 * G * D * D):.3f}" for t, v in peaks)
    sm = su_mirie_runup(eps)
    order = "ok" if m.t_attach < m.t_runup_max < m.t_detach else "WRONG ORDER"
    print(f"wall eps={eps}: run-up {m.runup_max / D:.4f} d vs Su & Mirie {sm:.4f} ({100 * (m.runup_max / D / sm - 1):+.1f}%), "
          f"eta_a {m.eta_attach / D:.3f} d, eta_d {m.eta_detach / D:.3f} d, t_r {m.residence_time / TAU:.2f} tau "
          f"[{order}]; force maxima (t - t0, F/rho g d^2): {f} {cost(r)}")
    return r


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fidelity", default="paper", choices=["draft", "paper", "fine"])
    ap.add_argument("--checks", default="propagation,wall,extreme")
    ap.add_argument("--epsilons", default="0.1,0.3,0.5,0.6,0.7")
    args = ap.parse_args()
    checks = args.checks.split(",")
    start = time.perf_counter()
    if "propagation" in checks:
        propagation(args.fidelity)
    if "wall" in checks:
        for eps in (float(e) for e in args.epsilons.split(",")):
            wall(args.fidelity, eps)
    if "extreme" in checks:
        try:
            r = wall(args.fidelity, 0.75)
            print(f"extreme eps=0.75: ran to the end, no blow-up {cost(r)}")
        except solver.SimulationError as exc:
            print(f"extreme eps=0.75: BLOW-UP: {exc}")
    print(f"total {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
