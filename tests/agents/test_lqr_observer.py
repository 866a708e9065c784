"""``lqr-observer``: oracle-lqr's LQR through the -v1 observer, on what a controller has."""

import gymnasium as gym
import numpy as np
import pytest

import beam_env  # noqa: F401
from beam_agents.references.lqr_observer import ObserverLQR
from beam_agents.registry import load_policy

V1 = "beam_env/SlidingMassVibration-v1"
SMALL = {"n_grid": 101, "horizon": 0.5}


def _episode(policy, env, seed):
    obs, _ = env.reset(seed=seed)
    policy.reset(env)
    total, actions = 0.0, []
    while True:
        a, _ = policy.predict(obs)
        actions.append(float(a[0]))
        obs, r, terminated, truncated, _ = env.step(a)
        total += r
        if terminated or truncated:
            return total, np.array(actions)


@pytest.mark.parametrize("seed", [1, 2])
def test_with_exact_instruments_and_the_nominal_plant_it_is_oracle_lqr(seed):
    """No sensor noise and no randomized plant, the default latency: the observer reconstructs the
    modal state exactly and predicts over the latency with the exact model, so the commands are
    oracle-lqr's (which reads the env's true state) to float32 rounding."""
    env = gym.make(V1, randomize=False, sensor_noise=0.0, **SMALL)
    r_oracle, a_oracle = _episode(load_policy("oracle-lqr", V1), env, seed)
    r_obs, a_obs = _episode(load_policy("lqr-observer", V1), env, seed)
    np.testing.assert_allclose(a_obs, a_oracle, atol=1e-6)
    assert abs(r_obs - r_oracle) <= 1e-6 * abs(r_oracle)


def test_on_the_v1_loop_it_acts_and_repeats():
    env = gym.make(V1, **SMALL)
    policy = ObserverLQR()
    first = _episode(policy, env, 7)
    second = _episode(policy, env, 7)
    assert np.isfinite(first[0]) and np.all(np.abs(first[1]) <= 1.0)
    assert first[0] == second[0] and np.array_equal(first[1], second[1])


def test_it_refuses_what_it_cannot_read_or_steer():
    with pytest.raises(ValueError, match="sensors=True"):
        ObserverLQR().reset(gym.make("beam_env/SlidingMassVibration-v0", n_grid=101))
    with pytest.raises(ValueError, match="Coriolis"):
        ObserverLQR().reset(gym.make("beam_env/MovableSupportVibration-v1", n_grid=101))
    with pytest.raises(ValueError, match="process_noise"):
        ObserverLQR(process_noise=-1.0)
    with pytest.raises(ValueError, match="needs the env"):
        ObserverLQR().predict(np.zeros(3, np.float32))
