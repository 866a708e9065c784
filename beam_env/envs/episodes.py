"""A beam's episode outside the step: its start (x0, the initial shape, Eq 99) and its payload events.

Functions of a :class:`~.engine.BeamBatch` (typed ``Any``: the engine imports this module), which
calls them from :meth:`~.engine.BeamBatch.reset_beam`, :meth:`~.engine.BeamBatch.start_episode` and
:meth:`~.engine.BeamBatch.step`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from beam_env.physics.table import payload_projection

from . import loads
from .episode_draw import Episode
from .plants import payload_static_state

__all__ = ["NO_EVENT", "check_x0", "draw_x0", "event_step", "payload_events", "start_episode"]

NO_EVENT = np.iinfo(np.int64).max
"""``BeamBatch.next_event`` of a beam whose payload stays."""


def draw_x0(batch: Any, rng: np.random.Generator, episode: Episode) -> float:
    """The start of the support or block, m: the scenario's ``x0_init``, or drawn from ``rng``."""
    b = batch
    sc = b.cfg.scenario
    lo, hi = b.cfg.x0_bounds
    if sc.x0_init is not None:
        return float(np.clip(sc.x0_init * b.cfg.params.length, lo, hi))
    return float(rng.uniform(lo, hi))


def check_x0(batch: Any, x0: Any) -> float:
    """Check a reset option x0.

    Parameters
    ----------
    x0 : Any
        The start of the support or block, m.

    Returns
    -------
    float
        ``x0`` as a float.

    Raises
    ------
    ValueError
        If ``x0`` is not a number inside ``x0_bounds``.
    """
    b = batch
    numeric = isinstance(x0, (int, float, np.integer, np.floating)) or (
        isinstance(x0, np.ndarray) and x0.ndim == 0 and x0.dtype.kind in "iuf"
    )
    if isinstance(x0, (bool, np.bool_)) or not numeric:
        raise ValueError(f"options['x0'] must be a number in metres, got {x0!r}")
    v = float(x0)
    lo, hi = b.cfg.x0_bounds
    if not (math.isfinite(v) and lo <= v <= hi):
        raise ValueError(
            f"options['x0'] must lie in x0_bounds=({lo!r}, {hi!r}) m (the beam is "
            f"[0, {b.cfg.params.length!r}] m), got {x0!r}"
        )
    return v


def start_episode(batch: Any, i: int, ep: Episode, x0: float, rng: np.random.Generator | None = None) -> None:
    """Start beam i on a given episode at x0 (m), at rest as the scenario says.

    What ``BeamBatch.reset_beam`` does after its draws; a model of the plant (an observer's, a
    planner's) starts on the episode it is told this way.

    Parameters
    ----------
    i : int
        The beam.
    ep : Episode
        The episode (with a ``plant`` if this batch randomizes, else without).
    x0 : float
        The start of the support or block, m (checked already, :meth:`check_x0`).
    rng : numpy.random.Generator, optional
        Where the sensor noise's seed is drawn from (needed with noisy sensors).
    """
    b = batch
    c = b.cfg
    if (ep.plant is None) != (b.randomization is None):
        raise ValueError("the episode's plant must be given exactly when the batch randomizes (randomize=)")
    g = b.group_of(ep)
    b.episodes[i] = ep
    b.group[i] = g
    b.steps[i] = 0
    b.events_done[i] = 0
    b.next_event[i] = event_step(b, ep, 0)
    b.x0[i] = x0
    b.x0_dot[i] = 0.0
    b.x0_command[i] = x0
    b.projection_energy[i] = 0.0
    b.effort[i] = 0.0
    b.coriolis_load[i] = 0.0  # the block starts at rest
    idx = int(b.grid.index(np.array([x0]))[0])
    b.idx[i] = idx
    arm0 = loads.fill_chunk(b, i, 0)  # its first node is t = 0
    if c.preview:
        loads.fill_preview(b, i)
    table = b.tables[g]
    accel0 = float(b.accel_nodes[i, 0, 0])
    theta_ddot0 = float(b.theta_ddot_nodes[i, 0, 0])
    shape = c.scenario.initial_shape
    if shape == "payload-static":
        q, qdot = payload_static_state(b.steppers[g], idx)
        b.q[i], b.qdot[i] = q, qdot
    elif shape == "static-equilibrium":
        gamma = table.gamma[idx]
        b.q[i] = -(gamma[:, 0] * accel0 + gamma[:, 1] * theta_ddot0) / table.omega[idx] ** 2
        b.qdot[i] = 0.0
    else:
        b.q[i] = 0.0
        b.qdot[i] = 0.0
    theta0 = arm0.theta[:1]
    b.arm[i] = (theta0[0], arm0.theta_dot[0], np.cos(theta0)[0], np.sin(theta0)[0])
    b.theta_ddot[i] = theta_ddot0
    b.accel[i] = accel0
    sel = np.array([i])
    b.step_outputs(b.steppers[g], sel, b.idx[sel], b.q[sel], b.qdot[sel])
    if b.loop is not None:
        b.loop.reset_beam(i, rng)


def event_step(batch: Any, ep: Episode, k: int) -> int:
    """The control step at whose start event k of the episode happens (NO_EVENT if none)."""
    b = batch
    if k >= len(ep.payload_events):
        return NO_EVENT
    return int(round(ep.payload_events[k][0] / b.cfg.dt))


def payload_events(batch: Any, active: NDArray[np.bool_] | None) -> None:
    """Change the payload of every (active) beam whose next event is now (see Scenario.pick_and_release).

    The beam keeps its deflection and velocity: its modal state is projected onto the new
    payload's modes at its grid point (:func:`~beam_env.physics.table.payload_projection`), and
    its outputs at the current time are recomputed with the new payload. Part of ``BeamBatch.step``.
    """
    b = batch
    due = b.steps == b.next_event
    if active is not None:
        due &= active
    if not due.any():
        return
    c = b.cfg
    b.q, b.qdot = b.q.copy(), b.qdot.copy()
    for i in np.flatnonzero(due):
        ep = b.episodes[i]
        k = int(b.events_done[i])
        g_old, g_new = int(b.group[i]), int(ep.payload_events[k][1])  # type: ignore[union-attr]
        x_grid = float(b.table.x0[b.idx[i]])
        p = payload_projection(b.group_params[g_new], b.group_params[g_old], c.kind, x_grid, c.n_modes)
        b.q[i], b.qdot[i] = p @ b.q[i], p @ b.qdot[i]
        b.group[i] = g_new
        b.events_done[i] = k + 1
        b.next_event[i] = event_step(b, ep, k + 1)  # type: ignore[arg-type]
        sel = np.array([i])
        b.step_outputs(b.steppers[g_new], sel, b.idx[sel], b.q[sel], b.qdot[sel])
    b.finish_reset()  # regroup
