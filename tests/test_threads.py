"""The solver's result does not depend on how many threads run it: every parallel loop
writes only its own particle's (or its own preconditioner block's) values, the
reductions of the PPE solve are serial, and the one-thread and parallel forms of each
pass (``solver.threads``) are compiled without value-changing floating-point flags. With
numba's fastmath "arcp" the forms of the PPE assembly and the gradient differed in their
last bits from the first step of this scene (a deep curtain), not at d_immer/d = 0.5."""
import numba
import numpy as np
import pytest

import solver
from solver.particles import build_particles
from solver.step import ISPHState


def advance(threads, steps=15):
    scene = solver.Scene(depth=0.2, wave=solver.SolitaryWave(0.6, crest_x=0.9), structure=solver.Curtain(1.3, 0.75),
                         length=2.0, fidelity="draft")
    before = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        state = ISPHState(build_particles(scene), scene.numerics, scene.spacing)
        its = [state.advance(state.time_step()).ppe_iterations for _ in range(steps)]
    finally:
        numba.set_num_threads(before)
    return state, its


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two numba threads")
def test_two_threads_give_the_one_thread_result_bit_for_bit():
    one, its_one = advance(1)
    two, its_two = advance(2)
    assert its_one == its_two and min(its_one) > 0
    for name in ("x", "y", "u", "v", "p"):
        a, b = getattr(one, name), getattr(two, name)
        assert np.array_equal(a, b), f"{name}: largest difference {np.max(np.abs(a - b)):.3e}"
    assert np.ptp(one.u[:one.nf]) > 0.05     # the wave moved the water
