"""The solver's kernels run over the particles on numba threads; each particle's sums keep
their serial order, so a run gives bit-identical results on one thread and on several."""
import numba
import numpy as np

import solver


def test_results_do_not_depend_on_the_thread_count():
    scene = solver.Scene(depth=0.2, wave=solver.SolitaryWave(0.3, crest_x=0.8), structure=solver.Curtain(1.6, 0.5),
                         length=2.8, fidelity="draft", gauges=(1.0, 2.2))
    before = numba.get_num_threads()
    runs = []
    try:
        for threads in (1, min(2, numba.config.NUMBA_NUM_THREADS)):
            numba.set_num_threads(threads)
            runs.append(solver.simulate(scene, 0.4, snapshot_times=(0.4 - 1e-3,)))
    finally:
        numba.set_num_threads(before)
    one, many = runs
    assert one.n_steps == many.n_steps > 50
    np.testing.assert_array_equal(one.eta, many.eta)
    np.testing.assert_array_equal(one.force, many.force)
    np.testing.assert_array_equal(one.snapshots[-1]["p"], many.snapshots[-1]["p"])
    np.testing.assert_array_equal(one.ppe_iterations, many.ppe_iterations)
