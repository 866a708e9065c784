"""Both checkers without warnings, registration, and the spaces."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import beam_env
from beam_env.envs import MovableSupportBeamVectorEnv, SlidingMassBeamVectorEnv
from beam_env.registration import ENV_KWARGS

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("scenario", ["random-maneuver", "paper-fig5"])
@pytest.mark.parametrize("observe_modes", [False, True])
def test_checkers_pass_without_warnings(env_id, scenario, observe_modes):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make(env_id, scenario=scenario, observe_modes=observe_modes)
        check_env(env.unwrapped)  # includes the render modes through env.spec
        sb3_check_env(env.unwrapped)
        env.close()


def test_spaces_and_types(env_id):
    env = gym.make(env_id)
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    assert env.observation_space.shape == (9,)
    assert env.observation_space.dtype == np.float32
    assert np.all(np.isfinite(env.observation_space.low)) and np.all(np.isfinite(env.observation_space.high))
    obs, info = env.reset(seed=0)
    assert obs.dtype == np.float32 and obs in env.observation_space
    obs, r, term, trunc, info = env.step(env.action_space.sample())
    assert type(r) is float and type(term) is bool and type(trunc) is bool
    keys = {"time", "tip_deflection", "x0", "theta", "theta_dot", "theta_ddot", "energy", "projection_energy"}
    assert keys <= set(info)
    assert all(type(v) is float for v in info.values())
    assert info["time"] == pytest.approx(env.unwrapped.dt)
    modes = gym.make(env_id, observe_modes=True)
    assert modes.observation_space.shape == (9 + 16,)


def test_x0_bounds_map_the_action(kind, env_id):
    env = gym.make(env_id, scenario="paper-fig5", actuator_speed=1e3).unwrapped
    lo, hi = env.x0_bounds
    default = (0.10, 0.95) if kind == "support" else (0.05, 0.95)
    assert (lo, hi) == pytest.approx(default)
    env.reset(seed=0)
    for a, x in ((-1.0, lo), (1.0, hi), (0.0, 0.5 * (lo + hi)), (5.0, hi), (-7.0, lo)):
        env.step(np.array([a], dtype=np.float32))
        _, _, _, _, info = env.step(np.array([a], dtype=np.float32))
        assert info["x0"] == pytest.approx(x, abs=1e-12)
    custom = gym.make(env_id, x0_bounds=(0.3, 0.6)).unwrapped
    assert custom.x0_bounds == (0.3, 0.6)
    np.testing.assert_allclose(custom.action_for(0.45), [0.0], atol=1e-7)


def test_registration_and_native_vector_env():
    assert set(beam_env.ENV_IDS) <= set(gym.registry)
    classes = (MovableSupportBeamVectorEnv, SlidingMassBeamVectorEnv) * 3  # the tiers are keywords
    for env_id, cls in zip(beam_env.ENV_IDS, classes, strict=True):
        spec = gym.spec(env_id)
        assert spec.vector_entry_point is not None and spec.max_episode_steps is None
        assert spec.kwargs == ENV_KWARGS[env_id]
        v1 = env_id in beam_env.V1_ENV_IDS
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            vec = gym.make_vec(env_id, num_envs=3)
        # Gymnasium's versioning: a -v0 id whose -v1 exists is "out of date"; nothing else warns
        expected = [f"{env_id} is out of date"] if env_id in beam_env.VIBRATION_ENV_IDS else []
        assert [str(w.message) for w in caught if not any(e in str(w.message) for e in expected)] == []
        assert isinstance(vec.unwrapped, cls)
        assert vec.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP == vec.autoreset_mode
        # libraries that tell an env's kind from its class's direct bases (skrl's wrap_env "auto")
        assert gym.vector.VectorEnv in cls.__bases__
        obs, info = vec.reset(seed=1)
        assert obs.shape == (3, 51 if v1 else 9) and obs.dtype == np.float32
        obs, r, term, trunc, info = vec.step(vec.action_space.sample())
        assert r.shape == (3,) and term.dtype == bool and trunc.dtype == bool
        assert info["tip_deflection"].shape == (3,) and info["_tip_deflection"].all()
        vec.close()


def test_fresh_interpreter_make():
    code = (
        "import gymnasium as gym\n"
        "env = gym.make('beam_env:beam_env/SlidingMassBeam-v0')\n"
        "obs, info = env.reset(seed=0)\n"
        "obs, r, term, trunc, info = env.step(env.action_space.sample())\n"
        "print(type(env.unwrapped).__name__, obs.shape, type(r).__name__)\n"
    )
    environ = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    result = subprocess.run(
        [sys.executable, "-c", code], cwd=REPO, env=environ, capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "SlidingMassBeamEnv (9,) float"


def test_a_checkout_named_beam_env_does_not_hide_the_package(tmp_path):
    """Run from the folder above a checkout named ``beam_env``, ``import beam_env`` finds the checkout
    first (the working directory leads sys.path); its root ``__init__.py`` loads the package inside
    it instead of leaving an empty namespace package that ``gym.make`` cannot find."""
    (tmp_path / "beam_env").symlink_to(REPO, target_is_directory=True)
    code = (
        "import gymnasium as gym, beam_env\n"
        "env = gym.make('beam_env:beam_env/SlidingMassBeam-v0')\n"
        "print(beam_env.__file__, type(env.unwrapped).__module__, env.reset(seed=0)[0].shape)\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stderr
    inner = tmp_path / "beam_env" / "beam_env" / "__init__.py"
    assert result.stdout.split() == [str(inner), "beam_env.envs.sliding_mass", "(9,)"]
    # imported under another name, the checkout's root does nothing
    load = (
        "import importlib.util as u, sys; s = u.spec_from_file_location('root', sys.argv[1]); "
        "m = u.module_from_spec(s); s.loader.exec_module(m); print(hasattr(m, 'ENV_IDS'))"
    )
    other = subprocess.run(
        [sys.executable, "-c", load, str(REPO / "__init__.py")], capture_output=True, text=True, timeout=60
    )
    assert other.returncode == 0 and other.stdout.strip() == "False", other.stderr
