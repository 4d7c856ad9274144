"""Still water against structures for 20 tau (structures issue #11, check 1):

    python benchmarks/still_structures.py [--fidelity paper] [--immersions 0,0.5,0.75,0.9] [key=value ...]

For a curtain at each immersion (2 m tank, curtain at 0.7 m, d = 0.2 m) and for a vertical
wall (1 m tank), over the second half of the run: each face's time-mean thrust over
rho g h_w^2 / 2 of its wetted depth h_w (target within 2%), its step-to-step scatter
(std of successive differences / sqrt 2, target <= 1% of that), the net force's mean and
largest |F| in rho g d^2 (target <= 0.005), and the bed pressure beside the face over its
hydrostatic value (target within 2%). The measurement is the CI test's
(``tests/test_curtain_still_water.still_faces``), which runs it at draft. ``key=value``
pairs change ``solver.Numerics`` (e.g. ``wall_jump=0.5``).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
import solver  # noqa: E402
from test_curtain_still_water import D, G, RHO, still_faces, step_scatter  # noqa: E402
from workbench.study import numerics_changes  # noqa: E402


def line(name, sea, lee, ref, bed, seconds):
    curtain = name.startswith("curtain")
    faces = [("sea", sea)] + ([("lee", lee)] if curtain else [])
    if ref > 1e-9 * RHO * G * D**2:
        text = "  ".join(f"{k} {f.mean() / ref:.4f} (scatter {100 * step_scatter(f) / ref:.2f}%)" for k, f in faces)
    else:  # the tip at the still-water level: nothing is wetted
        text = "  ".join(f"{k} {f.mean() / (RHO * G * D**2):.5f} rho g d^2" for k, f in faces)
    net = np.abs(sea - lee) / (RHO * G * D**2)
    net_text = f"  net mean {net.mean():.4f} max {net.max():.4f} rho g d^2" if curtain else ""
    print(f"{name:22s} thrust / (rho g h_w^2/2): {text}{net_text}  bed {bed:.4f}  [{seconds:.0f} s]", flush=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fidelity", default="paper", choices=["draft", "paper", "fine"])
    ap.add_argument("--immersions", default="0,0.5,0.75,0.9")
    ap.add_argument("changes", nargs="*", help="Numerics changes, key=value")
    args = ap.parse_args()
    num = solver.Numerics(**numerics_changes(args.changes))
    for imm in (float(v) for v in args.immersions.split(",")):
        start = time.perf_counter()
        out = still_faces(solver.Curtain(x=0.7, immersion=imm), num, fidelity=args.fidelity)
        line(f"curtain d_immer/d {imm:g}", *out, time.perf_counter() - start)
    start = time.perf_counter()
    out = still_faces(solver.VerticalWall(), num, fidelity=args.fidelity, length=1.0)
    line("vertical wall", *out, time.perf_counter() - start)


if __name__ == "__main__":
    main()
