"""The settings of a training run, resolved once and frozen: what ``config.yml`` holds.

A new run resolves them from the command line and the zoo hyperparameter file
(:meth:`RunConfig.create`); a resumed run reads them back from its ``config.yml``
(:meth:`RunConfig.load`), where only the step target, the device and the final comparison may change
(:meth:`RunConfig.resumed`).
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import platform
from pathlib import Path
from typing import Any

import numpy as np

from beam_agents.action_repeat import action_repeat_of
from beam_agents.files.run_directory import RunDirectory, RunFileError
from beam_agents.training.errors import UsageError
from beam_agents.training.hyperparams import check_hyperparams, read_hyperparams
from beam_agents.training.seeds import MAX_SEED_BLOCK, seed_plan

__all__ = [
    "ALGOS",
    "CONFIG_DIR",
    "DEFAULT_COMPARE_EPISODES",
    "DEFAULT_ENV",
    "RunConfig",
    "default_algo",
    "versions",
]


def _config_dir() -> Path:
    """``configs/``: inside the installed package (package data, ``beam_agents/configs``), or beside the
    ``agents/`` folder in a checkout."""
    package = Path(__file__).resolve().parents[1]
    installed = package / "configs"
    return installed if installed.is_dir() else package.parent / "configs"


CONFIG_DIR = _config_dir()
"""The shipped hyperparameter files, ``configs/{algo}.yml``."""
DEFAULT_ENV = "beam_env/SlidingMassBeam-v0"
ALGOS = ("ppo", "sac", "es")
DEFAULT_COMPARE_EPISODES = 10

# config.yml keys a resumed run needs, with their types
_NEEDED = {"algo": str, "env_id": str, "seed": int, "n_envs": int, "n_timesteps": int, "hyperparams": dict,
           "seeds": dict}  # fmt: skip


def default_algo(env_id: str) -> str:
    """The algorithm ``train.py`` uses when ``--algo`` is not given: ``"es"`` on the vibration tier's ids,
    -v0 and -v1 (the -v0 configs start from a DAgger student of oracle-lqr on SlidingMassVibration-v0
    and of oracle-rollout on MovableSupportVibration-v0; PPO and SAC from the same starts also beat
    best-fixed, by about as much, benchmarks/results/tier_agents/README.md), else ``"ppo"``."""
    from beam_env import V1_ENV_IDS, VIBRATION_ENV_IDS

    return "es" if env_id in (*VIBRATION_ENV_IDS, *V1_ENV_IDS) else "ppo"


def _check_algo_hyperparams(algo: str, hp: dict[str, Any], new: bool = True) -> None:
    """Check what train.py interprets in ``hp`` for ``algo`` (UsageError naming the key); ``new``: a
    new run (a GatedMlpPolicy's ``init`` file must be readable)."""
    if algo != "es":
        check_hyperparams(hp)
        from beam_agents.training.hyperparams import algo_kwargs
        from beam_agents.training.warm_start import check_start

        check_start(hp, algo_kwargs(hp).get("policy_kwargs") or {}, read_init=new)
        return
    from beam_agents.training.es import ESSettings

    try:
        ESSettings.from_hyperparams(hp)
    except (TypeError, ValueError) as exc:
        raise UsageError(f"the es hyperparameters: {exc}") from None
    if not isinstance(hp.get("env_kwargs", {}), dict):
        raise UsageError(f"env_kwargs must be a mapping of env keywords, got {hp.get('env_kwargs')!r}")


def _positive(name: str, value: int | None, upper: int | None = None) -> None:
    if value is not None and (value < 1 or (upper is not None and value > upper)):
        raise UsageError(
            f"{name} must be an integer in [1, {upper}], got {value}"
            if upper
            else f"{name} must be >= 1, got {value}"
        )


def _compare_episodes(value: int | None, default: int) -> int:
    n = default if value is None else int(value)
    if not 0 <= n <= MAX_SEED_BLOCK:
        raise UsageError(f"--compare-episodes must be in [0, {MAX_SEED_BLOCK}], got {n}")
    return n


def versions() -> dict[str, str]:
    """The versions of Python and the packages a run depends on (recorded in config.yml)."""
    import gymnasium
    import stable_baselines3
    import torch

    import beam_env

    return {
        "python": platform.python_version(),
        "beam_env": beam_env.__version__,
        "stable_baselines3": stable_baselines3.__version__,
        "gymnasium": gymnasium.__version__,
        "torch": str(torch.__version__),
        "numpy": str(np.__version__),
    }


@dataclasses.dataclass(frozen=True)
class RunConfig:
    """The resolved settings of a run, field for field the keys of its ``config.yml`` (in order).

    Parameters
    ----------
    algo
        ``"ppo"`` or ``"sac"``.
    env_id
        The env id.
    seed
        The run seed S (:mod:`beam_agents.training.seeds`).
    n_envs
        Training envs.
    n_timesteps
        Agent steps to train for (also ``hyperparams["n_timesteps"]``).
    device
        The torch device.
    config_file
        The hyperparameter file the run was made from.
    eval_freq, eval_episodes
        Agent steps between evaluations; episodes per evaluation.
    save_freq
        Agent steps between checkpoints.
    compare_episodes
        Validation episodes of the final comparison (0: none).
    seeds
        :func:`beam_agents.training.seeds.seed_plan` of the run.
    hyperparams
        The zoo hyperparameters of the env (:mod:`beam_agents.training.hyperparams`).
    versions
        :func:`versions` when the run was made.
    command
        The command line that made it.
    created
        When (ISO 8601, seconds).
    extra
        Keys of a config.yml this class does not know, kept so that a resumed run writes them back.
    """

    algo: str
    env_id: str
    seed: int
    n_envs: int
    n_timesteps: int
    device: str
    config_file: str
    eval_freq: int
    eval_episodes: int
    save_freq: int
    compare_episodes: int
    seeds: dict[str, Any]
    hyperparams: dict[str, Any]
    versions: dict[str, str]
    command: str
    created: str
    extra: dict[str, Any] = dataclasses.field(default_factory=dict)

    # ------------------------------------------------------------------ config.yml
    def to_dict(self) -> dict[str, Any]:
        """The mapping written to config.yml (the fields in order, then ``extra``'s keys)."""
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "extra"}
        out.update(self.extra)
        return out

    @property
    def env_kwargs(self) -> dict[str, Any]:
        """The keywords of ``gym.make`` (the hyperparameters' ``env_kwargs``)."""
        return dict(self.hyperparams.get("env_kwargs") or {})

    @property
    def action_repeat(self) -> int:
        """Env steps per agent step (the ``repeat`` of the config's ActionRepeat ``env_wrapper``)."""
        return action_repeat_of(self.hyperparams)

    # ------------------------------------------------------------------ a new run
    @classmethod
    def create(
        cls,
        *,
        algo: str | None = None,
        env_id: str | None = None,
        config_file: Path | None = None,
        timesteps: int | None = None,
        n_envs: int | None = None,
        seed: int | None = None,
        eval_freq: int | None = None,
        eval_episodes: int = 10,
        save_freq: int | None = None,
        compare_episodes: int | None = None,
        device: str = "cpu",
        command: str = "",
        config_dir: Path = CONFIG_DIR,
        workers: int | None = None,
    ) -> RunConfig:
        """The settings of a new run; each None is the default (``train.py --help`` lists them).

        Parameters
        ----------
        algo
            ``"ppo"``, ``"sac"`` or ``"es"`` (default :func:`default_algo` of the env).
        env_id
            A registered env id (default :data:`DEFAULT_ENV`).
        config_file
            The zoo hyperparameter file (default ``{config_dir}/{algo}.yml``).
        timesteps, n_envs
            Override the file's ``n_timesteps`` and ``n_envs`` (default 1).
        seed
            The run seed >= 0 (default 0).
        eval_freq, save_freq
            Agent steps between evaluations (default n_timesteps / 20) and between checkpoints
            (default n_timesteps / 10).
        eval_episodes
            Episodes per evaluation.
        compare_episodes
            Validation episodes of the final comparison (default 10; 0: none).
        device
            The torch device.
        command
            The command line, recorded.
        config_dir
            Where the default hyperparameter files are (default: the repository's ``configs/``).
        workers
            ES only: override the file's ``workers`` (the pieces a generation is split over).

        Raises
        ------
        UsageError
            An unknown env id, a bad hyperparameter file or entry, or a value out of range (the
            message names the option).
        """
        import gymnasium as gym

        import beam_env  # noqa: F401 - registers the ids

        env_id = env_id or DEFAULT_ENV
        algo = algo or default_algo(env_id)
        if env_id not in gym.registry:
            ids = sorted(k for k in gym.registry if k.startswith("beam_env/"))
            raise UsageError(f"--env {env_id}: unknown env id; the beam_env ids are {ids}")
        config_file = config_file or Path(config_dir) / f"{algo}.yml"
        hp = read_hyperparams(config_file, env_id)
        if timesteps is not None:
            hp["n_timesteps"] = int(timesteps)
        if algo == "es":  # an ES run's "training envs" are its pool of training episodes
            if n_envs is not None:
                hp["pool"] = int(n_envs)
            from beam_agents.training.es import ESSettings

            hp["n_envs"] = int(hp.get("pool", ESSettings.pool))
            if workers is not None:
                _positive("--workers", workers)
                hp["workers"] = int(workers)
        else:
            if workers is not None:
                raise UsageError(f"--workers is for ES runs (--algo es); this run is {algo}")
            if n_envs is not None:
                hp["n_envs"] = int(n_envs)
            hp.setdefault("n_envs", 1)
            hp.setdefault("policy", "MlpPolicy")
        n_timesteps, n_envs = int(float(hp["n_timesteps"])), int(hp["n_envs"])
        hp["n_timesteps"] = n_timesteps
        _positive("n_timesteps (--timesteps)", n_timesteps)
        _positive("n_envs (--n-envs)", n_envs, MAX_SEED_BLOCK)
        _positive("--eval-episodes", eval_episodes, MAX_SEED_BLOCK)
        compare = _compare_episodes(compare_episodes, DEFAULT_COMPARE_EPISODES)
        seed = 0 if seed is None else int(seed)
        if seed < 0:
            raise UsageError(f"--seed must be >= 0, got {seed}")
        eval_freq = eval_freq or max(n_timesteps // 20, 1)
        save_freq = save_freq or max(n_timesteps // 10, 1)
        _positive("--eval-freq", eval_freq)
        _positive("--save-freq", save_freq)
        _check_algo_hyperparams(algo, hp)
        return cls(
            algo=algo,
            env_id=env_id,
            seed=seed,
            n_envs=n_envs,
            n_timesteps=n_timesteps,
            device=device,
            config_file=str(config_file),
            eval_freq=int(eval_freq),
            eval_episodes=int(eval_episodes),
            save_freq=int(save_freq),
            compare_episodes=compare,
            seeds=seed_plan(seed, n_envs, eval_episodes, compare),
            hyperparams=hp,
            versions=versions(),
            command=command,
            created=_dt.datetime.now().isoformat(timespec="seconds"),
        )

    # ------------------------------------------------------------------ a resumed run
    @classmethod
    def load(cls, run_dir: RunDirectory) -> RunConfig:
        """The settings in a run directory's ``config.yml``.

        Raises
        ------
        UsageError
            No config.yml, or one that is damaged or not train.py's (the message names it).
        """
        path = run_dir.config_file
        where = f"--resume {run_dir.path}"
        if not path.is_file():
            raise UsageError(f"{where}: no config.yml there (expected a run directory written by train.py)")
        try:
            cfg = run_dir.read_config()
        except RunFileError as exc:
            raise UsageError(
                f"{where}: {path} is damaged ({exc.reason}); expected the config.yml train.py wrote (restore "
                f"it, or start a new run with another --out)"
            ) from None
        bad = [
            k for k, kind in _NEEDED.items() if not isinstance(cfg, dict) or not isinstance(cfg.get(k), kind)
        ]
        if bad:
            raise UsageError(
                f"{where}: {path} is damaged or not train.py's (missing or bad: {bad}); restore it, or start "
                f"a new run with another --out"
            )
        names = [f.name for f in dataclasses.fields(cls) if f.name != "extra"]
        known = {k: cfg[k] for k in names if k in cfg}
        known.setdefault("compare_episodes", DEFAULT_COMPARE_EPISODES)
        missing = [k for k in names if k not in known]
        if missing:
            raise UsageError(
                f"{where}: {path} is damaged or not train.py's (missing or bad: {missing}); restore it, or "
                f"start a new run with another --out"
            )
        _check_algo_hyperparams(cfg["algo"], cfg["hyperparams"], new=False)
        return cls(**known, extra={k: v for k, v in cfg.items() if k not in names})

    def check_unchanged(self, given: dict[str, Any], run_dir: Path) -> None:
        """Refuse options a resumed run cannot change.

        Parameters
        ----------
        given
            ``{"--algo": ..., "--env": ..., "--seed": ..., "--n-envs": ..., "--config": ...,
            "--out": ...}``: what the command line gave (None: not given). The first four may repeat
            the run's own values; ``--config`` and ``--out`` may not be given at all.
        run_dir
            The run, for the message.

        Raises
        ------
        UsageError
            An option that would change the run.
        """
        stored = {"--algo": self.algo, "--env": self.env_id, "--seed": self.seed, "--n-envs": self.n_envs}
        for flag, value in given.items():
            if value is not None and (stored.get(flag) is None or value != stored[flag]):
                raise UsageError(
                    f"{flag} cannot change when resuming (the run in {run_dir} keeps its settings)"
                )

    def resumed(self, *, timesteps: int | None, device: str, compare_episodes: int | None) -> RunConfig:
        """These settings with a new step target, device and final comparison (None: unchanged).

        Raises
        ------
        UsageError
            ``timesteps`` < 1 or ``compare_episodes`` out of range.
        """
        hp = self.hyperparams
        n_timesteps = self.n_timesteps
        if timesteps is not None:
            _positive("--timesteps", timesteps)
            n_timesteps = int(timesteps)
            hp = {**hp, "n_timesteps": n_timesteps}
        compare = _compare_episodes(compare_episodes, self.compare_episodes)
        seeds = {**self.seeds, "validation": seed_plan(0, 1, 1, compare)["validation"]}
        return dataclasses.replace(
            self,
            n_timesteps=n_timesteps,
            hyperparams=hp,
            device=device,
            compare_episodes=compare,
            seeds=seeds,
        )
