"""Does the PPE solve grow with resolution? The performance issue's target 2 (#9): PCG
iterations per step at d/10, d/20 and d/40 on the curtain scene within a factor 1.5 of
each other. Reads the per-step iteration record (``ppe_iterations``) of whole stored runs,
the current case of each grid point of each study given (its ``summary.nc``), and prints
the mean iterations per step by epsilon, immersion and spacing, with the largest over the
smallest across the spacings found:

    python benchmarks/pcg_growth.py STUDY_DIR [STUDY_DIR ...]

e.g. the d/10 runs, the paper runs (d/20) and the trade study's d/40 rungs:

    python benchmarks/pcg_growth.py benchmarks/results/pcg_runs/curtain_d10 \\
        benchmarks/results/paper_runs/curtain_sweep \\
        benchmarks/results/trade_runs/resolution_tradeoff-curtain_fine
"""
from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

import numpy as np
import xarray as xr


def current_cases(study: Path) -> list[Path]:
    """The case folders the study's summary names (superseded runs of a grid point are left out)."""
    with xr.open_dataset(study / "summary.nc") as ds:
        ids = {str(c) for c in np.ravel(ds["case_id"].values) if str(c)}
    return [study / "cases" / c for c in sorted(ids) if (study / "cases" / c / "result.nc").exists()]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("studies", nargs="+", type=Path)
    args = ap.parse_args(argv)
    table = defaultdict(dict)  # (eps, immersion) -> {d/l0: (its per step, commit, case)}
    for study in args.studies:
        for case in current_cases(study):
            point = json.loads((case / "statepoint.json").read_text())
            with xr.open_dataset(case / "result.nc") as ds:
                its = ds["ppe_iterations"].values[1:]  # the first record is the start, before any step
                commit = ds.attrs["source"].split("git ")[-1][:7]
                per = round(point["depth"] / float(ds["l0"]))
            table[(point["epsilon"], point.get("immersion"))][per] = (float(its.mean()), commit, case.name)
    print("# mean PCG iterations per step over whole runs (python benchmarks/pcg_growth.py "
          + " ".join(str(s) for s in args.studies) + ")")
    for (eps, imm), rungs in sorted(table.items(), key=lambda kv: (kv[0][0], kv[0][1] or 0.0)):
        cells = "  ".join(f"d/{per}: {its:5.2f} ({commit} {case})" for per, (its, commit, case) in sorted(rungs.items()))
        values = [its for its, _, _ in rungs.values()]
        print(f"eps {eps:<4} d_immer/d {imm if imm is not None else '-':<5} {cells}   "
              f"largest/smallest {max(values) / min(values):.2f}")


if __name__ == "__main__":
    main()
