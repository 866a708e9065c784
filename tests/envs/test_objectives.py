"""The objectives (tip, beam, vibration) and the vibration tier's ids."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from scipy.integrate import quad
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import beam_env
from beam_env.envs import (
    MovableSupportBeamEnv,
    MovableSupportBeamVectorEnv,
    SlidingMassBeamEnv,
    SlidingMassBeamVectorEnv,
)
from beam_env.envs.config import OBJECTIVES
from beam_env.physics import BeamModel, PhysicsOptions

TIER = {
    "support": ("beam_env/MovableSupportVibration-v0", MovableSupportBeamEnv, MovableSupportBeamVectorEnv),
    "mass": ("beam_env/SlidingMassVibration-v0", SlidingMassBeamEnv, SlidingMassBeamVectorEnv),
}


def _steps(env, n, seed=0, action_seed=1):
    rng = np.random.default_rng(action_seed)
    out = [env.reset(seed=seed)[1]]
    rewards = []
    for _ in range(n):
        _, r, _, _, info = env.step(rng.uniform(-1, 1, 1).astype(np.float32))
        out.append(info)
        rewards.append(r)
    return rewards, out


def test_tier_ids_registered_with_their_defaults(kind):
    env_id, cls, vec_cls = TIER[kind]
    assert env_id in beam_env.VIBRATION_ENV_IDS and env_id in gym.registry
    env = gym.make(env_id)
    assert isinstance(env.unwrapped, cls)
    cfg = env.unwrapped.config
    assert cfg.objective == "vibration" and cfg.scenario.name == "fast-indexing"
    # the block keeps the scenario's Coriolis load; the support model drops the block-only terms
    mass = kind == "mass"
    assert (cfg.options.coriolis, cfg.options.moving_mass) == (mass, mass)
    if mass:  # on the fast path
        assert cfg.options.moving_mass_step == "perturbation"
    # the moving pin needs substeps on this objective (the FEM check of the tier's study)
    assert cfg.n_substeps == (1 if mass else 8)
    assert gym.make(env_id, n_substeps=2).unwrapped.config.n_substeps == 2
    vec = gym.make_vec(env_id, num_envs=2)
    assert isinstance(vec.unwrapped, vec_cls)
    assert vec.unwrapped.config == cfg
    # the -v0 ids keep the tip objective and their scenarios
    old = gym.make(beam_env.ENV_IDS[0 if kind == "support" else 1]).unwrapped.config
    assert old.objective == "tip" and old.scenario.name != "fast-indexing"


@pytest.mark.parametrize("kind_", ["support", "mass"])
def test_tier_checkers_pass_without_warnings(kind_):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # Gymnasium's versioning says a -v0 id whose -v1 exists is out of date (and nothing else)
        warnings.filterwarnings("ignore", message=".*is out of date", category=DeprecationWarning)
        env = gym.make(TIER[kind_][0])
        check_env(env.unwrapped)
        sb3_check_env(env.unwrapped)
        env.close()


def test_vibration_reward_is_the_deviation_from_the_quasi_static_tip(kind):
    env = gym.make(TIER[kind][0])
    rewards, infos = _steps(env, 60)
    y_ref = env.unwrapped.y_ref
    for r, info in zip(rewards, infos[1:], strict=True):
        assert info["tip_vibration"] == info["tip_deflection"] - info["tip_static"]
        assert r == pytest.approx(-((info["tip_vibration"] / y_ref) ** 2), rel=1e-12, abs=1e-300)
    # it starts in static equilibrium: no vibration at the reset, and the moves excite some
    assert abs(infos[0]["tip_vibration"]) < 1e-9 * abs(infos[0]["tip_static"])
    assert max(abs(i["tip_vibration"]) for i in infos) > 0.0


def test_effort_weight_applies_to_every_objective(kind):
    env_id = TIER[kind][0]
    for objective in OBJECTIVES:
        plain = gym.make(env_id, objective=objective)
        costly = gym.make(env_id, objective=objective, effort_weight=2.0)
        r0, i0 = _steps(plain, 20)
        r1, i1 = _steps(costly, 20)
        lo, hi = plain.unwrapped.x0_bounds
        for a, b, info, prev in zip(r0, r1, i0[1:], i0[:-1], strict=True):
            assert b == pytest.approx(
                a - 2.0 * ((info["x0"] - prev["x0"]) / (hi - lo)) ** 2, rel=1e-9, abs=1e-15
            )


def test_tip_static_is_the_exact_static_deflection_at_the_solver_position(kind):
    # no Coriolis option: y_qs is then the static deflection under accel and theta_ddot alone
    env_id = TIER[kind][0]
    env = gym.make(env_id, options=PhysicsOptions()).unwrapped
    model = BeamModel(env.params, kind)
    _, infos = _steps(env, 30, seed=3)
    batch = env.batch
    # the last step: the block or support sits at the grid point the solver uses
    x_grid = float(batch.table.x0[batch.idx[0]])
    model = BeamModel(env.params, kind)
    exact = model.static_deflection(
        x_grid, [env.params.length], accel=float(batch.accel[0]), theta_ddot=float(batch.theta_ddot[0])
    )[0]
    assert infos[-1]["tip_static"] == pytest.approx(exact, rel=1e-10)
    # and within the grid's quantization of the achieved position
    at_x0 = model.static_deflection(
        infos[-1]["x0"],
        [env.params.length],
        accel=float(batch.accel[0]),
        theta_ddot=float(batch.theta_ddot[0]),
    )[0]
    assert infos[-1]["tip_static"] == pytest.approx(at_x0, rel=1e-2)


def test_coriolis_enters_the_quasi_static_tip_with_the_kept_modes():
    # y_qs = exact static under accel and theta_ddot + the kept modes' static response to the
    # block's Coriolis load 2 theta_dot x0_dot; the latter is close to the exact static response of
    # the block alone (the block's share of the static deflection per unit accel), an independent check
    env = gym.make(TIER["mass"][0]).unwrapped
    env.reset(seed=5)
    b = env.batch
    p = env.params
    model, no_block = BeamModel(p, "mass"), BeamModel(p.replace(block_mass_per_length=0.0), "mass")
    moving = 0
    for _ in range(120):
        env.step(np.array([1.0 if b.steps[0] % 40 < 20 else -1.0], dtype=np.float32))
        if abs(b.coriolis_load[0]) < 0.05:  # m/s^2: a load well above the roundoff of y_qs
            continue
        moving += 1
        x_grid = float(b.table.x0[b.idx[0]])
        static = model.static_deflection(
            x_grid, [p.length], accel=float(b.accel[0]), theta_ddot=float(b.theta_ddot[0])
        )[0]
        per_unit = (float(b.tip_static[0]) - static) / float(b.coriolis_load[0])
        block_only = (
            model.static_deflection(x_grid, [p.length], accel=1.0)[0]
            - no_block.static_deflection(x_grid, [p.length], accel=1.0)[0]
        )
        assert per_unit == pytest.approx(block_only, rel=0.03)
    assert moving > 20  # the arm turned while the block slid


def test_beam_objective_is_the_mean_square_deflection(kind):
    # at the reset the beam rests in static equilibrium: y(x) is the exact static shape
    env = gym.make(TIER[kind][0], objective="beam").unwrapped
    env.reset(seed=2)
    b = env.batch
    x0 = float(b.table.x0[b.idx[0]])
    model = BeamModel(env.params, kind)
    accel, thdd = float(b.accel[0]), float(b.theta_ddot[0])
    length = env.params.length
    points = [x0] if kind == "support" else [x0 - 0.005, x0 + 0.005]

    def y2(x: float) -> float:
        return float(model.static_deflection(x0, [x], accel=accel, theta_ddot=thdd)[0]) ** 2

    exact = quad(y2, 0.0, length, points=points, limit=200)[0] / length / env.y_ref**2
    # the env integrates on 41 render points (trapezoid rule): agreement to its accuracy
    assert float(b.objective_value()[0]) == pytest.approx(exact, rel=5e-3)
    _, r, _, _, _ = env.step(np.zeros(1, dtype=np.float32))
    assert r == pytest.approx(-float(b.objective_value()[0]), rel=1e-12)


def test_unknown_objective_is_an_error_naming_it(env_id):
    with pytest.raises(ValueError, match="objective must be one of"):
        gym.make(env_id, objective="energy")


@pytest.mark.parametrize("kind_", ["support", "mass"])
def test_tier_vector_env_equals_single_envs(kind_):
    env_id = TIER[kind_][0]
    n, seed = 3, 11
    vec = gym.make_vec(env_id, num_envs=n, horizon=0.2)
    singles = [gym.make(env_id, horizon=0.2) for _ in range(n)]
    vo, vi = vec.reset(seed=seed)
    so = [e.reset(seed=seed + i) for i, e in enumerate(singles)]
    assert np.array_equal(vo, np.stack([o for o, _ in so]))
    rng = np.random.default_rng(seed)
    autoreset = [False] * n
    for _ in range(100):  # two episodes and a half: autoresets included
        actions = rng.uniform(-1.3, 1.3, (n, 1)).astype(np.float32)
        vo, vr, _, vu, vi = vec.step(actions)
        for i, env in enumerate(singles):
            if autoreset[i]:
                obs, info = env.reset()
                r, trunc = 0.0, False
            else:
                obs, r, _, trunc, info = env.step(actions[i])
            autoreset[i] = trunc
            assert np.array_equal(obs, vo[i]) and r == vr[i] and trunc == vu[i]
            for key in ("tip_deflection", "tip_static", "tip_vibration"):
                assert info[key] == vi[key][i], key


def test_moving_mass_perturbation_step_matches_the_exact_step():
    # the tier's fast path for the moving-mass terms against the exact coupled step (matrix
    # exponential per beam), on the same episode and block motion; both far from leaving them out
    def run(options):
        env = gym.make(TIER["mass"][0], options=options, n_grid=101)
        env.reset(seed=3)
        out = []
        for k in range(150):
            _, _, _, _, info = env.step(np.array([np.sin(k / 3.0)], dtype=np.float32))
            out.append(info["tip_vibration"])
        return np.array(out)

    exact = run(PhysicsOptions(coriolis=True, moving_mass=True))
    fast = run(PhysicsOptions(coriolis=True, moving_mass=True, moving_mass_step="perturbation"))
    without = run(PhysicsOptions(coriolis=True))
    peak = np.abs(exact).max()
    assert np.abs(fast - exact).max() < 2e-3 * peak
    assert np.abs(without - exact).max() > 5 * np.abs(fast - exact).max()
    with pytest.raises(ValueError, match="moving_mass_step"):
        PhysicsOptions(moving_mass=True, moving_mass_step="euler")
