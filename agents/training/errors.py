"""The error of a bad command line or config."""

from __future__ import annotations

__all__ = ["UsageError"]


class UsageError(Exception):
    """A bad command line or config: ``train.py`` prints it without a traceback (exit code 2)."""
