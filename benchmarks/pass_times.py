"""Each pass of the ISPH step timed on its own over the steps of a run, and the step.

    python benchmarks/pass_times.py [--fidelity paper] [--steps 40]

Runs the paper's curtain scene (eps = 0.3, d_immer/d = 0.5, the study's 8.2 m flume) for
five steps, then times each of ``steps`` steps and every call of each numba pass within
them, and prints the fastest and the median of each (ms), the step's in us per
particle-step as well. On a VM whose cores are shared the median moves by tens of percent
from one run to the next; the fastest of tens of calls is the least disturbed, and two
solvers are compared by running this with each in turn a few times (``PYTHONPATH``).
Numba's threads as set (``NUMBA_NUM_THREADS=1`` for one).
"""
from __future__ import annotations

import argparse
import time

import numba
import numpy as np

import solver
from solver import threads
from solver.particles import build_particles
from solver.step import ISPHState

PASSES = ("summation_density", "assemble_ppe", "pressure_gradient", "shift_particles", "build_neighbours",
          "solve_pcg", "filter_surface_velocity", "surface_degree")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fidelity", default="paper", choices=["draft", "paper", "fine"])
    ap.add_argument("--steps", type=int, default=40)
    args = ap.parse_args()
    calls: dict = {}
    untimed = threads.Threaded.__call__

    def timed(self, *a):
        start = time.perf_counter()
        out = untimed(self, *a)
        calls.setdefault(self.__name__, []).append(time.perf_counter() - start)
        return out

    threads.Threaded.__call__ = timed
    scene = solver.Scene(depth=0.2, wave=solver.SolitaryWave(0.3), structure=solver.Curtain(4.0, 0.5), length=8.2,
                         fidelity=args.fidelity)
    state = ISPHState(build_particles(scene), scene.numerics, scene.spacing)
    for _ in range(5):  # compiled (or loaded from the cache) and past the first step's extra table
        state.advance(state.time_step())
    calls.clear()
    steps = []
    for _ in range(args.steps):
        start = time.perf_counter()
        state.advance(state.time_step())
        steps.append(time.perf_counter() - start)
    steps = np.array(steps) * 1e3
    n = state.x.size
    print(f"curtain, {args.fidelity}: {n} particles, {args.steps} steps on {numba.get_num_threads()} "
          f"thread(s); fastest / median (ms)")
    print(f"  step {steps.min():7.2f} / {np.median(steps):7.2f}   ({1e3 * steps.min() / n:.2f} / "
          f"{1e3 * np.median(steps) / n:.2f} us per particle-step)")
    for name in PASSES:
        t = np.array(calls.get(name, [np.nan])) * 1e3
        print(f"  {name:24s} {t.min():7.2f} / {np.median(t):7.2f}")


if __name__ == "__main__":
    main()
