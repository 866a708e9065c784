"""The shipped agents: where they live, which names and envs have one, and each one's provenance.

``agents/pretrained/{algo}-{EnvName}.zip`` with its ``_vecnormalize.json`` statistics and the
provenance JSON ``train.py --ship`` writes beside it (:func:`shipped_config`); the ES agents are
``es-{EnvName}.json``. :data:`NOT_SHIPPED` says why a name has no agent for an env.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from beam_agents.files.safe_loading import ModelFileError
from beam_env import V1_ENV_IDS

__all__ = ["NOT_SHIPPED", "PRETRAINED_DIR", "SHIPPED", "env_name", "shipped_config", "shipped_files"]

PRETRAINED_DIR = Path(__file__).resolve().parents[1] / "pretrained"
"""Where the shipped agents live."""

_V1_WHY = (
    "not shipped: the -v0 tier's recipe (a DAgger student of oracle-lqr or oracle-rollout, then ES, PPO "
    "or SAC) loses to best-fixed on -v1, whose drive cannot follow those teachers "
    "(benchmarks/results/tier_agents_v1/README.md)"
)
NOT_SHIPPED: dict[tuple[str, str], str] = {
    ("sac", "beam_env/MovableSupportBeam-v0"): "not shipped: every SAC trained on it lost to the best "
    "constant position on held-out seeds (README, Results)",
    **{(name, env_id): _V1_WHY for name in ("ppo", "sac") for env_id in V1_ENV_IDS},
}
"""Shipped names deliberately left without an agent for an env, and why."""

SHIPPED: dict[str, dict[str, Any]] = {
    "ppo": {"algo": "ppo", "normalize": True},
    "sac": {"algo": "sac", "normalize": True},
}
"""Names that resolve to shipped agents: name -> algorithm and whether it was trained with VecNormalize."""


def env_name(env_id: str) -> str:
    """``beam_env/SlidingMassBeam-v0`` -> ``SlidingMassBeam-v0`` (the file-name part of an env id)."""
    return env_id.rsplit("/", 1)[-1].split(":")[-1]


def shipped_files(name: str, env_id: str) -> tuple[Path, Path]:
    """(model zip, VecNormalize statistics JSON) of the shipped agent ``name`` for ``env_id``.

    Parameters
    ----------
    name : str
        A shipped name (:data:`SHIPPED`).
    env_id : str
        The env id.

    Returns
    -------
    tuple of Path
        The model zip and the statistics JSON in :data:`PRETRAINED_DIR` (which need not exist).

    Raises
    ------
    ValueError
        ``name`` is not a shipped name.
    """
    if name not in SHIPPED:
        raise ValueError(f"unknown shipped agent {name!r}; shipped: {sorted(SHIPPED)}")
    stem = f"{SHIPPED[name]['algo']}-{env_name(env_id)}"
    return PRETRAINED_DIR / f"{stem}.zip", PRETRAINED_DIR / f"{stem}_vecnormalize.json"


def shipped_config(model_path: Path) -> dict[str, Any]:
    """The provenance JSON written beside a shipped agent's zip by ``train.py --ship``.

    Parameters
    ----------
    model_path : Path
        The shipped agent's zip (the JSON is ``{stem}.json`` beside it).

    Returns
    -------
    dict
        The provenance (with a ``hyperparams`` mapping).

    Raises
    ------
    ModelFileError
        The file is missing (it says how the agent decides: its ``env_wrapper``), or is not a JSON
        object with the agent's hyperparameters.
    """
    meta = model_path.with_suffix(".json")
    if not meta.is_file():
        raise ModelFileError(
            f"{meta}: missing; a shipped agent comes with the provenance JSON that train.py --ship writes "
            f"beside its zip (its hyperparameters say how often the agent decides)"
        )
    try:
        data = json.loads(meta.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ModelFileError(
            f"{meta}: corrupt provenance file ({exc}); expected the JSON that train.py --ship writes"
        ) from exc
    if not isinstance(data, dict) or not isinstance(data.get("hyperparams"), dict):
        raise ModelFileError(f"{meta}: expected a JSON object with a 'hyperparams' mapping (train.py --ship)")
    return data
