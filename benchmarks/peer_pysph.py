"""This solver against PySPH 1.0b2's SISPH on the vertical-wall scene, in one run.

    python benchmarks/peer_pysph.py [--eps 0.3] [--dx 0.05] [--tf 5] [--threads 1]
                                    [--venv ~/.cache/sph-workbench/pysph-venv]

Both run the paper's wall scene (d = 1 m, solitary wave eps, wall at the right end,
spacing dx) for ``tf`` seconds of simulated time, through the impact, on ``threads``
threads each (OMP_NUM_THREADS for PySPH, numba threads here). Cost is the issue's
measure: wall seconds x 1e6 / (particles x steps) of a whole run, this solver's numba
compilation excluded by a short warm-up run. PySPH is never a dependency of the package:
the script builds its own virtual environment the first time (the peer's README in
../shared/peers; a few minutes of compiling) and runs the peer script there.
"""
from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numba

import solver

PEER = Path(__file__).resolve().parents[2] / "shared" / "peers" / "pysph_solitary_wall.py"
PACKAGES = ["numpy", "cython", "mako", "pytools", "cyarray", "compyle", "pysph==1.0b2"]


def pysph_python(venv: Path) -> Path:
    python = venv / "bin" / "python"
    if not python.exists():
        print(f"building PySPH's environment in {venv} (once)", flush=True)
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        subprocess.run([str(python), "-m", "pip", "install", "-q", *PACKAGES], check=True)
    return python


def run_peer(python: Path, eps: float, dx: float, tf: float, threads: int) -> dict:
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    with tempfile.TemporaryDirectory() as work:
        out = subprocess.run([str(python), str(PEER), "--eps", str(eps), "--dx", str(dx), "--tf", str(tf),
                              "--disable-output"], cwd=work, env=env, capture_output=True, text=True)
    line = next((x for x in out.stdout.splitlines() if x.startswith("RESULT")), None)
    if line is None:
        raise RuntimeError(f"the PySPH peer printed no RESULT line:\n{out.stdout[-2000:]}\n{out.stderr[-2000:]}")
    fields = dict(re.findall(r"(\w+)=([-\d.]+)", line))
    steps, total, wall = int(fields["steps"]), int(fields["total"]), float(fields["wall_s"])
    return {"particles": total, "steps": steps, "wall_s": wall, "us": 1e6 * wall / (total * steps),
            "runup": float(fields["runup_over_d"])}


def run_ours(eps: float, dx: float, tf: float, threads: int) -> dict:
    numba.set_num_threads(threads)
    scene = solver.Scene(depth=1.0, wave=solver.SolitaryWave(eps), structure=solver.VerticalWall(), l0=dx)
    solver.simulate(scene, 0.02)  # compile (or load numba's cache) outside the timed run
    result = solver.simulate(scene, tf)
    return {"particles": result.n_particles, "steps": result.n_steps, "wall_s": result.wall_seconds,
            "us": result.us_per_particle_step, "runup": float(result.runup.max()) / scene.depth}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--eps", type=float, default=0.3)
    ap.add_argument("--dx", type=float, default=0.05)
    ap.add_argument("--tf", type=float, default=5.0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--venv", type=Path, default=Path.home() / ".cache" / "sph-workbench" / "pysph-venv")
    args = ap.parse_args()
    python = pysph_python(args.venv)
    rows = {"this solver": run_ours(args.eps, args.dx, args.tf, args.threads),
            "PySPH SISPH": run_peer(python, args.eps, args.dx, args.tf, args.threads)}
    print(f"# wall scene, d = 1 m, eps = {args.eps}, dx = {args.dx} m, {args.tf} s simulated, "
          f"{args.threads} thread(s) each")
    for name, r in rows.items():
        print(f"{name:12s} {r['particles']:6d} particles {r['steps']:6d} steps {r['wall_s']:8.1f} s  "
              f"{r['us']:6.2f} us/particle-step  maximum run-up {r['runup']:.3f} d")
    ratio = rows["PySPH SISPH"]["us"] / rows["this solver"]["us"]
    print(f"PySPH / this solver, per particle-step: {ratio:.2f}")


if __name__ == "__main__":
    main()
