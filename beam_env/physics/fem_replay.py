"""Deprecated: moved to :mod:`beam_env.physics.reference.fem_replay`; the old path warns and goes in 0.3.0.

Import from ``beam_env.physics.reference.fem_replay``; every name accessed here is that module's, with a
``DeprecationWarning``.
"""

from beam_env._deprecation import moved_names

from .reference import fem_replay as _new

__all__ = list(_new.__all__)
__getattr__, __dir__ = moved_names(__name__, {name: _new.__name__ for name in __all__})
