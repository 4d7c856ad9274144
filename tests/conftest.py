from pathlib import Path

import numpy as np
import pytest

from solver.probes import fluid_volume, lattice_sum

REFERENCE = Path(__file__).resolve().parent.parent.parent / "shared" / "reference"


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
    bulk = lattice_sum(l0, h, float(np.median(snap["m"])), num.rho0)
    return fluid_volume(snap["x"], snap["y"], snap["m"], snap["x"].size, scene.flume_length, h, num.rho0, bulk, l0)
