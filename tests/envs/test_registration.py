"""The registered ids are the two env classes with keywords; the 0.1.0 tier classes are deprecated aliases."""

from __future__ import annotations

import importlib
import pickle
import warnings

import gymnasium as gym
import pytest

import beam_env
from beam_env.envs import MovableSupportBeamEnv, SlidingMassBeamEnv
from beam_env.envs.instruments import DRIVE_ACCEL, V1_SETTINGS
from beam_env.physics import BeamParams
from beam_env.registration import ENV_KWARGS, V1_KWARGS, env_kwargs

CLASSES = dict(zip(beam_env.ENV_IDS, (MovableSupportBeamEnv, SlidingMassBeamEnv) * 3, strict=True))
SUPPORT_TIER = "beam_env/MovableSupportVibration-v0"


@pytest.mark.parametrize("env_id", beam_env.ENV_IDS)
def test_an_id_is_its_class_with_the_registered_keywords(env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # Gymnasium's "out of date" for -v0 tiers
        made = gym.make(env_id).unwrapped
    assert type(made) is CLASSES[env_id]
    assert made.config == CLASSES[env_id](**env_kwargs(env_id)).config
    assert made.spec.kwargs == ENV_KWARGS[env_id]


def test_the_v1_keywords_are_the_instruments_figures():
    assert V1_KWARGS["actuator_accel"] == DRIVE_ACCEL
    assert V1_SETTINGS is V1_KWARGS
    for bad in ("beam_env/Nothing-v0", ["beam_env/SlidingMassBeam-v0"], None):
        with pytest.raises(ValueError, match="env_id must be one of"):
            env_kwargs(bad)
    assert env_kwargs(f"beam_env:{SUPPORT_TIER}") == ENV_KWARGS[SUPPORT_TIER]


def test_the_support_tier_bounds_are_fractions_of_the_beam():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        env = gym.make(SUPPORT_TIER).unwrapped
        longer = gym.make(SUPPORT_TIER, params=BeamParams.paper().replace(length=1.5)).unwrapped
        given = gym.make(SUPPORT_TIER, x0_bounds=(0.2, 0.4)).unwrapped
    length = env.config.params.length
    assert env.x0_bounds == (0.1 * length, 0.5 * length)
    assert longer.x0_bounds == (0.1 * 1.5, 0.5 * 1.5)  # the tier's bounds scale with the beam
    assert given.x0_bounds == (0.2, 0.4)  # x0_bounds wins over the tier's fractions
    assert MovableSupportBeamEnv(x0_bounds_fraction=(0.2, 0.6)).x0_bounds == (0.2 * length, 0.6 * length)
    for bad in ((0.5,), "ab", (0.1, float("nan")), 3.0):
        with pytest.raises(ValueError, match="x0_bounds_fraction must be a pair"):
            MovableSupportBeamEnv(x0_bounds_fraction=bad)
    with pytest.raises(ValueError, match="x0_bounds"):
        MovableSupportBeamEnv(x0_bounds_fraction=(0.6, 0.2))


OLD = [
    (f"{model}Vibration{v}{kind}", module, f"beam_env/{model}Vibration-{version}")
    for model, module in (("MovableSupport", "movable_support"), ("SlidingMass", "sliding_mass"))
    for v, version in (("", "v0"), ("V1", "v1"))
    for kind in ("Env", "VectorEnv")
]


@pytest.mark.parametrize(("name", "module", "env_id"), OLD)
def test_the_old_tier_classes_warn_and_make_the_id(name, module, env_id):
    vector = "Vector" in name
    home = importlib.import_module(f"beam_env.envs.{'vector' if vector else module}")
    with pytest.warns(
        DeprecationWarning, match=rf"{name} is deprecated .* 0\.3\.0; use gym\.make\('{env_id}'\)"
    ):
        cls = getattr(home, name)
    with pytest.warns(DeprecationWarning, match=name):
        assert getattr(beam_env.envs, name) is cls  # one class, from either module
    assert issubclass(
        cls, getattr(home, CLASSES[env_id].__name__.replace("Env", "VectorEnv" if vector else "Env"))
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        env = cls(num_envs=2) if vector else cls()
        made = gym.make_vec(env_id, num_envs=2) if vector else gym.make(env_id)
        assert env.config == made.unwrapped.config
        if not vector:
            assert cls(n_substeps=3).config.n_substeps == 3  # a keyword still overrides
            clone = pickle.loads(pickle.dumps(env))
            assert type(clone) is cls and clone.config == env.config
    env.close()
    made.close()
    base = CLASSES[env_id].__name__.replace("Env", "VectorEnv" if vector else "Env")
    assert name in dir(home) and base in dir(home)  # dir() lists the module's names and the old ones
    with pytest.raises(AttributeError, match="has no attribute"):
        home.__getattr__("NoSuchEnv")
