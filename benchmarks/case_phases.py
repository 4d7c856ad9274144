"""Each pass of a whole curtain case timed phase by phase: where a case's later steps cost more.

    python benchmarks/case_phases.py [--epsilon 0.3] [--immersion 0.5] [--fidelity paper] [--phase 250]
    python benchmarks/case_phases.py --whole    the whole case alone, no pass timed: the issue's measure

Runs one case of the ``curtain_sweep`` study (its flume, crest and duration) through
``solver.simulate`` after a warm-up call that compiles (or loads numba's cache), times every
call of each numba pass and every step, and prints, for each ``phase`` steps, the mean step
and each pass's share of it (ms a step), the rest (numpy work between the passes, the
probes, the volume hold) and the PCG's iterations; then the whole run's us per
particle-step. ``speed.py``'s tens of steps see the initial lattice only; here the water
disorders as the wave passes, the rows gain pairs (44.6 a row on the paper curtain's
lattice, 47.7 from step 1,500) and branches that followed the lattice's pattern stop
predicting (``docs/performance.md``). With ``--whole`` no pass is timed: the whole run's
wall seconds x 1e6 / (particles x steps) alone, the performance issue's figure for a whole
case (probes and records included, compilation left out by the warm-up call). Numba's
threads as set (``NUMBA_NUM_THREADS=1`` for one).
"""
from __future__ import annotations

import argparse
import time

import numba
import numpy as np

import solver
from solver import threads
from solver.step import ISPHState
from workbench.study import load_study


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--epsilon", type=float, default=0.3)
    ap.add_argument("--immersion", type=float, default=0.5)
    ap.add_argument("--fidelity", default="paper", choices=["draft", "paper", "fine"])
    ap.add_argument("--phase", type=int, default=250, help="steps a phase (default 250)")
    ap.add_argument("--whole", action="store_true", help="time the whole run only, no pass timed")
    args = ap.parse_args()
    study = load_study("curtain_sweep", fidelity=args.fidelity)
    case = next(c for c in study.cases if abs(c.values["epsilon"] - args.epsilon) < 1e-9
                and abs(c.values["immersion"] - args.immersion) < 1e-9)
    solver.simulate(case.scene(), 0.01)
    if args.whole:
        result = solver.simulate(case.scene(), case.duration)
        print(f"curtain, {args.fidelity}, eps {args.epsilon:g}, d_immer/d {args.immersion:g}: {result.n_particles} "
              f"particles, {result.n_steps} steps on {numba.get_num_threads()} thread(s), the whole run "
              f"{result.wall_seconds:.1f} s, {result.us_per_particle_step:.3f} us per particle-step")
        return
    phase = [0]
    calls: dict = {}
    steps: dict = {}
    untimed_pass, untimed_step = threads.Threaded.__call__, ISPHState.advance

    def timed_pass(self, *a):
        start = time.perf_counter()
        out = untimed_pass(self, *a)
        calls.setdefault((phase[0], self.__name__), []).append(time.perf_counter() - start)
        return out

    def timed_step(self, dt):
        start = time.perf_counter()
        out = untimed_step(self, dt)
        steps.setdefault(phase[0], []).append(time.perf_counter() - start)
        phase[0] = self.steps // args.phase
        return out

    threads.Threaded.__call__, ISPHState.advance = timed_pass, timed_step
    result = solver.simulate(case.scene(), case.duration)
    threads.Threaded.__call__, ISPHState.advance = untimed_pass, untimed_step
    names = sorted({name for _, name in calls} - {"_invert_map"})  # the wave's set-up, before the steps
    print(f"curtain, {args.fidelity}, eps {args.epsilon:g}, d_immer/d {args.immersion:g}: {result.n_particles} "
          f"particles, {result.n_steps} steps on {numba.get_num_threads()} thread(s); ms a step, by phases of "
          f"{args.phase} steps")
    print("steps       step " + " ".join(f"{n[:10]:>10s}" for n in names) + "   rest  PCG its")
    its = result.ppe_iterations[1:]
    for k in sorted(steps):
        step = 1e3 * np.mean(steps[k])
        parts = [1e3 * np.sum(calls.get((k, n), [0.0])) / len(steps[k]) for n in names]
        first = k * args.phase
        print(f"{first:5d}- {step:7.2f} " + " ".join(f"{v:10.2f}" for v in parts)
              + f" {step - sum(parts):6.2f} {its[first:first + args.phase].mean():8.2f}")
    print(f"whole run: {result.wall_seconds:.1f} s, {result.us_per_particle_step:.3f} us per particle-step "
          f"(the timers' own cost included)")


if __name__ == "__main__":
    main()
