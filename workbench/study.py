"""Study files (``studies/*.toml``) -> a validated grid of cases with stable ids.

A study answers one scientific question. Its file holds

    [study]     name, description, scene ("wall" | "curtain" | "flume"), fidelity,
                duration (s, optional: sized from the scene when absent), after_arrival
                (a wall study's tau past the crest's arrival when duration is absent)
    [scene]     fixed scene values: depth, length, epsilon, immersion, curtain_x,
                crest_x, toe, l0, gauges
    [numerics]  optional solver settings (fields of ``solver.Numerics``)
    [grid]      lists that are crossed into cases; keys are scene or numerics keys, or
                fidelity
    [report]    optional: ``snapshots`` and ``animate`` pick one case each (a table of
                grid values) whose particle field is stored every ``snapshot_interval``
                tau for the report's particle figure and animation

A suite file (``[suite]`` and ``[part.NAME]`` tables, each a study's sections) holds several
such studies, run one after the other (``load_studies``); a suite's own ``[numerics]`` is
every part's, under the part's own.

Everything is checked before anything runs; errors name the file, the key, the value
and what is allowed. A case's id is the hash of its canonical state point (every value
that changes the result, floats normalised), as in signac.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import tomllib
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np

import solver
from solver.particles import build_particles
from solver.scene import FIDELITY_DEPTH_FRACTION, SceneError
from solver.waves import exact_solitary_wave, tail_distance

from .store import CONTENDED, numerics_defaults, spacing_key

STUDIES_DIR = Path(__file__).resolve().parent.parent / "studies"
KINDS = ("wall", "curtain", "flume")
SECTIONS = ("study", "scene", "numerics", "grid", "report")
SCENE_KEYS = {"depth": float, "length": float, "epsilon": float, "immersion": float, "curtain_x": float,
              "crest_x": float, "toe": float, "l0": float, "gauges": list}
_PLAIN_SCENE = {"depth", "length", "epsilon", "crest_x", "toe", "l0", "gauges"}
SCENE_KEYS_BY_KIND = {"wall": _PLAIN_SCENE, "flume": _PLAIN_SCENE, "curtain": set(SCENE_KEYS)}
# units of the keys a grid or summary carries (UDUNITS); keys without units are absent
KEY_UNITS = {"depth": "m", "length": "m", "epsilon": "1", "immersion": "1", "curtain_x": "m", "crest_x": "m",
             "toe": "1", "l0": "m", "duration": "s", "courant": "1", "h_over_l0": "1", "viscosity": "m2 s-1",
             "surface_threshold": "1", "surface_anchor": "1", "surface_ramp": "1", "tip_band": "1", "tip_crossing": "1",
             "density_relaxation": "1", "ppe_tolerance": "1", "ppe_max_iterations": "1", "shifting": "1",
             "dummy_layers": "1", "surface_filter": "1", "rate_courant": "1", "gravity": "m s-2", "rho0": "kg m-3"}
# the solver's field names (solver.SceneError.field) -> the study file's keys
FIELD_KEYS = {"wave.epsilon": "epsilon", "wave.crest_x": "crest_x", "wave.toe": "toe",
              "structure.immersion": "immersion", "structure.x": "curtain_x", "gauges": "gauges", "depth": "depth",
              "length": "length", "l0": "l0", "fidelity": "fidelity", "duration": "duration"}
NUMERIC_KEYS = {f.name: f.type for f in fields(solver.Numerics)}
# Numerics settings added after runs were kept: a case's id carries one only when it is set
# away from its default, so that the kept runs keep their ids (rate_courant's default
# changes nothing at C >= 0.1, where they ran; a kept run at a smaller C ran the old scheme,
# as its record's commit says)
LATE_NUMERICS = ("rate_courant", "kernel", "wall_jump", "curtain_dummies")
# ... and curtain settings added after runs were kept, which do nothing without a curtain:
# left out of the ids of the other scenes (a curtain case's id carries them, so runs of
# the scheme before them are not taken for runs of it)
CURTAIN_NUMERICS = ("tip_crossing", "curtain_dummies")
# ... and settings added with a default that changes results, by the value that gives the
# scheme before them: that value is left out of a case's id (the runs kept before them keep
# their ids, and a run of the new default gets an id of its own), and a study saved before
# one existed resolves it so (it expands to the cases it ran)
ADDED_NUMERICS = {"volume_hold": 0.0}
STUDY_KEYS = {"name": str, "description": str, "scene": str, "fidelity": str, "duration": float,
              "after_arrival": float}
# tau a wall run lasts past the crest's arrival at the wall, unless [study] after_arrival
# says otherwise (``benchmarks/shorter_runs.py``: every wall metric of the paper runs the
# same from 6 tau on; the report's Fig 3 draws 6 tau past the maximum run-up)
WALL_AFTER_ARRIVAL = 15.0
# the share of the time the whole wave takes to pass a gauge that a curtain run lasts past
# the later of the reflected and transmitted crests' passages (``default_duration``)
CURTAIN_PAD = 0.35
SUITE_KEYS = {"name": str, "description": str, "fidelity": str}
PAPER_CURTAIN = dict(depth=0.2, length=10.0, curtain_x=4.0)
# (particles per depth d/l0, us per particle-step) of whole runs on one thread each, two
# at a time on the 2-core development machine, the paper's curtain cases with today's
# solver (2faa3be and 443bb0e, the same bits; the small hours of 2026-12-18): the medians
# of the paper's cases rerun at d/20 (2.06-2.29, 2.13) and of a fresh clone's quick start
# at d/12 (1.78-1.83 leaving out the two cases that compiled numba, 1.815), taken to d/10
# along that slope; d/40 at LADDER_STEP_COST_US' ratio to d/20 (1.19); interpolated
# log-log in between. On a slow day the machine runs up to 1.7 times slower; a workspace's
# own done cases at a spacing replace it.
STEP_COST_US = ((10.0, 1.71), (20.0, 2.13), (40.0, 2.53))
# the same of the solver and scheme the trade study's ladders ran (the defaults before
# ef9188e, pinned in studies/resolution_tradeoff.toml; records of the paper runs and the
# trade study, idle machine: 3.7-3.8 us at d/10, 6.0-6.1 at d/20; d/40 the benchmark's
# 20-step figure, 6.07, times the same whole-run excess, 1.18): the nominal cost its
# trade figure is drawn against (``trade.nominal_core_seconds``)
LADDER_STEP_COST_US = ((10.0, 3.7), (20.0, 6.05), (40.0, 7.2))
STEP_COST_H_OVER_L0 = 2.0  # the smoothing length STEP_COST_US was measured at (the paper's)
# a particle-step's cost at smoothing length h/l0 over its cost at STEP_COST_H_OVER_L0 (the
# pairs per particle go as (h/l0)^2): 0.06 + 0.94 (h / 2 l0)^2 fits benchmarks/speed.py at
# paper fidelity, one thread (h/l0 1.5: 0.58-0.59 measured, 0.59 fitted; 1.3: 0.46-0.50, 0.46)
SMOOTHING_FIXED_SHARE = 0.06
# the time-step speed of a run (C l0 steps / duration) over eps sqrt(g d), by scene kind,
# the medians of the paper runs' records: curtain 1.1-1.45 (eps 0.6 and 0.3), wall 0.95-1.0
# above eps 0.3; a workspace's own done cases of the kind and eps replace it
WAVE_SPEED_PER_EPSILON = {"curtain": 1.3, "wall": 1.0, "flume": 1.1}
# a case's wall time over its solver time (set-up, analysis, writing): 1.01-1.10 in the
# paper runs' records
OVERHEAD = 1.05
# eta/d of the wave's front whose reflection off a flume's far wall must reach no
# gauge before a run ends (``far_wall_length``): at d/12 the records of a flume that met
# it (8.8 m at eps = 0.3 and 0.6) stayed within 0.004 d of a 10 m flume's; one 1 cm short of
# it (8.0 m, eps = 0.3) was 0.008 d off at the end, one 0.8 m short (7.2 m) 0.4 d
FAR_WALL_FRONT = 0.01


class StudyError(ValueError):
    """A study file is malformed; the message names the file and the key."""


@dataclass(frozen=True)
class Case:
    """One point of a study's grid: the state point and everything derived from it."""

    study: str
    kind: str
    values: dict            # scene values (SI), fidelity, duration and numerics
    case_id: str
    grid_point: dict        # the grid coordinates of this case
    snapshot_interval: float = 0.0  # tau between stored particle snapshots; 0 = none (not part of the id)
    scheme: dict = field(default_factory=dict)  # the suite's [numerics]: the scheme its knobs depart from

    def scene(self) -> solver.Scene:
        return build_scene(self.kind, self.values)

    @property
    def duration(self) -> float:
        return float(self.values["duration"])

    def far_wall_note(self) -> str:
        """'' or, for a curtain or flat flume too short for its run (``far_wall_length``),
        a warning that the far wall's reflection reaches a gauge before the run ends (a
        wall scene's structure is that wall: its reflection is what the run is for)."""
        if self.kind not in ("curtain", "flume"):
            return ""
        scene = self.scene()
        need = far_wall_length(scene, self.values["gauges"], self.duration)
        if scene.flume_length >= need:
            return ""
        return (f"the far wall's reflection reaches the gauge at x = {max(self.values['gauges']):g} m before the "
                f"run ends: length >= {need:.2f} m keeps it off the records")

    def lattice_note(self) -> str:
        """'' or, for a curtain whose tip the particle lattice moves (the tip sits on a
        row boundary: d (1 - d_immer/d) must be a whole number of l0), what is modelled."""
        if self.kind != "curtain":
            return ""
        scene = self.scene()
        modelled = 1.0 - scene.curtain_tip / scene.depth
        asked = self.values["immersion"]
        if abs(modelled - asked) < 1e-9:
            return ""
        return (f"d_immer/d {asked:g} modelled as {modelled:.3g} at l0 = d/{scene.depth / scene.spacing:.3g} "
                f"(tip on the lattice)")


@dataclass
class Study:
    name: str
    description: str
    kind: str
    path: Path
    grid: dict
    text: str = ""          # the study file's content, kept with the results
    fidelity: str = "draft"
    cases: list = field(default_factory=list)
    report: dict = field(default_factory=dict)  # [report] key -> the case id it picks
    part: str | None = None  # the [part.NAME] of a suite file this study is (its text is the suite's)


def _canonical(value):
    if isinstance(value, float):
        return float(f"{value:.12g}")
    if isinstance(value, (list, tuple)):
        return [_canonical(v) for v in value]
    if isinstance(value, dict):
        return {k: _canonical(v) for k, v in sorted(value.items())}
    return value


def case_id(statepoint: dict) -> str:
    """md5 of the canonical JSON of a state point (first 12 hex digits)."""
    text = json.dumps(_canonical(statepoint), sort_keys=True)
    return hashlib.md5(text.encode()).hexdigest()[:12]


def default_gauges(kind: str, values: dict) -> list[float]:
    """Gauge positions (m) that separate the waves a scene's analysis needs.

    wall:    a line of gauges every d/4 over the last 3 d before the wall (crest
             attachment), and one 6 d seaward of it (incident wave).
    curtain: 8 d and 6 d before the curtain (incident celerity; at 6 d the incident and
             reflected crests pass apart in time), 10 d and 12 d behind it (the
             transmitted wave has formed; its celerity).
    flume:   every 5 d from the crest's start over 25 d (celerity, amplitude).
    """
    d = values["depth"]
    if kind == "wall":
        end = values["length_m"]
        return [end - 6 * d] + [end - k * 0.25 * d for k in range(12, 0, -1)]
    if kind == "curtain":
        xc = values["curtain_x"]
        return [xc - 8 * d, xc - 6 * d, xc + 10 * d, xc + 12 * d]
    return [values["crest_m"] + 5 * k * d for k in range(0, 6)]


def build_scene(kind: str, values: dict, with_gauges: bool = True) -> solver.Scene:
    num_values = {k: values[k] for k in NUMERIC_KEYS if k in values}
    structure = None
    if kind == "wall":
        structure = solver.VerticalWall()
    elif kind == "curtain":
        structure = solver.Curtain(x=values["curtain_x"], immersion=values["immersion"])
    return solver.Scene(
        depth=values["depth"],
        wave=solver.SolitaryWave(values["epsilon"], crest_x=values.get("crest_x"),
                                 **({"toe": values["toe"]} if "toe" in values else {})),
        structure=structure,
        gauges=tuple(values.get("gauges", ())) if with_gauges else (),
        length=values.get("length"),
        l0=values.get("l0"),
        fidelity=values.get("fidelity", "paper"),
        numerics=solver.Numerics(**num_values),
    )


def default_duration(kind: str, scene: solver.Scene, gauges, after_arrival: float = WALL_AFTER_ARRIVAL,
                     pad: float = CURTAIN_PAD) -> float:
    """Seconds until the waves the analysis needs have passed their gauges (a wall's crest
    ``after_arrival`` tau past its arrival at the wall; a curtain's last crest ``pad`` of
    the wave's passing time past its gauge)."""
    d, g = scene.depth, scene.numerics.gravity
    c = exact_solitary_wave(scene.wave.epsilon).froude * np.sqrt(g * d)
    tau = np.sqrt(d / g)
    width = 2.0 * scene.tail / c  # time the whole wave, tails down to its toe, takes to pass a gauge
    if kind == "wall":
        return (scene.flume_length - scene.crest_x) / c + after_arrival * tau
    if kind == "curtain":
        x_c = scene.curtain_x
        reflected = (2 * x_c - scene.crest_x - gauges[1]) / c
        transmitted = (gauges[-1] - scene.crest_x) / c
        return max(reflected, transmitted) + pad * width
    return (max(gauges) - scene.crest_x) / c + 0.25 * width


def far_wall_length(scene: solver.Scene, gauges, duration: float) -> float:
    """The shortest flume (m) whose far wall's reflection of the wave's front (eta =
    ``FAR_WALL_FRONT`` d ahead of the crest) reaches none of ``gauges`` within ``duration``
    (s): the reflection is the wave's image about the wall, and the incident crest,
    unimpeded, would stand at crest_x + c duration at the end (the transmitted wave, lower,
    is slower and shorter: the bound is safe)."""
    eps, d = scene.wave.epsilon, scene.depth
    c = exact_solitary_wave(eps).froude * np.sqrt(scene.numerics.gravity * d)
    front = tail_distance(eps, FAR_WALL_FRONT) * d
    return 0.5 * (scene.crest_x + c * duration + max(gauges) + front)


def _check_type(path, section, key, value, kind):
    if kind is float and isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if kind is int and isinstance(value, int) and not isinstance(value, bool):
        return value
    if kind is str and isinstance(value, str):
        return value
    if kind is list and isinstance(value, list) and all(isinstance(v, (int, float)) for v in value):
        return [float(v) for v in value]
    name = getattr(kind, "__name__", str(kind))
    raise StudyError(f"{path}: [{section}] {key} = {value!r}: expected {name}")


def _numeric_type(key):
    t = NUMERIC_KEYS[key]
    return {"float": float, "int": int, "str": str}.get(t, t) if isinstance(t, str) else t


def numerics_changes(pairs) -> dict:
    """``solver.Numerics`` settings from ``key=value`` strings (a benchmark's command line),
    each value of its field's type."""
    changes = {}
    for item in pairs:
        key, _, value = item.partition("=")
        if key not in NUMERIC_KEYS or not value:
            raise StudyError(f"{item!r}: expected key=value with key one of {', '.join(sorted(NUMERIC_KEYS))}")
        changes[key] = _numeric_type(key)(value)
    return changes


def resolve(name_or_path: str) -> Path:
    """A study name (file in studies/) or a path to a TOML file anywhere."""
    p = Path(name_or_path)
    if p.suffix == ".toml" or p.exists():
        if not p.is_file():
            raise StudyError(f"{p}: no such study file")
        return p
    candidate = STUDIES_DIR / f"{name_or_path}.toml"
    if not candidate.is_file():
        known = sorted(q.stem for q in STUDIES_DIR.glob("*.toml"))
        raise StudyError(f"no study named {name_or_path!r}; known studies: {', '.join(known)} "
                         f"(or give a path to a .toml file)")
    return candidate


REPORT_KEYS = {"snapshots": dict, "animate": dict, "snapshot_interval": float}
DEFAULT_SNAPSHOT_INTERVAL = 0.5  # tau between particle snapshots of the cases a figure shows


def _scene_error(path, exc: SceneError, base: dict, grid: dict, point: dict) -> StudyError:
    """A solver range error restated in the study file's terms: file, section, key, value."""
    name = exc.field.split("[")[0]
    key = FIELD_KEYS.get(name, name.removeprefix("numerics."))
    if key == "l0" and key not in base and key not in grid:
        key = "fidelity"
    section = "grid" if key in grid else ("study" if key in ("fidelity", "duration") else
                                          "numerics" if key in NUMERIC_KEYS else "scene")
    where = f" (case {point})" if grid else ""
    return StudyError(f"{path}: [{section}] {key} = {exc.value!r}{where}: {exc.valid}")


def _selector(path, key, table, grid, cases) -> str:
    """The id of the one case a [report] table (grid key -> value) picks."""
    for k, v in table.items():
        if k not in grid:
            raise StudyError(f"{path}: [report] {key} = {table!r}: {k!r} is not a [grid] key; "
                             f"grid keys: {', '.join(grid) or 'none'}")
        if _canonical(v) not in [_canonical(x) for x in grid[k]]:
            raise StudyError(f"{path}: [report] {key}: {k} = {v!r} is not on the grid {grid[k]}")
    hits = [c for c in cases if all(_canonical(c.grid_point[k]) == _canonical(v) for k, v in table.items())]
    if len(hits) != 1:
        raise StudyError(f"{path}: [report] {key} = {table!r} picks {len(hits)} cases; name one value for each "
                         f"grid key ({', '.join(grid)})")
    return hits[0].case_id


def load_study(name_or_path: str, fidelity: str | None = None) -> Study:
    """Parse, validate and expand a study file (a name in studies/ or a path) into its cases.
    ``fidelity`` overrides the file's (and any fidelity in its grid). A suite of several
    studies is refused, naming them."""
    studies = load_studies(name_or_path, fidelity)
    if len(studies) > 1:
        raise StudyError(f"{name_or_path} is a suite of {len(studies)} studies; name one of them: "
                         f"{', '.join(s.name for s in studies)}")
    return studies[0]


def load_studies(name_or_path: str, fidelity: str | None = None, parts: list | None = None) -> list[Study]:
    """The studies of a file: the one study of a study file, or the parts of a suite in
    file order (only those named in ``parts``, when given). A suite (``[suite]`` name,
    description, fidelity) holds studies that one question needs but one grid cannot
    cross, e.g. several scenes, or knobs varied one at a time: each ``[part.NAME]`` table is
    a study file's content ([part.NAME.study], [part.NAME.scene], ...), run and stored as
    the study SUITE-NAME. A ``[numerics]`` table beside ``[suite]`` holds settings every
    part takes (e.g. the scheme kept runs measured); a part's own [part.NAME.numerics] and
    [part.NAME.grid] override it."""
    path = resolve(name_or_path)
    return parse_studies(path.read_text(), path, fidelity, parts)


def parse_studies(text: str, path, fidelity: str | None = None, parts: list | None = None,
                  defaults: dict | None = None) -> list[Study]:
    """``load_studies`` on the TOML ``text`` (``path`` names it in errors). Only the parts
    named in ``parts`` are parsed, so that a fidelity one part cannot take (a curtain too
    deep for draft) does not refuse the others. ``defaults``: the ``solver.Numerics``
    defaults to resolve the text against (those a saved study ran with,
    ``numerics_defaults``); today's when None."""
    doc = _toml(text, path)
    if "suite" not in doc:
        if parts:
            raise StudyError(f"--part {parts[0]}: {path} is a study, not a suite; drop --part")
        return [parse_doc(doc, text, path, fidelity, defaults=defaults)]
    unknown = set(doc) - {"suite", "part", "numerics"}
    if unknown:
        raise StudyError(f"{path}: unknown section [{sorted(unknown)[0]}] in a suite; allowed: [suite], [numerics], "
                         f"[part.NAME]")
    shared = doc.get("numerics", {})
    head = doc["suite"]
    for k in head:
        if k not in SUITE_KEYS:
            raise StudyError(f"{path}: [suite] unknown key {k!r}; allowed: {', '.join(sorted(SUITE_KEYS))}")
    head = {k: _check_type(path, "suite", k, v, SUITE_KEYS[k]) for k, v in head.items()}
    wanted, parts = parts, doc.get("part", {})
    if not parts:
        raise StudyError(f"{path}: a suite needs at least one [part.NAME] study")
    for part in wanted or ():
        if part not in parts:
            raise StudyError(f"--part {part}: {path} has no such part; its parts: {', '.join(parts)}")
    name = head.get("name", Path(str(path)).stem)
    studies = []
    for part, body in parts.items():
        if wanted and part not in wanted:
            continue
        if not isinstance(body, dict):
            raise StudyError(f"{path}: part.{part} = {body!r}: expected a table of study sections")
        body = {k: dict(v) if isinstance(v, dict) else v for k, v in body.items()}
        if shared:
            body["numerics"] = {**shared, **body.get("numerics", {})}
        top = body.setdefault("study", {})
        if "name" in top:
            raise StudyError(f"{path}: [part.{part}.study] name: a part is named by its table ({name}-{part})")
        top["name"] = f"{name}-{part}"
        if "fidelity" in head:
            top.setdefault("fidelity", head["fidelity"])
        study = parse_doc(body, text, path, fidelity, where=f" [part.{part}]", scheme=shared, defaults=defaults)
        study.part = part
        studies.append(study)
    return studies


def _toml(text: str, path) -> dict:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise StudyError(f"{path}: not valid TOML: {exc}") from None


def parse_study(text: str, path, fidelity: str | None = None) -> Study:
    """Validate and expand the TOML ``text`` of a study (``path`` names it in errors)."""
    return parse_doc(_toml(text, path), text, path, fidelity)


def parse_doc(doc: dict, text: str, path, fidelity: str | None = None, where: str = "",
              scheme: dict | None = None, defaults: dict | None = None) -> Study:
    """Validate and expand a study's parsed TOML ``doc`` (``text`` is kept with it; errors
    name ``path`` and the suite part ``where``; ``scheme``: its suite's [numerics], already
    in ``doc``'s, kept on each case as the scheme its knobs are read against; ``defaults``:
    the Numerics defaults to resolve against, as ``parse_studies``). Defaults that differ
    from today's act as a [numerics] table beneath the file's, and a late setting
    (``LATE_NUMERICS``) leaves the case id where it equals them, so a study saved before a
    default moved expands to the cases it ran."""
    study_path, path = Path(str(path)), f"{path}{where}"
    unknown = set(doc) - set(SECTIONS)
    if unknown:
        raise StudyError(f"{path}: unknown section [{sorted(unknown)[0]}]; allowed: "
                         + ", ".join(f"[{s}]" for s in SECTIONS))
    head = doc.get("study", {})
    for k in head:
        if k not in STUDY_KEYS:
            raise StudyError(f"{path}: [study] unknown key {k!r}; allowed: {', '.join(sorted(STUDY_KEYS))}")
    head = {k: _check_type(path, "study", k, v, STUDY_KEYS[k]) for k, v in head.items()}
    kind = head.get("scene")
    if kind not in KINDS:
        raise StudyError(f"{path}: [study] scene = {kind!r}: expected one of {', '.join(KINDS)}")
    if "duration" in head and not head["duration"] > 0.0:
        raise StudyError(f"{path}: [study] duration = {head['duration']!r}: must be > 0 s "
                         f"(leave it out to size the run from the scene)")
    if "after_arrival" in head and (kind != "wall" or "duration" in head or not head["after_arrival"] >= 6.0):
        raise StudyError(f"{path}: [study] after_arrival = {head['after_arrival']!r}: sizes a wall study's run "
                         f"without a duration, and must be >= 6 tau (the report's Fig 3 draws 6 tau past the "
                         f"maximum run-up; default {WALL_AFTER_ARRIVAL:g})")
    scene_keys = SCENE_KEYS_BY_KIND[kind]
    base: dict = dict(PAPER_CURTAIN) if kind == "curtain" else {}
    for k, v in doc.get("scene", {}).items():
        if k not in scene_keys:
            raise StudyError(f"{path}: [scene] unknown key {k!r} for a {kind} scene; allowed: "
                             f"{', '.join(sorted(scene_keys))}")
        base[k] = _check_type(path, "scene", k, v, SCENE_KEYS[k])
    today = numerics_defaults()
    saved = {} if defaults is None else {**ADDED_NUMERICS, **defaults}
    defaults = {**today, **{k: v for k, v in saved.items() if k in today}}
    pinned = {k: v for k, v in defaults.items() if v != today[k]}
    base.update(pinned)
    for k, v in doc.get("numerics", {}).items():
        if k not in NUMERIC_KEYS:
            raise StudyError(f"{path}: [numerics] unknown key {k!r}; allowed: {', '.join(sorted(NUMERIC_KEYS))}")
        base[k] = _check_type(path, "numerics", k, v, _numeric_type(k))
    scheme = {**pinned, **{k: _check_type(path, "numerics", k, v, _numeric_type(k)) for k, v in (scheme or {}).items()}}
    base["fidelity"] = head.get("fidelity", "draft")
    if fidelity is not None:
        if fidelity not in FIDELITY_DEPTH_FRACTION:
            raise StudyError(f"--fidelity {fidelity!r}: expected one of {', '.join(FIDELITY_DEPTH_FRACTION)}")
        base["fidelity"] = fidelity
    grid = {}
    grid_keys = (scene_keys - {"gauges"}) | set(NUMERIC_KEYS) | {"fidelity"}
    for k, v in doc.get("grid", {}).items():
        if k not in grid_keys:
            raise StudyError(f"{path}: [grid] unknown key {k!r} for a {kind} scene; allowed: "
                             f"{', '.join(sorted(grid_keys))}")
        if not isinstance(v, list) or not v:
            raise StudyError(f"{path}: [grid] {k} = {v!r}: expected a non-empty list")
        kind_k = SCENE_KEYS.get(k) or (_numeric_type(k) if k in NUMERIC_KEYS else str)
        values = [_check_type(path, "grid", k, x, kind_k) for x in v]
        seen = [_canonical(x) for x in values]
        twins = sorted({str(x) for x in seen if seen.count(x) > 1})
        if twins:
            raise StudyError(f"{path}: [grid] {k} = {v!r}: {', '.join(twins)} appears more than once "
                             f"(values equal to 12 significant digits are the same case)")
        grid[k] = values
    if fidelity is not None:
        grid.pop("fidelity", None)
    for k in ("depth", "epsilon"):
        if k not in base and k not in grid:
            raise StudyError(f"{path}: [scene] {k} is required (in [scene] or [grid])")
    if kind == "curtain" and "immersion" not in base and "immersion" not in grid:
        raise StudyError(f"{path}: [scene] immersion is required for a curtain study (in [scene] or [grid])")
    report = doc.get("report", {})
    for k, v in report.items():
        if k not in REPORT_KEYS:
            raise StudyError(f"{path}: [report] unknown key {k!r}; allowed: {', '.join(sorted(REPORT_KEYS))}")
        if not isinstance(v, REPORT_KEYS[k]) and not (REPORT_KEYS[k] is float and isinstance(v, int)):
            raise StudyError(f"{path}: [report] {k} = {v!r}: expected "
                             f"{'a table of grid values' if REPORT_KEYS[k] is dict else 'a number'}")
    interval = float(report.get("snapshot_interval", DEFAULT_SNAPSHOT_INTERVAL))
    if not interval > 0.0:
        raise StudyError(f"{path}: [report] snapshot_interval = {interval!r}: must be > 0 (in tau = sqrt(d/g))")

    study = Study(name=head.get("name", study_path.stem), description=head.get("description", ""), kind=kind,
                  path=study_path, grid=grid, text=text, fidelity=base["fidelity"])
    keys = list(grid)
    for combo in itertools.product(*(grid[k] for k in keys)):
        point = dict(zip(keys, combo))
        values = dict(base)
        values.update(point)
        try:
            scene = build_scene(kind, values, with_gauges=False)
            if "gauges" not in values:
                values["gauges"] = default_gauges(kind, dict(values, length_m=scene.flume_length,
                                                             crest_m=scene.crest_x))
            scene = build_scene(kind, values)
        except SceneError as exc:
            raise _scene_error(path, exc, base, grid, point) from None
        values["duration"] = head.get("duration") or default_duration(
            kind, scene, values["gauges"], head.get("after_arrival", WALL_AFTER_ARRIVAL))
        numerics = {f.name: getattr(scene.numerics, f.name) for f in fields(solver.Numerics)
                    if not (f.name in LATE_NUMERICS and getattr(scene.numerics, f.name) == defaults[f.name])
                    and not (f.name in ADDED_NUMERICS and getattr(scene.numerics, f.name) == ADDED_NUMERICS[f.name])
                    and not (f.name in CURTAIN_NUMERICS and kind != "curtain")}
        statepoint = {"kind": kind, "l0": scene.spacing, "length": scene.flume_length, "crest_x": scene.crest_x,
                      "numerics": numerics,
                      **{k: v for k, v in values.items() if k not in NUMERIC_KEYS and k != "fidelity"}}
        study.cases.append(Case(study=study.name, kind=kind, values=values, case_id=case_id(statepoint),
                                grid_point=point, scheme=scheme))
    picked = {k: _selector(path, k, report[k], grid, study.cases) for k in ("snapshots", "animate") if k in report}
    study.report = picked
    wanted = set(picked.values())
    study.cases = [replace(c, snapshot_interval=interval) if c.case_id in wanted else c for c in study.cases]
    return study


def step_cost_us(layers: float, measured: list | tuple = (), h_over_l0: float = STEP_COST_H_OVER_L0,
                 table=STEP_COST_US) -> float:
    """us per particle-step at ``layers`` = d/l0 particles per depth and smoothing length
    ``h_over_l0``: the median of ``measured`` (done cases at this spacing and smoothing
    length, as they ran) when there are any, else ``table`` (``STEP_COST_US``) interpolated
    log-log (and extrapolated along its end segments) times the smoothing length's share
    (``SMOOTHING_FIXED_SHARE``)."""
    if len(measured):
        return float(np.median(measured))
    n, us = np.log(np.array(table)).T
    x = np.log(layers)
    k = int(np.clip(np.searchsorted(n, x) - 1, 0, len(n) - 2))
    pairs = SMOOTHING_FIXED_SHARE + (1.0 - SMOOTHING_FIXED_SHARE) * (h_over_l0 / STEP_COST_H_OVER_L0) ** 2
    return pairs * float(np.exp(us[k] + (us[k + 1] - us[k]) * (x - n[k]) / (n[k + 1] - n[k])))


def wave_speed(kind: str, layers: float, measured: dict) -> float:
    """The time-step speed over eps sqrt(g d) of a case of scene ``kind`` at d/l0 =
    ``layers``: the median of ``measured`` ({d/l0: [speeds of its kind's and eps's done
    cases]}) at these layers;
    else, with done cases at two spacings or more, their medians fitted by a power of d/l0
    (the fastest particle speeds up as the spacing resolves the flow: over the curtain
    ladder, 1.27 at d/12 to 1.68 at d/40 under the deep curtain at eps 0.3) and taken at
    ``layers`` where the fit rises with d/l0; else the median at the nearest spacing done;
    else ``WAVE_SPEED_PER_EPSILON``."""
    medians = {n: float(np.median(v)) for n, v in measured.items() if len(v)}
    if not medians:
        return WAVE_SPEED_PER_EPSILON[kind]
    key = round(float(layers), 6)
    if key in medians:
        return medians[key]
    n, k = np.log(np.array(sorted(medians.items()))).T
    if n.size >= 2:
        slope, offset = np.polyfit(n, k, 1)
        if slope > 0.0:
            return float(np.exp(offset + slope * np.log(layers)))
    return float(np.exp(k[np.argmin(np.abs(n - np.log(layers)))]))


def estimate_cost(case: Case, measured: dict | None = None) -> dict:
    """Particles, steps and core-seconds a case will take: the particles counted as the
    scene builds them; the steps from the time-step limit dt = C l0 / V (Eq. 18) with V the
    larger of k eps sqrt(g d) and the floor sqrt(g l0), k measured on the workspace's done
    cases of this kind and eps at this spacing, or fitted over their spacings
    (``wave_speed``); the cost of a
    particle-step from its done cases at this spacing and smoothing length, leaving out those
    that shared their cores (``store.core_share`` below ``CONTENDED``) while there are others
    (else ``step_cost_us``' defaults); and their
    wall time over solver time (else ``OVERHEAD``). ``measured``: ``store.measured_costs``;
    the case itself is left out of it."""
    scene = case.scene()
    d, l0 = scene.depth, scene.spacing
    n = build_particles(scene, flow=False).size
    g, eps = scene.numerics.gravity, case.values["epsilon"]
    measured = measured or {}

    def others(table: dict) -> list:
        return [v for cid, v in table.items() if cid != case.case_id]

    def with_their_cores(table: dict) -> list:
        shares = measured.get("share", {})
        alone = {cid: v for cid, v in table.items() if shares.get(cid, CONTENDED) >= CONTENDED}
        return others(alone) or others(table)

    k = wave_speed(case.kind, d / l0, {key[2]: others(table) for key, table in measured.get("speed", {}).items()
                                       if key[:2] == (case.kind, round(eps, 9))})
    speed = max(k * eps * np.sqrt(g * d), np.sqrt(g * l0))
    steps = int(np.ceil(case.duration / (scene.numerics.courant * l0 / speed)))
    h_over_l0 = scene.numerics.h_over_l0
    us = step_cost_us(d / l0, with_their_cores(measured.get("us", {}).get(spacing_key(case.kind, d, l0, h_over_l0),
                                                                           {})), h_over_l0)
    overhead = others(measured.get("overhead", {}))
    overhead = float(np.median(overhead)) if overhead else OVERHEAD
    return {"particles": n, "steps": steps, "us": us, "core_seconds": n * steps * us * 1e-6 * overhead}
