"""Smoothing kernels normalised in 2-D, both of support 2h: the paper's cubic spline, Eq. (13)
(Monaghan 1992), and the Wendland (1995) C2 function (``Numerics.kernel``). ``kind`` is
one of ``KERNELS``' codes; every operator passes it beside h."""
import math

import numba

CUBIC = 0
WENDLAND = 1
KERNELS = {"cubic": CUBIC, "wendland": WENDLAND}

# The passes over the pairs divide by no loop invariant: q = r * (1/h) here and m_b * (1/rho0)
# in the operators, the reciprocal computed once a pass where the kernel is inlined. That is
# what numba's fastmath flag "arcp" did (with "contract" and "nsz", 16-19% off a paper step),
# but as written, so the arithmetic is IEEE's and every compilation of a pass gives the same
# bits: with "arcp" the one-thread and parallel forms of the PPE assembly and the gradient
# (``threads``) differed in their last bits from the first step of a curtain at d_immer/d =
# 0.75. Timed on a captured paper-curtain step, one thread, as written without flags against
# the flags on r/h and m_b/rho0: the density pass 0.63-0.69 against 0.66 us per particle,
# the gradient 0.46-0.49 against 0.49-0.70, the assembly 0.47-0.49 against 0.51-0.81.
#
# Each branch's value is computed and one selected: the same expressions, so the same bits as
# branches, and a loop over a row's pairs that calls one kernel on its own (``rows``) is
# vectorised by LLVM (4 pairs an AVX2 instruction: the density pass on a captured paper
# curtain step 18.5 -> 12.5-12.9 ns a pair, bit-identical).


@numba.njit(cache=True, inline="always")
def cubic_w(r, h):
    """Eq. (13): W of the cubic spline, q = r/h."""
    q = r * (1.0 / h)  # the reciprocal is loop-invariant where the kernel is inlined: one division a pass
    sigma = 10.0 / (7.0 * math.pi * h * h)
    t = 2.0 - q
    inner = sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
    outer = 0.25 * sigma * t * t * t
    return inner if q < 1.0 else (outer if q < 2.0 else 0.0)


@numba.njit(cache=True, inline="always")
def cubic_dwdr(r, h):
    """dW/dr of ``cubic_w``."""
    q = r * (1.0 / h)
    sigma = 10.0 / (7.0 * math.pi * h * h)
    t = 2.0 - q
    inner = sigma / h * (-3.0 * q + 2.25 * q * q)
    outer = -0.75 * sigma / h * t * t
    return inner if q < 1.0 else (outer if q < 2.0 else 0.0)


@numba.njit(cache=True, inline="always")
def wendland_w(r, h):
    """Wendland C2: 7/(4 pi h^2) (1 - q/2)^4 (1 + 2q), q = r/h."""
    q = r * (1.0 / h)
    t = 1.0 - 0.5 * q
    return 7.0 / (4.0 * math.pi * h * h) * t * t * t * t * (1.0 + 2.0 * q) if q < 2.0 else 0.0


@numba.njit(cache=True, inline="always")
def wendland_dwdr(r, h):
    """dW/dr of ``wendland_w``."""
    q = r * (1.0 / h)
    t = 1.0 - 0.5 * q
    return -35.0 / (4.0 * math.pi * h * h * h) * q * t * t * t if q < 2.0 else 0.0


@numba.njit(cache=True, inline="always")
def kernel_w(r, h, kind):
    """W(r, h) of the kernel ``kind``."""
    return wendland_w(r, h) if kind == WENDLAND else cubic_w(r, h)


@numba.njit(cache=True, inline="always")
def kernel_dwdr(r, h, kind):
    """dW/dr of ``kernel_w``; grad_a W_ab = dW/dr * r_ab / |r_ab|."""
    return wendland_dwdr(r, h) if kind == WENDLAND else cubic_dwdr(r, h)
