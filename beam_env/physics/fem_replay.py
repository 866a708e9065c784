"""Moved to :mod:`beam_env.physics.reference.fem_replay`; this module re-exports it (the old import path).

The FEM replay of environment trajectories now lives in ``beam_env/physics/reference/fem_replay.py``.
"""

from .reference.fem_replay import *  # noqa: F403
from .reference.fem_replay import __all__ as __all__
from .reference.fem_replay import _engine as _engine  # private, but imported by old benchmarks and tests
