"""``lqr-observer``: the LQR of ``oracle-lqr`` on what the -v1 tier's controller has, a delay-aware baseline.

``oracle-lqr`` (:mod:`.lqr`) reads the episode's exact modal state and its true plant. A
controller on the arm has neither: it reads the instruments one step late, and it knows the nominal
EI, damping and payload. This policy closes the same LQ loop through what it has:

* the state: :class:`~beam_agents.observer.ModalObserver`, a Kalman filter of the nominal model's modal
  state from the accelerometer and strain gauge readings, which predicts over the latency with the
  commands sent since the last reading (the estimate *now*, not one step ago);
* the model: the nominal plant (the observer's), at the grid point of the block's position as the
  drive's model puts it (the encoder's first reading, then the commands);
* the loads: the robot's own motion plan, which a robot controller knows (the -v1 observation
  previews 0.4 s of it; the LQR's default horizon is the same 0.4 s).

It needs the env at :meth:`ObserverLQR.reset` for the plan and the nominal payload only (what
:meth:`~beam_agents.observer.ModalObserver.reset` reads); it never reads the env's state or true plant.
Only model 2 with the Coriolis option (``beam_env/SlidingMassVibration-v1``) has the input it steers.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from beam_agents.base import Policy
from beam_agents.checks import nonnegative_number
from beam_agents.observer import ModalObserver

from .lqr import LQRBatch, LQROracle, resolve_rho_change

__all__ = ["ObserverLQR"]


class ObserverLQR(Policy):
    """``lqr-observer``: ``oracle-lqr``'s receding-horizon LQR on the observer's estimate and the
    nominal model.

    Parameters
    ----------
    rho, horizon, park, gain, rho_change
        As :class:`~.lqr.LQROracle`'s (the same defaults).
    process_noise : float, optional
        The observer's model error per step (:class:`~beam_agents.observer.ModalObserver`).

    Raises
    ------
    ValueError
        A parameter out of range; at :meth:`reset`, an env without the -v1 instruments or without
        the block's Coriolis load.
    """

    name = "lqr-observer"
    needs_env = True

    def __init__(
        self, rho: float = 0.01, horizon: int = 80, park: float = 0.0, gain: float = 0.3,
        rho_change: float | None = None, process_noise: float = 0.02,
    ) -> None:  # fmt: skip
        self._lqr = LQROracle(rho, horizon, park, gain, rho_change)  # checks the LQR's parameters
        self.process_noise = nonnegative_number("process_noise", process_noise)
        self._observer: ModalObserver | None = None
        self._ctl: LQRBatch | None = None
        self._env: Any = None
        self._started = False
        self._last = 0.0

    def reset(self, env: gym.Env | None = None) -> None:
        """A new episode: the observer starts on the next observation (the reset's), in :meth:`predict`."""
        inner = self._require_env(env)
        cfg = inner.config
        if not cfg.sensors:
            raise ValueError(
                "lqr-observer reads the -v1 instruments: it needs an env with sensors=True "
                "(beam_env/SlidingMassVibration-v1)"
            )
        if self._observer is None or self._observer.config is not cfg:
            observer = ModalObserver(cfg, self.process_noise)
            q = self._lqr
            change = resolve_rho_change(q.rho_change, cfg)
            self._ctl = LQRBatch(observer.model.cfg, q.rho, q.horizon, q.park, q.gain, change)
            self._observer = observer
        self._env = inner
        self._started = False

    def predict(
        self,
        observation: NDArray[np.float32],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        """The command for the observation: the observer's update with it (and the last command),
        then the LQR on the estimate now."""
        if self._env is None or self._observer is None or self._ctl is None:
            raise ValueError("lqr-observer needs the env: call reset(env) after env.reset()")
        obs = np.asarray(observation, dtype=np.float64).reshape(-1)
        if not self._started:  # the reset's observation
            self._observer.reset(self._env, obs)
            self._ctl.start(self._observer.present_state())
            self._started = True
        else:
            self._observer.update(obs, self._last)
        action = self._ctl.commands(self._observer.present_state())
        self._last = float(action[0])
        return action.astype(np.float32), state

    def __repr__(self) -> str:
        q = self._lqr
        return (
            f"ObserverLQR(rho={q.rho}, horizon={q.horizon}, park={q.park}, gain={q.gain}, "
            f"rho_change={q.rho_change}, process_noise={self.process_noise})"
        )
