import os
from pathlib import Path

import numba
import numpy as np
import pytest

from solver.probes import fluid_volume, lattice_sum

REFERENCE = Path(__file__).resolve().parent.parent.parent / "shared" / "reference"


def pytest_configure(config):
    """Under pytest-xdist each worker runs the solver on cores // workers threads, as a
    study's jobs do: more threads than cores slow every step several-fold."""
    workers = int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1"))
    numba.set_num_threads(max(1, min(numba.config.NUMBA_NUM_THREADS, (os.cpu_count() or 1) // workers)))


@pytest.fixture(scope="session")
def reference_dir():
    if not REFERENCE.is_dir():
        pytest.skip(f"reference data not found at {REFERENCE}")
    return REFERENCE


@pytest.fixture(autouse=True)
def _isolated_workspace(tmp_path, monkeypatch):
    monkeypatch.setenv("WORKBENCH_WORKSPACE", str(tmp_path / "workspace"))


def volume(scene, snap) -> float:
    """Water volume per unit width (m2) of a snapshot: the surface-height integral."""
    num = scene.numerics
    l0 = scene.spacing
    h = num.h_over_l0 * l0
    kern = num.kernel_kind
    bulk = lattice_sum(l0, h, kern, float(np.median(snap["m"])), num.rho0)
    return fluid_volume(snap["x"], snap["y"], snap["m"], snap["x"].size, scene.flume_length, h, kern, num.rho0, bulk,
                        l0)


FLUME_STUDY = """
[study]
name = "{name}"
scene = "flume"
fidelity = "draft"
duration = {duration}

[scene]
depth = 0.1
length = 1.6
crest_x = 0.5
gauges = [0.5, 0.6, 0.7, 0.8]

[grid]
epsilon = {eps}
{extra}
"""


def flume_study(tmp_path, name="tiny", duration=0.5, eps="[0.2, 0.3]", extra=""):
    """A tiny flume study file (draft, 1.6 m, two amplitudes by default) in tmp_path."""
    p = tmp_path / f"{name}.toml"
    p.write_text(FLUME_STUDY.format(name=name, duration=duration, eps=eps, extra=extra))
    return p
