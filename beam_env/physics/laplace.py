"""Moved to :mod:`beam_env.physics.reference.laplace`; this module re-exports it (the old import path).

The paper's Laplace-transform route now lives in ``beam_env/physics/reference/laplace.py``.
"""

from .reference.laplace import (
    KINDS,
    METHODS,
    constant_transform,
    cosine_transform,
    frequency_determinant,
    frequency_roots,
    inversion_reach,
    laplace_response,
    laplace_tip_response,
    max_reliable_time,
    paper_accel_transform,
    sine_transform,
    transformed_deflection,
)

__all__ = [
    "KINDS",
    "METHODS",
    "constant_transform",
    "cosine_transform",
    "frequency_determinant",
    "frequency_roots",
    "inversion_reach",
    "laplace_response",
    "laplace_tip_response",
    "max_reliable_time",
    "paper_accel_transform",
    "sine_transform",
    "transformed_deflection",
]
