"""Same seed and actions give the same trajectory; get_state/set_state continue bit for bit;
the native vector env equals N single envs."""

from __future__ import annotations

import copy
import math

import gymnasium as gym
import numpy as np
import pytest

from beam_env.envs.loads import CHUNK_STEPS
from beam_env.physics import PhysicsOptions


def test_same_seed_same_trajectory(env_id, tools):
    actions = tools.random_actions(300, seed=3)
    a = tools.rollout(gym.make(env_id, horizon=0.5), actions, seed=11)
    b = tools.rollout(gym.make(env_id, horizon=0.5), actions, seed=11)
    assert tools.same_transitions(a, b)
    c = tools.rollout(gym.make(env_id, horizon=0.5), actions, seed=12)
    assert not tools.same_transitions(a, c)


def test_reset_without_seed_continues_the_generator(env_id):
    env = gym.make(env_id)
    first = [env.reset(seed=5)[1]["tip_mass"]] + [env.reset()[1]["x0"] for _ in range(5)]
    again = [env.reset(seed=5)[1]["tip_mass"]] + [env.reset()[1]["x0"] for _ in range(5)]
    assert first == again
    assert len(set(first[1:])) > 1  # the draws differ between episodes


@pytest.mark.parametrize("scenario", ["random-maneuver", "paper-fig7"])
def test_get_state_set_state_round_trip(env_id, tools, scenario):
    # horizon 2.75 s (550 steps) crosses a load-chunk boundary (CHUNK_STEPS = 500 steps) after the
    # state is saved; the reset inside exercises the rng
    assert CHUNK_STEPS == 500
    env = gym.make(env_id, scenario=scenario, horizon=2.75, render_mode="rgb_array").unwrapped
    env.reset(seed=21)
    warm = tools.random_actions(450, seed=1)
    for a in warm:
        env.step(a)
    state = env.get_state()
    saved = copy.deepcopy(state)
    actions = tools.random_actions(400, seed=2)  # runs past the episode end and resets
    ref = [env.render()] + [r[1:] for r in tools_steps(env, actions)]
    env.set_state(state)
    again = [env.render()] + [r[1:] for r in tools_steps(env, actions)]
    assert np.array_equal(ref[0], again[0])
    assert ref[1:] == again[1:]
    # the state object was not modified by being restored and run from
    env.set_state(saved)
    third = [env.render()] + [r[1:] for r in tools_steps(env, actions)]
    assert third[1:] == ref[1:]
    # a fresh env of the same keywords continues the same way from that state
    other = gym.make(env_id, scenario=scenario, horizon=2.75, render_mode="rgb_array").unwrapped
    other.set_state(saved)
    assert [r[1:] for r in tools_steps(other, actions)] == ref[1:]


def tools_steps(env, actions):
    out = []
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append((None, obs.tobytes(), r, term, trunc, info))
        if trunc:
            obs, info = env.reset()
            out.append((None, obs.tobytes(), info))
    return out


def test_set_state_rejects_foreign_states(env_id):
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError):
        env.set_state({"env": "Nope"})
    with pytest.raises(ValueError):
        env.set_state("state")


def _vector_vs_single(env_id, n, n_steps, seed, tools, **kwargs):
    vec = gym.make_vec(env_id, num_envs=n, **kwargs)
    singles = [gym.make(env_id, **kwargs) for _ in range(n)]
    vo, vi = vec.reset(seed=seed)
    so = [e.reset(seed=seed + i) for i, e in enumerate(singles)]
    assert np.array_equal(vo, np.stack([o for o, _ in so]))
    for key in so[0][1]:
        assert np.array_equal(vi[key], [i[key] for _, i in so]), key
    rng = np.random.default_rng(seed)
    autoreset = [False] * n
    n_resets = 0
    for _ in range(n_steps):
        actions = rng.uniform(-1.3, 1.3, (n, 1)).astype(np.float32)
        vo, vr, vt, vu, vi = vec.step(actions)
        for i, env in enumerate(singles):
            if autoreset[i]:
                obs, info = env.reset()
                r, term, trunc = 0.0, False, False
                n_resets += 1
            else:
                obs, r, term, trunc, info = env.step(actions[i])
            autoreset[i] = term or trunc
            assert np.array_equal(obs, vo[i])
            assert r == vr[i] and term == vt[i] and trunc == vu[i]
            for key, value in info.items():
                assert value == vi[key][i], key
    return n_resets


def test_vector_env_equals_single_envs(env_id, tools):
    # payloads of the random maneuver differ between beams; horizon 0.1 s: many autoresets
    assert _vector_vs_single(env_id, 5, 90, 7, tools, horizon=0.1) > 5


def test_vector_env_equals_single_envs_long_episodes(env_id, tools):
    # crosses a load-chunk boundary (CHUNK_STEPS = 500 steps) and runs paper maneuvers
    _vector_vs_single(env_id, 3, 530, 3, tools, scenario="paper-fig5", horizon=2.7)


@pytest.mark.parametrize("accel", [float("inf"), 40.0])
def test_vector_env_equals_single_envs_with_the_moving_support_step(env_id, tools, accel):
    # the transport step: no projections, each beam's own speed per substep; mixed payloads stacked
    if "Support" not in env_id:
        pytest.skip("the moving-support option is model 1's")
    _vector_vs_single(
        env_id,
        4,
        60,
        11,
        tools,
        horizon=0.1,
        n_substeps=1,
        actuator_accel=accel,
        options=PhysicsOptions(moving_support=True),
        n_grid=101,
    )


def test_vector_env_equals_single_envs_with_options(kind, env_id, tools):
    # the optional physics, substeps and the acceleration-limited actuator take other code paths;
    # a coarse grid keeps the moving-mass matrices (computed on demand) cheap
    if kind == "mass":
        options = PhysicsOptions(coriolis=True, moving_mass=True, centrifugal=True)
    else:
        options = PhysicsOptions(centrifugal=True)
    _vector_vs_single(
        env_id,
        3,
        25,
        5,
        tools,
        horizon=0.05,
        n_substeps=3,
        actuator_accel=40.0,
        options=options,
        effort_weight=0.1,
        n_grid=101,
        observe_modes=True,
        observe_vibration=True,
        preview=3,
    )


def test_vector_reset_options(env_id):
    vec = gym.make_vec(env_id, num_envs=3, scenario="paper-fig5").unwrapped
    obs, info = vec.reset(seed=0, options={"x0": [0.3, 0.4, 0.5]})
    np.testing.assert_array_equal(info["x0"], [0.3, 0.4, 0.5])
    vec.step(np.zeros((3, 1), dtype=np.float32))
    mask = np.array([False, True, False])
    obs, info = vec.reset(options={"reset_mask": mask, "x0": 0.6})
    assert info["time"].tolist() == [vec.dt, 0.0, vec.dt]
    assert info["x0"][1] == 0.6
    state = vec.get_state()
    a = vec.step(np.full((3, 1), 0.5, dtype=np.float32))
    vec.set_state(state)
    b = vec.step(np.full((3, 1), 0.5, dtype=np.float32))
    assert all(np.array_equal(x, y) for x, y in zip(a[:4], b[:4], strict=True))
    with pytest.raises(ValueError):
        vec.reset(options={"x0": [0.3, 0.4]})
    with pytest.raises(ValueError):
        vec.reset(options={"reset_mask": [True, False]})
    with pytest.raises(ValueError):
        vec.step(np.zeros((2, 1), dtype=np.float32))
    with pytest.raises(ValueError):
        vec.step(np.full((3, 1), math.nan, dtype=np.float32))


@pytest.mark.parametrize("mode", ["NextStep", "SameStep"])
def test_vector_env_equals_sync_vector_env_in_each_autoreset_mode(env_id, mode):
    """Gymnasium 1.x's autoreset modes: the native vector env equals SyncVectorEnv over single envs,
    beam for beam (observations, rewards, flags, infos, and SAME_STEP's final_obs and final_info)."""
    from gymnasium.vector import AutoresetMode

    kw = {"horizon": 0.1, "n_grid": 101}
    native = gym.make_vec(env_id, num_envs=3, autoreset_mode=mode, **kw)
    sync = gym.make_vec(
        env_id,
        num_envs=3,
        vectorization_mode="sync",
        vector_kwargs={"autoreset_mode": AutoresetMode(mode)},
        **kw,
    )
    assert native.autoreset_mode is AutoresetMode(mode) == native.metadata["autoreset_mode"]
    o1, _ = native.reset(seed=4)
    o2, _ = sync.reset(seed=4)
    assert np.array_equal(o1, o2)
    actions = np.random.default_rng(2).uniform(-1, 1, (50, 3, 1)).astype(np.float32)
    ended = 0
    for a in actions:
        o1, r1, t1, u1, i1 = native.step(a)
        o2, r2, t2, u2, i2 = sync.step(a)
        assert np.array_equal(o1, o2) and np.array_equal(r1, r2) and np.array_equal(u1, u2)
        assert np.array_equal(t1, t2)
        ended += int(u1.sum())
        for key in ("x0", "tip_deflection", "_x0"):
            assert np.array_equal(i1[key], i2[key]), key
        assert ("final_obs" in i1) == ("final_obs" in i2)
        if "final_obs" in i2:
            assert np.array_equal(i1["_final_obs"], i2["_final_obs"])
            for j in np.flatnonzero(i2["_final_obs"]):
                assert np.array_equal(i1["final_obs"][j], i2["final_obs"][j])
                assert i1["final_info"]["tip_deflection"][j] == i2["final_info"]["tip_deflection"][j]
    assert ended >= 3
    with pytest.raises(ValueError, match="autoreset_mode"):
        gym.make_vec(env_id, num_envs=2, autoreset_mode="Disabled", **kw)
