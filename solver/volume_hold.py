"""The water's volume held (``Numerics.volume_hold``): the PPE's density target follows
the volume the water is measured to have.

The summation density, Eq. (12), of particles displaced at random from a lattice reads
high by ~0.17 (sigma/l0)^2 (the cubic spline at h = 2 l0; ``benchmarks/density_bias.py``),
and the density term of the PPE's source holds that sum at rho0, so the water swells as a
wave's passage disorders it: by ~0.03% of its volume as an eps = 0.3 wave runs free at
paper fidelity, whose potential energy is ~2% of the wave's energy, twice the extremes'
limit (``docs/fidelity.md``, "The energy budget now"). No fixed correction of the sum
removes it, because the sum also reads how the lattice is arranged. So the target follows
the outcome instead: every ``EVERY`` steps from ``SETTLE`` tau on, the water's volume (the
surface-height integral, ``probes.fluid_volume``) is compared with its value at
``SETTLE`` tau, and the target's excess over rho0 moves by ``volume_hold`` times the
volume's relative excess (an integral control), by at most ``RATE`` a tau, within [0,
``LIMIT``], and on the way there by equal parts over the next ``EVERY`` steps. The first
tau is left alone: the initial lattice's surface settles in it, and the measure moves by
-0.012% while the water's potential energy does not (wall scene, d = 1 m, eps = 0.3, paper
fidelity; ``benchmarks/energy_rise.py``). The target only rises, and slowly: where a steep
wave strikes a structure the measure swings by +-1e-3 within a tenth of a tau (a run-up
sheet thinner than a column, a jet), and at eps = 0.6 it reads low before (-1.5e-4: the
crest's own shape). Followed at once and both ways, those swings drove the target to its
limits in single steps, and each jump came back as a pulse of pressure over the whole
water: the net force on a curtain at d_immer/d = 0.75, eps = 0.6, paper fidelity, had
step-to-step noise of 7.1% of its peak against 1.6% without the hold, and a wall at eps =
0.75 gained 2.6% of the wave's energy (a scratch form of this module).
"""
from __future__ import annotations

import numpy as np

from .particles import Particles
from .probes import fluid_volume, lattice_sum
from .scene import Numerics

EVERY = 20     # steps from one measurement to the next (one takes ~1/5 of a paper-fidelity step: ~1% a step)
SETTLE = 1.0   # tau = sqrt(d/g) before the first measurement, the reference
LIMIT = 1e-3   # the largest excess of the target over rho0, a fraction (the swelling is ~3e-4)
RATE = 1.5e-4  # the most it moves in a tau (the swelling's fastest: ~3e-4 in 3 tau)


class VolumeHold:
    """The PPE's density target, ``target`` (kg/m3), kept by ``update`` at each step."""

    def __init__(self, particles: Particles, numerics: Numerics, h: float):
        self.gain = numerics.volume_hold
        self.rho0 = numerics.rho0
        self.length = particles.length
        self.tau = np.sqrt(particles.depth / numerics.gravity)
        self.settle = SETTLE * self.tau
        self.h, self.kernel, self.l0 = h, numerics.kernel_kind, particles.spacing
        self.bulk = lattice_sum(self.l0, h, self.kernel, float(particles.m[particles.n_fluid]), numerics.rho0)
        self.reference = None  # the volume at SETTLE tau (m2)
        self.excess = 0.0      # the target's excess over rho0, a fraction
        self.goal = 0.0        # ... where the last measurement sends it
        self.ramp = 0.0        # ... and its change per step on the way there
        self.next_step = 0     # the step count at which to measure next
        self.last = 0.0        # the time of the last measurement (s)

    @property
    def target(self) -> float:
        return self.rho0 * (1.0 + self.excess)

    def update(self, x, y, m, n_fluid, time: float, steps: int):
        """Measure the volume of the fluid at (x, y) at ``time`` (s) and step count
        ``steps``, when one is due, and move the target by it."""
        if self.gain == 0.0 or time < self.settle:
            return
        if steps < self.next_step:
            self.excess += self.ramp
            return
        self.excess = self.goal
        self.next_step = steps + EVERY
        volume = fluid_volume(x, y, m, n_fluid, self.length, self.h, self.kernel, self.rho0, self.bulk, self.l0)
        step, self.last = RATE * (time - self.last) / self.tau, time
        if self.reference is None:
            self.reference = volume
            return
        change = float(np.clip(self.gain * (volume / self.reference - 1.0), -step, step))
        self.goal = min(max(self.goal + change, 0.0), LIMIT)
        self.ramp = (self.goal - self.excess) / EVERY
