"""The envs as functions of a state value: :class:`BeamFuncEnv`, in the shape of Gymnasium's
functional env (``gymnasium.experimental.functional.FuncEnv``: ``initial``, ``transition``,
``observation``, ``reward``, ``terminal``) and of gymnax's ``EnvState``.

The state is a :class:`~.state.BatchState` (what ``env.unwrapped.get_state()["batch"]`` holds): a
frozen value that no call changes. Each function restores it into a scratch engine
(:class:`~.engine.BeamBatch`, checked first), computes, and returns a new state or a readout, so
``transition(s, a)`` can be called again on the same ``s`` (a search tree, a replay). It gives the
same numbers as the stateful env, bit for bit (``tests/envs/test_functional.py``): the stateful
env is this function with the state kept in place.

All randomness is drawn at the start of an episode (the scenario's draw, the plant's, the sensor
noise's table), so :meth:`BeamFuncEnv.initial` takes the generator and the other functions ignore
theirs. The envs never terminate; an episode ends by truncation at the horizon
(:meth:`BeamFuncEnv.truncated`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.experimental.functional import FuncEnv
from numpy.typing import NDArray

from .base import check_action
from .config import BeamConfig, env_config
from .engine import BeamBatch
from .state import BatchState

__all__ = ["BeamFuncEnv"]


class BeamFuncEnv(FuncEnv):
    """A beam env as pure functions of its state (one beam, or N with ``n``).

    Parameters
    ----------
    env : str or BeamConfig
        A registered id (``"beam_env/SlidingMassVibration-v0"``) or a config (``env.unwrapped.config``).
    n : int, optional
        The number of beams a state holds (actions then have shape (n, 1)).
    **kwargs
        The env's keywords (with an id), as ``gym.make`` takes them.

    Examples
    --------
    >>> import numpy as np
    >>> from beam_env.envs.functional import BeamFuncEnv
    >>> f = BeamFuncEnv("beam_env/SlidingMassBeam-v0")
    >>> s0 = f.initial(np.random.default_rng(0))
    >>> s1 = f.transition(s0, np.array([0.5], dtype=np.float32))
    >>> r = f.reward(s0, np.array([0.5], dtype=np.float32), s1)
    >>> int(s1.steps[0]), int(s0.steps[0])  # s0 is unchanged
    (1, 0)
    """

    def __init__(self, env: str | BeamConfig, n: int = 1, **kwargs: Any) -> None:
        if isinstance(env, BeamConfig):
            if kwargs:
                raise ValueError(f"keywords {sorted(kwargs)} go with an env id, not with a config")
            config = env
        elif isinstance(env, str):
            config = env_config(env, **kwargs)
        else:
            raise ValueError(f"env must be a registered env id or a BeamConfig, got {type(env).__name__}")
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"n must be a positive integer, got {n!r}")
        self.config = config
        self.n = int(n)
        self.observation_space = config.observation_space()
        self.action_space = config.action_space()
        self._scratch = BeamBatch(config, self.n)
        super().__init__()

    # ------------------------------------------------------------------ helpers
    def _load(self, state: Any, where: str = "state") -> BeamBatch:
        b = self._scratch
        b.check_state(state, where)
        b.restore(state)
        return b

    def _actions(self, action: Any) -> NDArray[np.float64]:
        shape = (1,) if self.n == 1 else (self.n, 1)
        return check_action(action, shape).reshape(self.n)

    # ------------------------------------------------------------------ FuncEnv
    def initial(self, rng: Any, params: Any = None) -> BatchState:
        """The state at the start of an episode, every beam drawn from ``rng`` (a
        ``numpy.random.Generator``, or an int seed), as ``env.reset`` draws it."""
        gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        b = self._scratch
        for i in range(self.n):
            b.reset_beam(i, gen, None)
        b.finish_reset()
        return b.get_state()

    def transition(self, state: BatchState, action: Any, rng: Any = None, params: Any = None) -> BatchState:
        """The state one control step after ``state`` under ``action`` (shape (1,), or (n, 1); in
        [-1, 1], clipped), as ``env.step`` takes it. ``state`` is left as it was.

        Raises
        ------
        ValueError
            If the state does not fit this env, or the action is not finite or has another shape.
        """
        a = self._actions(action)
        b = self._load(state)
        if (b.steps >= self.config.n_steps).any():
            raise ValueError(
                "state: an episode has reached its horizon (truncated); start a new one with initial()"
            )
        b.step(b.command(a))
        return b.get_state()

    def observation(self, state: BatchState, rng: Any = None, params: Any = None) -> NDArray[np.float32]:
        """The observation in ``state``: shape (d,), or (n, d)."""
        obs = self._load(state).observation()
        return obs[0] if self.n == 1 else obs

    def reward(
        self, state: BatchState, action: Any, next_state: BatchState, rng: Any = None, params: Any = None
    ) -> float | NDArray[np.float64]:
        """The reward of the step from ``state`` to ``next_state`` (it is read from ``next_state``)."""
        r = self._load(next_state, "next_state").reward()
        return float(r[0]) if self.n == 1 else r

    def terminal(self, state: BatchState, rng: Any = None, params: Any = None) -> bool | NDArray[np.bool_]:
        """Always False: the beam envs never terminate (see :meth:`truncated`)."""
        return False if self.n == 1 else np.zeros(self.n, dtype=bool)

    def truncated(self, state: BatchState) -> bool | NDArray[np.bool_]:
        """Whether the episode has reached its horizon in ``state``."""
        t = np.asarray(state["steps"]) >= self.config.n_steps
        return bool(t[0]) if self.n == 1 else t

    def state_info(self, state: BatchState, params: Any = None) -> dict[str, Any]:
        """The info ``env.step`` reports in ``state`` (of beam 0 with one beam; arrays with n)."""
        b = self._load(state)
        return b.info(0) if self.n == 1 else b.info_arrays()
