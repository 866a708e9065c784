"""Moved to :mod:`beam_env.physics.reference.fem`; this module re-exports it (the old import path).

The finite-element reference model now lives in ``beam_env/physics/reference/fem.py``.
"""

from .reference.fem import *  # noqa: F403
from .reference.fem import KINDS as KINDS  # public, not in __all__
from .reference.fem import __all__ as __all__
