"""Shared helpers of the environment tests (tables are cached on disk after the first build)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

import beam_env  # noqa: F401  (registers the ids)
from beam_env.envs import MovableSupportBeamEnv, SlidingMassBeamEnv

ENV_CLASSES = {"support": MovableSupportBeamEnv, "mass": SlidingMassBeamEnv}
IDS = {"support": "beam_env/MovableSupportBeam-v0", "mass": "beam_env/SlidingMassBeam-v0"}


@pytest.fixture(params=["support", "mass"])
def kind(request: pytest.FixtureRequest) -> str:
    return request.param


@pytest.fixture
def env_id(kind: str) -> str:
    return IDS[kind]


@pytest.fixture
def env_cls(kind: str) -> type:
    return ENV_CLASSES[kind]


@pytest.fixture
def tools() -> SimpleNamespace:
    """The helpers below (pytest's importlib mode does not import conftest as a module)."""
    return SimpleNamespace(
        rollout=rollout, same_transitions=same_transitions, random_actions=random_actions, IDS=IDS
    )


def rollout(env, actions, seed=None, options=None):
    """Reset (with seed/options) and step through actions; restarts after truncation.

    Returns a list of (obs, reward, terminated, truncated, info) with the reset as the first entry.
    """
    obs, info = env.reset(seed=seed, options=options)
    out = [(obs, 0.0, False, False, info)]
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append((obs, r, term, trunc, info))
        if term or trunc:
            obs, info = env.reset()
            out.append((obs, 0.0, False, False, info))
    return out


def same_transitions(a, b) -> bool:
    """Exact (bit for bit) equality of two rollouts."""
    if len(a) != len(b):
        return False
    for (o1, r1, t1, u1, i1), (o2, r2, t2, u2, i2) in zip(a, b, strict=True):
        if not (np.array_equal(o1, o2) and r1 == r2 and t1 == t2 and u1 == u2 and i1 == i2):
            return False
    return True


def random_actions(n: int, seed: int = 0, low: float = -1.2, high: float = 1.2) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    return [rng.uniform(low, high, 1).astype(np.float32) for _ in range(n)]
