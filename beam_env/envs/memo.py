"""Deprecated: renamed :mod:`beam_env.envs.memory_cache` (the in-process cache); the old path warns
and goes in 0.3.0."""

from beam_env._deprecation import moved_names

from . import memory_cache as _new

__all__ = list(_new.__all__)
__getattr__, __dir__ = moved_names(__name__, {name: _new.__name__ for name in __all__})
