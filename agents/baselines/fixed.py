"""Fixed positions: the paper's "without minimization" curve, and the best single position.

* :class:`FixedPolicy` (``fixed``) holds the support or block where the episode starts it: the
  action is the command of the starting x0, every step.
* :class:`BestFixedPolicy` (``best-fixed``) commands one constant x0 for the whole episode, the one
  with the best return, found at the start of each episode by simulating the episode (with the
  env's exact solver, from its true state, knowing the maneuver ahead: like the oracle it is a
  reference, not a controller) for a grid of constant commands, refined twice around the best.
  The actuator takes it there from the starting x0 at its speed limit; the return counts that too.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from beam_agents.base import Lookahead, Policy, beam_env_of, clip_action

__all__ = ["BestFixedPolicy", "FixedPolicy"]


class FixedPolicy(Policy):
    """Hold the starting position (the command of the x0 at reset, every step).

    With ``reset(env)`` the start is read exactly from the env; without an env it is read from the
    first observation's x0 entry (index 2, which is scaled exactly as the action).

    Parameters
    ----------
    name : str, optional
        The name it is reported under.
    """

    def __init__(self, name: str = "fixed") -> None:
        self.name = name
        self._action: NDArray[np.float32] | None = None

    def reset(self, env: gym.Env | None = None) -> None:
        self._action = None
        if env is not None:
            inner = beam_env_of(env)
            x0 = float(inner.get_state()["batch"]["x0"][0])
            self._action = clip_action(x0, inner.x0_bounds).reshape(1)

    def predict(
        self,
        observation: NDArray[np.float32],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        obs = np.asarray(observation, dtype=np.float32)
        if obs.ndim == 2:  # a batch of observations (a vector env): hold each one's x0
            return obs[:, 2:3].copy(), state
        if self._action is None or (episode_start is not None and bool(np.any(episode_start))):
            self._action = obs[2:3].copy()
        return self._action.copy(), state


class BestFixedPolicy(Policy):
    """The constant x0 command with the best return over the episode (searched at every reset).

    Parameters
    ----------
    n_grid : int, optional
        Constant commands per round of the search (>= 3).
    rounds : int, optional
        Rounds of the search; each spans the bracket around the previous round's best.
    name : str, optional
        The name it is reported under.

    Attributes
    ----------
    x0_best : float or None
        The chosen command of the current episode, m.
    planned_return : float or None
        Its return as simulated at the reset.

    Raises
    ------
    ValueError
        ``n_grid`` is not an integer >= 3.
    """

    needs_env = True

    def __init__(self, n_grid: int = 21, rounds: int = 3, name: str = "best-fixed") -> None:
        if int(n_grid) != n_grid or n_grid < 3:
            raise ValueError(f"n_grid must be an integer >= 3, got {n_grid!r}")
        self.n_grid = int(n_grid)
        self.rounds = int(rounds)
        self.name = name
        self.x0_best: float | None = None
        self.planned_return: float | None = None
        self._action: NDArray[np.float32] | None = None
        self._look: Lookahead | None = None
        self._env = None

    def bind(self, env: gym.Env) -> None:
        """Attach to an env (the search simulates with it) without searching."""
        inner = beam_env_of(env)
        if inner is not self._env:
            self._env = inner
            self._look = Lookahead(inner, self.n_grid)

    def reset(self, env: gym.Env | None = None) -> None:
        self.bind(self._require_env(env))
        inner = self._env
        self.x0_best, self.planned_return = self.search(inner.get_state())
        self._action = clip_action(self.x0_best, inner.x0_bounds).reshape(1)

    def search(self, env_state: dict[str, Any]) -> tuple[float, float]:
        """(x0, return) of the best constant command from a saved env state.

        Parameters
        ----------
        env_state : dict
            A saved ``env.unwrapped.get_state()`` to search from.

        Returns
        -------
        tuple of float
            The command, m, and its return.

        Raises
        ------
        RuntimeError
            No env is attached (neither :meth:`bind` nor :meth:`reset` was called).
        """
        look = self._look
        if look is None:
            raise RuntimeError(f"{type(self).__name__}.search before bind(env) or reset(env)")
        lo, hi = look.x0_bounds
        a, b = lo, hi
        best_x, best_r = lo, -np.inf
        for _ in range(self.rounds):
            grid = np.linspace(a, b, self.n_grid)
            look.load(env_state)
            r = look.rollout(np.repeat(grid[:, None], look.steps_left, axis=1))["return"]
            i = int(np.argmax(r))
            if r[i] > best_r:
                best_x, best_r = float(grid[i]), float(r[i])
            a, b = float(grid[max(i - 1, 0)]), float(grid[min(i + 1, grid.size - 1)])
        return best_x, best_r

    def predict(
        self,
        observation: NDArray[np.float32],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        if self._action is None:
            raise RuntimeError(f"{type(self).__name__}.predict before reset(env)")
        return self._action.copy(), state
