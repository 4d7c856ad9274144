"""The volume hold (``Numerics.volume_hold``): the water a solitary wave has passed through
no longer swells, so its potential energy does not rise.

A free wave (eps = 0.3, d = 1 m, draft) over its first 6 tau, stepped as
``benchmarks/energy_rise.py`` does. Measured without the hold: the potential energy rises
by 2.2% of the wave's energy and by 6 tau the volume is 0.033% above its value at 1 tau;
with it by at most 0.25%, and 0.004% (0.015% on the way, while the control catches up)."""
import numpy as np
import pytest

import solver
from solver.particles import build_particles
from solver.probes import fluid_volume, lattice_sum
from solver.step import ISPHState

TAUS = 6


def _free_wave(hold: float):
    """Potential energy above its start at each tau (in the wave's energy) and the volume
    at each tau over its value at 1 tau, less 1."""
    scene = solver.Scene(depth=1.0, wave=solver.SolitaryWave(0.3), structure=solver.VerticalWall(),
                         fidelity="draft", numerics=solver.Numerics(volume_hold=hold))
    num, l0 = scene.numerics, scene.spacing
    state = ISPHState(build_particles(scene), num, l0)
    nf, h, g = state.nf, state.h, num.gravity
    m = state.m[:nf]
    bulk = lattice_sum(l0, h, num.kernel_kind, float(state.m[nf]), num.rho0)

    def potential():
        return g * float(np.sum(m * state.y[:nf]))

    def volume():
        return fluid_volume(state.x, state.y, state.m, nf, scene.flume_length, h, num.kernel_kind, num.rho0, bulk, l0)

    pe0 = potential()
    wave = 0.5 * float(np.sum(m * (state.u[:nf] ** 2 + state.v[:nf] ** 2))) + pe0 \
        - g * float(m.sum()) ** 2 / (2.0 * num.rho0 * scene.flume_length)
    tau, t = np.sqrt(scene.depth / g), 0.0
    rise, vol = [], []
    for k in range(1, TAUS + 1):
        while t < k * tau:
            dt = state.time_step()
            state.advance(dt)
            t += dt
        rise.append((potential() - pe0) / wave)
        vol.append(volume())
    return np.array(rise), np.array(vol) / vol[0] - 1.0


@pytest.mark.parametrize("hold", [0.5, 0.0])
def test_volume_hold_keeps_the_potential_energy(hold):
    rise, vol = _free_wave(hold)
    if hold > 0.0:
        assert rise.max() < 0.005, rise
        assert abs(vol[-1]) < 1e-4, vol
    else:  # the swelling the hold removes, so that the test above can fail
        assert rise.max() > 0.015, rise
        assert vol[-1] > 2e-4, vol
