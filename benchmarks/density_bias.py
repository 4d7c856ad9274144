"""How much disorder lifts the summation density, Eq. (12): the cause of the small waves'
energy rise (trade issue #10; docs/fidelity.md "The energy budget now").

    python benchmarks/density_bias.py

A square lattice of spacing l0 (80 x 80, unit masses and l0 = 1, so the lattice's sum is
~1), each particle displaced by a Gaussian of standard deviation sigma in x and in y; the
kernel sum at the 40 x 40 particles in the middle, averaged over three draws, against the
lattice's. For small sigma the excess is b (sigma/l0)^2, b = -lap W(0) l0^4 from the kernel's
curvature at the origin (a pair's separation varies by 2 sigma^2 per axis, and the lattice
sum of lap W over every neighbour but the particle itself is about -lap W(0)): for the
cubic spline b = 60/(7 pi) (l0/h)^4, 0.171 at h = 2 l0. The PPE's density term holds the
sum at rho0, so water whose particles are this disordered expands by the same fraction.
"""
from __future__ import annotations

import math

import numba
import numpy as np
from scipy.spatial import cKDTree

from solver.kernel import KERNELS, kernel_w

LATTICE = 80
MIDDLE = 20      # half-width of the block of particles averaged over, in l0
SIGMAS = (0.02, 0.05, 0.1)
CASES = (("cubic", 1.3), ("cubic", 1.5), ("cubic", 2.0), ("cubic", 2.5), ("wendland", 1.7), ("wendland", 2.0))


@numba.njit(cache=True)
def _sum_pairs(x, y, first, second, h, kind, out):
    for k in range(first.size):
        i, j = first[k], second[k]
        w = kernel_w(math.hypot(x[i] - x[j], y[i] - y[j]), h, kind)
        out[i] += w
        out[j] += w


def kernel_sum(x, y, h, kind):
    """sum_b W(r_ab, h) over every particle b within 2h of a, a itself included (unit masses)."""
    pairs = cKDTree(np.c_[x, y]).query_pairs(2.0 * h, output_type="ndarray").astype(np.int64)
    out = np.full(x.size, kernel_w(0.0, h, kind))
    _sum_pairs(x, y, pairs[:, 0].copy(), pairs[:, 1].copy(), h, kind, out)
    return out


def main():
    gx, gy = np.meshgrid(np.arange(LATTICE) + 0.5, np.arange(LATTICE) + 0.5)
    x0, y0 = gx.ravel(), gy.ravel()
    middle = (abs(x0 - LATTICE / 2) < MIDDLE) & (abs(y0 - LATTICE / 2) < MIDDLE)
    rng = np.random.default_rng(1)
    print("kernel, h/l0: the lattice's sum (l0^2 units); the mean excess of a jittered lattice's at sigma/l0, "
          "and that excess over (sigma/l0)^2")
    for name, h in CASES:
        kind = KERNELS[name]
        lattice = kernel_sum(x0, y0, h, kind)[middle].mean()
        cells = []
        for sigma in SIGMAS:
            draws = [kernel_sum(x0 + rng.normal(0.0, sigma, x0.size), y0 + rng.normal(0.0, sigma, x0.size), h,
                               kind)[middle].mean() for _ in range(3)]
            excess = float(np.mean(draws)) / lattice - 1.0
            cells.append(f"sigma {sigma:.2f}: {excess:+.2e} ({excess / sigma ** 2:.3f})")
        print(f"{name:8s} h = {h:.1f} l0: lattice {lattice:.5f}; " + "; ".join(cells), flush=True)


if __name__ == "__main__":
    main()
