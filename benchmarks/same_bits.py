"""Whether a solver change leaves every record the same to the last bit.

    python benchmarks/same_bits.py --save before.npz      # with the solver before the change
    python benchmarks/same_bits.py --against before.npz   # with the solver after it

Runs a draft curtain case (eps = 0.6, d_immer/d = 0.75, 8.2 m flume, 1.6 s: past the
volume hold's start at 1 tau, ~950 steps) and a draft wall case (eps = 0.5, 2.2 s,
through the run-up) and saves, or compares with a saved file, every record of both:
time, gauges, force, run-up, energy, PCG iterations and the volume. A refactoring of the
pair passes that claims to change no number is checked with it, on one thread and on two
(``NUMBA_NUM_THREADS``): a change of summation order shows as records that differ in
their last bits within a few steps and then drift.
"""
from __future__ import annotations

import argparse

import numpy as np

import solver

RECORDS = ("time", "eta", "force", "runup", "energy", "ppe_iterations", "volume")


def runs() -> dict:
    curtain = solver.Scene(depth=0.2, wave=solver.SolitaryWave(0.6), structure=solver.Curtain(4.0, 0.75), length=8.2,
                           fidelity="draft")
    wall = solver.Scene(depth=0.2, wave=solver.SolitaryWave(0.5), structure=solver.VerticalWall(), fidelity="draft")
    out = {}
    for name, scene, duration in (("curtain", curtain, 1.6), ("wall", wall, 2.2)):
        result = solver.simulate(scene, duration)
        for key in RECORDS:
            out[f"{name}_{key}"] = np.asarray(getattr(result, key))
        print(f"{name}: {result.n_steps} steps, {result.n_particles} particles", flush=True)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    group = ap.add_mutually_exclusive_group(required=True)
    group.add_argument("--save", help="write the records to this .npz file")
    group.add_argument("--against", help="compare the records with this .npz file")
    args = ap.parse_args()
    records = runs()
    if args.save:
        np.savez(args.save, **records)
        print(f"saved {len(records)} records to {args.save}")
        return 0
    ref = np.load(args.against)
    differ = [k for k in ref.files if not (ref[k].shape == records[k].shape
                                            and np.array_equal(ref[k], records[k], equal_nan=True))]
    for k in differ:
        a, b = ref[k], records[k]
        gap = np.nanmax(np.abs(a - b)) if a.shape == b.shape else f"shape {a.shape} -> {b.shape}"
        print(f"{k}: differs (largest difference {gap})")
    print("every record the same to the last bit" if not differ else f"{len(differ)} of {len(ref.files)} records differ")
    return 1 if differ else 0


if __name__ == "__main__":
    raise SystemExit(main())
