"""One draw of a scenario: the :class:`Episode` (payload, arm motion, events, plant) and the arm's
motion of successive moves (:class:`MoveSequence`); :mod:`.scenarios` makes them."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from beam_env.physics.linkage import ArmMotion, PointToPointMotion

from .uncertainty import Plant

__all__ = ["Episode", "MoveSequence"]


@dataclass(frozen=True)
class Episode:
    """One draw of a scenario (immutable; shared freely between states).

    Attributes
    ----------
    payload_index : int
        Index into the scenario's payload set.
    tip_mass : float
        The payload m_p, kg.
    arm : ArmMotion
        The arm motion (:class:`beam_env.physics.linkage.ArmMotion`).
    moves : tuple[PointToPointMotion, ...]
        The point-to-point moves of theta1 (empty for the paper maneuver).
    start_index : int | None
        The payload carried at t = 0 (None: ``payload_index``; 0 kg with ``pick_and_release``).
    payload_events : tuple[tuple[float, int], ...]
        ``(time, payload index)`` pairs, s: the payload changes then (pick and release); empty
        for a constant payload.
    plant : Plant or None
        The episode's true plant parameters (``randomize=``, :mod:`.uncertainty`), drawn by the
        engine after the scenario's draw; None: the nominal plant. ``tip_mass`` stays the nominal
        payload (what the controller is told).
    """

    payload_index: int
    tip_mass: float
    arm: ArmMotion
    moves: tuple[PointToPointMotion, ...]
    start_index: int | None = None
    payload_events: tuple[tuple[float, int], ...] = ()
    plant: Plant | None = None

    @property
    def initial_index(self) -> int:
        """The payload index at t = 0."""
        return self.payload_index if self.start_index is None else self.start_index


@dataclass(frozen=True)
class MoveSequence:
    """Point-to-point moves one after the other, as one input motion (vectorized over t).

    ``q(t) = moves[0].start + sum_k (moves[k](t) - moves[k].start)``; each move is at rest outside
    its own interval, so this is each move in turn and continuous in rate and acceleration.
    """

    moves: tuple[PointToPointMotion, ...]

    def __post_init__(self) -> None:
        if not self.moves:
            raise ValueError("MoveSequence needs at least one move")

    def angle(self, t: ArrayLike) -> NDArray[np.float64]:
        out = np.full(np.shape(t), self.moves[0].start)
        for m in self.moves:
            out = out + (m.angle(t) - m.start)
        return out

    def _sum(self, method: str, t: ArrayLike) -> NDArray[np.float64]:
        out = getattr(self.moves[0], method)(t)
        for m in self.moves[1:]:
            out = out + getattr(m, method)(t)
        return out

    def rate(self, t: ArrayLike) -> NDArray[np.float64]:
        return self._sum("rate", t)

    def motion(self, t: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """``(angle, rate, accel)`` in one pass over the moves: the numbers of the three methods."""
        angle = np.full(np.shape(t), self.moves[0].start)
        rate = accel = None
        for m in self.moves:
            a, r, c = m.motion(t)
            angle = angle + (a - m.start)
            rate = r if rate is None else rate + r
            accel = c if accel is None else accel + c
        return angle, rate, accel  # type: ignore[return-value]

    def accel(self, t: ArrayLike) -> NDArray[np.float64]:
        return self._sum("accel", t)

    def jerk(self, t: ArrayLike) -> NDArray[np.float64]:
        return self._sum("jerk", t)
