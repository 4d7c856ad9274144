"""Where the energy rise of a small wave comes from: the fluid's kinetic and potential
energy, and its volume, over the first few tau of a free solitary wave.

    python benchmarks/energy_rise.py [--fidelity paper] [--eps 0.3] [--taus 5] [key=value ...]

Wall scene, d = 1 m (the wave runs free for the first ~10 tau: the wall is far). At each
tau it prints the change of the kinetic energy (sum m u^2 / 2), of the potential energy
(sum m g y), their sum as a share of the wave's energy (the extremes' ``energy_rise``
limit is 1%), the change of the water's volume (the surface-height integral,
``probes.fluid_volume``), and the potential energy that a uniform lift of the free surface
by that volume change would add: rho g V (V / L) dV / V. ``key=value`` arguments change
``solver.Numerics`` settings from the defaults (e.g. ``shifting=0.4``).
"""
from __future__ import annotations

import argparse

import numpy as np

import solver
from solver.particles import build_particles
from solver.probes import fluid_volume, lattice_sum
from solver.step import ISPHState
from workbench.study import numerics_changes


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fidelity", default="paper", choices=["draft", "paper", "fine"])
    ap.add_argument("--eps", type=float, default=0.3, help="wave amplitude a/d (default 0.3)")
    ap.add_argument("--taus", type=int, default=5, help="how many tau = sqrt(d/g) to run (default 5)")
    ap.add_argument("changes", nargs="*", help="Numerics changes, key=value")
    args = ap.parse_args()
    scene = solver.Scene(depth=1.0, wave=solver.SolitaryWave(args.eps), structure=solver.VerticalWall(),
                         fidelity=args.fidelity, numerics=solver.Numerics(**numerics_changes(args.changes)))
    num, l0 = scene.numerics, scene.spacing
    state = ISPHState(build_particles(scene), num, l0)
    nf, h, length = state.nf, num.h_over_l0 * l0, scene.flume_length
    bulk = lattice_sum(l0, h, num.kernel_kind, float(np.median(state.m[:nf])), num.rho0)

    def energies():
        m, u, v = state.m[:nf], state.u[:nf], state.v[:nf]
        volume = fluid_volume(state.x, state.y, state.m, nf, length, h, num.kernel_kind, num.rho0, bulk, l0)
        return 0.5 * np.sum(m * (u * u + v * v)), num.gravity * np.sum(m * state.y[:nf]), volume

    ke0, pe0, v0 = energies()
    mass = state.m[:nf].sum()
    wave = ke0 + pe0 - num.gravity * mass * mass / (2.0 * num.rho0 * length)
    tau = np.sqrt(scene.depth / num.gravity)
    print(f"wall scene d = 1 m, eps = {args.eps}, {args.fidelity} {' '.join(args.changes)} (l0 = {l0:.3f} m, "
          f"{state.x.size} particles, L = {length:.2f} m): the wave's energy {wave:.1f} J/m")
    t = 0.0
    for k in range(1, args.taus + 1):
        while t < k * tau:
            dt = state.time_step()
            state.advance(dt)
            t += dt
        ke, pe, volume = energies()
        change = volume / v0 - 1.0
        lift = num.rho0 * num.gravity * v0 * (v0 / length) * change
        print(f"t = {k} tau: kinetic {ke - ke0:+7.2f} J/m, potential {pe - pe0:+7.2f} J/m, total "
              f"{100.0 * (ke + pe - ke0 - pe0) / wave:+.2f}% of the wave's; volume {100.0 * change:+.4f}%, "
              f"a uniform lift by it {lift:+7.2f} J/m", flush=True)


if __name__ == "__main__":
    main()
