"""Old import paths kept for a while, with a warning that names the new home and the removal version
(SciPy's way with its deprecated submodules: the names resolve lazily, each access warns)."""

from __future__ import annotations

import importlib
import sys
import warnings
from collections.abc import Callable
from typing import Any

__all__ = ["REMOVAL", "moved_names", "variant_classes"]

REMOVAL = "0.3.0"
"""The release that removes the old paths (this is 0.1.x)."""


def moved_names(old: str, homes: dict[str, str]) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """A module's ``__getattr__`` and ``__dir__`` for names that moved.

    Parameters
    ----------
    old : str
        The old module (its ``__name__``).
    homes : dict of str to str
        Each old name and the module it lives in now, as ``"module"`` or, for a name that changed
        too, ``"module:new_name"``.

    Returns
    -------
    __getattr__, __dir__
        ``__getattr__(name)`` returns the name from its home with a ``DeprecationWarning`` naming the
        new path and :data:`REMOVAL`; other names raise ``AttributeError``.
    """

    def __getattr__(name: str) -> Any:
        home = homes.get(name)
        if home is None:
            raise AttributeError(f"module {old!r} has no attribute {name!r}")
        module, _, new = home.partition(":")
        where = f"import it from {module}" if not new else f"it is {module}.{new}"
        warnings.warn(
            f"{old}.{name} is deprecated and will be removed in beam_env {REMOVAL}; {where}",
            DeprecationWarning,
            stacklevel=2,
        )
        return getattr(importlib.import_module(module), new or name)

    def __dir__() -> list[str]:
        return sorted(homes)

    return __getattr__, __dir__


_VARIANTS: dict[str, type] = {}


def variant_classes(
    old: str, variants: dict[str, tuple[str, str]]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """A module's ``__getattr__`` and ``__dir__`` for env classes that were a registered id's defaults.

    Parameters
    ----------
    old : str
        The module the names were in (its ``__name__``).
    variants : dict of str to (str, str)
        Each old class name and ``("module:Class", env_id)``: the class it subclassed with new
        defaults, and the id whose registered keywords (:data:`beam_env.registration.ENV_KWARGS`)
        those defaults are.

    Returns
    -------
    __getattr__, __dir__
        ``__getattr__(name)`` returns a subclass of the class whose keywords default to the id's (the
        same class object on every access, from any module), with a ``DeprecationWarning`` that
        names ``gym.make`` of the id and :data:`REMOVAL`; other names raise ``AttributeError``.
    """

    def __getattr__(name: str) -> Any:
        if name not in variants:
            raise AttributeError(f"module {old!r} has no attribute {name!r}")
        base_path, env_id = variants[name]
        module, _, class_name = base_path.partition(":")
        warnings.warn(
            f"{old}.{name} is deprecated and will be removed in beam_env {REMOVAL}; use "
            f"gym.make({env_id!r}) (or gym.make_vec), or {class_name}(**beam_env.registration."
            f"env_kwargs({env_id!r}))",
            DeprecationWarning,
            stacklevel=2,
        )
        if name not in _VARIANTS:
            from beam_env.registration import env_kwargs

            base = getattr(importlib.import_module(module), class_name)
            defaults = env_kwargs(env_id)

            def __init__(self: Any, *args: Any, **kwargs: Any) -> None:
                base.__init__(self, *args, **{**defaults, **kwargs})

            doc = (
                f"Deprecated (removed in {REMOVAL}): {base_path.replace(':', '.')} with {env_id}'s keywords."
            )
            _VARIANTS[name] = type(
                name,
                (base,),
                {"__init__": __init__, "__module__": module, "__qualname__": name, "__doc__": doc},
            )
        return _VARIANTS[name]

    def __dir__() -> list[str]:  # the module's own names and the deprecated ones
        return sorted(set(vars(sys.modules[old])) | set(variants))

    return __getattr__, __dir__
