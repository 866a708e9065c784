"""The batch of one's fast path (:class:`~beam_env.envs.scalar_path.ScalarPath`) against the array path.

The array path of :class:`~beam_env.envs.engine.BeamBatch` is the one definition of a step; a batch
of one takes the same operations on Python floats. These tests hold the two together bit for bit:
the actuator (:class:`~beam_env.envs.actuator.Actuator`'s two forms) and the command on random
inputs, and whole episodes (state, reward, observation, info after every step) on random actions,
over the settings that take different branches.
"""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest

import beam_env  # noqa: F401  (registers the ids)
from beam_env.envs.engine import BeamBatch
from beam_env.physics import PhysicsOptions

CASES = {
    "mass": ("beam_env/SlidingMassBeam-v0", {}),
    "support": ("beam_env/MovableSupportBeam-v0", {}),
    "mass-vibration": ("beam_env/SlidingMassVibration-v0", {}),
    "support-vibration": ("beam_env/MovableSupportVibration-v0", {}),
    "mass-all-options": (
        "beam_env/SlidingMassBeam-v0",
        {
            "options": PhysicsOptions(centrifugal=True, coriolis=True, moving_mass=True),
            "objective": "vibration",
            "n_substeps": 2,
        },
    ),
    "mass-release-accel": (
        "beam_env/SlidingMassBeam-v0",
        {"scenario": "pick-and-release", "n_substeps": 3, "actuator_accel": 4.0, "effort_weight": 0.3},
    ),
    "support-chunks-accel": (
        "beam_env/MovableSupportBeam-v0",
        {"scenario": "paper-fig5", "horizon": 2.75, "actuator_accel": 2.0, "effort_weight": 1.0},
    ),
    "support-centrifugal": (
        "beam_env/MovableSupportBeam-v0",
        {"options": PhysicsOptions(centrifugal=True), "scenario": "random-maneuver"},
    ),
    "support-transport": (
        "beam_env/MovableSupportVibration-v0",
        {"options": PhysicsOptions(moving_support=True), "n_substeps": 1},
    ),
    "support-transport-accel-v1": (
        "beam_env/MovableSupportVibration-v1",
        {"options": PhysicsOptions(moving_support=True), "n_substeps": 2},
    ),
}


def _config(case: str):
    env_id, kwargs = CASES[case]
    env = gym.make(env_id, **kwargs).unwrapped
    return env.config


def _pair(case: str) -> tuple[BeamBatch, BeamBatch]:
    """Two batches of one of the case's config: the first steps on its fast path, the second on arrays."""
    cfg = _config(case)
    fast, arrays = BeamBatch(cfg, 1), BeamBatch(cfg, 1, fast=False)
    assert fast.scalar is not None and arrays.scalar is None  # the second takes the array path only
    return fast, arrays


def _same_state(a: BeamBatch, b: BeamBatch, when: str) -> None:
    assert a.state_array_names == b.state_array_names
    for name in a.state_array_names:
        x, y = getattr(a, name), getattr(b, name)
        if x is None or y is None:
            assert x is None and y is None, (name, when)
            continue
        assert x.dtype == y.dtype and x.shape == y.shape, (name, when)
        assert x.tobytes() == y.tobytes(), f"{name} differs {when}"


@pytest.mark.parametrize("case", ["mass", "support-chunks-accel"])
def test_actuator_and_command_on_random_inputs(case):
    fast, arrays = _pair(case)
    for speed_only in (True, False):
        if speed_only != fast.actuator.speed_only:  # the case's own actuator, then the other kind
            inf = float("inf")
            accel = inf if speed_only else 3.0
            cfg = dataclasses.replace(fast.cfg, actuator_accel=accel)
            fast, arrays = BeamBatch(cfg, 1), BeamBatch(cfg, 1, fast=False)
        rng = np.random.default_rng(12)
        n = 4000
        lo, hi = fast.cfg.x0_bounds
        vmax = fast.cfg.actuator_speed
        x = rng.uniform(lo, hi, n)
        cmd = rng.uniform(lo, hi, n)
        v = rng.uniform(-1.5 * vmax, 1.5 * vmax, n)
        # the edge cases: at the command, at rest, next to the command, at the bounds
        cmd[:200] = x[:200]
        v[100:300] = 0.0
        cmd[300:400] = x[300:400] + rng.normal(0.0, 1e-5, 100)
        x[400:450], cmd[450:500] = lo, hi
        cmd = np.clip(cmd, lo, hi)
        x_new, v_new = arrays.actuator.move(x, v, cmd)
        for i in range(n):
            got = fast.actuator.move_one(float(x[i]), float(v[i]), float(cmd[i]))
            assert got == (x_new[i], v_new[i]), (i, x[i], v[i], cmd[i], got, x_new[i], v_new[i])
        actions = np.concatenate([rng.uniform(-1.5, 1.5, 1000), [-1.0, 1.0, 0.0, -2.0, 2.0]])
        commands = arrays.command(actions)
        for a, c in zip(actions, commands, strict=True):
            assert fast.scalar.command(float(a)) == c  # type: ignore[union-attr]


@pytest.mark.parametrize("case", list(CASES))
def test_fast_path_steps_as_the_array_path(case):
    fast, arrays = _pair(case)
    actions = np.random.default_rng(3).uniform(-1.3, 1.3, 2 * fast.cfg.n_steps + 5)
    t = 0
    for episode in range(2):
        for batch in (fast, arrays):
            batch.reset_beam(0, np.random.default_rng(100 + episode), None)
            batch.finish_reset()
        _same_state(fast, arrays, f"after reset {episode}")
        while not fast.truncated()[0]:
            command = fast.scalar.command(float(actions[t]))  # type: ignore[union-attr]
            fast.step(np.array([command]))
            arrays.step(arrays.command(actions[t : t + 1]))
            t += 1
            when = f"at step {int(fast.steps[0])} of episode {episode}"
            _same_state(fast, arrays, when)
            assert fast.reward().tobytes() == arrays.reward().tobytes(), when
            assert fast.observation().tobytes() == arrays.observation().tobytes(), when
            assert fast.info(0) == arrays.info(0), when


def test_the_env_takes_the_fast_path():
    env = gym.make("beam_env/SlidingMassBeam-v0").unwrapped
    assert env.batch.scalar is not None
    vec = gym.make_vec("beam_env/SlidingMassBeam-v0", num_envs=2).unwrapped
    assert vec.batch.scalar is None
