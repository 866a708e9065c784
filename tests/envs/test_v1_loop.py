"""The -v1 loop: instruments against closed forms, latency as a pure delay, the uncertain plant
reproducible from the seed, the vector env equal to single envs with every option on, bad input."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import beam_env
from beam_env.envs.instruments import GAUGE_HALF_DEPTH, INSTRUMENTS
from beam_env.envs.uncertainty import Randomization
from beam_env.physics.modes import modes_at, static_curvature_parts
from beam_env.physics.params import STANDARD_GRAVITY

V1 = {"support": "beam_env/MovableSupportVibration-v1", "mass": "beam_env/SlidingMassVibration-v1"}
SMALL = {"n_grid": 101}  # a coarse grid: the tables build in a fraction of a second


@pytest.fixture(params=["support", "mass"])
def v1_id(request: pytest.FixtureRequest) -> str:
    return V1[request.param]


def _raw(env) -> np.ndarray:
    """The newest reading of beam 0, SI units, before its scaling to float32."""
    return env.unwrapped.batch.sensed[0, -1]


def test_v1_ids_pass_both_checkers_without_warnings(v1_id):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make(v1_id, **SMALL)
        check_env(env.unwrapped)
        sb3_check_env(env.unwrapped)
    assert env.observation_space.shape == (51,)
    assert env.unwrapped.config.observation_names()[:3] == ("tip_acceleration", "strain_1", "strain_2")
    assert env.unwrapped.config.actuator_accel == 100.0 and env.unwrapped.config.observation_delay == 1


def test_v0_ids_keep_their_defaults():
    for env_id in beam_env.VIBRATION_ENV_IDS:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)  # Gymnasium: a newer version exists
            c = gym.make(env_id, **SMALL).unwrapped.config
        assert not c.sensors and c.observation_delay == 0 and c.action_delay == 0 and not c.randomize
        assert math.isinf(c.actuator_accel) and c.obs_size == 9


def test_instruments_at_static_equilibrium_match_the_closed_forms(kind):
    # at reset the beam rests in static equilibrium (the arm at rest: theta_ddot = 0), so the
    # accelerometer reads g cos(theta) and the gauges -c y'' of the exact static deflection
    env = gym.make(V1[kind], sensor_noise=0.0, observation_delay=0, randomize=False, **SMALL)
    obs, info = env.reset(seed=3)
    raw = _raw(env)
    b = env.unwrapped.batch
    accel = STANDARD_GRAVITY * math.cos(info["theta"])  # a_B^t = 0 on the parallelogram
    assert info["theta_ddot"] == 0.0
    np.testing.assert_allclose(raw[0], accel, rtol=1e-9)
    x_grid = float(b.table.x0[b.idx[0]])
    params = env.unwrapped.params
    curv = static_curvature_parts(params, kind, x_grid, env.unwrapped.config.strain_gauges)[0] * accel
    np.testing.assert_allclose(raw[1:3], -GAUGE_HALF_DEPTH * curv, rtol=1e-7)
    assert raw[3] == info["x0"] and raw[4] == 0.0


def test_instruments_on_a_single_mode_match_the_exact_modes(kind):
    env = gym.make(V1[kind], sensor_noise=0.0, observation_delay=0, randomize=False, **SMALL)
    env.reset(seed=4)
    b = env.unwrapped.batch
    b.accel[:] = 0.0
    b.theta_ddot[:] = 0.0
    b.arm[:] = (0.0, 0.0, 1.0, 0.0)
    i = int(b.idx[0])
    exact = modes_at(env.unwrapped.params, kind, float(b.table.x0[i]), b.cfg.n_modes)  # computed anew
    gauges = np.array(b.cfg.strain_gauges)
    for k in (0, 2):
        b.q = np.zeros((1, b.cfg.n_modes))
        b.q[0, k] = 1e-4
        b.qdot = np.zeros((1, b.cfg.n_modes))
        raw = b.loop._raw(np.array([0]))[0]
        phi_tip = exact.tip()[0, k]
        omega = exact.omega[0, k]
        # a = y_tt(l) = phi_k(l) q_k'' with q_k'' = -omega_k^2 q_k (no load, at rest)
        np.testing.assert_allclose(raw[0], -(omega**2) * phi_tip * 1e-4, rtol=1e-8)
        curv = exact.shape(gauges, derivative=2)[0, :, k] * 1e-4
        np.testing.assert_allclose(np.abs(raw[1:3]), np.abs(GAUGE_HALF_DEPTH * curv), rtol=1e-8)
        assert np.sign(raw[0]) == np.sign(-phi_tip)


def _run(env, actions, seed, options=None):
    obs, info = env.reset(seed=seed, options=options)
    out = [(obs, 0.0, info)]
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append((obs, r, info))
    return out


def test_observation_delay_is_a_pure_delay_of_the_measured_entries(kind):
    actions = [np.array([a], dtype=np.float32) for a in np.random.default_rng(0).uniform(-1, 1, 60)]
    runs = {d: _run(gym.make(V1[kind], observation_delay=d, **SMALL), actions, seed=7) for d in (0, 1, 3)}
    delayed = gym.make(V1[kind], **SMALL).unwrapped.batch.loop.delayed
    for d in (1, 3):
        for k in range(len(actions) + 1):
            now, late = runs[0][k], runs[d][k]
            assert now[1] == late[1] and now[2]["tip_vibration"] == late[2]["tip_vibration"]  # same plant
            old = runs[0][max(k - d, 0)][0]
            assert np.array_equal(late[0][delayed], old[delayed])  # measured: d steps old
            assert np.array_equal(late[0][~delayed], now[0][~delayed])  # planned: now


def test_action_delay_shifts_the_commands(kind):
    actions = [np.array([a], dtype=np.float32) for a in np.random.default_rng(1).uniform(-1, 1, 40)]
    env0 = gym.make(V1[kind], action_delay=0, **SMALL)
    env2 = gym.make(V1[kind], action_delay=2, **SMALL)
    hold = np.array([0.25], dtype=np.float32)
    lo, hi = env0.unwrapped.x0_bounds
    start = {"x0": lo + 0.5 * (float(hold[0]) + 1.0) * (hi - lo)}  # the command of `hold`, exactly
    late = _run(env2, actions, seed=9, options=start)
    early = _run(env0, [hold, hold, *actions[:-2]], seed=9, options=start)
    for (o1, r1, i1), (o2, r2, i2) in zip(late, early, strict=True):
        assert r1 == r2 and i1["x0"] == i2["x0"] and np.array_equal(o1, o2)


def test_randomized_plant_is_reproducible_from_the_seed(kind):
    env = gym.make(V1[kind], **SMALL)
    plants = []
    for seed in range(12):
        _, info = env.reset(seed=seed)
        plants.append(
            (info["flexural_rigidity"], info["damping_ratio"], info["tip_mass"], info["tip_mass_nominal"])
        )
    again = [gym.make(V1[kind], **SMALL).reset(seed=s)[1] for s in (0, 5)]
    assert [(i["flexural_rigidity"], i["damping_ratio"], i["tip_mass"]) for i in again] == [
        p[:3] for p in (plants[0], plants[5])
    ]
    r = Randomization()
    nominal_ei = env.unwrapped.config.params.flexural_rigidity
    assert {round(p[0] / nominal_ei, 9) for p in plants} <= {round(v, 9) for v in r.grid("ei")}
    assert len({p[0] for p in plants}) > 1 and len({p[1] for p in plants}) > 1
    for _, _, mass, nominal in plants:
        assert any(math.isclose(mass, nominal * f) for f in r.grid("payload"))
    # the observation carries the nominal payload only
    obs, info = env.reset(seed=1)
    scale = env.unwrapped.config.params.mass_per_length * env.unwrapped.config.params.length
    assert obs[-1] == np.float32(info["tip_mass_nominal"] / scale)
    # and the true plant is what the env steps: its true EI changes the vibration
    off = gym.make(V1[kind], randomize=False, **SMALL)
    a = [np.zeros(1, np.float32)] * 30
    rand = [x[1] for x in _run(env, a, seed=2)]
    nominal = [x[1] for x in _run(off, a, seed=2)]
    assert rand != nominal


def test_vector_env_equals_single_envs_with_every_option_on(kind):
    kwargs = dict(SMALL, observation_delay=2, action_delay=1, sensor_noise=2.0, horizon=0.2)
    n = 3
    vec = gym.make_vec(V1[kind], num_envs=n, **kwargs)
    singles = [gym.make(V1[kind], **kwargs) for _ in range(n)]
    rng = np.random.default_rng(5)
    obs_v, info_v = vec.reset(seed=20)
    obs_s = [e.reset(seed=20 + i)[0] for i, e in enumerate(singles)]
    assert np.array_equal(obs_v, np.stack(obs_s))
    pending = np.zeros(n, dtype=bool)
    for _ in range(100):  # 40 steps an episode: crosses two autoresets
        a = rng.uniform(-1, 1, (n, 1)).astype(np.float32)
        obs_v, r_v, term_v, trunc_v, info_v = vec.step(a)
        for i, e in enumerate(singles):
            if pending[i]:
                o, info = e.reset()
                r, trunc = 0.0, False
            else:
                o, r, _, trunc, info = e.step(a[i])
            assert np.array_equal(obs_v[i], o) and r_v[i] == r and trunc_v[i] == trunc
            assert info_v["flexural_rigidity"][i] == info["flexural_rigidity"]
            pending[i] = trunc


def test_state_round_trip_continues_bit_for_bit(kind):
    env = gym.make(V1[kind], action_delay=1, observation_delay=2, **SMALL).unwrapped
    env.reset(seed=31)
    rng = np.random.default_rng(2)
    for _ in range(10):
        env.step(rng.uniform(-1, 1, 1).astype(np.float32))
    state = env.get_state()
    actions = [rng.uniform(-1, 1, 1).astype(np.float32) for _ in range(20)]
    first = [env.step(a) for a in actions]
    other = gym.make(V1[kind], action_delay=1, observation_delay=2, **SMALL).unwrapped
    other.reset(seed=99)
    other.set_state(state)
    second = [other.step(a) for a in actions]
    for (o1, r1, *_), (o2, r2, *_) in zip(first, second, strict=True):
        assert np.array_equal(o1, o2) and r1 == r2


def test_noise_figures_and_quantization(kind):
    env = gym.make(V1[kind], observation_delay=0, **SMALL)
    exact = gym.make(V1[kind], observation_delay=0, sensor_noise=0.0, **SMALL)
    diffs = []
    actions = [np.zeros(1, np.float32)] * 100
    for (o1, _, _), (o2, _, _) in zip(_run(env, actions, 3), _run(exact, actions, 3), strict=True):
        diffs.append((o1.astype(np.float64) - o2) / env.unwrapped.batch.loop.scale)
    diffs = np.array(diffs)
    sigma = INSTRUMENTS["strain"].noise
    assert 0.7 * sigma < diffs[:, 1].std() < 1.3 * sigma  # the gauges' white noise
    x0 = np.array([o[0][3] for o in _run(env, actions[:5], 3)], dtype=np.float64)
    assert np.all(np.isfinite(x0))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"observation_delay": -1}, "observation_delay"),
        ({"action_delay": 1.5}, "action_delay"),
        ({"sensor_noise": -0.1}, "sensor_noise"),
        ({"strain_gauges": (0.05, 1.2)}, "strain_gauges"),
        ({"strain_gauges": ()}, "strain_gauges"),
        ({"randomize": {"ei": (1.1, 0.9)}}, "randomize\\['ei'\\]"),
        ({"randomize": {"stiffness": (0.9, 1.1)}}, "unknown field"),
        ({"randomize": {"payload_levels": 0}}, "payload_levels"),
        ({"randomize": "yes"}, "randomize"),
        ({"randomize": True, "scenario": "pick-and-release"}, "pick-and-release"),
        ({"sensors": 1}, "sensors"),
        ({"history": -2}, "history"),
        ({"history": 3, "sensors": False}, "history=3 needs sensors=True"),
    ],
)
def test_bad_loop_keywords_name_the_keyword(kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make(V1["mass"], **SMALL, **kwargs)


def test_history_appends_the_past_readings_and_commands(kind):
    """history=H: the observation without it, then each measured reading 1..H steps before the
    observed one (from the run without history, bit for bit), then the last H commands."""
    h = 3
    actions = [np.array([a], dtype=np.float32) for a in np.random.default_rng(4).uniform(-1, 1, 30)]
    env = gym.make(V1[kind], history=h, **SMALL)
    cfg = env.unwrapped.config
    plain = _run(gym.make(V1[kind], **SMALL), actions, seed=11)
    stacked = _run(env, actions, seed=11)
    d, m = 51, cfg.n_history_readings
    assert cfg.observation_names()[d:d + m] == ("tip_acceleration_lag1", "strain_1_lag1", "strain_2_lag1",
                                                "x0_lag1", "x0_dot_lag1")  # fmt: skip
    assert cfg.observation_names()[-1] == f"command_lag{h}" and env.observation_space.shape == (
        d + h * (m + 1),
    )
    for k, (obs, r, _info) in enumerate(stacked):
        assert np.array_equal(obs[:d], plain[k][0]) and r == plain[k][1]
        assert env.observation_space.contains(obs)
        for j in range(1, h + 1):  # before the episode: the reading at rest
            assert np.array_equal(obs[d + (j - 1) * m : d + j * m], plain[max(k - j, 0)][0][:m])
        lo, hi = cfg.x0_bounds
        start = 2.0 * (plain[0][2]["x0"] - lo) / (hi - lo) - 1.0  # the start x0, scaled as the action
        past = [actions[k - j][0] if k - j >= 0 else start for j in range(1, h + 1)]
        np.testing.assert_allclose(obs[d + h * m :], past, atol=1e-6)
    check_env(env.unwrapped)
    vec = gym.make_vec(V1[kind], num_envs=2, history=h, **SMALL)
    ov, _ = vec.reset(seed=[11, 12])
    for a in actions[:10]:
        ov, *_ = vec.step(np.repeat(a[None], 2, axis=0))
    assert np.array_equal(ov[0], stacked[10][0])


def test_a_single_env_holds_only_its_episode_s_plant():
    """Without a stack (a batch of one) the randomized plants met before are let go (the bounded
    in-process cache keeps recent ones): memory does not grow with the episodes."""
    env = gym.make(V1["mass"], **SMALL)
    b = env.unwrapped.batch
    groups = set()
    for seed in range(12):
        env.reset(seed=seed)
        groups.add(int(b.group[0]))
        held = [g for g, st in enumerate(b.steppers) if st is not None]
        assert held == [int(b.group[0])]
    assert len(groups) > 3  # the episodes drew several plants


def test_vector_envs_of_one_config_share_their_plants():
    """A second vector env of the same config steps on the first's stack: its plants are built and
    copied once per process (what an ES generation or an evaluation making a new env relies on)."""
    from beam_env.envs.memory_cache import clear_memory_cache

    first = gym.make_vec(V1["mass"], num_envs=4, **SMALL)
    first.reset(seed=3)
    b1 = first.unwrapped.batch
    second = gym.make_vec(V1["mass"], num_envs=4, **SMALL)
    second.reset(seed=3)
    b2 = second.unwrapped.batch
    assert b1.stack is b2.stack is not None
    for g in np.unique(b1.group):
        assert b2.steppers[g] is b1.steppers[g] is b1.stack.steppers[g]
    other = gym.make_vec(V1["mass"], num_envs=4, **dict(SMALL, randomize={"ei": (0.8, 1.2)}))
    assert other.unwrapped.batch.stack is not b1.stack  # another randomization: other plants
    clear_memory_cache()
    third = gym.make_vec(V1["mass"], num_envs=4, **SMALL)
    assert third.unwrapped.batch.stack is not b1.stack
