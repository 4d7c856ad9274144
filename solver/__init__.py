"""Compact numba ISPH solver after Shao (J. Hydraulic Research): solitary waves in a flume,
against a vertical wall or a curtain breakwater. Knows nothing of studies or files."""
from .scene import Curtain, Numerics, Scene, SceneError, SolitaryWave, VerticalWall
from .simulation import Result, SimulationError, __version__, simulate
from .waves import exact_solitary_wave, su_mirie_runup

__all__ = ["Curtain", "Numerics", "Result", "Scene", "SceneError", "SimulationError", "SolitaryWave", "VerticalWall",
           "__version__", "exact_solitary_wave", "simulate", "su_mirie_runup"]
