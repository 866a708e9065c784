"""Fixed, best-fixed, the oracle, the look-ahead batch and the registry."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from beam_agents import (
    BestFixedPolicy,
    CEMOracle,
    FixedPolicy,
    Lookahead,
    MPCOracle,
    Policy,
    StepwiseOptimizer,
    clone_env,
    load_policy,
    policy_names,
    register_policy,
)
from beam_agents.references.oracle import knot_commands
from beam_agents.registry import POLICIES


def run(env, policy, seed):
    obs, info = env.reset(seed=seed)
    policy.reset(env)
    total, x0 = 0.0, [info["x0"]]
    while True:
        action, _ = policy.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, info = env.step(action)
        total += reward
        x0.append(info["x0"])
        if terminated or truncated:
            return total, np.array(x0)


def test_lookahead_steps_exactly_as_the_env(maneuver_env):
    env = maneuver_env
    env.reset(seed=5)
    look = Lookahead(env, 3)
    look.load()
    lo, hi = env.unwrapped.x0_bounds
    cmds = np.array([lo, 0.5 * (lo + hi), hi])
    tips, rewards = [], []
    for _ in range(4):
        look.step(cmds)
        tips.append(look.tip.copy())
        rewards.append(look.reward())
    for k, c in enumerate(cmds):
        env.reset(seed=5)
        for j in range(4):
            _, r, _, _, info = env.step(env.unwrapped.action_for(c))
            assert info["tip_deflection"] == tips[j][k]
            assert r == rewards[j][k]


def test_clone_continues_bit_for_bit(maneuver_env):
    env = maneuver_env
    env.reset(seed=2)
    a = env.unwrapped.action_for(0.4)
    env.step(a)
    clone = clone_env(env)
    for _ in range(3):
        _, r1, _, _, i1 = env.step(a)
        _, r2, _, _, i2 = clone.step(a)
        assert r1 == r2 and i1["tip_deflection"] == i2["tip_deflection"]


def test_fixed_holds_the_start_and_reads_observations_without_an_env(maneuver_env):
    env = maneuver_env
    _, x0 = run(env, FixedPolicy(), seed=1)
    assert np.allclose(x0, x0[0], rtol=0, atol=1e-6)  # the float32 action rounds x0 by ~1e-8 m
    obs, _ = env.reset(seed=1)
    action, _ = FixedPolicy().predict(obs)  # no env: the start from the observation
    assert action == pytest.approx(obs[2:3])
    batch = np.stack([obs, obs])
    assert FixedPolicy().predict(batch)[0].shape == (2, 1)


def test_best_fixed_is_no_worse_than_fixed_or_any_constant_it_tried(maneuver_env):
    env = maneuver_env
    best = BestFixedPolicy(n_grid=7, rounds=2)
    r_best, x0 = run(env, best, seed=4)
    assert r_best == pytest.approx(best.planned_return)
    r_fixed, _ = run(env, FixedPolicy(), seed=4)
    assert r_best >= r_fixed
    lo, hi = env.unwrapped.x0_bounds
    for c in np.linspace(lo, hi, 5):
        env.reset(seed=4)
        total = 0.0
        while True:
            _, r, _, truncated, _ = env.step(env.unwrapped.action_for(c))
            total += r
            if truncated:
                break
        assert r_best >= total - 1e-9 or np.isclose(r_best, total)


def test_oracle_plays_its_plan_and_is_no_worse_than_its_warm_starts(maneuver_env):
    env = maneuver_env
    oracle = CEMOracle(n_knots=4, population=8, elite=3, iterations=2)
    r_oracle, _ = run(env, oracle, seed=6)
    assert r_oracle == pytest.approx(oracle.planned_return, rel=1e-12)
    assert oracle.plan.shape == (env.unwrapped.config.n_steps,)
    assert oracle.history == sorted(oracle.history)
    r_best, _ = run(env, BestFixedPolicy(), seed=6)
    r_step, _ = run(env, StepwiseOptimizer(), seed=6)
    assert r_oracle >= max(r_best, r_step) - 1e-9


def test_receding_horizon_oracle_runs_inside_the_bounds(maneuver_env):
    env = maneuver_env
    probe = MPCOracle(horizon=3, population=4, elite=2, iterations=1)
    total, x0 = run(env, probe, seed=6)
    lo, hi = env.unwrapped.x0_bounds
    assert np.all((x0 >= lo) & (x0 <= hi)) and np.isfinite(total)
    assert lo <= probe.home <= hi


def test_knot_commands_interpolate_linearly():
    cmds = knot_commands(np.array([[0.0, 1.0, 0.0]]), 5)
    assert cmds[0] == pytest.approx([0.0, 0.5, 1.0, 0.5, 0.0])
    assert knot_commands(np.array([0.3]), 3) == pytest.approx([0.3] * 3)


def test_planners_need_the_env():
    for cls in (BestFixedPolicy, CEMOracle, StepwiseOptimizer):
        with pytest.raises(ValueError, match="reset\\(env\\)"):
            cls().reset(None)
        with pytest.raises(RuntimeError, match="before"):
            cls().predict(np.zeros(9, dtype=np.float32))
    import gymnasium as gym

    with pytest.raises(ValueError, match="beam_env"):
        StepwiseOptimizer().reset(gym.make("CartPole-v1"))


def test_registry_names_errors_and_extension():
    assert {"fixed", "best-fixed", "baseline", "oracle", "oracle-mpc"} <= set(policy_names())
    policy = load_policy("baseline", "beam_env/SlidingMassBeam-v0")
    assert isinstance(policy, StepwiseOptimizer) and policy.name == "baseline"
    alias = load_policy("stepwise", "beam_env/SlidingMassBeam-v0")  # the class's and file's name
    assert type(alias) is StepwiseOptimizer and alias.name == "stepwise"
    assert (alias.method, alias.objective) == (policy.method, policy.objective)
    assert load_policy("baseline-gradient").method == "gradient"
    assert load_policy("baseline-beam").objective == "beam"
    with pytest.raises(ValueError, match="unknown policy 'ppo2'.*fixed, best-fixed, baseline"):
        load_policy("ppo2")
    with pytest.raises(ValueError, match="registered already"):
        register_policy("fixed", lambda env_id: FixedPolicy())

    class Constant(Policy):
        def predict(self, observation, state=None, episode_start=None, deterministic=True):
            return np.zeros(1, dtype=np.float32), state

    register_policy("test-constant", lambda env_id, **kw: Constant(), "for the test")
    try:
        assert isinstance(load_policy("test-constant"), Constant)
    finally:
        POLICIES.pop("test-constant")


def test_the_stepwise_optimizer_beats_holding_the_start(maneuver_env):
    # the "done when" of issue 4 on the small test envs (the headroom study has it on 20 seeds)
    env = maneuver_env
    seeds = (21, 22, 23)
    fixed = np.mean([run(env, FixedPolicy(), s)[0] for s in seeds])
    stepwise = np.mean([run(env, StepwiseOptimizer(), s)[0] for s in seeds])
    assert stepwise > fixed


def test_path_loaders_are_tried_for_existing_paths(tmp_path):
    import beam_agents.registry as registry

    model = tmp_path / "model.zip"
    model.write_bytes(b"not really a model")
    (tmp_path / "notes.txt").write_text("")

    def loader(path, env_id):
        return FixedPolicy(name=f"loaded:{Path(path).name}") if str(path).endswith(".zip") else None

    registry.register_path_loader(loader)
    try:
        assert load_policy(str(model)).name == "loaded:model.zip"
        with pytest.raises(ValueError, match="no registered loader accepts"):
            load_policy(str(tmp_path / "notes.txt"))
        with pytest.raises(ValueError, match="or a path to a saved model"):
            load_policy(str(tmp_path / "missing.zip"))
    finally:
        registry._PATH_LOADERS.remove(loader)
