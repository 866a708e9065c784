"""Old import paths kept for a while, with a warning that names the new home and the removal version
(SciPy's way with its deprecated submodules: the names resolve lazily, each access warns)."""

from __future__ import annotations

import importlib
import warnings
from collections.abc import Callable
from typing import Any

__all__ = ["REMOVAL", "moved_names"]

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
