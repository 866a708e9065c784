"""Wrappers for training on the beam envs (the envs themselves stay one step = one ``dt``)."""

from __future__ import annotations

import numbers
from typing import Any, ClassVar, SupportsFloat

import gymnasium as gym

__all__ = ["ActionRepeat"]


class ActionRepeat(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Hold each action for ``repeat`` steps of the wrapped env: one agent decision, ``repeat`` dt.

    The classic frame skip (the ``frame_skip`` of Gymnasium's MuJoCo envs, dm_control's
    ``action_repeat``), done outside the env so the benchmark's step, reward and return stay the
    env's: the wrapped step's reward is the **sum** of the ``repeat`` rewards, so an episode's return
    is exactly the unwrapped env's return for the same held actions. The observation and info are
    those of the last inner step. The episode ends as soon as an inner step ends it (the last
    decision of an episode whose length is not a multiple of ``repeat`` holds for fewer steps).

    A policy trained through this wrapper acts in the plain env by holding its action for
    ``repeat`` steps (``beam_agents.learned.sb3_policy.SB3Policy`` does that when the run's config names this
    wrapper). In the beam envs the actuator is rate-limited (one dt moves the block or support by at
    most ``actuator_speed * dt``), so a single step's command changes the return very little; holding
    it gives each decision a measurable effect and shortens the credit-assignment horizon.

    Parameters
    ----------
    env : gymnasium.Env
        The env to wrap.
    repeat : int, optional
        Env steps per decision, an integer >= 1 (default 10; 1: no change).

    Raises
    ------
    ValueError
        ``repeat`` is not an integer >= 1.
    """

    DEFAULT_REPEAT: ClassVar[int] = 10

    def __init__(self, env: gym.Env, repeat: int = DEFAULT_REPEAT) -> None:
        repeat = self.check_repeat(repeat)
        gym.utils.RecordConstructorArgs.__init__(self, repeat=repeat)  # env.spec records the wrapper
        gym.Wrapper.__init__(self, env)
        self.repeat = repeat

    @staticmethod
    def check_repeat(repeat: Any) -> int:
        """``repeat`` as an int.

        Raises
        ------
        ValueError
            ``repeat`` is not an integer >= 1.
        """
        if isinstance(repeat, bool) or not isinstance(repeat, numbers.Integral) or repeat < 1:
            raise ValueError(f"repeat must be an integer >= 1 (env steps per decision), got {repeat!r}")
        return int(repeat)

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        total = 0.0
        for _ in range(self.repeat):
            observation, reward, terminated, truncated, info = self.env.step(action)
            total += float(reward)
            if terminated or truncated:
                break
        return observation, total, terminated, truncated, info
