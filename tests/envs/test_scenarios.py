"""The scenarios start from the documented state and drive the documented maneuvers."""

from __future__ import annotations

import math
from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest

from beam_env.envs import SCENARIOS, get_scenario
from beam_env.envs.scenarios import reference_deflection
from beam_env.physics import BeamParams, PhysicsOptions
from beam_env.physics.modes import static_deflection_parts


@pytest.mark.parametrize("name, tip_mass", [("paper-fig5", 2.0), ("paper-fig6", 3.0), ("paper-fig7", 2.0)])
def test_paper_scenarios_start_from_eq99_made_admissible(kind, env_id, name, tip_mass):
    env = gym.make(env_id, scenario=name).unwrapped
    obs, info = env.reset(seed=0)
    assert info["tip_mass"] == tip_mass and info["x0"] == 0.5 and info["time"] == 0.0
    assert info["theta"] == 0.0 and info["theta_ddot"] == 0.0
    params = BeamParams.paper(tip_mass=tip_mass)
    x0_grid = float(env.batch.table.x0[env.batch.idx[0]])
    # the static tip deflection under the payload alone (Eq 99; with the support in place for model 1)
    static = (
        params.gravity
        * static_deflection_parts(params, kind, x0_grid, [params.length], payload_only=True)[0, 0]
    )
    assert static < 0
    assert info["tip_deflection"] == pytest.approx(static, rel=2e-3)
    if kind == "mass":  # Eq 99 itself: m_p g l^3 / (2 EI) (1/3 - 1)
        eq99 = tip_mass * params.gravity * params.length**3 / (2 * params.flexural_rigidity) * (1 / 3 - 1)
        assert static == pytest.approx(eq99, rel=1e-9)
    assert info["tip_velocity"] == 0.0  # at rest
    assert obs[0] == pytest.approx(static / env.y_ref, rel=2e-3)
    assert env.y_ref == pytest.approx(reference_deflection(params, tip_mass))


@pytest.mark.parametrize("name, rate", [("paper-fig5", 0.25 * math.pi), ("paper-fig7", 0.1 * math.pi)])
def test_paper_maneuvers(env_id, name, rate):
    env = gym.make(env_id, scenario=name)
    env.reset(seed=0)
    for _ in range(100):
        _, _, _, _, info = env.step(np.zeros(1, dtype=np.float32))
    assert info["theta"] == pytest.approx(rate * info["time"], rel=1e-12)  # Eq 95: theta = theta1 - pi
    assert info["theta_dot"] == pytest.approx(rate) and info["theta_ddot"] == 0.0
    assert get_scenario(name).horizon == (10.0 if name == "paper-fig7" else 4.0)


def test_default_scenarios():
    """SlidingMassBeam-v0 defaults to the headroom study's pick-and-place; the support to random-maneuver."""
    mass = gym.make("beam_env/SlidingMassBeam-v0").unwrapped
    assert mass.scenario.name == "pick-and-place" and mass.config.options.coriolis
    _, info = mass.reset(seed=3)
    assert len(mass.episode.moves) == 2 and info["tip_mass"] in (0.0, 0.5, 1.0)
    assert gym.make("beam_env/MovableSupportBeam-v0").unwrapped.scenario.name == "random-maneuver"


def test_random_maneuver_draws(env_id):
    sc = get_scenario("random-maneuver")
    env = gym.make(env_id, scenario="random-maneuver").unwrapped
    payloads, starts = set(), []
    for seed in range(12):
        _, info = env.reset(seed=seed)
        payloads.add(info["tip_mass"])
        assert info["tip_velocity"] == 0.0 and info["theta_dot"] == 0.0
        ep = env.episode
        (move,) = ep.moves
        theta0 = move.start - math.pi
        assert info["theta"] == pytest.approx(theta0)
        starts.append(theta0)
        assert sc.start_angle_range[0] <= theta0 <= sc.start_angle_range[1]
        assert sc.amplitude_range[0] <= abs(move.stop - move.start) <= sc.amplitude_range[1]
        q = sc.time_quantum  # durations and dwells are rounded to multiples of it
        assert sc.duration_range[0] - q / 2 <= move.duration <= sc.duration_range[1] + q / 2
        assert sc.dwell_range[0] <= move.t_start <= sc.dwell_range[1] + q / 2
        assert move.t_start / env.dt == pytest.approx(round(move.t_start / env.dt), abs=1e-9)
        assert move.duration / env.dt == pytest.approx(round(move.duration / env.dt), abs=1e-9)
        assert move.t_stop < sc.horizon
        # starts in static equilibrium: the tip deflection is the static one under the full load
        params = env.params
        x0_grid = float(env.batch.table.x0[env.batch.idx[0]])
        accel = params.gravity * math.cos(theta0)
        assert params.tip_mass == info["tip_mass"]
        parts = static_deflection_parts(params, env.config.kind, x0_grid, [params.length])[:, 0]
        assert info["tip_deflection"] == pytest.approx(parts[0] * accel, rel=1e-9, abs=1e-12)
    assert payloads <= {1.0, 2.0, 3.0} and len(payloads) > 1
    assert max(starts) - min(starts) > 1.0
    # during the move theta_ddot is non-zero and the beam vibrates afterwards
    _, info = env.reset(seed=4)
    peak, energies = 0.0, []
    for _ in range(env.config.n_steps):
        _, _, _, trunc, info = env.step(np.zeros(1, dtype=np.float32))
        peak = max(peak, abs(info["theta_ddot"]))
        energies.append(info["energy"])
    assert trunc and peak > 1.0


def test_scenario_variants_by_replace(env_id):
    fast = replace(
        get_scenario("random-maneuver"), name="test-two-moves", n_moves=2, payloads=(2.0,), horizon=3.0
    )
    env = gym.make(env_id, scenario=fast).unwrapped
    _, info = env.reset(seed=1)
    assert len(env.episode.moves) == 2 and info["tip_mass"] == 2.0
    a, b = env.episode.moves
    assert b.start == a.stop and b.t_start >= a.t_stop
    t = np.linspace(0, 3, 301)
    theta = env.episode.arm.theta(t)
    assert theta[0] == pytest.approx(a.start - math.pi) and theta[-1] == pytest.approx(b.stop - math.pi)
    assert "test-two-moves" not in SCENARIOS  # instances need no registration


def test_actuator_limits(env_id):
    env = gym.make(env_id, scenario="paper-fig5", actuator_speed=0.5).unwrapped
    _, info = env.reset(seed=0, options={"x0": 0.3})
    xs = [info["x0"]]
    for _ in range(40):
        _, _, _, _, info = env.step(np.array([1.0], dtype=np.float32))
        xs.append(info["x0"])
    steps = np.diff(xs)
    assert np.all(steps <= 0.5 * env.dt + 1e-15) and steps[0] == pytest.approx(0.5 * env.dt)
    env = gym.make(env_id, scenario="paper-fig5", actuator_speed=0.5, actuator_accel=20.0).unwrapped
    _, info = env.reset(seed=0, options={"x0": 0.3})
    xs, vs = [info["x0"]], [0.0]
    target = env.x0_bounds[1] - 0.1
    for _ in range(300):
        _, _, _, _, info = env.step(env.action_for(target))
        xs.append(info["x0"])
        vs.append(info["x0_dot"])
    assert np.all(np.abs(np.diff(vs)) <= 20.0 * env.dt * (1 + 1e-9))
    assert max(np.abs(vs)) <= 0.5 + 1e-12
    assert xs[-1] == info["x0_command"] == pytest.approx(target, abs=1e-7) and vs[-1] == 0.0
    assert np.all(np.diff(xs) >= 0.0)  # no overshoot


def test_loads_are_the_arm_motion_at_every_node_time(env_id):
    """The chunk of loads (evaluated once per distinct node time) against the arm evaluated directly."""
    two_moves = replace(get_scenario("random-maneuver"), name="two-moves", n_moves=2)
    env = gym.make(
        env_id, scenario=two_moves, n_substeps=2, options=PhysicsOptions(centrifugal=True)
    ).unwrapped
    env.reset(seed=3)
    b, c = env.batch, env.config
    arm = env.episode.arm
    for t in (np.linspace(-0.5, 3.0, 97), np.zeros(1)):  # the moves' one-pass evaluation
        for got, want in zip(
            arm.theta1_motion.motion(t),
            (arm.theta1_motion.angle(t), arm.theta1_motion.rate(t), arm.theta1_motion.accel(t)),
            strict=True,
        ):
            np.testing.assert_array_equal(got, want)
    ks = b.chunk_steps * c.n_substeps
    times = (np.arange(ks)[:, None] + b.nodes[None, :]) * c.h
    s = arm.state(times)
    np.testing.assert_allclose(
        b.accel_nodes[0], c.params.gravity * np.cos(s.theta) + s.a_B_t, rtol=1e-13, atol=1e-13
    )
    np.testing.assert_allclose(b.theta_ddot_nodes[0], s.theta_ddot, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(b.theta_dot_nodes[0], s.theta_dot, rtol=1e-13, atol=1e-13)
    ends = arm.state((np.arange(b.chunk_steps) + 1) * c.dt)
    np.testing.assert_allclose(b.end_arm[0, :, 0], ends.theta, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(b.end_arm[0, :, 1], ends.theta_dot, rtol=1e-13, atol=1e-13)
