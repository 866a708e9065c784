"""Files written whole or not at all: a temporary file beside the target, then ``os.replace``.

A crash (or an exception while writing) leaves the previous file untouched and no temporary file,
so a run directory never holds a half-written model, statistics or state file.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

__all__ = ["atomic_text", "atomic_write"]


def atomic_write(path: str | Path, write: Callable[[Any], None]) -> None:
    """Write a file through ``write(handle)`` into a temporary file beside it, then move it into place.

    Parameters
    ----------
    path
        The file to write (its folder is created if needed).
    write
        Called with the temporary file, open for binary writing.

    Raises
    ------
    BaseException
        Whatever ``write`` raises; the previous file at ``path`` is then untouched and the temporary
        file removed.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        with open(tmp, "wb") as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def atomic_text(path: str | Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` with :func:`atomic_write`."""
    atomic_write(path, lambda handle: handle.write(text.encode("utf-8")))
