"""The policy interface every agent of the project speaks, and the look-ahead machinery of the planners.

A policy maps observations to actions like a Stable-Baselines3 model::

    action, state = policy.predict(obs, state=None, episode_start=None, deterministic=True)

``state`` is a recurrent state (None for every policy here) and is handed back unchanged.
Policies that need the environment itself (the stepwise optimizer and the best-fixed search look
ahead with the env's exact solver; the oracle plans the whole episode on it) are told about every
new episode with :meth:`Policy.reset`, right after ``env.reset``::

    obs, info = env.reset(seed=seed)
    policy.reset(env)                        # a no-op for policies that only read observations
    while True:
        action, _ = policy.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break

:class:`Lookahead` is what the planners look ahead with: a :class:`beam_env.envs.base.BeamBatch`
of K copies of the env's current state (taken with the public ``env.unwrapped.get_state()``), so a
whole set of candidate commands, or a whole population of x0(t) trajectories, is stepped at once
with the same code and the same numbers as the env itself (bit for bit: the single env is a batch of
one).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from beam_env.envs.base import BeamEnv
from beam_env.envs.config import BeamConfig
from beam_env.envs.engine import BeamBatch

__all__ = [
    "CONFIG_KEYWORDS",
    "Lookahead",
    "Policy",
    "action_units",
    "beam_env_of",
    "clip_action",
    "clone_env",
    "repeat_state",
]


def beam_env_of(env: gym.Env | Any) -> BeamEnv:
    """The :class:`~beam_env.envs.base.BeamEnv` under the wrappers.

    Raises
    ------
    ValueError
        There is none.
    """
    inner = getattr(env, "unwrapped", env)
    if not isinstance(inner, BeamEnv):
        raise ValueError(
            f"this policy looks ahead with a beam_env environment (get_state / set_state); "
            f"got {type(inner).__name__}"
        )
    return inner


CONFIG_KEYWORDS = BeamConfig.ENV_KEYWORDS
"""The keywords of a beam_env env that its ``config`` records (everything but the render mode)."""


def clone_env(env: gym.Env | Any, state: dict[str, Any] | None = None) -> BeamEnv:
    """A new unwrapped env made with the same keywords, in the same state (or in ``state``).

    The planners run other policies on a clone (for example the oracle's warm start from the
    stepwise optimizer's trajectory) without touching the env being evaluated.

    Parameters
    ----------
    env : gymnasium.Env
        The (possibly wrapped) beam_env env to clone.
    state : dict, optional
        A saved ``env.unwrapped.get_state()`` to put the clone in (default: the env's current state).

    Returns
    -------
    BeamEnv
        The clone (unwrapped).

    Raises
    ------
    ValueError
        ``env`` is not a beam_env env.
    """
    inner = beam_env_of(env)
    cfg = inner.config
    clone = type(inner)(**cfg.keywords())
    clone.set_state(inner.get_state() if state is None else state)
    return clone


def repeat_state(state: dict[str, Any], k: int) -> dict[str, Any]:
    """A batch state (``BeamBatch.get_state()``) with every beam repeated ``k`` times in a row: beam i
    of the state is beams ``i k ... i k + k - 1`` of the result (the planners' copies)."""
    out: dict[str, Any] = {}
    for key, value in state.items():
        if isinstance(value, np.ndarray):
            out[key] = np.repeat(value, k, axis=0)
        elif key == "episodes":
            out[key] = [ep for ep in value for _ in range(k)]
        else:
            out[key] = value
    return out


def action_units(x0: Any, x0_bounds: tuple[float, float]) -> NDArray[np.float64]:
    """Positions x0 (m) in action units: ``x0_bounds`` mapped linearly onto [-1, 1], not clipped (float64)."""
    lo, hi = x0_bounds
    return 2.0 * (np.asarray(x0, dtype=np.float64) - lo) / (hi - lo) - 1.0


def clip_action(x0: float | NDArray[np.float64], x0_bounds: tuple[float, float]) -> NDArray[np.float32]:
    """The action(s) that command x0 (m), clipped into [-1, 1], as float32 (the env's dtype)."""
    return np.clip(action_units(x0, x0_bounds), -1.0, 1.0).astype(np.float32)


class Policy(ABC):
    """A policy: ``predict`` like Stable-Baselines3, ``reset(env)`` at the start of each episode.

    Attributes
    ----------
    name : str
        The name it is reported under (the registry's name).
    needs_env : bool
        Whether :meth:`reset` must be given the env (planners); policies that only read
        observations ignore it.
    """

    name: str = "policy"
    needs_env: bool = False

    def reset(self, env: gym.Env | None = None) -> None:  # noqa: B027 - a hook, a no-op by default
        """Start of an episode: called right after ``env.reset``. The default does nothing."""

    def _require_env(self, env: gym.Env | None) -> BeamEnv:
        """The beam env under ``env`` for a policy that plans with it.

        Raises
        ------
        ValueError
            No env was given (or it is not a beam_env env).
        """
        if env is None:
            raise ValueError(f"{type(self).__name__} needs the env to plan: call reset(env)")
        return beam_env_of(env)

    @abstractmethod
    def predict(
        self,
        observation: NDArray[np.float32],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        """The action for an observation, and the (unchanged) recurrent state."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r})"


class Lookahead:
    """K copies of a beam_env env's current state, stepped as one batch (the planners' simulator).

    ``load()`` copies the env's current state into all K copies (or ``load(state)`` a state saved
    with ``env.unwrapped.get_state()``); ``step(commands)`` advances every copy one control step
    toward its own x0 command (m); ``tip``, ``x0``, ``reward()`` and ``beam_objective()`` read the
    results. Commands are rounded through the float32 action exactly as the env rounds them, so
    what the planner evaluates is what the env then does.

    Parameters
    ----------
    env : gymnasium.Env
        The (possibly wrapped) env to look ahead from.
    k : int
        Number of copies (candidates or population members).

    Raises
    ------
    ValueError
        ``k`` is not an integer >= 1, or ``env`` is not a beam_env env.
    """

    def __init__(self, env: gym.Env | Any, k: int) -> None:
        if int(k) != k or k < 1:
            raise ValueError(f"k must be an integer >= 1, got {k!r}")
        self.env = beam_env_of(env)
        self.k = int(k)
        self.config = self.env.config
        self.batch = BeamBatch(self.config, self.k, sense=False)
        self.x0_bounds = self.config.x0_bounds
        self.n_steps = self.config.n_steps

    # ------------------------------------------------------------------ state
    def load(self, state: dict[str, Any] | None = None) -> None:
        """Copy the env's state (or a saved ``env.unwrapped.get_state()``) into all K copies."""
        if state is None:
            state = self.env.get_state()
        self.batch.set_state(repeat_state(state["batch"], self.k))

    @property
    def steps(self) -> int:
        """Control steps taken in the episode so far (of the first copy)."""
        return int(self.batch.steps[0])

    @property
    def steps_left(self) -> int:
        return self.n_steps - self.steps

    # ------------------------------------------------------------------ stepping
    def commands(self, x0: NDArray[np.float64]) -> NDArray[np.float64]:
        """x0 commands (m) as the env receives them: through the float32 action and back."""
        return self.batch.command(clip_action(x0, self.x0_bounds).astype(np.float64))

    def step(self, x0_commands: NDArray[np.float64] | float) -> None:
        """One control step of every copy toward its x0 command (m; broadcast to (K,))."""
        cmd = np.broadcast_to(np.asarray(x0_commands, dtype=np.float64), (self.k,))
        self.batch.step(self.commands(cmd))

    @property
    def tip(self) -> NDArray[np.float64]:
        """(K,) tip deflection at the current time, m."""
        return self.batch.tip

    @property
    def x0(self) -> NDArray[np.float64]:
        """(K,) support or block positions, m."""
        return self.batch.x0

    def reward(self) -> NDArray[np.float64]:
        """(K,) the env's reward of the step just taken."""
        return self.batch.reward()

    def beam_objective(self) -> NDArray[np.float64]:
        """(K,) Eq 69: the integral of y(x)^2 over the beam, m^3 (trapezoid on the render points)."""
        return self.batch.beam_integral()

    @property
    def tip_vibration(self) -> NDArray[np.float64]:
        """(K,) the tip's deviation from its quasi-static equilibrium, ``tip - tip_static``, m."""
        return self.batch.tip - self.batch.tip_static

    def rollout(
        self, x0_commands: NDArray[np.float64], record: bool = False
    ) -> dict[str, NDArray[np.float64]]:
        """Step every copy through its own command sequence (K, T) from the loaded state.

        Parameters
        ----------
        x0_commands : ndarray, shape (K, T)
            The x0 commands of each copy, m, one per control step.
        record : bool, optional
            Also record the tip deflection and x0 after every step.

        Returns
        -------
        dict
            ``{"return": (K,)}`` (sum of the env's rewards), and with ``record`` also ``"tip"`` and
            ``"x0"`` of shape (K, T).

        Raises
        ------
        ValueError
            ``x0_commands`` is not of shape (K, T).
        """
        cmds = np.asarray(x0_commands, dtype=np.float64)
        if cmds.ndim != 2 or cmds.shape[0] != self.k:
            raise ValueError(f"x0_commands must have shape ({self.k}, T), got {cmds.shape}")
        total = np.zeros(self.k)
        out: dict[str, NDArray[np.float64]] = {}
        if record:
            out["tip"] = np.empty(cmds.shape)
            out["x0"] = np.empty(cmds.shape)
        for j in range(cmds.shape[1]):
            self.step(cmds[:, j])
            total += self.batch.reward()
            if record:
                out["tip"][:, j] = self.batch.tip
                out["x0"][:, j] = self.batch.x0
        out["return"] = total
        return out
