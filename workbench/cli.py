"""``workbench``: thin argument parsing over the study manager."""
from __future__ import annotations

import argparse
import json
import sys

from . import store
from .runner import run_study, select_cases
from .study import StudyError, estimate_cost, load_study

EPILOG = """examples:
  workbench study curtain_sweep                   run the paper's curtain cases (draft fidelity)
  workbench study curtain_sweep --fidelity paper  the same at the paper's l0 = d/20
  workbench study wall_reflection --dry-run       list cases, ids, status and estimated cost
  workbench study my_study.toml --jobs 2          a study file anywhere
  workbench study curtain_sweep --scheduler tcp://10.0.0.5:8786   on a Dask cluster
  workbench status curtain_sweep                  table of cases and their status
  workbench show 3f2a9c1b0d4e                     one case's record and metrics
"""


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="workbench", description="ISPH solitary-wave / breakwater study manager",
                                epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--workspace", help="workspace folder (default: $WORKBENCH_WORKSPACE or ./workspace)")
    sub = p.add_subparsers(dest="verb", required=True)
    s = sub.add_parser("study", help="run the missing cases of a study",
                       description="Run every case of a study that has no result yet, in parallel; "
                                   "example: workbench study curtain_sweep --jobs 2")
    s.add_argument("name", help="study name in studies/ (e.g. curtain_sweep) or path to a .toml file")
    s.add_argument("--fidelity", choices=["draft", "paper", "fine"],
                   help="particle spacing preset d/10, d/20, d/40 (overrides the study file)")
    s.add_argument("--jobs", type=int, help="cases run at once (default: all cores)")
    s.add_argument("--scheduler", help="Dask scheduler address: run the cases on that cluster")
    s.add_argument("--retry-failed", action="store_true", help="rerun cases that failed before")
    s.add_argument("--dry-run", action="store_true", help="list cases, ids, status and estimated cost; run nothing")
    st = sub.add_parser("status", help="table of a study's cases",
                        description="Table of a study's cases: parameters, status, wall time; "
                                    "example: workbench status curtain_sweep")
    st.add_argument("name")
    st.add_argument("--fidelity", choices=["draft", "paper", "fine"])
    sh = sub.add_parser("show", help="one case's record and metrics",
                        description="Print one case's record and metrics; example: workbench show 3f2a9c1b0d4e")
    sh.add_argument("case_id")
    return p


def _table(root, study):
    keys = list(study.grid)
    header = ["case_id", *keys, "status", "wall_s", "particles", "note"]
    rows = []
    for case in study.cases:
        status = store.case_status(root, study.name, case.case_id)
        rec = store.read_json(store.case_dir(root, study.name, case.case_id) / "record.json") or {}
        note = rec.get("reason", "") if status == "failed" else (rec.get("metrics_error") or "")
        rows.append([case.case_id, *[f"{case.grid_point[k]:g}" if isinstance(case.grid_point[k], float)
                                     else str(case.grid_point[k]) for k in keys], status,
                     f"{rec['wall_seconds']:.1f}" if "wall_seconds" in rec else "-",
                     str(rec.get("n_particles", "-")), note[:70]])
    widths = [max(len(str(r[i])) for r in [header, *rows]) for i in range(len(header))]
    return "\n".join("  ".join(str(c).ljust(w) for c, w in zip(r, widths)) for r in [header, *rows])


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    root = store.workspace_root(args.workspace)
    try:
        if args.verb == "study":
            study = load_study(args.name, args.fidelity)
            if args.dry_run:
                todo = {c.case_id for c in select_cases(root, study, args.retry_failed)}
                print(_table(root, study))
                total = 0.0
                for case in study.cases:
                    cost = estimate_cost(case)
                    if case.case_id in todo:
                        total += cost["core_seconds"]
                    print(f"{case.case_id}: ~{cost['particles']} particles, ~{cost['steps']} steps, "
                          f"~{cost['core_seconds'] / 60:.1f} core-minutes")
                print(f"{len(todo)} of {len(study.cases)} cases to run, ~{total / 60:.1f} core-minutes in all")
                return 0
            fid = study.cases[0].values.get("fidelity") if study.cases else None
            print(f"[{study.name}] {len(study.cases)} cases at {fid} fidelity, workspace {root / study.name}",
                  file=sys.stderr)
            records = run_study(study, root, jobs=args.jobs, scheduler=args.scheduler,
                                retry_failed=args.retry_failed)
            failed = [r for r in records if r["status"] == "failed"]
            for r in failed:
                print(f"case {r['case_id']} failed: {r['reason']}", file=sys.stderr)
            print(_table(root, study))
            print(f"summary: {root / study.name / 'summary.nc'}")
            if fid == "draft":
                print(f"(draft fidelity, l0 = d/10; for the paper's l0 = d/20: "
                      f"workbench study {args.name} --fidelity paper)")
            return 1 if failed else 0
        if args.verb == "status":
            study = load_study(args.name, args.fidelity)
            print(_table(root, study))
            return 0
        if args.verb == "show":
            hits = list(root.glob(f"*/cases/{args.case_id}*/record.json"))
            if not hits:
                print(f"workbench: no case {args.case_id!r} in workspace {root}", file=sys.stderr)
                return 2
            rec = store.read_json(hits[0])
            rec.pop("traceback", None) if rec.get("status") == "done" else None
            print(json.dumps(rec, indent=2, sort_keys=True))
            return 0
    except StudyError as exc:
        print(f"workbench: {exc}", file=sys.stderr)
        return 2
    except RuntimeError as exc:
        print(f"workbench: {exc}", file=sys.stderr)
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main())
