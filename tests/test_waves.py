"""The exact solitary wave against the Clamond-Dutykh reference table and theory."""
import numpy as np
import pandas as pd
import pytest

from solver.waves import (boussinesq_surface, exact_solitary_wave, su_mirie_runup, tail_distance,
                          third_order_froude2, third_order_surface)


@pytest.fixture(scope="module")
def table(reference_dir):
    return pd.read_csv(reference_dir / "solitary_exact.csv", comment="#")


def test_celerity_mass_and_crest_kinematics_match_reference(table):
    for row in table.itertuples():
        w = exact_solitary_wave(float(row.epsilon))
        assert w.froude == pytest.approx(row.F, abs=1e-5)
        assert w.mass() == pytest.approx(row.mass, abs=2e-4)
        u, v = w.velocity(np.array([0.0, 0.0]), np.array([row.epsilon, -1.0]))
        assert u[0] == pytest.approx(row.u_crest_surface, abs=1e-4)
        assert u[1] == pytest.approx(row.u_crest_bed, abs=1e-4)
        assert abs(v[1]) < 1e-10  # no flow through the bed
        assert w.pressure(np.array([0.0]), np.array([-1.0]))[0] == pytest.approx(row.p_bed_crest, abs=1e-4)


def test_surface_is_the_wave_of_the_asked_amplitude_and_symmetric():
    w = exact_solitary_wave(0.5)
    x = np.linspace(-8, 8, 401)
    eta = w.surface(x)
    assert eta.max() == pytest.approx(0.5, abs=1e-9)
    assert np.allclose(eta, eta[::-1], atol=1e-9)
    assert w.surface(np.array([40.0]))[0] < 1e-6


def test_free_surface_is_a_streamline_and_has_zero_pressure():
    w = exact_solitary_wave(0.4)
    x = np.linspace(-3, 3, 13)
    p = w.pressure(x, w.surface(x))
    assert np.max(np.abs(p)) < 1e-6   # p = 0 on the surface to 1e-6 rho g d


def test_small_amplitude_agrees_with_third_order_theory():
    eps = 0.05
    w = exact_solitary_wave(eps)
    assert w.froude**2 == pytest.approx(third_order_froude2(eps), rel=1e-5)
    x = np.linspace(-10, 10, 201)
    assert np.max(np.abs(w.surface(x) - third_order_surface(x, eps))) < 2e-4 * eps
    # and the first-order (Boussinesq) wave only roughly
    assert np.max(np.abs(w.surface(x) - boussinesq_surface(x, eps))) < 0.1 * eps


def test_tail_and_runup_formulas():
    w = exact_solitary_wave(0.3)
    assert w.surface(np.array([tail_distance(0.3)]))[0] < 1.2e-5
    assert su_mirie_runup(0.1) == pytest.approx(0.2 + 0.005 + 0.00075)


def test_invalid_amplitude_is_rejected():
    with pytest.raises(ValueError, match="epsilon"):
        exact_solitary_wave(0.8)
