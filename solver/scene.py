"""Declarative, validated description of a numerical flume (paper sections 6 and 7).

A ``Scene`` says what is modelled: still-water depth, the incident ``SolitaryWave``, an
optional structure (``VerticalWall`` at the right end, or a ``Curtain``), wave gauges and the
particle spacing (directly as ``l0`` or through a fidelity preset). Every bad value fails
here, naming the field, the value and the valid range, before any particle exists.

Lengths are metres, measured from the flume's left end (x) and from the bed (y).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from .kernel import KERNELS
from .waves import MAX_EPSILON, tail_distance

# draft is d/12, not d/10: the coarsest spacing that puts a curtain's tip on the particle
# lattice at every immersion of the paper (0.25, 0.5, 0.75 need d (1 - d_immer/d) a whole
# number of l0); d/10 modelled 0.25 as 0.2 and 0.75 as 0.8, and Kt at 0.75 (eps 0.3) came
# out 0.370 for another curtain where d/12 gives 0.448 for the one asked (docs/fidelity.md)
FIDELITY_DEPTH_FRACTION = {"draft": 1.0 / 12.0, "paper": 1.0 / 20.0, "fine": 1.0 / 40.0}
MIN_PARTICLES_PER_DEPTH = 8
MIN_GAP_PARTICLES = 2  # particles across the gap under a curtain's tip, at the least
MAX_TOE = 0.01  # the largest elevation (in d) of a wave's toe at the structure at t = 0 (SolitaryWave.toe)
FLUME_RUN_OUT = 25.0  # depths of flat flume beyond the wave's tail when no structure is given
CURTAIN_LEE_ROOM = 10.0  # depths beyond the tail on the lee side of a curtain, length=None


class SceneError(ValueError):
    """A scene value is out of range. ``field`` names it as the solver does (``wave.epsilon``,
    ``numerics.courant``, ``gauges[2]``), ``value`` is the bad value and ``valid`` says
    what is allowed, so a caller can name the value in its own terms."""

    def __init__(self, field_name: str, value, valid: str):
        super().__init__(f"{field_name} = {value!r} is invalid: {valid}")
        self.field, self.value, self.valid = field_name, value, valid


def _fail(field_name: str, value, valid: str):
    raise SceneError(field_name, value, valid)


@dataclass(frozen=True)
class SolitaryWave:
    """Incident solitary wave of amplitude epsilon = a/d, travelling in +x.

    ``crest_x=None`` places the crest so that the elevation at the structure (or at the
    flume's far end) is ``toe`` d at t = 0, and a flume of ``length=None`` holds the wave's
    tails down to it. The paper's rule is 1e-5 (the default). Each spacing the crest
    starts further off costs particles and steps: a wall at d = 1 m, paper fidelity,
    with 1e-3 instead (the crest 8.8 d from the wall at eps = 0.3, 14.5 d with 1e-5) ran
    up within 1.1%, 2.5% and 0.7% of Su & Mirie at eps = 0.1, 0.3, 0.6 (2.9%, 2.7% and
    4.2% short with 1e-5), its force maxima within 0.7% of 1e-5's, with 34-42% fewer
    particles and 15-25% fewer steps (at eps 0.7, where d/20 does not resolve the jet, 15
    points further off; docs/accuracy.md).
    """

    epsilon: float
    crest_x: float | None = None
    toe: float = 1.0e-5

    def __post_init__(self):
        if not isinstance(self.epsilon, (int, float)) or not 0.0 < self.epsilon <= MAX_EPSILON:
            _fail("wave.epsilon", self.epsilon,
                  f"must lie in (0, {MAX_EPSILON}]; no stable solitary wave exists beyond (Tanaka 1986)")
        top = min(MAX_TOE, 0.1 * self.epsilon)
        if not isinstance(self.toe, (int, float)) or not 0.0 < self.toe <= top:
            _fail("wave.toe", self.toe, f"must lie in (0, {top:g}] (in d: at most {MAX_TOE:g} and a tenth of "
                  f"epsilon; the paper's rule is 1e-5)")


@dataclass(frozen=True)
class VerticalWall:
    """Impermeable vertical wall closing the right end of the flume (paper section 6)."""


@dataclass(frozen=True)
class Curtain:
    """Thin, rigid, impermeable curtain wall at ``x`` (m); its tip lies ``immersion * d``
    below still water (immersion = d_immer/d, paper section 7); water passes underneath."""

    x: float
    immersion: float

    def __post_init__(self):
        if not isinstance(self.immersion, (int, float)) or not 0.0 <= self.immersion < 1.0:
            _fail("structure.immersion", self.immersion, "must satisfy 0 <= immersion < 1 (d_immer/d)")


@dataclass(frozen=True)
class Numerics:
    """Settings of the ISPH scheme. ``Numerics.paper()`` is the paper's scheme as printed;
    the defaults keep its method (projection, kernel, Laplacian (16), CG on an SPD PPE,
    wall and dummy particles) but depart where still water and a travelling wave showed
    it failing, each departure a setting:

    courant       factor C of the time-step limits dt <= C l0/Vmax (Eq. 18) and
                  dt <= C l0^2/nu (Eq. 19); Vmax is floored at sqrt(g l0), which bounds dt
                  in still water (a gravity-wave limit the paper leaves implicit)
    h_over_l0     smoothing length h / l0 (paper: 2)
    kernel        "cubic" (the paper's spline, Eq. 13) or "wendland" (Wendland C2), both
                  of support 2h (``solver.kernel``). Still water, d = 0.2 m, 2 m tank, paper
                  fidelity, 10 tau: at h = 1.5 l0 the spline's water loses 0.065% of its
                  volume and 0.078% of its potential energy as its lattice settles (the
                  pairing a short spline allows), Wendland's +0.015% and +0.004%; at 1.7
                  l0 Wendland's -0.001% and +0.003% (the spline at 2 l0: +0.008%, -0.002%).
                  Wendland at 1.7 l0 (0.72 of the pairs), wall d = 1 m, paper fidelity:
                  run-up within 3% of Su & Mirie for eps 0.05-0.6 (the spline at 2 l0: to
                  0.3), energy rise <= 2.1% of the wave's at every eps (spline: 13-20% at
                  eps 0.05-0.1), but force maxima 4-9% higher at eps 0.4-0.6; both come
                  to ~1.52-1.53 rho g d^2 at eps 0.5 by d/40, the spline within 1.1% of it
                  at d/20, Wendland 5.6% above (docs/fidelity.md "The kernel"); default: the spline
    viscosity     laminar kinematic viscosity nu0 (m2 s-1), Eq. (2). Default 0: the paper's
                  1e-6 (water) moved Kt by 0.001, Kr by 0.003 and F_max by 0.000 rho g d^2
                  (curtain eps 0.3, d_immer/d 0.75, d/12) at these Reynolds numbers and its
                  pair pass costs 4-9% of a step; ``Numerics.paper()`` keeps 1e-6
    surface_threshold  a particle whose summation density is below (1 - threshold) rho0
                  is a free-surface (Dirichlet) particle. The paper's test (4.2) is
                  |rho - rho0| > 0.01 rho0; the code is one-sided in every mode,
                  ``Numerics.paper()`` included (threshold 0.01 there): a compressed particle
                  is always an interior unknown, never a surface one. Default 0.005: with
                  h = 2 l0 the third layer is 0.8% light and its truncated Laplacian
                  otherwise pulls the pressure below it down by ~10%
    surface_anchor  a particle lighter than (1 - surface_threshold) rho0 but not lighter than
                  (1 - surface_anchor) rho0 is a free-surface particle only beside one
                  that is, as the third layer lies beside the second
                  (``operators.free_surface``; taken as surface_threshold when smaller:
                  the density test alone). Default 0.05 (the top two layers of a flat
                  surface are 33% and 9% light): a particle deep in the water that the flow
                  has drawn 0.5-1% light (in a wall's corner as a steep wave runs up it;
                  beside a curtain's face as the water is drawn under its tip) was flagged,
                  its pressure set to a surface value, and the force jumped for a step, by
                  up to 1.2 rho g d^2 on the wall (eps = 0.3, d = 1 m, paper fidelity). With
                  the anchor the curtain's step-to-step noise fell from 0.127 to 0.027
                  rho g d^2 (eps = 0.3, d_immer/d = 0.75, draft)
    surface_ramp  density interval (fraction of rho0) above (1 - surface_threshold) over
                  which a particle beside a surface particle goes from a PPE unknown to a
                  Dirichlet one, pulled towards its surface pressure in between
                  (``operators.surface_degree``, ``pressure.surface_penalty``); its
                  neighbour's lightness and distance count continuously too. 0 = the
                  paper's switch. Switching, a particle near a face that the flow drew
                  0.5% light became a Dirichlet node at its density's surface value
                  (beside a curtain, 4-5 l0 below the run-up's top and 0.1-0.2 rho g d
                  below its solved pressure) and the face's whole column of pressures
                  jumped with it. eps 0.6, d_immer/d 0.75, d/12, t = 1.4-2.6 s: noise of the
                  net force 0.021 -> 0.011 rho g d^2 (3.2% -> 1.7% of its running-mean
                  peak), raw/running-mean peak 1.17 -> 1.11, with 0.002 (a ramp below the
                  threshold instead left the third layer beside a wall, 0.6% light, half
                  an unknown, and still water beside a curtain lost 2% of each face's
                  thrust)
    surface_pressure  "zero" (paper) or "hydrostatic": rho0 g times the particle's depth
                  below a flat surface of the same density; P = 0 on the two flagged
                  layers would put the surface ~1.5 l0 too deep
    source        PPE source: "density" is the paper's density invariance (Eq. 10);
                  "mixed" adds the velocity divergence to a fraction
                  ``density_relaxation`` of the density term (Asai et al. 2012; default 0.1,
                  per step at C 0.1: at 0.3 the term drove the curtain force's oscillation
                  and impact spikes, the paper curtain cases' step-to-step noise 1.0-3.2% of
                  the peak against 0.6-2.1% and raw/tau-20 maxima up to 1.49 against 1.12,
                  the wall's eps 0.5 run-up -10.2% of Su & Mirie against -2.0%; it costs
                  crest at coarse spacings: Kt of a flume with no curtain 0.931 at d/8
                  against 0.956, though 0.997 against 0.979 at d/12), whose
                  density is the summation density at r(t), Asai's rho^n. Taken at r*
                  (as Eq. 10 does), the predictor's fall g dt^2 onto the bed read as
                  compression: still water settled ~0.6 g dt^2 above its lattice and the fluid's
                  energy gained 8.6% (wall, eps = 0.3) and 11-12% (curtain) of the wave's
                  energy over a run at draft; 0.6-1.2% with rho^n
    walls         "ppe" (paper 4.1: wall particles are PPE unknowns, dummies take their
                  pressure) or "mirror": walls and dummies carry the fluid particle's own
                  pressure continued by the projection's Neumann condition
                  dP/dn = rho0 u*.n/dt, and along the wall by the particle's pressure
                  gradient of the step before; still water then keeps its hydrostatic
                  balance, and a run-up sheet is not held to it (with grad P = rho0 g on
                  the tangent, eps = 0.6 ran up 16% short of Su & Mirie at draft; 6% now)
    gradient      "symmetric" (paper Eq. 14) or "corrected" (renormalised difference
                  form, exact for linear pressure at the free surface)
    position_update  "centred" (paper Eq. 8) or "projected": r* + dt (u(t+1) - u*), the
                  displacement the PPE's density target assumes
    ppe_tolerance relative residual |r|/|b| at which the preconditioned CG stops. Default
                  1e-4: over both paper tables every metric within 0.003 (Kt, run-up/d) and
                  0.44% (forces) of 1e-5's with 35-50% fewer iterations (the paper's 0.1 Pa
                  between iterates is ~5e-5 of rho g d at d = 0.2 m)
    ppe_max_iterations  the solve fails (a blow-up) past this many iterations
    shifting      particle-shifting coefficient A of D = A h^2 (Lind et al. 2012), 0 = off
    tip_band      height (in l0) above a curtain's tip through which fluid on its two faces
                  fades from seeing each other fully (at the tip) to not at all
                  (``neighbours.pair_weight``); 0 = a sharp cut at the tip, through which a
                  pair near the tip flickers in and out of view from step to step. In still
                  water at d_immer/d = 0.75 (draft) the cut made each face's thrust jump by
                  ~40% of rho g h_w^2/2 from one step to the next and the net force scatter
                  by 0.19 rho g d^2; with 2 the scatter is 0.1% and 0.001 rho g d^2
    tip_crossing  width (in l0) across a curtain's plane over which water passing under the
                  tip hands over from seeing the seaward particle group (wall and dummies)
                  to seeing the lee group (``neighbours.pair_weight``); 0 = a switch at the
                  plane. Water beside the faces keeps about l0 from the plane (the faces'
                  wall particles lie l0/2 from it), so only the water under the tip
                  feels it. With the switch, each particle of the row under the tip
                  swapped one group of ceiling particles for the other as it crossed, the
                  seaward face's lowest pressures fell by up to half for a step and
                  recovered over five, and the force carried a sawtooth at the rate the
                  row passed (l0 / U). eps 0.6, d_immer/d 0.75, l0 = d/12, t = 1.4-2.6 s:
                  step-to-step noise of the net force 0.041 -> 0.021 rho g d^2 (5.8% ->
                  3.2% of its tau/4 running-mean peak), raw peak over running-mean peak
                  1.30 -> 1.17, with 1 (``benchmarks/face_loads.py``)
    curtain_dummies  "all": water on a curtain's face sees every dummy of its face's group,
                  as a wall's; "behind": a dummy outside the curtain's body (which is two
                  wall particles thick) counts only where the body lies between it and the
                  water particle looking at it (``neighbours.pair_weight``), the complement
                  of the other face's water through ``tip_band``. The dummies reach into the
                  other face's water, which the water under the tip also sees: with "all"
                  still water's summation density under a d_immer/d = 0.75 curtain's tip
                  is up to 2.8% above rho0 on its initial lattice (mean 0.9% within 2 l0 of
                  the tip; beside the faces up to 0.4%), with "behind" rho0 to 1e-4.
                  Default "all": eps 0.3, d_immer/d 0.75, F_max at d/12, d/20, d/40 0.340,
                  0.274, 0.277 rho g d^2 with it, 0.237, 0.240, 0.260 with "behind" (Kt
                  0.473, 0.538, 0.590 against 0.491, 0.549, 0.595): at d/20 the double count
                  offsets part of what the spacing takes off the force (docs/curtain_cases.md
                  "The water under the tip counted twice")
    dummy_layers  layers of dummy particles behind each wall (paper: "several")
    surface_filter  time (in sqrt(l0/g)) over which a free-surface particle's velocity
                  relaxes to the linear fit of its neighbours' (0 = off, the paper).
                  Without it still water's surface layer jitters up to 3-7% of sqrt(g d)
                  by 20-30 tau from the wall corners; 2 keeps it under 2% at draft and
                  0.6% at paper fidelity (1 keeps draft under 0.5% but takes another
                  1% off a propagating crest over 20 d at draft)
    rate_courant  the Courant number at which the scheme's per-step relaxations act at
                  full strength: the mirror walls' Neumann condition (each step it takes
                  the wall's share of a near-wall particle's normal velocity u*.n), the
                  density error's relaxed fraction in the PPE source and the shifting
                  displacement. At a smaller Courant number C each is scaled by
                  C / rate_courant, so that it acts at a rate per unit time set by the
                  spacing and the flow (l0 / Vmax) rather than once per step; at C >=
                  rate_courant each acts once per step as before (a larger fraction would
                  overshoot). 0 = once per step at any C. Acting once per step, they grew
                  as 1/dt and slowed the water streaming under a deep curtain's tip, where
                  u*.n is not zero a spacing from the wall. Curtain eps 0.3, d_immer/d
                  0.75, draft: Kt 0.474 at C 0.1; at C 0.05 0.385 once per step, 0.441
                  scaled (Kr 0.557; 0.651, 0.548). ``benchmarks/gap_flux_dt.py`` at draft:
                  the water passing under the tip in 0.3 s at C 0.05 over that at C 0.1,
                  0.839 once per step, 0.968 scaled. Default 0.1, the paper's Courant
                  number: every result at C >= 0.1 is unchanged. 0.2 (the strengths of a
                  step at C 0.2, taken at C 0.1) left the draft curtain's Kt nearly free
                  of C (0.507, 0.524, 0.524 at C 0.05, 0.1, 0.2) but still water, the
                  curtain's still water and the flume failed their tests (9 of 18): the
                  strengths of C 0.1 are what keep them quiet
    wall_jump     strength of the mirror walls' Neumann jump rho0 u*.n/dt (1: the whole
                  normal velocity each step, under ``rate_courant``'s scaling). It also
                  acts one and two spacings from a face, where a steep wave's jet
                  converges on the wall: wall eps 0.75, paper fidelity, d = 1 m, run-up
                  1.63 d at 1, 1.93 d at 0.5 (Su & Mirie 2.10; docs/accuracy.md). But at
                  0.5 still water's faces carry 0.952-0.981 of their hydrostatic thrust
                  (0.9995-1.0002 at 1) and the wall cases lose 0.18-0.79% of their volume
                  (0.08-0.14%). Default 1
    volume_hold   how fast the PPE's density target follows the water's volume
                  (``solver.volume_hold``: every 20 steps from 1 tau on, the target's
                  excess over rho0 moves by this times the volume's relative excess over
                  its value at 1 tau, rising only and slowly). The summation density of disordered water reads high, so
                  without it the water swells as the wave passes (+0.03% at paper
                  fidelity, eps = 0.3) and its energy rises 1.7-2.2% of the wave's above
                  its start (the extremes' limit: 1%). Wall scene, d = 1 m, eps = 0.3,
                  paper, the first 6 tau (``benchmarks/energy_rise.py``): the rise
                  +2.21% of the wave's energy without the hold, +0.17% with it (volume
                  within 0.014% of its start against +0.027%); at draft the potential
                  energy's rise 2.2% against 0.25% (``tests/test_volume_hold.py``).
                  0 = off (the paper); default 0.5
    """

    courant: float = 0.1
    h_over_l0: float = 2.0
    kernel: str = "cubic"
    viscosity: float = 0.0
    surface_threshold: float = 0.005
    surface_anchor: float = 0.05
    surface_ramp: float = 0.002
    source: str = "mixed"
    density_relaxation: float = 0.1
    ppe_tolerance: float = 1.0e-4
    ppe_max_iterations: int = 2000
    walls: str = "mirror"
    surface_pressure: str = "hydrostatic"
    gradient: str = "corrected"
    position_update: str = "centred"
    shifting: float = 0.2
    tip_band: float = 2.0
    tip_crossing: float = 1.0
    curtain_dummies: str = "all"
    dummy_layers: int = 3
    surface_filter: float = 2.0
    rate_courant: float = 0.1
    wall_jump: float = 1.0
    volume_hold: float = 0.5
    gravity: float = 9.81
    rho0: float = 1000.0

    @property
    def kernel_kind(self) -> int:
        """``kernel``'s code (``solver.kernel.KERNELS``), the argument every operator takes beside h."""
        return KERNELS[self.kernel]

    @classmethod
    def paper(cls, **changes) -> "Numerics":
        """The paper's scheme as printed: density-invariance source (10), symmetric
        gradient (14), wall particles in the PPE with dummies at the wall's pressure
        (4.1), P = 0 on particles 1% below rho0 (4.2), centred positions (8), water's
        laminar viscosity (2), no shifting, a sharp cut between the curtain's faces at its
        tip, every step's corrections once per step, the PCG to a residual of 1e-5, no hold
        on the volume."""
        base = dict(source="density", density_relaxation=1.0, viscosity=1.0e-6, ppe_tolerance=1.0e-5,
                    gradient="symmetric", walls="ppe",
                    surface_pressure="zero", surface_threshold=0.01, surface_anchor=0.01, surface_ramp=0.0,
                    position_update="centred", shifting=0.0,
                    surface_filter=0.0, tip_band=0.0, tip_crossing=0.0, rate_courant=0.0,
                    volume_hold=0.0)
        base.update(changes)
        return cls(**base)

    def __post_init__(self):
        if not 0.0 < self.courant:
            _fail("numerics.courant", self.courant, "must be > 0 (paper: 0.1)")
        if not 1.0 <= self.h_over_l0 <= 3.0:
            _fail("numerics.h_over_l0", self.h_over_l0, "must lie in [1, 3] (paper: 2)")
        if self.kernel not in KERNELS:
            _fail("numerics.kernel", self.kernel, 'must be "cubic" (paper) or "wendland"')
        if not self.viscosity >= 0.0:
            _fail("numerics.viscosity", self.viscosity, "must be >= 0 m2 s-1")
        if not 0.0 < self.surface_threshold < 0.5:
            _fail("numerics.surface_threshold", self.surface_threshold, "must lie in (0, 0.5) (paper: 0.01)")
        if not 0.0 < self.surface_anchor < 0.5:
            _fail("numerics.surface_anchor", self.surface_anchor, "must lie in (0, 0.5) (paper: the threshold)")
        if not 0.0 <= self.surface_ramp <= 0.02:
            _fail("numerics.surface_ramp", self.surface_ramp, "must lie in [0, 0.02] (fraction of rho0; 0 = a switch)")
        if self.source not in ("density", "mixed"):
            _fail("numerics.source", self.source, 'must be "density" (paper) or "mixed"')
        if not 0.0 <= self.density_relaxation <= 1.0:
            _fail("numerics.density_relaxation", self.density_relaxation, "must lie in [0, 1]")
        if self.walls not in ("ppe", "mirror"):
            _fail("numerics.walls", self.walls, 'must be "ppe" (paper 4.1) or "mirror"')
        if self.surface_pressure not in ("zero", "hydrostatic"):
            _fail("numerics.surface_pressure", self.surface_pressure, 'must be "zero" (paper 4.2) or "hydrostatic"')
        if self.gradient not in ("symmetric", "corrected"):
            _fail("numerics.gradient", self.gradient, 'must be "symmetric" (paper Eq. 14) or "corrected"')
        if self.position_update not in ("centred", "projected"):
            _fail("numerics.position_update", self.position_update, 'must be "centred" (paper Eq. 8) or "projected"')
        if not 0.0 < self.ppe_tolerance < 1.0:
            _fail("numerics.ppe_tolerance", self.ppe_tolerance, "must lie in (0, 1)")
        if not isinstance(self.ppe_max_iterations, int) or not self.ppe_max_iterations >= 1:
            _fail("numerics.ppe_max_iterations", self.ppe_max_iterations, "must be an integer >= 1")
        if not 0.0 <= self.shifting <= 1.0:
            _fail("numerics.shifting", self.shifting, "must lie in [0, 1]")
        if not 0.0 <= self.tip_band <= 2.0 * self.h_over_l0:
            _fail("numerics.tip_band", self.tip_band,
                  f"must lie in [0, {2.0 * self.h_over_l0:g}] (in l0: the kernel's reach)")
        if not 0.0 <= self.tip_crossing <= 1.5:
            _fail("numerics.tip_crossing", self.tip_crossing,
                  "must lie in [0, 1.5] (in l0: water beside the faces keeps about l0 from the plane)")
        if self.curtain_dummies not in ("all", "behind"):
            _fail("numerics.curtain_dummies", self.curtain_dummies,
                  'must be "all" (every dummy of a face seen from its water) or "behind" (only behind the curtain)')
        if not self.surface_filter >= 0.0:
            _fail("numerics.surface_filter", self.surface_filter, "must be >= 0 (0 = off; in sqrt(l0/g))")
        if not 0.0 <= self.wall_jump <= 1.0:
            _fail("numerics.wall_jump", self.wall_jump, "must lie in [0, 1] (1: the whole u*.n each step)")
        if not 0.0 <= self.volume_hold <= 1.0:
            _fail("numerics.volume_hold", self.volume_hold, "must lie in [0, 1] (0: off; default 0.5)")
        if not self.rate_courant >= 0.0:
            _fail("numerics.rate_courant", self.rate_courant, "must be >= 0 (0: once per step; default 0.1)")
        if not 2 <= self.dummy_layers <= 6:
            _fail("numerics.dummy_layers", self.dummy_layers, "must lie in 2..6")


@dataclass(frozen=True)
class Scene:
    """A solitary wave (or still water, ``wave=None``) in a flume of still-water depth
    ``depth`` (m), optionally against a structure. ``length=None`` sizes the flume from the
    wave and the structure: it holds the wave's tails down to ``wave.toe`` d (1e-5, the
    paper's rule) and, for a curtain, room on the lee side for the transmitted wave. ``l0``
    overrides the fidelity presets draft (d/12), paper (d/20) and fine (d/40). Gauge
    positions (m) record the free-surface elevation."""

    depth: float
    wave: SolitaryWave | None
    structure: VerticalWall | Curtain | None = None
    gauges: tuple = ()
    length: float | None = None
    l0: float | None = None
    fidelity: str = "paper"
    numerics: Numerics = field(default_factory=Numerics)

    def __post_init__(self):
        if not isinstance(self.depth, (int, float)) or not self.depth > 0.0:
            _fail("depth", self.depth, "must be > 0 m")
        if self.wave is not None and not isinstance(self.wave, SolitaryWave):
            _fail("wave", self.wave, "must be a SolitaryWave, or None for still water")
        if self.wave is None and self.length is None:
            _fail("length", None, "must be given for still water (wave=None)")
        if self.structure is not None and not isinstance(self.structure, (VerticalWall, Curtain)):
            _fail("structure", self.structure, "must be None, VerticalWall() or Curtain(x, immersion)")
        if self.fidelity not in FIDELITY_DEPTH_FRACTION:
            _fail("fidelity", self.fidelity, f"must be one of {sorted(FIDELITY_DEPTH_FRACTION)}")
        object.__setattr__(self, "gauges", tuple(float(g) for g in self.gauges))
        spacing = self.spacing
        if not spacing > 0.0 or self.depth / spacing < MIN_PARTICLES_PER_DEPTH - 1e-9:
            _fail("l0", spacing, f"must be > 0 and give at least {MIN_PARTICLES_PER_DEPTH} particles per depth "
                  f"(l0 <= {self.depth / MIN_PARTICLES_PER_DEPTH:g} m for depth {self.depth:g} m)")
        if self.length is not None and not self.length >= 10 * spacing:
            _fail("length", self.length, f"must be >= 10 l0 = {10 * spacing:g} m")
        total = self.flume_length
        if isinstance(self.structure, Curtain):
            c = self.structure
            if not 4 * spacing <= c.x <= total - 4 * spacing:
                _fail("structure.x", c.x, f"must lie inside the flume, in [{4 * spacing:g}, {total - 4 * spacing:g}] m")
            if c.immersion > 0.0 and self.curtain_tip < MIN_GAP_PARTICLES * spacing - 1e-9 * spacing:
                _fail("structure.immersion", c.immersion,
                      f"leaves a gap under the tip of {self.curtain_tip:g} m on the particle lattice, fewer than "
                      f"{MIN_GAP_PARTICLES} particles (l0 = {spacing:g} m): use immersion <= "
                      f"{1.0 - MIN_GAP_PARTICLES * spacing / self.depth:.3g} at this spacing, or "
                      f"l0 <= {self.depth * (1.0 - c.immersion) / MIN_GAP_PARTICLES:.3g} m for this gap")
        crest = self.crest_x
        limit = self.structure_x
        if self.wave is not None and not 0.0 < crest < limit:
            _fail("wave.crest_x", crest, f"must lie inside the flume, seaward of the structure: (0, {limit:g}) m")
        for i, g in enumerate(self.gauges):
            if not 0.0 < g < total:
                _fail(f"gauges[{i}]", g, f"must lie inside the flume, in (0, {total:g}) m")

    # Derived geometry -------------------------------------------------------------------
    @property
    def spacing(self) -> float:
        """Initial particle spacing l0 (m)."""
        if self.l0 is not None:
            return float(self.l0)
        return self.depth * FIDELITY_DEPTH_FRACTION[self.fidelity]

    @property
    def tail(self) -> float:
        """Distance (m) from the crest at which the wave's elevation falls to ``wave.toe`` d."""
        return tail_distance(self.wave.epsilon, self.wave.toe) * self.depth if self.wave is not None else 0.0

    @property
    def flume_length(self) -> float:
        """Length (m) of the modelled flume, snapped to whole particle spacings."""
        if self.length is not None:
            raw = self.length
        elif isinstance(self.structure, VerticalWall):
            raw = (self.wave.crest_x + self.tail) if self.wave.crest_x is not None else 2.0 * self.tail
        elif isinstance(self.structure, Curtain):
            raw = self.structure.x + self.tail + CURTAIN_LEE_ROOM * self.depth
        else:
            crest = self.wave.crest_x if self.wave.crest_x is not None else self.tail
            raw = crest + self.tail + FLUME_RUN_OUT * self.depth
        return round(raw / self.spacing) * self.spacing

    @property
    def structure_x(self) -> float:
        """x (m) of the structure's seaward face, or of the flume's far end without one."""
        if isinstance(self.structure, Curtain):
            return self.curtain_x - self.spacing
        return self.flume_length

    @property
    def curtain_x(self) -> float:
        """Curtain centre (m), snapped to the particle lattice."""
        return round(self.structure.x / self.spacing) * self.spacing

    @property
    def curtain_tip(self) -> float:
        """Height (m) of the curtain's tip above the bed, snapped to the particle lattice."""
        return round(self.depth * (1.0 - self.structure.immersion) / self.spacing) * self.spacing

    @property
    def crest_x(self) -> float:
        """Initial crest position (m); NaN for still water."""
        if self.wave is None:
            return float("nan")
        if self.wave.crest_x is not None:
            return float(self.wave.crest_x)
        if self.structure is None:
            return self.tail
        return self.structure_x - self.tail
