"""Moved to :mod:`beam_env.physics.reference.laplace`; this module re-exports it (the old import path).

The paper's Laplace-transform route now lives in ``beam_env/physics/reference/laplace.py``.
"""

from .reference.laplace import *  # noqa: F403
from .reference.laplace import __all__ as __all__
