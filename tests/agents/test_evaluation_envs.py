"""beam_agents.evaluation.envs: which env each policy of evaluate.py runs on."""

from __future__ import annotations

import gymnasium as gym
import pytest

from beam_agents.evaluation.envs import policy_envs
from beam_agents.files.env_kwargs import plain_env_kwargs
from beam_env.physics import BeamParams, PhysicsOptions

ENV_ID = "beam_env/SlidingMassBeam-v0"
TINY = {"n_grid": 101, "horizon": 0.05}


class Agent:
    """A policy trained on an env with these keywords (as SB3Policy.env_kwargs says)."""

    def __init__(self, env_kwargs: dict) -> None:
        self.env_kwargs = env_kwargs


def test_plain_env_kwargs_builds_the_objects_gym_make_takes() -> None:
    kw = plain_env_kwargs(
        {"options": {"coriolis": True}, "params": {"tip_mass": 1.0}, "x0_bounds": [0.1, 0.9]}
    )
    assert kw == {
        "options": PhysicsOptions(coriolis=True),
        "params": BeamParams.paper(tip_mass=1.0),
        "x0_bounds": (0.1, 0.9),
    }


def test_agents_share_their_env_and_the_others_join_them() -> None:
    env = gym.make(ENV_ID, **TINY)
    policies = {
        "fixed": object(),
        "a": Agent({**TINY, "actuator_speed": 0.2}),
        "b": Agent({**TINY, "actuator_speed": 0.2}),
    }
    where = policy_envs(ENV_ID, policies, env, {}, {})
    assert not where.mixed and where.of("fixed") is where.agent_envs["a"] is where.env
    assert where.run_kwargs["fixed"] == {**TINY, "actuator_speed": 0.2} == where.trained["b"]
    where.close()


def test_agents_on_different_envs_run_on_their_own() -> None:
    env = gym.make(ENV_ID, **TINY)
    policies = {"fixed": object(), "a": Agent({**TINY, "actuator_speed": 0.2}), "b": Agent(dict(TINY))}
    where = policy_envs(ENV_ID, policies, env, {}, {"note": 1})
    assert where.mixed and where.of("fixed") is env and where.of("a") is not where.of("b")
    assert where.run_kwargs["fixed"] == {"note": 1} and where.run_kwargs["a"] == {
        **TINY,
        "actuator_speed": 0.2,
        "note": 1,
    }
    where.close()


def test_asking_for_another_env_than_an_agents_is_an_error() -> None:
    env = gym.make(ENV_ID, **TINY)
    with pytest.raises(ValueError, match=r"actuator_speed \(0.2 trained, 1.0 asked\)"):
        policy_envs(ENV_ID, {"a": Agent({**TINY, "actuator_speed": 0.2})}, env, {"actuator_speed": 1.0}, {})
    env.close()
