"""set_state refuses every state that does not fit the env with a ValueError naming the field, and
changes nothing when it refuses."""

from __future__ import annotations

import copy
import dataclasses

import gymnasium as gym
import numpy as np
import pytest

import beam_env
from beam_env.envs.state import BatchState

MASS = "beam_env/SlidingMassBeam-v0"
KWARGS = dict(n_grid=101, scenario="pick-and-place")


def _tamperings(state: dict, batch_key: str | None) -> list[tuple[str, str, dict]]:
    """(description, field the message must name, tampered state) for a state of get_state()."""

    def at(path: list, value=None, delete: bool = False) -> dict:
        out = copy.deepcopy(state)
        target = out
        for k in path[:-1]:
            if isinstance(target[k], BatchState):  # a frozen value: tampered as the dict of its fields
                target[k] = dict(target[k].items())
            target = target[k]
        if delete:
            del target[path[-1]]
        else:
            target[path[-1]] = value
        return out

    b = [batch_key] if batch_key else []
    batch = state[batch_key] if batch_key else state
    cases = []
    for name, value in batch.items():
        if name == "config":
            continue
        cases.append((f"no {name}", name, at([*b, name], delete=True)))
        if isinstance(value, np.ndarray):
            cases.append((f"{name} None", name, at([*b, name], None)))
            cases.append((f"{name} list", name, at([*b, name], value.tolist())))
            cases.append((f"{name} wrong shape", name, at([*b, name], np.zeros(value.shape + (2,)))))
            cases.append((f"{name} strings", name, at([*b, name], value.astype(str))))
            if value.dtype.kind == "f":
                cases.append((f"{name} nan", name, at([*b, name], np.full_like(value, np.nan))))
    n_steps = 400
    for name, bad in [
        ("idx", -1),
        ("idx", 10**6),
        ("steps", -100),
        ("steps", n_steps + 1),
        ("group", 99),
        ("group", -1),
        ("chunk", 7),
        ("x0", 5.0),
        ("x0_command", -1.0),
    ]:
        arr = batch[name].copy()
        arr[...] = bad
        cases.append((f"{name}={bad}", name, at([*b, name], arr.astype(batch[name].dtype))))
    episodes = batch["episodes"]
    ep = episodes[0]
    cases += [
        ("episodes str", "episodes", at([*b, "episodes"], ["an episode"] * len(episodes))),
        ("episodes short", "episodes", at([*b, "episodes"], episodes[:-1])),
        ("episodes dict", "episodes", at([*b, "episodes"], {0: ep})),
        ("episodes None mid-episode", "episodes", at([*b, "episodes"], [None] * len(episodes))),
        (
            "episodes foreign payload",
            "episodes",
            at([*b, "episodes"], [dataclasses.replace(ep, tip_mass=17.0)] * len(episodes)),
        ),
        (
            "episodes payload index out of range",
            "episodes",
            at(
                [*b, "episodes"],
                [dataclasses.replace(ep, payload_index=7)] * len(episodes),
            ),
        ),
        ("config other", "config", at([*b, "config"], "another config")),
    ]
    return cases


def _single_cases():
    env = gym.make(MASS, **KWARGS).unwrapped
    env.reset(seed=1)
    for _ in range(30):
        env.step(env.action_space.sample())
    state = env.get_state()
    cases = _tamperings(state, "batch")
    cases += [
        ("no rng", "rng", {k: v for k, v in state.items() if k != "rng"}),
        ("rng None", "rng", dict(state, rng=None)),
        ("rng other", "rng", dict(state, rng={"bit_generator": "MT19937", "state": {}})),
        ("trace numbers", "trace", dict(state, trace=[1, 2])),
        ("trace too long", "trace", dict(state, trace=[(0.0, 0.0)] * 101)),
        ("needs_reset str", "needs_reset", dict(state, needs_reset="no")),
        ("batch str", "batch", dict(state, batch="batch")),
    ]
    other = gym.make(MASS, x0_bounds=(0.1, 0.9), **KWARGS).unwrapped
    other.reset(seed=1)
    cases.append(("x0_bounds of another env", "x0_bounds", other.get_state()))
    return env, state, cases


def test_every_tampered_single_state_is_a_value_error_naming_the_field() -> None:
    env, good, cases = _single_cases()
    assert len(cases) > 90
    for description, field, state in cases:
        with pytest.raises(ValueError, match=field) as info:
            env.set_state(state)
        assert type(info.value) is ValueError, description
    # nothing was changed by the refused states: the env continues as a copy restored from the good one
    twin = gym.make(MASS, **KWARGS).unwrapped
    twin.set_state(copy.deepcopy(good))
    action = np.array([0.3], dtype=np.float32)
    for _ in range(5):
        a, b = env.step(action), twin.step(action)
        assert np.array_equal(a[0], b[0]) and a[1] == b[1]


def test_every_tampered_vector_state_is_a_value_error_naming_the_field() -> None:
    venv = gym.make_vec(MASS, num_envs=3, **KWARGS)
    venv.reset(seed=5)
    for _ in range(10):
        venv.step(np.zeros((3, 1), dtype=np.float32))
    good = venv.get_state()
    cases = _tamperings(good, "batch")
    cases += [
        ("rngs short", "rngs", dict(good, rngs=good["rngs"][:2])),
        ("rngs bad entry", "rngs", dict(good, rngs=[good["rngs"][0], 7, good["rngs"][2]])),
        ("rngs str", "rngs", dict(good, rngs="rngs")),
        ("autoreset ints", "autoreset", dict(good, autoreset=np.zeros(3, dtype=int))),
        ("autoreset shape", "autoreset", dict(good, autoreset=np.zeros(2, dtype=bool))),
        ("needs_reset None", "needs_reset", dict(good, needs_reset=None)),
        ("traces str", "traces", dict(good, traces="traces")),
        ("no autoreset", "autoreset", {k: v for k, v in good.items() if k != "autoreset"}),
    ]
    for description, field, state in cases:
        with pytest.raises(ValueError, match=field) as info:
            venv.set_state(state)
        assert type(info.value) is ValueError, description
    twin = gym.make_vec(MASS, num_envs=3, **KWARGS)
    twin.set_state(copy.deepcopy(good))
    for _ in range(3):
        a, b = venv.step(np.full((3, 1), 0.5, np.float32)), twin.step(np.full((3, 1), 0.5, np.float32))
        assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


@pytest.mark.filterwarnings("ignore:.*is out of date:DeprecationWarning")
@pytest.mark.parametrize("env_id", beam_env.ENV_IDS)
def test_a_pickled_env_holds_its_state_not_its_tables_and_continues_bit_for_bit(env_id):
    """pickle (AsyncVectorEnv's spawn, Ray) carries the config and the state (well under 1 MB), and
    the loaded env, single or vector, steps exactly as the original."""
    import pickle

    env = gym.make(env_id, n_grid=101)
    env.reset(seed=5)
    env.step(np.array([0.4], np.float32))
    data = pickle.dumps(env)
    assert len(data) < 1_000_000
    loaded = pickle.loads(data)
    for a in np.random.default_rng(1).uniform(-1, 1, (30, 1)).astype(np.float32):
        o1, r1, _, u1, i1 = env.step(a)
        o2, r2, _, u2, i2 = loaded.step(a)
        assert np.array_equal(o1, o2) and r1 == r2 and u1 == u2 and i1 == i2
    vec = gym.make_vec(env_id, num_envs=3, n_grid=101)
    vec.reset(seed=2)
    data = pickle.dumps(vec)
    assert len(data) < 1_000_000
    vcopy = pickle.loads(data)
    for a in np.random.default_rng(2).uniform(-1, 1, (20, 3, 1)).astype(np.float32):
        assert all(np.array_equal(x, y) for x, y in zip(vec.step(a)[:4], vcopy.step(a)[:4], strict=True))


@pytest.mark.parametrize("env_id", ["beam_env/SlidingMassVibration-v1", MASS])
def test_the_state_of_some_beams_continues_as_those_beams_do(env_id):
    """get_state(rows): those beams' rows of every array and their episodes, in that order; a batch
    of that size restored from it steps on bit for bit as those beams of the whole batch."""
    from beam_env.envs.engine import BeamBatch

    vec = gym.make_vec(env_id, num_envs=5, n_grid=101)
    vec.reset(seed=[3, 4, 5, 6, 7])
    b = vec.unwrapped.batch
    rng = np.random.default_rng(0)
    for _ in range(7):
        b.step(b.command(rng.uniform(-1, 1, 5)))
    rows = [4, 1]
    whole, part = b.get_state(), b.get_state(rows)
    for name, value in whole.items():
        if isinstance(value, np.ndarray):
            np.testing.assert_array_equal(part[name], value[rows])
    assert part["episodes"] == (whole["episodes"][4], whole["episodes"][1])
    small = BeamBatch(b.cfg, 2)
    small.set_state(part)
    for _ in range(5):
        a = rng.uniform(-1, 1, 5)
        b.step(b.command(a))
        small.step(small.command(a[rows]))
        assert np.array_equal(small.q, b.q[rows]) and np.array_equal(small.reward(), b.reward()[rows])
