"""Solitary-wave theory: the exact (fully nonlinear Euler) wave and its classical approximations.

The paper (section 6) starts every run from the exact solitary wave of Tanaka (1986). We
compute it with the method of Clamond & Dutykh (2013): a Petviashvili iteration on
Babenko's equation written in conformal variables, spectrally accurate. Everything here is
dimensionless (lengths in d, velocities in sqrt(g d)) unless a method says otherwise.

Conformal picture: the fluid is the image of the strip -1 < sigma < 0 of the plane
zeta = xi + i sigma under z(zeta) = x + i y, with the bed (y = -1) on sigma = -1 and the
free surface y = eta on sigma = 0. In the frame moving with the wave the complex potential
is f = -F zeta, so the lab-frame complex velocity is U - iV = F (1 - 1 / z'(zeta)).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numba
import numpy as np
from scipy.interpolate import CubicSpline

from .threads import threaded

MAX_EPSILON = 0.78  # total energy peaks here; steeper solitary waves are unstable (Tanaka 1986)


def third_order_froude2(epsilon: float) -> float:
    """F^2 = c^2/(g d) to O(eps^4) (Grimshaw 1971, Fenton 1972)."""
    e = epsilon
    return 1.0 + e - e**2 / 20.0 - 3.0 * e**3 / 70.0


def third_order_surface(x, epsilon: float):
    """eta/d of the third-order solitary wave at x/d from the crest (Grimshaw 1971)."""
    e = epsilon
    alpha = np.sqrt(0.75 * e) * (1.0 - 5.0 * e / 8.0 + 71.0 * e**2 / 128.0)
    s = 1.0 / np.cosh(alpha * np.asarray(x))
    t = np.tanh(alpha * np.asarray(x))
    return e * s**2 - 0.75 * e**2 * s**2 * t**2 + e**3 * (0.625 * s**2 * t**2 - 101.0 / 80.0 * s**4 * t**2)


def boussinesq_surface(x, epsilon: float):
    """eta/d of the first-order (Boussinesq) solitary wave, eta = a sech^2(k x), k = sqrt(3a/4d^3).

    Its celerity is c = sqrt(g (d + a)), the reference the paper draws in Fig. 5.
    """
    k = np.sqrt(0.75 * epsilon)
    return epsilon / np.cosh(k * np.asarray(x)) ** 2


def su_mirie_runup(epsilon: float) -> float:
    """Maximum run-up R/d on a vertical wall, third order (Su & Mirie 1980)."""
    e = epsilon
    return 2.0 * e + 0.5 * e**2 + 0.75 * e**3


def decay_rate(froude2: float) -> float:
    """Far-field decay rate kd of eta ~ exp(-kd |x|/d): the root of tan(kd)/kd = F^2."""
    lo, hi = 1e-9, np.pi / 2 - 1e-12
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if np.tan(mid) / mid < froude2:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def tail_distance(epsilon: float, threshold: float = 1e-5) -> float:
    """Distance (in d) from the crest beyond which eta/d < threshold (paper's 1e-5 rule)."""
    kd = decay_rate(third_order_froude2(epsilon))
    return float(np.log(4.0 * epsilon / threshold) / kd)


@numba.njit(cache=True)
def _conformal_map(zeta, shift, scale, mean, kk, gk):
    """z(zeta) and z'(zeta) from the Fourier coefficients gk of the analytic part."""
    z = scale * zeta + 1j * mean
    dz = scale + 0j
    w = zeta + shift
    for j in range(kk.size):
        e = gk[j] * np.exp(1j * kk[j] * w)
        z += e
        dz += 1j * kk[j] * e
    return z, dz


@threaded(parallel=True)
def _invert_map(xs, ys, etas, shift, scale, mean, kk, gk, froude):
    """Lab-frame velocities (U, V) at physical points: Newton on z(zeta) = x + i y.

    The start stretches the water column linearly onto the strip (sigma in [-1, 0]) and
    each iterate is kept inside it, where the Fourier series converges. Each point is
    independent: the threads split them, the result does not depend on how many.
    """
    n = xs.size
    u = np.empty(n)
    v = np.empty(n)
    for i in numba.prange(n):
        target = xs[i] + 1j * ys[i]
        zeta = xs[i] / scale + 1j * ((ys[i] + 1.0) / (1.0 + etas[i]) - 1.0)
        for _ in range(100):
            z, dz = _conformal_map(zeta, shift, scale, mean, kk, gk)
            step = (z - target) / dz
            zeta -= step
            zeta = zeta.real + 1j * min(0.0, max(-1.0, zeta.imag))
            if abs(step) < 1e-14:
                break
        z, dz = _conformal_map(zeta, shift, scale, mean, kk, gk)
        w = froude * (1.0 - 1.0 / dz)
        u[i] = w.real
        v[i] = -w.imag
    return u, v


@dataclass(frozen=True, eq=False)
class ExactSolitaryWave:
    """The exact solitary wave of amplitude epsilon = a/d (Clamond & Dutykh 2013).

    Attributes are dimensionless: ``froude`` = c/sqrt(g d), ``kd`` the far-field decay rate,
    surface and velocities in units of d and sqrt(g d), crest at x = 0.
    """

    epsilon: float
    froude: float
    kd: float
    _xi: np.ndarray
    _eta: np.ndarray
    _x: np.ndarray
    _shift: float
    _scale: float
    _mean: float
    _kk: np.ndarray
    _gk: np.ndarray
    _spline: CubicSpline

    @property
    def celerity(self) -> float:
        """c/sqrt(g d)."""
        return self.froude

    def surface(self, x):
        """eta/d at x/d measured from the crest (spline through the spectral surface)."""
        x = np.asarray(x, dtype=float)
        out = np.zeros_like(x)
        inside = np.abs(x) < self._x[-1]
        out[inside] = self._spline(x[inside])
        return out

    def velocity(self, x, y):
        """Lab-frame (u, v)/sqrt(g d) at points (x/d from the crest, y/d above still water)."""
        x = np.ascontiguousarray(x, dtype=float).ravel()
        y = np.ascontiguousarray(y, dtype=float).ravel()
        return _invert_map(x, y, self.surface(x), self._shift, self._scale, self._mean, self._kk, self._gk, self.froude)

    def flow(self, x, y):
        """(u, v, p) at points inside the fluid: the velocity (``velocity``) and p/(rho g d)
        from Bernoulli in the wave's frame (steady), from one inversion of the map."""
        u, v = self.velocity(x, y)
        y = np.asarray(y, dtype=float).ravel()
        return u, v, 0.5 * self.froude**2 - 0.5 * ((u - self.froude) ** 2 + v**2) - y

    def pressure(self, x, y):
        """p/(rho g d) at points inside the fluid (``flow``)."""
        return self.flow(x, y)[2]

    def mass(self) -> float:
        """Integral of eta dx over the wave, in d^2."""
        dxi = self._xi[1] - self._xi[0]
        dxdxi = np.gradient(self._x, dxi)
        return float(np.sum(self._eta * dxdxi) * dxi)


@lru_cache(maxsize=64)
def exact_solitary_wave(epsilon: float, modes: int = 4096, tol: float = 1e-13) -> ExactSolitaryWave:
    """Compute the exact solitary wave by Petviashvili iteration on Babenko's equation.

    Babenko: F^2 C eta = eta + C(eta^2)/2 + eta C eta, with C of Fourier symbol k coth k.
    The iteration eta <- S N(eta)/L, L = F^2 C - 1, S = (<eta, L eta>/<eta, N>)^2, with F^2
    from the integral relation F^2 = 1 + 3P/M and eta rescaled to amplitude epsilon.
    """
    if not 0.0 < epsilon <= MAX_EPSILON:
        raise ValueError(f"epsilon = {epsilon!r} is outside the valid range (0, {MAX_EPSILON}]")
    f2 = third_order_froude2(epsilon)
    kd = decay_rate(f2)
    half = 17.0 * np.log(10.0) / kd
    xi = -half + 2.0 * half * np.arange(modes) / modes
    k = np.fft.fftfreq(modes, d=2.0 * half / modes) * 2.0 * np.pi
    with np.errstate(divide="ignore", invalid="ignore"):
        csym = np.where(k == 0.0, 1.0, k / np.tanh(k))
    eta = epsilon / np.cosh(0.5 * kd * xi) ** 2

    def c_op(f):
        return np.real(np.fft.ifft(csym * np.fft.fft(f)))

    for _ in range(2000):
        ceta = c_op(eta)
        mm = np.mean(eta * (1.0 + ceta))
        pp = 0.5 * np.mean((1.0 + ceta) * eta**2)
        f2 = 1.0 + 3.0 * pp / mm
        lsym = f2 * csym - 1.0
        eh = np.fft.fft(eta)
        nh = np.fft.fft(0.5 * c_op(eta**2) + eta * ceta)
        s = (np.real(np.vdot(eh, lsym * eh)) / np.real(np.vdot(eh, nh))) ** 2
        new = np.real(np.fft.ifft(s * nh / lsym))
        new *= epsilon / new.max()
        change = np.max(np.abs(new - eta))
        eta = new
        if change < tol:
            break
    else:
        raise RuntimeError(f"exact solitary wave for epsilon = {epsilon}: Petviashvili iteration did not converge")

    # Put the crest exactly at xi = 0 (it already is by symmetry of the start).
    mean = float(np.mean(eta))
    osc_hat = np.fft.fft(eta - mean) / modes
    with np.errstate(divide="ignore", invalid="ignore"):
        coth = np.where(k == 0.0, 0.0, 1.0 / np.tanh(k))
    # Analytic part G(zeta) = sum_k i (1 - coth k) eta'_k exp(i k (zeta + half)).
    gk = np.where(k == 0.0, 0.0, 1j * (1.0 - coth)) * osc_hat
    x_of_xi = (1.0 + mean) * xi + np.real(np.fft.ifft(-1j * coth * np.fft.fft(eta - mean)))
    keep = np.abs(gk) * np.exp(np.minimum(np.abs(k), 50.0)) > 1e-18
    froude = float(np.sqrt(f2))
    return ExactSolitaryWave(
        epsilon=float(epsilon),
        froude=froude,
        kd=decay_rate(f2),
        _xi=xi,
        _eta=eta,
        _x=x_of_xi,
        _shift=half,
        _scale=1.0 + mean,
        _mean=mean,
        _kk=np.ascontiguousarray(k[keep]),
        _gk=np.ascontiguousarray(gk[keep]),
        _spline=CubicSpline(x_of_xi, eta),
    )
