"""One ISPH time step, Shao & Lo projection: predictor (3)-(5), density (12), PPE (10)/(16),
corrector (6)-(8); and the time-step control (18)-(19)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .heap import keep_heap
from .kernel import kernel_w
from .neighbours import build_neighbours, neighbour_table
from .operators import (ANCHOR_RAMP, corrector, filter_surface_velocity, predictor, pressure_gradient, shift_particles,
                        summation_density, surface_degree, wall_pressure, wall_wetness)
from .particles import DUMMY, FLUID, Particles
from .pressure import (assemble_ppe, coarse_aggregates, coarse_work, dirichlet_nodes, ppe_source, ppe_work, solve_pcg,
                       surface_penalty)
from .scene import Numerics
from .volume_hold import VolumeHold

RESORT_EVERY = 20  # steps between cell-order sorts of the fluid particles
DIRICHLET_DEGREE = 0.99  # a surface degree from which a particle is a Dirichlet node (its pull would be 99 D)


class BlowUp(RuntimeError):
    """The run became unphysical; the message says why."""


@dataclass
class StepInfo:
    ppe_iterations: int
    ppe_residual: float


class SurfaceLayer:
    """Pressure of a free-surface particle from its density: the hydrostatic pressure
    rho0 g delta at the depth delta below a flat free surface where a half lattice has the
    particle's summation density. With h = 2 l0 the density threshold (paper 4.2) flags
    the top two layers; P = 0 there would misplace the free surface ~1.5 l0 too deep and
    offset every pressure below it (the SPH Laplacian is inconsistent on truncated
    kernels, so those layers must stay Dirichlet nodes)."""

    def __init__(self, l0, h, mass, numerics):
        depth = np.linspace(-2.0 * h, 2.0 * h, 161)
        rows = (np.arange(int(np.ceil(4.0 * h / l0)) + 2) + 0.5) * l0
        cols = np.arange(-int(np.ceil(2.0 * h / l0)) - 1, int(np.ceil(2.0 * h / l0)) + 2) * l0
        dens = np.zeros_like(depth)
        for ox in np.linspace(0.0, l0, 4, endpoint=False):
            xx, yy = np.meshgrid(cols + ox, rows, indexing="ij")
            r = np.hypot(xx[None], yy[None] - depth[:, None, None])
            dens += mass * np.vectorize(kernel_w)(r, h, numerics.kernel_kind).sum(axis=(1, 2)) / 4.0
        self._rho = dens
        self._depth = depth
        self._rho0_g = numerics.rho0 * numerics.gravity

    def depth(self, rho):
        """Depth below a flat free surface at which a half lattice has density ``rho``."""
        return np.interp(rho, self._rho, self._depth)

    def pressure(self, rho):
        """rho0 g times that depth, 0 above the flat surface."""
        return self._rho0_g * np.clip(self.depth(rho), 0.0, None)


class ISPHState:
    """Particle state plus the work arrays of a step. Fluid particles move; wall and dummy
    particles stay where ``build_particles`` put them."""

    def __init__(self, particles: Particles, numerics: Numerics, l0: float):
        keep_heap()  # the step's work arrays reuse the heap instead of faulting it in again
        self.p_ = particles
        self.num = numerics
        self.l0 = l0
        self.h = numerics.h_over_l0 * l0
        # a curtain's body: its wall particles lie l0/2 either side of its plane
        self.solid = l0 if numerics.curtain_dummies == "behind" else np.inf
        self.kernel = numerics.kernel_kind
        n = particles.size
        self.x, self.y = particles.x.copy(), particles.y.copy()
        self.u, self.v = particles.u.copy(), particles.v.copy()
        self.p = particles.p.copy()
        self.m = particles.m.copy()
        self.steps = 0
        self.fresh_table = True
        self.kind = particles.kind
        self.side = particles.side
        self.mirror = particles.mirror
        self.normal = particles.normal
        self.curtain = particles.curtain
        self.nf = particles.n_fluid
        self.na = particles.n_active
        self.rho = np.full(n, numerics.rho0)
        self.rho_now = np.full(self.na, numerics.rho0)  # summation density at r(t): the PPE's density error
        self.xs, self.ys = self.x.copy(), self.y.copy()
        self.us, self.vs = self.u.copy(), self.v.copy()
        self.div = np.zeros(self.na)  # the mixed source's divergence, at the PPE's unknowns (``assemble_ppe``)
        self.table, self.weight = neighbour_table(self.na, numerics.h_over_l0)
        self.count = np.zeros(self.na, np.int64)
        self.surface = np.zeros(self.na, bool)
        self.degree = np.zeros(self.nf)
        self.dummies = np.flatnonzero(self.kind == DUMMY)
        self.gx = np.zeros(self.nf)
        self.gy = np.full(self.nf, -numerics.gravity)  # grad P / rho0 of the step before: hydrostatic
        self.walls = np.arange(self.nf, self.na)
        self.wall_out = np.zeros(particles.n_wall)
        self.mirrored = self.kind == DUMMY if numerics.walls == "ppe" else self.kind != FLUID
        self.surface_layer = SurfaceLayer(l0, self.h, float(self.m[self.nf]), numerics)
        self.unknown = np.full(n, -1, np.int64)  # each active particle's PPE row (``pressure.dirichlet_nodes``)
        self.wet = np.ones(n)
        self.ppe_work = None
        self.coarse_work = None  # C = A P's rows (``pressure.coarse_work``)
        self.time = 0.0  # s since the start
        self.volume_hold = VolumeHold(particles, numerics, self.h)

    def time_step(self) -> float:
        """dt = C min(l0 / Vmax, l0^2 / nu0), Eqs (18)-(19), Vmax floored at sqrt(g l0)."""
        num = self.num
        vmax = float(np.sqrt(np.max(self.u[: self.nf] ** 2 + self.v[: self.nf] ** 2)))
        vmax = max(vmax, np.sqrt(num.gravity * self.l0))
        dt = self.l0 / vmax
        if num.viscosity > 0.0:
            dt = min(dt, self.l0**2 / num.viscosity)
        return num.courant * dt

    def sort_fluid(self):
        """Reorder the fluid particles cell by cell, so neighbours sit close in memory."""
        nf = self.nf
        cell = 2.0 * self.h
        key = np.floor((self.x[:nf] - self.x[:nf].min()) / cell) * 1e6 + np.floor(self.y[:nf] / cell)
        order = np.argsort(key, kind="stable")
        for arr in (self.x, self.y, self.u, self.v, self.p, self.m, self.rho, self.gx, self.gy):
            arr[:nf] = arr[:nf][order]

    def _surface_pressure(self, rho):
        """The pressure of a free-surface particle of density ``rho`` (``Numerics.surface_pressure``)."""
        if self.num.surface_pressure == "hydrostatic":
            return self.surface_layer.pressure(rho)
        return np.zeros_like(rho)

    def _neighbours(self, x, y):
        parts = self.p_
        self.count, ok = build_neighbours(x, y, self.side, self.na, parts.curtain_x, parts.curtain_tip,
                                          self.num.tip_band * self.l0, self.num.tip_crossing * self.l0, 2.0 * self.h,
                                          self.table, self.weight, self.solid)
        if not ok:
            raise BlowUp(f"more than {self.table.shape[1]} neighbours around a particle: particles have clumped")
        self.fresh_table = False

    def advance(self, dt: float) -> StepInfo:
        num, h, kern, nf, na = self.num, self.h, self.kernel, self.nf, self.na
        if self.steps % RESORT_EVERY == 0:
            self.sort_fluid()
            self.fresh_table = True
        self.volume_hold.update(self.x, self.y, self.m, nf, self.time, self.steps)
        self.steps += 1
        paper_walls = num.walls == "ppe"
        # the per-step relaxations' strength at this step (``Numerics.rate_courant``)
        rate = min(1.0, num.courant / num.rate_courant) if num.rate_courant > 0.0 else 1.0
        neumann = 0.0 if paper_walls else num.wall_jump * rate * num.rho0 / dt  # Neumann: dP/dn = rho0 u*.n/dt
        tangent = 0.0 if paper_walls else num.rho0  # ... and the last step's grad P on a wall's tangent
        if self.fresh_table and num.viscosity > 0.0:
            self._neighbours(self.x, self.y)  # first step or re-sorted: a table at r(t) for the viscous term
        # The predictor's viscous term uses the table of r* of the step before (within a
        # fifth of l0 of r(t)); every later pass uses a table at r*, within exactly 2h.
        predictor(self.x, self.y, self.u, self.v, self.m, nf, self.table, self.count, self.weight, h, kern,
                  num.viscosity, num.rho0, num.gravity, dt, self.us, self.vs, self.xs, self.ys)
        self._neighbours(self.xs, self.ys)
        if not paper_walls:
            wall_wetness(self.ys, nf, na, self.table, self.count, self.l0, self.mirror, self.wet)
        mixed = num.source == "mixed"  # its density error is at r(t) (``Numerics.source``)
        summation_density(self.xs, self.ys, self.m, na, self.table, self.count, self.weight, h, kern, self.wet, self.rho,
                          mixed, self.x, self.y, self.rho_now)
        surface_degree(self.xs, self.ys, self.rho, nf, self.table, self.count, self.mirrored,
                       (1.0 - num.surface_threshold) * num.rho0,
                       (1.0 - max(num.surface_anchor, num.surface_threshold)) * num.rho0, num.surface_ramp * num.rho0,
                       ANCHOR_RAMP * num.rho0, self.l0, self.degree)
        # wall particles are boundary, not unknowns, but for the paper's walls' light ones
        wall_light = (1.0 - num.surface_threshold) * num.rho0 if paper_walls else np.inf
        p, unknown = self.p, self.unknown
        interior, entries, top, pulled = dirichlet_nodes(self.degree, self.rho, nf, self.count, DIRICHLET_DEGREE,
                                                         wall_light, self.surface, unknown, p)
        p[top] = self._surface_pressure(self.rho[top])
        self.ppe_work = ppe_work(entries, self.ppe_work)
        start, stop, indices, data, bc = assemble_ppe(
            self.xs, self.ys, self.us, self.vs, self.gx, self.gy, self.m, self.rho, self.mirrored, self.normal,
            self.side, self.curtain, self.wet, na, self.table, self.count, self.weight, h, kern, unknown, interior.size,
            p, neumann, tangent, self.ppe_work, num.rho0, self.div if mixed else self.div[:0])
        if pulled.size:
            surface_penalty(start, data, bc, unknown[pulled], self.degree[pulled],
                            self._surface_pressure(self.rho[pulled]))
        relaxation = num.density_relaxation * (rate if mixed else 1.0)  # Eq. (10) itself is not a relaxation
        rhs, solution, xi, yi = ppe_source(interior, self.m, self.rho_now if mixed else self.rho,
                                           self.volume_hold.target, relaxation, num.rho0 * dt * dt, bc,
                                           self.div if mixed else self.div[:0], dt, p, self.xs, self.ys)
        agg, n_coarse = coarse_aggregates(xi, yi, self.p_.curtain_x, 2.0 * h)
        self.coarse_work = coarse_work(rhs.size, self.coarse_work)
        its, res = solve_pcg(start, stop, indices, data, rhs, solution, num.ppe_tolerance, num.ppe_max_iterations, agg,
                             n_coarse, self.coarse_work)
        if its > num.ppe_max_iterations or not np.isfinite(res):
            raise BlowUp(f"pressure Poisson equation did not converge in {num.ppe_max_iterations} "
                         f"iterations (relative residual {res:.2e})")
        p[interior] = np.maximum(solution, 0.0)  # no tension in free-surface water
        if paper_walls:
            w = self.mirror[self.dummies]
            p[self.dummies] = p[w]
        pressure_gradient(self.xs, self.ys, p, self.m, self.rho, nf, self.table, self.count, self.weight, h, kern,
                          num.gradient == "corrected", num.rho0, self.mirrored, self.normal, self.side, self.curtain,
                          self.us, self.vs, neumann, tangent, self.wet, self.gx, self.gy)
        corrector(self.xs, self.ys, self.x, self.y, self.u, self.v, self.us, self.vs, self.gx, self.gy,
                  nf, dt, num.position_update == "centred")
        if num.surface_filter > 0.0:
            strength = min(1.0, dt / (num.surface_filter * np.sqrt(self.l0 / num.gravity)))
            filter_surface_velocity(self.xs, self.ys, self.u, self.v, self.m, nf, self.table, self.count,
                                    self.weight, h, kern, self.surface, strength, num.rho0)
        if num.shifting > 0.0:
            shift_particles(self.x, self.y, self.m, nf, self.table, self.count, self.weight, h, kern, self.surface,
                            rate * num.shifting, num.rho0)
        if not paper_walls:
            walls = self.walls
            wall_pressure(self.xs, self.ys, p, self.gx, self.gy, nf, walls, self.side, self.curtain, self.table,
                          self.count, self.weight, h, kern, num.rho0, self.wall_out)
            p[walls] = self.wall_out
        self.time += dt
        return StepInfo(its, res)
