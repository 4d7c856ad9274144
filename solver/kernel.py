"""Smoothing kernels normalised in 2-D, both of support 2h: the paper's cubic spline, Eq. (13)
(Monaghan 1992), and the Wendland (1995) C2 function (``Numerics.kernel``). ``kind`` is
one of ``KERNELS``' codes; every operator passes it beside h."""
import math

import numba

CUBIC = 0
WENDLAND = 1
KERNELS = {"cubic": CUBIC, "wendland": WENDLAND}

# The floating-point liberties of the passes over the pairs (numba's ``fastmath`` flags):
# a division by a loop invariant (h, rho0) becomes a product by its reciprocal ("arcp"),
# products and sums may fuse ("contract") and the sign of zero is free ("nsz"). Each
# changes a result by about an ulp; together they cut the density pass by ~18% and the
# others by 10-20% (the paper curtain, one thread). NaN and infinity keep their meaning
# ("nnan"/"ninf" not taken), so a blow-up is still seen, and sums keep their order
# ("reassoc" not taken: it made the passes slower).
FAST_MATH = {"arcp", "contract", "nsz"}


@numba.njit(cache=True, inline="always")
def kernel_w(r, h, kind):
    """W(r, h): Eq. (13), or Wendland C2 7/(4 pi h^2) (1 - q/2)^4 (1 + 2q), q = r/h."""
    q = r / h
    if kind == WENDLAND:
        if q < 2.0:
            t = 1.0 - 0.5 * q
            return 7.0 / (4.0 * math.pi * h * h) * t * t * t * t * (1.0 + 2.0 * q)
        return 0.0
    sigma = 10.0 / (7.0 * math.pi * h * h)
    if q < 1.0:
        return sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
    if q < 2.0:
        t = 2.0 - q
        return 0.25 * sigma * t * t * t
    return 0.0


@numba.njit(cache=True, inline="always")
def kernel_dwdr(r, h, kind):
    """dW/dr of ``kernel_w``; grad_a W_ab = dW/dr * r_ab / |r_ab|."""
    q = r / h
    if kind == WENDLAND:
        if q < 2.0:
            t = 1.0 - 0.5 * q
            return -35.0 / (4.0 * math.pi * h * h * h) * q * t * t * t
        return 0.0
    sigma = 10.0 / (7.0 * math.pi * h * h)
    if q < 1.0:
        return sigma / h * (-3.0 * q + 2.25 * q * q)
    if q < 2.0:
        t = 2.0 - q
        return -0.75 * sigma / h * t * t
    return 0.0
