"""Pick and release: the payload as load steps (Scenario.pick_and_release)."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest

import beam_env  # noqa: F401
from beam_env.envs.scenarios import get_scenario
from beam_env.physics import BeamParams
from beam_env.physics.table import payload_projection

TIER = {"support": "beam_env/MovableSupportVibration-v0", "mass": "beam_env/SlidingMassVibration-v0"}


def _episode(env, seed, steps=None, action=0.2):
    obs, info = env.reset(seed=seed)
    infos = [info]
    b = env.unwrapped.batch
    states = [(b.q.copy(), b.qdot.copy(), int(b.idx[0]), int(b.group[0]))]
    for _ in range(steps or env.unwrapped.config.n_steps):
        obs, r, term, trunc, info = env.step(np.array([action], dtype=np.float32))
        infos.append(info)
        states.append((b.q.copy(), b.qdot.copy(), int(b.idx[0]), int(b.group[0])))
        if trunc:
            break
    return infos, states


def test_scenario_draws_a_pick_and_a_release():
    sc = get_scenario("pick-and-release")
    rng = np.random.default_rng(0)
    for _ in range(20):
        ep = sc.draw(rng, BeamParams.paper())
        payloads = sc.payload_set(BeamParams.paper())
        assert payloads[ep.initial_index] == 0.0 and ep.tip_mass > 0.0
        (t1, g1), (t2, g2) = ep.payload_events
        assert t1 == ep.moves[0].t_stop and t2 == ep.moves[1].t_stop
        assert payloads[g1] == ep.tip_mass and payloads[g2] == 0.0
    with pytest.raises(ValueError, match="pick_and_release"):
        dataclasses.replace(sc, n_moves=1)
    with pytest.raises(ValueError, match="pick_and_release"):
        dataclasses.replace(sc, payloads=(0.5, 1.0))


def test_payload_changes_at_the_end_of_each_move(kind):
    env = gym.make(TIER[kind], scenario="pick-and-release")
    infos, _ = _episode(env, 4)
    ep = env.unwrapped.episode
    dt = env.unwrapped.dt
    (t1, _), (t2, _) = ep.payload_events
    k1, k2 = round(t1 / dt), round(t2 / dt)
    masses = [i["tip_mass"] for i in infos]
    # the event happens at the start of step k: the info of step k (time (k + 1) dt) has the new mass
    assert masses[: k1 + 1] == [0.0] * (k1 + 1)
    assert masses[k1 + 1 : k2 + 1] == [ep.tip_mass] * (k2 - k1)
    assert set(masses[k2 + 1 :]) == {0.0}


def test_projection_onto_the_same_payload_is_the_identity(kind):
    p = BeamParams.paper(tip_mass=0.5)
    x0 = 0.37
    np.testing.assert_allclose(payload_projection(p, p, kind, x0, 8), np.eye(8), atol=1e-10)
    with pytest.raises(ValueError, match="tip_mass only"):
        payload_projection(p, p.replace(mass_per_length=2.0), kind, x0, 8)


def test_the_beam_keeps_its_shape_and_velocity_through_a_pick(kind):
    # the modal state changes basis, the deflection field and its velocity stay (up to the
    # projection onto 8 modes): compare both fields on the render points before and after
    env = gym.make(TIER[kind], scenario="pick-and-release")
    _, states = _episode(env, 7)
    b = env.unwrapped.batch
    switches = [k for k in range(1, len(states)) if states[k][3] != states[k - 1][3]]
    assert len(switches) == 2
    for k in switches:
        # the switch happened at the start of step k - 1 -> k; re-apply it to the state of k - 1
        q, qdot, idx, g_old = states[k - 1]
        g_new = states[k][3]
        p = payload_projection(b.group_params[g_new], b.group_params[g_old], kind, float(b.table.x0[idx]), 8)
        shapes_old = b.tables[g_old].render_shapes[idx]
        shapes_new = b.tables[g_new].render_shapes[idx]
        for before in (q[0], qdot[0]):
            y_old, y_new = shapes_old @ before, shapes_new @ (p @ before)
            assert np.abs(y_new - y_old).max() <= 0.05 * np.abs(y_old).max()


def test_vector_env_equals_single_envs_across_picks(kind):
    env_id, n, seed = TIER[kind], 3, 21
    kw = {"scenario": "pick-and-release"}
    vec = gym.make_vec(env_id, num_envs=n, **kw)
    singles = [gym.make(env_id, **kw) for _ in range(n)]
    vo, _ = vec.reset(seed=seed)
    so = [e.reset(seed=seed + i)[0] for i, e in enumerate(singles)]
    assert np.array_equal(vo, np.stack(so))
    rng = np.random.default_rng(seed)
    for _ in range(singles[0].unwrapped.config.n_steps):
        actions = rng.uniform(-1.0, 1.0, (n, 1)).astype(np.float32)
        vo, vr, _, _, vi = vec.step(actions)
        for i, env in enumerate(singles):
            obs, r, _, _, info = env.step(actions[i])
            assert np.array_equal(obs, vo[i]) and r == vr[i]
            assert info["tip_mass"] == vi["tip_mass"][i] and info["tip_static"] == vi["tip_static"][i]


def test_state_round_trip_across_an_event():
    env = gym.make(TIER["mass"], scenario="pick-and-release").unwrapped
    env.reset(seed=9)
    (t1, _), _ = env.episode.payload_events
    k1 = round(t1 / env.dt)
    for _ in range(k1 - 2):
        env.step(np.zeros(1, dtype=np.float32))
    state = env.get_state()
    a = [env.step(np.full(1, 0.3, dtype=np.float32)) for _ in range(6)]
    env.set_state(state)
    b = [env.step(np.full(1, 0.3, dtype=np.float32)) for _ in range(6)]
    for x, y in zip(a, b, strict=True):
        assert np.array_equal(x[0], y[0]) and x[1] == y[1] and x[4] == y[4]
    assert a[-1][4]["tip_mass"] > 0.0
