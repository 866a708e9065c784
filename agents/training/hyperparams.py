"""The hyperparameter file of a run, in the rl-baselines3-zoo layout (``configs/{algo}.yml``).

Top-level keys are env ids; each holds the zoo keys of that env: ``n_timesteps``, ``n_envs``,
``policy``, ``normalize`` (bool, a dict or a zoo string such as
``"dict(norm_obs=True, norm_reward=False)"``), ``env_kwargs``, ``policy_kwargs`` (a dict or a zoo
string), schedules ``"lin_<value>"``, ``env_wrapper`` (zoo syntax; only
``beam_env.envs.wrappers.ActionRepeat``, see :func:`beam_agents.action_repeat.action_repeat_of`); every
other key goes to the algorithm's constructor. The same file works with
``python -m rl_zoo3.train -conf FILE``.
"""

from __future__ import annotations

import ast
import copy
import re
from pathlib import Path
from typing import Any

import yaml

from beam_agents.action_repeat import action_repeat_of
from beam_agents.training.errors import UsageError

__all__ = [
    "OWN_KEYS",
    "SCHEDULE_KEYS",
    "START_KEYS",
    "UNSUPPORTED_KEYS",
    "algo_kwargs",
    "check_hyperparams",
    "normalize_kwargs",
    "read_hyperparams",
    "resume_kwargs",
    "wrap_action_repeat",
    "zoo_eval",
]

START_KEYS = (
    "init", "imitate", "imitate_rounds", "imitate_episodes", "imitate_epochs", "imitate_learning_rate",
    "imitate_batch_size", "imitate_pool", "imitate_workers",
)  # fmt: skip
"""The start of a ``GatedMlpPolicy`` (:mod:`beam_agents.training.warm_start`; not zoo keys)."""

OWN_KEYS = ("n_timesteps", "n_envs", "policy", "normalize", "env_kwargs", "env_wrapper", "policy_kwargs",
            *START_KEYS)  # fmt: skip
"""Keys train.py handles itself (every other key goes to the algorithm's constructor)."""

UNSUPPORTED_KEYS = (
    "frame_stack",
    "vec_env_wrapper",
    "callback",
    "monitor_kwargs",
    "noise_type",
    "noise_std",
    "replay_buffer_class",
    "replay_buffer_kwargs",
)
"""rl_zoo3 keys train.py refuses."""

SCHEDULE_KEYS = ("learning_rate", "clip_range", "clip_range_vf")
"""Keys that may hold a ``"lin_<value>"`` schedule."""


def read_hyperparams(path: Path, env_id: str) -> dict[str, Any]:
    """The hyperparameters of ``env_id`` in a zoo-layout YAML file (top-level keys are env ids).

    Parameters
    ----------
    path
        The YAML file (``--config``).
    env_id
        The env whose entry is read.

    Returns
    -------
    dict
        A deep copy of the entry.

    Raises
    ------
    UsageError
        No such file, not YAML, no entry for ``env_id``, an entry that is not a mapping, rl_zoo3
        keys train.py does not support, or no ``n_timesteps``.
    """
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
    bad = [k for k in hp if k in UNSUPPORTED_KEYS]
    if bad:
        raise UsageError(f"--config {path}: {bad} are rl_zoo3 features that train.py does not support")
    if "n_timesteps" not in hp:
        raise UsageError(f"--config {path}: the entry for {env_id} needs n_timesteps")
    return copy.deepcopy(hp)


def zoo_eval(text: str, what: str) -> Any:
    """A zoo-style Python expression (``"dict(net_arch=[64, 64], activation_fn=nn.Tanh)"``), safely.

    Only literals, ``dict(...)`` and attributes of ``torch.nn`` (``nn.ReLU``) are allowed; nothing is
    imported or called otherwise.

    Parameters
    ----------
    text
        The expression.
    what
        The key it comes from, for messages.

    Raises
    ------
    UsageError
        The text does not parse, or uses anything else.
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
    """VecNormalize keywords from the zoo ``normalize`` key.

    Returns
    -------
    dict or None
        None: no normalization. With a ``gamma`` hyperparameter it is passed on (as rl_zoo3 does:
        the return normalization uses the algorithm's discount).

    Raises
    ------
    UsageError
        ``normalize`` is neither a bool nor a dict (nor a zoo string of one).
    """
    value = hp.get("normalize", False)
    if isinstance(value, str):
        value = zoo_eval(value, "normalize")
    if value is False or value is None:
        return None
    kwargs: dict[str, Any] = {} if value is True else dict(value)
    if not isinstance(value, (bool, dict)):
        raise UsageError(f"normalize must be a bool or a dict, got {value!r}")
    if "gamma" in hp:
        kwargs["gamma"] = hp["gamma"]
    return kwargs


def algo_kwargs(hp: dict[str, Any]) -> dict[str, Any]:
    """The constructor keywords of the algorithm (zoo semantics for schedules and policy_kwargs).

    Raises
    ------
    UsageError
        A schedule that is neither a number nor ``"lin_<value>"``, or bad ``policy_kwargs``.
    """
    from stable_baselines3.common.utils import LinearSchedule

    kwargs = {k: v for k, v in hp.items() if k not in OWN_KEYS}
    for key in SCHEDULE_KEYS:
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
        policy_kwargs = zoo_eval(policy_kwargs, "policy_kwargs")
    if policy_kwargs:
        kwargs["policy_kwargs"] = policy_kwargs
    return kwargs


def resume_kwargs(hp: dict[str, Any]) -> dict[str, Any]:
    """The schedule and ``train_freq`` keywords of :func:`algo_kwargs` (what a resumed model takes from
    the config instead of unpickling them from its zip)."""
    return {k: v for k, v in algo_kwargs(hp).items() if k in (*SCHEDULE_KEYS, "train_freq")}


def check_hyperparams(hp: dict[str, Any]) -> int:
    """Check what train.py interprets in ``hp`` (normalize, the constructor keywords, env_wrapper).

    Returns
    -------
    int
        The action repeat: env steps per agent step (:func:`beam_agents.action_repeat.action_repeat_of`).

    Raises
    ------
    UsageError
        Whatever is wrong, named by its key.
    """
    normalize_kwargs(hp)
    algo_kwargs(hp)
    try:
        return action_repeat_of(hp)
    except ValueError as exc:
        raise UsageError(str(exc)) from exc


def wrap_action_repeat(env: Any, hp: dict[str, Any]) -> Any:
    """``env`` inside ActionRepeat when the config asks for it (after Monitor, as rl_zoo3 does)."""
    from beam_env.envs.wrappers import ActionRepeat

    repeat = action_repeat_of(hp)
    return ActionRepeat(env, repeat) if repeat > 1 else env
