"""oracle-lqr (agents/references/lqr.py): its model is the env's step, its Riccati pass solves the LQ problem,
and on the tier it does better than holding the block where it parks."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from beam_agents.base import Lookahead
from beam_agents.references.lqr import LQROracle, episode_loads, lqr_speeds
from beam_agents.registry import load_policy
from beam_env.physics import PhysicsOptions

ENV = "beam_env/SlidingMassVibration-v0"


def _setup(seed=30_000):
    env = gym.make(ENV)
    env.reset(seed=seed)
    look = Lookahead(env, 1)
    state = env.unwrapped.get_state()["batch"]
    g = int(state["group"][0])
    loads = episode_loads(look.batch, state["episodes"][0], g, env.unwrapped.config.n_steps)
    return env, look, g, loads


def test_the_model_is_the_envs_step_with_the_block_held():
    """z_{k+1} = A z_k + d_k (u = 0) from episode_loads gives the env's own modal state, step by step,
    while the block is held at its grid point."""
    env, look, g, (acc, thdd, thd) = _setup()
    b = look.batch
    x0 = env.unwrapped.get_state()["batch"]["x0"][0]
    cfg = env.unwrapped.config
    hold = np.array([2 * (x0 - cfg.x0_bounds[0]) / (cfg.x0_bounds[1] - cfg.x0_bounds[0]) - 1], np.float32)
    for k in range(60):
        s = env.unwrapped.get_state()["batch"]
        i = int(s["idx"][0])
        m = b.steppers[g]._m[i]
        n2 = 2 * s["q"].shape[1]
        z = np.concatenate([s["q"][0], s["qdot"][0]])
        predicted = m[:, :n2] @ z + m[:, n2 : n2 + 2 * acc.shape[1]] @ np.concatenate([acc[k], thdd[k]])
        env.step(hold)
        s1 = env.unwrapped.get_state()["batch"]
        assert int(s1["idx"][0]) == i
        after = np.concatenate([s1["q"][0], s1["qdot"][0]])
        # to 1e-9 of the state's size: the float32 action lets the held block creep by ~1e-8 m
        np.testing.assert_allclose(after, predicted, rtol=0, atol=1e-9 * np.abs(predicted).max())


def _least_squares_problem(h: int):
    """A moment of a first move (theta_dot not zero): the LQ problem's pieces, and the outputs
    y_j = c z_{j+1} + e_j as an affine function of the speeds u = (u_0 .. u_{h-1}) (rows, offsets)."""
    env, look, g, (acc, thdd, thd) = _setup()
    b = look.batch
    for _ in range(25):  # into the first move, where theta_dot is not zero
        env.step(np.array([0.0], np.float32))
    s = env.unwrapped.get_state()["batch"]
    i, k = int(s["idx"][0]), int(s["steps"][0])
    t, m = b.tables[g], b.steppers[g]._m[i]
    y_ref = env.unwrapped.config.y_ref
    n = s["q"].shape[1]
    pn = acc.shape[1]
    a, bl, bc = m[:, : 2 * n], m[:, 2 * n : 2 * n + 2 * pn], m[:, 2 * n + 2 * pn :]
    c = np.concatenate([t.tip[i], np.zeros(n)]) / y_ref
    ec = (t.tip[i][:, None] * t.gamma[i] / t.omega[i][:, None] ** 2).sum(axis=0) / y_ref
    z_free = np.concatenate([s["q"][0], s["qdot"][0]])
    cols = np.zeros((2 * n, h))  # the response of z to each u
    rows, offsets = [], []
    for j in range(k, k + h):
        z_free = a @ z_free + bl @ np.concatenate([acc[j], thdd[j]])
        cols = a @ cols
        cols[:, j - k] += bc @ thd[j]
        rows.append(c @ cols)
        offsets.append(c @ z_free + ec[0] * acc[j, -1] + ec[1] * thdd[j, -1])
    z = np.concatenate([s["q"], s["qdot"]], axis=1)
    args = (m[None], t.tip[i][None], t.gamma[i][None], t.omega[i][None], z)
    loads = (acc[None, k : k + h], thdd[None, k : k + h], thd[None, k : k + h])
    return args, loads, y_ref, np.array(rows), np.array(offsets)


def test_riccati_pass_equals_the_least_squares_solution():
    """The first speed of lqr_speeds is the first entry of the stacked least-squares minimizer of
    sum_j (c z_{j+1} + e_j)^2 + rho u_j^2 over the horizon (an independent route)."""
    h, rho = 6, 0.03
    args, loads, y_ref, rows, offsets = _least_squares_problem(h)
    lhs = np.vstack([rows, np.sqrt(rho) * np.eye(h)])
    rhs = -np.concatenate([offsets, np.zeros(h)])
    u_ls = np.linalg.lstsq(lhs, rhs, rcond=None)[0]
    u = lqr_speeds(*args, *loads, rho, y_ref)
    assert abs(u_ls[0]) > 1e-3  # a problem where the control does something
    assert u[0] == pytest.approx(u_ls[0], rel=1e-7)


def test_it_beats_holding_the_block_at_its_parking_place():
    env = gym.make(ENV)
    lqr = load_policy("oracle-lqr", ENV)
    hold = LQROracle(rho=1e9)  # the same path to the same place, no dither
    for seed in (30_001, 30_002):
        rets = []
        for p in (lqr, hold):
            obs, _ = env.reset(seed=seed)
            p.reset(env)
            total, done = 0.0, False
            while not done:
                action, _ = p.predict(obs)
                obs, r, term, trunc, _ = env.step(action)
                total += r
                done = term or trunc
            rets.append(total)
        assert rets[0] > rets[1]


@pytest.mark.parametrize(
    "kwargs, name",
    [({"rho": 0}, "rho"), ({"rho": float("nan")}, "rho"), ({"horizon": 0}, "horizon"),
     ({"horizon": 2.5}, "horizon"), ({"park": 1.5}, "park"), ({"gain": -1}, "gain")],
)  # fmt: skip
def test_bad_parameters_name_themselves(kwargs, name):
    with pytest.raises(ValueError, match=name):
        LQROracle(**kwargs)


@pytest.mark.parametrize(
    "env_id, kwargs",
    [("beam_env/MovableSupportVibration-v0", {}), (ENV, {"options": PhysicsOptions()}),
     (ENV, {"n_substeps": 2})],
)  # fmt: skip
def test_envs_without_the_input_it_steers_are_refused(env_id, kwargs):
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="oracle-lqr"):
        LQROracle().reset(env)


def test_predict_before_reset_says_so():
    with pytest.raises(ValueError, match="reset"):
        LQROracle().predict(np.zeros(9, np.float32))


def test_dagger_rollouts_follow_the_single_env_teacher():
    """labelled_rollouts with the teacher driving plays what oracle-lqr plays on single envs, and its
    labels are the teacher's speeds over the student's largest, clipped."""
    from beam_agents.training.imitation import labelled_rollouts

    kw = {"observe_vibration": True, "horizon": 0.2}
    rel = 0.03
    obs, labels = labelled_rollouts(ENV, kw, np.array([30_003, 30_004]), rel, None, 0.0)
    env = gym.make(ENV, **kw)
    policy = LQROracle()
    for b, seed in enumerate((30_003, 30_004)):
        o, _ = env.reset(seed=seed)
        policy.reset(env)
        cfg = env.unwrapped.config
        top = rel * (cfg.x0_bounds[1] - cfg.x0_bounds[0]) / (2 * cfg.dt)
        for k in range(cfg.n_steps):
            np.testing.assert_allclose(obs[2 * k + b], o, rtol=1e-5, atol=1e-6)
            speed = policy._ctl.speeds(env.unwrapped.get_state()["batch"])[0]
            assert labels[2 * k + b] == pytest.approx(np.clip(speed / top, -1, 1), rel=1e-5, abs=1e-6)
            o, *_ = env.step(policy.predict(o)[0])


def test_smooth_riccati_pass_equals_the_least_squares_solution():
    """lqr_speeds_smooth: the first speed is that of the stacked least-squares minimizer of
    sum_j (c z_{j+1} + e_j)^2 + rho u_j^2 + rho_change (u_j - u_{j-1})^2, u_{-1} the speed now (an
    independent route), and with rho_change -> 0 it is lqr_speeds'."""
    from beam_agents.references.lqr import lqr_speeds_smooth

    h, rho, rc, u_prev = 6, 0.03, 0.02, 0.3
    args, loads, y_ref, rows, offsets = _least_squares_problem(h)
    diff = np.eye(h) - np.eye(h, k=-1)  # u_j - u_{j-1}; the first row's u_{-1} goes to the right side
    lhs = np.vstack([rows, np.sqrt(rho) * np.eye(h), np.sqrt(rc) * diff])
    rhs = -np.concatenate([offsets, np.zeros(h), -np.sqrt(rc) * np.eye(h)[0] * u_prev])
    u_ls = np.linalg.lstsq(lhs, rhs, rcond=None)[0]
    u = lqr_speeds_smooth(*args, np.array([u_prev]), *loads, rho, rc, y_ref)
    assert abs(u_ls[0] - u_prev) > 1e-3
    assert u[0] == pytest.approx(u_ls[0], rel=1e-7)
    free = lqr_speeds_smooth(*args, np.array([u_prev]), *loads, rho, 1e-13, y_ref)
    assert free[0] == pytest.approx(lqr_speeds(*args, *loads, rho, y_ref)[0], rel=1e-6)


def test_on_v1_it_reads_the_true_plant_and_smooths_for_the_drive():
    """On -v1 (randomized plants, built on first use) the teacher builds the episode's plant, and
    its default rho_change is the drive's (0 on -v0)."""
    from beam_agents.references.lqr import RHO_CHANGE

    env = gym.make("beam_env/SlidingMassVibration-v1", n_grid=101)
    obs, _ = env.reset(seed=5)
    policy = LQROracle()
    policy.reset(env)
    assert policy._ctl.rho_change == RHO_CHANGE
    g = int(env.unwrapped.get_state()["batch"]["group"][0])
    assert policy._ctl._model.tables[g].params.flexural_rigidity == pytest.approx(
        env.unwrapped.batch.tables[g].params.flexural_rigidity
    )
    for _ in range(5):
        obs, *_ = env.step(policy.predict(obs)[0])
    v0 = LQROracle()
    v0.reset(_setup()[0])
    assert v0._ctl.rho_change == 0.0
    with pytest.raises(ValueError, match="rho_change"):
        LQROracle(rho_change=-1.0)


def test_v1_labels_make_the_students_command_the_teachers():
    """On -v1 the student's x0 entry is the encoder's reading one step old: the label adds the
    distance from it to the block, so that ``obs[x0] + relative label`` is the teacher's command
    (where neither is clipped); with park='best-constant' the teacher parks at each episode's best
    constant command."""
    from beam_agents.training.imitation import DaggerSettings, _teacher, labelled_rollouts

    env_id, kw, rel = "beam_env/SlidingMassVibration-v1", {"n_grid": 101, "horizon": 0.2}, 0.05
    seeds = np.array([30_011, 30_012])
    obs, labels = labelled_rollouts(env_id, kw, seeds, rel, None, 0.0, "oracle-lqr", np.array([-0.3, 0.4]))
    vec = gym.make_vec(env_id, num_envs=2, **kw)
    o, _ = vec.reset(seed=[int(s) for s in seeds])
    ctl = _teacher("oracle-lqr", vec.unwrapped.config, 2, np.array([-0.3, 0.4]))
    ctl.start(vec.unwrapped.get_state()["batch"])
    checked = 0
    for k in range(vec.unwrapped.config.n_steps):
        state = vec.unwrapped.get_state()["batch"]
        u = ctl.speeds(state)
        cmd = ctl.commands(state, u)
        np.testing.assert_array_equal(obs[2 * k : 2 * k + 2], o)
        student = o[:, 3].astype(np.float64) + rel * labels[2 * k : 2 * k + 2]
        # where the teacher asks for more than full speed, its command is full speed (the label is not)
        inside = (np.abs(labels[2 * k : 2 * k + 2]) < 1) & (np.abs(cmd) < 1)
        inside &= np.abs(u) < vec.unwrapped.config.actuator_speed
        np.testing.assert_allclose(student[inside], cmd[inside], atol=1e-6)
        checked += int(inside.sum())
        o, *_ = vec.step(cmd[:, None].astype(np.float32))
    assert checked > 40
    assert ctl.park.tolist() == [-0.3, 0.4]
    with pytest.raises(ValueError, match="imitate_park"):
        DaggerSettings(park="somewhere")
