"""ActionRepeat: one decision = `repeat` env steps, the same return as holding the action by hand."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from beam_env.envs import ActionRepeat


def test_a_decision_is_the_sum_of_its_held_steps(env_id: str) -> None:
    """The oracle: the plain env stepped by hand with each action held `repeat` times."""
    repeat = 7  # 400 steps are 57 decisions of 7 and a last one of 1
    plain, wrapped = gym.make(env_id), ActionRepeat(gym.make(env_id), repeat)
    rng = np.random.default_rng(0)
    obs_w, _ = wrapped.reset(seed=11)
    obs_p, _ = plain.reset(seed=11)
    np.testing.assert_array_equal(obs_w, obs_p)
    n_decisions, n_steps, done = 0, 0, False
    while not done:
        action = rng.uniform(-1, 1, size=1).astype(np.float32)
        obs_w, reward_w, term_w, trunc_w, info_w = wrapped.step(action)
        expected, inner = 0.0, 0
        while inner < repeat:
            obs_p, reward_p, term_p, trunc_p, info_p = plain.step(action)
            expected += float(reward_p)
            inner += 1
            if term_p or trunc_p:
                break
        n_decisions, n_steps = n_decisions + 1, n_steps + inner
        assert reward_w == expected and isinstance(reward_w, float)
        np.testing.assert_array_equal(obs_w, obs_p)
        assert (term_w, trunc_w) == (term_p, trunc_p) and info_w == info_p
        done = term_w or trunc_w
    horizon = plain.unwrapped.config.n_steps
    assert n_steps == horizon and n_decisions == math.ceil(horizon / repeat) and trunc_w


def test_repeat_one_is_the_plain_env() -> None:
    env_id = "beam_env/SlidingMassBeam-v0"
    plain, wrapped = gym.make(env_id), ActionRepeat(gym.make(env_id), 1)
    plain.reset(seed=3)
    wrapped.reset(seed=3)
    for a in (-1.0, 0.3, 1.0):
        action = np.array([a], dtype=np.float32)
        obs_w, *rest_w = wrapped.step(action)
        obs_p, *rest_p = plain.step(action)
        np.testing.assert_array_equal(obs_w, obs_p)
        assert rest_w == rest_p


def test_checkers_pass_without_warnings(env_id: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # Gymnasium's checker says so of every wrapped env (it wants env.unwrapped); all else is an error
        warnings.filterwarnings("ignore", message=".*is different from the unwrapped version")
        check_env(ActionRepeat(gym.make(env_id).unwrapped, 5), skip_render_check=True)
        sb3_check_env(ActionRepeat(gym.make(env_id).unwrapped, 5))


@pytest.mark.parametrize("bad", [0, -3, 2.5, True, "10", None])
def test_bad_repeat_is_refused(bad: object) -> None:
    with pytest.raises(ValueError, match=r"repeat must be an integer >= 1.*got"):
        ActionRepeat(gym.make("beam_env/SlidingMassBeam-v0"), bad)  # type: ignore[arg-type]
