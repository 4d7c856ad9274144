"""A step reuses its memory: the PPE's work arrays are kept from step to step, so a step
does not page-fault them in again (``pressure.assemble_ppe``)."""
import platform
import resource

import pytest

import solver
from solver.particles import build_particles
from solver.step import ISPHState


@pytest.mark.skipif(platform.libc_ver()[0] != "glibc", reason="the C library is not glibc")
def test_a_step_does_not_page_fault_its_work_arrays_in_again():
    scene = solver.Scene(depth=0.2, wave=None, length=8.0, fidelity="draft")  # ~7,000 particles
    state = ISPHState(build_particles(scene), scene.numerics, scene.spacing)
    for _ in range(3):
        state.advance(state.time_step())
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    steps = 10
    for _ in range(steps):
        state.advance(state.time_step())
    per_step = (resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before) / steps
    # with fresh arrays each step (the solver before): ~860 faults a step here
    assert per_step < 50, f"{per_step:.0f} minor page faults a step"
