"""The drive that moves the support or block, and the grid point the solver puts it at.

:class:`Actuator` moves toward the commanded x0 with at most ``actuator_speed`` and, if finite,
``actuator_accel`` (see :meth:`Actuator.move`); :class:`Grid` maps a position onto the nearest point
of the mode table's grid. Each has an array form (the batch's step) and a form on Python floats
(a batch of one, :mod:`.scalar_path`) with the same IEEE operations in the same order, side by side
so that a change is made to both (``tests/envs/test_scalar_path.py`` holds them together).
"""

from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

__all__ = ["Actuator", "ActuatorPath", "Grid"]


@dataclasses.dataclass(frozen=True)
class Grid:
    """The mode table's grid of x0: ``first + k spacing``, k = 0..last.

    Parameters
    ----------
    first : float
        The first grid point, m.
    inv_spacing : float
        One over the grid spacing, 1/m.
    last : int
        The last grid index.
    """

    first: float
    inv_spacing: float
    last: int

    def index(self, x0: NDArray[np.float64]) -> NDArray[np.int64]:
        """The nearest grid point of positions inside the grid's range (ties round up), shaped as ``x0``."""
        # x0 stays inside x0_bounds, the table's range, so the index needs no clipping
        return (self.position(x0) + 0.5).astype(np.int64)

    def position(self, x0: NDArray[np.float64]) -> NDArray[np.float64]:
        """Positions in grid cells from the first grid point (fractional), shaped as ``x0``."""
        return (x0 - self.first) * self.inv_spacing


class ActuatorPath(NamedTuple):
    """The actuator over one control step of ``ns`` substeps (arrays of N beams).

    Attributes
    ----------
    x, v : ndarray, shape (N,)
        Position (m) and velocity (m/s) at the step's end.
    targets : ndarray of int64, shape (ns, N)
        The grid index of the position at every substep's midpoint.
    x0_dot, x0_ddot : ndarray, shape (ns, N), or None
        The velocity and acceleration in every substep, where asked for.
    offsets : ndarray, shape (ns, N), or None
        Where asked for: the midpoint's offset from its grid point, in grid cells (in [-1/2, 1/2]).
    """

    x: NDArray[np.float64]
    v: NDArray[np.float64]
    targets: NDArray[np.int64]
    x0_dot: NDArray[np.float64] | None
    x0_ddot: NDArray[np.float64] | None
    offsets: NDArray[np.float64] | None = None


@dataclasses.dataclass(frozen=True)
class Actuator:
    """A drive with a speed limit and, optionally, an acceleration limit, kept inside its bounds.

    Parameters
    ----------
    low, high : float
        The bounds of x0, m (``x0_bounds``).
    speed : float
        The largest speed, m/s (``actuator_speed``).
    accel : float
        The largest acceleration, m/s^2 (``actuator_accel``; inf: the speed changes at once).
    h : float
        The substep, s.
    """

    low: float
    high: float
    speed: float
    accel: float
    h: float

    @property
    def mean_speed_bound(self) -> float:
        """The largest mean speed over a substep, ``|x_new - x| / h``, m/s: ``speed``, or with an
        acceleration limit ``max(speed, 2.5 accel h)`` (a snap onto the command from ``|v| <= a h``
        covers at most ``2.5 a h^2``)."""
        return self.speed if math.isinf(self.accel) else max(self.speed, 2.5 * self.accel * self.h)

    @property
    def speed_only(self) -> bool:
        """Whether the acceleration is unlimited."""
        return math.isinf(self.accel)

    def move(self, x: NDArray, v: NDArray, cmd: NDArray) -> tuple[NDArray, NDArray]:
        """One substep toward the commands.

        With an acceleration limit, the speed toward the command is the largest from which the
        trapezoidal position update can still stop at the command with deceleration ``accel``
        (``w^2 + a h w <= 2 a |e| - a h u``), limited to ``speed``; the velocity changes by at most
        ``a h`` per substep, and the actuator lands on the command without overshoot. Without one
        (``accel`` infinite) it moves at most ``speed * h`` toward the command.

        Parameters
        ----------
        x, v : ndarray, shape (N,)
            Position (m) and velocity (m/s) at the substep's start.
        cmd : ndarray, shape (N,)
            The x0 commands, m.

        Returns
        -------
        x_new, v_new : ndarray, shape (N,)
            Position and velocity at the substep's end (kept inside ``[low, high]``).
        """
        h = self.h
        e = cmd - x
        if math.isinf(self.accel):
            reach = self.speed * h
            x_new = np.where(np.abs(e) <= reach, cmd, x + np.minimum(np.maximum(e, -reach), reach))
            return x_new, (x_new - x) * (1.0 / h)
        amax, vmax = self.accel, self.speed
        ah = amax * h
        sgn = np.where(e != 0.0, np.sign(e), -np.sign(v))
        u = sgn * v
        disc = ah * ah + 8.0 * amax * np.abs(e) - 4.0 * ah * u
        w_des = np.where(disc > 0.0, np.minimum(vmax, 0.5 * (np.sqrt(np.maximum(disc, 0.0)) - ah)), 0.0)
        w = u + np.minimum(np.maximum(w_des - u, -ah), ah)
        v_new = sgn * w
        x_new = x + 0.5 * (v + v_new) * h
        snap = (np.abs(v) <= ah) & (np.abs(cmd - x_new) <= ah * h)
        x_new = np.where(snap, cmd, x_new)
        v_new = np.where(snap, 0.0, v_new)
        out = (x_new < self.low) | (x_new > self.high)
        if out.any():
            x_new = np.minimum(np.maximum(x_new, self.low), self.high)
            v_new = np.where(out, 0.0, v_new)
        return x_new, v_new

    def move_one(self, x: float, v: float, cmd: float) -> tuple[float, float]:
        """:meth:`move` of one beam: position (m), velocity (m/s) at the substep's end."""
        h = self.h
        e = cmd - x
        if math.isinf(self.accel):
            reach = self.speed * h
            x_new = cmd if abs(e) <= reach else x + min(max(e, -reach), reach)
            return x_new, (x_new - x) * (1.0 / h)
        amax, vmax = self.accel, self.speed
        ah = amax * h
        sgn = float((e > 0.0) - (e < 0.0)) if e != 0.0 else -float((v > 0.0) - (v < 0.0))
        u = sgn * v
        disc = ah * ah + 8.0 * amax * abs(e) - 4.0 * ah * u
        w_des = min(vmax, 0.5 * (math.sqrt(max(disc, 0.0)) - ah)) if disc > 0.0 else 0.0
        w = u + min(max(w_des - u, -ah), ah)
        v_new = sgn * w
        x_new = x + 0.5 * (v + v_new) * h
        if abs(v) <= ah and abs(cmd - x_new) <= ah * h:
            x_new, v_new = cmd, 0.0
        if x_new < self.low or x_new > self.high:
            x_new, v_new = min(max(x_new, self.low), self.high), 0.0
        return x_new, v_new

    def path(
        self,
        x: NDArray[np.float64],
        v: NDArray[np.float64],
        command: NDArray[np.float64],
        ns: int,
        grid: Grid,
        x0_dot: bool,
        x0_ddot: bool,
        offsets: bool = False,
    ) -> ActuatorPath:
        """The actuator over one control step of ``ns`` substeps from ``(x, v)`` toward ``command``.

        Parameters
        ----------
        x, v : ndarray, shape (N,)
            Position (m) and velocity (m/s) at the step's start.
        command : ndarray, shape (N,)
            The x0 commands, m.
        ns : int
            Substeps.
        grid : Grid
            The grid the substeps' midpoints are mapped onto.
        x0_dot, x0_ddot : bool
            Whether to return the substeps' velocities and accelerations.
        offsets : bool, optional
            Whether to return the midpoints' offsets from their grid points.
        """
        inv_h = 1.0 / self.h
        xs_a, vs_a = [x], [v]
        for _ in range(ns):
            x, v = self.move(x, v, command)
            xs_a.append(x)
            vs_a.append(v)
        x_path = np.stack(xs_a)  # (ns + 1, N)
        at = grid.position(0.5 * (x_path[:-1] + x_path[1:]))  # (ns, N), in grid cells
        targets = (at + 0.5).astype(np.int64)
        xd = (x_path[1:] - x_path[:-1]) * inv_h if x0_dot else None
        xdd = None
        if x0_ddot:
            v_path = np.stack(vs_a)
            xdd = (v_path[1:] - v_path[:-1]) * inv_h
        off = np.minimum(np.maximum(at, 0.0), float(grid.last)) - targets if offsets else None
        return ActuatorPath(x, v, targets, xd, xdd, off)
