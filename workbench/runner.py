"""Run a study's missing cases: in this process (one job), on joblib's loky workers
(several jobs), or on a Dask cluster.

One failing case is recorded as failed with its reason and traceback; the others go on.
Results stream back as cases finish; a kill loses at most the cases in flight, because
every file is written atomically and completion is read from the files present. Ctrl-C
or SIGTERM stops the whole run: the cases in flight are recorded as interrupted and a
rerun redoes them. A case already finished in another study of the same workspace (same
state point, hence same id) is copied, not recomputed.
"""
from __future__ import annotations

import contextlib
import os
import shutil
import signal
import sys
import threading
import time as _time
import traceback
from pathlib import Path

import joblib
import numba
import numpy as np
import xarray as xr

import solver
from solver.scene import Curtain, VerticalWall

from . import precompile, store
from .analysis import VERSION as ANALYSIS_VERSION, RecordTooShort, budget, case_metrics
from .study import KEY_UNITS, Case, Study, estimate_cost

PROGRESS_FILE = "progress.json"
SNAPSHOT_FILE = "snapshots.nc"
CASE_FILES = ("statepoint.json", "record.json", SNAPSHOT_FILE, "result.nc")  # result last: it marks done


class Interrupted(Exception):
    """Ctrl-C or SIGTERM stopped the run; the cases in flight are recorded as interrupted."""


_STOP = threading.Event()  # set by the signal handler while this process runs a case itself


def run_case(case: Case, root: str, in_worker: bool = False, threads: int | None = None) -> dict:
    """Run one case and store it. Never raises for a failing case: returns its record.
    Raises ``Interrupted`` (after recording the case as interrupted) when the run is
    stopped. A worker process (``in_worker``) ignores SIGINT: its parent stops it.
    ``threads``: the solver's threads for this case (None: numba's current setting); the
    result does not depend on it, its cost does, and the record says how many ran it."""
    if in_worker:
        _ignore_sigint()
    _use_threads(threads)
    root = Path(root)
    folder = store.case_dir(root, case.study, case.case_id)
    store.write_json(folder / "statepoint.json", {"kind": case.kind, **case.values})
    record = {"case_id": case.case_id, "study": case.study, "status": "running", "start": store.now(),
              "grid_point": case.grid_point, "pid": os.getpid(), "threads": numba.get_num_threads(),
              "provenance": store.provenance()}
    store.write_json(folder / "record.json", record)
    progress_path = folder / PROGRESS_FILE
    start, cpu_start = _time.perf_counter(), _time.process_time()
    last = [0.0]

    def progress(t, duration):
        if _STOP.is_set():
            raise Interrupted("stopped by Ctrl-C or SIGTERM")
        stamp = _time.monotonic()
        if stamp - last[0] > 1.0 or t >= duration:
            last[0] = stamp
            store.write_json(progress_path, {"t": t, "duration": duration})

    try:
        scene = case.scene()
        snapshot_times = ()
        if case.snapshot_interval > 0.0:
            tau = np.sqrt(scene.depth / scene.numerics.gravity)
            snapshot_times = np.arange(0.0, case.duration, case.snapshot_interval * tau)
        result = solver.simulate(scene, case.duration, progress=progress, snapshot_times=snapshot_times)
        metrics = budget(result.energy, result.volume, result.still_energy)
        found, record["metrics_error"] = structure_metrics(case, scene, result)
        metrics.update(found)
        record.update(status="done", end=store.now(), wall_seconds=_time.perf_counter() - start,
                      n_particles=result.n_particles, n_fluid=result.n_fluid, n_steps=result.n_steps,
                      solver_seconds=result.wall_seconds, us_per_particle_step=result.us_per_particle_step,
                      l0=scene.spacing, metrics=metrics, analysis_version=ANALYSIS_VERSION)
        if len(snapshot_times):
            store.write_snapshots(folder / SNAPSHOT_FILE, store.snapshot_dataset(case, result, scene.depth))
        store.write_result(folder / "result.nc", store.result_dataset(case, result, metrics, record))
    except Interrupted as exc:
        record.update(status="interrupted", end=store.now(), wall_seconds=_time.perf_counter() - start,
                      reason=str(exc))
        raise
    except Exception as exc:  # recorded, never fatal for the study
        record.update(status="failed", end=store.now(), wall_seconds=_time.perf_counter() - start,
                      reason=f"{type(exc).__name__}: {exc}", traceback=traceback.format_exc())
    finally:
        # the process's CPU time over the case: against wall time x threads, how much of
        # its cores the case had (``store.core_share``: runs beside others get less)
        record["cpu_seconds"] = _time.process_time() - cpu_start
        store.write_json(folder / "record.json", record)
        progress_path.unlink(missing_ok=True)
    return record


def structure_metrics(case: Case, scene: solver.Scene, series) -> tuple[dict, str | None]:
    """A case's metrics from its records (``series`` has time, gauge_x, eta, force and
    runup, as a solver result or a stored result.nc does), by scene kind; with the reason
    in place of the metrics when the record is too short for them."""
    sx = scene.structure_x if isinstance(scene.structure, (VerticalWall, Curtain)) else None
    x_structure = scene.curtain_x if isinstance(scene.structure, Curtain) else sx
    try:
        return case_metrics(case.kind, series.time, series.gauge_x, series.eta, series.force, series.runup,
                            scene.depth, x_structure, scene.crest_x), None
    except RecordTooShort as exc:
        return {}, str(exc)


class ProgressBar:
    """One line on stderr: cases done / total, failures, the running cases' simulated time
    and an ETA from the work done so far (cases weighted by their estimated cost); until
    ``RATE_FROM`` of the work is done (the first cases' numba compilation, tens of seconds,
    before any simulated time: the rate read 4,166 min at 40 s of the quick start), from
    the estimated cost on ``jobs`` workers, and marked so."""

    RATE_FROM = 0.05

    def __init__(self, root: Path, study: Study, todo: list, out=None, jobs: int = 1, cost: dict | None = None):
        self.root, self.study, self.todo, self.out = root, study, todo, out or sys.stderr
        self.jobs = max(1, jobs)
        self.done = self.failed = 0
        self.finished_ids: set = set()
        self.cost = cost or estimated_costs(todo)
        self.started = _time.monotonic()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        self.draw(final=True)

    def finished(self, record):
        if record["status"] == "done":
            self.done += 1
        else:
            self.failed += 1
        self.finished_ids.add(record["case_id"])
        self.draw()

    def draw(self, final=False):
        running = []
        work = sum(self.cost[c] for c in self.finished_ids)
        for case in self.todo:
            if case.case_id in self.finished_ids:
                continue
            p = store.read_json(store.case_dir(self.root, self.study.name, case.case_id) / PROGRESS_FILE)
            if p:
                running.append(f"{case.case_id[:6]} {p['t']:.2f}/{p['duration']:.2f} s")
                work += self.cost[case.case_id] * p["t"] / p["duration"]
        n = len(self.todo)
        elapsed = _time.monotonic() - self.started
        total = sum(self.cost.values())
        if final:
            eta = ""
        elif work >= self.RATE_FROM * total:
            eta = f", ETA {(total - work) * elapsed / work / 60:.1f} min"
        else:
            eta = f", ETA ~{max(total / self.jobs - elapsed, 0.0) / 60:.1f} min (estimated)"
        line = (f"[{self.study.name}] {self.done + self.failed}/{n} cases"
                f"{f' ({self.failed} failed)' if self.failed else ''}, {elapsed:.0f} s{eta}"
                + (f" | running: {', '.join(running)}" if running and not final else ""))
        end = "\n" if final or not self.out.isatty() else ""
        print(("\r" if self.out.isatty() else "") + line[:200].ljust(80 if self.out.isatty() else 0),
              end=end, file=self.out, flush=True)

    def _loop(self):
        while not self._stop.wait(5.0 if not self.out.isatty() else 1.0):
            self.draw()


def estimated_costs(cases: list) -> dict:
    """Core-seconds by case id (``study.estimate_cost``)."""
    return {c.case_id: estimate_cost(c)["core_seconds"] for c in cases}


def statuses(root: Path, study: Study) -> dict:
    """case id -> derived status (``store.case_status``)."""
    return {c.case_id: store.case_status(root, study.name, c.case_id, c.snapshot_interval > 0.0)
            for c in study.cases}


def select_cases(root: Path, study: Study, retry_failed: bool) -> list:
    wanted = {"pending", "interrupted", "failed"} if retry_failed else {"pending", "interrupted"}
    status = statuses(root, study)
    return [c for c in study.cases if status[c.case_id] in wanted]


def _record_interrupted(folder: Path, reason: str) -> bool:
    """Turn a case record left as running (or interrupted by its own run) into an
    interrupted one, and drop its progress file; False when the record says otherwise."""
    (folder / PROGRESS_FILE).unlink(missing_ok=True)
    rec = store.read_json(folder / "record.json")
    if not rec or rec.get("status") not in ("running", "interrupted"):
        return False
    rec.update(status="interrupted", end=rec.get("end") or store.now(), reason=rec.get("reason") or reason)
    store.write_json(folder / "record.json", rec)
    return True


def _settle_stale(root: Path, study: Study):
    """Under the lock no case can be running: a record that says so, and any progress
    file, is left over from a killed run."""
    for case in study.cases:
        _record_interrupted(store.case_dir(root, study.name, case.case_id), "the run that held this case was killed")


def twins(root: Path, study: Study, case) -> list:
    """Folders of the same case finished in other studies of the workspace (with the
    snapshots this study needs of it)."""
    needs = case.snapshot_interval > 0.0
    return [p.parent for p in root.glob(f"*/cases/{case.case_id}/result.nc")
            if p.parts[-4] != study.name and (not needs or (p.parent / SNAPSHOT_FILE).is_file())]


def _reuse(root: Path, study: Study, todo: list) -> list:
    """Copy cases finished in other studies of the workspace; returns the cases left to run."""
    left = []
    for case in todo:
        found = twins(root, study, case)
        if not found:
            left.append(case)
            continue
        folder = store.case_dir(root, study.name, case.case_id)
        folder.mkdir(parents=True, exist_ok=True)
        for name in CASE_FILES[:-1]:
            if (found[0] / name).is_file():
                shutil.copy2(found[0] / name, folder / name)
        rec = store.read_json(folder / "record.json") or {}
        rec.update(study=study.name, grid_point=case.grid_point, reused_from=str(found[0].relative_to(root)))
        store.write_json(folder / "record.json", rec)
        tmp = folder / ".result.nc.copy"
        shutil.copy2(found[0] / "result.nc", tmp)
        os.replace(tmp, folder / "result.nc")
    return left


@contextlib.contextmanager
def _stop_on_signals(in_process: bool):
    """SIGINT and SIGTERM stop the run. A case running in this process stops at its next
    step (the handler only sets a flag: an exception raised inside a numba call would
    surface as a SystemError); otherwise the main thread, waiting on workers, is
    interrupted at once and the workers are terminated."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _STOP.clear()

    def handler(signum, frame):
        _STOP.set()
        if not in_process:
            raise KeyboardInterrupt

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        _STOP.clear()


def _on_dask(todo: list, root: Path, scheduler: str):
    """Submit every case to the cluster (whatever its thread count) and yield records."""
    try:
        from dask.distributed import Client, as_completed
    except ImportError:
        raise RuntimeError("--scheduler needs Dask: pip install -e '.[cluster]'") from None
    try:
        client = Client(scheduler, timeout="10s")
    except Exception as exc:  # OSError, TimeoutError, ValueError for a malformed address
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise RuntimeError(f"cannot reach the Dask scheduler at {scheduler!r}: {first}") from None
    futures = []
    try:
        seen = client.run(os.path.isdir, str(root))
        if not seen:
            raise RuntimeError(f"the Dask cluster at {scheduler} has no workers")
        blind = sorted(w for w, ok in seen.items() if not ok)
        if blind:
            raise RuntimeError(f"Dask workers {', '.join(blind)} cannot see the workspace {root}: workers must "
                               f"share its filesystem (and have sph-workbench installed)")
        futures = [client.submit(run_case, c, str(root), True, 1, pure=False, key=f"{c.study}-{c.case_id}")
                   for c in todo]
        for future in as_completed(futures):
            yield future.result()
    finally:
        client.cancel(futures)
        client.close()


def _ignore_sigint() -> None:
    """A worker process leaves Ctrl-C to its parent, which stops it."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def _use_threads(threads: int | None) -> None:
    """numba's threads for what this process runs next (None: as set)."""
    if threads is not None:
        numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))


def _precompile(share: int, n: int, threads: int) -> None:
    """A worker's first task: its share of numba's compilation (``precompile``). A share
    that fails to compile is only a loss of time: its functions compile at their first call."""
    _ignore_sigint()
    _use_threads(threads)
    try:
        precompile.precompile(share, n)
    except Exception as err:  # noqa: BLE001 -- never a reason to stop a study
        print(f"workbench: numba's compilation was not shared out ({type(err).__name__}: {err}); each "
              f"worker compiles what it calls", file=sys.stderr)


def _execute(todo: list, root: Path, n_jobs: int, scheduler: str | None):
    """Records of the cases as they finish. The solver threads this process may use
    (numba's setting: NUMBA_NUM_THREADS, by default every core) are shared out: n_jobs
    cases at once, each on threads // n_jobs (never more threads than cores: two
    paper-fidelity cases of two threads each on two cores ran 3.3x slower per step than of
    one thread each). joblib's workers first share out numba's compilation, one share each
    (``precompile``: two workers on a cold cache started stepping ~9 s sooner)."""
    threads = max(1, numba.get_num_threads() // n_jobs)
    if scheduler:
        yield from _on_dask(todo, root, scheduler)
    elif n_jobs == 1:
        for case in todo:
            yield run_case(case, str(root), threads=threads)
    else:
        parallel = joblib.Parallel(n_jobs=n_jobs, return_as="generator_unordered")
        tasks = [joblib.delayed(_precompile)(k, n_jobs, threads) for k in range(n_jobs)]
        tasks += [joblib.delayed(run_case)(c, str(root), True, threads) for c in todo]
        yield from (record for record in parallel(tasks) if record is not None)


def run_study(study: Study, root: Path, jobs: int | None = None, scheduler: str | None = None,
              retry_failed: bool = False, out=None) -> list:
    """Run the cases not yet done (and the failed ones with ``retry_failed``), stream
    their records back, then rebuild summary.nc. Returns the records of this run; raises
    ``Interrupted`` when a signal stopped it."""
    out = out or sys.stderr
    if jobs is not None and jobs < 1:
        raise ValueError(f"jobs = {jobs!r} is invalid: must be >= 1")
    with store.StudyLock(root, study.name):
        _settle_stale(root, study)
        store.save_study(root, study)
        todo = select_cases(root, study, retry_failed)
        left = _reuse(root, study, todo)
        if len(left) < len(todo):
            print(f"[{study.name}] {len(todo) - len(left)} cases reused from other studies of this workspace "
                  f"(same state point)", file=out)
        todo = left
        if not todo:
            failed = sum(s == "failed" for s in statuses(root, study).values())
            note = (f"; {failed} of them failed: rerun those with --retry-failed" if failed else "")
            print(f"[{study.name}] nothing to run: all {len(study.cases)} cases have been run{note}", file=out)
            write_summary(root, study)
            return []
        n_jobs = min(jobs or os.cpu_count() or 1, len(todo))
        # the costliest cases first: the last to start is then a short one, and the cores
        # idle less at the end (the paper's curtain cases, 224-345 s each: 1,177 s on two
        # workers in this order against 1,218 s in the grid's)
        cost = estimated_costs(todo)
        todo = sorted(todo, key=lambda c: -cost[c.case_id])
        records = []
        try:
            with _stop_on_signals(in_process=n_jobs == 1 and not scheduler), \
                    ProgressBar(root, study, todo, out, n_jobs, cost) as bar:
                for record in _execute(todo, root, n_jobs, scheduler):
                    records.append(record)
                    bar.finished(record)
        except (KeyboardInterrupt, Interrupted):
            stopped = _mark_interrupted(root, study, todo, records)
            raise Interrupted(f"run of study {study.name} stopped: {stopped} cases in flight recorded as "
                              f"interrupted; rerun the same command to redo them") from None
        finally:
            write_summary(root, study)
        return records


def _mark_interrupted(root: Path, study: Study, todo: list, records: list) -> int:
    """Record the cases in flight (not among ``records``) as interrupted; returns how many."""
    finished = {r["case_id"] for r in records}
    return sum(_record_interrupted(store.case_dir(root, study.name, c.case_id), "stopped by Ctrl-C or SIGTERM")
               for c in todo if c.case_id not in finished)


def write_summary(root: Path, study: Study) -> Path | None:
    """summary.nc: every case's status and id, and the finished cases' metrics, on the
    grid's dimensions (NaN where a case has no result); the values fixed in [scene] as
    scalar coordinates; the study file's text as an attribute."""
    dims = list(study.grid)
    shape = tuple(len(v) for v in study.grid.values())
    data: dict = {"case_id": np.full(shape, "", object), "status": np.full(shape, "", object)}
    attrs: dict = {"case_id": {"long_name": "case id (md5 of the state point)"},
                   "status": {"long_name": "case status: done, failed, interrupted or pending"}}
    status = statuses(root, study)
    for case in study.cases:
        index = tuple(study.grid[k].index(case.grid_point[k]) for k in dims)
        data["case_id"][index] = case.case_id
        data["status"][index] = status[case.case_id]
        ds = store.open_result(store.case_dir(root, study.name, case.case_id) / "result.nc")
        if ds is None:
            continue
        for name in store.METRIC_ATTRS:
            if name in ds:
                data.setdefault(name, np.full(shape, np.nan))[index] = float(ds[name])
                attrs[name] = dict(ds[name].attrs)
        for name in ("n_particles", "n_steps", "wall_seconds"):
            data.setdefault(name, np.full(shape, np.nan))[index] = float(ds.attrs[name])
    attrs["n_particles"] = {"units": "1", "long_name": "particles in the case"}
    attrs["n_steps"] = {"units": "1", "long_name": "time steps of the case"}
    attrs["wall_seconds"] = {"units": "s", "long_name": "solver wall time of the case"}

    def coord_attrs(k):
        unit = KEY_UNITS.get(k)
        return {"long_name": k, **({"units": unit} if unit else {})}

    coords = {k: (k, np.asarray(v), coord_attrs(k)) for k, v in study.grid.items()}
    for k, v in (study.cases[0].values.items() if study.cases else ()):
        same = all(c.values.get(k) == v for c in study.cases)
        if same and k not in study.grid and isinstance(v, (int, float, str)) and not isinstance(v, bool):
            coords[k] = ((), v, coord_attrs(k))
    summary = xr.Dataset({k: (dims, v, attrs[k]) for k, v in data.items()}, coords=coords)
    converged = store.open_result(root / study.name / store.CONVERGENCE_FILE)  # workbench converge's estimates
    if converged is not None and set(converged.dims) == set(dims):
        aligned = converged.reindex({d: summary[d].values for d in dims})
        summary = summary.assign({k: aligned[k] for k in aligned.data_vars})
    summary.attrs = {"Conventions": "CF-1.10", "title": f"summary of study {study.name}",
                     "source": f"sph-workbench {solver.__version__}", "history": f"{store.now()}: rebuilt",
                     "study_file": str(study.path), "study_file_content": study.text}
    path = root / study.name / "summary.nc"
    store.write_result(path, summary)
    return path
