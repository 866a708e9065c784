"""The model of a run: a new one, or the run's latest checkpoint loaded without unpickling; the logger."""

from __future__ import annotations

import inspect
from typing import Any

from beam_agents.files.run_directory import RunDirectory
from beam_agents.files.vecnormalize import load_vecnormalize_json
from beam_agents.learned.sb3_policy import load_model
from beam_agents.training.checkpoint_files import load_replay_buffer
from beam_agents.training.envs import make_train_env
from beam_agents.training.errors import UsageError
from beam_agents.training.hyperparams import SCHEDULE_KEYS, algo_kwargs, normalize_kwargs, resume_kwargs
from beam_agents.training.run_config import RunConfig
from beam_agents.training.warm_start import GATED_POLICY, StartPolicy, start_policy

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
    beam_agents.files.safe_loading.ModelFileError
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
        kwargs = algo_kwargs(hp)
        policy = hp.get("policy", "MlpPolicy")
        start = None
        if policy == GATED_POLICY:  # the ES policy's network, started from a taught or saved MLP
            policy, start = _gated_start(cfg, run_dir, kwargs)
        model = algorithm(policy, venv, seed=cfg.seed, device=cfg.device, verbose=0, **kwargs)
        if start is not None:
            from beam_agents.learned.sb3_gated import copy_es_weights

            copy_es_weights(model.policy, start.params)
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


def _gated_start(cfg: RunConfig, run_dir: RunDirectory, kwargs: dict[str, Any]) -> tuple[type, StartPolicy]:
    """The algorithm's gated policy class (PPO: GatedMlpPolicy, SAC: GatedSACPolicy) and its starting MLP;
    fills ``kwargs["policy_kwargs"]`` with the MLP's statistics, size and command range."""
    from beam_agents.learned.sb3_gated import GatedMlpPolicy, GatedSACPolicy, gated_policy_kwargs

    given = dict(kwargs.get("policy_kwargs") or {})
    start = start_policy(cfg.hyperparams, given, cfg.env_id, cfg.env_kwargs, cfg.seed, run_dir.path)
    extra = {k: v for k, v in given.items() if k not in ("hidden", "relative")}
    kwargs["policy_kwargs"] = gated_policy_kwargs(start.params, **extra)
    return {"ppo": GatedMlpPolicy, "sac": GatedSACPolicy}[cfg.algo], start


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
