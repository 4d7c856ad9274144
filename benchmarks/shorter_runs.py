"""What a shorter run would change in the stored metrics (the cost of each study's duration):

    python benchmarks/shorter_runs.py [--workspace benchmarks/results/paper_runs] [--fidelity paper]

A run is causal: the first T seconds of a stored record are the record of a run of T
seconds. For each done case of ``curtain_sweep`` and ``wall_reflection`` in the workspace
this recomputes the structure metrics (``runner.structure_metrics``, as ``workbench
reanalyse`` does) from the record cut at shorter durations, and prints, per cut, the share
of the steps it keeps and each metric's largest change over the study's cases (or the
reason the record is too short). Curtain runs last until the later of the reflected
crest's passage at the seaward gauge and the transmitted one's at the last gauge, plus
0.35 of the time the whole wave (tails to its toe) takes to pass a gauge
(``study.default_duration``); the cuts keep 0.25, 0.15, 0.05 and 0 of that width instead.
Wall runs lasted until the crest's arrival plus 15 tau (``study.WALL_AFTER_ARRIVAL``); the
cuts keep 10, 8, 6, 4 and 3 tau (those within a record; the share of samples is of the
longest cut). The budget metrics (energy, volume) need series the record does not keep and
are left out.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from workbench import store  # noqa: E402
from workbench.cli import _stored_study  # noqa: E402
from workbench.runner import structure_metrics  # noqa: E402
from workbench.study import CURTAIN_PAD, WALL_AFTER_ARRIVAL, default_duration  # noqa: E402

CURTAIN_PADS = (CURTAIN_PAD, 0.25, 0.15, 0.05, 0.0)  # of the wave's passing time; the first is the study's
WALL_PADS = (WALL_AFTER_ARRIVAL, 10.0, 8.0, 6.0, 4.0, 3.0)  # tau after the crest's arrival; the first is the study's
SKIP = {"energy_loss", "energy_rise", "volume_change"}


def cut_series(ds, end):
    keep = ds.t.values <= end + 1e-12
    return SimpleNamespace(time=ds.t.values[keep], gauge_x=ds.x_gauge.values, eta=ds.eta.values[:, keep],
                           force=ds.force.values[keep], runup=ds.runup.values[keep]), int(keep.sum())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--workspace", default="benchmarks/results/paper_runs")
    ap.add_argument("--fidelity", default="paper")
    args = ap.parse_args()
    root = Path(args.workspace)
    for name, pads in (("curtain_sweep", CURTAIN_PADS), ("wall_reflection", WALL_PADS)):
        study = _stored_study(root, name, args.fidelity)
        changes = {pad: {} for pad in pads}
        kept = {pad: [] for pad in pads}
        short = {pad: [] for pad in pads}
        for case in study.cases:
            if store.case_status(root, study.name, case.case_id) != "done":
                continue
            scene, gauges = case.scene(), case.values["gauges"]
            ds = store.open_result(store.case_dir(root, study.name, case.case_id) / "result.nc")
            if name == "curtain_sweep":
                ends = {pad: default_duration("curtain", scene, gauges, pad=pad) for pad in pads}
            else:
                ends = {pad: default_duration("wall", scene, gauges, after_arrival=pad) for pad in pads}
                ends = {pad: end for pad, end in ends.items() if end <= case.duration + 1e-9}
            full, n_full = cut_series(ds, max(ends.values()))
            reference, _ = structure_metrics(case, scene, full)
            for pad in ends:
                series, n = cut_series(ds, ends[pad])
                found, error = structure_metrics(case, scene, series)
                kept[pad].append(n / n_full)
                if error:
                    where = f"eps {case.values['epsilon']:g}"
                    if "immersion" in case.values:
                        where += f" d_immer/d {case.values['immersion']:g}"
                    short[pad].append(f"{where}: {error}")
                    continue
                for k, v in reference.items():
                    if k in SKIP or not np.isfinite(v):
                        continue
                    scale = 1.0 if k.startswith("K") else abs(v)  # the coefficients absolute
                    change = abs(found.get(k, np.nan) - v) / (scale or 1.0)
                    changes[pad][k] = max(changes[pad].get(k, 0.0), change)
        print(f"## {name} ({args.workspace}, {args.fidelity}): largest change over its cases "
              f"(coefficients absolute, other metrics relative)")
        for pad in [p for p in pads if kept[p]]:
            unit = "of the wave's passing time" if name == "curtain_sweep" else "tau"
            head = (f"pad {pad:g} {unit}: {np.mean(kept[pad]):.0%} of the records' samples "
                    f"({min(kept[pad]):.0%}-{max(kept[pad]):.0%})")
            body = ", ".join(f"{k} {v:.2g}" for k, v in sorted(changes[pad].items()))
            print(f"{head}; {body or 'no metric'}" + (f"; too short: {'; '.join(short[pad])}" if short[pad] else ""))


if __name__ == "__main__":
    main()
