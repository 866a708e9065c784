"""Running a policy for an episode, and the statistics every script reports (one copy of each).

``evaluate.py``, ``train.py`` (its final comparison) and the benchmark studies use these:

* :func:`run_episode`: one episode of a policy on an env (the project's protocol: ``reset`` with the
  seed, then ``policy.reset(env)``, then ``predict`` each step), with the time histories of x0 and the
  tip deflection;
* :func:`mean_ci`: a mean with the half-width of its 95 % Student-t interval;
* :func:`paired_difference`: the mean of per-seed differences of returns with its interval;
* :func:`summarize`: the returns and tip deflections of a policy's episodes, as evaluate.py reports them;
* :func:`relative_gains`: per-seed relative gains ``(R - R_ref) / |R_ref|``, their mean with its
  interval and the seeds won.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["episode_in_worker", "mean_ci", "paired_difference", "relative_gains", "run_episode", "summarize"]


def episode_in_worker(make_policy: Callable[[], Any], spec: Any, seed: int, name: str) -> dict[str, Any]:
    """:func:`run_episode` in a worker process (evaluate.py's ``--workers`` / ``--ray-address``): the env
    made again from its spec, the policy from ``make_policy()`` (a fresh one; every policy of the
    project resets fully at ``policy.reset(env)``, so the episode is the one this process would play).

    Parameters
    ----------
    make_policy
        Makes the policy (a picklable callable, e.g. ``functools.partial(load_policy, name, env_id)``).
    spec
        The env's ``gymnasium.envs.registration.EnvSpec`` (``env.spec``: the id and every keyword).
    seed
        The episode's seed.
    name
        The name the policy is reported under.
    """
    import gymnasium as gym

    import beam_env  # noqa: F401 - registers the ids in this process

    policy = make_policy()
    policy.name = name
    env = gym.make(spec)
    try:
        return run_episode(env, policy, seed)
    finally:
        env.close()


def run_episode(env: Any, policy: Any, seed: int) -> dict[str, Any]:
    """One episode from ``env.reset(seed=seed)``; the policy acts deterministically.

    Parameters
    ----------
    env
        A beam_env env (its ``info`` has ``x0``, ``x0_command``, ``tip_deflection``, ``tip_static``
        and ``tip_mass``).
    policy
        A policy of the project's protocol: ``reset(env)`` after the env's reset, then ``predict``.
    seed
        The episode's seed.

    Returns
    -------
    dict
        ``{"return", "time", "x0", "x0_command", "tip", "tip_static", "tip_mass"}``: the sum of the
        rewards; the time histories, (T + 1,) each with the reset (s, m), of x0, its command, the
        tip deflection and the quasi-static tip deflection (``info["tip_static"]``; the vibration
        is ``tip - tip_static``); and the payload at the end, kg.
    """
    obs, info = env.reset(seed=seed)
    policy.reset(env)
    keys = ("time", "x0", "x0_command", "tip_deflection", "tip_static")
    history = {k: [0.0 if k == "time" else info[k]] for k in keys}
    total = 0.0
    while True:
        action, _ = policy.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, info = env.step(action)
        total += float(reward)
        for k in keys:
            history[k].append(info[k])
        if terminated or truncated:
            break
    out = {k: np.array(v) for k, v in history.items()}
    out["tip"] = out.pop("tip_deflection")
    return {"return": total, **out, "tip_mass": info["tip_mass"]}


def mean_ci(values: ArrayLike) -> tuple[float, float]:
    """(mean, half-width of its 95 % Student-t interval) of ``values``.

    A single value has no interval: its half-width is reported as 0 (a JSON-safe number; the
    number of values is always reported beside it).

    Raises
    ------
    ValueError
        ``values`` is empty.
    """
    from scipy import stats

    v = np.asarray(values, dtype=float)
    if v.size == 0:
        raise ValueError("mean_ci needs at least one value")
    if v.size < 2:
        return float(v.mean()), 0.0
    half = float(stats.t.ppf(0.975, v.size - 1) * v.std(ddof=1) / math.sqrt(v.size))
    return float(v.mean()), half


def paired_difference(returns: ArrayLike, reference: ArrayLike) -> dict[str, Any]:
    """The mean of the per-seed differences ``returns - reference``, with its interval.

    Returns
    -------
    dict
        ``{"mean", "ci95": [low, high], "relative"}``; ``relative`` is the mean difference over
        ``|mean(reference)|`` (NaN when that is 0).
    """
    d = np.asarray(returns, dtype=float) - np.asarray(reference, dtype=float)
    mean, half = mean_ci(d)
    ref_mean = float(np.mean(reference))
    return {
        "mean": mean,
        "ci95": [mean - half, mean + half],
        "relative": mean / abs(ref_mean) if ref_mean != 0 else float("nan"),
    }


def relative_gains(returns: ArrayLike, reference: ArrayLike) -> dict[str, Any]:
    """Per-seed relative gains ``(returns - reference) / |reference|``, as the benchmark studies report them.

    Parameters
    ----------
    returns, reference
        The returns of two policies on the same seeds, in the same order.

    Returns
    -------
    dict
        ``{"n", "mean", "ci95": [low, high], "wins", "per_seed"}``: the number of seeds, the mean gain
        with its 95 % Student-t interval (:func:`mean_ci`), the seeds where ``returns`` is the larger
        and the gain of each seed (a list). A reference return of 0 gives an infinite gain.

    Raises
    ------
    ValueError
        ``returns`` and ``reference`` differ in length, or are empty.
    """
    r = np.asarray(returns, dtype=float)
    ref = np.asarray(reference, dtype=float)
    if r.shape != ref.shape:
        raise ValueError(
            f"relative_gains: returns and reference must be per-seed values of the same seeds, got shapes "
            f"{r.shape} and {ref.shape}"
        )
    with np.errstate(divide="ignore", invalid="ignore"):
        g = (r - ref) / np.abs(ref)
    mean, half = mean_ci(g)
    return {
        "n": int(r.size),
        "mean": mean,
        "ci95": [mean - half, mean + half],
        "wins": int((r > ref).sum()),
        "per_seed": g.tolist(),
    }


def summarize(episodes: list[dict[str, Any]]) -> dict[str, Any]:
    """The statistics evaluate.py reports for one policy's episodes (:func:`run_episode`'s records).

    Parameters
    ----------
    episodes
        One record per seed, at least one.

    Returns
    -------
    dict
        ``returns``, ``mean_return`` with ``ci95_return`` ([low, high], :func:`mean_ci`), ``rms_tip``
        and ``max_tip`` over all the outputs after each step (m), and per seed ``rms_tip_per_seed``,
        ``max_tip_per_seed`` and ``x0_final_per_seed``.
    """
    returns = np.array([e["return"] for e in episodes])
    tips = [e["tip"][1:] for e in episodes]  # the outputs after each step (as the rewards)
    mean, half = mean_ci(returns)
    all_tips = np.concatenate(tips)
    return {
        "returns": returns.tolist(),
        "mean_return": mean,
        "rms_tip": float(np.sqrt(np.mean(all_tips**2))),
        "max_tip": float(np.max(np.abs(all_tips))),
        "ci95_return": [mean - half, mean + half],
        "rms_tip_per_seed": [float(np.sqrt(np.mean(t**2))) for t in tips],
        "max_tip_per_seed": [float(np.max(np.abs(t))) for t in tips],
        "x0_final_per_seed": [float(e["x0"][-1]) for e in episodes],
    }
