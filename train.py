"""Train PPO or SAC (Stable-Baselines3) on a beam_env environment, then compare it with the baseline.

    python train.py                                      # PPO on SlidingMassBeam-v0 (configs/ppo.yml)
    python train.py --algo sac --env beam_env/MovableSupportBeam-v0
    python train.py --timesteps 20000 --out runs/quick   # a short run into a chosen directory
    python train.py --resume runs/quick                  # continue an interrupted (or finished) run

Hyperparameters come from ``configs/{algo}.yml`` (or ``--config FILE``), keyed by env id in the
rl-baselines3-zoo layout, so the same file works with ``python -m rl_zoo3.train -conf FILE``. Keys:
``n_timesteps``, ``n_envs``, ``policy``, ``normalize`` (bool, a dict or a zoo string such as
``"dict(norm_obs=True, norm_reward=False)"``), ``env_kwargs``, ``policy_kwargs`` (a dict or a zoo
string), schedules ``"lin_<value>"``, ``env_wrapper`` (zoo syntax; only
``beam_env.envs.wrappers.ActionRepeat``, so that the agent can be replayed on the plain env: with it
every agent step, and so ``n_timesteps``, ``--timesteps``, ``--eval-freq`` and ``--save-freq``,
counts ``repeat`` env steps); every other key goes to the algorithm's constructor.

Run directory (``--out DIR``, default ``runs/{algo}-{EnvName}-s{seed}-{date}-{time}``)::

    config.yml                     the resolved settings (algo, env, seeds, hyperparameters, versions)
    hyperparams.yml                the hyperparameters alone, zoo layout: reusable with --config / -conf
    state.json                     progress: status, num_timesteps, the latest complete checkpoint
    model.zip                      latest model (end of training, Ctrl-C, or the last checkpoint)
    model_vecnormalize.json        its VecNormalize statistics (JSON: loading them runs no code)
    best_model.zip                 best mean return on the evaluation seeds (what evaluate.py loads)
    best_model_vecnormalize.json   the statistics saved with it
    checkpoints/                   model_{N}_steps.zip, model_vecnormalize_{N}_steps.json,
                                   model_replay_buffer_{N}_steps.npz (SAC; the latest only)
    monitor/                       Monitor CSVs of the training envs ({i}.monitor.csv; appended on resume)
    logs/segment-{k}/progress.csv  SB3's CSV log of each training segment (k = 0, then one per --resume);
                                   TensorBoard event files beside it when the tensorboard package is installed
    eval/evaluations.npz           EvalCallback's history (timesteps, returns per evaluation episode)
    learning_curve.png             evaluation and training returns against environment steps
    comparison.json                the agent against the baseline on the validation seeds

Seeds (every ``reset(seed=...)`` that train.py makes; the ranges are disjoint):

==========================  ==================================================================
0 - 9_999                   never used by train.py: reserved for reported results (evaluate.py's
                            README table uses 100-119) and the benchmark studies
10_000 - 10_999             EvalCallback: evaluation episode k is reset(seed=10_000 + k), the
                            same episodes at every evaluation (model selection: best_model.zip)
20_000 - 20_999             the comparison with the baseline printed at the end (validation)
1_000_000 + 1_000 S + i     training env i of a run with --seed S (i < n_envs <= 1_000): its first
                            reset; its later episodes continue that env's own generator (autoreset
                            without a seed), across --resume too (the generator states are saved
                            with every checkpoint). SB3's own env seeding is overridden.
==========================  ==================================================================

``--seed S`` also seeds torch, numpy and the action-space sampling (SAC's warm-up) through SB3.

Ctrl-C stops at the next rollout boundary (PPO: after the rollout being collected is dropped or the
update being made is finished; SAC: after the current step), saves a checkpoint whose step count is
exactly the experience the model has learned from, and exits with code 130; ``--resume DIR`` then
continues with the same settings and timestep counter. A second Ctrl-C aborts at once, keeping the
last complete checkpoint. Every model and statistics file is written to a temporary file and moved
into place (``os.replace``), so a crash never leaves a half-written file where a good one was.
"""

from __future__ import annotations

import argparse
import ast
import copy
import csv
import datetime as _dt
import inspect
import json
import os
import platform
import re
import shlex
import signal
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from agents.evaluation import mean_ci
from agents.safe_files import load_vecnormalize_json, save_vecnormalize_json
from agents.sb3_policy import (
    ENV_ATTRIBUTE,
    REPEAT_ATTRIBUTE,
    ModelFileError,
    action_repeat_of,
    env_name,
    load_model,
    load_sb3_policy,
)

ROOT = Path(__file__).resolve().parent
CONFIG_DIR = ROOT / "configs"
DEFAULT_ENV = "beam_env/SlidingMassBeam-v0"
ALGOS = ("ppo", "sac")

RESERVED_SEEDS = (0, 9_999)
EVAL_SEED_BASE = 10_000
VALIDATION_SEED_BASE = 20_000
TRAIN_SEED_BASE = 1_000_000
TRAIN_SEED_STRIDE = 1_000
MAX_SEED_BLOCK = 1_000  # n_envs, eval episodes and validation episodes are each at most this

# zoo keys train.py handles itself (everything else goes to the algorithm's constructor)
_OWN_KEYS = ("n_timesteps", "n_envs", "policy", "normalize", "env_kwargs", "env_wrapper", "policy_kwargs")
_UNSUPPORTED_KEYS = (
    "frame_stack",
    "vec_env_wrapper",
    "callback",
    "monitor_kwargs",
    "noise_type",
    "noise_std",
    "replay_buffer_class",
    "replay_buffer_kwargs",
)
_SCHEDULE_KEYS = ("learning_rate", "clip_range", "clip_range_vf")

EXIT_INTERRUPTED = 130


class UsageError(Exception):
    """A bad command line or config: printed without a traceback, exit code 2."""


# ---------------------------------------------------------------------- seeds
def train_seed(seed: int, rank: int) -> int:
    """The seed of the first reset of training env ``rank`` in a run with ``--seed seed``."""
    return TRAIN_SEED_BASE + TRAIN_SEED_STRIDE * seed + rank


def seed_plan(seed: int, n_envs: int, eval_episodes: int, validation_episodes: int) -> dict[str, Any]:
    """The seeds a run uses, as recorded in config.yml."""
    return {
        "training_first_resets": [train_seed(seed, 0), train_seed(seed, n_envs - 1)],
        "training_later_episodes": "each env continues its own generator (autoreset without a seed)",
        "evaluation": [EVAL_SEED_BASE, EVAL_SEED_BASE + eval_episodes - 1],
        "validation": [VALIDATION_SEED_BASE, VALIDATION_SEED_BASE + validation_episodes - 1]
        if validation_episodes
        else [],
        "reserved_for_reported_results": list(RESERVED_SEEDS),
    }


# ---------------------------------------------------------------------- atomic files
def atomic_write(path: Path, write: Callable[[Any], None]) -> None:
    """Write a file through ``write(handle)`` into a temporary file beside it, then move it into place.

    A crash (or an exception in ``write``) leaves the previous file untouched and no temporary file.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        with open(tmp, "wb") as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def atomic_text(path: Path, text: str) -> None:
    atomic_write(path, lambda handle: handle.write(text.encode("utf-8")))


def save_model(model: Any, path: Path) -> None:
    """model.save, atomically."""
    atomic_write(path, lambda handle: model.save(handle))


def save_vecnormalize(vecnormalize: Any, path: Path) -> None:
    """The VecNormalize statistics and settings as JSON (not VecNormalize.save's pickle), atomically."""
    atomic_write(path, lambda handle: save_vecnormalize_json(vecnormalize, handle))


_BUFFER_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


def save_replay_buffer(model: Any, path: Path) -> None:
    """The replay buffer's arrays and position as npz (not SB3's pickle), atomically."""
    buffer = model.replay_buffer
    arrays = {k: getattr(buffer, k) for k in _BUFFER_ARRAYS if getattr(buffer, k, None) is not None}
    arrays.update(pos=np.array(buffer.pos), full=np.array(buffer.full))
    atomic_write(path, lambda handle: np.savez(handle, **arrays))


def load_replay_buffer(model: Any, path: Path) -> None:
    """Fill the model's (freshly allocated) replay buffer from :func:`save_replay_buffer`'s npz
    (ModelFileError naming the file if it is missing, damaged or of other shapes)."""
    buffer = model.replay_buffer
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except Exception as exc:  # noqa: BLE001 - a damaged npz raises many kinds of errors
        raise ModelFileError(
            f"{path}: damaged or unreadable replay buffer ({type(exc).__name__}: {exc}); expected the npz "
            f"train.py writes"
        ) from exc
    expected = {k: getattr(buffer, k) for k in _BUFFER_ARRAYS if getattr(buffer, k, None) is not None}
    for k, current in expected.items():
        if k not in arrays or arrays[k].shape != current.shape or arrays[k].dtype != current.dtype:
            got = arrays[k].shape if k in arrays else "nothing"
            raise ModelFileError(f"{path}: replay buffer {k!r} of shape {got}, expected {current.shape}")
    pos, full = arrays.get("pos"), arrays.get("full")
    if pos is None or full is None or not 0 <= int(pos) < buffer.buffer_size:
        raise ModelFileError(f"{path}: replay buffer without a valid position ('pos', 'full')")
    for k in expected:
        setattr(buffer, k, arrays[k])
    buffer.pos, buffer.full = int(pos), bool(full)


# ---------------------------------------------------------------------- hyperparameters
def read_hyperparams(path: Path, env_id: str) -> dict[str, Any]:
    """The hyperparameters of ``env_id`` in a zoo-layout YAML file (top-level keys are env ids)."""
    if not path.is_file():
        raise UsageError(
            f"--config {path}: no such file (expected a YAML file keyed by env id, like configs/ppo.yml)"
        )
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise UsageError(f"--config {path}: not valid YAML ({exc})") from exc
    if not isinstance(data, dict):
        raise UsageError(f"--config {path}: expected a mapping of env ids to hyperparameters")
    if env_id not in data:
        raise UsageError(f"--config {path} has no entry for {env_id}; it has {sorted(map(str, data))}")
    hp = data[env_id]
    if not isinstance(hp, dict):
        raise UsageError(f"--config {path}: the entry for {env_id} must be a mapping of hyperparameters")
    bad = [k for k in hp if k in _UNSUPPORTED_KEYS]
    if bad:
        raise UsageError(f"--config {path}: {bad} are rl_zoo3 features that train.py does not support")
    if "n_timesteps" not in hp:
        raise UsageError(f"--config {path}: the entry for {env_id} needs n_timesteps")
    return copy.deepcopy(hp)


def _zoo_eval(text: str, what: str) -> Any:
    """A zoo-style Python expression ("dict(net_arch=[64, 64], activation_fn=nn.Tanh)"), safely.

    Only literals, ``dict(...)`` and attributes of ``torch.nn`` (``nn.ReLU``) are allowed.
    """
    from torch import nn

    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError as exc:
        raise UsageError(f"{what}: cannot parse {text!r} ({exc.msg})") from exc

    def ev(node: ast.AST) -> Any:
        if isinstance(node, ast.Constant):
            return node.value
        if isinstance(node, (ast.List, ast.Tuple)):
            items = [ev(e) for e in node.elts]
            return items if isinstance(node, ast.List) else tuple(items)
        if isinstance(node, ast.Dict):
            return {ev(k): ev(v) for k, v in zip(node.keys, node.values, strict=True)}
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            return -ev(node.operand)
        if isinstance(node, ast.Name) and node.id in ("True", "False", "None"):
            return {"True": True, "False": False, "None": None}[node.id]
        if (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and node.func.id == "dict"
            and not node.args
        ):
            return {kw.arg: ev(kw.value) for kw in node.keywords}
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id == "nn":
            if hasattr(nn, node.attr):
                return getattr(nn, node.attr)
        raise UsageError(f"{what}: {ast.unparse(node)!r} is not allowed (literals, dict(...) and nn.* only)")

    return ev(tree.body)


def normalize_kwargs(hp: dict[str, Any]) -> dict[str, Any] | None:
    """VecNormalize keywords from the zoo ``normalize`` key (None: no normalization)."""
    value = hp.get("normalize", False)
    if isinstance(value, str):
        value = _zoo_eval(value, "normalize")
    if value is False or value is None:
        return None
    kwargs: dict[str, Any] = {} if value is True else dict(value)
    if not isinstance(value, (bool, dict)):
        raise UsageError(f"normalize must be a bool or a dict, got {value!r}")
    if "gamma" in hp:  # as rl_zoo3 does: the return normalization uses the algorithm's discount
        kwargs["gamma"] = hp["gamma"]
    return kwargs


def decision_repeat(hp: dict[str, Any]) -> int:
    """Env steps per agent step: the ``repeat`` of the config's ActionRepeat ``env_wrapper`` (1 if none)."""
    try:
        return action_repeat_of(hp)
    except ValueError as exc:
        raise UsageError(str(exc)) from exc


def wrap_decisions(env: Any, hp: dict[str, Any]) -> Any:
    """``env`` inside ActionRepeat when the config asks for it (after Monitor, as rl_zoo3 does)."""
    from beam_env.envs.wrappers import ActionRepeat

    repeat = decision_repeat(hp)
    return ActionRepeat(env, repeat) if repeat > 1 else env


def algo_kwargs(hp: dict[str, Any]) -> dict[str, Any]:
    """The constructor keywords of the algorithm (zoo semantics for schedules and policy_kwargs)."""
    from stable_baselines3.common.utils import LinearSchedule

    kwargs = {k: v for k, v in hp.items() if k not in _OWN_KEYS}
    for key in _SCHEDULE_KEYS:
        value = kwargs.get(key)
        if isinstance(value, str):
            m = re.fullmatch(r"lin_([-+0-9.eE]+)", value)
            if not m:
                raise UsageError(f"{key}: expected a number or 'lin_<value>', got {value!r}")
            kwargs[key] = LinearSchedule(float(m.group(1)), 0.0, 1.0)
    if isinstance(kwargs.get("train_freq"), list):
        kwargs["train_freq"] = tuple(kwargs["train_freq"])
    policy_kwargs = hp.get("policy_kwargs")
    if isinstance(policy_kwargs, str):
        policy_kwargs = _zoo_eval(policy_kwargs, "policy_kwargs")
    if policy_kwargs:
        kwargs["policy_kwargs"] = policy_kwargs
    return kwargs


def resume_kwargs(hp: dict[str, Any]) -> dict[str, Any]:
    """The schedule and train_freq keywords of :func:`algo_kwargs` (what a resumed model takes from the
    config instead of unpickling them from its zip)."""
    return {k: v for k, v in algo_kwargs(hp).items() if k in (*_SCHEDULE_KEYS, "train_freq")}


# ---------------------------------------------------------------------- command line
def parse_args(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(
        description="Train PPO or SAC on a beam_env environment, then compare it with the stepwise baseline.",
        epilog="Seeds, the run directory and Ctrl-C / --resume are described in train.py's docstring.",
    )
    p.add_argument("--algo", choices=ALGOS, default=None, help="algorithm (default: ppo)")
    p.add_argument("--env", default=None, help=f"env id (default: {DEFAULT_ENV})")
    p.add_argument(
        "--timesteps",
        type=int,
        default=None,
        help="total agent steps (default: n_timesteps of the config); each is `repeat` env steps when "
        "the config's env_wrapper is ActionRepeat, else one",
    )
    p.add_argument("--seed", type=int, default=None, help="run seed S >= 0 (default: 0)")
    p.add_argument("--n-envs", type=int, default=None, help="training envs (default: n_envs of the config)")
    p.add_argument(
        "--config", type=Path, default=None, help="hyperparameter YAML (default: configs/{algo}.yml)"
    )
    p.add_argument(
        "--out", type=Path, default=None, help="run directory (default: runs/{algo}-{EnvName}-s{seed}-{time})"
    )
    p.add_argument("--resume", type=Path, default=None, metavar="DIR", help="continue the run in DIR")
    p.add_argument("--device", default="cpu", help="torch device (default: cpu)")
    p.add_argument(
        "--eval-freq",
        type=int,
        default=None,
        help="agent steps between evaluations (default: n_timesteps / 20)",
    )
    p.add_argument("--eval-episodes", type=int, default=10, help="episodes per evaluation (default: 10)")
    p.add_argument(
        "--save-freq",
        type=int,
        default=None,
        help="agent steps between checkpoints (default: n_timesteps / 10)",
    )
    p.add_argument(
        "--compare-episodes",
        type=int,
        default=None,
        help="validation episodes of the final comparison with the baseline (0: skip; default: 10)",
    )
    p.add_argument(
        "--torch-threads",
        type=int,
        default=1,
        help="torch CPU threads (default 1: small networks run slower with more on a shared machine)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--dummy-vec-env",
        action="store_true",
        help="train on DummyVecEnv over single envs even when the env has a native vector env "
        "(the same numbers, slower)",
    )
    p.add_argument(
        "--ship",
        action="store_true",
        help="when done, copy the best model and its statistics to agents/pretrained/{algo}-{EnvName}.* "
        "(the shipped agents), with a provenance file",
    )
    return p.parse_args(argv)


def _positive(name: str, value: int | None, upper: int | None = None) -> None:
    if value is not None and (value < 1 or (upper is not None and value > upper)):
        raise UsageError(
            f"{name} must be an integer in [1, {upper}], got {value}"
            if upper
            else f"{name} must be >= 1, got {value}"
        )


def check_compare_episodes(args: argparse.Namespace, default: int = 10) -> int:
    n = default if args.compare_episodes is None else int(args.compare_episodes)
    if not 0 <= n <= MAX_SEED_BLOCK:
        raise UsageError(f"--compare-episodes must be in [0, {MAX_SEED_BLOCK}], got {n}")
    return n


def versions() -> dict[str, str]:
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


def new_config(args: argparse.Namespace) -> dict[str, Any]:
    """The resolved settings of a new run (written to config.yml)."""
    import gymnasium as gym

    import beam_env  # noqa: F401 - registers the ids

    algo = args.algo or "ppo"
    env_id = args.env or DEFAULT_ENV
    if env_id not in gym.registry:
        ids = sorted(k for k in gym.registry if k.startswith("beam_env/"))
        raise UsageError(f"--env {env_id}: unknown env id; the beam_env ids are {ids}")
    config_file = args.config or CONFIG_DIR / f"{algo}.yml"
    hp = read_hyperparams(config_file, env_id)
    if args.timesteps is not None:
        hp["n_timesteps"] = int(args.timesteps)
    if args.n_envs is not None:
        hp["n_envs"] = int(args.n_envs)
    hp.setdefault("n_envs", 1)
    hp.setdefault("policy", "MlpPolicy")
    n_timesteps, n_envs = int(float(hp["n_timesteps"])), int(hp["n_envs"])
    hp["n_timesteps"] = n_timesteps
    _positive("n_timesteps (--timesteps)", n_timesteps)
    _positive("n_envs (--n-envs)", n_envs, MAX_SEED_BLOCK)
    _positive("--eval-episodes", args.eval_episodes, MAX_SEED_BLOCK)
    compare = check_compare_episodes(args)
    seed = 0 if args.seed is None else int(args.seed)
    if seed < 0:
        raise UsageError(f"--seed must be >= 0, got {seed}")
    eval_freq = args.eval_freq or max(n_timesteps // 20, 1)
    save_freq = args.save_freq or max(n_timesteps // 10, 1)
    _positive("--eval-freq", eval_freq)
    _positive("--save-freq", save_freq)
    normalize_kwargs(hp)  # validate now
    algo_kwargs(hp)
    decision_repeat(hp)
    return {
        "algo": algo,
        "env_id": env_id,
        "seed": seed,
        "n_envs": n_envs,
        "n_timesteps": n_timesteps,
        "device": args.device,
        "config_file": str(config_file),
        "eval_freq": int(eval_freq),
        "eval_episodes": int(args.eval_episodes),
        "save_freq": int(save_freq),
        "compare_episodes": compare,
        "seeds": seed_plan(seed, n_envs, args.eval_episodes, compare),
        "hyperparams": hp,
        "versions": versions(),
        "command": shlex.join(["python", "train.py", *sys.argv[1:]]),
        "created": _dt.datetime.now().isoformat(timespec="seconds"),
    }


def resume_config(args: argparse.Namespace) -> dict[str, Any]:
    """The settings of the run in --resume DIR (only --timesteps, --device and the extras may change)."""
    run_dir = args.resume
    path = run_dir / "config.yml"
    if not path.is_file():
        raise UsageError(
            f"--resume {run_dir}: no config.yml there (expected a run directory written by train.py)"
        )
    try:
        cfg = yaml.safe_load(path.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise UsageError(
            f"--resume {run_dir}: {path} is damaged ({type(exc).__name__}); expected the config.yml train.py "
            f"wrote (restore it, or start a new run with another --out)"
        ) from None
    needed = {"algo": str, "env_id": str, "seed": int, "n_envs": int, "n_timesteps": int, "hyperparams": dict,
              "seeds": dict}  # fmt: skip
    bad = [k for k, kind in needed.items() if not isinstance(cfg, dict) or not isinstance(cfg.get(k), kind)]
    if bad:
        raise UsageError(
            f"--resume {run_dir}: {path} is damaged or not train.py's (missing or bad: {bad}); restore it, "
            f"or start a new run with another --out"
        )
    fixed = {
        "--algo": (args.algo, cfg["algo"]),
        "--env": (args.env, cfg["env_id"]),
        "--seed": (args.seed, cfg["seed"]),
        "--n-envs": (args.n_envs, cfg["n_envs"]),
        "--config": (args.config, None),
        "--out": (args.out, None),
    }
    for flag, (given, stored) in fixed.items():
        if given is not None and (stored is None or given != stored):
            raise UsageError(f"{flag} cannot change when resuming (the run in {run_dir} keeps its settings)")
    if args.timesteps is not None:
        _positive("--timesteps", args.timesteps)
        cfg["n_timesteps"] = cfg["hyperparams"]["n_timesteps"] = int(args.timesteps)
    cfg["device"] = args.device
    cfg["compare_episodes"] = check_compare_episodes(args, cfg.get("compare_episodes", 10))
    cfg["seeds"]["validation"] = seed_plan(0, 1, 1, cfg["compare_episodes"])["validation"]
    return cfg


# ---------------------------------------------------------------------- environments
def _training_seeds_wrapper():
    import gymnasium as gym

    class TrainingSeeds(gym.Wrapper):
        """First reset with the run's training seed; later resets continue the env's generator.

        The seeds a VecEnv passes in (SB3 reseeds its envs from the model's seed) are ignored, so the
        training episodes are exactly those of the documented training seeds.
        """

        def __init__(self, env: gym.Env, first_seed: int) -> None:
            super().__init__(env)
            self.first_seed = first_seed
            self._started = False

        def reset(self, *, seed: int | None = None, options: dict | None = None):
            seed = None if self._started else self.first_seed
            self._started = True
            return self.env.reset(seed=seed, options=options)

        def rng_state(self) -> dict[str, Any]:
            return copy.deepcopy(self.env.unwrapped.np_random.bit_generator.state)

        def set_rng_state(self, state: dict[str, Any]) -> None:
            self.env.unwrapped.np_random.bit_generator.state = copy.deepcopy(state)
            self._started = True

    return TrainingSeeds


def make_train_env(
    cfg: dict[str, Any], run_dir: Path, append_monitor: bool, dummy_vec_env: bool = False
) -> Any:
    """The training VecEnv: the env's native vector env when it has one (all envs stepped as arrays
    in one call, :class:`agents.native_vec_env.NativeVecEnv`), else (or with ``dummy_vec_env``,
    ``--dummy-vec-env``) DummyVecEnv of Monitor-wrapped envs (SubprocVecEnv was 2x slower on 2 cores).

    Both give the same numbers (observations, rewards, episodes, Monitor CSVs, the training seeds and
    their generator states for --resume), so a run is the same run on either path.
    """
    import gymnasium as gym
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    from agents.native_vec_env import NativeVecEnv, has_native_vector_env

    wrapper = _training_seeds_wrapper()
    env_kwargs = dict(cfg["hyperparams"].get("env_kwargs") or {})
    (run_dir / "monitor").mkdir(parents=True, exist_ok=True)
    if not dummy_vec_env and has_native_vector_env(cfg["env_id"]):
        return NativeVecEnv(
            cfg["env_id"],
            n_envs=cfg["n_envs"],
            seed=train_seed(cfg["seed"], 0),  # env i: train_seed(seed, i), as TrainingSeeds seeds them
            env_kwargs=env_kwargs,
            repeat=decision_repeat(cfg["hyperparams"]),
            monitor_dir=run_dir / "monitor",
            monitor_append=append_monitor,
            fixed_seeds=True,  # SB3's model seed does not override the training seeds
        )

    def factory(rank: int) -> Callable[[], gym.Env]:
        def make() -> gym.Env:
            env = gym.make(cfg["env_id"], **env_kwargs)
            env = Monitor(env, str(run_dir / "monitor" / str(rank)), override_existing=not append_monitor)
            return wrapper(wrap_decisions(env, cfg["hyperparams"]), train_seed(cfg["seed"], rank))

        return make

    return DummyVecEnv([factory(i) for i in range(cfg["n_envs"])])


def make_eval_env(cfg: dict[str, Any], n_envs: int, train_env: Any) -> Any:
    """One env per evaluation episode (episode k is reset(seed=base + k)), normalized like training."""
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    env_kwargs = dict(cfg["hyperparams"].get("env_kwargs") or {})
    venv = make_vec_env(
        cfg["env_id"],
        n_envs=n_envs,
        seed=EVAL_SEED_BASE,
        env_kwargs=env_kwargs,
        wrapper_class=lambda env: wrap_decisions(env, cfg["hyperparams"]),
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
    return venv.env_method("rng_state")


# ---------------------------------------------------------------------- callbacks
def make_callbacks(
    cfg: dict[str, Any], run_dir: Path, state: dict[str, Any], eval_env: Any
) -> tuple[Any, Any, Any]:
    """(interrupt, evaluation, checkpoint) callbacks; see their docstrings."""
    from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback

    def say(text: str) -> None:
        try:
            from tqdm import tqdm

            tqdm.write(text)
        except ImportError:  # pragma: no cover - tqdm is a dependency
            print(text, flush=True)

    class GracefulInterrupt(BaseCallback):
        """First Ctrl-C: stop at the next rollout boundary (then train.py saves); second: abort at once.

        PPO drops the rollout being collected, and SAC the step being taken, when a callback stops
        them, so the step counter is set back to the start of that rollout: the checkpoint then counts
        exactly the experience the model has learned from, and --resume loses no steps.
        """

        def __init__(self) -> None:
            super().__init__()
            self.requested = False
            self.stopped = False
            self._rollout_start_steps = 0
            self._previous = None
            self._base_rows: list[int] = []
            self.rollout_rows: list[int] = []  # Monitor CSV lines when the current rollout started

        def current_rows(self) -> list[int]:
            """Lines of each Monitor CSV now: those at the start plus one per episode since."""
            episodes = self.training_env.env_method("get_episode_rewards")
            return [b + len(e) for b, e in zip(self._base_rows, episodes, strict=True)]

        def _handler(self, signum, frame) -> None:  # noqa: ANN001
            self.requested = True
            signal.signal(signal.SIGINT, signal.default_int_handler)
            say(
                "\nCtrl-C: stopping at the next rollout boundary and saving a checkpoint "
                "(Ctrl-C again aborts, keeping the last complete checkpoint)"
            )

        def _on_training_start(self) -> None:
            self._previous = signal.signal(signal.SIGINT, self._handler)
            episodes = self.training_env.env_method("get_episode_rewards")
            rows = monitor_rows(run_dir, cfg["n_envs"])
            self._base_rows = [r - len(e) for r, e in zip(rows, episodes, strict=True)]
            self.rollout_rows = rows

        def _on_training_end(self) -> None:
            if signal.getsignal(signal.SIGINT) == self._handler:
                signal.signal(signal.SIGINT, self._previous or signal.default_int_handler)

        def _on_rollout_start(self) -> None:
            self._rollout_start_steps = self.model.num_timesteps
            self.rollout_rows = self.current_rows()

        def _on_step(self) -> bool:
            if self.requested:
                self.model.num_timesteps = self._rollout_start_steps
                self.num_timesteps = self._rollout_start_steps
                self.stopped = True
                return False
            return True

    interrupt = GracefulInterrupt()

    class TimestepEval(EvalCallback):
        """EvalCallback on fixed seeds, scheduled by env steps (so it survives --resume), saving the
        best model and its VecNormalize statistics together, atomically."""

        def __init__(self) -> None:
            super().__init__(
                eval_env,
                n_eval_episodes=cfg["eval_episodes"],
                eval_freq=1,
                log_path=str(run_dir / "eval"),
                best_model_save_path=None,
                deterministic=True,
                verbose=0,
                warn=False,
            )
            self.every = cfg["eval_freq"]
            best = state.get("best_mean_reward")
            self.best_mean_reward = -np.inf if best is None else float(best)
            history = run_dir / "eval" / "evaluations.npz"
            if history.is_file():  # continue the history of an interrupted run
                upto = int((state.get("checkpoint") or {}).get("num_timesteps", 0))
                with np.load(history) as h:
                    keep = [i for i, t in enumerate(h["timesteps"]) if t <= upto]
                    self.evaluations_timesteps = [int(h["timesteps"][i]) for i in keep]
                    self.evaluations_results = [list(h["results"][i]) for i in keep]
                    self.evaluations_length = [list(h["ep_lengths"][i]) for i in keep]

        def _init_callback(self) -> None:
            super()._init_callback()
            self.next_at = (self.model.num_timesteps // self.every + 1) * self.every

        def _on_step(self) -> bool:
            return True

        def _on_rollout_start(self) -> None:
            # at rollout boundaries: PPO's model changes only there (SAC's rollout is train_freq steps)
            n = int(self.model.num_timesteps)
            if n >= self.next_at and not interrupt.requested:
                self.next_at = (n // self.every + 1) * self.every
                self.evaluate_now()

        def evaluate_now(self) -> bool:
            self.num_timesteps = int(self.model.num_timesteps)
            self.eval_env.seed(EVAL_SEED_BASE)  # the same episodes at every evaluation
            best_before = self.best_mean_reward
            result = super()._on_step()
            returns = self.evaluations_results[-1]
            new_best = self.best_mean_reward > best_before
            if new_best:
                save_model(self.model, run_dir / "best_model.zip")
                vn = self.model.get_vec_normalize_env()
                if vn is not None:
                    save_vecnormalize(vn, run_dir / "best_model_vecnormalize.json")
                state["best_mean_reward"] = float(self.best_mean_reward)
                state["best_timesteps"] = int(self.num_timesteps)
                write_state(run_dir, state)  # consistent with best_model.zip whatever happens next
            say(
                f"eval @ {self.num_timesteps:>9,d} steps: mean return {np.mean(returns):9.2f} "
                f"+/- {np.std(returns):7.2f}{'  (new best)' if new_best else ''}"
            )
            return result

    class AtomicCheckpoint(CheckpointCallback):
        """CheckpointCallback (model, VecNormalize, SAC's replay buffer) taken at rollout boundaries,
        scheduled by env steps, written atomically, recorded in state.json after all its files."""

        def __init__(self, venv: Any) -> None:
            super().__init__(
                save_freq=cfg["save_freq"],
                save_path=str(run_dir / "checkpoints"),
                name_prefix="model",
                save_replay_buffer=True,
                save_vecnormalize=True,
            )
            self.venv = venv

        def _init_callback(self) -> None:
            super()._init_callback()
            self.next_at = (self.model.num_timesteps // self.save_freq + 1) * self.save_freq

        def _on_step(self) -> bool:
            return True

        def _on_rollout_start(self) -> None:
            # at a rollout boundary every counted step has been learned from
            if self.model.num_timesteps >= self.next_at and not interrupt.requested:
                self.next_at = (self.model.num_timesteps // self.save_freq + 1) * self.save_freq
                self.save_now("running")

        def save_now(self, status: str) -> None:
            self.num_timesteps = n = int(self.model.num_timesteps)
            files: dict[str, Any] = {"num_timesteps": n}
            model_path = Path(self._checkpoint_path(extension="zip"))
            save_model(self.model, model_path)
            files["model"] = str(model_path.relative_to(run_dir))
            vn = self.model.get_vec_normalize_env()
            if vn is not None:
                path = Path(self._checkpoint_path("vecnormalize_", extension="json"))
                save_vecnormalize(vn, path)
                files["vecnormalize"] = str(path.relative_to(run_dir))
            if getattr(self.model, "replay_buffer", None) is not None:
                path = Path(self._checkpoint_path("replay_buffer_", extension="npz"))
                save_replay_buffer(self.model, path)
                files["replay_buffer"] = str(path.relative_to(run_dir))
            files["env_rng"] = env_rng_states(self.venv)
            # the episodes of a rollout dropped by Ctrl-C are not the checkpoint's (see GracefulInterrupt)
            files["monitor_rows"] = (
                interrupt.rollout_rows if status == "interrupted" else interrupt.current_rows()
            )
            # the latest model at the top of the run directory too
            save_model(self.model, run_dir / "model.zip")
            if vn is not None:
                save_vecnormalize(vn, run_dir / "model_vecnormalize.json")
            state.update(status=status, num_timesteps=n, checkpoint=files)
            write_state(run_dir, state)
            for old in (run_dir / "checkpoints").glob("model_replay_buffer_*_steps.*"):
                if old.name != Path(files.get("replay_buffer", "")).name:
                    old.unlink(missing_ok=True)  # replay buffers are large: keep the latest only

    return interrupt, TimestepEval(), AtomicCheckpoint


def write_state(run_dir: Path, state: dict[str, Any]) -> None:
    atomic_text(run_dir / "state.json", json.dumps(state, indent=1) + "\n")


def read_state(run_dir: Path) -> dict[str, Any]:
    """state.json of a run ({} if there is none); UsageError naming it if it is damaged."""
    path = run_dir / "state.json"
    if not path.is_file():
        return {}
    try:
        state = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise UsageError(
            f"--resume {run_dir}: {path} is damaged ({type(exc).__name__}: {exc}); it records the last "
            f"complete checkpoint: restore it, or start a new run with another --out"
        ) from None
    ckpt = state.get("checkpoint") if isinstance(state, dict) else None
    if not isinstance(state, dict) or not (
        ckpt is None
        or isinstance(ckpt, dict)
        and isinstance(ckpt.get("num_timesteps"), int)
        and isinstance(ckpt.get("model"), str)
    ):
        raise UsageError(
            f"--resume {run_dir}: {path} is damaged (expected a JSON object whose 'checkpoint' is null or "
            f"has 'num_timesteps' and 'model'); restore it, or start a new run with another --out"
        )
    return state


def monitor_rows(run_dir: Path, n_envs: int) -> list[int]:
    """Lines in each training env's Monitor CSV now (recorded with a checkpoint)."""
    rows = []
    for i in range(n_envs):
        path = run_dir / "monitor" / f"{i}.monitor.csv"
        try:
            rows.append(len(path.read_bytes().splitlines(keepends=True)))
        except OSError:
            rows.append(0)
    return rows


def truncate_monitors(run_dir: Path, rows: list[int]) -> None:
    """Cut each Monitor CSV back to the lines it had at the checkpoint (the episodes of rollouts dropped
    after it are not the resumed run's)."""
    for i, n in enumerate(rows):
        path = run_dir / "monitor" / f"{i}.monitor.csv"
        if path.is_file():
            lines = path.read_bytes().splitlines(keepends=True)
            if len(lines) > n:
                atomic_write(path, lambda handle, keep=lines[:n]: handle.write(b"".join(keep)))


# ---------------------------------------------------------------------- the model
def build_model(
    cfg: dict[str, Any], run_dir: Path, state: dict[str, Any] | None, dummy_vec_env: bool = False
) -> tuple[Any, Any]:
    """(model, training VecEnv): a new model, or the run's latest checkpoint when ``state`` has one."""
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.vec_env import VecNormalize

    algorithm = {"ppo": PPO, "sac": SAC}[cfg["algo"]]
    hp = cfg["hyperparams"]
    resuming = state is not None and state.get("checkpoint")
    if resuming and isinstance(state["checkpoint"].get("monitor_rows"), list):
        truncate_monitors(run_dir, state["checkpoint"]["monitor_rows"])
    venv = make_train_env(cfg, run_dir, append_monitor=bool(resuming), dummy_vec_env=dummy_vec_env)
    nkw = normalize_kwargs(hp)
    if not resuming:
        if nkw is not None:
            venv = VecNormalize(venv, **nkw)
        model = algorithm(
            hp.get("policy", "MlpPolicy"),
            venv,
            seed=cfg["seed"],
            device=cfg["device"],
            verbose=0,
            **algo_kwargs(hp),
        )
        return model, venv
    ckpt = state["checkpoint"]
    old = [ckpt[k] for k in ("vecnormalize", "replay_buffer") if str(ckpt.get(k, "")).endswith(".pkl")]
    if old:
        raise UsageError(
            f"--resume {run_dir}: its checkpoint keeps {old} as pickles (an older train.py), which are not "
            f"loaded (unpickling runs any code a file carries); start a new run"
        )
    if nkw is not None:
        venv = load_vecnormalize_json(run_dir / ckpt["vecnormalize"], venv)  # ModelFileError naming it
    model_path = run_dir / ckpt["model"]
    # nothing unpickled: the entries that need it are the env's spaces and the config's own objects
    own, defaults = resume_kwargs(hp), inspect.signature(algorithm.__init__).parameters
    overrides = {k: own.get(k, defaults[k].default) for k in (*_SCHEDULE_KEYS, "train_freq") if k in defaults}
    overrides["lr_schedule"] = None  # rebuilt from learning_rate by _setup_model
    model = load_model(
        model_path,
        cfg["algo"],
        cfg["device"],
        observation_space=venv.observation_space,
        action_space=venv.action_space,
        overrides=overrides,
        env=venv,
        env_label=cfg["env_id"],
    )
    if ckpt.get("replay_buffer"):
        load_replay_buffer(model, run_dir / ckpt["replay_buffer"])
    for i, rng in enumerate(ckpt.get("env_rng") or []):
        venv.env_method("set_rng_state", rng, indices=[i])
    return model, venv


def make_logger(run_dir: Path, segment: int) -> tuple[Any, list[str]]:
    from stable_baselines3.common.logger import configure

    formats = ["csv"]
    try:
        import tensorboard  # noqa: F401

        formats.append("tensorboard")
    except ImportError:
        pass
    return configure(str(run_dir / "logs" / f"segment-{segment}"), formats), formats


# ---------------------------------------------------------------------- after training
def plot_learning_curve(
    run_dir: Path, title: str, reference: dict[str, float] | None = None, repeat: int = 1
) -> Path | None:
    """learning_curve.png: evaluation and training returns against agent steps (``repeat`` env steps each)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    train_x, train_y = [], []
    segments = sorted(
        (run_dir / "logs").glob("segment-*/progress.csv"), key=lambda p: int(p.parent.name.split("-")[1])
    )
    for progress in segments:
        try:
            with open(progress) as handle:
                for row in csv.DictReader(handle):
                    if row.get("rollout/ep_rew_mean") and row.get("time/total_timesteps"):
                        train_x.append(float(row["time/total_timesteps"]))
                        train_y.append(float(row["rollout/ep_rew_mean"]))
        except (OSError, ValueError):
            continue
    if train_x:
        ax.plot(train_x, train_y, color="0.6", lw=1, label="training episodes (mean of the last 100)")
    history = run_dir / "eval" / "evaluations.npz"
    if history.is_file():
        with np.load(history) as h:
            t, r = h["timesteps"], h["results"]
        if len(t):
            # the same episodes at every evaluation, so the means are comparable along the curve (the
            # spread across episodes is mostly the maneuvers' and would hide the trend)
            label = f"evaluation (mean of {r.shape[1]} fixed seeds)"
            ax.plot(t, r.mean(axis=1), "o-", color="C0", ms=3, label=label)
    for i, (label, value) in enumerate((reference or {}).items()):
        ax.axhline(value, color=f"C{i + 1}", ls="--", lw=1, label=label)
    if not ax.lines:
        plt.close(fig)
        return None
    ax.set_xlabel("environment steps" if repeat == 1 else f"agent steps ({repeat} environment steps each)")
    ax.set_ylabel("episode return")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    out = run_dir / "learning_curve.png"
    atomic_write(out, lambda handle: fig.savefig(handle, format="png", dpi=110))
    plt.close(fig)
    return out


def load_reference_policy(name: str, env_id: str) -> Any:
    """A reference policy by its registry name (``baseline``: the paper's stepwise optimizer)."""
    from agents.registry import load_policy

    return load_policy(name, env_id)


def run_episodes(policy: Any, env_id: str, env_kwargs: dict[str, Any], seeds: list[int]) -> list[float]:
    """The return of each episode reset(seed=s), with the project's policy protocol."""
    import gymnasium as gym

    env = gym.make(env_id, **env_kwargs)
    returns = []
    for s in seeds:
        obs, _ = env.reset(seed=s)
        policy.reset(env)
        total, done = 0.0, False
        while not done:
            action, _ = policy.predict(obs, deterministic=True)
            obs, reward, terminated, truncated, _ = env.step(action)
            total += float(reward)
            done = terminated or truncated
        returns.append(total)
    env.close()
    return returns


def compare_with_baseline(
    agent: Any, env_id: str, env_kwargs: dict[str, Any], n_episodes: int
) -> dict[str, Any]:
    """The agent and the stepwise baseline on the validation seeds: returns and the paired difference."""
    seeds = list(range(VALIDATION_SEED_BASE, VALIDATION_SEED_BASE + n_episodes))
    results: dict[str, Any] = {"env": env_id, "seeds": seeds, "policies": {}}
    for label, policy in (("agent", agent), ("baseline", load_reference_policy("baseline", env_id))):
        t0 = time.perf_counter()
        returns = run_episodes(policy, env_id, env_kwargs, seeds)
        mean, half = mean_ci(returns)
        results["policies"][label] = {
            "name": getattr(policy, "name", label),
            "returns": returns,
            "mean_return": mean,
            "ci95": half,
            "wall_s": time.perf_counter() - t0,
        }
    diff = np.subtract(results["policies"]["agent"]["returns"], results["policies"]["baseline"]["returns"])
    mean, half = mean_ci(diff)
    results["difference"] = {"mean": mean, "ci95": half, "agent_better_on": int((diff > 0).sum())}
    return results


def print_comparison(results: dict[str, Any]) -> None:
    seeds = results["seeds"]
    print(f"\nagent vs baseline on {len(seeds)} validation seeds {seeds[0]}-{seeds[-1]} ({results['env']}):")
    for label in ("agent", "baseline"):
        p = results["policies"][label]
        print(f"  {label:<9} {p['name']:<32} mean return {p['mean_return']:10.3f} +/- {p['ci95']:.3f}")
    d = results["difference"]
    verdict = (
        "the agent is better"
        if d["mean"] - d["ci95"] > 0
        else "the baseline is better"
        if d["mean"] + d["ci95"] < 0
        else "no clear difference"
    )
    print(
        f"  paired difference (agent - baseline): {d['mean']:+.3f} +/- {d['ci95']:.3f} (95%), "
        f"agent better on {d['agent_better_on']}/{len(seeds)} seeds: {verdict}"
    )


# ---------------------------------------------------------------------- main
def default_run_dir(cfg: dict[str, Any]) -> Path:
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    return ROOT / "runs" / f"{cfg['algo']}-{env_name(cfg['env_id'])}-s{cfg['seed']}-{stamp}"


def train(args: argparse.Namespace) -> int:
    import torch

    torch.set_num_threads(max(1, args.torch_threads))
    import beam_env  # noqa: F401 - registers the env ids

    resuming = args.resume is not None
    if resuming:
        run_dir = args.resume.resolve()
        cfg = resume_config(args)
        state = read_state(run_dir)
        if not state.get("checkpoint"):
            # stopped before its first checkpoint: nothing to continue, so start it over
            print(
                f"{run_dir}: no complete checkpoint yet; restarting the run from step 0 with its config.yml"
            )
            for name in (
                "model.zip",
                "model_vecnormalize.json",
                "best_model.zip",
                "best_model_vecnormalize.json",
            ):
                (run_dir / name).unlink(missing_ok=True)
            state = new_state()
            resuming = False
            segment = 0
        else:
            done = int(state["checkpoint"]["num_timesteps"])
            if done >= cfg["n_timesteps"]:
                if state.get("status") == "finished" and final_outputs_missing(run_dir, cfg):
                    print(f"{run_dir}: trained; completing the final comparison and learning curve")
                    finish_run(run_dir, cfg, decision_repeat(cfg["hyperparams"]), state)
                else:
                    print(
                        f"{run_dir}: already trained for {done:,d} of {cfg['n_timesteps']:,d} steps; "
                        f"pass a larger --timesteps to train on"
                    )
                if args.ship:
                    for path in ship(run_dir, cfg, state):
                        print(f"shipped: {path}")
                return 0
            segment = int(state.get("segments", 1))
    else:
        cfg = new_config(args)
        run_dir = (args.out or default_run_dir(cfg)).resolve()
        if run_dir.exists() and any(run_dir.iterdir()):
            raise UsageError(
                f"--out {run_dir} exists and is not empty: use --resume {run_dir} or another --out"
            )
        run_dir.mkdir(parents=True, exist_ok=True)
        state = new_state()
        segment = 0
    atomic_text(run_dir / "config.yml", yaml.safe_dump(cfg, sort_keys=False))
    atomic_text(
        run_dir / "hyperparams.yml", yaml.safe_dump({cfg["env_id"]: cfg["hyperparams"]}, sort_keys=False)
    )

    model, venv = build_model(cfg, run_dir, state if resuming else None, dummy_vec_env=args.dummy_vec_env)
    repeat = decision_repeat(cfg["hyperparams"])
    setattr(model, REPEAT_ATTRIBUTE, repeat)  # saved in every zip of the run (agents.sb3_policy reads it)
    setattr(model, ENV_ATTRIBUTE, cfg["env_id"])  # so is the env it is made for
    logger, formats = make_logger(run_dir, segment)
    model.set_logger(logger)
    eval_env = make_eval_env(cfg, cfg["eval_episodes"], venv)
    interrupt, evaluation, checkpoint_cls = make_callbacks(cfg, run_dir, state, eval_env)
    checkpoint = checkpoint_cls(venv)
    start_steps = int(model.num_timesteps)
    state.update(status="running", segments=segment + 1)
    write_state(run_dir, state)
    held = f" (decisions, {repeat} env steps each)" if repeat > 1 else ""
    print(
        f"{'resuming' if resuming else 'training'} {cfg['algo'].upper()} on {cfg['env_id']} "
        f"from {start_steps:,d} to {cfg['n_timesteps']:,d} steps{held} with {cfg['n_envs']} envs -> {run_dir}"
    )
    if "tensorboard" not in formats:
        print("  (tensorboard is not installed: logs are CSV, logs/segment-*/progress.csv)")
    from stable_baselines3.common.callbacks import CallbackList

    t0 = time.perf_counter()
    aborted = False
    try:
        model.learn(
            total_timesteps=cfg["n_timesteps"] - start_steps,
            callback=CallbackList([interrupt, evaluation, checkpoint]),
            reset_num_timesteps=not resuming,
            progress_bar=not args.no_progress,
        )
    except KeyboardInterrupt:
        aborted = True
    wall = time.perf_counter() - t0
    state["wall_s"] = float(state.get("wall_s") or 0.0) + wall
    steps = int(model.num_timesteps) - start_steps
    if aborted:
        state["status"] = "aborted"
        write_state(run_dir, state)
        print(
            f"\naborted: the last complete checkpoint ({state['num_timesteps']:,d} steps) is kept; "
            f"continue with: python train.py --resume {shlex.quote(str(run_dir))}",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    if interrupt.stopped:
        checkpoint.save_now("interrupted")
        plot_learning_curve(
            run_dir,
            f"{cfg['algo'].upper()} on {cfg['env_id']} (interrupted)",
            repeat=repeat,
        )
        print(
            f"\ninterrupted at {model.num_timesteps:,d} of {cfg['n_timesteps']:,d} steps; checkpoint saved.\n"
            f"continue with: python train.py --resume {shlex.quote(str(run_dir))}"
        )
        return EXIT_INTERRUPTED
    if evaluation.evaluations_timesteps[-1:] != [int(model.num_timesteps)]:
        evaluation.evaluate_now()  # the final model takes part in the choice of the best
    checkpoint.save_now("finished")
    state["steps_per_s"] = steps / wall if wall > 0 else None
    write_state(run_dir, state)
    held = f" of {repeat} env steps each" if repeat > 1 else ""
    print(
        f"\ntrained {steps:,d} steps{held} in {wall / 60:.1f} min ({steps / max(wall, 1e-9):,.0f} steps/s); "
        f"best evaluation return {state.get('best_mean_reward') or float('nan'):.3f} "
        f"at {state.get('best_timesteps', 0):,d} steps"
    )

    finish_run(run_dir, cfg, repeat, state)
    if args.ship:
        for path in ship(run_dir, cfg, state):
            print(f"shipped: {path}")
    return 0


def new_state() -> dict[str, Any]:
    """state.json of a run that has not trained yet."""
    return {
        "status": "starting",
        "num_timesteps": 0,
        "checkpoint": None,
        "best_mean_reward": None,
        "segments": 0,
        "wall_s": 0.0,
    }


def final_outputs_missing(run_dir: Path, cfg: dict[str, Any]) -> bool:
    """Whether a finished run lacks what finish_run writes (an interrupted final comparison)."""
    return (cfg["compare_episodes"] > 0 and not (run_dir / "comparison.json").is_file()) or not (
        run_dir / "learning_curve.png"
    ).is_file()


def finish_run(run_dir: Path, cfg: dict[str, Any], repeat: int, state: dict[str, Any]) -> None:
    """After training: the comparison with the baseline (comparison.json) and learning_curve.png
    (again by ``--resume`` if they were interrupted)."""
    reference = None
    if cfg["compare_episodes"] > 0:
        agent = load_sb3_policy(run_dir, cfg["env_id"], name=f"{cfg['algo']} (best_model.zip)")
        results = compare_with_baseline(
            agent, cfg["env_id"], dict(cfg["hyperparams"].get("env_kwargs") or {}), cfg["compare_episodes"]
        )
        # the baseline on the evaluation episodes too: the reference line of the learning curve
        eval_seeds = list(range(EVAL_SEED_BASE, EVAL_SEED_BASE + cfg["eval_episodes"]))
        env_kwargs = dict(cfg["hyperparams"].get("env_kwargs") or {})
        baseline = load_reference_policy("baseline", cfg["env_id"])
        baseline_eval = run_episodes(baseline, cfg["env_id"], env_kwargs, eval_seeds)
        results["baseline_on_evaluation_seeds"] = {"seeds": eval_seeds, "returns": baseline_eval,
                                                   "mean_return": float(np.mean(baseline_eval))}  # fmt: skip
        atomic_text(run_dir / "comparison.json", json.dumps(results, indent=1) + "\n")
        print_comparison(results)
        reference = {"baseline (the same evaluation seeds)": float(np.mean(baseline_eval))}
    png = plot_learning_curve(run_dir, f"{cfg['algo'].upper()} on {cfg['env_id']}", reference, repeat)
    print(f"\nrun directory: {run_dir}")
    print(
        "  best_model.zip (+ best_model_vecnormalize.json), model.zip, config.yml"
        + (f", {png.name}" if png else "")
    )
    print(
        f"held-out results: python evaluate.py --env {cfg['env_id']} "
        f"--policies {shlex.quote(str(run_dir))},baseline --seeds 100-119"
    )


def ship(run_dir: Path, cfg: dict[str, Any], state: dict[str, Any]) -> list[Path]:
    """Copy the run's best model (and statistics) to agents/pretrained/, with a provenance JSON."""
    import hashlib

    from agents.sb3_policy import SHIPPED, shipped_files

    name = cfg["algo"]
    model_dst, stats_dst = shipped_files(name, cfg["env_id"])
    model_src = run_dir / "best_model.zip"
    stats_src = run_dir / "best_model_vecnormalize.json"
    written = []
    atomic_write(model_dst, lambda h: h.write(model_src.read_bytes()))
    written.append(model_dst)
    if SHIPPED[name]["normalize"]:
        if not stats_src.is_file():
            raise UsageError(f"--ship: {stats_src} is missing (the shipped {name} agents use VecNormalize)")
        atomic_write(stats_dst, lambda h: h.write(stats_src.read_bytes()))
        written.append(stats_dst)
    comparison = run_dir / "comparison.json"
    repeat = decision_repeat(cfg["hyperparams"])
    provenance = {
        "algo": cfg["algo"],
        "env_id": cfg["env_id"],
        "command": cfg["command"],
        "resumed_with": shlex.join(["python", "train.py", *sys.argv[1:]]) if "--resume" in sys.argv else None,
        "seed": cfg["seed"],
        "num_timesteps": state.get("num_timesteps"),
        "best_timesteps": state.get("best_timesteps"),
        "best_mean_reward_eval_seeds": state.get("best_mean_reward"),
        "eval_seeds": cfg["seeds"]["evaluation"],
        "action_repeat": repeat,
        "env_steps": (state.get("num_timesteps") or 0) * repeat,
        "wall_s": state.get("wall_s"),
        "steps_per_s": (state.get("num_timesteps") or 0) / state["wall_s"] if state.get("wall_s") else None,
        "env_steps_per_s": (state.get("num_timesteps") or 0) * repeat / state["wall_s"]
        if state.get("wall_s")
        else None,
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform()},
        "date": _dt.datetime.now().isoformat(timespec="seconds"),
        "versions": cfg["versions"],
        "hyperparams": cfg["hyperparams"],
        "validation": json.loads(comparison.read_text()) if comparison.is_file() else None,
        "sha256": hashlib.sha256(model_dst.read_bytes()).hexdigest(),
        "vecnormalize_file": stats_dst.name if SHIPPED[name]["normalize"] else None,
        "vecnormalize_sha256": hashlib.sha256(stats_dst.read_bytes()).hexdigest()
        if SHIPPED[name]["normalize"]
        else None,
        "run_dir": run_dir.name,
    }
    meta = model_dst.with_suffix(".json")
    atomic_text(meta, json.dumps(provenance, indent=1) + "\n")
    written.append(meta)
    return written


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    try:
        return train(args)
    except UsageError as exc:
        print(f"train.py: error: {exc}", file=sys.stderr)
        return 2
    except ModelFileError as exc:  # names the file and what was expected
        print(f"train.py: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # outside training (setup, the final comparison): nothing half-written
        print("\ntrain.py: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
