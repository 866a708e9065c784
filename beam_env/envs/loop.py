"""The -v1 control loop's stages around the plant: sensors, observation latency, action latency.

A :class:`~.engine.BeamBatch` whose config turns on any of ``sensors``, ``observation_delay``,
``action_delay`` (or ``randomize``, which the engine itself handles) owns a :class:`ControlLoop`;
the -v0 ids own none and step exactly as before. The loop's per-beam arrays live on the batch (so
``get_state`` copies them with the rest, :data:`LOOP_ARRAYS`):

* ``sensed``, (N, H + D + 1, d): the raw observation vectors of the last H + D + 1 control steps,
  oldest first (D = ``observation_delay``, H = ``history``). The observation's measured entries are
  D steps old, its planned ones (the robot controller's own plan and clock) the newest: a
  measurement taken at the end of step k reaches the policy after step k + D. With ``history``, the
  H readings before the measured ones follow the observation's own entries.
* ``command_history``, (N, H): the last H commands (x0, m), oldest first; a reset fills it with
  the start x0.
* ``command_queue``, (N, A): the commands not yet applied (A = ``action_delay``), oldest first; a
  step applies the oldest and queues the new one. A reset fills it with the start x0 (hold).
* ``sensor_noise_table``, (N, steps + 1, 1 + S): standard normal draws of the episode's
  accelerometer and S strain channels, one row per control step, drawn at reset from a generator
  seeded from the env's (so from the episode's seed).
* ``encoder_prev``, (N,): the linear encoder's last reading (the drive's speed is the difference).

The instruments' figures are in :mod:`.instruments`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from beam_env.physics.params import STANDARD_GRAVITY
from beam_env.physics.strain import StrainTable

from .instruments import GAUGE_HALF_DEPTH, INSTRUMENTS, noise_sigma
from .observation import STATE_ENTRIES, raw_observation
from .state import LOOP_ARRAYS  # the batch arrays a ControlLoop keeps

__all__ = ["LOOP_ARRAYS", "ControlLoop", "strain_reference"]


def strain_reference(y_ref: float, length: float) -> float:
    """The strain the observation is scaled by: the root strain of a cantilever whose tip load
    deflects it by ``y_ref`` (``3 c y_ref / l^2``)."""
    return 3.0 * GAUGE_HALF_DEPTH * y_ref / length**2


def _quantize(x: NDArray[np.float64], quantum: float) -> NDArray[np.float64]:
    return np.round(x / quantum) * quantum if quantum > 0.0 else x


class ControlLoop:
    """Sensors and latency of one batch (see the module docstring).

    Parameters
    ----------
    batch : beam_env.envs.engine.BeamBatch
        The batch whose state the loop reads and whose loop arrays it writes.
    sense : bool, optional
        Take the readings (False: the delay line is left as it is, for planners' look-aheads).
    """

    def __init__(self, batch: Any, sense: bool = True) -> None:
        c = batch.cfg
        self.b = batch
        n = batch.n
        self.delay = c.observation_delay
        self.action_delay = c.action_delay
        self.history = c.history
        self.sensors = c.sensors
        self.observes = c.sensors or c.observation_delay > 0
        """Whether the loop makes the observation (else the engine's own is returned)."""
        self.sense = sense
        self.exact = c.sensor_noise == 0.0
        self.n_gauges = len(c.strain_gauges)
        names = c.base_observation_names() + c.extra_observation_names()  # what one reading holds
        d = len(names)
        self._d = d
        # what is measured (noisy where the instrument is, and delayed) and what is planned (neither)
        planned = {"theta_dot", "theta_ddot", "time_left", "payload"}
        if not c.sensors:  # the -v0 observation: its plan is the arm's motion, not a measurement
            planned = {"time_left", "payload"}
        self.delayed = np.array(
            [not (nm in planned or nm.startswith("theta_ddot_plan_")) for nm in names], dtype=bool
        )
        scaling = batch.scaling  # the state observation's: the instruments replace its first two entries
        if c.sensors:
            eps_ref = strain_reference(c.y_ref, c.params.length)
            scale = [1.0 / STANDARD_GRAVITY, *([1.0 / eps_ref] * self.n_gauges), *scaling.scale[2:].tolist()]
            offset = [0.0] * (1 + self.n_gauges) + scaling.offset[2:].tolist()
            self.scale, self.offset = np.array(scale), np.array(offset)
        else:
            self.scale, self.offset = scaling.scale, scaling.offset
        space = c.observation_space()
        self.low = np.asarray(space.low, dtype=np.float64)
        self.high = np.asarray(space.high, dtype=np.float64)
        self._sigma = np.array(
            [noise_sigma("tip_acceleration", c.sensor_noise)]
            + [noise_sigma("strain", c.sensor_noise)] * self.n_gauges
        )
        self._strain: dict[int, StrainTable] = {}
        self._strain_stack: StrainTable | None = None  # on a stack: the groups' tables stacked
        self._strain_filled = np.zeros(0, dtype=bool)  # which of its slots are filled
        n_noise = 1 + self.n_gauges
        batch.sensed = np.zeros((n, self.history + self.delay + 1, d))
        batch.command_queue = np.zeros((n, self.action_delay))
        batch.command_history = np.zeros((n, self.history))
        lo, hi = c.x0_bounds
        self._cmd_scale, self._cmd_offset = 2.0 / (hi - lo), -2.0 * lo / (hi - lo) - 1.0
        self._n_readings = c.n_history_readings if self.history else 0
        batch.sensor_noise_table = (
            np.zeros((n, c.n_steps + 1, n_noise)) if c.sensors and not self.exact else None
        )
        batch.encoder_prev = np.zeros(n)

    # ------------------------------------------------------------------ latency of the command
    def delay_command(
        self, command: NDArray[np.float64], active: NDArray[np.bool_] | None
    ) -> NDArray[np.float64]:
        """The commands to apply now (the oldest queued) and the queue with ``command`` added (and
        ``command`` taken into the command history, with ``history``).

        Parameters
        ----------
        command : ndarray, shape (N,)
            This step's x0 commands, m.
        active : ndarray of bool, shape (N,), optional
            The beams that step (None: all); the others' queues are kept.
        """
        b = self.b
        if self.history:
            hist = b.command_history
            new_h = np.concatenate([hist[:, 1:], np.asarray(command, dtype=np.float64)[:, None]], axis=1)
            b.command_history = new_h if active is None else np.where(active[:, None], new_h, hist)
        if not self.action_delay:
            return command
        queue = b.command_queue
        out = queue[:, 0].copy()
        new = np.concatenate([queue[:, 1:], np.asarray(command, dtype=np.float64)[:, None]], axis=1)
        if active is None:
            b.command_queue = new
            return out
        b.command_queue = np.where(active[:, None], new, queue)
        return np.where(active, out, command)

    # ------------------------------------------------------------------ sensing
    def reset_beam(self, i: int, rng: np.random.Generator | None) -> None:
        """A beam's loop at the start of its episode: its noise drawn, its queue holding the start
        x0, and every slot of its delay line holding the reading at rest before the start."""
        b = self.b
        c = b.cfg
        if b.sensor_noise_table is not None:
            if rng is None:
                raise ValueError("noisy sensors need the generator their noise is drawn from")
            seed = int(rng.integers(2**63))
            b.sensor_noise_table[i] = np.random.default_rng(seed).standard_normal(
                b.sensor_noise_table.shape[1:]
            )
        if self.action_delay:
            b.command_queue[i] = b.x0[i]
        if self.history:
            b.command_history[i] = b.x0[i]
        sel = np.array([i])
        if c.sensors:
            b.encoder_prev[i] = self._encoder(b.x0[sel])[0]
        if self.observes and self.sense:
            b.sensed[i] = self._raw(sel)[0]

    def after_step(self, active: NDArray[np.bool_] | None) -> None:
        """Take the readings of the step just made (of the active beams) into the delay line."""
        if not (self.observes and self.sense):
            return
        b = self.b
        sel = b.all_beams if active is None else np.flatnonzero(active)
        raw = self._raw(sel)
        ring = b.sensed
        if active is None:
            if ring.shape[1] > 1:
                ring = np.concatenate([ring[:, 1:], raw[:, None, :]], axis=1)
            else:
                ring = raw[:, None, :]
            b.sensed = ring
        else:
            ring = ring.copy()
            if ring.shape[1] > 1:
                ring[sel, :-1] = ring[sel, 1:]
            ring[sel, -1] = raw
            b.sensed = ring

    def observation(self) -> NDArray[np.float32]:
        """The observations: the measured entries D steps old, the planned ones now, then the
        history's readings and commands; scaled, clipped."""
        b = self.b
        ring = b.sensed
        h = self.history
        obs = np.where(self.delayed, ring[:, h], ring[:, -1])
        obs = obs * self.scale + self.offset
        if h:
            m = self._n_readings
            past = ring[:, h - 1 :: -1, :m] * self.scale[:m] + self.offset[:m]  # lag 1 first
            cmd = b.command_history[:, ::-1] * self._cmd_scale + self._cmd_offset  # the last first
            obs = np.concatenate([obs, past.reshape(len(obs), h * m), cmd], axis=1)
        np.minimum(obs, self.high, out=obs)
        np.maximum(obs, self.low, out=obs)
        return obs.astype(np.float32)

    def unscale(self, obs: Any, index: int | slice) -> Any:
        """Entries ``index`` of an observation back in SI units (the instruments' readings, the
        encoder's x0, ...): the inverse of the observation's scaling, before its clipping."""
        return (np.asarray(obs, dtype=np.float64)[index] - self.offset[index]) / self.scale[index]

    def _encoder(self, x0: NDArray[np.float64]) -> NDArray[np.float64]:
        return x0 if self.exact else _quantize(x0, INSTRUMENTS["x0"].quantum)

    def strain_table(self, g: int) -> StrainTable:
        """The strain table of group g's plant (built on first use)."""
        table = self._strain.get(g)
        if table is None:
            table = StrainTable.build(self.b.steppers[g].table, self.b.cfg.strain_gauges)
            self._strain[g] = table
        return table

    def _stacked_strain(self, groups: NDArray[np.int64]) -> StrainTable:
        """The strain tables of the batch's stack (:attr:`BeamBatch.stack`), row for row as its
        rows; a plant's rows are filled the first time one of ``groups`` is on it."""
        b = self.b
        stack = b.stack
        if self._strain_stack is None:
            first = self.strain_table(int(groups[0]))
            rows = stack.row_offset.size * first.modes.shape[0]  # type: ignore[union-attr]
            self._strain_stack = StrainTable(
                first.positions,
                np.zeros((rows, *first.modes.shape[1:])),
                np.zeros((rows, *first.residual.shape[1:])),
            )
            self._strain_filled = np.zeros(stack.row_offset.size, dtype=bool)  # type: ignore[union-attr]
        if not self._strain_filled[groups].all():
            for g in np.unique(groups[~self._strain_filled[groups]]):
                one = self.strain_table(int(g))
                r = slice(int(stack.row_offset[g]), int(stack.row_offset[g]) + one.modes.shape[0])  # type: ignore[union-attr]
                self._strain_stack.modes[r], self._strain_stack.residual[r] = one.modes, one.residual
                self._strain_filled[g] = True
        return self._strain_stack

    def _raw(self, sel: NDArray[np.int64]) -> NDArray[np.float64]:
        """The raw (SI) observation vectors of beams ``sel`` now, measured entries with their noise."""
        b = self.b
        if not self.sensors:
            return raw_observation(b, sel)
        c = b.cfg
        m = sel.size
        idx, q, qdot = b.idx[sel], b.q[sel], b.qdot[sel]
        accel, theta_ddot = b.accel[sel], b.theta_ddot[sel]
        groups = b.group[sel]
        cor = b.coriolis_load[sel] if c.options.coriolis else None
        if b.stack is not None:  # every plant at once, on the stack's rows: the same numbers
            stack = b.stack
            zeta = stack.slot_damping[groups][:, None]
            rows = idx + stack.row_offset[groups]
            tip_acc, curv = _modal_readings(
                stack.table, zeta, self._stacked_strain(groups), rows, q, qdot, accel, theta_ddot, cor
            )
        else:
            tip_acc, curv = np.empty(m), np.empty((m, self.n_gauges))
            for g in np.unique(groups):
                mask = groups == g
                t = b.steppers[int(g)].table
                tip_acc[mask], curv[mask] = _modal_readings(
                    t,
                    t.params.damping_ratio,
                    self.strain_table(int(g)),
                    idx[mask],
                    q[mask],
                    qdot[mask],
                    accel[mask],
                    theta_ddot[mask],
                    None if cor is None else cor[mask],
                )
        a = tip_acc + accel + c.params.length * theta_ddot
        eps = -GAUGE_HALF_DEPTH * curv
        x_enc = self._encoder(b.x0[sel])
        theta = b.arm[sel, 0]
        if not self.exact:
            if b.sensor_noise_table is not None:
                z = b.sensor_noise_table[sel, b.steps[sel]]
                a = a + self._sigma[0] * z[:, 0]
                eps = eps + self._sigma[1:] * z[:, 1:]
            a = _quantize(a, INSTRUMENTS["tip_acceleration"].quantum)
            theta = _quantize(theta, INSTRUMENTS["theta"].quantum)
        speed = (x_enc - b.encoder_prev[sel]) / c.dt
        b.encoder_prev[sel] = x_enc
        out = np.empty((m, self._d))
        s = self.n_gauges
        out[:, 0] = a
        out[:, 1 : 1 + s] = eps
        out[:, 1 + s] = x_enc
        out[:, 2 + s] = speed
        out[:, 3 + s] = np.cos(theta)
        out[:, 4 + s] = np.sin(theta)
        out[:, 5 + s] = b.arm[sel, 1]
        out[:, 6 + s] = theta_ddot
        out[:, 7 + s] = b.steps[sel]
        if self._d > 8 + s:  # the optional entries, as the engine's observation has them
            out[:, 8 + s :] = raw_observation(b, sel)[:, len(STATE_ENTRIES) :]
        return out


def _modal_readings(
    t: Any,
    zeta: float | NDArray[np.float64],
    strain: StrainTable,
    i: NDArray[np.int64],
    q: NDArray[np.float64],
    qdot: NDArray[np.float64],
    accel: NDArray[np.float64],
    theta_ddot: NDArray[np.float64],
    coriolis_load: NDArray[np.float64] | None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The tip's acceleration relative to the arm (the kept modes' ``q_ddot`` from the modal
    equations) and the gauges' curvature of beams at rows ``i`` of table ``t`` (a mode table, or a
    stack's rows with ``zeta`` per beam, shape (m, 1))."""
    omega = t.omega[i]
    gamma = t.gamma[i]
    force = -(gamma[:, :, 0] * accel[:, None] + gamma[:, :, 1] * theta_ddot[:, None])
    if coriolis_load is not None:
        force = force - t.block_gamma[i] * coriolis_load[:, None]
    qddot = force - 2.0 * zeta * omega * qdot - omega**2 * q
    return (t.tip[i] * qddot).sum(axis=1), strain.curvature(i, q, accel, theta_ddot)
