"""Does the flow under a curtain's tip depend on the time step? (issue #11)

    python benchmarks/gap_flux_dt.py [--l0-fraction 12] [--span 0.3] [--courants 0.2,0.05] [key=value ...]

Runs the curtain scene (d = 0.2 m, eps = 0.3, d_immer/d = 0.75, curtain at 4 m) at Courant
0.1 until 0.3 s before the crest reaches the curtain, then continues that one state for
``span`` seconds at two Courant numbers (0.2 and 0.05 unless ``--courants``) and prints
the water gained on the lee side (m^2 per unit width) and the ratio of the two. A scheme whose gap flow does not depend on
dt gives a ratio near 1. ``key=value`` pairs change ``solver.Numerics`` for the two
continuations only (e.g. ``shifting=0``), to tell which part of the scheme carries the
dependence. Seconds at draft: about a minute per continuation.
"""
from __future__ import annotations

import argparse
import copy
import dataclasses

import numpy as np

import solver
from solver.particles import build_particles
from solver.step import ISPHState
from solver.waves import exact_solitary_wave
from workbench.study import numerics_changes


def lee_water(s):
    """The water on the curtain's lee side (m^2 per unit width), each particle counted by
    a ramp over one l0 across the curtain's plane, so that the count does not step by a
    particle's mass as one passes."""
    nf = s.nf
    share = np.clip((s.x[:nf] - s.p_.curtain_x) / s.l0 + 0.5, 0.0, 1.0)
    return float(np.sum(s.m[:nf] * share)) / s.num.rho0


def continuation(state, courant, span, changes):
    """``state`` continued for ``span`` seconds at ``courant`` with the Numerics
    ``changes``: (times, lee water gained, steps)."""
    s = copy.deepcopy(state)
    s.num = dataclasses.replace(s.num, courant=courant, **changes)
    start = lee_water(s)
    t, times, gained = 0.0, [], []
    while t < span * (1.0 - 1e-9):
        dt = s.time_step()
        s.advance(dt)
        t += dt
        times.append(t)
        gained.append(lee_water(s) - start)
    return np.array(times), np.array(gained), s.steps - state.steps


def state_before_arrival(l0_fraction, lead=0.3):
    """The curtain scene (eps 0.3, d_immer/d 0.75) run at Courant 0.1 until ``lead``
    seconds before the crest reaches the curtain: (state, t)."""
    d = 0.2
    l0 = d / l0_fraction
    scene = solver.Scene(depth=d, wave=solver.SolitaryWave(0.3), structure=solver.Curtain(x=4.0, immersion=0.75),
                         length=10.0, l0=l0, numerics=solver.Numerics(courant=0.1))
    state = ISPHState(build_particles(scene), scene.numerics, l0)
    c = exact_solitary_wave(0.3).froude * np.sqrt(scene.numerics.gravity * d)
    t, until = 0.0, (scene.curtain_x - scene.crest_x) / c - lead
    while t < until:
        dt = state.time_step()
        state.advance(dt)
        t += dt
    return state, t


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--l0-fraction", type=float, default=12.0, help="d / l0 (default 12: draft)")
    ap.add_argument("--span", type=float, default=0.3, help="seconds of each continuation")
    ap.add_argument("--courants", default="0.2,0.05", help="the two continuations' Courant numbers")
    ap.add_argument("changes", nargs="*", help="Numerics changes for the continuations, key=value")
    args = ap.parse_args()
    changes = numerics_changes(args.changes)
    state, t = state_before_arrival(args.l0_fraction)
    print(f"curtain scene, l0 = d/{args.l0_fraction:g}, eps 0.3, d_immer/d 0.75: state at t = {t:.3f} s "
          f"({state.steps} steps at C 0.1); changes {changes or 'none'}")
    final = {}
    pair = [float(c) for c in args.courants.split(",")]
    for courant in pair:
        times, gained, steps = continuation(state, courant, args.span, changes)
        marks = [args.span * k / 3 for k in (1, 2, 3)]
        final[courant] = gained[-1]
        print(f"C {courant:<5g} {steps:5d} steps  lee water gained (m2) at "
              + ", ".join(f"{m:.2f} s: {np.interp(m, times, gained):.5f}" for m in marks))
    print(f"ratio C {pair[1]:g} / C {pair[0]:g}: {final[pair[1]] / final[pair[0]]:.3f}")


if __name__ == "__main__":
    main()
