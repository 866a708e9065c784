"""The analytic beam and linkage solver (numpy and scipy only; no gymnasium).

Public API::

    from beam_env.physics import BeamParams, BeamModel
    p = BeamParams.paper()               # Eq 94 in SI units
    bm = BeamModel(p, kind="support")    # model 1; kind="mass" is model 2
    bm.natural_frequencies(x0, n)        # rad/s, exact
    bm.static_deflection(x0, x, accel=9.81, theta_ddot=0.0)

Modules: :mod:`.params` (parameters and :class:`PhysicsOptions`), :mod:`.modes`, :mod:`.modal_step`,
:mod:`.model` (the exact solver), :mod:`.table` (the environments' fast path), :mod:`.linkage`. The
reference solvers used by tests and benchmarks live in :mod:`beam_env.physics.reference` and are not
imported here (docs/physics.md, "Layout").
"""

from .model import BeamModel, BeamState, Excitation, StepInfo
from .modes import KINDS, ModeSet, natural_frequencies, static_deflection, x0_limits
from .params import BeamParams, PhysicsOptions

__all__ = [
    "KINDS",
    "BeamModel",
    "BeamParams",
    "BeamState",
    "Excitation",
    "ModeSet",
    "PhysicsOptions",
    "StepInfo",
    "natural_frequencies",
    "static_deflection",
    "x0_limits",
]
