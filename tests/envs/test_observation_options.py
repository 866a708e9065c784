"""The optional observation entries: the tip vibration and the preview of the arm's plan."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from beam_env.envs.config import OBS_NAMES

N = len(OBS_NAMES)
G = 9.81


def _rollout(env, steps, seed=0):
    obs, info = env.reset(seed=seed)
    rows = [(obs, info)]
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        obs, _, _, _, info = env.step(rng.uniform(-1, 1, 1).astype(np.float32))
        rows.append((obs, info))
    return rows


@pytest.mark.parametrize("options", [{"observe_vibration": True}, {"preview": 4, "preview_stride": 2}])
def test_checkers_pass_without_warnings(env_id, options):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make(env_id, scenario="fast-indexing", **options)
        check_env(env.unwrapped)
        sb3_check_env(env.unwrapped)


def test_defaults_leave_the_observation_unchanged(env_id):
    plain = _rollout(gym.make(env_id, scenario="fast-indexing"), 40)
    extra = _rollout(gym.make(env_id, scenario="fast-indexing", observe_vibration=True, preview=5), 40)
    for (a, ia), (b, ib) in zip(plain, extra, strict=True):
        np.testing.assert_array_equal(a, b[:N])  # the first entries are the plain env's
        assert ia == ib


def test_vibration_entry_is_the_info_key(env_id):
    env = gym.make(env_id, scenario="fast-indexing", observe_vibration=True, observe_modes=True)
    y_ref = env.unwrapped.config.y_ref
    assert env.unwrapped.config.extra_observation_names()[-1] == "tip_vibration"
    for obs, info in _rollout(env, 80):
        assert obs.shape == (N + 16 + 1,)
        assert obs[-1] == np.float32(info["tip_vibration"] / y_ref)
        assert obs[-1] == np.float32((info["tip_deflection"] - info["tip_static"]) / y_ref)


def test_preview_is_the_arm_plan_ahead(env_id):
    """Entry j at step k is theta_ddot at (k + j s) dt, read from the episode's own arm motion, scaled
    by g / l; the arm's current theta_ddot (entry 7) catches up with the preview s j steps later."""
    p, s = 4, 3
    env = gym.make(env_id, preview=p, preview_stride=s)
    cfg = env.unwrapped.config
    rows = _rollout(env, cfg.n_steps)
    arm = env.unwrapped.batch.episodes[0].arm
    scale = G / cfg.params.length
    for k, (obs, info) in enumerate(rows):
        times = (k + s * np.arange(1, p + 1)) * cfg.dt
        np.testing.assert_allclose(obs[N : N + p], arm.theta_ddot(times) / scale, rtol=1e-6, atol=1e-7)
        assert obs[N + p] == np.float32(info["tip_mass"] / (cfg.params.mass_per_length * cfg.params.length))
        if k + s < len(rows):
            assert rows[k + s][0][7] == pytest.approx(obs[N], rel=1e-5, abs=1e-6)
    assert any(abs(o[N]) > 0.1 for o, _ in rows)  # the tier's moves show in the preview


def test_preview_follows_the_payload_of_pick_and_release():
    env = gym.make("beam_env/SlidingMassVibration-v0", scenario="pick-and-release", preview=2)
    seen = {float(obs[-1]) for obs, _ in _rollout(env, env.unwrapped.config.n_steps)}
    assert len(seen) >= 2  # picked and released: the payload entry changes within the episode


def test_state_round_trip_and_vector_env_equal_single(env_id):
    kw = {"scenario": "fast-indexing", "observe_vibration": True, "preview": 3}
    single = gym.make(env_id, **kw).unwrapped
    single.reset(seed=5)
    for _ in range(30):
        single.step(np.array([0.3], np.float32))
    state = single.get_state()
    a = single.step(np.array([-0.2], np.float32))[0]
    single.set_state(state)
    b = single.step(np.array([-0.2], np.float32))[0]
    np.testing.assert_array_equal(a, b)
    vec = gym.make_vec(env_id, num_envs=2, **kw)
    obs, _ = vec.reset(seed=5)
    one = gym.make(env_id, **kw)
    o1, _ = one.reset(seed=6)
    np.testing.assert_array_equal(obs[1], o1)
    for _ in range(20):
        obs, *_ = vec.step(np.full((2, 1), 0.1, np.float32))
        o1, *_ = one.step(np.array([0.1], np.float32))
        np.testing.assert_array_equal(obs[1], o1)
