"""How clean is a stored force series? Prints, per case of a study in a workspace, the
numbers of the structures issue (#11) in rho g d^2:

    python benchmarks/force_noise.py [--workspace benchmarks/results/paper_runs] [STUDY ...]

  before    std of the force before the wave reaches the structure (its first 0.8 s at
            d = 0.2 m, the curtain scene; a fifth of the run otherwise): noise in water that
            is still there
  noise     step-to-step noise of the whole record, std(successive differences) / sqrt 2
  raw max   the largest stored (per-step) force
  mean max  the largest tau/4 running mean
  noise %   noise as a share of the running-mean maximum (target <= 3%)
  raw/mean  raw max over mean max (target <= 1.05)
  raw/short raw max over the largest tau/20 running mean (a few steps: what the step-to-step
            noise and spikes of a few steps add to the peak)
  short/mean  the tau/20 over the tau/4 maximum: what the tau/4 mean takes off a peak that
            is not noise (a peak of the wave's own, a few tau wide)
Every case stored in ``<workspace>/<study>/cases/*/result.nc`` is listed, by grid point and
then by the commit of the code that ran it (printed beside it): runs of one grid point
before and after a solver change stand one above the other.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import xarray as xr

from workbench.analysis import running_mean

RHO, G = 1000.0, 9.81


def case_numbers(path: Path) -> dict:
    record = json.loads((path / "record.json").read_text())
    with xr.open_dataset(path / "result.nc") as ds:
        t, f = ds["t"].values, ds["force"].values
    d = json.loads((path / "statepoint.json").read_text())["depth"]
    f = f / (RHO * G * d * d)
    tau = np.sqrt(d / G)
    quiet = t < (0.8 if d == 0.2 else 0.2 * t[-1])
    mean = running_mean(t, f, 0.25 * tau)
    short = running_mean(t, f, 0.05 * tau)
    noise = np.std(np.diff(f)) / np.sqrt(2)
    return dict(grid=record["grid_point"], commit=record["provenance"]["git"]["commit"][:7], end=record["end"],
                before=float(np.std(f[quiet])), noise=float(noise), raw=float(f.max()), mean=float(mean.max()),
                short=float(short.max()))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--workspace", default="benchmarks/results/paper_runs")
    ap.add_argument("studies", nargs="*", default=["curtain_sweep"])
    args = ap.parse_args()
    for study in args.studies:
        folder = Path(args.workspace) / study
        cases = [(p.name, case_numbers(p)) for p in sorted((folder / "cases").glob("*/")) if (p / "result.nc").exists()]
        cases.sort(key=lambda c: (sorted(c[1]["grid"].items()), c[1]["end"]))
        print(f"# {study} ({folder}); forces in rho g d^2")
        print(f"{'case':12s} {'grid point':32s} {'commit':7s} {'before':>7s} {'noise':>7s} {'raw max':>8s} "
              f"{'mean max':>8s} {'noise %':>7s} {'raw/mean':>8s} {'raw/short':>9s} {'short/mean':>10s}")
        for case_id, n in cases:
            grid = ", ".join(f"{k} {v:g}" for k, v in n["grid"].items())
            print(f"{case_id:12s} {grid:32s} {n['commit']:7s} {n['before']:7.3f} {n['noise']:7.3f} {n['raw']:8.3f} "
                  f"{n['mean']:8.3f} {100 * n['noise'] / n['mean']:6.1f}% {n['raw'] / n['mean']:8.2f} "
                  f"{n['raw'] / n['short']:9.3f} {n['short'] / n['mean']:10.3f}")


if __name__ == "__main__":
    main()
