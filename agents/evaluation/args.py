"""Command-line values of evaluate.py and the benchmark studies: seed lists and the output path."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["check_writable", "parse_seeds"]


def parse_seeds(text: str) -> list[int]:
    """A seed list: ``"100-119"`` (inclusive), ``"1,2,5"`` or a mix (``"1-3,10"``).

    Parameters
    ----------
    text
        The list, as given on the command line.

    Returns
    -------
    list of int
        The seeds, in the order given.

    Raises
    ------
    ValueError
        An empty entry, a range A-B with A > B or non-integers, a negative seed, or a seed given twice.
    """
    seeds: list[int] = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            raise ValueError(f"empty entry in the seed list {text!r}")
        if "-" in part[1:]:
            cut = part.index("-", 1)
            a, b = part[:cut], part[cut + 1 :]
            try:
                lo, hi = int(a), int(b)
            except ValueError:
                raise ValueError(f"a seed range must be A-B with integers A <= B, got {part!r}") from None
            if hi < lo:
                raise ValueError(f"a seed range must be A-B with A <= B, got {part!r}")
            seeds.extend(range(lo, hi + 1))
        else:
            try:
                seeds.append(int(part))
            except ValueError:
                raise ValueError(f"a seed must be an integer, got {part!r}") from None
    if any(s < 0 for s in seeds):
        raise ValueError(f"seeds must be >= 0, got {text!r}")
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"the seeds repeat: {text!r}")
    return seeds


def check_writable(path: Path) -> None:
    """Check that a file can be written at ``path`` (before any episode runs).

    Raises
    ------
    ValueError
        ``path`` is a directory, or its folder cannot be made or written, or the file is read-only.
    """
    if path.is_dir():
        raise ValueError(f"{path} is a directory; expected the path of a JSON file")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path.parent, prefix=f".{path.name}.", suffix=".check"):
            pass
    except OSError as e:
        raise ValueError(f"cannot write {path} ({e.strerror or e})") from None
    if path.exists() and not os.access(path, os.W_OK):
        raise ValueError(f"cannot write {path} (permission denied)")
