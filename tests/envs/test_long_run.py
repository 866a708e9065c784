"""1e5 random steps stay finite with bounded energy; the vibration is damped."""

from __future__ import annotations

import gymnasium as gym
import numpy as np


def test_1e5_random_steps_stay_finite_and_bounded(env_id):
    n_envs, n_steps = 250, 402  # 100 500 env-steps: a whole 2 s episode per beam, then an autoreset
    vec = gym.make_vec(env_id, num_envs=n_envs)
    obs, info = vec.reset(seed=123)
    rng = np.random.default_rng(0)
    max_energy = 0.0
    n_truncated = 0
    for _ in range(n_steps):
        obs, reward, term, trunc, info = vec.step(rng.uniform(-1.5, 1.5, (n_envs, 1)).astype(np.float32))
        assert np.all(np.isfinite(obs)) and np.all(np.isfinite(reward))
        assert np.all(np.isfinite(info["energy"])) and np.all(info["energy"] >= 0.0)
        assert np.all(np.abs(obs) < 1e3)  # far inside the clipping bound
        max_energy = max(max_energy, float(info["energy"].max()))
        n_truncated += int(trunc.sum())
        assert not term.any()
    assert n_truncated == n_envs
    # Bound: a few times the strain energy of the largest static deflection the loads can cause.
    # The random maneuver's peak theta_ddot is 5.77 (pi/2) / 0.4^2 = 57 rad/s^2, under 7 g at the
    # tip with gravity; the 3 kg cantilever's static energy at 1 g is ~10 mJ, so ~0.5 J at 7 g.
    # Measured maxima: 0.15 J (support) and 0.38 J (block).
    assert max_energy < 2.0


def test_vibration_decays_after_the_maneuver(env_id):
    env = gym.make(env_id, horizon=4.0).unwrapped
    _, info = env.reset(seed=4, options={"x0": 0.5})
    t_stop = env.episode.moves[-1].t_stop
    times, tip_velocity, energy = [], [], []
    for _ in range(env.config.n_steps):
        _, _, _, trunc, info = env.step(env.action_for(0.5))  # hold the support or block still
        times.append(info["time"])
        tip_velocity.append(abs(info["tip_velocity"]))
        energy.append(info["energy"])
    times, tip_velocity = np.array(times), np.array(tip_velocity)
    early = tip_velocity[(times > t_stop) & (times < t_stop + 0.3)].max()
    late = tip_velocity[times > times[-1] - 0.3].max()
    # 1% modal damping: the fundamental (>= 25 Hz) decays by exp(-zeta omega t) over >= 2.3 s
    assert late < 0.5 * early
    assert trunc
