"""The arm's loads on a batch's beams at every node time, precomputed a chunk of control steps at a time.

The maneuver does not depend on the actions, so the loads at every node time of a chunk of
control steps (the whole episode when it is at most ``CHUNK_STEPS`` long) are computed ahead from
the episode's arm motion (Eqs 2-13): the transverse acceleration of the clamp's frame
``g cos(theta) + a_B^t`` and ``theta_ddot`` (the loads of Eqs 71-72), ``theta_dot`` where the
options need it, and the arm's angle and rate at the control steps' ends. With ``preview``, the
plan's ``theta_ddot`` ahead of every control step.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from beam_env.physics.linkage import ArmState

__all__ = ["CHUNK_STEPS", "fill_chunk", "fill_preview"]

CHUNK_STEPS = 500
"""The most control steps whose loads are computed at once (per beam); a chunk is
``min(episode steps, CHUNK_STEPS)`` long, so the default episodes (400 steps) need one."""


def fill_chunk(batch: Any, i: int, chunk: int) -> ArmState:
    """Fill the load arrays of beam i for control steps [chunk K, (chunk + 1) K).

    Consecutive substeps share a node time (the last node of one is the first of the next), so
    the arm is evaluated once per distinct time. A batch of one gets fresh read-only arrays (copy
    on write: saved states share the old ones); a batch of N has its rows overwritten.

    Returns
    -------
    ArmState
        The arm at the distinct node times (arrays (K ns p + 1,), K ns substeps of p + 1 nodes;
        the first is the chunk's start).
    """
    b = batch
    c = b.cfg
    ks = b.chunk_steps * c.n_substeps
    p = b.n_nodes - 1
    m = np.arange(chunk * ks, (chunk + 1) * ks, dtype=np.float64)
    times = (m[:, None] + b.nodes[None, :]) * c.h
    distinct = np.append(times[:, :p].ravel(), times[-1, p])
    arm = b.episodes[i].arm  # type: ignore[union-attr]
    s = arm.state(distinct)
    nodes, ends = b.node_index, b.step_end_index
    theta_end = s.theta[ends]
    values = {
        "accel_nodes": (c.params.gravity * np.cos(s.theta) + s.a_B_t)[nodes],
        "theta_ddot_nodes": s.theta_ddot[nodes],
        "theta_dot_nodes": s.theta_dot[nodes] if b.theta_dot_nodes is not None else None,
        "end_arm": np.stack([theta_end, s.theta_dot[ends], np.cos(theta_end), np.sin(theta_end)], axis=1),
    }
    for name, value in values.items():
        if value is None:
            continue
        if b.n == 1:
            fresh = value[None]
            fresh.setflags(write=False)
            setattr(b, name, fresh)
        else:
            getattr(b, name)[i] = value
    b.chunk[i] = chunk
    return s


def fill_preview(batch: Any, i: int) -> None:
    """Fill beam i's ``preview_table``: its arm's theta_ddot at ``(k + j stride) dt``, j = 1..preview."""
    b = batch
    c = b.cfg
    k = np.arange(c.n_steps + 1)[:, None]
    j = np.arange(1, c.preview + 1)[None, :] * c.preview_stride
    # the (n_steps + 1) x preview times are whole multiples m dt of few distinct m: the arm is
    # evaluated once at each (the same numbers: m dt is one float however m was summed)
    m = k + j
    first = int(m[0, 0])
    at = b.episodes[i].arm.theta_ddot(np.arange(first, int(m[-1, -1]) + 1, dtype=np.float64) * c.dt)  # type: ignore[union-attr]
    table = at[m - first]
    if b.n == 1:  # copy on write, as the chunk's loads (fill_chunk)
        fresh = np.asarray(table, dtype=np.float64)[None]
        fresh.setflags(write=False)
        b.preview_table = fresh
    else:
        b.preview_table[i] = table  # type: ignore[index]
