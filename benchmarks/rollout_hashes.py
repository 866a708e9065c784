"""Hashes of random-action rollouts of every id: the bit-for-bit check of a change that should change
no number (a refactor), old code against new on the same machine (BLAS kernels differ across machines
at 1e-12, so compare on one).

For each id: two single-env episodes of 120 steps (observations, rewards, info), with a get_state /
set_state and a pickle round trip in the middle of the second (the restored env and the pickled copy
must continue identically), then a native vector env of 3 beams for 130 steps through autoresets.
``n_grid=201`` keeps the tables small; ``--wide`` adds a vector env of 48 beams on the default grid
(many randomized plants in one batch, at full size).

    git worktree add /tmp/base <old-commit>
    PYTHONPATH=/tmp/base python benchmarks/rollout_hashes.py > old.txt   # the old code
    python benchmarks/rollout_hashes.py > new.txt                        # the checkout's
    diff old.txt new.txt
"""

from __future__ import annotations

import argparse
import hashlib
import pickle
import warnings
from typing import Any

import gymnasium as gym
import numpy as np

import beam_env

IDS = beam_env.ENV_IDS  # the -v1 ids included


def _update(h: Any, *values: object) -> None:
    for x in values:
        if isinstance(x, dict):
            for k in sorted(x):
                _update(h, k, x[k])
        elif isinstance(x, str):
            h.update(x.encode())
        else:
            h.update(np.asarray(x, dtype=np.float64).tobytes())


def rollout_hash(env_id: str) -> str:
    """The hash of ``env_id``'s rollouts (the module docstring), 16 hex digits."""
    h = hashlib.sha256()
    env = gym.make(env_id, n_grid=201)
    rng = np.random.default_rng(1)
    for ep in range(2):
        obs, info = env.reset(seed=10 + ep)
        _update(h, obs, info)
        for t in range(120):
            if t == 60 and ep == 1:
                saved = env.unwrapped.get_state()
                clone = pickle.loads(pickle.dumps(env.unwrapped))
                a = rng.uniform(-1, 1, 1).astype(np.float32)
                here, there = env.step(a), clone.step(a)
                if not (np.array_equal(here[0], there[0]) and here[1] == there[1]):
                    raise AssertionError(f"{env_id}: a pickled env does not continue as the original")
                env.unwrapped.set_state(saved)
            obs, r, _, _, info = env.step(rng.uniform(-1, 1, 1).astype(np.float32))
            _update(h, obs, r, info)
    vec = gym.make_vec(env_id, 3, vectorization_mode="vector_entry_point", n_grid=201)
    obs, _ = vec.reset(seed=5)
    _update(h, obs)
    for _ in range(130):
        obs, r, _, trunc, info = vec.step(rng.uniform(-1, 1, (3, 1)).astype(np.float32))
        floats = {k: v for k, v in info.items() if isinstance(v, np.ndarray) and v.dtype.kind == "f"}
        _update(h, obs, r, trunc, {k: v for k, v in floats.items() if not k.startswith("_")})
    return h.hexdigest()[:16]


def wide_hash(env_id: str, beams: int = 48, steps: int = 320) -> str:
    """The hash of a native vector env of ``beams`` beams on the default grid (1001 points), random
    actions for ``steps`` steps across every beam's autoreset: the many-plant batch, at full size."""
    h = hashlib.sha256()
    vec = gym.make_vec(env_id, beams, vectorization_mode="vector_entry_point")
    obs, _ = vec.reset(seed=list(range(500, 500 + beams)))
    _update(h, obs)
    rng = np.random.default_rng(1)
    for _ in range(steps):
        obs, r, _, _, _ = vec.step(rng.uniform(-1, 1, (beams, 1)).astype(np.float32))
        _update(h, obs, r)
    return h.hexdigest()[:16]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("ids", nargs="*", default=list(IDS), help="env ids (default: every registered id)")
    ap.add_argument(
        "--wide", action="store_true", help="also a 48-beam vector env on the default grid (wide_hash)"
    )
    args = ap.parse_args()
    warnings.filterwarnings("ignore", category=DeprecationWarning)  # the -v0 tier ids' version notice
    for env_id in args.ids:
        print(env_id.split("/")[-1], rollout_hash(env_id), flush=True)
        if args.wide:
            print(env_id.split("/")[-1], "wide", wide_hash(env_id), flush=True)


if __name__ == "__main__":
    main()
