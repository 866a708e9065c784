"""The modal observer: with exact instruments and the nominal plant it converges to the true modal
state from a wrong start, through the latency; its settings are checked."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import beam_env  # noqa: F401
from beam_agents.observer import ModalObserver

V1 = {"support": "beam_env/MovableSupportVibration-v1", "mass": "beam_env/SlidingMassVibration-v1"}


@pytest.mark.parametrize("kind", ["support", "mass"])
@pytest.mark.parametrize("delay", [0, 2])
def test_converges_to_the_true_modal_state_without_noise_or_model_error(kind, delay):
    env = gym.make(
        V1[kind], n_grid=101, sensor_noise=0.0, randomize=False, observation_delay=delay, horizon=0.6
    )
    obs, _ = env.reset(seed=5)
    observer = ModalObserver(env.unwrapped.config)
    observer.reset(env, obs)
    observer.z = np.zeros_like(observer.z)  # a wrong start: the beam at rest undeflected
    observer.P = np.eye(observer.z.size) * (observer.q_ref * 100.0) ** 2
    errors = []
    rng = np.random.default_rng(0)
    for _ in range(env.unwrapped.config.n_steps):
        a = rng.uniform(-1, 1, 1).astype(np.float32)
        obs, *_ = env.step(a)
        observer.update(obs, a)
        true = env.unwrapped.get_state()["batch"]
        scale = np.abs(true["q"][0]).max()
        errors.append(np.abs(observer.q - true["q"][0]).max() / scale)
    assert errors[0] > 0.1  # it did start wrong
    assert max(errors[-20:]) < 1e-4  # and ends on the true state (the error falls by 4 orders or more)


def test_refuses_a_config_without_sensors():
    env = gym.make(V1["mass"], n_grid=101, sensors=False)
    with pytest.raises(ValueError, match="sensors=True"):
        ModalObserver(env.unwrapped.config)
    with pytest.raises(ValueError, match="process_noise"):
        ModalObserver(gym.make(V1["mass"], n_grid=101).unwrapped.config, process_noise=-1)
