"""``lqr-identify``: the -v1 plant identified from the instruments, the best park on it, and the LQR.

``lqr-observer`` (:mod:`.lqr_observer`) shows that on -v1 the plant's uncertainty, not the
instruments or the latency, costs a model-based controller its gain, and
``benchmarks/tier_v1_park_model.py`` that the best park depends on the plant as much. This policy
identifies the plant. Its arm's controller knows the robot's plan, the episode's start (the beam at
rest under the payload, the block where the encoder reads it) and the plant's stated tolerances
(:class:`~beam_env.envs.uncertainty.Randomization`'s levels: EI, damping and payload). So it runs
every candidate plant of the episode's nominal payload as one batch (the env's own exact step,
noise-free instruments), sends each the commands it sends the arm, and scores each candidate by
how far its readings are from the instruments' (the accelerometer and the gauges, squared,
summed since the start). Then:

1. for the first ``identify`` steps it holds the block where it starts;
2. at step ``identify`` it takes the best-scoring candidate, plays the constant commands on that
   candidate from its state for the rest of the episode, and picks the best one as its park;
3. from then on it steers with ``oracle-lqr``'s LQR (:class:`~.lqr.LQRBatch`) on the best-scoring
   candidate (its plant, its simulated state: the arm is deterministic, so the right candidate's
   state is the arm's) parked there; the scores keep running, so a better candidate takes over.

It reads neither the episode's state nor its true plant; at :meth:`IdentifyLQR.reset` it takes
from the env the plan, the nominal payload and the start (what the robot's controller knows). Only
model 2 with the Coriolis option and ``randomize`` (``beam_env/SlidingMassVibration-v1``) has what it
needs.
"""

from __future__ import annotations

import dataclasses
import itertools
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from beam_agents.base import Policy, action_units, beam_env_of, repeat_state
from beam_agents.checks import positive_int

from .lqr import LQRBatch, LQROracle, resolve_rho_change

__all__ = ["IdentifyLQR"]


class IdentifyLQR(Policy):
    """``lqr-identify``: candidate plants scored against the instruments, a park planned on the best,
    and ``oracle-lqr``'s LQR on it.

    Parameters
    ----------
    identify : int, optional
        Steps the block is held while the candidates are scored before the park is first chosen
        (1: holding costs more than it tells).
    constants : int, optional
        Constant commands the park is chosen from (spread over [-1, 1]).
    candidates : int, optional
        How many of the best-scoring candidates the park is planned over: the constant with the best
        return averaged over them, each weighted by its likelihood ``exp(-score / 2)`` (1: on the
        best candidate alone).
    rho, horizon, gain, rho_change
        As :class:`~.lqr.LQROracle`'s.

    Raises
    ------
    ValueError
        A parameter out of range; at :meth:`reset`, an env without the -v1 instruments, without the
        block's Coriolis load or without a randomized plant.
    """

    name = "lqr-identify"
    needs_env = True

    def __init__(
        self, identify: int = 1, constants: int = 21, candidates: int = 1, rho: float = 0.01,
        horizon: int = 80, gain: float = 0.3, rho_change: float | None = None,
    ) -> None:  # fmt: skip
        self.identify = positive_int("identify", identify)
        self.constants = positive_int("constants", constants)
        self.candidates = positive_int("candidates", candidates)
        self._lqr = LQROracle(rho, horizon, 0.0, gain, rho_change)  # checks the LQR's parameters
        self._cfg: Any = None
        self._ctl: LQRBatch | None = None
        self._env: Any = None

    # ------------------------------------------------------------------ episode
    def reset(self, env: gym.Env | None = None) -> None:
        """A new episode: the plan and the nominal payload; the candidates start on the next
        observation (the reset's), where its encoder reads the block."""
        from beam_env.envs.engine import BeamBatch
        from beam_env.envs.instruments import INSTRUMENTS
        from beam_env.envs.uncertainty import Plant

        inner = self._require_env(env)
        cfg = inner.config
        if not cfg.sensors or not cfg.randomize:
            raise ValueError(
                "lqr-identify scores candidate plants against the -v1 instruments: it needs an env with "
                "sensors=True and randomize (beam_env/SlidingMassVibration-v1)"
            )
        if self._cfg is not cfg:
            q = self._lqr
            model_cfg = dataclasses.replace(cfg, sensor_noise=0.0)  # what the candidates' instruments read
            self._ctl = LQRBatch(
                model_cfg, q.rho, q.horizon, 0.0, q.gain, resolve_rho_change(q.rho_change, cfg)
            )
            r = cfg.randomize
            self._levels = list(itertools.product(*(range(n) for n in r.shape)))
            self._plants = [
                Plant(
                    float(r.grid("ei")[e]),
                    float(r.grid("damping")[d]),
                    float(r.grid("payload")[m]),
                    (e, d, m),
                )
                for e, d, m in self._levels
            ]
            self._bank = BeamBatch(model_cfg, len(self._plants))
            self._model_cfg = model_cfg
            self._n_readings = 1 + len(cfg.strain_gauges)  # the accelerometer, then the gauges
            # each reading weighted by its stated noise (and quantum), in the observation's units: the
            # score is then the candidate's negative log-likelihood, up to constants
            names = ["tip_acceleration"] + ["strain"] * len(cfg.strain_gauges)
            var = np.array(
                [
                    (INSTRUMENTS[k].noise * cfg.sensor_noise) ** 2 + INSTRUMENTS[k].quantum ** 2 / 12
                    for k in names
                ]
            )
            var = var * self._bank.loop.scale[: self._n_readings] ** 2  # type: ignore[union-attr]
            self._weight = 1.0 / var if (var > 0).all() else np.ones(self._n_readings)
            self._cfg = cfg
        self._episode = dataclasses.replace(beam_env_of(inner).episode, plant=None)  # plan, nominal payload
        self._step = 0
        self._planned_for = -1
        self._env = inner

    def _start_bank(self, obs: NDArray[np.float64]) -> None:
        """Start every candidate where the encoder reads the block in the reset's observation."""
        lo, hi = self._cfg.x0_bounds
        # the encoder's entry follows the accelerometer and the gauges
        x0 = min(max(float(self._bank.loop.unscale(obs, self._n_readings)), lo), hi)  # type: ignore[union-attr]
        for i, plant in enumerate(self._plants):
            self._bank.start_episode(i, dataclasses.replace(self._episode, plant=plant), x0)
        self._bank.finish_reset()
        self._score = np.zeros(len(self._plants))
        self._hold = float(action_units(np.array([x0]), self._cfg.x0_bounds)[0])

    def _park(self, rows: NDArray[np.int64]) -> float:
        """The constant command (action units) with the best return for the rest of the episode,
        averaged over candidates ``rows`` weighted by their likelihoods."""
        from beam_env.envs.engine import BeamBatch

        n, k = self.constants, len(rows)
        trial = BeamBatch(self._model_cfg, n * k, fast=False)
        trial.set_state(repeat_state(self._bank.get_state(rows), n))  # n constants per candidate, in a row
        commands = np.tile(np.linspace(-1.0, 1.0, n), k)
        total = np.zeros(n * k)
        while not trial.truncated().all():
            trial.step(trial.command(commands))
            total += trial.reward()
        weight = np.exp(-0.5 * (self._score[rows] - self._score[rows].min()))
        expected = (weight[:, None] * total.reshape(k, n)).sum(axis=0) / weight.sum()
        return float(commands[int(np.argmax(expected))])

    # ------------------------------------------------------------------ acting
    def predict(
        self,
        observation: NDArray[np.float32],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        """The command for the observation: the candidates scored against its readings, then the hold
        or the LQR on the best candidate."""
        if self._env is None or self._ctl is None:
            raise ValueError("lqr-identify needs the env: call reset(env) after env.reset()")
        obs = np.asarray(observation, dtype=np.float64).reshape(-1)
        m = self._n_readings
        if self._step == 0:
            self._start_bank(obs)
        else:  # the bank has taken the same steps as the arm: compare their readings
            self._score += (((self._bank.observation()[:, :m] - obs[None, :m]) ** 2) * self._weight).sum(
                axis=1
            )
        if self._step < self.identify:
            action = np.array([self._hold])
        else:
            order = np.argsort(self._score, kind="stable")
            i = int(order[0])
            best = self._bank.get_state(order[:1])
            if i != self._planned_for:  # a new best candidate: its model and the park for the rest
                self._ctl.start(best)
                self._ctl.park = self._park(order[: self.candidates])
                self._planned_for = i
            action = self._ctl.commands(best)
        self._bank.step(self._bank.command(np.full(self._bank.n, action[0])))
        self._step += 1
        return action.astype(np.float32), state

    def __repr__(self) -> str:
        q = self._lqr
        return (
            f"IdentifyLQR(identify={self.identify}, constants={self.constants}, "
            f"candidates={self.candidates}, rho={q.rho}, "
            f"horizon={q.horizon}, gain={q.gain}, rho_change={q.rho_change})"
        )
