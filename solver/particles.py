"""Particles for a scene: fluid carrying the exact solitary wave, wall and dummy layers.

Only what the scene asks for is built: the bed and the flume's two end walls always, a
curtain only when the scene has one. Wall particles lie half a spacing outside the
physical boundary (so fluid touches it at l0/2), dummy layers behind them (paper 4.1).

Arrays are ordered fluid, then wall, then dummy particles; ``n_active`` = fluid + wall are
the particles that carry neighbour lists and (unless on the free surface) PPE unknowns.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.spatial import cKDTree

from .kernel import kernel_w
from .scene import Curtain, Scene, VerticalWall
from .waves import exact_solitary_wave

FLUID, WALL, DUMMY = 0, 1, 2
NO_FACE, SEAWARD_FACE, LEE_FACE = 0, 1, 2


@dataclass
class Particles:
    x: np.ndarray
    y: np.ndarray
    u: np.ndarray
    v: np.ndarray
    p: np.ndarray
    m: np.ndarray
    kind: np.ndarray     # FLUID, WALL, DUMMY
    side: np.ndarray     # 0, or -1 / +1 for the seaward / lee particle group of a curtain
    mirror: np.ndarray   # for a dummy: index of the wall particle whose pressure it takes
    face: np.ndarray     # SEAWARD_FACE / LEE_FACE for wall particles on the structure's faces
    normal: np.ndarray   # [n, 2] 0/1 masks of the axes a flume wall particle's wall faces along
    n_fluid: int
    n_wall: int
    curtain_x: float     # x of the curtain's centre plane (inf when there is none)
    curtain_tip: float   # y of the curtain's lower edge (inf when there is none)
    spacing: float = 0.0  # l0
    length: float = 0.0   # the flume's length (m), for the volume probe
    depth: float = 0.0    # the still-water depth d (m)

    @property
    def curtain(self) -> np.ndarray:
        """(x of the centre plane, y of the tip, l0), for ``pressure.wall_axes``."""
        return np.array([self.curtain_x, self.curtain_tip, self.spacing])

    @property
    def n_active(self) -> int:
        return self.n_fluid + self.n_wall

    @property
    def size(self) -> int:
        return self.x.size


def lattice_mass(l0: float, h: float, kernel: int, rho0: float) -> float:
    """Mass of a particle of a square lattice of spacing l0 whose summation density (12)
    is exactly rho0 (the kernel sum of a discrete lattice is not exactly 1/l0^2)."""
    n = int(np.ceil(2 * h / l0)) + 1
    i = np.arange(-n, n + 1) * l0
    xx, yy = np.meshgrid(i, i)
    total = sum(kernel_w(r, h, kernel) for r in np.hypot(xx, yy).ravel())
    return rho0 / total


@lru_cache(maxsize=4)
def _fluid_lattice(epsilon, d, l0, length, crest, tail, m0, g, rho0):
    """The fluid before a structure displaces any: columns on the lattice, each stretched
    so that its top particle sits l0/2 below the exact wave's surface, with the exact
    wave's velocity and pressure (Tanaka 1986, as in the paper) within ``tail`` of the
    crest and still water's elsewhere (``epsilon`` None: still water). Returns read-only
    (x, y, m, u, v, p). Each particle's flow is its own inversion of the conformal map,
    so a structure's scene takes its subset unchanged; the cache serves a study's cases
    of one amplitude (1.0 s a draft curtain case, 2.7 s at paper fidelity)."""
    wave = exact_solitary_wave(epsilon) if epsilon is not None else None
    xc = (np.arange(int(round(length / l0))) + 0.5) * l0
    eta = wave.surface((xc - crest) / d) * d if wave is not None else np.zeros_like(xc)
    xs, ys, ms = [], [], []
    for x, e in zip(xc, eta):
        col = d + e
        n = max(1, int(round(col / l0)))
        dy = col / n
        xs.append(np.full(n, x))
        ys.append((np.arange(n) + 0.5) * dy)
        ms.append(np.full(n, m0 * dy / l0))
    x, y, m = np.concatenate(xs), np.concatenate(ys), np.concatenate(ms)
    u, v = np.zeros(x.size), np.zeros(x.size)
    p = rho0 * g * np.clip(d - y, 0.0, None)
    near = np.flatnonzero(np.abs(x - crest) < tail) if wave is not None else []
    if len(near):
        uu, vv, pp = wave.flow((x[near] - crest) / d, y[near] / d - 1.0)
        scale = np.sqrt(g * d)
        u[near], v[near] = uu * scale, vv * scale
        p[near] = np.clip(pp, 0.0, None) * rho0 * g * d
    for a in (x, y, m, u, v, p):
        a.flags.writeable = False
    return x, y, m, u, v, p


def _wall_block(xs, ys, normal, side=0, face=NO_FACE):
    """A block of boundary particles; ``normal`` = (x, y) masks of the axes along which
    its wall faces the fluid: (0, 1) bed, (1, 0) vertical walls, (1, 1) corners."""
    xx, yy = np.meshgrid(np.asarray(xs, float), np.asarray(ys, float), indexing="ij")
    n = xx.size
    return dict(x=xx.ravel(), y=yy.ravel(), side=np.full(n, side, np.int8), face=np.full(n, face, np.int8),
                normal=np.tile(np.asarray(normal, float), (n, 1)))


def _concat(blocks):
    return {k: np.concatenate([b[k] for b in blocks]) for k in blocks[0]}


def build_particles(scene: Scene, flow: bool = True) -> Particles:
    """Lay out fluid, wall and dummy particles for ``scene`` and give the fluid the exact
    solitary wave's elevation, velocity and pressure (Tanaka 1986, as in the paper).
    ``flow=False`` lays out the particles only (still water's velocity and pressure): what
    a cost estimate needs, without the wave's velocity field (seconds at paper fidelity)."""
    num = scene.numerics
    d, l0 = scene.depth, scene.spacing
    h = num.h_over_l0 * l0
    g, rho0 = num.gravity, num.rho0
    length = scene.flume_length
    nd = num.dummy_layers
    eps = scene.wave.epsilon if scene.wave is not None else 0.0
    m0 = lattice_mass(l0, h, num.kernel_kind, rho0)
    fx, fy, fm, fu, fv, fp = _fluid_lattice(eps if scene.wave is not None else None, d, l0, length, scene.crest_x,
                                            scene.tail if flow else 0.0, m0, g, rho0)

    walls = []
    top_right = d * (1.0 + 3.0 * eps) + 4 * l0
    top_left = d * (1.0 + 2.0 * eps) + 4 * l0
    layers = np.arange(1, nd + 1) * l0
    # Bed and its dummy layers; under the end walls' dummies the bed row is dummy too, so
    # every wall particle touches the fluid side.
    bed_x = np.arange(-0.5 * l0, length + 0.5 * l0 + 1e-9 * l0, l0)
    corner_x = np.concatenate([-0.5 * l0 - layers, length + 0.5 * l0 + layers])
    bed, vertical, corner = (0.0, 1.0), (1.0, 0.0), (1.0, 1.0)
    walls.append(("wall", _wall_block(bed_x, [-0.5 * l0], bed)))
    walls.append(("dummy", _wall_block(bed_x, -0.5 * l0 - layers, bed)))
    walls.append(("dummy", _wall_block(corner_x, -0.5 * l0 - np.arange(0, nd + 1) * l0, corner)))
    # Left end wall.
    ly = np.arange(0.5 * l0, top_left, l0)
    walls.append(("wall", _wall_block([-0.5 * l0], ly, vertical)))
    walls.append(("dummy", _wall_block(-0.5 * l0 - layers, ly, vertical)))
    # Right end wall: the structure itself for a VerticalWall scene.
    ry = np.arange(0.5 * l0, top_right, l0)
    rface = SEAWARD_FACE if isinstance(scene.structure, VerticalWall) else NO_FACE
    walls.append(("wall", _wall_block([length + 0.5 * l0], ry, vertical, face=rface)))
    walls.append(("dummy", _wall_block(length + 0.5 * l0 + layers, ry, vertical)))

    curtain_x = curtain_tip = np.inf
    if isinstance(scene.structure, Curtain):
        curtain_x = scene.curtain_x
        tip = curtain_tip = scene.curtain_tip
        # Which of its axes a curtain particle's wall faces along depends on where the fluid
        # particle looking at it lies (``pressure.wall_axes``), not on the particle.
        cy = np.arange(tip + 0.5 * l0, top_right, l0)
        walls.append(("wall", _wall_block([curtain_x - 0.5 * l0], cy, vertical, side=-1, face=SEAWARD_FACE)))
        walls.append(("dummy", _wall_block(curtain_x - 0.5 * l0 + layers, cy, vertical, side=-1)))
        walls.append(("wall", _wall_block([curtain_x + 0.5 * l0], cy, vertical, side=1, face=LEE_FACE)))
        walls.append(("dummy", _wall_block(curtain_x + 0.5 * l0 - layers, cy, vertical, side=1)))
        keep = ~((np.abs(fx - curtain_x) < l0) & (fy > tip))
        fx, fy, fm, fu, fv, fp = (a[keep] for a in (fx, fy, fm, fu, fv, fp))

    wall = _concat([b for k, b in walls if k == "wall"])
    dummy = _concat([b for k, b in walls if k == "dummy"])
    nf, nw, ndm = fx.size, wall["x"].size, dummy["x"].size

    x = np.concatenate([fx, wall["x"], dummy["x"]])
    y = np.concatenate([fy, wall["y"], dummy["y"]])
    kind = np.concatenate([np.full(nf, FLUID), np.full(nw, WALL), np.full(ndm, DUMMY)]).astype(np.int8)
    side = np.concatenate([np.zeros(nf, np.int8), wall["side"], dummy["side"]])
    face = np.concatenate([np.zeros(nf, np.int8), wall["face"], dummy["face"]])
    m = np.concatenate([fm, np.full(nw + ndm, m0)])
    normal = np.concatenate([np.zeros((nf, 2)), wall["normal"], dummy["normal"]])

    # Each dummy takes the pressure of the nearest wall particle of its own group.
    mirror = np.full(x.size, -1, np.int32)
    for s in np.unique(side[nf:]):
        widx = nf + np.flatnonzero(wall["side"] == s)
        didx = nf + nw + np.flatnonzero(dummy["side"] == s)
        if didx.size:
            _, near = cKDTree(np.column_stack([x[widx], y[widx]])).query(np.column_stack([x[didx], y[didx]]))
            mirror[didx] = widx[near]

    # Still water's velocity and pressure on the walls; the dummies take their wall's.
    u = np.concatenate([fu, np.zeros(nw + ndm)])
    v = np.concatenate([fv, np.zeros(nw + ndm)])
    p = np.concatenate([fp, rho0 * g * np.clip(d - y[nf:], 0.0, None)])
    p[nf + nw:] = p[mirror[nf + nw:]]

    return Particles(x=x, y=y, u=u, v=v, p=p, m=m, kind=kind, side=side, mirror=mirror, face=face, normal=normal,
                     n_fluid=nf, n_wall=nw, curtain_x=float(curtain_x), curtain_tip=float(curtain_tip),
                     spacing=l0, length=float(scene.flume_length), depth=float(scene.depth))
