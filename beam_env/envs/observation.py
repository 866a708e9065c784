"""The state observation's entries: one table (:data:`STATE_ENTRIES`) that the names, the scaling,
the bounds, the batch's readout and the env docstrings' tables all come from.

An entry reads one batch array (``source``, a column of it if ``column`` is set), and its observed
value is ``raw * scale + offset`` with the scale and offset computed from the config's reference
scales (:class:`References`), clipped to the space's bounds (``[-1, 1]`` where ``bounded``, else
``+-OBS_BOUND``; ``time_left`` is in ``[0, 1]``). The optional entries (the modal state, the tip
vibration, the preview) follow the state entries (:meth:`ObservationScaling.build`); the -v1 loop's
instrument entries replace the first two (:mod:`.loop`). A new state entry is one row here; a new
optional group is a keyword of :class:`~.config.BeamConfig` and one row of :data:`OPTIONAL_ENTRIES`
(its names, scale, readout and docstring rows).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from beam_env.physics.params import STANDARD_GRAVITY

__all__ = [
    "STATE_ENTRIES",
    "STATE_SOURCES",
    "OPTIONAL_ENTRIES",
    "ObservationScaling",
    "OptionalEntry",
    "References",
    "StateEntry",
    "observation_table",
    "optional_entries",
    "raw_observation",
]


@dataclasses.dataclass(frozen=True)
class References:
    """The reference scales of a config's observation (SI units).

    Attributes
    ----------
    y_ref : float
        The tip deflection scale, m (the plain cantilever's static tip deflection).
    v_ref : float
        ``sqrt(g y_ref)``, m/s.
    low, range : float
        ``x0_bounds[0]`` and ``x0_bounds[1] - x0_bounds[0]``, m.
    speed : float
        ``actuator_speed``, m/s.
    theta_dot_ref, theta_ddot_ref : float
        ``sqrt(g / l)`` (rad/s) and ``g / l`` (rad/s^2).
    n_steps : int
        The horizon, control steps.
    q_ref : float
        The modal state's scale, ``y_ref M^0.5`` (m kg^0.5; M the beam's mass plus the largest
        payload, plus the block for model 2).
    """

    y_ref: float
    v_ref: float
    low: float
    range: float
    speed: float
    theta_dot_ref: float
    theta_ddot_ref: float
    n_steps: int
    q_ref: float

    @classmethod
    def of(cls, config: Any, payloads: tuple[float, ...]) -> References:
        """The references of ``config`` (a BeamConfig) whose scenario draws the payloads ``payloads`` (kg)."""
        c = config
        lo, hi = c.x0_bounds
        g_over_l = STANDARD_GRAVITY / c.params.length
        total_mass = c.params.mass_per_length * c.params.length + max(payloads)
        if c.kind == "mass":
            total_mass += c.params.block_mass
        return cls(
            y_ref=c.y_ref,
            v_ref=math.sqrt(STANDARD_GRAVITY * c.y_ref),
            low=lo,
            range=hi - lo,
            speed=c.actuator_speed,
            theta_dot_ref=math.sqrt(g_over_l),
            theta_ddot_ref=g_over_l,
            n_steps=c.n_steps,
            q_ref=c.y_ref * math.sqrt(total_mass),
        )


def _zero(r: References) -> float:
    return 0.0


@dataclasses.dataclass(frozen=True)
class StateEntry:
    """One entry of the state observation.

    Attributes
    ----------
    name : str
        The entry's name (``BeamConfig.observation_names``).
    source, column : str, int or None
        The batch array it reads (``BeamBatch.<source>``, shape (N,), or its ``column``).
    bounded : bool
        Whether the entry has a natural bound (its space is [-1, 1]; else +-OBS_BOUND).
    scale, offset : callable
        ``References -> float``: observed = raw * scale + offset.
    what, unit, scaled_as : str
        The docstring table's columns (``{part}`` is the support or the block).
    """

    name: str
    source: str
    column: int | None
    bounded: bool
    scale: Callable[[References], float]
    offset: Callable[[References], float]
    what: str
    unit: str
    scaled_as: str


STATE_ENTRIES: tuple[StateEntry, ...] = (
    StateEntry("tip_deflection", "tip", None, False, lambda r: 1.0 / r.y_ref, _zero,
               "tip deflection y(l), with the static correction", "m", "y / y_ref"),
    StateEntry("tip_velocity", "tip_velocity", None, False, lambda r: 1.0 / r.v_ref, _zero,
               "tip velocity (of the kept modes)", "m/s", "v / v_ref"),
    StateEntry("x0", "x0", None, True, lambda r: 2.0 / r.range, lambda r: -2.0 * r.low / r.range - 1.0,
               "x0, the achieved position of the {part}", "m", "2 (x0 - low) / (high - low) - 1"),
    StateEntry("x0_dot", "x0_dot", None, True, lambda r: 1.0 / r.speed, _zero,
               "x0_dot, the actuator's velocity", "m/s", "x0_dot / actuator_speed"),
    StateEntry("cos_theta", "arm", 2, True, lambda r: 1.0, _zero,
               "cos(theta), arm angle theta (Eq 6)", "-", "-"),
    StateEntry("sin_theta", "arm", 3, True, lambda r: 1.0, _zero, "sin(theta)", "-", "-"),
    StateEntry("theta_dot", "arm", 1, False, lambda r: 1.0 / r.theta_dot_ref, _zero,
               "theta_dot", "rad/s", "theta_dot / sqrt(g / l)"),
    StateEntry("theta_ddot", "theta_ddot", None, False, lambda r: 1.0 / r.theta_ddot_ref, _zero,
               "theta_ddot (Eq 9)", "rad/s^2", "theta_ddot / (g / l)"),
    StateEntry("time_left", "steps", None, True, lambda r: -1.0 / r.n_steps, lambda r: 1.0,
               "time left in the episode", "-", "1 - t / horizon"),
)  # fmt: skip
"""The state observation's entries, in order (:data:`~.config.OBS_NAMES` are their names)."""

TIME_LEFT = 8
"""The index of ``time_left`` (its space is [0, 1])."""

STATE_SOURCES: tuple[tuple[str, int | None], ...] = tuple((e.source, e.column) for e in STATE_ENTRIES)
"""Each state entry's batch array and column (None: the whole array): what the readouts read."""


@dataclasses.dataclass(frozen=True)
class OptionalEntry:
    """A group of observation entries that a keyword of the config appends (after the state entries).

    Attributes
    ----------
    keyword : str
        The :class:`~.config.BeamConfig` field that turns it on (truthy: on).
    names : callable
        ``config -> tuple[str, ...]``: the entries' names, in order.
    scale : callable
        ``(config, References) -> list[float]``: observed = raw * scale (no offset), one per name.
    read : callable
        ``(batch, pick, rows) -> ndarray (N, len(names))``: the raw values of the beams ``rows`` of a
        ``BeamBatch`` (``pick(a)`` selects them from a per-beam array ``a``).
    rows : tuple of (index, what, unit, scaled as)
        The docstring table's rows.
    """

    keyword: str
    names: Callable[[Any], tuple[str, ...]]
    scale: Callable[[Any, References], list[float]]
    read: Callable[[Any, Callable[[Any], Any], NDArray[np.int64]], Any]
    rows: tuple[tuple[str, str, str, str], ...]


def _modes_scale(c: Any, r: References) -> list[float]:
    return [1.0 / r.q_ref] * c.n_modes + [1.0 / (r.q_ref * math.sqrt(STANDARD_GRAVITY / c.y_ref))] * c.n_modes


def _preview_scale(c: Any, r: References) -> list[float]:
    return [1.0 / r.theta_ddot_ref] * c.preview + [1.0 / (c.params.mass_per_length * c.params.length)]


def _read_preview(b: Any, pick: Callable[[Any], Any], rows: NDArray[np.int64]) -> NDArray[np.float64]:
    plan = b.preview_table[rows, pick(b.steps)]
    return np.concatenate([plan, b.group_nominal_payload[pick(b.group)][:, None]], axis=1)


OPTIONAL_ENTRIES: tuple[OptionalEntry, ...] = (
    OptionalEntry(
        "observe_modes",
        lambda c: tuple(f"{v}_{k + 1}" for v in ("q", "qdot") for k in range(c.n_modes)),
        _modes_scale,
        lambda b, pick, rows: np.concatenate([pick(b.q), pick(b.qdot)], axis=1),
        (
            ("9 ... 8+n", "modal displacements q_k (``observe_modes``)", "m kg^0.5", "q / (y_ref M^0.5)"),
            ("9+n ... 8+2n", "modal velocities (``observe_modes``)", "m kg^0.5/s", "qdot / (v_ref M^0.5)"),
        ),
    ),
    OptionalEntry(
        "observe_vibration",
        lambda c: ("tip_vibration",),
        lambda c, r: [1.0 / c.y_ref],
        lambda b, pick, rows: (pick(b.tip) - pick(b.tip_static))[:, None],
        (("next", "tip vibration y_tip - y_qs (``observe_vibration``)", "m", "y_vib / y_ref"),),
    ),
    OptionalEntry(
        "preview",
        lambda c: tuple(f"theta_ddot_plan_{j + 1}" for j in range(c.preview)) + ("payload",),
        _preview_scale,
        _read_preview,
        (
            (
                "next P",
                "theta_ddot planned at t + j s dt, j <= P (``preview``, s stride)",
                "rad/s^2",
                "/ (g/l)",
            ),
            ("last", "the payload now (with ``preview``)", "kg", "m_p / (m l)"),
        ),
    ),
)
"""The optional observation entries, in their order: the names
(:meth:`~.config.BeamConfig.extra_observation_names`), the scaling (:meth:`ObservationScaling.build`),
the readout (:func:`raw_observation`) and the docstring tables all come from this table."""


def optional_entries(config: Any) -> tuple[OptionalEntry, ...]:
    """The optional entries ``config`` observes, in order."""
    return tuple(e for e in OPTIONAL_ENTRIES if getattr(config, e.keyword))


def observation_table(part: str, indent: str = "    ") -> str:
    """The docstring table of the observation (the state entries, then the optional ones).

    Parameters
    ----------
    part : str
        What x0 places: ``"support"`` or ``"block"``.
    indent : str, optional
        The docstring's indentation.
    """
    rows = [
        "| index | observation | raw unit | scaled as | range |",
        "|-------|-------------|----------|-----------|-------|",
    ]
    for i, e in enumerate(STATE_ENTRIES):
        rng = "[0, 1]" if i == TIME_LEFT else "[-1, 1]" if e.bounded else "[-1e4, 1e4]"
        rows.append(f"| {i} | {e.what.format(part=part)} | {e.unit} | {e.scaled_as} | {rng} |")
    for entry in OPTIONAL_ENTRIES:
        rows += [f"| {i} | {what} | {unit} | {scaled} | +-1e4 |" for i, what, unit, scaled in entry.rows]
    return "\n".join(indent + r for r in rows)


@dataclasses.dataclass(frozen=True)
class ObservationScaling:
    """The state observation's scale, offset and bounds (float64 arrays of its length d).

    observed = clip(raw * scale + offset, low, high), raw the batch's values (:func:`raw_observation`).
    """

    scale: NDArray[np.float64]
    offset: NDArray[np.float64]
    low: NDArray[np.float64]
    high: NDArray[np.float64]

    @classmethod
    def build(cls, config: Any, refs: References) -> ObservationScaling:
        """The scaling of ``config``'s state observation (the entries, then the optional ones, without
        the loop's instruments or history)."""
        c = config
        scale = [e.scale(refs) for e in STATE_ENTRIES]
        offset = [e.offset(refs) for e in STATE_ENTRIES]
        for entry in optional_entries(c):
            scale += entry.scale(c, refs)
        offset += [0.0] * (len(scale) - len(offset))
        space = dataclasses.replace(c, sensors=False, history=0).observation_space()
        return cls(
            np.array(scale),
            np.array(offset),
            np.asarray(space.low, dtype=np.float64),
            np.asarray(space.high, dtype=np.float64),
        )

    def apply(self, raw: NDArray[np.float64]) -> NDArray[np.float32]:
        """The observations of raw values (shape (N, d), changed in place), as float32."""
        raw *= self.scale
        raw += self.offset
        np.minimum(raw, self.high, out=raw)
        np.maximum(raw, self.low, out=raw)
        return raw.astype(np.float32)


def raw_observation(batch: Any, sel: NDArray[np.int64] | None = None) -> NDArray[np.float64]:
    """The state observation unscaled, of every beam of ``batch`` (a ``BeamBatch``) or of beams ``sel``.

    Returns
    -------
    ndarray, shape (N or len(sel), d)
        The :data:`STATE_ENTRIES`' raw values, then the optional entries'.
    """
    c = batch.cfg
    rows = batch.all_beams if sel is None else sel
    obs = np.empty((rows.size, batch.state_observation_size))
    for j, (source, column) in enumerate(STATE_SOURCES):
        a = getattr(batch, source)
        if column is not None:
            a = a[:, column]
        obs[:, j] = a if sel is None else a[sel]
    pick = (lambda a: a) if sel is None else (lambda a: a[sel])  # noqa: E731
    col = len(STATE_ENTRIES)
    for entry in optional_entries(c):
        values = entry.read(batch, pick, rows)
        obs[:, col : col + values.shape[1]] = values
        col += values.shape[1]
    return obs
