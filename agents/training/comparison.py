"""The final comparison of a run: its agent against the baselines on the validation seeds.

``comparison.json`` holds the agent and the stepwise baseline (``policies``), their paired
difference (``difference``), the per-episode best constant position (``best_fixed``, the
``best-fixed`` policy of :mod:`beam_agents.registry`), the agent's per-seed relative gains over each
(``relative_gains``, as :mod:`benchmarks.vibration_tier` reports them) and the baseline on the
evaluation seeds (``baseline_on_evaluation_seeds``: the reference line of the learning curve).
"""

from __future__ import annotations

import json
import time
from typing import Any

import numpy as np

from beam_agents.evaluation.episodes import mean_ci, relative_gains, run_episode
from beam_agents.files.atomic import atomic_text
from beam_agents.files.run_directory import RunDirectory
from beam_agents.training.run_config import RunConfig
from beam_agents.training.seeds import evaluation_seeds, validation_seeds

__all__ = ["compare_with_baselines", "episode_returns", "final_comparison", "print_comparison"]


def episode_returns(policy: Any, env_id: str, env_kwargs: dict[str, Any], seeds: list[int]) -> list[float]:
    """The return of each episode ``reset(seed=s)`` (:func:`beam_agents.evaluation.episodes.run_episode`).

    Parameters
    ----------
    policy
        A policy of the project's protocol.
    env_id, env_kwargs
        The env, ``gym.make(env_id, **env_kwargs)``.
    seeds
        One episode per seed.
    """
    import gymnasium as gym

    env = gym.make(env_id, **env_kwargs)
    try:
        return [run_episode(env, policy, s)["return"] for s in seeds]
    finally:
        env.close()


def _entry(
    policy: Any, label: str, env_id: str, env_kwargs: dict[str, Any], seeds: list[int]
) -> dict[str, Any]:
    t0 = time.perf_counter()
    returns = episode_returns(policy, env_id, env_kwargs, seeds)
    mean, half = mean_ci(returns)
    return {
        "name": getattr(policy, "name", label),
        "returns": returns,
        "mean_return": mean,
        "ci95": half,
        "wall_s": time.perf_counter() - t0,
    }


def compare_with_baselines(
    agent: Any, env_id: str, env_kwargs: dict[str, Any], n_episodes: int
) -> dict[str, Any]:
    """The agent, the stepwise baseline and the best constant position on the validation seeds.

    Parameters
    ----------
    agent
        The trained agent (a policy).
    env_id, env_kwargs
        The env it was trained on.
    n_episodes
        Validation episodes (seeds :func:`beam_agents.training.seeds.validation_seeds`), >= 1.

    Returns
    -------
    dict
        ``{"env", "seeds", "policies": {"agent", "baseline"}, "difference", "best_fixed",
        "relative_gains": {"baseline", "best-fixed"}}``: each policy's returns, mean with its 95 %
        half-width and wall time; the paired difference agent - baseline (``mean``, ``ci95``
        half-width, ``agent_better_on``); the best-fixed policy's entry; the agent's per-seed
        relative gains over each reference (:func:`beam_agents.evaluation.episodes.relative_gains`).

    Raises
    ------
    ValueError
        ``n_episodes`` < 1.
    """
    from beam_agents.registry import load_policy

    if n_episodes < 1:
        raise ValueError(f"n_episodes must be >= 1, got {n_episodes}")
    seeds = validation_seeds(n_episodes)
    results: dict[str, Any] = {"env": env_id, "seeds": seeds, "policies": {}}
    for label, policy in (("agent", agent), ("baseline", load_policy("baseline", env_id))):
        results["policies"][label] = _entry(policy, label, env_id, env_kwargs, seeds)
    agent_returns = results["policies"]["agent"]["returns"]
    diff = np.subtract(agent_returns, results["policies"]["baseline"]["returns"])
    mean, half = mean_ci(diff)
    results["difference"] = {"mean": mean, "ci95": half, "agent_better_on": int((diff > 0).sum())}
    results["best_fixed"] = _entry(load_policy("best-fixed", env_id), "best-fixed", env_id, env_kwargs, seeds)
    results["relative_gains"] = {
        "baseline": relative_gains(agent_returns, results["policies"]["baseline"]["returns"]),
        "best-fixed": relative_gains(agent_returns, results["best_fixed"]["returns"]),
    }
    return results


def final_comparison(run_dir: RunDirectory, cfg: RunConfig) -> dict[str, Any]:
    """Compare the run's best model with the baselines and write ``comparison.json``.

    The baseline's returns on the evaluation seeds are added (``baseline_on_evaluation_seeds``).

    Parameters
    ----------
    run_dir
        The run (its ``best_model.zip``, or ``model.zip``, is the agent).
    cfg
        Its settings (``compare_episodes`` >= 1 validation episodes).

    Returns
    -------
    dict
        What ``comparison.json`` holds (:func:`compare_with_baselines`, and the evaluation seeds').
    """
    from beam_agents.learned.sb3_policy import load_sb3_policy
    from beam_agents.registry import load_policy

    if cfg.algo == "es":
        from beam_agents.training.es_run import load_run_policy

        agent = load_run_policy(run_dir)
    else:
        agent = load_sb3_policy(run_dir.path, cfg.env_id, name=f"{cfg.algo} (best_model.zip)")
    results = compare_with_baselines(agent, cfg.env_id, cfg.env_kwargs, cfg.compare_episodes)
    seeds = evaluation_seeds(cfg.eval_episodes)
    returns = episode_returns(load_policy("baseline", cfg.env_id), cfg.env_id, cfg.env_kwargs, seeds)
    results["baseline_on_evaluation_seeds"] = {"seeds": seeds, "returns": returns,
                                               "mean_return": float(np.mean(returns))}  # fmt: skip
    atomic_text(run_dir.comparison_file, json.dumps(results, indent=1) + "\n")
    return results


def print_comparison(results: dict[str, Any]) -> None:
    """Print :func:`compare_with_baselines`'s results (a comparison.json without the best-fixed
    entries, from an older run, prints without them)."""
    seeds = results["seeds"]
    print(f"\nagent vs baseline on {len(seeds)} validation seeds {seeds[0]}-{seeds[-1]} ({results['env']}):")
    for label in ("agent", "baseline"):
        p = results["policies"][label]
        print(f"  {label:<9} {p['name']:<32} mean return {p['mean_return']:10.3f} +/- {p['ci95']:.3f}")
    d = results["difference"]
    verdict = (
        "the agent is better"
        if d["mean"] - d["ci95"] > 0
        else "the baseline is better"
        if d["mean"] + d["ci95"] < 0
        else "no clear difference"
    )
    print(
        f"  paired difference (agent - baseline): {d['mean']:+.3f} +/- {d['ci95']:.3f} (95%), "
        f"agent better on {d['agent_better_on']}/{len(seeds)} seeds: {verdict}"
    )
    if "best_fixed" not in results:
        return
    p = results["best_fixed"]
    print(f"  best-fixed {p['name']:<31} mean return {p['mean_return']:10.3f} +/- {p['ci95']:.3f}")
    print("  per-seed relative gain of the agent, (R_agent - R_other) / |R_other|, mean [95% t interval]:")
    for other, g in results["relative_gains"].items():
        print(
            f"    vs {other:<11} {100 * g['mean']:+7.1f} % [{100 * g['ci95'][0]:+.1f}, "
            f"{100 * g['ci95'][1]:+.1f}], agent better on {g['wins']}/{g['n']} seeds"
        )
