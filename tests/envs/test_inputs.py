"""Bad inputs of every kind raise clear errors."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest

from beam_env.envs import Scenario, get_scenario, register_scenario
from beam_env.physics import BeamParams, PhysicsOptions


@pytest.mark.parametrize(
    "action",
    [
        np.array([np.nan], dtype=np.float32),
        np.array([np.inf], dtype=np.float32),
        np.array([-np.inf]),
        [float("nan")],
    ],
)
def test_non_finite_actions_raise(env_id, action):
    env = gym.make(env_id)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(action)


@pytest.mark.parametrize(
    "action", [np.zeros(2, dtype=np.float32), np.zeros((1, 1)), 0.5, np.float32(0.2), "a", None, [[0.1]]]
)
def test_wrongly_shaped_actions_raise(env_id, action):
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError):
        env.step(action)


def test_lists_and_out_of_range_actions_are_accepted_and_clipped(env_id):
    env = gym.make(env_id, actuator_speed=1e3).unwrapped
    env.reset(seed=0)
    _, _, _, _, info = env.step([7.0])
    assert info["x0_command"] == env.x0_bounds[1] and info["x0"] == env.x0_bounds[1]
    _, _, _, _, info = env.step(np.array([-3], dtype=np.int64))
    assert info["x0_command"] == env.x0_bounds[0]


def test_step_before_reset_raises(env_id, env_cls):
    with pytest.raises(gym.error.ResetNeeded):
        gym.make(env_id).step(np.zeros(1, dtype=np.float32))
    with pytest.raises(RuntimeError, match="reset"):
        env_cls().step(np.zeros(1, dtype=np.float32))
    vec = gym.make_vec(env_id, num_envs=2)
    with pytest.raises(RuntimeError, match="reset"):
        vec.step(np.zeros((2, 1), dtype=np.float32))


def test_step_after_the_episode_ended_raises(env_id):
    env = gym.make(env_id, horizon=0.01)
    env.reset(seed=0)
    env.step(np.zeros(1, dtype=np.float32))
    _, _, term, trunc, _ = env.step(np.zeros(1, dtype=np.float32))
    assert trunc and not term
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(1, dtype=np.float32))


@pytest.mark.parametrize("x0", [-0.1, 0.0, 1.0, 1.5, 0.02, 0.99, math.nan, math.inf, "middle", True, [0.5]])
def test_x0_option_off_the_bounds_raises(env_id, x0):
    env = gym.make(env_id).unwrapped
    with pytest.raises(ValueError, match="x0"):
        env.reset(seed=0, options={"x0": x0})


def test_x0_option_sets_the_start(env_id):
    env = gym.make(env_id).unwrapped
    for x0 in (env.x0_bounds[0], 0.42, env.x0_bounds[1]):
        _, info = env.reset(seed=0, options={"x0": x0})
        assert info["x0"] == x0 and info["time"] == 0.0
    _, info = env.reset(seed=0, options={"x0": None})  # None: the scenario's start
    assert env.x0_bounds[0] <= info["x0"] <= env.x0_bounds[1]
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"x_0": 0.5})
    with pytest.raises(ValueError):
        env.reset(options=[("x0", 0.5)])


BAD_KEYWORDS = [
    {"scenario": "no-such-scenario"},
    {"scenario": 3},
    {"params": {"length": 1.0}},
    {"dt": 0.0},
    {"dt": -0.005},
    {"dt": math.nan},
    {"dt": "5 ms"},
    {"n_substeps": 0},
    {"n_substeps": 1.5},
    {"x0_bounds": (0.5, 0.4)},
    {"x0_bounds": (0.0, 0.5)},
    {"x0_bounds": (0.2, 1.2)},
    {"x0_bounds": (0.2,)},
    {"x0_bounds": "wide"},
    {"actuator_speed": 0.0},
    {"actuator_speed": math.inf},
    {"actuator_accel": -1.0},
    {"horizon": 0.0},
    {"horizon": 0.0123},  # not a whole number of steps
    {"effort_weight": -1.0},
    {"observe_modes": "yes"},
    {"observe_vibration": 1},
    {"preview": -1},
    {"preview": 2.5},
    {"preview_stride": 0},
    {"y_ref": 0.0},
    {"n_modes": 0},
    {"n_grid": 1},
    {"options": {"coriolis": True}},
    {"render_mode": "ansi"},
]


@pytest.mark.parametrize(
    "kwargs", BAD_KEYWORDS, ids=[next(iter(k)) + "=" + repr(v)[:12] for k in BAD_KEYWORDS for v in k.values()]
)
def test_bad_keywords_raise(env_id, kwargs):
    with pytest.raises(ValueError), warnings.catch_warnings():
        warnings.simplefilter("ignore")  # gym.make warns about an unknown render mode first
        gym.make(env_id, **kwargs)
    vector_kwargs = dict(kwargs)
    if kwargs.get("render_mode") == "ansi":
        vector_kwargs["render_mode"] = "human"  # the vector env renders rgb_array only
    with pytest.raises(ValueError):
        gym.make_vec(env_id, num_envs=2, **vector_kwargs)


def test_model_specific_keywords():
    with pytest.raises(ValueError, match="sliding-mass"):
        gym.make("beam_env/MovableSupportBeam-v0", options=PhysicsOptions(coriolis=True))
    with pytest.raises(ValueError):
        gym.make("beam_env/SlidingMassBeam-v0", x0_bounds=(0.001, 0.5))  # the block leaves the beam
    with pytest.raises(ValueError):
        gym.make_vec("beam_env/SlidingMassBeam-v0", num_envs=0)


def test_params_keyword_changes_the_physics(env_id):
    soft = gym.make(
        env_id, scenario="paper-fig5", params=BeamParams.paper(youngs_modulus=1.05e11), n_grid=101
    )
    stiff = gym.make(env_id, scenario="paper-fig5", n_grid=101)
    _, a = soft.reset(seed=0)
    _, b = stiff.reset(seed=0)
    assert a["tip_deflection"] == pytest.approx(2 * b["tip_deflection"], rel=1e-6)
    assert soft.unwrapped.y_ref == pytest.approx(2 * stiff.unwrapped.y_ref)


def test_bad_scenarios_raise():
    base = get_scenario("random-maneuver")
    for field, value in [
        ("maneuver", "spin"),
        ("horizon", -1.0),
        ("amplitude_range", (1.0, 0.5)),
        ("duration_range", (0.0, 1.0)),
        ("payloads", ()),
        ("payloads", (-1.0,)),
        ("profiles", ("linear",)),
        ("initial_shape", "bent"),
        ("x0_init", 1.5),
        ("n_moves", 0),
        ("actuator_speed", 0.0),
    ]:
        with pytest.raises(ValueError):
            Scenario(**{**base.__dict__, field: value})
    with pytest.raises(ValueError):
        register_scenario(Scenario(**{**base.__dict__, "duration_range": (0.2, 0.3)}))  # name taken
    with pytest.raises(ValueError):
        get_scenario("paper-fig8")
