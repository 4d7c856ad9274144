"""Workspace layout, atomic writes, provenance and the CF-style netCDF results.

    <workspace>/<study>/cases/<case_id>/statepoint.json   what the case is
                                        record.json       how it ran (Sacred-like)
                                        result.nc         what it gave (CF-1.10): records on t (s)
    <workspace>/<study>/summary.nc                         metrics on the grid
    <workspace>/<study>/convergence.nc                     workbench converge's Richardson
                                                          estimates (summary.nc carries them)
    <workspace>/<study>/.lock                              held while a run is on

    <workspace>/<study>/cases/<case_id>/snapshots.nc     particle fields, only for the
                                                          cases a report figure shows
    <workspace>/<study>/study.json                         the study file's text and the
                                                          fidelity of the last run

A case's status is derived from the files present: done when its result.nc (and, where
the report needs them, its snapshots.nc) exists; failed or interrupted when its record
says so; running only while its record says so and a live run holds the study's lock (a
killed run's cases read as interrupted); otherwise pending. Every file is written to a
temporary file in the same folder and renamed, so no half-written file ever exists.
"""
from __future__ import annotations

import datetime as _dt
import fcntl
import json
import os
import platform
import socket
import subprocess
import tempfile
from dataclasses import fields
from importlib import metadata
from pathlib import Path

import numpy as np
import xarray as xr

import solver

CONVERGENCE_FILE = "convergence.nc"  # <study>/convergence.nc: workbench converge's estimates
DEPENDENCIES = ("numpy", "scipy", "numba", "xarray", "netCDF4", "pandas", "matplotlib", "joblib")
METRIC_ATTRS = {
    "Kt": ("1", "transmission coefficient H_t/H_i (paper Eq. 20)"),
    "Kr": ("1", "reflection coefficient H_r/H_i"),
    "Kd": ("1", "dissipation coefficient sqrt(1 - Kt^2 - Kr^2)"),
    "Kt_energy": ("1", "transmission coefficient from long-wave energy flux"),
    "Kr_energy": ("1", "reflection coefficient from long-wave energy flux"),
    "Kd_energy": ("1", "dissipation coefficient from long-wave energy flux"),
    "H_i": ("m", "incident wave height"),
    "H_r": ("m", "reflected wave height"),
    "H_t": ("m", "transmitted wave height"),
    "runup_max": ("m", "maximum run-up on the structure's seaward face"),
    "t_runup_max": ("s", "time of maximum run-up"),
    "eta_attach": ("m", "surface elevation at the wall when the crest attaches"),
    "t_attach": ("s", "time the crest attaches to the wall"),
    "eta_detach": ("m", "surface elevation at the wall when the crest detaches"),
    "t_detach": ("s", "time the crest detaches from the wall"),
    "residence_time": ("s", "wall residence time t_detach - t_attach"),
    "force_max": ("N m-1", "maximum horizontal force per unit width on the structure (running mean over tau/4)"),
    "t_force_max": ("s", "time of the maximum force"),
    "force_peaks": ("1", "number of force maxima standing out by 20% of the maximum (running mean over tau/4)"),
    "force_oscillation": ("N m-1", "rms of the force's oscillation about its tau-wide running mean over the 4 tau "
                                   "about its maximum (periods tau/20 to tau): what lifts the raw peak above force_max"),
    "force_oscillation_period": ("s", "period of that oscillation (its spectrum's centroid frequency, inverted)"),
    "celerity": ("m s-1", "celerity of the incident crest between gauges"),
    "celerity_transmitted": ("m s-1", "celerity of the transmitted crest"),
    "celerity_long_wave": ("m s-1", "sqrt(g (d + H_i)), the reference for the incident celerity (paper Fig 5)"),
    "celerity_long_wave_transmitted": ("m s-1", "sqrt(g (d + H_t)), the reference for the transmitted celerity"),
    "amplitude_ratio": ("1", "crest height at the last gauge over the first"),
    "energy_rise": ("1", "largest rise of the fluid's energy above its start, over the wave's energy"),
    "energy_loss": ("1", "energy the fluid lost by the end of the run, over the wave's energy"),
    "volume_change": ("1", "relative change of the water's volume (surface-height integral), start to end"),
}


def workspace_root(path: str | None = None) -> Path:
    return Path(path or os.environ.get("WORKBENCH_WORKSPACE") or "workspace").resolve()


def case_dir(root: Path, study: str, case_id: str) -> Path:
    return root / study / "cases" / case_id


def _atomic_write(path: Path, write):
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_json(path: Path, data: dict):
    def w(tmp):
        with open(tmp, "w") as fh:
            json.dump(data, fh, indent=2, sort_keys=True, default=str)
    _atomic_write(path, w)


def read_json(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None


def git_state() -> dict:
    """Commit and dirty flag of the code that runs, when it lives in a git checkout: dirty
    when the solver, the workbench or pyproject.toml differ from the commit (results kept in
    the checkout, such as a workspace under benchmarks/, do not count)."""
    here = Path(__file__).resolve().parent
    code = [str(here), str(here.parent / "solver"), str(here.parent / "pyproject.toml")]
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True,
                                timeout=10).stdout.strip()
        dirty = bool(subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", *code], cwd=here,
                                    capture_output=True, text=True, timeout=10).stdout.strip())
    except (OSError, subprocess.SubprocessError):
        return {"commit": "unknown", "dirty": None}
    return {"commit": commit or "unknown", "dirty": dirty if commit else None}


def provenance() -> dict:
    deps = {}
    for name in DEPENDENCIES:
        try:
            deps[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            deps[name] = "missing"
    return {"solver_version": solver.__version__, "git": git_state(), "python": platform.python_version(),
            "host": socket.gethostname(), "platform": platform.platform(), "dependencies": deps}


def now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def numerics_defaults() -> dict:
    """Today's ``solver.Numerics`` defaults, by field: what a study file resolves against
    (``study.parse_doc``) and what a saved study records."""
    return {f.name: f.default for f in fields(solver.Numerics)}


def save_study(root: Path, study):
    """Keep the study file's text, the fidelity it ran at and the ``solver.Numerics``
    defaults it resolved against beside its cases, so that status, report and reanalyse
    work from the workspace alone and still find its cases after a default moves."""
    write_json(root / study.name / "study.json", {"name": study.name, "file": str(study.path), "text": study.text,
                                                  "part": study.part, "fidelity": study.fidelity,
                                                  "numerics_defaults": numerics_defaults(), "saved": now()})


def saved_study(root: Path, name: str) -> dict | None:
    return read_json(root / name / "study.json")


def spacing_key(kind: str, depth: float, l0: float, h_over_l0: float) -> tuple:
    """The scene kind, the particles per depth d/l0 and h/l0 as a key of the measured costs
    (equal values from different arithmetic agree): a particle-step's cost depends on the
    pairs per particle (h/l0) and on how many particles there are (their working set), which
    the kind and d/l0 set. Keyed by l0 alone, a wall at d = 1 m and d/40 (l0 = 2.5 cm) took
    the cost of a curtain at d = 0.2 m and d/8, 4,900 particles against 50,000, and its
    estimate came out 43-67% low."""
    return kind, round(float(depth) / float(l0), 6), round(float(h_over_l0), 9)


CONTENDED = 0.7  # a case that had less of its cores than this shared them with other runs


def core_share(record: dict) -> float | None:
    """How much of its threads' cores a done case had: its process's CPU seconds over its
    wall seconds times its threads, at most 1 (None for a record written before the CPU
    time was kept). On two idle cores a case on both threads has 0.98 (a draft curtain run,
    numba's threads waiting busily between passes), two one-thread cases side by side ~1
    each; three one-thread cases would have ~0.67 each."""
    cpu, wall = record.get("cpu_seconds"), record.get("wall_seconds")
    if not (cpu and wall):
        return None
    return min(1.0, cpu / (wall * max(1, record.get("threads") or 1)))


def measured_costs(root: Path, latest: int = 8) -> dict:
    """What the done cases of the workspace cost, as they ran (``study.estimate_cost``
    reads it), the ``latest`` of each kind by end time (the code and machine as they are):

        "us":       {spacing_key(kind, d, l0, h_over_l0): {case id: us per particle-step}}
        "speed":    {(scene kind, epsilon, d/l0): {case id: the fastest speed the time
                    step followed, C l0 n_steps / duration, over eps sqrt(g d)}}
        "overhead": {case id: the case's wall time over its solver time (set-up, analysis,
                    writing)}
        "share":    {case id: ``core_share``, for the records that keep their CPU time}
    """
    found: dict = {"us": {}, "speed": {}, "overhead": {}}
    shares = {}
    for path in root.glob("*/cases/*/record.json"):
        rec = read_json(path)
        if not (rec and rec.get("status") == "done" and rec.get("us_per_particle_step")):
            continue
        key = (rec.get("end", ""), rec["case_id"])
        point = read_json(path.parent / "statepoint.json") or {}
        if point.get("kind") and point.get("depth"):
            spacing = spacing_key(point["kind"], point["depth"], rec["l0"],
                                  point.get("h_over_l0", solver.Numerics().h_over_l0))
            found["us"].setdefault(spacing, []).append(key + (rec["us_per_particle_step"],))
        share = core_share(rec)
        if share is not None:
            shares[rec["case_id"]] = share
        if rec.get("solver_seconds"):
            found["overhead"].setdefault(None, []).append(key + (rec["wall_seconds"] / rec["solver_seconds"],))
        if point.get("duration") and point.get("epsilon"):
            courant = point.get("courant", solver.Numerics().courant)
            speed = courant * rec["l0"] * rec["n_steps"] / point["duration"]
            wave = point["epsilon"] * np.sqrt(point.get("gravity", 9.81) * point["depth"])
            layers = round(float(point["depth"]) / float(rec["l0"]), 6)
            found["speed"].setdefault((point["kind"], round(point["epsilon"], 9), layers), []).append(
                key + (speed / wave,))
    out = {name: {k: {cid: v for _, cid, v in sorted(runs)[-latest:]} for k, runs in table.items()}
           for name, table in found.items()}
    out["overhead"] = out["overhead"].get(None, {})
    out["share"] = shares
    return out


def case_status(root: Path, study: str, cid: str, snapshots: bool = False) -> str:
    """done | failed | interrupted | running | pending, from the files present (module doc)."""
    d = case_dir(root, study, cid)
    if (d / "result.nc").is_file() and (not snapshots or (d / "snapshots.nc").is_file()):
        return "done"
    rec = read_json(d / "record.json")
    status = rec.get("status") if rec else None
    if status == "running":
        return "running" if StudyLock.held(root, study) else "interrupted"
    if status in ("failed", "interrupted"):
        return status
    return "pending"


def result_dataset(case, result, metrics: dict, record: dict) -> xr.Dataset:
    """The CF-1.10 dataset of one finished case."""
    v = case.values
    gauges = np.asarray(result.gauge_x, float)
    ds = xr.Dataset(
        data_vars={
            "eta": (("gauge", "t"), result.eta,
                    {"units": "m", "long_name": "free-surface elevation above still water",
                     "standard_name": "sea_surface_height_above_mean_sea_level"}),
            "force": (("t",), result.force,
                      {"units": "N m-1", "long_name": "horizontal pressure force per unit width on the structure "
                                                      "(seaward face minus lee face)"}),
            "runup": (("t",), result.runup,
                      {"units": "m", "long_name": "waterline elevation above still water on the structure's seaward face"}),
            "energy": (("t",), result.energy,
                       {"units": "J m-1", "long_name": "kinetic plus potential energy of the fluid per unit width"}),
            "ppe_iterations": (("t",), result.ppe_iterations.astype(np.int32),
                               {"units": "1", "long_name": "preconditioned CG iterations of the step"}),
        },
        coords={
            # t: simulated time in seconds from the start of the run, a duration with no
            # calendar epoch. CF reserves a variable named "time" for "<unit> since <date>"
            # units, which xarray would decode to datetimes nobody analyses a wave with.
            "t": ("t", result.time, {"units": "s", "long_name": "simulated time since the start of the run"}),
            "gauge": ("gauge", np.arange(gauges.size, dtype=np.int32), {"long_name": "gauge index", "units": "1"}),
            "x_gauge": ("gauge", gauges, {"units": "m", "long_name": "gauge distance from the flume's left end"}),
            "epsilon": ((), float(v["epsilon"]), {"units": "1", "long_name": "incident amplitude a/d"}),
            "immersion": ((), float(v.get("immersion", np.nan)),
                          {"units": "1", "long_name": "curtain immersion d_immer/d (NaN: no curtain)"}),
            "l0": ((), float(result.settings["l0"]), {"units": "m", "long_name": "initial particle spacing"}),
            "depth": ((), float(v["depth"]), {"units": "m", "long_name": "still-water depth"}),
        },
    )
    set_metrics(ds, metrics)
    git = record["provenance"]["git"]
    ds.attrs = {
        "Conventions": "CF-1.10",
        "title": f"ISPH solitary-wave case {case.case_id} of study {case.study}",
        "institution": "sph-workbench",
        "source": f"sph-workbench ISPH solver {solver.__version__}, git {git['commit']}"
                  f"{' (dirty)' if git['dirty'] else ''}",
        "history": f"{record['end']}: computed by workbench in {record['wall_seconds']:.1f} s "
                   f"({result.n_particles} particles, {result.n_steps} steps)",
        "statepoint": json.dumps(case.values, sort_keys=True),
        "settings": json.dumps(result.settings, sort_keys=True, default=str),
        "case_id": case.case_id,
        "n_particles": int(result.n_particles),
        "n_steps": int(result.n_steps),
        "wall_seconds": float(result.wall_seconds),
        "us_per_particle_step": float(result.us_per_particle_step),
    }
    return ds


def set_metrics(ds: xr.Dataset, metrics: dict):
    """Store each metric as a scalar variable of ``ds`` with its units and long name."""
    for name, value in metrics.items():
        units, long_name = METRIC_ATTRS[name]
        ds[name] = ((), float(value), {"units": units, "long_name": long_name})


def write_result(path: Path, ds: xr.Dataset):
    """Atomic netCDF write; coordinates carry no _FillValue (CF 2.5.1)."""
    encoding = {name: {"_FillValue": None} for name in ds.coords if ds[name].dtype.kind == "f"}
    _atomic_write(path, lambda tmp: ds.to_netcdf(tmp, engine="netcdf4", encoding=encoding))


def snapshot_dataset(case, result, depth: float) -> xr.Dataset:
    """The fluid particles' positions and pressure at each snapshot, float32 (a report's
    particle figure and animation read them)."""
    snaps = result.snapshots

    def stack(k):
        return np.asarray([s[k] for s in snaps], np.float32)

    return xr.Dataset(
        data_vars={
            "x": (("frame", "particle"), stack("x"), {"units": "m", "long_name": "particle x from the flume's left end"}),
            "y": (("frame", "particle"), stack("y"), {"units": "m", "long_name": "particle height above the bed"}),
            "p": (("frame", "particle"), stack("p"), {"units": "Pa", "long_name": "particle pressure"}),
        },
        coords={"t": ("frame", np.asarray([s["time"] for s in snaps], float),
                         {"units": "s", "long_name": "simulated time of the snapshot"})},
        attrs={"Conventions": "CF-1.10", "title": f"particle snapshots of case {case.case_id} of study {case.study}",
               "case_id": case.case_id, "depth": float(depth),
               "settings": json.dumps(result.settings, sort_keys=True, default=str)},
    )


def write_snapshots(path: Path, ds: xr.Dataset):
    enc = {k: {"zlib": True, "complevel": 4} for k in ds.data_vars}
    enc.update({k: {"_FillValue": None} for k in ds.coords})
    _atomic_write(path, lambda tmp: ds.to_netcdf(tmp, engine="netcdf4", encoding=enc))


def open_result(path: Path) -> xr.Dataset | None:
    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            return ds.load()
    except (OSError, ValueError, KeyError):
        return None


class StudyLock:
    """An exclusive lock on a study's workspace, held while a run is on."""

    def __init__(self, root: Path, study: str):
        self.path = root / study / ".lock"
        self.fh = None

    @staticmethod
    def held(root: Path, study: str) -> bool:
        """Whether a live run (this process included) holds the study's lock."""
        path = root / study / ".lock"
        if not path.is_file():
            return False
        with open(path, "a+") as fh:
            try:
                fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                return True
            fcntl.flock(fh, fcntl.LOCK_UN)
        return False

    def __enter__(self):
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.fh = open(self.path, "a+")
        try:
            fcntl.flock(self.fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self.fh.seek(0)
            holder = self.fh.read().strip() or "another process"
            self.fh.close()
            raise RuntimeError(f"study workspace {self.path.parent} is in use by {holder}; "
                               f"wait for that run to finish (or stop it) before starting another") from None
        self.fh.seek(0)
        self.fh.truncate()
        self.fh.write(f"pid {os.getpid()} on {socket.gethostname()} since {now()}")
        self.fh.flush()
        return self

    def __exit__(self, *exc):
        self.fh.seek(0)
        self.fh.truncate()
        fcntl.flock(self.fh, fcntl.LOCK_UN)
        self.fh.close()
