"""A pass's row of the neighbour table in two stages, so that its arithmetic vectorises.

A pass over the pairs reads, for each particle a, its row of neighbours b (``neighbours``).
Gathering r_a - r_b from scattered b and evaluating the kernel in the same loop keeps that
loop scalar; here the row's offsets are first gathered into work buffers (``row_offsets``),
then |r_ab| and dW/dr (``row_dwdr``), or W alone (``row_w``), are evaluated over the
buffers in a loop of their own, which LLVM vectorises (four pairs an AVX2 instruction: the
kernel's branches are selects, ``kernel``), and the pass sums its pairs in table order from
the buffers. Each pass evaluates only what it sums: W for the density, dW/dr for the
others. Every expression is the one the single loop evaluated, in the same order, so the
result is the same to the last bit; the density pass on a captured paper-curtain step took
12.5-12.9 ns a pair against 18.5 (``benchmarks/pass_times.py`` times each pass).

Passes work through their rows ``ROWS`` at a time, each block with its own buffers
(``block_rows``): ``numba.prange`` over the blocks runs them on any number of threads, with
the same rows and sums on each.
"""
import math

import numba
import numpy as np

from .kernel import WENDLAND, cubic_dwdr, cubic_w, wendland_dwdr, wendland_w

ROWS = 64  # rows a block of a pass works through with one set of buffers


@numba.njit(cache=True, inline="always")
def n_blocks(n_rows):
    """Blocks of ``ROWS`` rows over ``n_rows`` rows."""
    return (n_rows + ROWS - 1) // ROWS


@numba.njit(cache=True, inline="always")
def block_rows(block, first, stop):
    """The rows (a range) of block ``block`` of the rows ``first`` to ``stop``."""
    return range(first + block * ROWS, min(first + (block + 1) * ROWS, stop))


@numba.njit(cache=True, inline="always")
def row_buffers(table):
    """Work buffers (dx, dy, r, value) as long as a row of ``table``: the offsets, their
    lengths and the kernel's value or derivative at them."""
    n = table.shape[1]
    return np.empty(n), np.empty(n), np.empty(n), np.empty(n)


@numba.njit(cache=True, inline="always")
def row_offsets(a, x, y, table, count, dx, dy):
    """(dx, dy)[k] = r_a - r_b of a's k-th neighbour b."""
    xa, ya = x[a], y[a]
    for k in range(count[a]):
        b = table[a, k]
        dx[k] = xa - x[b]
        dy[k] = ya - y[b]


@numba.njit(cache=True, inline="always")
def row_dwdr(n, dx, dy, h, kind, r, dw):
    """|r_ab| and dW/dr of the kernel ``kind`` over the first ``n`` offsets (a loop per
    kernel, each of which LLVM vectorises)."""
    if kind == WENDLAND:
        for k in range(n):
            rk = math.sqrt(dx[k] * dx[k] + dy[k] * dy[k])
            r[k] = rk
            dw[k] = wendland_dwdr(rk, h)
    else:
        for k in range(n):
            rk = math.sqrt(dx[k] * dx[k] + dy[k] * dy[k])
            r[k] = rk
            dw[k] = cubic_dwdr(rk, h)


@numba.njit(cache=True, inline="always")
def row_w(n, dx, dy, h, kind, w):
    """W of the kernel ``kind`` over the first ``n`` offsets, for a sum that needs no gradient."""
    if kind == WENDLAND:
        for k in range(n):
            w[k] = wendland_w(math.sqrt(dx[k] * dx[k] + dy[k] * dy[k]), h)
    else:
        for k in range(n):
            w[k] = cubic_w(math.sqrt(dx[k] * dx[k] + dy[k] * dy[k]), h)
