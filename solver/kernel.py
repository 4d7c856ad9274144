"""Cubic-spline kernel normalised in 2-D, paper Eq. (13) (Monaghan 1992); support 2h."""
import math

import numba


@numba.njit(cache=True, inline="always")
def kernel_w(r, h):
    """W(r, h) of Eq. (13)."""
    q = r / h
    sigma = 10.0 / (7.0 * math.pi * h * h)
    if q < 1.0:
        return sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
    if q < 2.0:
        t = 2.0 - q
        return 0.25 * sigma * t * t * t
    return 0.0


@numba.njit(cache=True, inline="always")
def kernel_dwdr(r, h):
    """dW/dr of Eq. (13); grad_a W_ab = dW/dr * r_ab / |r_ab|."""
    q = r / h
    sigma = 10.0 / (7.0 * math.pi * h * h)
    if q < 1.0:
        return sigma / h * (-3.0 * q + 2.25 * q * q)
    if q < 2.0:
        t = 2.0 - q
        return -0.75 * sigma / h * t * t
    return 0.0
