"""Bad arguments are ValueErrors naming the parameter, raised before anything changes."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import beam_env  # noqa: F401 - registers the environments

MASS = "beam_env/SlidingMassBeam-v0"
SMALL = dict(n_grid=101, scenario="paper-fig5")


@pytest.mark.parametrize("name", ["n_grid", "n_modes", "n_substeps"])
@pytest.mark.parametrize("bad", [None, "8", 2.5, True])
def test_integer_keywords_are_named(name: str, bad) -> None:
    with pytest.raises(ValueError, match=rf"{name} must be an integer"):
        gym.make(MASS, **{**SMALL, name: bad})


@pytest.mark.parametrize("bad", [None, "4", 2.5])
def test_num_envs_is_named(bad) -> None:
    with pytest.raises(ValueError, match="num_envs must be an integer >= 1"):
        gym.make_vec(MASS, num_envs=bad, **SMALL)


def test_block_bounds_reaching_the_beam_ends_are_refused_at_the_first_check() -> None:
    with pytest.raises(ValueError, match=r"x0_bounds must satisfy 0\.005 < low < high < 0\.995"):
        gym.make(MASS, x0_bounds=(0.005, 0.995), **SMALL)
    gym.make(MASS, x0_bounds=(0.006, 0.994), **SMALL).close()


def test_non_numeric_actions_and_positions_are_refused() -> None:
    env = gym.make(MASS, **SMALL).unwrapped  # no passive checker: the refused steps are the point
    with pytest.raises(ValueError, match=r"options\['x0'\] must be a number"):
        env.reset(seed=0, options={"x0": "0.5"})
    env.reset(seed=0)
    for bad in (["0.5"], np.array(["0.5"]), [True], [None]):
        with pytest.raises(ValueError, match="the action must be a float array"):
            env.step(bad)
    env.step([0.5])  # a list of numbers is fine
    venv = gym.make_vec(MASS, num_envs=2, **SMALL)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="the action must be a float array"):
        venv.step([["0.5"], ["0.5"]])
    with pytest.raises(ValueError, match=r"options\['x0'\] must be a number"):
        venv.reset(options={"x0": ["0.5", 0.5]})


def test_a_vector_reset_checks_every_seed_before_resetting_any_beam() -> None:
    venv = gym.make_vec(MASS, num_envs=3, **SMALL)
    venv.reset(seed=10)
    for _ in range(3):
        venv.step(np.zeros((3, 1), dtype=np.float32))
    before = venv.get_state()
    for bad, match in [
        ([1, 2, -3], r"seed\[2\] must be an integer >= 0"),
        ([1, "b", 3], r"seed\[1\] must be an integer >= 0"),
        (1.5, "seed must be an integer >= 0, None or a list of 3"),
        ("7", "seed must be an integer >= 0, None or a list of 3"),
        ([1, 2], "seed must be an integer >= 0, None or a list of 3"),
        (-1, "seed must be an integer >= 0, None or a list of 3"),
    ]:
        with pytest.raises(ValueError, match=match):
            venv.reset(seed=bad)
    after = venv.get_state()
    assert (
        np.array_equal(after["batch"]["steps"], before["batch"]["steps"]) and after["rngs"] == before["rngs"]
    )
    venv.reset(seed=[1, None, 3])
