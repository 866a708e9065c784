"""Checks of scalar settings shared by the policies and the trainers: each names the setting and what
was expected (``ValueError``), and returns the value as the type it stands for."""

from __future__ import annotations

import math
from typing import Any

__all__ = ["nonnegative_number", "positive_int", "positive_number"]


def positive_int(name: str, value: Any) -> int:
    """``value`` if it is an integer >= 1 (not a bool); else ``ValueError`` naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    return value


def nonnegative_number(name: str, value: Any, or_none: bool = False) -> float | None:
    """``value`` as a float if it is a finite number >= 0 (not a bool), or None where ``or_none``
    allows it; else ``ValueError`` naming ``name``."""
    if value is None and or_none:
        return None
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if not (number and math.isfinite(value) and value >= 0):
        raise ValueError(f"{name} must be a finite number >= 0{' or None' if or_none else ''}, got {value!r}")
    return float(value)


def positive_number(name: str, value: Any) -> float:
    """``value`` as a float if it is a finite number > 0 (not a bool); else ``ValueError`` naming ``name``."""
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if not (number and value > 0 and math.isfinite(value)):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return float(value)
