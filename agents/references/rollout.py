"""``oracle-rollout``: one step of policy improvement over "park and hold", on the exact simulator.

The rollout algorithm (Bertsekas, *Rollout, Policy Iteration, and Distributed Reinforcement
Learning*, 2020): at every control step, copy the env's true state, try each of a few first moves,
follow each with a fixed base policy for the rest of a horizon, and play the first move whose
simulated return is the highest. Here the first moves are one control step of full-speed travel
toward the low bound, holding still, and one step toward the high bound; the base policy is "go to
``park`` at full speed and stay there". The three candidates are simulated with the env's own batch
solver (:class:`beam_env.envs.base.BeamBatch`: three copies of every beam, stepped as one batch), so
the return compared is the env's own, with its substeps, its projections onto the moved support's
modes and its objective.

On the support tier (``MovableSupportVibration-v0``) it takes the support to its high bound (0.5 l)
and dithers it there in steps of one control period (on held-out seed 100: 78 reversals in 300
steps, within 7 mm of the bound), as the tier's CEM oracle does, and beats best-fixed by +58 % on
the held-out seeds (``benchmarks/results/tier_agents/README.md``, section The support). It knows the
episode (the beam's exact state and the arm's coming motion), so it is a reference and a teacher for
DAgger (:mod:`beam_agents.training.imitation`), not an agent that acts on observations. One step costs
``3 * horizon`` beam steps.

:class:`RolloutBatch` plays N beams in lockstep (DAgger's rollouts); :class:`RolloutOracle` is the
single-env policy of the registry.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from beam_agents.base import Policy, clip_action, repeat_state
from beam_agents.checks import positive_int

__all__ = ["MOVES", "RolloutBatch", "RolloutOracle"]

MOVES = (0.0, -1.0, 1.0)
"""The first moves tried, in steps of full-speed travel (hold first: it wins ties)."""


def _check_park(park: Any) -> float:
    if isinstance(park, bool) or not (isinstance(park, (int, float)) and -1.0 <= park <= 1.0):
        raise ValueError(f"park must be a number in [-1, 1] (action units), got {park!r}")
    return float(park)


class RolloutBatch:
    """The rollout controller for N beams of one config stepped in lockstep.

    Parameters
    ----------
    config : beam_env.envs.config.BeamConfig
        The env's config (``env.unwrapped.config``).
    n : int
        Beams.
    horizon : int
        Control steps each candidate is simulated for (>= 1; cut at the episode's end).
    park : float
        The base policy's position, action units in [-1, 1] (+1: the high bound).

    Raises
    ------
    ValueError
        A parameter out of range.
    """

    def __init__(self, config: Any, n: int, horizon: int, park: float) -> None:
        from beam_env.envs.engine import BeamBatch

        positive_int("n", n)
        positive_int("horizon", horizon)
        self.cfg, self.n, self.horizon, self.park = config, int(n), int(horizon), _check_park(park)
        self._sim = BeamBatch(config, len(MOVES) * self.n, sense=False)
        lo, hi = config.x0_bounds
        self._park_m = lo + (self.park + 1.0) / 2.0 * (hi - lo)
        self._reach = config.actuator_speed * config.dt
        """Full-speed travel in one control step, m."""

    def start(self, state: dict[str, Any]) -> None:
        """Nothing to read at a reset (the teacher interface of
        :class:`beam_agents.references.lqr.LQRBatch`)."""

    def targets(self, state: dict[str, Any]) -> NDArray[np.float64]:
        """The x0 command (m, shape (N,)) of the best first move for the batch state ``state``.

        Raises
        ------
        ValueError
            The beams are not at the same step, or the state is not one of N beams of this config.
        """
        steps = np.asarray(state["steps"])
        k = int(steps[0])
        if not (steps == k).all():
            raise ValueError("oracle-rollout steps its beams in lockstep: all must be at the same step")
        if steps.shape != (self.n,):
            raise ValueError(f"the state has {steps.size} beams, the controller {self.n}")
        x0 = np.asarray(state["x0"], dtype=np.float64)
        if k >= self.cfg.n_steps:
            return x0
        c = len(MOVES)
        first = (x0[:, None] + np.asarray(MOVES)[None, :] * self._reach).ravel()
        sim = self._sim
        sim.set_state(repeat_state(state, c))
        bounds = self.cfg.x0_bounds
        first_cmd = sim.command(clip_action(first, bounds).astype(np.float64))
        park_cmd = sim.command(clip_action(np.full(c * self.n, self._park_m), bounds).astype(np.float64))
        total = np.zeros(c * self.n)
        for j in range(min(self.horizon, self.cfg.n_steps - k)):
            sim.step(first_cmd if j == 0 else park_cmd)
            total += sim.reward()
        best = np.argmax(total.reshape(self.n, c), axis=1)  # the first of equals: hold
        return first_cmd.reshape(self.n, c)[np.arange(self.n), best]

    def speeds(self, state: dict[str, Any]) -> NDArray[np.float64]:
        """The best first move as a speed (m/s, shape (N,)), within the actuator's."""
        return (self.targets(state) - np.asarray(state["x0"], dtype=np.float64)) / self.cfg.dt

    def commands(
        self, state: dict[str, Any], speeds: NDArray[np.float64] | None = None
    ) -> NDArray[np.float64]:
        """The actions (action units, shape (N,)) of :meth:`speeds` (or of ``speeds`` computed for
        this state)."""
        u = self.speeds(state) if speeds is None else np.asarray(speeds, dtype=np.float64)
        x = np.asarray(state["x0"], dtype=np.float64) + u * self.cfg.dt
        return clip_action(x, self.cfg.x0_bounds).astype(np.float64)


class RolloutOracle(Policy):
    """``oracle-rollout``: :class:`RolloutBatch` for one env (see the module docstring).

    Parameters
    ----------
    horizon : int
        Control steps each candidate is simulated for (>= 1).
    park : float
        The base policy's position, action units in [-1, 1]; the default +1 is the support's high
        bound (0.5 l on the support tier, where its best constants lie).

    The defaults were picked on the support tier's validation seeds 20000-20019
    (``benchmarks/results/tier_agents/README.md``, section The support).

    Raises
    ------
    ValueError
        A parameter out of range.
    """

    name = "oracle-rollout"
    needs_env = True

    def __init__(self, horizon: int = 40, park: float = 1.0) -> None:
        positive_int("horizon", horizon)
        self.horizon, self.park = int(horizon), _check_park(park)
        self._env: Any = None
        self._ctl: RolloutBatch | None = None

    def reset(self, env: gym.Env | None = None) -> None:
        """Bind the env whose true state is simulated."""
        inner = self._require_env(env)
        if self._ctl is None or self._ctl.cfg is not inner.config:
            self._ctl = RolloutBatch(inner.config, 1, self.horizon, self.park)
        self._env = inner

    def predict(
        self,
        observation: NDArray[np.float32],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        """The command for the env's current state (the observation is not needed)."""
        if self._env is None or self._ctl is None:
            raise ValueError("oracle-rollout needs the env: call reset(env) after env.reset()")
        action = self._ctl.commands(self._env.get_state()["batch"])
        return action.astype(np.float32), state

    def __repr__(self) -> str:
        return f"RolloutOracle(horizon={self.horizon}, park={self.park})"
