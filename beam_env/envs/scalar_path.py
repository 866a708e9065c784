"""The fast path of a batch of one beam: its step, reward and observation on Python floats.

The one place where the engine's arithmetic is written twice. Each method makes the same IEEE
operations in the same order as the array path of :class:`~.engine.BeamBatch` (the function named
in its docstring), with Python floats where the array path has arrays of one element, and calls
the stepper as the array path does (:meth:`~beam_env.physics.table.TabulatedStepper.advance_one`
where the options allow it), so both give the same numbers, bit for bit, in fewer numpy calls.
``tests/envs/test_scalar_path.py`` holds it against the array path on random inputs; a change to
the physics is made in the array path and, where it touches one of these methods, here. It reads
and writes the batch through its public attributes only.
"""

from __future__ import annotations

import math
import operator
from typing import Any

import numpy as np
from numpy.typing import NDArray

from beam_env.physics.table import TabulatedStepper

from . import loads
from .observation import STATE_SOURCES

__all__ = ["ScalarPath"]


class ScalarPath:
    """The step, reward and observation of a batch of one on Python floats (see the module docstring).

    Parameters
    ----------
    batch : BeamBatch
        The batch of one whose state the methods read and write.
    """

    def __init__(self, batch: Any) -> None:
        c = batch.cfg
        self.b = batch
        self._advance_one = not (c.options.centrifugal or c.options.moving_mass)  # advance_one applies
        self._lo, self._range = batch.refs.low, batch.refs.range
        self._move = batch.actuator.move_one
        self._grid0, self._inv_spacing = batch.grid.first, batch.grid.inv_spacing
        self._inv_h = 1.0 / c.h
        # the observation: each entry's batch array (fetched at once) and, per entry, its index into
        # that array, scale, offset and bounds as Python numbers
        self._arrays = operator.attrgetter(*(source for source, _ in STATE_SOURCES))
        sc, d = batch.scaling, len(STATE_SOURCES)
        at = [(0,) if column is None else (0, column) for _, column in STATE_SOURCES]
        self._entries = tuple(
            zip(at, *(a[:d].tolist() for a in (sc.scale, sc.offset, sc.low, sc.high)), strict=True)
        )

    def command(self, action: float) -> float:
        """:meth:`BeamBatch.command` of one finite action: the x0 command, m."""
        a = min(max(action, -1.0), 1.0)
        return self._lo + 0.5 * (a + 1.0) * self._range

    def step(self, command: float) -> None:
        """:meth:`BeamBatch.step` of the beam toward the x0 command (m, inside ``x0_bounds``).

        The single env's hot path.
        """
        b = self.b
        c = b.cfg
        if b.loop is not None and (b.loop.action_delay or b.loop.history):
            command = float(b.loop.delay_command(np.array([command]), None)[0])
        ns, inv_h, nm, cs = c.n_substeps, self._inv_h, c.n_modes, b.chunk_steps
        grid0, inv_spacing, move = self._grid0, self._inv_spacing, self._move
        s0 = int(b.steps[0])
        if s0 == b.next_event.item(0):
            b.payload_events(None)
        k = s0 % cs
        if k == 0 and s0 and b.chunk[0] != s0 // cs:
            loads.fill_chunk(b, 0, s0 // cs)
        g = int(b.group[0])
        st = b.steppers[g]
        x_start = x = float(b.x0[0])
        v = float(b.x0_dot[0])
        q, qdot, idx = b.q, b.qdot, b.idx
        i_now = int(idx[0])
        proj = 0.0
        xd_last = offset = 0.0
        last = float(b.grid.last)
        need_thd = b.need_theta_dot
        for j in range(ns):
            x_new, v_new = move(x, v, command)
            at = (0.5 * (x + x_new) - grid0) * inv_spacing
            target = int(at + 0.5)
            if b.transport:  # the step at the substep's midpoint carries the move
                offset = min(max(at, 0.0), last) - target
                if target != i_now:
                    idx, i_now = np.array([target]), target
            elif target != i_now:
                tgt = np.array([target])
                # before the first substep the energy is the one the last step reported
                q, qdot, de = st.move(idx, tgt, q, qdot, b.energy if j == 0 else None)
                proj = proj + float(de[0])
                idx, i_now = tgt, target
            m = k * ns + j
            acc, thdd = b.accel_nodes[:, m], b.theta_ddot_nodes[:, m]
            thd = b.theta_dot_nodes[:, m] if need_thd else None  # type: ignore[index]
            xd_last = (x_new - x) * inv_h
            if self._advance_one:
                thd0 = None if thd is None else thd[0]
                z = st.advance_one(i_now, q[0], qdot[0], acc[0], thdd[0], thd0, xd_last, offset)
                q, qdot = z[None, :nm], z[None, nm:]
            else:
                xd = np.array([(x_new - x) * inv_h]) if b.need_x0_dot else None
                xdd = np.array([(v_new - v) * inv_h]) if b.need_x0_ddot else None
                q, qdot = st.advance(idx, q, qdot, acc, thdd, thd, x0_dot=xd, x0_ddot=xdd)
            x, v = x_new, v_new
        if b.transport:  # the modes follow the support: the state is in those at its end
            end = int((x - grid0) * inv_spacing + 0.5)
            if end != i_now:
                idx = np.array([end])
        b.q, b.qdot, b.idx = q, qdot, idx
        b.projection_energy[0] = proj
        b.accel[0] = acc[0, -1]
        b.theta_ddot[0] = thdd[0, -1]
        if b.coriolis:
            b.coriolis_load[0] = 2.0 * thd[0, -1] * xd_last  # type: ignore[index]
        self.outputs(st, idx, q, qdot)
        b.arm[0] = b.end_arm[0, k]
        d = (x - x_start) * b.inv_range
        b.effort[0] = d * d
        b.x0[0] = x
        b.x0_dot[0] = v
        b.x0_command[0] = command
        b.steps[0] = s0 + 1
        if not math.isfinite(b.energy[0]):
            raise RuntimeError("the beam state became non-finite; this is a bug (please report it)")
        if b.loop is not None:
            b.loop.after_step(None)

    def outputs(self, st: TabulatedStepper, idx: NDArray[np.int64], q: NDArray, qdot: NDArray) -> None:
        """:meth:`BeamBatch.step_outputs` of the beam (``sel=None``), the quasi-static tip on Python
        floats (the operations of :meth:`~beam_env.physics.table.TabulatedStepper.static_tip`)."""
        b = self.b
        b.tip, b.tip_velocity, b.energy = st.outputs(idx, q, qdot, b.accel, b.theta_ddot)
        i = int(idx[0])
        coef = st.static_tip_coefficients
        y = coef.item(i, 0) * b.accel.item(0) + coef.item(i, 1) * b.theta_ddot.item(0)
        if b.coriolis:
            y = y + st.static_coriolis_coefficients.item(i) * b.coriolis_load.item(0)
        b.tip_static = np.array([y])

    def reward(self) -> NDArray[np.float64]:
        """:func:`~.outputs.reward` for the objectives ``"tip"`` and ``"vibration"``, shape (1,)."""
        b = self.b
        w = b.cfg.effort_weight
        y = float(b.tip[0])
        if b.objective == "vibration":
            y = y - float(b.tip_static[0])
        t = y * b.inv_y_ref
        r = -(t * t)
        if w:
            r = r - w * float(b.effort[0])
        return np.array([r])

    def observation(self) -> NDArray[np.float32]:
        """:meth:`BeamBatch.observation` of the state entries alone, shape (1, 9)."""
        b = self.b
        arrays = self._arrays(b)
        return np.array(
            [
                [
                    max(min(x.item(*at) * a + o, hi), lo)
                    for x, (at, a, o, lo, hi) in zip(arrays, self._entries, strict=True)
                ]
            ],
            dtype=np.float32,
        )
