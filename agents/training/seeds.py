"""The seeds of a training run: every ``reset(seed=...)`` train.py makes; the ranges are disjoint.

==========================  ==================================================================
0 - 9_999                   never used by train.py: reserved for reported results (evaluate.py's
                            README table uses 100-119) and the benchmark studies
10_000 - 10_999             evaluation: episode k is reset(seed=10_000 + k), the same episodes at
                            every evaluation (model selection: best_model.zip)
20_000 - 20_999             the final comparison with the baselines (validation)
1_000_000 + 1_000 S + i     training env i of a run with seed S (i < n_envs <= 1_000): its first
                            reset; its later episodes continue that env's own generator
==========================  ==================================================================
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "EVAL_SEED_BASE",
    "MAX_SEED_BLOCK",
    "RESERVED_SEEDS",
    "TRAIN_SEED_BASE",
    "TRAIN_SEED_STRIDE",
    "VALIDATION_SEED_BASE",
    "evaluation_seeds",
    "seed_plan",
    "train_seed",
    "validation_seeds",
]

RESERVED_SEEDS = (0, 9_999)
EVAL_SEED_BASE = 10_000
VALIDATION_SEED_BASE = 20_000
TRAIN_SEED_BASE = 1_000_000
TRAIN_SEED_STRIDE = 1_000
MAX_SEED_BLOCK = 1_000
"""n_envs, evaluation episodes and validation episodes are each at most this."""


def train_seed(seed: int, rank: int) -> int:
    """The seed of the first reset of training env ``rank`` in a run with ``--seed seed``.

    Parameters
    ----------
    seed
        The run seed S >= 0.
    rank
        The training env's index, ``0 <= rank < MAX_SEED_BLOCK``.

    Returns
    -------
    int
        ``TRAIN_SEED_BASE + TRAIN_SEED_STRIDE * seed + rank``.
    """
    return TRAIN_SEED_BASE + TRAIN_SEED_STRIDE * seed + rank


def evaluation_seeds(n_episodes: int) -> list[int]:
    """The seeds of the ``n_episodes`` evaluation episodes (model selection)."""
    return list(range(EVAL_SEED_BASE, EVAL_SEED_BASE + n_episodes))


def validation_seeds(n_episodes: int) -> list[int]:
    """The seeds of the ``n_episodes`` validation episodes (the final comparison)."""
    return list(range(VALIDATION_SEED_BASE, VALIDATION_SEED_BASE + n_episodes))


def seed_plan(seed: int, n_envs: int, eval_episodes: int, validation_episodes: int) -> dict[str, Any]:
    """The seeds a run uses, as recorded in ``config.yml`` (its ``seeds`` entry).

    Parameters
    ----------
    seed
        The run seed.
    n_envs
        Training envs.
    eval_episodes
        Episodes per evaluation.
    validation_episodes
        Episodes of the final comparison (0: none).

    Returns
    -------
    dict
        ``training_first_resets``, ``training_later_episodes``, ``evaluation``, ``validation``
        (``[first, last]`` each, ``validation`` ``[]`` for none) and ``reserved_for_reported_results``.
    """
    return {
        "training_first_resets": [train_seed(seed, 0), train_seed(seed, n_envs - 1)],
        "training_later_episodes": "each env continues its own generator (autoreset without a seed)",
        "evaluation": [EVAL_SEED_BASE, EVAL_SEED_BASE + eval_episodes - 1],
        "validation": [VALIDATION_SEED_BASE, VALIDATION_SEED_BASE + validation_episodes - 1]
        if validation_episodes
        else [],
        "reserved_for_reported_results": list(RESERVED_SEEDS),
    }
