"""Per-particle-step cost and peak memory of the ISPH step, on one core.

    python benchmarks/speed.py [--fidelity draft|paper|fine] [--steps 100]

Times ``steps`` steps of two scenes after a warm-up (numba compiled and cached): the
paper's curtain flume (eps = 0.3, d_immer/d = 0.5) and a vertical-wall flume (eps = 0.3).
Prints us per particle-step, the ratio to the 1 us goal and to PySPH's SISPH (11 us on
our wall scene), PCG iterations per step and the peak resident memory of the process.
"""
from __future__ import annotations

import argparse
import resource
import time

import numpy as np

import solver
from solver.particles import build_particles
from solver.step import ISPHState

SISPH_US = 11.0
GOAL_US = 1.0


def measure(name, scene, steps):
    particles = build_particles(scene)
    state = ISPHState(particles, scene.numerics, scene.spacing)
    for _ in range(5):
        state.advance(state.time_step())
    its = []
    start = time.perf_counter()
    for _ in range(steps):
        its.append(state.advance(state.time_step()).ppe_iterations)
    elapsed = time.perf_counter() - start
    us = 1e6 * elapsed / (steps * particles.size)
    print(f"{name:8s} l0 = {scene.spacing * 100:.2f} cm  {particles.size:6d} particles  {us:6.2f} us/particle-step  "
          f"x{us / GOAL_US:5.1f} the 1 us goal  x{us / SISPH_US:4.2f} SISPH  {np.mean(its):5.1f} PCG its/step")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fidelity", default="paper", choices=["draft", "paper", "fine"])
    ap.add_argument("--steps", type=int, default=100)
    args = ap.parse_args()
    d = 0.2
    curtain = solver.Scene(depth=d, wave=solver.SolitaryWave(0.3), structure=solver.Curtain(4.0, 0.5), length=10.0,
                           fidelity=args.fidelity)
    wall = solver.Scene(depth=d, wave=solver.SolitaryWave(0.3), structure=solver.VerticalWall(), fidelity=args.fidelity)
    measure("curtain", curtain, args.steps)
    measure("wall", wall, args.steps)
    print(f"peak memory {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB")


if __name__ == "__main__":
    main()
