"""Compact numba ISPH solver after Shao (J. Hydraulic Research): solitary waves in a flume,
against a vertical wall or a curtain breakwater. Knows nothing of studies or files.

numba's on-disk cache (``cache=True``) is invalidated per source file only: a kernel that
inlines a function from another module (``pressure.wall_axes`` into
``operators.pressure_gradient``) keeps its old machine code after that module changes
(numba's documentation warns of it). It bit: after a change to ``pressure.py`` alone, the
pressure gradient ran the previous version's wall condition while the PPE ran the new
one. So the cache lives in a folder named by a digest of this package's sources
(under $NUMBA_CACHE_DIR when set, else ``solver/__pycache__``): any change to any solver
file compiles afresh, and unchanged code is reused."""
import hashlib as _hashlib
import os as _os
from pathlib import Path as _Path

import numba as _numba


def _source_digest(here: _Path) -> str:
    """A digest of the solver sources in folder ``here``."""
    return _hashlib.sha1(b"".join(p.read_bytes() for p in sorted(here.glob("*.py")))).hexdigest()[:12]


_here = _Path(__file__).resolve().parent
_numba.config.CACHE_DIR = _os.path.join(_os.environ.get("NUMBA_CACHE_DIR") or str(_here / "__pycache__"),
                                        f"numba-{_source_digest(_here)}")

# the kernels' modules come after the cache folder is set (their decorators read it)
from .scene import Curtain, Numerics, Scene, SceneError, SolitaryWave, VerticalWall  # noqa: E402
from .simulation import Result, SimulationError, __version__, simulate  # noqa: E402
from .waves import exact_solitary_wave, su_mirie_runup  # noqa: E402

__all__ = ["Curtain", "Numerics", "Result", "Scene", "SceneError", "SimulationError", "SolitaryWave", "VerticalWall",
           "__version__", "exact_solitary_wave", "simulate", "su_mirie_runup"]
