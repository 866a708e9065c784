"""The stepwise optimizer (Eqs 67-70) on static loads whose best x0 is known independently."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from beam_agents.baselines.stepwise import StepwiseOptimizer
from beam_env.physics import BeamModel


def test_tip_objective_finds_the_zero_of_the_static_tip_deflection(static_support_env):
    # Model 1 under its own weight and a 2 kg payload: the static tip deflection y(l; x0) changes
    # sign near x0 = 0.91 l (the span's rotation at the support lifts the overhang), so
    # F = y(l)^2 (Eq 68) has an interior minimum, the root of y(l; x0), found here with brentq.
    env = static_support_env
    obs, _ = env.reset(seed=0)
    model = BeamModel(env.unwrapped.params, "support")
    x_star = brentq(lambda x0: model.static_deflection(x0, [1.0])[0], 0.5, 0.95)
    policy = StepwiseOptimizer(objective="tip")
    policy.reset(env)
    action, state = policy.predict(obs)
    assert state is None and action.shape == (1,) and action.dtype == np.float32
    _, _, _, _, info = env.step(action)
    cell = (0.95 - 0.10) / 100  # the test env's x0 grid
    assert abs(info["x0"] - x_star) <= cell
    # the beam settled on the static shape of the grid point nearest x*: no other cell is better
    cells = np.arange(0.10, 0.95 + 1e-9, cell)
    best_static = np.min(np.abs([model.static_deflection(c, [1.0])[0] for c in cells]))
    assert abs(info["tip_deflection"]) <= 1.5 * best_static + 1e-12


def test_beam_objective_finds_the_minimum_of_the_integral_of_y_squared(static_support_env):
    # Eq 69: F = int_0^l y(x)^2 dx, whose minimizer over x0 is computed from the exact static
    # deflection with a fine quadrature and a bounded scalar search.
    env = static_support_env
    obs, _ = env.reset(seed=0)
    model = BeamModel(env.unwrapped.params, "support")
    x = np.linspace(0.0, 1.0, 801)
    res = minimize_scalar(
        lambda x0: np.trapezoid(model.static_deflection(x0, x) ** 2, x), bounds=(0.5, 0.95), method="bounded"
    )
    policy = StepwiseOptimizer(objective="beam")
    policy.reset(env)
    x0, _ = policy.choose()
    assert abs(x0 - res.x) <= 0.0085  # one cell of the test grid


def test_block_under_a_static_load_goes_to_the_root(static_mass_env):
    # Model 2 at rest: the block only adds weight, and its weight bends the tip the more the further
    # out it sits, so the root (the lower bound) is best, as static_deflection says.
    env = static_mass_env
    obs, _ = env.reset(seed=0)
    model = BeamModel(env.unwrapped.params, "mass")
    lo, hi = env.unwrapped.x0_bounds
    tips = [abs(model.static_deflection(x0, [1.0])[0]) for x0 in np.linspace(lo, hi, 10)]
    assert np.all(np.diff(tips) > 0)
    policy = StepwiseOptimizer()
    policy.reset(env)
    _, _, _, _, info = env.step(policy.predict(obs)[0])
    assert info["x0"] == pytest.approx(lo, abs=1e-9)


def test_gradient_search_stalls_on_the_grid_and_converges_with_a_wide_step(static_support_env):
    env = static_support_env
    env.reset(seed=0)
    model = BeamModel(env.unwrapped.params, "support")
    x_star = brentq(lambda x0: model.static_deflection(x0, [1.0])[0], 0.5, 0.95)
    # a difference step inside one cell of the x0 grid sees a flat F: the search does not move
    small = StepwiseOptimizer(method="gradient", fd_step=1e-4)
    small.reset(env)
    x0, _ = small.choose()
    assert x0 == pytest.approx(0.5) and small.stats["flat"] == 1
    # a step of a few cells follows the slope to the minimum (within the step)
    wide = StepwiseOptimizer(method="gradient", fd_step=0.03)
    wide.reset(env)
    x0, f = wide.choose()
    assert abs(x0 - x_star) < 0.03
    robust = StepwiseOptimizer()
    robust.reset(env)
    assert robust.choose()[1] <= f + 1e-18


def test_the_search_stays_inside_the_reach_of_the_actuator(maneuver_env):
    env = maneuver_env
    obs, _ = env.reset(seed=3)
    policy = StepwiseOptimizer()
    policy.reset(env)
    reach = env.unwrapped.config.actuator_speed * env.unwrapped.dt
    x_prev = env.unwrapped.get_state()["batch"]["x0"][0]
    for _ in range(20):
        obs, _, _, _, info = env.step(policy.predict(obs)[0])
        assert abs(info["x0"] - x_prev) <= reach + 1e-12
        x_prev = info["x0"]


def test_options_are_validated():
    with pytest.raises(ValueError, match="objective"):
        StepwiseOptimizer(objective="energy")
    with pytest.raises(ValueError, match="method"):
        StepwiseOptimizer(method="newton")
    with pytest.raises(ValueError, match="reset"):
        StepwiseOptimizer().reset(None)
    with pytest.raises(RuntimeError, match="reset"):
        StepwiseOptimizer().predict(np.zeros(9, dtype=np.float32))
