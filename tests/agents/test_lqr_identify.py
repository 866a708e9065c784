"""``lqr-identify``: candidate plants scored against the -v1 instruments, then the park and the LQR."""

import gymnasium as gym
import numpy as np
import pytest

import beam_env  # noqa: F401
from beam_agents.references.lqr_identify import IdentifyLQR

V1 = "beam_env/SlidingMassVibration-v1"
SMALL = {"n_grid": 101, "horizon": 0.5}


def _play(policy, env, seed, steps=None):
    obs, _ = env.reset(seed=seed)
    policy.reset(env)
    total, k = 0.0, 0
    while steps is None or k < steps:
        a, _ = policy.predict(obs)
        obs, r, terminated, truncated, _ = env.step(a)
        total, k = total + r, k + 1
        if terminated or truncated:
            break
    return total


@pytest.mark.parametrize("seed", [3, 4])
def test_with_exact_instruments_it_finds_the_true_plant_and_its_state(seed):
    """Noise-free instruments: the true plant's candidate reads what the env reads, so it scores 0
    and is the best; the env is deterministic, so that candidate's state is the env's (to the float32
    rounding of the encoder's first reading, where the candidates start: 1e-9 m, so 1e-6 of the state)."""
    env = gym.make(V1, sensor_noise=0.0, **SMALL)
    policy = IdentifyLQR(identify=5)
    _play(policy, env, seed, steps=30)
    inner = env.unwrapped
    true = inner.episode.plant.levels
    best = int(np.argmin(policy._score))
    assert policy._levels[best] == true
    assert policy._score[best] == 0.0
    state = inner.get_state()["batch"]
    candidate = policy._bank.get_state()
    assert candidate["idx"][best] == state["idx"][0]
    assert abs(candidate["x0"][best] - state["x0"][0]) < 1e-8
    for name in ("q", "qdot"):
        scale = np.abs(state[name][0]).max()
        np.testing.assert_allclose(candidate[name][best], state[name][0], rtol=0, atol=1e-6 * scale)


def test_on_the_v1_loop_it_acts_and_repeats():
    env = gym.make(V1, **SMALL)
    policy = IdentifyLQR()
    first, second = _play(policy, env, 7), _play(policy, env, 7)
    assert np.isfinite(first) and first == second


def test_it_refuses_what_it_cannot_identify_or_steer():
    with pytest.raises(ValueError, match="randomize"):
        IdentifyLQR().reset(gym.make(V1, randomize=False, **SMALL))
    with pytest.raises(ValueError, match="Coriolis"):
        IdentifyLQR().reset(gym.make("beam_env/MovableSupportVibration-v1", **SMALL))
    with pytest.raises(ValueError, match="identify"):
        IdentifyLQR(identify=0)
    with pytest.raises(ValueError, match="needs the env"):
        IdentifyLQR().predict(np.zeros(3, np.float32))
