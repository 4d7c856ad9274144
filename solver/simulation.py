"""The time loop: advances an ISPH state, records probes, checks health, stops on blow-up.

``simulate(scene, duration)`` is the solver's one entry point. It writes no files; the
returned ``Result`` holds every record and the settings it ran with.
"""
from __future__ import annotations

import time as _time
from dataclasses import asdict, dataclass, field

import numba
import numpy as np

from .particles import LEE_FACE, SEAWARD_FACE, build_particles
from .probes import face_force, fluid_volume, lattice_sum, surface_height, waterline_particle
from .scene import Curtain, Scene, SceneError, VerticalWall
from .step import BlowUp, ISPHState

__version__ = "0.1.0"
MAX_SPEED = 10.0        # in sqrt(g d): faster particles mean a blow-up
MIN_DT = 1e-6           # in tau = sqrt(d/g): a smaller step means the run has collapsed


class SimulationError(RuntimeError):
    """A run stopped because it became unphysical. ``reason`` says why, ``time`` when."""

    def __init__(self, reason: str, time: float, steps: int):
        super().__init__(f"simulation stopped at t = {time:.4f} s (step {steps}): {reason}")
        self.reason, self.time, self.steps = reason, time, steps


@dataclass
class Result:
    """Records of one run. Units: s, m (elevations above still water), N/m, J/m."""

    time: np.ndarray
    gauge_x: np.ndarray
    eta: np.ndarray            # [gauge, time], m above still water
    force: np.ndarray          # [time], N/m, horizontal, positive in the wave's direction
    runup: np.ndarray          # [time], m above still water on the structure's seaward face
    energy: np.ndarray         # [time], J/m, kinetic + potential of the fluid (bed datum)
    ppe_iterations: np.ndarray  # [time]
    volume: np.ndarray         # [start, end], m2: the water's volume per unit width (surface-height integral)
    still_energy: float        # J/m, the potential energy of the same water at rest, level (bed datum)
    n_particles: int
    n_fluid: int
    n_steps: int
    wall_seconds: float
    settings: dict
    snapshots: list = field(default_factory=list)

    @property
    def us_per_particle_step(self) -> float:
        return 1e6 * self.wall_seconds / max(1, self.n_steps * self.n_particles)


def _settings(scene: Scene) -> dict:
    s = {
        "depth": scene.depth, "epsilon": scene.wave.epsilon if scene.wave is not None else 0.0, "crest_x": scene.crest_x,
        "length": scene.flume_length, "l0": scene.spacing, "fidelity": scene.fidelity if scene.l0 is None else "custom",
        "structure": type(scene.structure).__name__ if scene.structure is not None else "none",
        "gauges": list(scene.gauges), "solver_version": __version__,
        "numerics": asdict(scene.numerics),
    }
    if isinstance(scene.structure, Curtain):
        s["curtain_x"] = scene.curtain_x
        s["immersion"] = scene.structure.immersion
        s["immersion_effective"] = 1.0 - scene.curtain_tip / scene.depth
    return s


@numba.njit(cache=True)
def _health(x, y, u, v, p, n_fluid):
    """The blow-up checks' numbers in one pass: whether every velocity and pressure is
    finite, the fluid's largest u^2 + v^2, and its extent (x min, x max, y min)."""
    finite = True
    speed2, x_min, x_max, y_min = 0.0, np.inf, -np.inf, np.inf
    for i in range(n_fluid):
        s = u[i] * u[i] + v[i] * v[i]
        finite &= np.isfinite(s)
        speed2 = max(speed2, s)
        x_min, x_max, y_min = min(x_min, x[i]), max(x_max, x[i]), min(y_min, y[i])
    for i in range(p.size):
        finite &= np.isfinite(p[i])
    return finite, speed2, x_min, x_max, y_min


def simulate(scene: Scene, duration: float, progress=None, snapshot_times=()) -> Result:
    """Run ``scene`` for ``duration`` seconds.

    ``progress(t, duration)`` is called after every step (it may raise to stop the run:
    the exception propagates unchanged, nothing is returned). Particle
    snapshots (x, y, u, v, p and mass m of the fluid) are taken at the first step at or after each of
    ``snapshot_times``. Raises ``SimulationError`` on NaN, particles leaving the flume,
    PPE divergence, clumping or a collapsing time step.
    """
    if not duration > 0.0:
        raise SceneError("duration", duration, "must be > 0 s")
    num = scene.numerics
    d, l0, g = scene.depth, scene.spacing, num.gravity
    tau = np.sqrt(d / g)
    particles = build_particles(scene)
    state = ISPHState(particles, num, l0)
    nf = particles.n_fluid
    h = state.h
    bulk = lattice_sum(l0, h, state.kernel, float(particles.m[particles.n_fluid]), num.rho0)
    gauges = np.asarray(scene.gauges, float)
    has_face = isinstance(scene.structure, (VerticalWall, Curtain))
    x_lo, x_hi = -l0 * (num.dummy_layers + 2), scene.flume_length + l0 * (num.dummy_layers + 2)
    pending_snaps = sorted(float(t) for t in snapshot_times)
    records = {k: [] for k in ("time", "eta", "force", "runup", "energy", "ppe")}

    def runup():
        k = waterline_particle(state.x, state.y, nf, scene.structure_x, l0, 2.0 * h)
        if k < 0:
            return np.nan
        return state.y[k] + min(0.5 * l0, max(0.0, float(state.surface_layer.depth(state.rho[k])))) - d

    def record(t, its):
        x, y = state.x, state.y
        records["time"].append(t)
        records["eta"].append([surface_height(x, y, state.m, nf, xg, h, state.kernel, num.rho0, bulk, 0.25 * l0) - d
                               for xg in gauges])
        records["force"].append(face_force(state.p, particles.face, nf, state.na, l0, SEAWARD_FACE, LEE_FACE)
                                if has_face else np.nan)
        records["runup"].append(runup() if has_face else np.nan)
        u2 = state.u[:nf] ** 2 + state.v[:nf] ** 2
        records["energy"].append(float(np.sum(state.m[:nf] * (0.5 * u2 + g * y[:nf]))))
        records["ppe"].append(its)
        while pending_snaps and t >= pending_snaps[0] - 1e-12:
            pending_snaps.pop(0)
            snaps.append(dict(time=t, x=x[:nf].copy(), y=y[:nf].copy(), u=state.u[:nf].copy(),
                              v=state.v[:nf].copy(), p=state.p[:nf].copy(), m=state.m[:nf].copy()))

    def volume():
        return fluid_volume(state.x, state.y, state.m, nf, scene.flume_length, h, state.kernel, num.rho0, bulk, l0)

    snaps: list = []
    t, steps = 0.0, 0
    record(0.0, 0)
    volumes = [volume()]
    start = _time.perf_counter()
    try:
        while t < duration * (1.0 - 1e-9):
            dt = state.time_step()
            if dt < MIN_DT * tau:
                raise BlowUp(f"time step collapsed to {dt:.3e} s")
            remaining = duration - t
            if remaining < 2.0 * dt:  # end on time without a sliver of a step
                dt = remaining / np.ceil(remaining / dt)
            info = state.advance(dt)
            t, steps = state.time, state.steps
            finite, speed2, x_min, x_max, y_min = _health(state.x, state.y, state.u, state.v, state.p, nf)
            if not finite:
                raise BlowUp("NaN or infinite velocity or pressure")
            speed = np.sqrt(speed2)
            if speed > MAX_SPEED * np.sqrt(g * d):
                raise BlowUp(f"particle speed {speed:.3g} m/s exceeds {MAX_SPEED:g} sqrt(g d)")
            if x_min < x_lo or x_max > x_hi or y_min < -l0:
                raise BlowUp("fluid particles left the flume through a wall")
            record(t, info.ppe_iterations)
            if progress is not None:
                progress(t, duration)
    except BlowUp as exc:
        raise SimulationError(str(exc), t, steps) from exc
    wall = _time.perf_counter() - start
    volumes.append(volume())
    mass = float(np.sum(particles.m[:nf]))

    eta = np.asarray(records["eta"], float).reshape(len(records["time"]), gauges.size).T
    return Result(
        time=np.asarray(records["time"]), gauge_x=gauges, eta=eta,
        force=np.asarray(records["force"]), runup=np.asarray(records["runup"]),
        energy=np.asarray(records["energy"]), ppe_iterations=np.asarray(records["ppe"]),
        volume=np.asarray(volumes), still_energy=g * mass**2 / (2.0 * num.rho0 * scene.flume_length),
        n_particles=particles.size, n_fluid=nf, n_steps=steps, wall_seconds=wall,
        settings=_settings(scene), snapshots=snaps,
    )
