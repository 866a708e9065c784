"""Episodes of many beams at once: a function of the observations played on the native vector env.

What the ES trainer, DAgger's park teacher and the tests use to score a policy on many seeds in one
call: :func:`episode_returns_batch` (one episode per seed), :func:`constant_returns` (the constant
commands, the best-fixed reference). A beam's numbers do not depend on the others in its batch.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["MAX_BEAMS", "constant_returns", "episode_returns_batch"]


MAX_BEAMS = 1024
"""The largest vector env :func:`constant_returns` makes."""


def _vector_env(env_id: str, env_kwargs: dict[str, Any], n: int) -> Any:
    import gymnasium as gym

    import beam_env  # noqa: F401 - registers the ids

    return gym.make_vec(env_id, num_envs=n, **env_kwargs)


def episode_returns_batch(
    env_id: str, env_kwargs: dict[str, Any], seeds: list[int], act: Callable[[NDArray[np.float32]], NDArray]
) -> NDArray[np.float64]:
    """The return of one episode per seed, all beams stepped as one native vector env.

    Parameters
    ----------
    env_id, env_kwargs
        The env.
    seeds
        One seed per beam (``reset(seed=seeds)``).
    act
        ``act(observations (n, d)) -> actions (n,)`` in [-1, 1].

    Returns
    -------
    ndarray, shape (n,)
    """
    env = _vector_env(env_id, env_kwargs, len(seeds))
    try:
        obs, _ = env.reset(seed=[int(s) for s in seeds])
        total = np.zeros(len(seeds))
        while True:
            obs, reward, terminated, truncated, _ = env.step(np.asarray(act(obs), np.float32).reshape(-1, 1))
            total += reward
            if np.all(terminated | truncated):
                return total
    finally:
        env.close()


def constant_returns(
    env_id: str, env_kwargs: dict[str, Any], seeds: list[int], n_constants: int
) -> NDArray[np.float64]:
    """Returns of the constant commands ``linspace(-1, 1, n_constants)`` on every seed.

    The seeds are played in vector envs of at most :data:`MAX_BEAMS` beams (a beam's numbers do not
    depend on the others in its batch, so the split changes no result; it bounds the memory, which
    a -v1 env's per-beam loads and plants make large).

    Returns
    -------
    ndarray, shape (seeds, constants)
    """
    commands = np.linspace(-1.0, 1.0, n_constants)
    seeds = [int(s) for s in seeds]
    per_chunk = max(1, MAX_BEAMS // n_constants)
    parts = []
    for i in range(0, len(seeds), per_chunk):
        chunk = seeds[i : i + per_chunk]
        beams = np.repeat(np.asarray(chunk), n_constants)
        column = np.tile(commands, len(chunk))
        parts.append(episode_returns_batch(env_id, env_kwargs, list(beams), lambda obs, c=column: c))
    return np.concatenate(parts).reshape(len(seeds), n_constants)
