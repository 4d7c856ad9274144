"""Reference values the results are compared with (``../shared/reference/README.md``):
exact theory, third-order theory, long-wave estimates and the paper's reported numbers.
Lengths in d, forces in rho g d^2, epsilon = a/d, D/h = d_immer/d."""
from __future__ import annotations

import numpy as np

from solver import exact_solitary_wave, su_mirie_runup

# Shao (section 7): Kt ~ 0.35 at d_immer/d = 0.75 (eps = 0.3); Kd ~ 0.75 for d_immer/d >= 0.5,
# which with Kd^2 = 1 - Kt^2 - Kr^2 (Eq. 20) implies Kr ~ 0.56 at 0.75
PAPER_KT = {0.75: 0.35}
PAPER_KD = {0.5: 0.75, 0.75: 0.75}
PAPER_KR = {0.75: 0.56}
PAPER_EPSILON = 0.3  # the wave of the paper's Figs 4-7 and 6's reported values


def runup_su_mirie(epsilon) -> np.ndarray:
    """Maximum run-up R/d on a vertical wall, third order (Su & Mirie 1980)."""
    return np.vectorize(su_mirie_runup)(epsilon)


def exact_froude(epsilon: float) -> float:
    """c / sqrt(g d) of the exact solitary wave (Clamond & Dutykh 2013)."""
    return exact_solitary_wave(float(epsilon)).froude


def wiegel_kt(immersion) -> np.ndarray:
    """Long-wave power transmission past a curtain (Wiegel 1960): Kt = sqrt(1 - D/h)."""
    return np.sqrt(1.0 - np.asarray(immersion, float))


def kriebel_bollmann(immersion) -> tuple[np.ndarray, np.ndarray]:
    """(Kt, Kr) of Kriebel & Bollmann (1996) in the long-wave limit, with the Wiegel
    energy-flux ratio X = 1 - D/h: Kt = 2X/(1 + X), Kr = (1 - X)/(1 + X)."""
    x = 1.0 - np.asarray(immersion, float)
    return 2.0 * x / (1.0 + x), (1.0 - x) / (1.0 + x)
