"""Per-particle-step cost of the ISPH step on one core, its split by stage, peak memory.

    python benchmarks/speed.py [--fidelity draft|paper|fine] [--steps 60]

Times ``steps`` steps of two scenes after a warm-up (numba compiled and cached): the
paper's curtain flume (eps = 0.3, d_immer/d = 0.5) and a vertical-wall flume (eps = 0.3).
Prints us per particle-step, PCG iterations per step, the split by stage (each numba
kernel is one call from Python, so cProfile times it) and the peak resident memory of the
process. The kernels are serial: numba threads (prange over the particles) were measured
slower on the 2-core development machine (README, Performance).
"""
from __future__ import annotations

import argparse
import cProfile
import pstats
import resource
import time

import numpy as np

import solver
from solver.particles import build_particles
from solver.step import ISPHState

STAGES = {  # kernel -> stage
    "build_neighbours": "neighbours", "predictor": "predictor", "wall_wetness": "density + divergence",
    "density_and_divergence": "density + divergence", "assemble_ppe": "PPE assembly", "solve_pcg": "PPE solve",
    "pressure_gradient": "gradient + corrector", "corrector": "gradient + corrector",
    "filter_surface_velocity": "filter + shifting", "shift_particles": "filter + shifting",
    "wall_pressure": "wall pressure",
}


def measure(name, scene, steps):
    particles = build_particles(scene)
    state = ISPHState(particles, scene.numerics, scene.spacing)
    for _ in range(5):
        state.advance(state.time_step())
    its = []
    profile = cProfile.Profile()
    start = time.perf_counter()
    profile.enable()
    for _ in range(steps):
        its.append(state.advance(state.time_step()).ppe_iterations)
    profile.disable()
    elapsed = time.perf_counter() - start
    split = {}
    for (_, _, func), (_, _, tottime, _, _) in pstats.Stats(profile).stats.items():
        stage = STAGES.get(func, "other (numpy, records)")
        split[stage] = split.get(stage, 0.0) + tottime
    total = sum(split.values())
    us = 1e6 * elapsed / (steps * particles.size)
    print(f"{name:8s} l0 = {scene.spacing * 100:.2f} cm  {particles.size:6d} particles  "
          f"{us:6.2f} us/particle-step  {np.mean(its):5.1f} PCG its/step")
    print("         split: " + ", ".join(f"{k} {100 * v / total:.0f}%" for k, v in
                                         sorted(split.items(), key=lambda kv: -kv[1])))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fidelity", default="paper", choices=["draft", "paper", "fine"])
    ap.add_argument("--steps", type=int, default=60)
    args = ap.parse_args()
    d = 0.2
    curtain = solver.Scene(depth=d, wave=solver.SolitaryWave(0.3), structure=solver.Curtain(4.0, 0.5), length=10.0,
                           fidelity=args.fidelity)
    wall = solver.Scene(depth=d, wave=solver.SolitaryWave(0.3), structure=solver.VerticalWall(), fidelity=args.fidelity)
    for name, scene in (("curtain", curtain), ("wall", wall)):
        measure(name, scene, args.steps)
    print(f"peak memory {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB")


if __name__ == "__main__":
    main()
