"""The functional form (:class:`~beam_env.envs.functional.BeamFuncEnv`) and the state value
(:class:`~beam_env.envs.state.BatchState`): the same numbers as the stateful envs, bit for bit, and
no call changes the state it is given."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest

import beam_env  # noqa: F401  (registers the ids)
from beam_env.envs.functional import BeamFuncEnv
from beam_env.envs.state import BatchState

SMALL = {"n_grid": 101}


def _copy(state: BatchState) -> dict:
    return {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in state.items()}


def _same(a, b) -> bool:
    return all(
        (a[k] is None and b[k] is None)
        or (np.array_equal(a[k], b[k]) if isinstance(a[k], np.ndarray) else a[k] == b[k])
        for k in a
    )


@pytest.mark.parametrize(
    "env_id", ["beam_env/SlidingMassVibration-v0", "beam_env/MovableSupportVibration-v1"]
)
def test_functional_steps_as_the_env_and_leaves_its_input(env_id):
    env = gym.make(env_id, **SMALL).unwrapped
    f = BeamFuncEnv(env_id, **SMALL)
    obs, info = env.reset(seed=7)
    # the env's reset draws from np_random seeded 7; initial() from the same generator
    s = f.initial(np.random.Generator(np.random.PCG64(7)))
    assert f.observation(s).tobytes() == obs.tobytes()
    assert f.state_info(s) == info
    rng = np.random.default_rng(3)
    for t in range(40):
        a = rng.uniform(-1.2, 1.2, 1).astype(np.float32)
        before = _copy(s)
        s_next = f.transition(s, a)
        assert _same(before, s), f"transition changed its input at step {t}"
        obs, r, term, trunc, info = env.step(a)
        assert f.observation(s_next).tobytes() == obs.tobytes(), t
        assert f.reward(s, a, s_next) == r, t
        assert f.state_info(s_next) == info, t
        assert f.terminal(s_next) is term is False and f.truncated(s_next) == trunc
        again = f.transition(s, a)  # the same state and action: the same next state
        assert _same(dict(again.items()), dict(s_next.items()))
        s = s_next
    assert _same(dict(env.get_state()["batch"].items()), dict(s.items()))


def test_functional_of_n_beams_as_the_vector_env():
    env_id = "beam_env/SlidingMassBeam-v0"
    vec = gym.make_vec(env_id, 3, vectorization_mode="vector_entry_point", **SMALL).unwrapped
    vec.reset(seed=[11, 12, 13])
    f = BeamFuncEnv(vec.config, n=3)
    s = f.transition(vec.get_state()["batch"], np.zeros((3, 1), dtype=np.float32))
    obs, r, *_ = vec.step(np.zeros((3, 1), dtype=np.float32))
    assert f.observation(s).tobytes() == obs.tobytes()
    assert f.reward(s, None, s).tobytes() == r.tobytes()


def test_state_is_a_frozen_mapping_and_a_dict_of_it_restores():
    env = gym.make("beam_env/SlidingMassBeam-v0", **SMALL).unwrapped
    env.reset(seed=1)
    state = env.get_state()
    s = state["batch"]
    assert isinstance(s, BatchState) and s.n == 1
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.x0 = np.zeros(1)  # type: ignore[misc]
    assert list(s)[:3] == ["q", "qdot", "idx"] and "sensed" not in s and s["config"] is env.config
    env.step(np.array([0.3], dtype=np.float32))
    env.set_state({**state, "batch": dict(s.items())})  # a plain dict of its fields, as older versions saved
    assert env.batch.steps[0] == 0
    moved = dataclasses.replace(s, x0=s.x0 + 0.01)
    assert moved.x0[0] != s.x0[0]


def test_functional_refuses_what_does_not_fit():
    f = BeamFuncEnv("beam_env/SlidingMassBeam-v0", **SMALL)
    s = f.initial(0)
    with pytest.raises(ValueError, match="finite"):
        f.transition(s, np.array([np.nan], dtype=np.float32))
    with pytest.raises(ValueError, match="shape"):
        f.transition(s, np.zeros((2, 1), dtype=np.float32))
    other = BeamFuncEnv("beam_env/SlidingMassBeam-v0", n_grid=61).initial(0)
    with pytest.raises(ValueError, match="another env"):
        f.transition(other, np.zeros(1, dtype=np.float32))
    with pytest.raises(ValueError, match="horizon"):
        f.transition(
            dataclasses.replace(s, steps=np.array([f.config.n_steps])), np.zeros(1, dtype=np.float32)
        )
    with pytest.raises(ValueError, match="n must be"):
        BeamFuncEnv("beam_env/SlidingMassBeam-v0", n=0)
    with pytest.raises(ValueError, match="env id"):
        BeamFuncEnv(f.config, n_grid=61)
