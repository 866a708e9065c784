"""The engine's state as a value: :class:`BatchState`, what ``BeamBatch.get_state`` returns, and its check.

A :class:`BatchState` is frozen (its fields cannot be rebound; ``dataclasses.replace`` makes a new
one) and reads as the mapping it has always been (``state["x0"]``, ``state.items()``), so the
planners' code that indexes it by name keeps working; a plain dict of the same fields (a state
saved by an older version, a planner's repeated state) is accepted wherever a state is.
:func:`check_state` says whether a state fits a batch, naming the field that does not.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .config import BeamConfig
from .episode_draw import Episode
from .uncertainty import Plant

__all__ = ["ENGINE_ARRAYS", "LOOP_ARRAYS", "BatchState", "check_state"]

ENGINE_ARRAYS: tuple[str, ...] = (
    "q",
    "qdot",
    "idx",
    "x0",
    "x0_dot",
    "x0_command",
    "steps",
    "group",
    "next_event",
    "events_done",
    "chunk",
    "accel_nodes",
    "theta_ddot_nodes",
    "theta_dot_nodes",
    "end_arm",
    "preview_table",
    "tip",
    "tip_velocity",
    "tip_static",
    "coriolis_load",
    "energy",
    "projection_energy",
    "accel",
    "arm",
    "theta_ddot",
    "effort",
)
"""The per-beam arrays of every batch (``theta_dot_nodes`` and ``preview_table`` may be None)."""

LOOP_ARRAYS: tuple[str, ...] = (
    "sensed",
    "command_queue",
    "sensor_noise_table",
    "encoder_prev",
    "command_history",
)
"""The arrays of a batch with sensors or latency (:class:`~.loop.ControlLoop`)."""


@dataclasses.dataclass(frozen=True, eq=False, repr=False)
class BatchState(Mapping[str, Any]):
    """Everything that changes in an episode, for N beams (see ``BeamBatch`` for each array's meaning).

    Arrays have leading axis N. ``episodes`` holds each beam's draw (None before its first reset),
    ``config`` the settings the state belongs to. The loop's arrays are None for a config without
    sensors or latency (and are then not among the mapping's keys).
    """

    q: NDArray[np.float64]
    qdot: NDArray[np.float64]
    idx: NDArray[np.int64]
    x0: NDArray[np.float64]
    x0_dot: NDArray[np.float64]
    x0_command: NDArray[np.float64]
    steps: NDArray[np.int64]
    group: NDArray[np.int64]
    next_event: NDArray[np.int64]
    events_done: NDArray[np.int64]
    chunk: NDArray[np.int64]
    accel_nodes: NDArray[np.float64]
    theta_ddot_nodes: NDArray[np.float64]
    theta_dot_nodes: NDArray[np.float64] | None
    end_arm: NDArray[np.float64]
    preview_table: NDArray[np.float64] | None
    tip: NDArray[np.float64]
    tip_velocity: NDArray[np.float64]
    tip_static: NDArray[np.float64]
    coriolis_load: NDArray[np.float64]
    energy: NDArray[np.float64]
    projection_energy: NDArray[np.float64]
    accel: NDArray[np.float64]
    arm: NDArray[np.float64]
    theta_ddot: NDArray[np.float64]
    effort: NDArray[np.float64]
    episodes: tuple[Episode | None, ...]
    config: BeamConfig
    sensed: NDArray[np.float64] | None = None
    command_queue: NDArray[np.float64] | None = None
    sensor_noise_table: NDArray[np.float64] | None = None
    encoder_prev: NDArray[np.float64] | None = None
    command_history: NDArray[np.float64] | None = None

    def __repr__(self) -> str:  # the arrays summarized: a state holds every node's loads
        return (
            f"BatchState(n={self.n}, steps={self.steps.tolist()}, x0={self.x0.tolist()}, "
            f"loop={self.has_loop}, config={type(self.config).__name__}(...))"
        )

    @property
    def n(self) -> int:
        """The number of beams."""
        return len(self.episodes)

    @property
    def has_loop(self) -> bool:
        """Whether the state holds a control loop's arrays."""
        return self.sensed is not None

    def array_names(self) -> tuple[str, ...]:
        """The names of the state's per-beam arrays (the loop's too if it has them)."""
        return ENGINE_ARRAYS + LOOP_ARRAYS if self.has_loop else ENGINE_ARRAYS

    # the mapping view: what get_state's dict had (compared and hashed as an object: it holds arrays)
    __eq__ = object.__eq__
    __hash__ = object.__hash__

    def __getitem__(self, key: str) -> Any:
        if key in self._keys():
            return getattr(self, key)
        raise KeyError(key)

    def __iter__(self) -> Iterator[str]:
        return iter(self._keys())

    def __len__(self) -> int:
        return len(self._keys())

    def _keys(self) -> tuple[str, ...]:
        return (*self.array_names(), "episodes", "config")


def check_state(batch: Any, state: Any, where: str = "state") -> None:
    """Check that a state fits ``batch`` (nothing is changed).

    Checks that every field is there with the shape, kind and range of the batch's, that the
    episodes are the batch's scenario's draws, and that the state was taken from a batch of this
    config (``state["config"]``: the same keywords, so the same grid, bounds and scenario).

    Parameters
    ----------
    batch : BeamBatch
        The batch the state is for.
    state : Any
        A :class:`BatchState` or a mapping of its fields.
    where : str, optional
        The state's name in the messages.

    Raises
    ------
    ValueError
        Naming the field of ``state`` that does not fit.
    """
    if not isinstance(state, Mapping):
        raise ValueError(f"{where} must be the state get_state() returns, got {type(state).__name__}")
    names = batch.state_array_names
    missing = [k for k in (*names, "episodes", "config") if k not in state]
    if missing:
        raise ValueError(f"{where} lacks the fields {missing} (expected a state from get_state())")
    config, cfg = state["config"], batch.cfg
    if config is not cfg and config != cfg:
        if isinstance(config, BeamConfig):
            diff = [
                f.name
                for f in dataclasses.fields(BeamConfig)
                if getattr(config, f.name) != getattr(cfg, f.name)
            ]
            why = f"made with other keywords (they differ in {diff})"
        else:
            why = f"expected a BeamConfig, got {type(config).__name__}"
        raise ValueError(f"{where}['config']: the state belongs to another env: {why}")
    c, n = cfg, batch.n
    for name in names:
        value, current = state[name], getattr(batch, name)
        field = f"{where}[{name!r}]"
        if current is None:
            if value is not None:
                raise ValueError(f"{field} must be None for this env, got {type(value).__name__}")
            continue
        if not isinstance(value, np.ndarray) or value.shape != current.shape:
            got = value.shape if isinstance(value, np.ndarray) else type(value).__name__
            raise ValueError(f"{field} must be an array of shape {current.shape}, got {got}")
        if current.dtype.kind in "iu":  # the kind of the batch's own array
            if value.dtype.kind not in "iu":
                raise ValueError(f"{field} must be an integer array, got dtype {value.dtype}")
        elif value.dtype.kind != "f" or (
            not math.isfinite(value.sum()) and not np.isfinite(value).all()  # one reduction if finite
        ):
            raise ValueError(f"{field} must be a finite float array, got dtype {value.dtype}")
    lo, hi = c.x0_bounds
    last_chunk = (c.n_steps - 1) // batch.chunk_steps
    cell = batch.table.spacing
    for name, low, high in (
        ("idx", 0, batch.grid.last),
        ("steps", 0, c.n_steps),
        ("group", 0, len(batch.steppers) - 1),
        ("chunk", 0, last_chunk),
        ("x0", lo - cell, hi + cell),
        ("x0_command", lo, hi),
    ):
        value = state[name]
        inside = low <= value.item() <= high if n == 1 else value.min() >= low and value.max() <= high
        if not inside:
            raise ValueError(f"{where}[{name!r}] must lie in [{low!r}, {high!r}], got {value!r}")
    episodes = state["episodes"]
    if not isinstance(episodes, (list, tuple)) or len(episodes) != n:
        raise ValueError(f"{where}['episodes'] must be a list of {n} episodes, got {episodes!r:.80}")
    checked: set[int] = set()  # a planner's copies share their episode: check each object once
    r = batch.randomization
    for i, ep in enumerate(episodes):
        if ep is None:
            if state["steps"][i] != 0:
                raise ValueError(f"{where}['episodes'][{i}] is None but the beam has taken steps")
            continue
        if id(ep) not in checked:
            if not isinstance(ep, Episode):
                raise ValueError(f"{where}['episodes'][{i}] must be an Episode, got {type(ep).__name__}")
            g = ep.payload_index
            if not (
                isinstance(g, (int, np.integer))
                and 0 <= g < len(batch.payloads)
                and batch.payloads[g] == ep.tip_mass
            ):
                raise ValueError(
                    f"{where}['episodes'][{i}] is not a draw of this env's scenario (payload "
                    f"{ep.tip_mass!r} kg at index {g!r}; this env's payloads are {list(batch.payloads)})"
                )
            if r is not None and not _plant_fits(r, ep.plant):
                raise ValueError(
                    f"{where}['episodes'][{i}].plant is not a draw of this env's randomize ranges"
                )
            checked.add(id(ep))
        if r is not None and ep.payload_events == ():
            if int(state["group"][i]) != batch.plant_group_index(ep):
                raise ValueError(f"{where}['group'][{i}] does not match the plant of its episode")


def _plant_fits(r: Any, plant: Any) -> bool:
    """Whether ``plant`` is one of the randomization ``r``'s plants."""
    if not isinstance(plant, Plant):
        return False
    lv = plant.levels
    if len(lv) != 3 or any(
        not (isinstance(k, (int, np.integer)) and 0 <= k < n) for k, n in zip(lv, r.shape, strict=True)
    ):
        return False
    return (plant.ei_scale, plant.damping_scale, plant.payload_scale) == tuple(
        float(r.grid(name)[k]) for name, k in zip(("ei", "damping", "payload"), lv, strict=True)
    )
