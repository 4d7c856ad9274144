"""The scheme's per-step relaxations act at rates set by the spacing and the flow, not by
the time step (``Numerics.rate_courant``): the flow under a deep curtain's tip must not
change when the step is halved (structures issue #11). Test bed:
``benchmarks/gap_flux_dt.py`` at d/8 (seconds)."""
import importlib.util
from pathlib import Path

import pytest

_PATH = Path(__file__).resolve().parent.parent / "benchmarks" / "gap_flux_dt.py"
_SPEC = importlib.util.spec_from_file_location("gap_flux_dt", _PATH)
gap = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(gap)


@pytest.fixture(scope="module")
def arriving():
    state, _ = gap.state_before_arrival(8.0)
    return state


def gained(state, courant, **changes):
    return gap.continuation(state, courant, 0.3, changes)[1][-1]


def test_halving_the_step_keeps_the_flow_under_a_deep_curtain(arriving):
    # d/8, eps 0.3, d_immer/d 0.75, 0.3 s as the crest arrives: 0.982 measured (0.950 with the
    # defaults before ef9188e)
    assert gained(arriving, 0.05) / gained(arriving, 0.1) == pytest.approx(1.0, abs=0.07)


def test_per_step_fractions_slow_the_gap_flow_at_a_smaller_step(arriving):
    # rate_courant = 0: the wall takes its share of each particle's normal velocity, the
    # density error its relaxed fraction and shifting its displacement once per step,
    # whatever the step, and halving the step passes less water under the tip than the
    # scaled rates do: 0.953 against 0.982 of C = 0.1's measured (with the defaults before
    # ef9188e, whose density fraction was 0.3: 0.930 against 0.982 on the same state, 0.876
    # on the state those defaults led to)
    full = gained(arriving, 0.1)
    assert gained(arriving, 0.05, rate_courant=0.0) / full < gained(arriving, 0.05) / full - 0.015
