"""The mode tables and steppers of a batch's plants, cached: each payload's nominal plant and the
randomized plants (EI and damping scaled, :mod:`.uncertainty`).

Each builder is cached in-process, bounded in bytes (:mod:`.memory_cache`); the mode tables also cache on
disk (:class:`~beam_env.physics.table.ModeTable`). The randomized plants of one payload have its
modes, so their steppers share the nominal stepper's move products (``TabulatedStepper(like=)``).
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Hashable, Sequence

import numpy as np
from numpy.typing import NDArray

from beam_env.physics import BeamParams, PhysicsOptions
from beam_env.physics.stacked import StackedStepper
from beam_env.physics.table import ModeTable, TabulatedStepper

from .memory_cache import bounded_cache, on_clear

__all__ = [
    "MAX_PLANT_STACKS", "build_table", "payload_static_state", "plant_stack", "plant_stepper", "plant_table",
    "stacked", "stepper",
]  # fmt: skip


@bounded_cache
def build_table(
    params: BeamParams, kind: str, x0_bounds: tuple[float, float], n_modes: int, n_grid: int
) -> ModeTable:
    """The mode table of one model and payload.

    Cached in-process (bounded in bytes, :mod:`.memory_cache`); :class:`~beam_env.physics.table.ModeTable`
    also caches on disk.

    Parameters
    ----------
    params : BeamParams
        The beam, with the payload in ``tip_mass``.
    kind : str
        ``"support"`` or ``"mass"``.
    x0_bounds : tuple of float
        The range of the grid, m.
    n_modes, n_grid : int
        Modes kept and grid points.

    Returns
    -------
    ModeTable
    """
    return ModeTable.build(params, kind, x0_range=x0_bounds, n_modes=n_modes, n_grid=n_grid)


@bounded_cache
def stepper(
    params: BeamParams,
    kind: str,
    x0_bounds: tuple[float, float],
    n_modes: int,
    n_grid: int,
    h: float,
    options: PhysicsOptions,
) -> TabulatedStepper:
    """The stepper (substep ``h``, s) of :func:`build_table`'s table."""
    return TabulatedStepper(build_table(params, kind, x0_bounds, n_modes, n_grid), h, options=options)


@bounded_cache
def stacked(steppers: tuple[TabulatedStepper, ...]) -> StackedStepper:
    """The payloads' steppers stacked, so that beams of mixed payloads step as one gather."""
    return StackedStepper(steppers)


MAX_PLANT_STACKS = 2
"""How many randomized configs' plant stacks (:func:`plant_stack`) a process keeps."""

_plant_stacks: OrderedDict[Hashable, StackedStepper] = OrderedDict()
_plant_stacks_lock = threading.Lock()


def plant_stack(key: Hashable, families: Sequence[int], like: TabulatedStepper) -> StackedStepper:
    """The stack of a randomized config's plants (its slots the plant groups, filled as they appear),
    shared by every batch of that config in this process.

    An ES generation, a DAgger round or an evaluation makes a new vector env of the same config
    each time: with the stack shared, each of the up to 225 plants is built and copied into it once
    per process, not once per env. The :data:`MAX_PLANT_STACKS` most recently used configs' stacks
    are kept (a stack holds about 5 MB per filled plant); :func:`~.memory_cache.clear_memory_cache`
    drops them.

    Parameters
    ----------
    key : hashable
        What the plants' steppers depend on (the payloads' nominal beams, grid, h, options and the
        randomization).
    families, like
        As :class:`~beam_env.physics.stacked.StackedStepper`'s.
    """
    with _plant_stacks_lock:
        stack = _plant_stacks.get(key)
        if stack is None:
            stack = StackedStepper([None] * len(families), families, like=like)
            _plant_stacks[key] = stack
        _plant_stacks.move_to_end(key)
        while len(_plant_stacks) > MAX_PLANT_STACKS:
            _plant_stacks.popitem(last=False)
    return stack


def _clear_plant_stacks() -> None:
    with _plant_stacks_lock:
        _plant_stacks.clear()


on_clear(_clear_plant_stacks)


@bounded_cache
def plant_table(
    params: BeamParams,
    kind: str,
    x0_bounds: tuple[float, float],
    n_modes: int,
    n_grid: int,
    ei_scale: float,
    damping_ratio: float,
) -> ModeTable:
    """The mode table of a randomized plant: ``params``' table (its payload, nominal EI) with EI times
    ``ei_scale`` and the damping ratio ``damping_ratio`` (:meth:`ModeTable.with_stiffness`, exact)."""
    base = build_table(params, kind, x0_bounds, n_modes, n_grid)
    true = params.replace(youngs_modulus=params.youngs_modulus * ei_scale, damping_ratio=damping_ratio)
    return base if true == params else base.with_stiffness(true)


@bounded_cache
def plant_stepper(
    params: BeamParams,
    kind: str,
    x0_bounds: tuple[float, float],
    n_modes: int,
    n_grid: int,
    ei_scale: float,
    damping_ratio: float,
    h: float,
    options: PhysicsOptions,
) -> TabulatedStepper:
    """The stepper (substep ``h``, s) of :func:`plant_table`'s table."""
    table = plant_table(params, kind, x0_bounds, n_modes, n_grid, ei_scale, damping_ratio)
    # the plants of one payload have the same modes: they share the move products of its nominal stepper
    like = stepper(params, kind, x0_bounds, n_modes, n_grid, h, options)
    return TabulatedStepper(table, h, options=options, like=like)


def payload_static_state(
    stepper: TabulatedStepper, index: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Eq 99 made admissible at grid point ``index``, in the stepper's modes (cached on the stepper,
    so the cache is freed with it)."""
    cache = stepper.__dict__.setdefault("_payload_static_cache", {})
    if index not in cache:
        q, qdot = stepper.initial_modal_state(np.array([index]), "payload-static")
        q.setflags(write=False)
        qdot.setflags(write=False)
        cache[index] = (q[0], qdot[0])
    return cache[index]
