"""beam_agents.training.envs: the training envs keep the run's seeds whatever SB3 passes them."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from beam_agents.training.envs import TrainingSeeds
from beam_agents.training.seeds import train_seed

ENV_ID = "beam_env/SlidingMassBeam-v0"


def test_training_seeds_wrapper_ignores_vecenv_seeds() -> None:
    a = TrainingSeeds(gym.make(ENV_ID), first_seed=train_seed(3, 1))
    b = gym.make(ENV_ID)
    obs_a, _ = a.reset(seed=7)  # SB3 would pass the model seed; the training seed wins
    obs_b, _ = b.reset(seed=train_seed(3, 1))
    np.testing.assert_array_equal(obs_a, obs_b)
    state = a.rng_state()
    a2 = TrainingSeeds(gym.make(ENV_ID), first_seed=0)
    a2.set_rng_state(state)
    np.testing.assert_array_equal(a.reset(seed=11)[0], a2.reset(seed=99)[0])  # the same continued stream
