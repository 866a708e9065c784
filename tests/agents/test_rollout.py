"""oracle-rollout (agents/references/rollout.py): its choice is the best of its candidates as the
single env plays them, and a rollout over the whole episode is never worse than its base policy (the rollout
algorithm's improvement property)."""

from __future__ import annotations

import copy

import gymnasium as gym
import numpy as np
import pytest

from beam_agents.evaluation.episodes import run_episode
from beam_agents.references.rollout import MOVES, RolloutBatch, RolloutOracle
from beam_agents.registry import load_policy
from beam_agents.training.imitation import labelled_rollouts

ENV = "beam_env/MovableSupportVibration-v0"
SHORT = {"horizon": 0.1}  # 20-step episodes


class _Park:
    """Command the high bound every step (the rollout's base policy with park = +1)."""

    name = "park"

    def reset(self, env=None):
        pass

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return np.array([1.0], np.float32), state


def _single_env_returns(env, first_actions, park_action, steps):
    """Each first action, then the park action, played on copies of the single env's state."""
    saved = env.unwrapped.get_state()
    out = []
    for a in first_actions:
        env.unwrapped.set_state(copy.deepcopy(saved))
        total = 0.0
        for j in range(steps):
            _, r, _, trunc, _ = env.step(np.array([a if j == 0 else park_action], np.float32))
            total += r
            if trunc:
                break
        out.append(total)
    env.unwrapped.set_state(saved)
    return np.array(out)


@pytest.mark.parametrize("seed", [30_000, 30_001])
def test_the_choice_is_the_best_candidate_as_the_single_env_plays_it(seed):
    """The batch's pick equals the argmax over the three first moves played on the single env (its
    own scalar path), from a state in the first move of the arm."""
    env = gym.make(ENV)
    env.reset(seed=seed)
    for _ in range(40):
        env.step(np.array([0.3], np.float32))
    cfg = env.unwrapped.config
    lo, hi = cfg.x0_bounds
    x0 = env.unwrapped.get_state()["batch"]["x0"][0]
    reach = cfg.actuator_speed * cfg.dt
    firsts = [2 * (x0 + m * reach - lo) / (hi - lo) - 1 for m in MOVES]
    horizon = 12
    returns = _single_env_returns(env, firsts, 1.0, horizon)
    ctl = RolloutBatch(cfg, 1, horizon, 1.0)
    target = ctl.targets(env.unwrapped.get_state()["batch"])[0]
    best = int(np.argmax(returns))
    assert target == pytest.approx(x0 + MOVES[best] * reach, abs=1e-6)
    assert returns.max() - returns.min() > 0  # the candidates differ: the test decides something


@pytest.mark.parametrize("seed", [30_010, 30_011, 30_012])
def test_a_rollout_over_the_whole_episode_is_never_worse_than_parking(seed):
    """With the horizon reaching the episode's end and park at the high bound, the base policy's own
    first move is always a candidate, so the rollout's return is at least parking's."""
    env = gym.make(ENV, **SHORT)
    rollout = run_episode(env, RolloutOracle(horizon=25, park=1.0), seed)["return"]
    park = run_episode(env, _Park(), seed)["return"]
    assert rollout >= park - 1e-12 * abs(park)


def test_dagger_labels_are_the_teachers_steps_of_full_speed_travel():
    """With the student's largest command two steps of travel, a full-speed step is the label 0.5."""
    env = gym.make(ENV)
    cfg = env.unwrapped.config
    relative = 4 * cfg.actuator_speed * cfg.dt / (cfg.x0_bounds[1] - cfg.x0_bounds[0])
    x, y = labelled_rollouts(ENV, SHORT, np.array([30_020, 30_021]), relative, None, 0.0, "oracle-rollout")
    assert x.shape[0] == y.shape[0] == 40
    inside = np.abs(x[:, 2]) < 0.9  # away from the bounds, where a step is cut short
    assert np.all(np.isclose(np.abs(y[inside]), 0.5, atol=1e-4) | np.isclose(y[inside], 0.0, atol=1e-4))
    assert np.any(np.abs(y) > 0.4)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [({"horizon": 0}, "horizon"), ({"park": 1.5}, "park must be"), ({"park": True}, "park must be")],
)
def test_bad_settings_name_the_setting(kwargs, message):
    with pytest.raises(ValueError, match=message):
        RolloutOracle(**kwargs)


def test_the_registry_knows_it_and_it_needs_the_env():
    policy = load_policy("oracle-rollout", ENV)
    assert isinstance(policy, RolloutOracle) and policy.needs_env
    with pytest.raises(ValueError, match="needs the env"):
        policy.predict(np.zeros(9, np.float32))
