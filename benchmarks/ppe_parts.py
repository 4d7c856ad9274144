"""Which part of the PPE's right-hand side carries the curtain force's oscillation? (#11)

    python benchmarks/ppe_parts.py [--l0-fraction 12] [--epsilon 0.3] [--immersion 0.75]
                                   [--start 1.0] [--end 2.6] [key=value ...]

Runs the paper's curtain scene (d = 0.2 m, 10 m flume, curtain at 4 m) as
``benchmarks/face_loads.py`` does and, every step from ``start`` to ``end`` seconds, solves
the step's PPE (its matrix, preconditioner and aggregates) once more for each part of its
right-hand side alone (the PPE is linear; the parts sum to the step's right-hand side):
the mixed source's divergence term, its density-error term, the walls' Neumann jump
(``pressure.mirror_jump``: the boundary terms that go with ``neumann``/``tangent``) and the
free surface's Dirichlet values (with the surface penalty's pull). Each part's pressure
summed over the fluid unknowns beside the curtain (within 3.5 l0 of its plane, above the
tip), seaward less lee, times l0, is a proxy of the net force; the script prints, in
rho g d^2, each part's mean and the rms of its oscillation about its tau/4 running mean,
the correlation of that oscillation with the total's, and its share of it (the
projection of the part's oscillation on the total's: the shares sum to 1). ``key=value``
changes ``solver.Numerics``. A few minutes at draft; the extra solves (to 1e-8) take most.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import solver
import solver.step as step
from solver.particles import build_particles
from solver.pressure import ppe_work
from workbench.analysis import running_mean
from workbench.study import numerics_changes

sys.path.insert(0, str(Path(__file__).resolve().parent))
from face_loads import scene_parser  # noqa: E402

D, G, RHO = 0.2, 9.81, 1000.0
PARTS = ("divergence", "density", "neumann", "dirichlet")


def ppe_parts(l0_fraction, epsilon, immersion, start, end, changes):
    """(times, {"total" or part: proxy series in N/m}) every step from ``start`` to ``end``."""
    l0 = D / l0_fraction
    scene = solver.Scene(depth=D, wave=solver.SolitaryWave(epsilon), length=10.0, l0=l0,
                         structure=solver.Curtain(x=4.0, immersion=immersion), numerics=solver.Numerics(**changes))
    parts = build_particles(scene)
    state = step.ISPHState(parts, scene.numerics, l0)
    xc, tip = parts.curtain_x, parts.curtain_tip
    seen = {"rows": []}
    assemble, penalty, solve = step.assemble_ppe, step.surface_penalty, step.solve_pcg

    def assemble_parts(*args):
        out = assemble(*args)
        without_walls = list(args)
        # neumann, tangent, fresh work arrays, rho0, no divergence
        without_walls[-5:] = [0.0, 0.0, ppe_work(args[-3][0].size), args[-2], args[-1][:0]]
        seen["dirichlet"] = assemble(*without_walls)[3].copy()
        seen["boundary"] = out[3].copy()
        seen["pull"] = np.zeros_like(out[3])
        return out

    def penalty_parts(start, data, bc, rows, degree, target):
        before = bc.copy()
        penalty(start, data, bc, rows, degree, target)
        seen["pull"] = bc - before

    def solve_parts(start, stop, indices, data, rhs, solution, tol, max_iter, agg, n_coarse, work):
        result = solve(start, stop, indices, data, rhs, solution, tol, max_iter, agg, n_coarse, work)
        if seen["t"] < start:
            return result
        interior = np.flatnonzero(~state.surface)
        divergence = -state.m[interior] * state.div[interior] / seen["dt"]
        source = rhs - seen["boundary"] - seen["pull"]
        rhs_parts = {"divergence": divergence, "density": source - divergence,
                     "neumann": seen["boundary"] - seen["dirichlet"], "dirichlet": seen["dirichlet"] + seen["pull"]}
        x, y = state.xs[interior], state.ys[interior]
        fluid = (interior < state.nf) & (y > tip)
        seaward = fluid & (x > xc - 3.5 * l0) & (x < xc)
        lee = fluid & (x < xc + 3.5 * l0) & (x > xc)
        row = {"t": seen["t"], "total": (solution[seaward].sum() - solution[lee].sum()) * l0}
        for name, b in rhs_parts.items():
            z = np.zeros_like(b)
            solve(start, stop, indices, data, b, z, 1e-8, 5000, agg, n_coarse, work)
            row[name] = (z[seaward].sum() - z[lee].sum()) * l0
        seen["rows"].append(row)
        return result

    step.assemble_ppe, step.surface_penalty, step.solve_pcg = assemble_parts, penalty_parts, solve_parts
    try:
        t = 0.0
        while t < end:
            dt = state.time_step()
            seen["dt"], seen["t"] = dt, t + dt
            state.advance(dt)
            t += dt
    finally:
        step.assemble_ppe, step.surface_penalty, step.solve_pcg = assemble, penalty, solve
    rows = seen["rows"]
    return np.array([r["t"] for r in rows]), {k: np.array([r[k] for r in rows]) for k in ("total",) + PARTS}


def main():
    args = scene_parser(__doc__.splitlines()[0], epsilon=0.3, start=1.0).parse_args()
    t, series = ppe_parts(args.l0_fraction, args.epsilon, args.immersion, args.start, args.end,
                          numerics_changes(args.changes))
    unit, tau = RHO * G * D * D, np.sqrt(D / G)
    total = series["total"] / unit
    wobble = total - running_mean(t, total, tau / 4)
    print(f"curtain eps {args.epsilon}, d_immer/d {args.immersion}, l0 = d/{args.l0_fraction:g}, t = {args.start:g}-"
          f"{args.end:g} s, {t.size} steps, {' '.join(args.changes) or 'defaults'}: pressure beside the faces, "
          f"seaward less lee, times l0, in rho g d^2")
    print(f"total      mean {total.mean():+.4f}, oscillation rms {wobble.std():.4f}")
    for name in PARTS:
        part = series[name] / unit
        own = part - running_mean(t, part, tau / 4)
        print(f"{name:10s} mean {part.mean():+.4f}, oscillation rms {own.std():.4f}, correlation with the total's "
              f"{np.corrcoef(own, wobble)[0, 1]:+.2f}, share {np.dot(own, wobble) / np.dot(wobble, wobble):+.2f}")


if __name__ == "__main__":
    main()
