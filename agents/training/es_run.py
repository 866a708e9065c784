"""``train.py --algo es``: an evolution-strategies run, from its settings to its report.

The same run directory, seeds, final comparison and ``--ship`` as the Stable-Baselines3 runs
(:mod:`beam_agents.files.run_directory` lists the ES files), with
:class:`beam_agents.training.es.ESTrainer` as the learner. ``n_timesteps`` counts env steps: the run
plays ``n_timesteps // steps_per_generation`` generations (``(population + 1) * episodes * episode
steps`` each). The centre is evaluated every ``eval_every`` generations on the evaluation seeds; each
evaluation saves the search state (``es_state.json``), the centre (``es_model.json``) and the best
centre (``es_best_model.json``),
so Ctrl-C loses at most ``eval_every`` generations and ``--resume`` continues from the last
evaluation, bit for bit.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import platform
from concurrent.futures import Executor
from pathlib import Path
from typing import Any

import numpy as np

from beam_agents.files.atomic import atomic_text
from beam_agents.files.run_directory import RunDirectory
from beam_agents.files.safe_loading import sha256_of
from beam_agents.learned.es_policy import ESPolicy, load_es_policy, save_es_policy
from beam_agents.training.errors import UsageError
from beam_agents.training.es import ESSettings, ESTrainer
from beam_agents.training.run_config import RunConfig
from beam_agents.training.seeds import evaluation_seeds, train_seed

__all__ = ["es_generations", "learn", "load_run_policy", "plot_es_curve", "ship_es", "shipped_es_file"]


def es_generations(cfg: RunConfig) -> tuple[ESSettings, int, int]:
    """(settings, generations, env steps per generation) of an ES run.

    Raises
    ------
    UsageError
        ``n_timesteps`` is less than one generation.
    """
    import gymnasium as gym

    from beam_agents.files.env_kwargs import plain_env_kwargs

    settings = ESSettings.from_hyperparams(cfg.hyperparams)
    env = gym.make(cfg.env_id, **plain_env_kwargs(cfg.env_kwargs))
    n_steps = env.unwrapped.config.n_steps
    env.close()
    per_generation = settings.env_steps_per_generation(n_steps)
    generations = cfg.n_timesteps // per_generation
    if generations < 1:
        raise UsageError(
            f"n_timesteps (--timesteps) {cfg.n_timesteps:,d} is less than one ES generation "
            f"({per_generation:,d} env steps: (population + 1) x episodes x {n_steps} steps)"
        )
    return settings, generations, per_generation


def _init_record(cfg: RunConfig) -> dict[str, str] | None:
    """The file a search started from (ESSettings.init) and its sha256, or None."""
    init = cfg.hyperparams.get("init") or ""
    if not init:
        return None
    try:
        digest = sha256_of(Path(init).read_bytes())
    except OSError as exc:
        digest = f"unreadable: {exc}"
    return {"path": init, "sha256": digest}


def _provenance(
    cfg: RunConfig, trainer: ESTrainer, per_generation: int, init: dict[str, str] | None
) -> dict[str, Any]:
    return {
        "algo": "es",
        "command": cfg.command,
        "seed": cfg.seed,
        "generation": trainer.generation,
        "best_generation": trainer.best["generation"],
        "best_eval_mean_gain_over_best_fixed": trainer.best["score"],
        "eval_seeds": cfg.seeds["evaluation"],
        "training_seeds": cfg.seeds["training_first_resets"],
        "env_steps": trainer.generation * per_generation,
        "wall_s": trainer.wall_s,
        "versions": cfg.versions,
        "hyperparams": cfg.hyperparams,
        "init": init,
        "imitation": trainer.imitation or None,
    }


def learn(
    run_dir: RunDirectory,
    cfg: RunConfig,
    state: dict[str, Any],
    resuming: bool,
    executor: Executor | None = None,
) -> ESTrainer:
    """Run (or continue) the search; saves the files after every evaluation and at the end.

    ``executor`` (:func:`beam_agents.workers.make_executor`: Ray with ``--ray-address``) runs the
    generation's pieces; default: the config's ``workers`` processes.

    Raises
    ------
    UsageError
        The run's ``es_state.json`` cannot be read back (resuming), or the budget is too small.
    """
    settings, generations, per_generation = es_generations(cfg)
    saved = None
    if resuming:
        try:
            saved = json.loads(run_dir.es_state.read_text())
        except (OSError, ValueError) as exc:
            raise UsageError(f"--resume {run_dir.path}: cannot read {run_dir.es_state.name}: {exc}") from None
    train_seeds = [train_seed(cfg.seed, i) for i in range(settings.pool)]
    try:
        trainer = ESTrainer(
            cfg.env_id, cfg.env_kwargs, settings, train_seeds, evaluation_seeds(cfg.eval_episodes),
            seed=cfg.seed, state=saved, log=print, executor=executor,
        )  # fmt: skip
    except ValueError as exc:
        where = f"--resume {run_dir.path}: {run_dir.es_state.name}" if resuming else "the es hyperparameters"
        raise UsageError(f"{where}: {exc}") from None

    init = _init_record(cfg)  # once, as the search starts from it (not again at every save)

    def save(tr: ESTrainer) -> None:
        provenance = _provenance(cfg, tr, per_generation, init)
        save_es_policy(run_dir.es_model, tr.policy(best=False, provenance=provenance))
        save_es_policy(run_dir.es_best_model, tr.policy(best=True, provenance=provenance))
        atomic_text(run_dir.es_state, json.dumps(tr.state_dict()) + "\n")
        steps = tr.generation * per_generation
        state.update(
            num_timesteps=steps,
            best_timesteps=tr.best["generation"] * per_generation,
            best_mean_reward=None,
            best_eval_mean_gain=tr.best["score"],
            wall_s=tr.wall_s,
            checkpoint={"num_timesteps": steps, "model": run_dir.ES_STATE, "generation": tr.generation},
        )
        run_dir.write_state(state)

    state.update(status="running", segments=int(state.get("segments", 0)) + 1)
    run_dir.write_state(state)
    print(
        f"{'resuming' if resuming else 'training'} ES on {cfg.env_id}: generation {trainer.generation} to "
        f"{generations} ({per_generation:,d} env steps each, {settings.workers} worker(s)) -> {run_dir.path}"
    )
    try:
        trainer.train(generations, on_evaluation=save)
    finally:
        trainer.close()  # the last generation was evaluated and saved (train() evaluates it)
    state.update(status="finished", steps_per_s=state["num_timesteps"] / max(trainer.wall_s, 1e-9))
    run_dir.write_state(state)
    print(
        f"\ntrained {generations} generations ({state['num_timesteps']:,d} env steps) in "
        f"{trainer.wall_s / 60:.1f} min; best evaluation gain over best-fixed "
        f"{100 * trainer.best['score']:+.1f} % at generation {trainer.best['generation']}"
    )
    return trainer


def load_run_policy(run_dir: RunDirectory, name: str = "es (es_best_model.json)") -> ESPolicy:
    """The best centre of an ES run directory."""
    return load_es_policy(run_dir.es_best_model, name=name)


def plot_es_curve(run_dir: RunDirectory, title: str) -> Path | None:
    """``learning_curve.png`` of an ES run: the centre's evaluation gain over best-fixed, per env step."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    try:
        saved = json.loads(run_dir.es_state.read_text())
    except (OSError, ValueError):
        return None
    rows = saved.get("history") or []
    if not rows:
        return None
    settings = ESSettings(**saved["settings"])
    per = json.loads(run_dir.state_file.read_text()).get("num_timesteps", 0) / max(
        int(saved["generation"]), 1
    )
    x = np.array([r["generation"] for r in rows]) * per
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    ax.plot(x, [100 * r["eval_mean_gain"] for r in rows], "o-", ms=3, label="centre, evaluation seeds")
    train = [np.nan if r["train_centre_gain"] is None else 100 * r["train_centre_gain"] for r in rows]
    ax.plot(x, train, color="0.6", lw=1,
            label=f"centre, the generation's {settings.episodes} training episodes")  # fmt: skip
    ax.axhline(0.0, color="k", lw=0.8, ls="--", label="best-fixed (each episode's best constant)")
    ax.set_xlabel("env steps")
    ax.set_ylabel("mean per-seed gain over best-fixed (%)")
    ax.set_title(title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(run_dir.learning_curve_file, dpi=100)
    plt.close(fig)
    return run_dir.learning_curve_file


def shipped_es_file(env_id: str) -> Path:
    """``agents/pretrained/es-{EnvName}.json``, the shipped ES agent of an env (which need not exist)."""
    from beam_agents.learned import catalogue  # its PRETRAINED_DIR: the one folder of the shipped agents

    return catalogue.PRETRAINED_DIR / f"es-{catalogue.env_name(env_id)}.json"


def ship_es(run_dir: RunDirectory, cfg: RunConfig, resumed_with: str | None) -> list[Path]:
    """Copy the run's best centre to :func:`shipped_es_file` with its provenance (and validation).

    The provenance (inside the JSON, ``provenance``) gains the run's comparison on the validation
    seeds, the machine and the date.
    """
    policy = load_run_policy(run_dir)
    comparison = run_dir.comparison_file
    policy.provenance.update(
        resumed_with=resumed_with,
        validation=json.loads(comparison.read_text()) if comparison.is_file() else None,
        machine={"cpus": os.cpu_count(), "platform": platform.platform()},
        date=_dt.datetime.now().isoformat(timespec="seconds"),
        run_dir=run_dir.path.name,
    )
    policy.name = "es"
    return [save_es_policy(shipped_es_file(cfg.env_id), policy)]
