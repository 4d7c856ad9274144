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
  osc %     rms of the record's oscillation about its tau-wide running mean over the 4 tau
            about the tau/4 mean's maximum (periods of tau/20 to tau: what lifts short/mean),
            as a share of the mean max
  period    that oscillation's period in tau (the centroid of its spectrum's frequencies)
  T c0/l0   the period in units of l0 / sqrt(g d): constant when the oscillation comes from
            water passing the particle lattice at a speed ~ sqrt(g d) (the period then
            scales with the spacing, not with the time step)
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

from workbench.analysis import force_oscillation, running_mean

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
    osc, period = force_oscillation(t, f, tau)
    period /= tau
    return dict(grid=record["grid_point"], commit=record["provenance"]["git"]["commit"][:7], end=record["end"],
                before=float(np.std(f[quiet])), noise=float(noise), raw=float(f.max()), mean=float(mean.max()),
                short=float(short.max()), osc=osc, period=period, l0=record["l0"], d=d)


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
              f"{'mean max':>8s} {'noise %':>7s} {'raw/mean':>8s} {'raw/short':>9s} {'short/mean':>10s} {'osc %':>6s} "
              f"{'period':>6s} {'T c0/l0':>7s}")
        for case_id, n in cases:
            grid = label(n["grid"].items())
            print(f"{case_id:12s} {grid:32s} {n['commit']:7s} {n['before']:7.3f} {n['noise']:7.3f} {n['raw']:8.3f} "
                  f"{n['mean']:8.3f} {100 * n['noise'] / n['mean']:6.1f}% {n['raw'] / n['mean']:8.2f} "
                  f"{n['raw'] / n['short']:9.3f} {n['short'] / n['mean']:10.3f} {100 * n['osc'] / n['mean']:5.1f}% "
                  f"{n['period']:6.3f} {n['period'] * n['d'] / n['l0']:7.2f}")
        print_period_fits(cases)


def label(grid_items) -> str:
    """A grid point's values as 'key value, ...' (numbers as %g, settings as written)."""
    return ", ".join(f"{k} {v:g}" if isinstance(v, (int, float)) else f"{k} {v}" for k, v in grid_items)


def print_period_fits(cases):
    """The oscillation's period against spacing, period ~ l0^k, for each grid point (the
    spacing aside) that the study holds at three spacings or more, from each spacing's
    latest run: k = 1 when the water passes the particle lattice, 0.5 for a period of
    sqrt(l0 / g), 0 for one fixed by the flow."""
    latest = {}
    for _, n in cases:
        key = tuple(sorted((k, v) for k, v in n["grid"].items() if k != "l0"))
        latest.setdefault(key, {})[n["l0"]] = n  # cases come in order of their end: the last stays
    for key, runs in latest.items():
        if len(runs) >= 3:
            l0 = np.array(sorted(runs))
            k, _ = np.polyfit(np.log(l0), np.log([runs[s]["period"] for s in l0]), 1)
            d = runs[l0[0]]["d"]
            print(f"  {label(key)}: period ~ l0^{k:.2f} over d/{d / l0.max():.0f} "
                  f"to d/{d / l0.min():.0f} ({len(l0)} spacings)")


if __name__ == "__main__":
    main()
