"""Both smoothing kernels (``Numerics.kernel``): normalised in 2-D, dW/dr the derivative
of W, support 2h, and the paper's spline as Eq. (13) prints it."""
import math

import numpy as np
import pytest
from scipy.integrate import quad

from solver.kernel import CUBIC, KERNELS, kernel_dwdr, kernel_w


@pytest.mark.parametrize("name", list(KERNELS))
def test_kernel_integrates_to_one_and_vanishes_beyond_2h(name):
    kind, h = KERNELS[name], 0.013
    total, _ = quad(lambda r: 2.0 * math.pi * r * kernel_w(r, h, kind), 0.0, 2.0 * h, points=[h], epsabs=1e-13)
    assert total == pytest.approx(1.0, abs=1e-10)
    assert kernel_w(2.0 * h * (1 + 1e-12), h, kind) == 0.0 and kernel_dwdr(2.0 * h * (1 + 1e-12), h, kind) == 0.0
    assert kernel_w(2.0 * h * (1 - 1e-3), h, kind) > 0.0


@pytest.mark.parametrize("name", list(KERNELS))
def test_gradient_is_the_derivative_of_the_kernel(name):
    kind, h = KERNELS[name], 0.02
    r = np.linspace(0.01, 1.99, 50) * h
    step = 1e-7 * h
    numeric = [(kernel_w(x + step, h, kind) - kernel_w(x - step, h, kind)) / (2 * step) for x in r]
    np.testing.assert_allclose([kernel_dwdr(x, h, kind) for x in r], numeric, rtol=1e-6, atol=1e-9 / h**3)
    assert all(kernel_dwdr(x, h, kind) < 0.0 for x in r)


def test_cubic_spline_is_the_papers_equation_13():
    h = 1.0
    sigma = 10.0 / (7.0 * math.pi)
    assert kernel_w(0.0, h, CUBIC) == pytest.approx(sigma)
    assert kernel_w(1.0, h, CUBIC) == pytest.approx(sigma * 0.25)
    assert kernel_w(1.5, h, CUBIC) == pytest.approx(sigma * 0.25 * 0.5**3)
