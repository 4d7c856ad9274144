"""What a pair list that keeps each pair's kernel values would save (performance issue #9):

    python benchmarks/pair_cache.py [--fidelity paper] [--repeats 20]

On the paper's curtain scene after a few steps (one thread), one pass over the pairs at r*
summing W and dW/dr x (the work of the density and divergence pass), timed four ways: the
kernel evaluated from the positions as the operators do now; the positions alone (the
square root and the division, no kernel); W and dW/dr read from arrays filled once per
step, laid out as the neighbour table's padded rows; the same arrays packed row after
row (CSR). It prints ns per pair and us per particle for each, the best of ``repeats``
runs, and the fill's cost. Bit identity would keep the operators' arithmetic, so a cache
can only replace the kernel's evaluations at r*, not the square root or the divisions.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from speed import scenes  # noqa: E402

from solver.kernel import CUBIC, kernel_dwdr, kernel_w  # noqa: E402
from solver.particles import build_particles  # noqa: E402
from solver.step import ISPHState  # noqa: E402


@numba.njit(inline="always")
def offset(x, y, a, b):
    """dx and r of the pair (a, b), as the operators compute them."""
    dx = x[a] - x[b]
    dy = y[a] - y[b]
    return dx, math.sqrt(dx * dx + dy * dy)


@numba.njit
def pass_sums(x, y, start, nbr, h, mode, slot, w, dw, out):
    """One pass summing W and dW/dr x over the pairs. mode 0: the kernel evaluated from the
    positions; 1: the positions only (r and 1/r, no kernel); 2: W and dW/dr read from
    ``w``, ``dw`` at ``slot[k]`` (padded rows or packed)."""
    for a in range(start.size - 1):
        s = 0.0
        g = 0.0
        for k in range(start[a], start[a + 1]):
            if mode == 2:
                s += w[slot[k]]
                g += dw[slot[k]] * (x[a] - x[nbr[k]])
                continue
            dx, r = offset(x, y, a, nbr[k])
            if mode == 0:
                s += kernel_w(r, h, CUBIC)
                g += kernel_dwdr(r, h, CUBIC) / r * dx
            else:
                s += r
                g += dx / r
        out[a] = s + g


@numba.njit
def fill(x, y, start, nbr, h, w, dw):
    for a in range(start.size - 1):
        for k in range(start[a], start[a + 1]):
            _, r = offset(x, y, a, nbr[k])
            w[k] = kernel_w(r, h, CUBIC)
            dw[k] = kernel_dwdr(r, h, CUBIC) / r


def best(f, args, repeats):
    f(*args)
    fastest = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        f(*args)
        fastest = min(fastest, time.perf_counter() - t0)
    return fastest


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fidelity", default="paper", choices=["draft", "paper", "fine"])
    ap.add_argument("--repeats", type=int, default=20)
    args = ap.parse_args()
    numba.set_num_threads(1)
    scene = scenes(args.fidelity)["curtain"]
    state = ISPHState(build_particles(scene), scene.numerics, scene.spacing)
    for _ in range(3):
        state.advance(state.time_step())
    n, width = state.na, state.table.shape[1]
    start = np.zeros(n + 1, np.int64)
    start[1:] = np.cumsum(state.count)
    rows = np.repeat(np.arange(n), state.count)
    cols = np.arange(start[-1]) - start[rows]
    nbr = state.table[rows, cols].astype(np.int32)
    packed = np.arange(start[-1])
    padded = rows * width + cols
    w, dw = np.zeros(start[-1]), np.zeros(start[-1])
    fill(state.xs, state.ys, start, nbr, state.h, w, dw)
    w_pad, dw_pad = np.zeros(n * width), np.zeros(n * width)
    w_pad[padded], dw_pad[padded] = w, dw
    out = np.zeros(n)
    x, y, h, pairs = state.xs, state.ys, state.h, start[-1]
    runs = [("kernel evaluated (as now)", pass_sums, (x, y, start, nbr, h, 0, packed, w, dw, out)),
            ("positions only (sqrt, 1/r)", pass_sums, (x, y, start, nbr, h, 1, packed, w, dw, out)),
            ("cached, padded rows", pass_sums, (x, y, start, nbr, h, 2, padded, w_pad, dw_pad, out)),
            ("cached, packed (CSR)", pass_sums, (x, y, start, nbr, h, 2, packed, w, dw, out)),
            ("the cache's fill", fill, (x, y, start, nbr, h, w, dw))]
    print(f"curtain, {args.fidelity}: {n} active particles, {pairs / n:.1f} pairs per particle, one thread, "
          f"best of {args.repeats}")
    for name, f, fargs in runs:
        t = best(f, fargs, args.repeats)
        print(f"  {name:28s} {t * 1e9 / pairs:5.2f} ns per pair  {t * 1e6 / n:5.3f} us per particle")


if __name__ == "__main__":
    main()
