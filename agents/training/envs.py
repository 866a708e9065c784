"""The training and evaluation vector envs of a run, seeded as :mod:`beam_agents.training.seeds` says."""

from __future__ import annotations

import copy
from collections.abc import Callable
from typing import Any

import gymnasium as gym

from beam_agents.files.run_directory import RunDirectory
from beam_agents.training.hyperparams import wrap_action_repeat
from beam_agents.training.run_config import RunConfig
from beam_agents.training.seeds import EVAL_SEED_BASE, train_seed

__all__ = ["TrainingSeeds", "env_rng_states", "make_eval_env", "make_train_env"]


class TrainingSeeds(gym.Wrapper):
    """First reset with the run's training seed; later resets continue the env's generator.

    The seeds a VecEnv passes in (SB3 reseeds its envs from the model's seed) are ignored, so the
    training episodes are exactly those of the documented training seeds.

    Parameters
    ----------
    env
        The env (Monitor and ActionRepeat inside).
    first_seed
        The seed of its first reset (:func:`beam_agents.training.seeds.train_seed`).
    """

    def __init__(self, env: gym.Env, first_seed: int) -> None:
        super().__init__(env)
        self.first_seed = first_seed
        self._started = False

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[Any, dict]:
        seed = None if self._started else self.first_seed
        self._started = True
        return self.env.reset(seed=seed, options=options)

    def rng_state(self) -> dict[str, Any]:
        """The state of the env's generator (saved with every checkpoint)."""
        return copy.deepcopy(self.env.unwrapped.np_random.bit_generator.state)

    def set_rng_state(self, state: dict[str, Any]) -> None:
        """Continue from a :meth:`rng_state` (a resumed run); the first-reset seed is then skipped."""
        self.env.unwrapped.np_random.bit_generator.state = copy.deepcopy(state)
        self._started = True


def make_train_env(
    cfg: RunConfig, run_dir: RunDirectory, append_monitor: bool, dummy_vec_env: bool = False
) -> Any:
    """The training VecEnv of a run.

    The env's native vector env when it has one (all envs stepped as arrays in one call,
    :class:`beam_agents.native_vec_env.NativeVecEnv`), else (or with ``dummy_vec_env``) DummyVecEnv of
    Monitor-wrapped envs (SubprocVecEnv was 2x slower on 2 cores). Both give the same numbers
    (observations, rewards, episodes, Monitor CSVs, the training seeds and their generator states for
    --resume), so a run is the same run on either path.

    Parameters
    ----------
    cfg
        The run's settings.
    run_dir
        Where the Monitor CSVs go (``monitor/{i}.monitor.csv``).
    append_monitor
        Append to the Monitor CSVs (a resumed run) instead of starting them over.
    dummy_vec_env
        DummyVecEnv even when the env has a native vector env (``--dummy-vec-env``).
    """
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    from beam_agents.native_vec_env import NativeVecEnv, has_native_vector_env

    env_kwargs = cfg.env_kwargs
    run_dir.monitor.mkdir(parents=True, exist_ok=True)
    if not dummy_vec_env and has_native_vector_env(cfg.env_id):
        return NativeVecEnv(
            cfg.env_id,
            n_envs=cfg.n_envs,
            seed=train_seed(cfg.seed, 0),  # env i: train_seed(seed, i), as TrainingSeeds seeds them
            env_kwargs=env_kwargs,
            repeat=cfg.action_repeat,
            monitor_dir=run_dir.monitor,
            monitor_append=append_monitor,
            fixed_seeds=True,  # SB3's model seed does not override the training seeds
        )

    def factory(rank: int) -> Callable[[], gym.Env]:
        def make() -> gym.Env:
            env = gym.make(cfg.env_id, **env_kwargs)
            env = Monitor(env, str(run_dir.monitor / str(rank)), override_existing=not append_monitor)
            return TrainingSeeds(wrap_action_repeat(env, cfg.hyperparams), train_seed(cfg.seed, rank))

        return make

    return DummyVecEnv([factory(i) for i in range(cfg.n_envs)])


def make_eval_env(cfg: RunConfig, n_envs: int, train_env: Any) -> Any:
    """One env per evaluation episode (episode k is reset(seed=EVAL_SEED_BASE + k)), normalized like
    training (frozen statistics, rewards not normalized).

    Parameters
    ----------
    cfg
        The run's settings.
    n_envs
        Evaluation episodes.
    train_env
        The training VecEnv (a VecNormalize's settings are copied).
    """
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    venv = make_vec_env(
        cfg.env_id,
        n_envs=n_envs,
        seed=EVAL_SEED_BASE,
        env_kwargs=cfg.env_kwargs,
        wrapper_class=lambda env: wrap_action_repeat(env, cfg.hyperparams),
    )
    if isinstance(train_env, VecNormalize):
        venv = VecNormalize(
            venv,
            training=False,
            norm_obs=train_env.norm_obs,
            norm_reward=False,
            clip_obs=train_env.clip_obs,
            gamma=train_env.gamma,
            epsilon=train_env.epsilon,
        )
    return venv


def env_rng_states(venv: Any) -> list[dict[str, Any]]:
    """The generator state of each training env (:meth:`TrainingSeeds.rng_state`)."""
    return venv.env_method("rng_state")
