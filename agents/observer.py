"""A Kalman filter of the beam's modal state from the -v1 instruments, on the nominal model.

What a control engineer runs first on such an arm: the x0-dependent modal model the env already has
(the nominal beam: nominal EI, damping and payload; the robot's own motion plan), fed with the
accelerometer and strain gauge readings as they arrive, ``observation_delay`` steps late. It is part
of the controller, not of the env: it knows only what the controller knows (its commands, its plan,
the nominal payload, the instruments' stated noise).

The model is a :class:`~beam_env.envs.engine.BeamBatch` of ``2 n + 1`` copies of the nominal beam,
stepped with the controller's commands by the env's own exact step (the drive, the moves of the
block or support and their projections, the Coriolis and moving-mass terms): copy 0 carries the
estimate, the others the estimate plus one unit of each state coordinate, so the step's transition
matrix F is read off exactly (the step is affine in the state). The measurement rows H are the
instruments' (:mod:`beam_env.envs.instruments`): the accelerometer's ``phi(l) q''`` and the gauges'
``-c phi''(x_s) q``.

Filter time lags the present by the latency D: the reading of step m arrives after step m + D, so
the filter corrects at m and predicts the D steps since with the commands sent (the mean only).

    obs, info = env.reset(seed=seed)
    observer = ModalObserver(env.unwrapped.config)
    observer.reset(env, obs)
    while ...:
        action = policy(obs, observer.q, observer.qdot)
        obs, *_ = env.step(action)
        observer.update(obs, action)
"""

from __future__ import annotations

import dataclasses
from collections import deque
from typing import Any

import numpy as np
from numpy.typing import NDArray

from beam_agents.base import beam_env_of
from beam_env.envs.config import BeamConfig
from beam_env.envs.engine import BeamBatch
from beam_env.envs.instruments import GAUGE_HALF_DEPTH, INSTRUMENTS

__all__ = ["ModalObserver"]


class ModalObserver:
    """Kalman filter of ``[q, qdot]`` (the nominal model's modes) from the -v1 readings.

    Parameters
    ----------
    config : BeamConfig
        The env's config (``sensors=True``); the model is its nominal beam (no ``randomize``).
    process_noise : float, optional
        Standard deviation of the model's error per control step, as a fraction of the modal
        reference amplitude ``y_ref M^0.5`` (and of ``omega_k`` times it for the velocities): what
        the unknown EI, damping and payload cost the model (0.02 by default;
        ``benchmarks/observer_error.py`` measures 0.005 to 0.08 on validation seeds).
    noise_floor : float, optional
        Added to the instruments' variances (relative, so that exact instruments still give a
        well-posed update).

    Raises
    ------
    ValueError
        If the config has no sensors, or a setting is not a number >= 0.
    """

    def __init__(self, config: BeamConfig, process_noise: float = 0.02, noise_floor: float = 1e-6) -> None:
        if not config.sensors:
            raise ValueError("ModalObserver needs a config with sensors=True (the -v1 observation)")
        for name, v in (("process_noise", process_noise), ("noise_floor", noise_floor)):
            if not (isinstance(v, (int, float)) and v >= 0):
                raise ValueError(f"{name} must be a number >= 0, got {v!r}")
        self.config = config
        self.process_noise = float(process_noise)
        self.noise_floor = float(noise_floor)
        self.delay = config.observation_delay
        nm = config.n_modes
        self.n = nm
        self.n_gauges = len(config.strain_gauges)
        model_cfg = dataclasses.replace(config, randomize=False, sensor_noise=0.0, observation_delay=0)
        self.model = BeamBatch(model_cfg, 2 * nm + 1, sense=False)
        self._ahead = BeamBatch(model_cfg, 1, sense=False)
        # the state's scale: unit perturbations of that size keep the arithmetic well scaled
        total = config.params.mass_per_length * config.params.length + max(self.model.payloads)
        if config.kind == "mass":
            total += config.params.block_mass
        self.q_ref = config.y_ref * np.sqrt(total)
        sigma = np.array(
            [INSTRUMENTS["tip_acceleration"].noise * config.sensor_noise]
            + [INSTRUMENTS["strain"].noise * config.sensor_noise] * self.n_gauges
        )
        quant = np.array([INSTRUMENTS["tip_acceleration"].quantum] + [0.0] * self.n_gauges)
        if config.sensor_noise == 0.0:
            quant[:] = 0.0
        scale = np.array([9.81] + [1e-5] * self.n_gauges)  # typical readings: g and 10 microstrain
        self.R = np.diag(sigma**2 + quant**2 / 12.0 + (noise_floor * scale) ** 2)
        self.z = np.zeros(2 * nm)
        self.P = np.eye(2 * nm)
        self._commands: deque[float] = deque()
        self._time = 0
        self._present: BeamBatch | None = None  # the estimate stepped to the present (cached)

    # ------------------------------------------------------------------ episode
    def reset(self, env: Any, obs: NDArray[np.floating]) -> None:
        """Start on a new episode: the plan and the nominal payload from the env (what the robot's
        controller knows), x0 from the encoder reading in ``obs``, the estimate at the nominal static
        equilibrium."""
        inner = beam_env_of(env)
        ep = dataclasses.replace(inner.episode, plant=None)  # the plan and the nominal payload only
        x0 = float(self._decode_x0(obs))
        lo, hi = self.config.x0_bounds
        x0 = min(max(x0, lo), hi)
        m = self.model
        for i in range(m.n):
            m.start_episode(i, ep, x0)
        m.finish_reset()
        self._ahead.start_episode(0, ep, x0)
        self._ahead.finish_reset()
        nm = self.n
        self.z = np.concatenate([m.q[0], m.qdot[0]])
        spread = 0.2 * np.abs(self.z[:nm]) + 0.01 * self.q_ref
        omega = m.steppers[int(m.group[0])].table.omega[int(m.idx[0])]
        self.P = np.diag(np.concatenate([spread**2, (omega * 0.01 * self.q_ref) ** 2]))
        self._commands.clear()
        self._time = 0
        self._present = None
        self._correct(self._readings(obs))

    def update(self, obs: NDArray[np.floating], action: NDArray[np.floating] | float) -> None:
        """Take one control step: the action just sent and the observation the env returned."""
        self._present = None
        a = float(np.asarray(action, dtype=np.float64).reshape(-1)[0])
        cmd = float(self.model.command(np.array([a]))[0])
        self._commands.append(cmd)
        self._time += 1
        if self._time - self.delay <= 0:
            return  # the readings are still the one at rest (already used)
        self._predict(self._commands.popleft())
        self._correct(self._readings(obs))

    # ------------------------------------------------------------------ estimate
    @property
    def q(self) -> NDArray[np.float64]:
        """Modal displacements now (the D steps since the last reading predicted), m kg^0.5."""
        return self._now()[: self.n]

    @property
    def qdot(self) -> NDArray[np.float64]:
        """Modal velocities now, m kg^0.5 / s."""
        return self._now()[self.n :]

    def present_state(self) -> Any:
        """The model of one beam at the present (the estimate, the D steps since the last reading
        predicted with the commands sent), as ``BeamBatch.get_state()`` gives it: what a controller
        acting on the estimate reads (``q``, ``qdot``, ``idx``, ``x0``, ``x0_dot``, ``steps``, the
        nominal ``group`` and the plan's ``episodes``)."""
        return self._ahead_now().get_state()

    def tip_deflection(self) -> float:
        """The estimated tip deflection now, m."""
        return float(self._ahead_now().tip[0])

    def tip_vibration(self) -> float:
        """The estimated tip vibration ``y_tip - y_qs`` now, m, about the nominal model's
        quasi-static deflection (with EI or the payload off, that one is off by as much)."""
        b = self._ahead_now()
        return float(b.tip[0] - b.tip_static[0])

    def _now(self) -> NDArray[np.float64]:
        b = self._ahead_now()
        return np.concatenate([b.q[0], b.qdot[0]])

    def _ahead_now(self) -> BeamBatch:
        """The model of one beam at the present: the filter's estimate stepped with the pending commands."""
        if self._present is not None:
            return self._present
        m, b = self.model, self._ahead
        b.set_state(m.get_state(rows=[0]))
        b.q = self.z[None, : self.n].copy()
        b.qdot = self.z[None, self.n :].copy()
        for cmd in self._commands:
            b.step(np.array([cmd]))
        self._present = b
        return b

    # ------------------------------------------------------------------ the filter
    def _predict(self, command: float) -> None:
        m, nm = self.model, self.n
        eps = np.concatenate([np.full(nm, self.q_ref), np.full(nm, self.q_ref * 100.0)])
        z0 = np.tile(self.z, (m.n, 1))
        z0[1:] += np.diag(eps)
        m.q, m.qdot = z0[:, :nm].copy(), z0[:, nm:].copy()
        m.step(np.full(m.n, command))
        z1 = np.concatenate([m.q, m.qdot], axis=1)
        F = ((z1[1:] - z1[0]) / eps[:, None]).T  # column j: the response to state coordinate j
        omega = m.steppers[int(m.group[0])].table.omega[int(m.idx[0])]
        s = self.process_noise * self.q_ref
        Q = np.diag(np.concatenate([np.full(nm, s**2), (omega * s) ** 2]))
        self.z = z1[0].copy()
        self.P = F @ self.P @ F.T + Q

    def _measurement(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(H, the predicted readings) at the model's present state (copy 0)."""
        m, nm = self.model, self.n
        g, i = int(m.group[0]), int(m.idx[0])
        t = m.steppers[g].table
        omega, tip, zeta = t.omega[i], t.tip[i], t.params.damping_ratio
        strain = m.loop.strain_table(g)  # type: ignore[union-attr]
        H = np.zeros((1 + self.n_gauges, 2 * nm))
        H[0, :nm] = -tip * omega**2
        H[0, nm:] = -2.0 * zeta * omega * tip
        H[1:, :nm] = -GAUGE_HALF_DEPTH * strain.modes[i]
        # the affine part: the readings of the state 0 under the loads (rigid motion, static correction)
        accel, thdd = m.accel[0], m.theta_ddot[0]
        force = -(t.gamma[i] @ np.array([accel, thdd]))
        if self.config.options.coriolis:
            force = force - t.block_gamma[i] * m.coriolis_load[0]
        d = np.empty(1 + self.n_gauges)
        d[0] = (tip * force).sum() + accel + self.config.params.length * thdd
        d[1:] = -GAUGE_HALF_DEPTH * (strain.residual[i] @ np.array([accel, thdd]))
        return H, H @ self.z + d

    def _correct(self, y: NDArray[np.float64]) -> None:
        H, y_hat = self._measurement()
        S = H @ self.P @ H.T + self.R
        K = np.linalg.solve(S, H @ self.P).T
        self.z = self.z + K @ (y - y_hat)
        ikh = np.eye(2 * self.n) - K @ H
        self.P = ikh @ self.P @ ikh.T + K @ self.R @ K.T  # Joseph form: stays symmetric positive
        # copy 0 of the model carries the estimate
        self.model.q[0], self.model.qdot[0] = self.z[: self.n], self.z[self.n :]

    def _readings(self, obs: NDArray[np.floating]) -> NDArray[np.float64]:
        """The accelerometer and gauge readings in SI units from a -v1 observation."""
        return self.model.loop.unscale(obs, slice(0, 1 + self.n_gauges))  # type: ignore[union-attr]

    def _decode_x0(self, obs: NDArray[np.floating]) -> float:
        return float(self.model.loop.unscale(obs, 1 + self.n_gauges))  # type: ignore[union-attr]
