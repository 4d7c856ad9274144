"""Run a study's missing cases with joblib (loky locally, Dask for clusters).

One failing case is recorded as failed with its reason and traceback; the others go on.
Results stream back as cases finish; a kill loses at most the cases in flight, because
every file is written atomically and completion is read from the files present.
"""
from __future__ import annotations

import os
import sys
import threading
import time as _time
import traceback
from contextlib import nullcontext
from pathlib import Path

import joblib
import numpy as np
import xarray as xr

import solver
from solver.scene import Curtain, VerticalWall

from . import store
from .analysis import RecordTooShort, case_metrics
from .study import Case, Study

PROGRESS_FILE = "progress.json"


def run_case(case: Case, root: str) -> dict:
    """Run one case and store it. Never raises for a failing case: returns its record."""
    root = Path(root)
    folder = store.case_dir(root, case.study, case.case_id)
    store.write_json(folder / "statepoint.json", {"kind": case.kind, **case.values})
    record = {"case_id": case.case_id, "study": case.study, "status": "running", "start": store.now(),
              "grid_point": case.grid_point, "provenance": store.provenance()}
    store.write_json(folder / "record.json", record)
    progress_path = folder / PROGRESS_FILE
    last = [0.0]

    def progress(t, duration):
        stamp = _time.monotonic()
        if stamp - last[0] > 1.0 or t >= duration:
            last[0] = stamp
            store.write_json(progress_path, {"t": t, "duration": duration})

    start = _time.perf_counter()
    try:
        scene = case.scene()
        result = solver.simulate(scene, case.duration, progress=progress)
        sx = scene.structure_x if isinstance(scene.structure, (VerticalWall, Curtain)) else None
        x_structure = scene.curtain_x if isinstance(scene.structure, Curtain) else sx
        try:
            metrics = case_metrics(case.kind, result.time, result.gauge_x, result.eta, result.force,
                                   result.runup, scene.depth, x_structure)
            record["metrics_error"] = None
        except RecordTooShort as exc:
            metrics = {}
            record["metrics_error"] = str(exc)
        record.update(status="done", end=store.now(), wall_seconds=_time.perf_counter() - start,
                      n_particles=result.n_particles, n_fluid=result.n_fluid, n_steps=result.n_steps,
                      solver_seconds=result.wall_seconds, us_per_particle_step=result.us_per_particle_step,
                      l0=scene.spacing, metrics=metrics)
        store.write_result(folder / "result.nc", store.result_dataset(case, result, metrics, record))
    except Exception as exc:  # recorded, never fatal for the study
        record.update(status="failed", end=store.now(), wall_seconds=_time.perf_counter() - start,
                      reason=f"{type(exc).__name__}: {exc}", traceback=traceback.format_exc())
    store.write_json(folder / "record.json", record)
    if progress_path.exists():
        progress_path.unlink()
    return record


class ProgressBar:
    """One line on stderr: cases done / total, failures, and the running cases' simulated time."""

    def __init__(self, root: Path, study: Study, todo: list, out=None):
        self.root, self.study, self.todo, self.out = root, study, todo, out or sys.stderr
        self.done = self.failed = 0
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
        self.draw()

    def draw(self, final=False):
        running = []
        for case in self.todo:
            p = store.read_json(store.case_dir(self.root, self.study.name, case.case_id) / PROGRESS_FILE)
            if p:
                running.append(f"{case.case_id[:6]} {p['t']:.2f}/{p['duration']:.2f} s")
        n = len(self.todo)
        elapsed = _time.monotonic() - self.started
        line = (f"[{self.study.name}] {self.done + self.failed}/{n} cases"
                f"{f' ({self.failed} failed)' if self.failed else ''}, {elapsed:.0f} s"
                + (f" | running: {', '.join(running)}" if running and not final else ""))
        end = "\n" if final or not self.out.isatty() else ""
        print(("\r" if self.out.isatty() else "") + line[:200].ljust(80 if self.out.isatty() else 0),
              end=end, file=self.out, flush=True)

    def _loop(self):
        while not self._stop.wait(5.0 if not self.out.isatty() else 1.0):
            self.draw()


def select_cases(root: Path, study: Study, retry_failed: bool) -> list:
    statuses = {c.case_id: store.case_status(root, study.name, c.case_id) for c in study.cases}
    wanted = {"pending", "failed"} if retry_failed else {"pending"}
    return [c for c in study.cases if statuses[c.case_id] in wanted]


def run_study(study: Study, root: Path, jobs: int | None = None, scheduler: str | None = None,
              retry_failed: bool = False, out=None) -> list:
    """Run the cases not yet done (and the failed ones with ``retry_failed``), stream
    their records back, then rebuild summary.nc. Returns the records of this run."""
    out = out or sys.stderr
    with store.StudyLock(root, study.name):
        todo = select_cases(root, study, retry_failed)
        if not todo:
            print(f"[{study.name}] all {len(study.cases)} cases are already done; nothing to run "
                  f"(delete a case's result.nc to rerun it, or use --retry-failed for failed ones)", file=out)
            write_summary(root, study)
            return []
        n_jobs = jobs or os.cpu_count() or 1
        context = nullcontext()
        client = None
        if scheduler:
            from dask.distributed import Client  # optional dependency: the "cluster" extra
            client = Client(scheduler)
            context = joblib.parallel_config(backend="dask")
            n_jobs = -1
        records = []
        try:
            with context, ProgressBar(root, study, todo, out) as bar:
                parallel = joblib.Parallel(n_jobs=min(n_jobs, len(todo)) if n_jobs > 0 else n_jobs,
                                           return_as="generator_unordered")
                for record in parallel(joblib.delayed(run_case)(c, str(root)) for c in todo):
                    records.append(record)
                    bar.finished(record)
        finally:
            if client is not None:
                client.close()
            write_summary(root, study)
        return records


def write_summary(root: Path, study: Study) -> Path | None:
    """summary.nc: every finished case's metrics on the grid's dimensions (NaN where a
    case is missing), rebuilt from the stored results."""
    dims = list(study.grid)
    coords = {k: study.grid[k] for k in dims}
    shape = tuple(len(v) for v in coords.values())
    data: dict = {}
    attrs: dict = {}
    for case in study.cases:
        ds = store.open_result(store.case_dir(root, study.name, case.case_id) / "result.nc")
        if ds is None:
            continue
        index = tuple(study.grid[k].index(case.grid_point[k]) for k in dims)
        for name in store.METRIC_ATTRS:
            if name in ds:
                arr = data.setdefault(name, np.full(shape, np.nan))
                arr[index] = float(ds[name])
                attrs[name] = dict(ds[name].attrs)
        for name in ("n_particles", "wall_seconds"):
            data.setdefault(name, np.full(shape, np.nan))[index] = float(ds.attrs[name])
    attrs["n_particles"] = {"units": "1", "long_name": "particles in the case"}
    attrs["wall_seconds"] = {"units": "s", "long_name": "solver wall time of the case"}
    summary = xr.Dataset({k: (dims, v, attrs[k]) for k, v in data.items()},
                         coords={k: (k, np.asarray(v), {"long_name": k}) for k, v in coords.items()})
    summary.attrs = {"Conventions": "CF-1.10", "title": f"summary of study {study.name}",
                     "source": f"sph-workbench {solver.__version__}", "history": f"{store.now()}: rebuilt",
                     "study_file": str(study.path)}
    path = root / study.name / "summary.nc"
    store.write_result(path, summary)
    return path
