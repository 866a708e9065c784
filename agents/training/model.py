"""The model of a run: a new one, or the run's latest checkpoint loaded without unpickling; the logger."""

from __future__ import annotations

import inspect
from typing import Any

from agents.run_directory import RunDirectory
from agents.safe_files import load_vecnormalize_json
from agents.sb3_policy import load_model

from .checkpoint_files import load_replay_buffer
from .envs import make_train_env
from .errors import UsageError
from .hyperparams import SCHEDULE_KEYS, algo_kwargs, normalize_kwargs, resume_kwargs
from .run_config import RunConfig

__all__ = ["build_model", "make_logger"]


def build_model(
    cfg: RunConfig, run_dir: RunDirectory, state: dict[str, Any] | None, dummy_vec_env: bool = False
) -> tuple[Any, Any]:
    """The model and its training VecEnv.

    Parameters
    ----------
    cfg
        The run's settings.
    run_dir
        The run.
    state
        The run's ``state.json`` contents: with a checkpoint, the model, its statistics, SAC's replay
        buffer and the envs' generators continue from it (and the Monitor CSVs are cut back to it);
        None or no checkpoint: a new model.
    dummy_vec_env
        Train on DummyVecEnv even when the env has a native vector env.

    Returns
    -------
    tuple
        ``(model, venv)``.

    Raises
    ------
    UsageError
        The checkpoint keeps pickles (an older train.py).
    agents.safe_files.ModelFileError
        A checkpoint file is missing or damaged (the message names it).
    """
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.vec_env import VecNormalize

    algorithm = {"ppo": PPO, "sac": SAC}[cfg.algo]
    hp = cfg.hyperparams
    resuming = state is not None and state.get("checkpoint")
    if resuming and isinstance(state["checkpoint"].get("monitor_rows"), list):
        run_dir.truncate_monitors(state["checkpoint"]["monitor_rows"])
    venv = make_train_env(cfg, run_dir, append_monitor=bool(resuming), dummy_vec_env=dummy_vec_env)
    nkw = normalize_kwargs(hp)
    if not resuming:
        if nkw is not None:
            venv = VecNormalize(venv, **nkw)
        model = algorithm(
            hp.get("policy", "MlpPolicy"),
            venv,
            seed=cfg.seed,
            device=cfg.device,
            verbose=0,
            **algo_kwargs(hp),
        )
        return model, venv
    ckpt = state["checkpoint"]
    old = [ckpt[k] for k in ("vecnormalize", "replay_buffer") if str(ckpt.get(k, "")).endswith(".pkl")]
    if old:
        raise UsageError(
            f"--resume {run_dir.path}: its checkpoint keeps {old} as pickles (an older train.py), which are "
            f"not loaded (unpickling runs any code a file carries); start a new run"
        )
    if nkw is not None:
        venv = load_vecnormalize_json(run_dir.path / ckpt["vecnormalize"], venv)  # ModelFileError naming it
    # nothing unpickled: the entries that need it are the env's spaces and the config's own objects
    own, defaults = resume_kwargs(hp), inspect.signature(algorithm.__init__).parameters
    overrides = {k: own.get(k, defaults[k].default) for k in (*SCHEDULE_KEYS, "train_freq") if k in defaults}
    overrides["lr_schedule"] = None  # rebuilt from learning_rate by _setup_model
    model = load_model(
        run_dir.path / ckpt["model"],
        cfg.algo,
        cfg.device,
        observation_space=venv.observation_space,
        action_space=venv.action_space,
        overrides=overrides,
        env=venv,
        env_label=cfg.env_id,
    )
    if ckpt.get("replay_buffer"):
        load_replay_buffer(model, run_dir.path / ckpt["replay_buffer"])
    for i, rng in enumerate(ckpt.get("env_rng") or []):
        venv.env_method("set_rng_state", rng, indices=[i])
    return model, venv


def make_logger(run_dir: RunDirectory, segment: int) -> tuple[Any, list[str]]:
    """SB3's logger of training segment ``segment``: CSV, and TensorBoard when it is installed.

    Returns
    -------
    tuple
        ``(logger, formats)``.
    """
    from stable_baselines3.common.logger import configure

    formats = ["csv"]
    try:
        import tensorboard  # noqa: F401

        formats.append("tensorboard")
    except ImportError:
        pass
    return configure(str(run_dir.log_dir(segment)), formats), formats
