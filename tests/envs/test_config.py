"""BeamConfig: the one list of the env's settings."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import pytest

from beam_env.envs import MovableSupportBeamEnv, SlidingMassBeamEnv
from beam_env.envs.config import BeamConfig
from beam_env.envs.scenarios import get_scenario


def test_a_config_is_resolved_once_and_for_all(env_id):
    cfg = gym.make(env_id, dt=0.01, horizon=1.0).unwrapped.config
    again = BeamConfig(**{f.name: getattr(cfg, f.name) for f in dataclasses.fields(cfg)})
    assert again == cfg
    assert cfg.n_steps == 100 and cfg.scenario is get_scenario(cfg.scenario.name)
    # the keywords make the same env again (what the planners' clones do)
    clone = type(gym.make(env_id).unwrapped)(**cfg.keywords())
    assert clone.config == cfg


def test_unknown_keywords_are_named(env_id):
    with pytest.raises(ValueError, match=r"unknown keyword\(s\) \['n_gird'\]"):
        gym.make(env_id, n_gird=11)
    # also a TypeError, as Python's own: libraries that probe for optional keywords catch that
    with pytest.raises(TypeError, match="unexpected keyword argument 'frameskip'"):
        gym.make(env_id, frameskip=4)
    with pytest.raises(TypeError, match="unexpected keyword argument 'frameskip'"):
        gym.make_vec(env_id, num_envs=2, frameskip=4)


@pytest.mark.parametrize("cls", [MovableSupportBeamEnv, SlidingMassBeamEnv])
def test_every_setting_is_documented_in_the_env_docstring(cls):
    for name in BeamConfig.ENV_KEYWORDS:
        assert f"``{name}``" in cls.__doc__, name
