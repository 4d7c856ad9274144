"""Per-particle-step cost of the ISPH step, its split by stage, PCG iterations, threads,
scaling with particle count and peak memory.

    python benchmarks/speed.py [--fidelity draft|paper|fine] [--steps 60] [--threads 1,2] [--repeat 1]
                               [--h-over-l0 2.0] [--kernel cubic] [--dummy-layers 3] [--viscosity 0]
                               [--ppe-tolerance 1e-4] [--density-relaxation 0.1]
    python benchmarks/speed.py --ladder [--steps 40] [--repeat 1] [--rounds 1]

The first form times a whole ``solver.simulate`` run of about ``steps`` steps (probes and
records included) of two scenes after a warm-up run (numba compiled and cached), at each
thread count: the paper's curtain flume (eps = 0.3, d_immer/d = 0.5) and a
vertical-wall flume (eps = 0.3), both d = 0.2 m. It prints us per particle-step, PCG
iterations per step, the speed-up over one thread, the split by stage (each numba kernel
is one call from Python, so cProfile times it) and the peak resident memory. With
``--repeat N`` each thread count runs N times, the counts in turn, and the fastest run
is kept (its split printed, all N listed): on a VM whose cores are shared with others a
single run scatters by +-10-25%, the fastest of a few is the least disturbed.
``--h-over-l0``, ``--kernel``, ``--dummy-layers``, ``--viscosity``, ``--ppe-tolerance`` and
``--density-relaxation`` set those numerics (the knobs that set the pairs per particle and
what each costs, the particles behind each wall, whether the predictor reads the pairs: at
nu0 = 0 it does not, and the PCG's work); each defaults to ``solver.Numerics``'s, so
``--viscosity 1e-6 --ppe-tolerance 1e-5 --density-relaxation 0.3`` times the scheme before
ef9188e in the same run.

``--ladder`` runs the wall scene over l0 = d/11 ... d/100 (5,159 to 316,379 particles:
the performance issue's 5,000 to 320,000; d/10 ... d/95 before, 4,395 to 286,111
particles, began below that range), one thread, each rung in a process of its own so that
its peak memory is its own, prints each rung's minor page faults a step (10,431 at d/100
before C = A P's rows were kept, 35 after: the set-up's, spread over the run), and fits the
per-step cost to N^k, N counted as every particle and as the fluid's alone: the dummy rows
behind the walls have no neighbour row of their own and cost almost nothing per step, and
with the walls they are 29% of the particles at d/11 but 4% at d/100, so the first fit's k
carries that change of the geometry as well as the cost. With ``--repeat N`` each rung runs
N times in its process and keeps the fastest (the process keeps the scene's fluid lattice,
so only its first run lays out the wave, minutes at d/80 and beyond: the ladder with
``--repeat 3`` runs in about 7 min). On 2026-12-18 the
fastest of three read every rung lower than single runs, the first most (1.37 against
1.60-1.85 us per particle-step at d/10, 2.62 against 2.80 at d/95), and N^1.135 against
1.108. A rung runs 40 steps: its first
steps solve the PPE from the wave's initial pressure in more iterations the finer the
spacing, which ten steps did not dilute (the quietest spell of 2026-12-18, one after the
other: 2.8-5.2 PCG iterations a step and N^1.119 over 10 steps a rung, 2.3-3.7 and N^1.105
over 40). With ``--rounds N`` the whole ladder runs N times over, one rung after another, and
each rung keeps its fastest run of all: a repeat within a rung's process follows the one
before at once, so a disturbed spell of the VM (tens of seconds to minutes) slows all of a
large rung's repeats, and the fit's k with them (2026-12-18, back to back, ``--repeat 3``:
N^1.088 with the d/100 rung at 1.99 us, then N^1.115 with it at 2.24).
"""
from __future__ import annotations

import argparse
import cProfile
import json
import pstats
import resource
import subprocess
import sys

import numba
import numpy as np

import solver
from solver.kernel import KERNELS
from solver.particles import build_particles
from solver.step import ISPHState

STAGES = {  # kernel -> stage
    "build_neighbours": "neighbours", "predictor": "predictor", "wall_wetness": "density",
    "summation_density": "density", "assemble_ppe": "PPE assembly + divergence", "solve_pcg": "PPE solve",
    "coarse_aggregates": "PPE solve", "pressure_gradient": "gradient + corrector", "corrector": "gradient + corrector",
    "filter_surface_velocity": "filter + shifting", "shift_particles": "filter + shifting",
    "wall_pressure": "wall pressure", "surface_degree": "PPE assembly + divergence",
    "surface_height": "probes", "_column_heights": "probes", "face_force": "probes", "waterline_particle": "probes",
}
D = 0.2
DEFAULT = solver.Numerics()
LADDER = (11, 14, 20, 28, 40, 56, 80, 100)  # particles per depth


def scenes(fidelity="paper", spacing=None, numerics=None):
    """The two scenes at a fidelity preset, or at the spacing ``spacing`` (m) when given."""
    numerics = numerics or solver.Numerics()
    curtain = solver.Scene(depth=D, wave=solver.SolitaryWave(0.3), structure=solver.Curtain(4.0, 0.5), length=10.0,
                           fidelity=fidelity, l0=spacing, numerics=numerics)
    wall = solver.Scene(depth=D, wave=solver.SolitaryWave(0.3), structure=solver.VerticalWall(), fidelity=fidelity,
                        l0=spacing, numerics=numerics)
    return {"curtain": curtain, "wall": wall}


def _tottime(profile) -> dict:
    return {func: tottime for (_, _, func), (_, _, tottime, _, _) in pstats.Stats(profile).stats.items()}


def measure(scene, steps, threads, split=True):
    """(SimulationResult, PCG iterations per step, {stage: share}, minor page faults per
    step) of a whole ``solver.simulate`` run of about ``steps`` steps (probes and records
    included), after a warm-up run that compiles everything; the split leaves out the run's
    set-up (building the particles), profiled on its own and subtracted. The faults count
    the set-up's too: a step that page-faults its work arrays in afresh shows as thousands a
    step (10,431 at d/100 before C = A P's rows were kept, ``pressure.coarse_work``)."""
    numba.set_num_threads(threads)
    state = ISPHState(build_particles(scene), scene.numerics, scene.spacing)
    duration = steps * state.time_step()
    solver.simulate(scene, 3 * state.time_step())
    setup, profile = cProfile.Profile(), cProfile.Profile()
    if split:
        setup.enable()
        ISPHState(build_particles(scene), scene.numerics, scene.spacing)
        setup.disable()
        profile.enable()
    faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    result = solver.simulate(scene, duration)
    faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt - faults
    profile.disable()
    shares = {}
    if split:
        once = _tottime(setup)
        for func, tottime in _tottime(profile).items():
            stage = STAGES.get(func, "other (numpy, records)")
            shares[stage] = shares.get(stage, 0.0) + max(0.0, tottime - once.get(func, 0.0))
        total = sum(shares.values())
        shares = {k: v / total for k, v in shares.items()}
    return result, float(np.mean(result.ppe_iterations[1:])), shares, faults / result.n_steps


def peak_mib():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def rung(per_depth, steps, repeat):
    """One rung of the ladder, the fastest of ``repeat`` runs, printed as JSON for the parent process."""
    scene = scenes(spacing=D / per_depth)["wall"]
    result, its, _, faults = min((measure(scene, steps, 1, split=False) for _ in range(repeat)),
                                 key=lambda run: run[0].us_per_particle_step)
    print(json.dumps({"per_depth": per_depth, "particles": result.n_particles, "fluid": result.n_fluid,
                      "us": result.us_per_particle_step, "its": its, "peak_mib": peak_mib(), "faults": faults}))


def _rung_line(row, spread=""):
    return (f"wall  l0 = d/{row['per_depth']:<3d} {row['particles']:7d} particles ({row['fluid']:7d} fluid)  "
            f"{row['us']:6.2f} us/particle-step  {row['us'] * row['particles'] / row['fluid']:6.2f} us/fluid-particle-step  "
            f"{row['its']:5.1f} PCG its/step  peak memory {row['peak_mib']:6.0f} MiB  "
            f"{row['faults']:6.0f} faults/step{spread}")


def ladder(steps, repeat, rounds):
    """The ladder ``rounds`` times over, each rung's fastest kept (every round's runs listed)."""
    runs = {per_depth: [] for per_depth in LADDER}
    for r in range(rounds):
        for per_depth in LADDER:
            out = subprocess.run([sys.executable, __file__, "--rung", str(per_depth), "--steps", str(steps),
                                  "--repeat", str(repeat)],
                                 capture_output=True, text=True, check=True).stdout
            runs[per_depth].append(json.loads(out.strip().splitlines()[-1]))
            print(("" if rounds == 1 else f"round {r + 1}/{rounds}  ") + _rung_line(runs[per_depth][-1]), flush=True)
    rows = [min(runs[per_depth], key=lambda row: row["us"]) for per_depth in LADDER]
    if rounds > 1:
        for row in rows:
            spread = f"  fastest of {rounds} rounds, " + " ".join(f"{run['us']:.2f}" for run in runs[row["per_depth"]])
            print(_rung_line(row, spread), flush=True)
    step_cost = np.array([r["us"] * r["particles"] for r in rows])
    for what in ("particles", "fluid"):
        n = np.array([r[what] for r in rows], float)
        k, _ = np.polyfit(np.log(n), np.log(step_cost), 1)
        print(f"step cost ~ N^{k:.3f} with N the {'' if what == 'particles' else 'fluid '}particles, {n[0]:.0f} to "
              f"{n[-1]:.0f} (least squares in log-log)")
    print(f"PCG iterations per step {min(r['its'] for r in rows):.1f}-{max(r['its'] for r in rows):.1f}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fidelity", default="paper", choices=["draft", "paper", "fine"])
    ap.add_argument("--steps", type=int, help="timed steps (default: 60, or 40 per rung of the ladder)")
    ap.add_argument("--threads", default="1,2", help="comma-separated thread counts (default 1,2)")
    ap.add_argument("--repeat", type=int, default=1,
                    help="measure each thread count this many times, in turn, and keep the fastest (default 1): "
                         "on a VM whose cores are shared, the least disturbed run")
    ap.add_argument("--ladder", action="store_true", help="the l0 ladder of the wall scene, one thread")
    ap.add_argument("--rounds", type=int, default=1,
                    help="run the ladder this many times over and keep each rung's fastest (default 1): a "
                         "disturbed spell of the VM then slows one run of a rung, not all its repeats")
    ap.add_argument("--h-over-l0", type=float, default=2.0, help="smoothing length h / l0 (default: the paper's 2)")
    ap.add_argument("--kernel", default="cubic", choices=list(KERNELS),
                    help="smoothing kernel (default: the paper's cubic spline)")
    ap.add_argument("--dummy-layers", type=int, default=3, help="dummy layers behind each wall (default 3)")
    ap.add_argument("--viscosity", type=float, default=DEFAULT.viscosity,
                    help=f"laminar viscosity nu0, m2/s (default {DEFAULT.viscosity:g})")
    ap.add_argument("--ppe-tolerance", type=float, default=DEFAULT.ppe_tolerance,
                    help=f"the PCG's relative residual (default {DEFAULT.ppe_tolerance:g})")
    ap.add_argument("--density-relaxation", type=float, default=DEFAULT.density_relaxation,
                    help=f"the PPE source's density term (default {DEFAULT.density_relaxation:g})")
    ap.add_argument("--rung", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.rounds < 1 or args.repeat < 1:
        ap.error(f"--rounds and --repeat take 1 or more (got {args.rounds}, {args.repeat})")
    if args.rung:
        return rung(args.rung, args.steps, args.repeat)
    if args.ladder:
        return ladder(args.steps or 40, args.repeat, args.rounds)
    args.steps = args.steps or 60
    threads = [int(t) for t in args.threads.split(",")]
    numerics = solver.Numerics(h_over_l0=args.h_over_l0, kernel=args.kernel, dummy_layers=args.dummy_layers,
                               viscosity=args.viscosity, ppe_tolerance=args.ppe_tolerance,
                               density_relaxation=args.density_relaxation)
    print(f"numerics: h/l0 {numerics.h_over_l0:g}, {numerics.kernel}, {numerics.dummy_layers} dummy layers, "
          f"nu0 {numerics.viscosity:g}, PCG tolerance {numerics.ppe_tolerance:g}, "
          f"density_relaxation {numerics.density_relaxation:g}")
    for name, scene in scenes(fidelity=args.fidelity, numerics=numerics).items():
        runs = {t: [] for t in threads}
        for _ in range(args.repeat):  # thread counts in turn, so that a slow spell of the VM hits each alike
            for t in threads:
                runs[t].append(measure(scene, args.steps, t))
        one = None
        for t in threads:
            result, its, shares, _ = min(runs[t], key=lambda run: run[0].us_per_particle_step)
            us = result.us_per_particle_step
            one = one or us
            spread = ("" if args.repeat == 1 else f"  best of {args.repeat}, " + " ".join(
                f"{run[0].us_per_particle_step:.2f}" for run in runs[t]))
            print(f"{name:8s} l0 = {scene.spacing * 100:.2f} cm  {result.n_particles:6d} particles  {t} thread{'s' if t > 1 else ' '}  "
                  f"{us:6.2f} us/particle-step (x{one / us:.2f})  {its:5.1f} PCG its/step{spread}")
            print("         split: " + ", ".join(f"{k} {100 * v:.0f}%" for k, v in
                                                 sorted(shares.items(), key=lambda kv: -kv[1])))
    print(f"peak memory {peak_mib():.0f} MiB")


if __name__ == "__main__":
    main()
