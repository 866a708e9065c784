"""beam_agents.training.comparison: what the final comparison of a run prints (its numbers: tests/scripts)."""

from __future__ import annotations

import pytest

from beam_agents.evaluation.episodes import relative_gains
from beam_agents.training.comparison import compare_with_baselines, print_comparison


def results(with_best_fixed: bool) -> dict:
    agent, baseline, best = [-90.0, -110.0], [-100.0, -100.0], [-80.0, -120.0]
    entry = lambda name, r: {"name": name, "returns": r, "mean_return": sum(r) / 2, "ci95": 1.0}  # noqa: E731
    out = {
        "env": "beam_env/SlidingMassBeam-v0",
        "seeds": [20000, 20001],
        "policies": {"agent": entry("ppo", agent), "baseline": entry("baseline", baseline)},
        "difference": {"mean": 0.0, "ci95": 5.0, "agent_better_on": 1},
    }
    if with_best_fixed:
        out["best_fixed"] = entry("best-fixed", best)
        out["relative_gains"] = {
            "baseline": relative_gains(agent, baseline),
            "best-fixed": relative_gains(agent, best),
        }
    return out


def test_the_comparison_prints_the_gains_over_both_references(capsys) -> None:
    print_comparison(results(True))
    out = capsys.readouterr().out
    assert "paired difference (agent - baseline): +0.000 +/- 5.000 (95%), agent better on 1/2 seeds" in out
    assert "  best-fixed best-fixed" in out and "mean return   -100.000" in out
    # (-90 + 100) / 100 = +10 %, (-110 + 100) / 100 = -10 %: mean 0; vs best-fixed -12.5 % and +8.3 %
    assert "vs baseline       +0.0 % [-127.1, +127.1], agent better on 1/2 seeds" in out
    assert "vs best-fixed" in out and f"{100 * (-0.125 + 10 / 120) / 2:+7.1f} %" in out


def test_an_older_comparison_prints_as_it_did(capsys) -> None:
    print_comparison(results(False))
    out = capsys.readouterr().out
    assert "agent vs baseline on 2 validation seeds 20000-20001" in out and "best-fixed" not in out


def test_at_least_one_episode() -> None:
    with pytest.raises(ValueError, match="n_episodes must be >= 1"):
        compare_with_baselines(None, "beam_env/SlidingMassBeam-v0", {}, 0)
