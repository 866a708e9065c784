"""benchmarks/tier_agent_probe.py: its training-only wrappers do what its record says they do."""

from __future__ import annotations

import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))

import tier_agent_probe as probe  # noqa: E402

from beam_agents.native_vec_env import NativeVecEnv  # noqa: E402

ENV_ID = "beam_env/SlidingMassVibration-v0"
KW = {"horizon": 0.5, "n_grid": 201}  # 100 steps (the first move starts by 0.25 s) on a coarse grid
N_STEPS = 100


def fixed_return(seed: int, episode: int) -> float:
    """The return of holding the starting x0 in the ``episode``-th episode (0, 1, ...) of a single env
    reset with ``seed`` first and without a seed after (as the vector env's autoreset draws them)."""
    env = gym.make(ENV_ID, **KW)
    for k in range(episode + 1):
        obs, _ = env.reset(seed=seed) if k == 0 else env.reset()
        hold = obs[probe.X0 : probe.X0 + 1].copy()
        total, done = 0.0, False
        while not done:
            obs, r, terminated, truncated, _ = env.step(hold)
            total, done = total + float(r), terminated or truncated
    return total


def test_episode_scale_divides_by_the_fixed_return_of_the_same_episode() -> None:
    main = NativeVecEnv(ENV_ID, 2, seed=7, env_kwargs=KW, fixed_seeds=True)
    shadow = NativeVecEnv(ENV_ID, 2, seed=7, env_kwargs=KW, fixed_seeds=True)
    venv = probe.EpisodeScale(main, shadow, N_STEPS, repeat=1)
    venv.reset()
    for episode in range(2):  # the second: after the autoresets of both the main and the shadow env
        expected = [max(abs(fixed_return(7 + i, episode)) / N_STEPS, 1e-6) for i in range(2)]
        np.testing.assert_allclose(venv.scale, expected, rtol=1e-6)  # SB3 VecEnv rewards are float32
        for k in range(N_STEPS):  # play the episode out (any actions: the scale is the fixed policy's)
            _, _, dones, _ = venv.step(np.zeros((2, 1), np.float32))
            assert dones.all() == (k == N_STEPS - 1)


@pytest.mark.parametrize("t", [0.0, 0.05, 1.0])
def test_plan_features_describe_the_episode_moves(t: float) -> None:
    env = gym.make(ENV_ID)
    env.reset(seed=3)
    ep = env.unwrapped.episode
    f = probe.plan_features(ep, t)
    moves = sorted(ep.moves, key=lambda m: m.t_start)
    assert f.shape == (probe.N_PLAN,) and len(moves) == 2
    for k, m in enumerate(moves):
        assert f[3 * k] == pytest.approx(np.clip((t - m.t_start) / 0.3, -3, 3))
        assert f[3 * k + 1] == pytest.approx(m.duration / 0.3)
        assert f[3 * k + 2] == pytest.approx((m.stop - m.start) / 0.35)
    assert f[-1] == pytest.approx(ep.tip_mass)


def test_episode_scale_rewards_are_the_env_rewards_over_the_scale() -> None:
    main = NativeVecEnv(ENV_ID, 2, seed=3, env_kwargs=KW, fixed_seeds=True)
    shadow = NativeVecEnv(ENV_ID, 2, seed=3, env_kwargs=KW, fixed_seeds=True)
    plain = NativeVecEnv(ENV_ID, 2, seed=3, env_kwargs=KW, fixed_seeds=True)
    venv = probe.EpisodeScale(main, shadow, N_STEPS, repeat=1)
    venv.reset()
    plain.reset()
    rng = np.random.default_rng(0)
    for _ in range(10):
        a = rng.uniform(-1, 1, (2, 1)).astype(np.float32)
        _, r, _, _ = venv.step(a)
        _, r_plain, _, _ = plain.step(a)
        np.testing.assert_allclose(r, (r_plain / venv.scale).astype(np.float32), rtol=1e-6)
