"""The in-process cache of the envs' physics (mode tables, steppers), bounded in bytes.

Every function decorated with :func:`bounded_cache` shares one least-recently-used store whose values
count by the bytes of the numpy arrays they hold (one level into their attributes: a stepper counts
its matrices and its table). When the store holds more than ``$BEAM_ENV_MEMORY_CACHE_MB`` (default
:data:`DEFAULT_MEMORY_CACHE_MB`), the least recently used values are dropped: an env that still uses
one keeps it alive, and a closed env's physics is freed once newer setups push it out.
:func:`clear_memory_cache` drops everything.
"""

from __future__ import annotations

import functools
import threading
from collections import OrderedDict
from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np

from beam_env.physics.table import megabytes_from_env

__all__ = ["DEFAULT_MEMORY_CACHE_MB", "bounded_cache", "cache_bytes", "clear_memory_cache", "nbytes_of"]

DEFAULT_MEMORY_CACHE_MB = 256.0
"""Default bound of the in-process cache, MB (``$BEAM_ENV_MEMORY_CACHE_MB`` overrides it)."""

F = TypeVar("F", bound=Callable[..., Any])

_store: OrderedDict[tuple[Any, ...], tuple[Any, int]] = OrderedDict()
_lock = threading.RLock()
_total = 0


def memory_limit() -> float:
    """The bound in bytes.

    Raises
    ------
    ValueError
        Naming ``BEAM_ENV_MEMORY_CACHE_MB``, if it is not a number >= 0.
    """
    return megabytes_from_env("BEAM_ENV_MEMORY_CACHE_MB", DEFAULT_MEMORY_CACHE_MB)


def nbytes_of(value: Any) -> int:
    """Bytes of the numpy arrays ``value`` holds: itself, its attributes, and theirs (each array once)."""
    seen: set[int] = set()
    total = 0

    def visit(obj: Any, depth: int) -> None:
        nonlocal total
        if id(obj) in seen:
            return
        seen.add(id(obj))
        if isinstance(obj, np.ndarray):
            total += obj.nbytes
            return
        if depth == 0:
            return
        if isinstance(obj, (list, tuple)):
            for item in obj:
                visit(item, depth - 1)
            return
        attrs = getattr(obj, "__dict__", None)
        if attrs is not None:
            for item in attrs.values():
                visit(item, depth - 1)

    visit(value, 3)
    return total


def cache_bytes() -> int:
    """Bytes the store holds now."""
    return _total


_clear_hooks: list[Callable[[], None]] = []


def on_clear(hook: Callable[[], None]) -> None:
    """Have :func:`clear_memory_cache` call ``hook`` too (a cache kept outside the store)."""
    _clear_hooks.append(hook)


def clear_memory_cache() -> None:
    """Drop every cached value (and those of the caches registered with :func:`on_clear`)."""
    global _total
    with _lock:
        _store.clear()
        _total = 0
    for hook in _clear_hooks:
        hook()


def _evict(limit: float) -> None:
    global _total
    while _total > limit and len(_store) > 1:
        _, (_, size) = _store.popitem(last=False)
        _total -= size


def bounded_cache(fn: F) -> F:
    """Memoize ``fn`` (hashable arguments) in the shared store bounded in bytes.

    Parameters
    ----------
    fn : callable
        The function to memoize; its arguments must be hashable.

    Returns
    -------
    callable
        The memoized function, with a ``cache_clear()`` that drops its values from the store.
    """
    name = f"{fn.__module__}.{fn.__qualname__}"

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        global _total
        key = (name, args, tuple(sorted(kwargs.items())))
        with _lock:
            hit = _store.get(key)
            if hit is not None:
                _store.move_to_end(key)
                return hit[0]
        value = fn(*args, **kwargs)
        size = nbytes_of(value)
        with _lock:
            if key not in _store:
                _store[key] = (value, size)
                _total += size
                _evict(memory_limit())
        return value

    def cache_clear() -> None:
        global _total
        with _lock:
            for key in [k for k in _store if k[0] == name]:
                _total -= _store.pop(key)[1]

    wrapper.cache_clear = cache_clear  # type: ignore[attr-defined]
    return wrapper  # type: ignore[return-value]
