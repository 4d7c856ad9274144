"""The solver's numba cache follows its sources (``solver/__init__``): numba invalidates a
cached kernel only when its own file changes, so a kernel that inlines a function from
another module kept stale code when only that module changed."""
import shutil
from pathlib import Path

import numba

import solver


def test_the_kernel_cache_is_rebuilt_when_any_solver_source_changes(tmp_path):
    here = Path(solver.__file__).resolve().parent
    assert numba.config.CACHE_DIR.endswith(f"numba-{solver._source_digest(here)}")
    copy = tmp_path / "solver"
    copy.mkdir()
    for f in here.glob("*.py"):
        shutil.copy(f, copy / f.name)
    assert solver._source_digest(copy) == solver._source_digest(here)
    (copy / "pressure.py").write_text((copy / "pressure.py").read_text() + "\n# changed\n")
    assert solver._source_digest(copy) != solver._source_digest(here)
