"""``workbench``: thin argument parsing over the study manager."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from . import store
from .runner import Interrupted, run_study, select_cases, statuses, twins
from .study import StudyError, estimate_cost, load_studies, load_study, parse_studies
from .tables import case_table, format_table

EPILOG = """examples:
  workbench study curtain_sweep                   run the paper's curtain cases (draft fidelity), then the report
  workbench study curtain_sweep --fidelity paper  the same at the paper's l0 = d/20
  workbench study wall_reflection --dry-run       list cases, ids, status and estimated cost
  workbench study resolution_tradeoff --part curtain_courant   one part of a suite
  workbench study my_study.toml --jobs 2          a study file anywhere
  workbench study curtain_sweep --scheduler tcp://10.0.0.5:8786   on a Dask cluster
  workbench status curtain_sweep --format csv     table of cases, status and key metrics
  workbench list                                  the studies in the workspace
  workbench show 3f2a9c1b                         one case's record and metrics (unique id prefix)
  workbench report curtain_sweep                  redraw a study's figures from stored results
  workbench reanalyse curtain_sweep               recompute stored cases' metrics with this version's analysis
  workbench converge curtain_sweep --metric Kt --tolerance 0.02   refine until Kt is known to +-0.02
"""
FIDELITIES = ["draft", "paper", "fine"]


def _parser() -> argparse.ArgumentParser:
    ws = argparse.ArgumentParser(add_help=False)
    ws.add_argument("--workspace", default=argparse.SUPPRESS,
                    help="workspace folder (default: $WORKBENCH_WORKSPACE or ./workspace)")
    p = argparse.ArgumentParser(prog="workbench", description="ISPH solitary-wave / breakwater study manager",
                                epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter, parents=[ws])
    sub = p.add_subparsers(dest="verb")
    s = sub.add_parser("study", parents=[ws], help="run the missing cases of a study, then draw its report",
                       description="Run every case of a study that has no result yet, in parallel, then write "
                                   "its report; example: workbench study curtain_sweep --jobs 2")
    s.add_argument("name", help="study name in studies/ (e.g. curtain_sweep) or path to a .toml file")
    s.add_argument("--fidelity", choices=FIDELITIES,
                   help="particle spacing preset d/12, d/20, d/40 (overrides the study file)")
    s.add_argument("--jobs", type=int, help="cases run at once, >= 1 (default: all cores)")
    s.add_argument("--scheduler", help="Dask scheduler address: run the cases on that cluster")
    s.add_argument("--part", action="append", metavar="NAME",
                   help="of a suite, only the [part.NAME] study (repeat for several; default: every part)")
    s.add_argument("--retry-failed", action="store_true", help="rerun cases that failed before")
    s.add_argument("--dry-run", action="store_true", help="list cases, ids, status and estimated cost; run nothing")
    s.add_argument("--no-report", action="store_true", help="do not draw the report at the end")
    s.add_argument("--out", default="reports", help="the report goes to OUT/<study> (default: reports)")
    st = sub.add_parser("status", parents=[ws], help="table of a study's cases and key metrics",
                        description="Table of a study's cases: parameters, status, key metrics, cost; read from "
                                    "the workspace (no study file needed); example: workbench status curtain_sweep")
    st.add_argument("name")
    st.add_argument("--fidelity", choices=FIDELITIES)
    st.add_argument("--format", choices=["table", "csv", "json"], default="table")
    sub.add_parser("list", parents=[ws], help="the studies in the workspace, with counts by status",
                   description="The studies in the workspace with their cases counted by status")
    sh = sub.add_parser("show", parents=[ws], help="one case's record and metrics",
                        description="Print one case's record and metrics; the id may be a unique prefix; "
                                    "example: workbench show 3f2a9c1b, or workbench show curtain_sweep 3f2a")
    sh.add_argument("ids", nargs="+", metavar="[STUDY] CASE_ID")
    c = sub.add_parser("converge", parents=[ws], help="refine a study's spacing until chosen metrics converge",
                       description="Rerun a study's cases at finer spacings (each rung >= 1.3 times finer, curtain "
                                   "tips kept on the lattice) until every chosen metric's Richardson error bar is "
                                   "within the tolerance or --finest is reached; stores the estimate and its "
                                   "error bar (convergence.nc, summary.nc). Example: workbench converge "
                                   "curtain_sweep --fidelity paper --metric Kt --metric force --tolerance 0.02")
    c.add_argument("name", help="study name in studies/ or path to a .toml file (one study, not a suite)")
    c.add_argument("--fidelity", choices=FIDELITIES, help="the first rung's spacing (default: the study file's)")
    c.add_argument("--metric", action="append", required=True, metavar="NAME",
                   help="curtain: Kt, Kr, force; wall: runup, force; flume: celerity, crest (repeatable)")
    c.add_argument("--tolerance", type=float, required=True,
                   help="largest error bar accepted, in the paper's units (Kt; F/(rho g d^2); R/d; c/sqrt(g d))")
    c.add_argument("--finest", type=int, default=40, metavar="N", help="finest spacing d/N to run (default 40)")
    c.add_argument("--jobs", type=int, help="cases run at once, >= 1 (default: all cores)")
    r = sub.add_parser("report", parents=[ws], help="draw a study's figures and summary from stored results",
                       description="Redraw studies' reports (figures, summary.md/csv, animation) from the stored "
                                   "results; no case is run. Example: workbench report wall_reflection "
                                   "curtain_sweep --out reports/draft")
    r.add_argument("names", nargs="+", metavar="NAME")
    r.add_argument("--out", default="reports", help="each study's report goes to OUT/<study> (default: reports)")
    r.add_argument("--fidelity", choices=FIDELITIES, help="the cases of this fidelity (default: the last run's)")
    r.add_argument("--trade-only", action="store_true",
                   help="of a suite, only its speed-accuracy trade (OUT/<suite>/trade.*), not each part's report")
    a = sub.add_parser("reanalyse", parents=[ws], help="recompute stored cases' metrics from their records",
                       description="Recompute the metrics of a study's finished cases from their stored series "
                                   "with this version's analysis (no case is run), print what changed, rewrite "
                                   "result.nc, record.json and summary.nc; redraw the report after it. Example: "
                                   "workbench reanalyse curtain_sweep --fidelity paper")
    a.add_argument("names", nargs="+", metavar="NAME")
    a.add_argument("--fidelity", choices=FIDELITIES, help="the cases of this fidelity (default: the last run's)")
    return p


def _reanalyse(root, names, fidelity) -> int:
    from .reanalyse import reanalyse
    for name in names:
        for study in _stored_studies(root, name, fidelity):
            changes = reanalyse(root, study)
            for c in changes:
                what = ", ".join(f"{k} {'-' if a is None else f'{a:.4g}'} -> {'-' if b is None else f'{b:.4g}'}"
                                 for k, (a, b) in c["changed"].items())
                error = f" ({c['metrics_error']})" if c["metrics_error"] else ""
                print(f"{study.name} {c['case_id']} {c['grid_point']}: {what or 'no metric changed'}{error}")
            print(f"{study.name}: {len(changes)} of {len(study.cases)} cases changed; "
                  f"summary: {root / study.name / 'summary.nc'}")
    return 0


def _stored_study(root: Path, name: str, fidelity: str | None):
    """The study as last run in the workspace (its saved file, at the fidelity it ran at
    unless ``fidelity`` says otherwise, against the Numerics defaults it ran with), else the
    study file. Of a suite, only the saved part is parsed; the run's fidelity is an
    override only where it differs from the part's own (a suite's parts each keep theirs
    when the run named none)."""
    saved = store.saved_study(root, Path(name).stem if name.endswith(".toml") else name)
    if saved is None:
        return load_study(name, fidelity)
    # parsed under the file name it ran from: a study (or suite) without a name in its
    # [study] ([suite]) table is named by its file's stem
    path, parts = Path(saved["file"]), [saved["part"]] if saved.get("part") else None
    defaults = saved.get("numerics_defaults")  # absent from studies saved before they were kept
    study = parse_studies(saved["text"], path, fidelity, parts, defaults)[0]
    if fidelity is None and study.fidelity != saved["fidelity"]:
        study = parse_studies(saved["text"], path, saved["fidelity"], parts, defaults)[0]
    return study


def _warn(study) -> None:
    """Say before a study runs which of its cases' records the far wall's reflection
    will reach (``Case.far_wall_note``)."""
    for case in study.cases:
        note = case.far_wall_note()
        if note:
            print(f"warning: [{study.name}] case {case.case_id} {case.grid_point}: {note}", file=sys.stderr)


def _dry_run(root, study, retry_failed, counted: set) -> float:
    """Print a study's cases with their estimated cost; returns the core-seconds left of
    those not in ``counted`` (the case ids of the suite's parts before it: a case on two
    grids runs once), which it adds to it. A case finished in another study of the
    workspace costs nothing (the run copies it)."""
    todo = {c.case_id for c in select_cases(root, study, retry_failed) if not twins(root, study, c)} - counted
    counted |= todo
    _warn(study)
    print(f"[{study.name}]")
    print(format_table(case_table(root, study)))
    total = 0.0
    measured = store.measured_costs(root)
    for case in study.cases:
        cost = estimate_cost(case, measured)
        if case.case_id in todo:
            total += cost["core_seconds"]
        ran = store.read_json(store.case_dir(root, study.name, case.case_id) / "record.json") or {}
        share = store.core_share(ran)
        actual = (f"; ran {ran['n_particles']} particles, {ran['n_steps']} steps, {ran['wall_seconds'] / 60:.1f} min "
                  f"({100 * (cost['core_seconds'] / ran['wall_seconds'] - 1):+.0f}%"
                  f"{'' if share is None else f', on {100 * share:.0f}% of its cores'})" if ran.get("status") == "done" else "")
        print(f"{case.case_id}: ~{cost['particles']} particles, ~{cost['steps']} steps at ~{cost['us']:.1f} us, "
              f"~{cost['core_seconds'] / 60:.1f} core-minutes{actual}")
    print(f"{len(todo)} of {len(study.cases)} cases to run, ~{total / 60:.1f} core-minutes in all")
    return total


def _report(root, study, out) -> None:
    from .report import write_report  # matplotlib only when drawing
    folder = Path(out) / study.name
    written = write_report(root, study, folder)
    print(f"report: {folder} ({len(written)} files)")


def _suite_report(root, studies, out) -> None:
    """A suite's trade report (OUT/<suite>), after its parts' own reports."""
    if studies[0].part is None:
        return
    from .report import write_suite_report
    name = studies[0].name[: -len(studies[0].part) - 1]
    folder = Path(out) / name
    written = write_suite_report(root, name, studies, folder)
    print(f"report: {folder} ({len(written)} files: the speed-accuracy trade and the conservation of its "
          f"{len(studies)} parts)")


def _stored_studies(root: Path, name: str, fidelity: str | None) -> list:
    """A study as last run (``_stored_study``), or each part of a suite as last run."""
    if store.saved_study(root, Path(name).stem if name.endswith(".toml") else name) is not None:
        return [_stored_study(root, name, fidelity)]
    return [_stored_study(root, s.name, fidelity) if store.saved_study(root, s.name) else s
            for s in load_studies(name, fidelity)]


def _study(args, root) -> int:
    if args.jobs is not None and args.jobs < 1:
        raise StudyError(f"--jobs {args.jobs}: must be >= 1 (cases run at once)")
    studies = load_studies(args.name, args.fidelity, args.part)
    if args.dry_run:
        counted: set = set()
        total = sum(_dry_run(root, study, args.retry_failed, counted) for study in studies)
        if len(studies) > 1:
            print(f"suite {args.name}: {len(studies)} studies, ~{total / 60:.1f} core-minutes to run in all")
        return 0
    code = max([_run_one(args, root, study) for study in studies])
    if not args.no_report:
        _suite_report(root, studies, args.out)
    return code


def _run_one(args, root, study) -> int:
    print(f"[{study.name}] {len(study.cases)} cases at {study.fidelity} fidelity, workspace {root / study.name}",
          file=sys.stderr)
    _warn(study)
    records = run_study(study, root, jobs=args.jobs, scheduler=args.scheduler, retry_failed=args.retry_failed)
    for r in records:
        if r["status"] == "failed":
            print(f"case {r['case_id']} failed: {r['reason']}", file=sys.stderr)
    print(format_table(case_table(root, study)))
    print(f"summary: {root / study.name / 'summary.nc'}")
    if not args.no_report:
        _report(root, study, args.out)
    if study.fidelity == "draft" and not any("l0" in c.values for c in study.cases):  # an l0 overrides fidelity
        print(f"(draft fidelity, l0 = d/12; for the paper's l0 = d/20: workbench study {args.name} --fidelity paper)")
    failed = sum(s == "failed" for s in statuses(root, study).values())
    if failed:
        print(f"{failed} of {len(study.cases)} cases failed: see workbench status {study.name}; rerun them with "
              f"workbench study {args.name} --retry-failed", file=sys.stderr)
    return 1 if failed else 0


def _converge(args, root) -> int:
    from .converge import converge
    from .convergence import stored_rows
    study = load_study(args.name, args.fidelity)
    rows = stored_rows(converge(root, study, args.metric, args.tolerance, args.finest, jobs=args.jobs), study)
    for r in rows:
        how = f"order {r['order']:.2f}" if np.isfinite(r["order"]) else "no observed order"
        print(f"{r['case'].case_id} {r['case'].grid_point}: {r['metric']} {r['estimate']:.4g} +- "
              f"{r['error_bar']:.2g} ({'converged' if r['converged'] else 'NOT converged'} at "
              f"d/{r['finest_layers']:.0f}, {how})")
    print(f"convergence: {root / study.name / store.CONVERGENCE_FILE} (tolerance {args.tolerance:g})")
    return 0 if rows and all(r["converged"] for r in rows) else 1


def _show(root, ids) -> int:
    if len(ids) > 2:
        print("workbench: show takes CASE_ID or STUDY CASE_ID", file=sys.stderr)
        return 2
    study, prefix = (ids[0], ids[1]) if len(ids) == 2 else ("*", ids[0])
    hits = sorted(root.glob(f"{study}/cases/{prefix}*/record.json"))
    if len(hits) != 1:
        where = f"study {study!r} of " if study != "*" else ""
        if not hits:
            print(f"workbench: no case {prefix!r} in {where}workspace {root}", file=sys.stderr)
        else:
            names = ", ".join(f"{h.parts[-4]}/{h.parts[-2]}" for h in hits[:20])
            print(f"workbench: {prefix!r} matches {len(hits)} cases in {where}workspace {root}: {names}"
                  f"{' ...' if len(hits) > 20 else ''}; give a longer prefix (or STUDY CASE_ID)", file=sys.stderr)
        return 2
    rec = store.read_json(hits[0])
    if rec.get("status") == "done":
        rec.pop("traceback", None)
    print(json.dumps(rec, indent=2, sort_keys=True))
    return 0


def _list(root) -> int:
    folders = sorted(p for p in root.glob("*") if (p / "cases").is_dir() or (p / "study.json").is_file())
    if not folders:
        print(f"no studies in workspace {root}")
        return 0
    for folder in folders:
        try:
            counts: dict = {}
            for s in statuses(root, _stored_study(root, folder.name, None)).values():
                counts[s] = counts.get(s, 0) + 1
            text = ", ".join(f"{n} {s}" for s, n in sorted(counts.items()))
        except StudyError:
            text = f"{len(list(folder.glob('cases/*/result.nc')))} results (no study file saved)"
        print(f"{folder.name}: {text}")
    return 0


def main(argv=None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    if args.verb is None:
        parser.print_help()
        return 0
    root = store.workspace_root(getattr(args, "workspace", None))
    try:
        if args.verb == "study":
            return _study(args, root)
        if args.verb == "status":
            frame = case_table(root, _stored_study(root, args.name, args.fidelity))
            if args.format == "csv":
                print(frame.to_csv(index=False), end="")
            elif args.format == "json":
                print(frame.to_json(orient="records", indent=2))
            else:
                print(format_table(frame))
            return 0
        if args.verb == "list":
            return _list(root)
        if args.verb == "show":
            return _show(root, args.ids)
        if args.verb == "converge":
            return _converge(args, root)
        if args.verb == "reanalyse":
            return _reanalyse(root, args.names, args.fidelity)
        if args.verb == "report":
            for name in args.names:
                studies = _stored_studies(root, name, args.fidelity)
                if args.trade_only and studies[0].part is None:
                    raise StudyError(f"--trade-only: {name} is a study, not a suite")
                for study in studies if not args.trade_only else ():
                    _report(root, study, args.out)
                _suite_report(root, studies, args.out)
            return 0
    except StudyError as exc:
        print(f"workbench: {exc}", file=sys.stderr)
        return 2
    except Interrupted as exc:
        print(f"workbench: {exc}", file=sys.stderr)
        return 130
    except RuntimeError as exc:
        print(f"workbench: {exc}", file=sys.stderr)
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main())
