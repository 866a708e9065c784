"""Shipping a run: its best model and statistics to ``agents/pretrained/``, with a provenance JSON.

The provenance JSON is what :func:`beam_agents.learned.catalogue.shipped_config` reads back (the agent's
hyperparameters, so its action repeat; the sha256 of its files).
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import os
import platform
from pathlib import Path
from typing import Any

from beam_agents.files.atomic import atomic_text, atomic_write
from beam_agents.files.run_directory import RunDirectory
from beam_agents.training.errors import UsageError
from beam_agents.training.run_config import RunConfig

__all__ = ["ship"]


def _start_record(run_dir: RunDirectory) -> dict[str, Any] | None:
    """Where a GatedMlpPolicy's actor started (the run's ``student.json``; None for other runs)."""
    from beam_agents.files.safe_loading import ModelFileError
    from beam_agents.learned.es_policy import load_es_policy
    from beam_agents.training.warm_start import STUDENT_FILE

    path = run_dir.path / STUDENT_FILE
    if not path.is_file():
        return None
    try:
        start = load_es_policy(path).provenance.get("start")
    except ModelFileError as exc:
        raise UsageError(f"--ship: {exc}") from None
    record = dict(start) if isinstance(start, dict) else {}
    record["student_sha256"] = hashlib.sha256(path.read_bytes()).hexdigest()
    return record


def ship(
    run_dir: RunDirectory, cfg: RunConfig, state: dict[str, Any], resumed_with: str | None
) -> list[Path]:
    """Copy the run's best model (and statistics) to ``agents/pretrained/{algo}-{EnvName}.*``.

    Parameters
    ----------
    run_dir
        The run.
    cfg
        Its settings.
    state
        Its ``state.json`` contents.
    resumed_with
        The command line of the ``--resume`` that ships it (None for the run's own command).

    Returns
    -------
    list of Path
        The files written: the model, its statistics (for the algorithms shipped with VecNormalize)
        and the provenance JSON.

    Raises
    ------
    UsageError
        The run has no statistics but the shipped agents of its algorithm use VecNormalize.
    """
    from beam_agents.learned.catalogue import SHIPPED, shipped_files

    name = cfg.algo
    model_dst, stats_dst = shipped_files(name, cfg.env_id)
    model_src = run_dir.best_model
    stats_src = RunDirectory.stats_file(model_src)
    written = []
    atomic_write(model_dst, lambda h: h.write(model_src.read_bytes()))
    written.append(model_dst)
    if SHIPPED[name]["normalize"]:
        if not stats_src.is_file():
            raise UsageError(f"--ship: {stats_src} is missing (the shipped {name} agents use VecNormalize)")
        atomic_write(stats_dst, lambda h: h.write(stats_src.read_bytes()))
        written.append(stats_dst)
    comparison = run_dir.comparison_file
    repeat = cfg.action_repeat
    steps = state.get("num_timesteps") or 0
    wall = state.get("wall_s")
    provenance = {
        "algo": cfg.algo,
        "env_id": cfg.env_id,
        "command": cfg.command,
        "resumed_with": resumed_with,
        "seed": cfg.seed,
        "num_timesteps": state.get("num_timesteps"),
        "best_timesteps": state.get("best_timesteps"),
        "best_mean_reward_eval_seeds": state.get("best_mean_reward"),
        "eval_seeds": cfg.seeds["evaluation"],
        "action_repeat": repeat,
        "env_steps": steps * repeat,
        "wall_s": wall,
        "steps_per_s": steps / wall if wall else None,
        "env_steps_per_s": steps * repeat / wall if wall else None,
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform()},
        "date": _dt.datetime.now().isoformat(timespec="seconds"),
        "versions": cfg.versions,
        "hyperparams": cfg.hyperparams,
        "validation": json.loads(comparison.read_text()) if comparison.is_file() else None,
        "sha256": hashlib.sha256(model_dst.read_bytes()).hexdigest(),
        "vecnormalize_file": stats_dst.name if SHIPPED[name]["normalize"] else None,
        "vecnormalize_sha256": hashlib.sha256(stats_dst.read_bytes()).hexdigest()
        if SHIPPED[name]["normalize"]
        else None,
        "run_dir": run_dir.path.name,
        "start": _start_record(run_dir),
    }
    meta = model_dst.with_suffix(".json")
    atomic_text(meta, json.dumps(provenance, indent=1) + "\n")
    written.append(meta)
    return written
