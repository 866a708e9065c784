"""The mode tables and steppers of a batch's plants, cached: each payload's nominal plant and the
randomized plants (EI and damping scaled, :mod:`.uncertainty`).

Each builder is cached in-process, bounded in bytes (:mod:`.memory_cache`); the mode tables also cache on
disk (:class:`~beam_env.physics.table.ModeTable`). The randomized plants of one payload have its
modes, so their steppers share the nominal stepper's move products (``TabulatedStepper(like=)``).
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from collections.abc import Hashable, Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from beam_env.physics import BeamParams, PhysicsOptions
from beam_env.physics.stacked import StackedStepper
from beam_env.physics.table import ModeTable, TabulatedStepper

from .memory_cache import bounded_cache, on_clear

if TYPE_CHECKING:
    from .episode_draw import Episode
    from .uncertainty import Randomization

__all__ = [
    "PlantGroups",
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
    max_speed: float | None = None,
) -> TabulatedStepper:
    """The stepper (substep ``h``, s) of :func:`build_table`'s table (``max_speed``, m/s: the
    moving-support option's)."""
    table = build_table(params, kind, x0_bounds, n_modes, n_grid)
    return TabulatedStepper(table, h, options=options, max_speed=max_speed)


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
    are kept (a stack holds about 5 MB per filled plant, 18 MB with the moving-support option);
    :func:`~.memory_cache.clear_memory_cache` drops them.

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
    max_speed: float | None = None,
) -> TabulatedStepper:
    """The stepper (substep ``h``, s) of :func:`plant_table`'s table (``max_speed`` as :func:`stepper`'s)."""
    table = plant_table(params, kind, x0_bounds, n_modes, n_grid, ei_scale, damping_ratio)
    # the plants of one payload have the same modes: they share the move products of its nominal stepper
    like = stepper(params, kind, x0_bounds, n_modes, n_grid, h, options, max_speed)
    return TabulatedStepper(table, h, options=options, like=like, max_speed=max_speed)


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


class PlantGroups:
    """The randomized plants of a :class:`~.engine.BeamBatch` (its base class): one group per (nominal
    payload, EI level, damping level, payload level), each with its table and stepper built on first
    use, shared through the config's :func:`plant_stack`.

    It reads and sets the batch's own attributes (``cfg``, ``payloads``, ``randomization``,
    ``stack``, ``group``, ``steppers``, ``tables``); it is here, beside the cached builders it calls,
    to keep the engine's module to the step.
    """

    def _plant_groups(self, r: Randomization) -> None:
        """One group per (nominal payload, EI level, damping level, payload level), built on first use."""
        c = self.cfg
        self._plant_shape = shape = (len(self.payloads), *r.shape)
        total = math.prod(shape)
        p_i, e_i, d_i, m_i = np.unravel_index(np.arange(total), shape)
        self.group_nominal_payload = self._payload_masses[p_i]
        self.group_payload = self._payload_masses[p_i] * r.grid("payload")[m_i]
        self.group_ei = r.grid("ei")[e_i]
        self.group_damping = c.params.damping_ratio * r.grid("damping")[d_i]
        self.group_params = [None] * total  # type: ignore[list-item]
        self.tables = [None] * total  # type: ignore[list-item]
        self.steppers = [None] * total  # type: ignore[list-item]
        self._built: set[int] = set()  # the groups whose stepper this batch holds
        # the plants of one true payload have its modes (EI and damping do not change them)
        self._plant_family = np.unique(self.group_payload, return_inverse=True)[1]

    def group_of(self, ep: Episode) -> int:
        """The group (stepper index) of an episode's plant at its start, its stepper built if new."""
        if self.randomization is None:
            return ep.initial_index
        g = self.plant_group_index(ep)
        self.ensure_group(g)
        return g

    def plant_group_index(self, ep: Episode) -> int:
        """The group of a randomized episode's plant at its start (nothing built)."""
        return int(np.ravel_multi_index((ep.initial_index, *ep.plant.levels), self._plant_shape))  # type: ignore[union-attr]

    def ensure_group(self, g: int) -> None:
        """Build group g's table and stepper if they are not yet (randomized plants are built on
        first use; a no-op for the nominal groups, which exist from the start)."""
        if self.steppers[g] is not None:
            return
        if self.stack is not None and self.stack.steppers[g] is not None:  # built by a batch before
            st = self.stack.steppers[g]
            self.steppers[g], self.tables[g], self.group_params[g] = st, st.table, st.table.params
            self._built.add(g)
            return
        c = self.cfg
        base = c.params.replace(tip_mass=float(self.group_payload[g]))  # nominal EI and damping
        ei, zeta = float(self.group_ei[g]), float(self.group_damping[g])  # type: ignore[index]
        key = (base, c.kind, c.x0_bounds, c.n_modes, c.n_grid, ei, zeta)
        self.tables[g] = plant_table(*key)
        self.steppers[g] = plant_stepper(*key, c.h, c.options, self.transport_speed)
        self.group_params[g] = self.tables[g].params
        self._built.add(g)
        if self.stack is not None:
            self.stack.fill(g, self.steppers[g])

    def _regroup(self) -> None:
        """Index the beams by group (which stepper each steps on)."""
        if self.randomization is not None:  # many possible groups, few present
            present = np.unique(self.group)
            self._groups = [(int(g), np.flatnonzero(self.group == g)) for g in present]
            if self.stack is None:
                # hold only the plants of the present episodes (a single env would otherwise keep
                # every plant it met, up to 225 of about 9 MB); the in-process cache, bounded in bytes
                # (memory_cache), keeps the recent ones for the episodes that draw them again
                for g in self._built - set(present.tolist()):
                    self.steppers[g] = self.tables[g] = None  # type: ignore[call-overload]
                self._built &= set(present.tolist())
            return
        self._groups = [(g, np.flatnonzero(self.group == g)) for g in range(len(self.payloads))]
        self._groups = [(g, sel) for g, sel in self._groups if sel.size]
