"""Stable-Baselines3 agents (PPO, SAC) behind the project's policy interface.

``load_sb3_policy(name_or_path, env_id)`` gives a :class:`SB3Policy` (``predict`` like every policy in
:mod:`agents`) from

* a shipped agent's name, ``"ppo"`` or ``"sac"`` (:data:`SHIPPED`): the files
  ``agents/pretrained/{algo}-{EnvName}.zip`` and ``{algo}-{EnvName}_vecnormalize.pkl`` for the env id
  (``EnvName`` is the id without its ``beam_env/`` namespace, e.g. ``ppo-SlidingMassBeam-v0.zip``);
* a run directory written by ``train.py``: its best model on the evaluation seeds
  (``best_model.zip``) if it has one, else its latest model (``model.zip``);
* a model zip: the VecNormalize statistics are looked up beside it, as ``{stem}_vecnormalize.pkl``
  (shipped agents, ``train.py``'s ``model.zip`` / ``best_model.zip``), as
  ``{prefix}_vecnormalize_{N}_steps.pkl`` (checkpoints of SB3's ``CheckpointCallback``) or, for a
  run of rl_baselines3_zoo, ``{EnvName}/vecnormalize.pkl`` / ``vecnormalize.pkl``.

The observation statistics are applied with ``training=False`` (frozen) and rewards are never
normalized: the policy is fed the env's raw observations, exactly as the other policies are. When
``train.py``'s ``config.yml`` (next to the zip, or one folder up for a checkpoint) says the run used
VecNormalize, missing statistics are an error rather than a silently wrong agent.

An agent trained through :class:`beam_env.envs.wrappers.ActionRepeat` (the config's zoo-style
``env_wrapper`` entry) decides every ``repeat`` steps: :class:`SB3Policy` holds each of its actions
for that many steps of the plain env (:func:`action_repeat_of` reads it from the run's ``config.yml``,
the shipped agent's provenance JSON or an rl_zoo3 run's ``<EnvName>/config.yml``; a zip on its own
carries it as :data:`REPEAT_ATTRIBUTE`), so it is evaluated on exactly the env every other policy
sees.
"""

from __future__ import annotations

import json
import pickle
import re
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray

from .base import Policy

__all__ = [
    "PRETRAINED_DIR",
    "SHIPPED",
    "ModelFileError",
    "ACTION_REPEAT_PATHS",
    "REPEAT_ATTRIBUTE",
    "SB3Policy",
    "action_repeat_of",
    "detect_algo",
    "env_wrapper_specs",
    "load_sb3_policy",
    "path_loader",
    "shipped_config",
    "shipped_files",
    "zoo_hyperparams",
]

PRETRAINED_DIR = Path(__file__).resolve().parent / "pretrained"
"""Where the shipped agents live."""

SHIPPED: dict[str, dict[str, Any]] = {
    "ppo": {"algo": "ppo", "normalize": True},
    "sac": {"algo": "sac", "normalize": True},
}
"""Names that resolve to shipped agents: name -> algorithm and whether it was trained with VecNormalize."""


class ModelFileError(ValueError):
    """A model or statistics file that is missing, corrupt or of the wrong kind."""


def env_name(env_id: str) -> str:
    """``beam_env/SlidingMassBeam-v0`` -> ``SlidingMassBeam-v0`` (the file-name part of an env id)."""
    return env_id.rsplit("/", 1)[-1].split(":")[-1]


def shipped_files(name: str, env_id: str) -> tuple[Path, Path]:
    """(model zip, VecNormalize statistics) of the shipped agent ``name`` for ``env_id``."""
    if name not in SHIPPED:
        raise ValueError(f"unknown shipped agent {name!r}; shipped: {sorted(SHIPPED)}")
    stem = f"{SHIPPED[name]['algo']}-{env_name(env_id)}"
    return PRETRAINED_DIR / f"{stem}.zip", PRETRAINED_DIR / f"{stem}_vecnormalize.pkl"


def env_wrapper_specs(hyperparams: dict[str, Any]) -> list[tuple[str, dict[str, Any]]]:
    """The zoo-style ``env_wrapper`` entry of ``hyperparams`` as ``(class path, kwargs)`` pairs, in order.

    Accepted forms (rl-baselines3-zoo's): a dotted class path, a one-key mapping
    ``{class path: kwargs}``, or a list of those. Absent or None: ``[]``.

    Raises:
        ValueError: any other form (the message shows the entry and what was expected).
    """
    spec = hyperparams.get("env_wrapper")
    if spec is None:
        return []
    out = []
    for item in spec if isinstance(spec, list) else [spec]:
        if isinstance(item, str):
            out.append((item, {}))
            continue
        if isinstance(item, dict) and len(item) == 1:
            ((path, kwargs),) = item.items()
            if isinstance(path, str) and (kwargs is None or isinstance(kwargs, dict)):
                out.append((path, dict(kwargs or {})))
                continue
        raise ValueError(
            f"env_wrapper: expected a class path such as 'beam_env.envs.wrappers.ActionRepeat', a mapping "
            f"{{class path: {{keyword: value}}}} or a list of those, got {item!r}"
        )
    return out


REPEAT_ATTRIBUTE = "beam_env_action_repeat"
"""The model attribute train.py sets to the run's action repeat (saved in the zip's data, so a zip
copied away from its run still decides at its rate)."""

ACTION_REPEAT_PATHS = ("beam_env.envs.wrappers.ActionRepeat", "beam_env.envs.ActionRepeat")
"""The class paths an ``env_wrapper`` entry may name (matched as text: nothing is imported)."""


def action_repeat_of(hyperparams: dict[str, Any]) -> int:
    """How many env steps each decision of an agent trained with ``hyperparams`` holds its action.

    1 without an ``env_wrapper``; the product of the ``repeat`` of its
    :class:`~beam_env.envs.wrappers.ActionRepeat` entries otherwise.

    Raises:
        ValueError: an entry that is not ActionRepeat (an agent trained through another wrapper
            could not be evaluated on the plain env the other policies see), or bad keywords.
    """
    from beam_env.envs.wrappers import ActionRepeat

    repeat = 1
    for path, kwargs in env_wrapper_specs(hyperparams):
        if path not in ACTION_REPEAT_PATHS:
            raise ValueError(
                f"env_wrapper: {path!r} is not supported; the only wrapper an agent may be trained through "
                f"is beam_env.envs.wrappers.ActionRepeat (its policy replays it on the plain env)"
            )
        if set(kwargs) - {"repeat"}:
            raise ValueError(f"env_wrapper: ActionRepeat takes only 'repeat', got {sorted(kwargs)}")
        try:
            repeat *= ActionRepeat.check_repeat(kwargs.get("repeat", ActionRepeat.DEFAULT_REPEAT))
        except ValueError as exc:
            raise ValueError(f"env_wrapper: ActionRepeat: {exc}") from exc
    return repeat


def _algorithms() -> dict[str, type]:
    from stable_baselines3 import PPO, SAC

    return {"ppo": PPO, "sac": SAC}


def _zip_data(path: Path) -> dict[str, Any]:
    """The JSON ``data`` entry of an SB3 model zip; ModelFileError if the file is not one."""
    if not path.is_file():
        raise ModelFileError(
            f"{path}: no such model file; expected a Stable-Baselines3 model zip "
            f"(model.zip / best_model.zip written by train.py, or a shipped agent)"
        )
    try:
        with zipfile.ZipFile(path) as archive:
            names = archive.namelist()
            if "data" not in names or "policy.pth" not in names:
                raise ModelFileError(
                    f"{path}: a zip file but not a Stable-Baselines3 model "
                    f"(expected the entries 'data' and 'policy.pth', found {sorted(names)[:6]})"
                )
            return json.loads(archive.read("data").decode("utf-8"))
    except ModelFileError:
        raise
    except (zipfile.BadZipFile, OSError, UnicodeDecodeError, json.JSONDecodeError, EOFError) as exc:
        raise ModelFileError(
            f"{path}: corrupt or truncated model file ({type(exc).__name__}: {exc}); expected a "
            f"Stable-Baselines3 model zip written by model.save (train.py writes them atomically)"
        ) from exc


def detect_algo(path: str | Path) -> str:
    """``"ppo"`` or ``"sac"``: the algorithm that saved the model zip at ``path`` (from its data)."""
    path = Path(path)
    data = _zip_data(path)
    if "clip_range" in data or "n_epochs" in data:
        return "ppo"
    if "target_entropy" in data or ("ent_coef" in data and "tau" in data):
        return "sac"
    raise ModelFileError(f"{path}: a Stable-Baselines3 model, but neither PPO nor SAC (expected one of them)")


def _run_config(model_path: Path) -> dict[str, Any] | None:
    """train.py's config.yml of the run the model belongs to (its folder or the one above), if any."""
    for folder in (model_path.parent, model_path.parent.parent):
        cfg = folder / "config.yml"
        if cfg.is_file():
            try:
                data = yaml.safe_load(cfg.read_text())
            except yaml.YAMLError:
                return None
            return data if isinstance(data, dict) and "algo" in data else None
    return None


class _ZooConfigLoader(yaml.SafeLoader):
    """SafeLoader for the config.yml rl_zoo3 dumps with Python tags: its OrderedDict becomes a dict, a
    tuple a tuple, and any other Python object (``nn.Tanh``, ...) the text of its tag. Nothing is
    imported or called."""


def _ordered_dict(loader: yaml.SafeLoader, node: yaml.Node) -> dict[Any, Any]:
    args = loader.construct_sequence(node, deep=True)
    return dict(args[0]) if args else {}


def _python_tag(loader: yaml.SafeLoader, suffix: str, node: yaml.Node) -> Any:
    if suffix == "tuple" and isinstance(node, yaml.SequenceNode):
        return tuple(loader.construct_sequence(node, deep=True))
    return f"!!python/{suffix}"


_ZooConfigLoader.add_constructor(
    "tag:yaml.org,2002:python/object/apply:collections.OrderedDict", _ordered_dict
)
_ZooConfigLoader.add_multi_constructor("tag:yaml.org,2002:python/", _python_tag)


def zoo_hyperparams(model_path: Path) -> dict[str, Any] | None:
    """The hyperparameters of the rl_zoo3 run a model zip belongs to (``<log>/<EnvName>/config.yml``).

    None when the zip is not in a zoo run folder (no sub-folder with both ``config.yml`` and
    ``args.yml``).

    Raises:
        ModelFileError: the zoo's config.yml is there but is not a readable mapping (guessing would
            risk an agent acting at the wrong rate).
    """
    for folder in sorted(p for p in model_path.parent.iterdir() if p.is_dir()):
        cfg = folder / "config.yml"
        if cfg.is_file() and (folder / "args.yml").is_file():
            try:
                data = yaml.load(cfg.read_text(), Loader=_ZooConfigLoader)  # a SafeLoader
            except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
                raise ModelFileError(f"{cfg}: cannot read this rl_zoo3 config ({exc})") from exc
            if not isinstance(data, dict):
                raise ModelFileError(f"{cfg}: expected the rl_zoo3 hyperparameters (a mapping), got {data!r}")
            return data
    return None


def stats_candidates(model_path: Path, env_id: str | None = None) -> list[Path]:
    """Where the VecNormalize statistics of a model zip may be, in the order they are looked for."""
    folder, stem = model_path.parent, model_path.stem
    out = [folder / f"{stem}_vecnormalize.pkl"]
    m = re.fullmatch(r"(.*)_(\d+)_steps", stem)
    if m:  # SB3 CheckpointCallback naming
        out.append(folder / f"{m.group(1)}_vecnormalize_{m.group(2)}_steps.pkl")
    if env_id is not None:  # rl_baselines3_zoo: <log>/<EnvName>/vecnormalize.pkl
        out.append(folder / env_id.replace("/", "-") / "vecnormalize.pkl")
    out.append(folder / "vecnormalize.pkl")
    return out


def load_vecnormalize(path: Path) -> Any:
    """A frozen VecNormalize (statistics only, no env) from a file written by ``VecNormalize.save``."""
    from stable_baselines3.common.vec_env import VecNormalize

    if not path.is_file():
        raise ModelFileError(f"{path}: no such file; expected VecNormalize statistics (VecNormalize.save)")
    try:
        with open(path, "rb") as handle:
            stats = pickle.load(handle)
    except Exception as exc:  # a truncated or foreign pickle raises many kinds of errors
        raise ModelFileError(
            f"{path}: corrupt or truncated statistics file ({type(exc).__name__}: {exc}); expected "
            f"VecNormalize statistics written by VecNormalize.save"
        ) from exc
    if not isinstance(stats, VecNormalize):
        raise ModelFileError(f"{path}: holds a {type(stats).__name__}, expected VecNormalize statistics")
    stats.training = False
    stats.norm_reward = False
    return stats


class SB3Policy(Policy):
    """A trained Stable-Baselines3 model with its (frozen) observation normalization.

    Args:
        model: the loaded PPO or SAC model.
        vecnormalize: the VecNormalize statistics it was trained with, or None.
        name: the name it is reported under.
        path: the model file, for reports.
        config: the run's resolved config (train.py's config.yml, or a shipped agent's provenance
            JSON), if known.
        action_repeat: env steps each decision holds its action (default: :func:`action_repeat_of`
            of the config's hyperparameters; else the model's :data:`REPEAT_ATTRIBUTE`, which
            train.py saves in the zip; else 1).

    Raises:
        ValueError: ``action_repeat`` is not an integer >= 1, or the config's ``env_wrapper``
            cannot be replayed.

    With ``action_repeat`` k > 1 the model is asked for an action at the first step after
    :meth:`reset` (or with a true ``episode_start``) and every k-th step after it; the steps
    between return the held action, as :class:`~beam_env.envs.wrappers.ActionRepeat` did in
    training. For a batch of observations (one row per env) each row keeps its own hold, and
    ``episode_start`` (one flag per row) restarts only the rows whose episode starts. Call
    ``reset`` at the start of each episode (evaluate.py does) and use one policy object per env or
    batch of envs.
    """

    def __init__(
        self,
        model: Any,
        vecnormalize: Any = None,
        name: str = "sb3",
        path: Path | None = None,
        config: dict[str, Any] | None = None,
        action_repeat: int | None = None,
    ) -> None:
        self.model = model
        self.vecnormalize = vecnormalize
        self.name = name
        self.path = path
        self.config = config
        if action_repeat is not None:
            self.action_repeat = _check_action_repeat(action_repeat)
        elif config and isinstance(config.get("hyperparams"), dict):
            self.action_repeat = action_repeat_of(config["hyperparams"])
        else:
            self.action_repeat = _check_action_repeat(getattr(model, REPEAT_ATTRIBUTE, 1))
        self._held: NDArray[np.float32] | None = None  # (rows, action dims): the held actions
        self._age = np.zeros(0, dtype=np.int64)  # steps each row's action has been held

    @property
    def env_kwargs(self) -> dict[str, Any]:
        """The env keywords the agent was trained with (from the run's config; {} if unknown)."""
        if not self.config:
            return {}
        return dict(self.config.get("hyperparams", {}).get("env_kwargs") or {})

    def normalize(self, observation: NDArray[np.float32]) -> NDArray[np.float32]:
        obs = np.asarray(observation, dtype=np.float32)
        if self.vecnormalize is None:
            return obs
        return np.asarray(self.vecnormalize.normalize_obs(obs), dtype=np.float32)

    def reset(self, env: Any = None) -> None:
        """Start of an episode: the next ``predict`` asks the model (drops the held actions)."""
        self._held = None

    def predict(
        self,
        observation: NDArray[np.float32],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        obs = np.asarray(observation, dtype=np.float32)
        batch_shape = obs.shape[:-1]  # () for one observation, (n,) for a batch
        rows = obs.reshape(-1, obs.shape[-1])
        n = rows.shape[0]
        if self._held is None or self._held.shape[0] != n:
            self._held, need = None, np.ones(n, dtype=bool)
        else:
            need = self._age >= self.action_repeat
        if episode_start is not None:
            start = np.asarray(episode_start, dtype=bool).reshape(-1)
            if start.size not in (1, n):
                raise ValueError(
                    f"episode_start: expected 1 or {n} flags (one per observation), got {start.size}"
                )
            need = need | start
        if need.any():
            action, _ = self.model.predict(self.normalize(rows), deterministic=deterministic)
            action = np.asarray(action, dtype=np.float32).reshape(n, -1)
            if self._held is None:
                self._held, self._age = action.copy(), np.zeros(n, dtype=np.int64)
            else:
                self._held[need] = action[need]
            self._age[need] = 0
        self._age += 1
        return self._held.reshape(*batch_shape, -1).copy(), state

    def __repr__(self) -> str:
        return f"SB3Policy(name={self.name!r}, path={str(self.path)!r}, action_repeat={self.action_repeat})"


def _check_action_repeat(value: Any) -> int:
    from beam_env.envs.wrappers import ActionRepeat

    try:
        return ActionRepeat.check_repeat(value)
    except ValueError:
        raise ValueError(
            f"action_repeat must be an integer >= 1 (env steps per decision), got {value!r}"
        ) from None


def shipped_config(model_path: Path) -> dict[str, Any]:
    """The provenance JSON written beside a shipped agent's zip by ``train.py --ship``.

    Raises:
        ModelFileError: the file is missing (it says how the agent decides: its ``env_wrapper``), or
            is not a JSON object with the agent's hyperparameters.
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


def _resolve_path(path: Path) -> Path:
    if path.is_dir():
        for candidate in ("best_model.zip", "model.zip"):
            if (path / candidate).is_file():
                return path / candidate
        zips = sorted(path.glob("*.zip"))  # an rl_baselines3_zoo run: <EnvName>.zip, best_model.zip
        if len(zips) == 1:
            return zips[0]
        raise ModelFileError(
            f"{path}: a directory without a model; expected best_model.zip or model.zip "
            f"(a run directory written by train.py)"
        )
    return path


def load_model(path: str | Path, algo: str | None = None, device: str = "cpu") -> Any:
    """The SB3 model in a zip (ModelFileError naming the path if it is missing or corrupt)."""
    path = Path(path)
    algo = algo or detect_algo(path)
    algorithms = _algorithms()
    if algo not in algorithms:
        raise ValueError(f"unknown algorithm {algo!r}; known: {sorted(algorithms)}")
    try:
        return algorithms[algo].load(path, device=device)
    except ModelFileError:
        raise
    except Exception as exc:
        raise ModelFileError(
            f"{path}: could not load it as a {algo.upper()} model ({type(exc).__name__}: {exc}); expected a "
            f"Stable-Baselines3 {algo.upper()} model zip written by model.save"
        ) from exc


def load_sb3_policy(
    name_or_path: str | Path,
    env_id: str | None = None,
    *,
    device: str = "cpu",
    name: str | None = None,
    action_repeat: int | None = None,
) -> SB3Policy:
    """A shipped agent (``"ppo"``, ``"sac"``: needs ``env_id``), a run directory or a model zip, as a policy.

    ``action_repeat`` overrides the steps each decision holds (default: from the run's config or the
    shipped agent's provenance JSON, or an rl_zoo3 run's ``<EnvName>/config.yml``; give it for a
    model zip trained through ActionRepeat whose config is not beside it).

    Raises:
        ModelFileError: the model or its statistics are missing, corrupt or of the wrong kind (the
            message names the path and what was expected).
        ValueError: an unknown shipped name, or a shipped name without an env id.
    """
    if action_repeat is not None:
        _check_action_repeat(action_repeat)  # a bad argument is the caller's error, not the file's
    key = str(name_or_path)
    if key in SHIPPED:
        if env_id is None:
            raise ValueError(f"the shipped agent {key!r} needs an env id (one per environment)")
        model_path, stats_path = shipped_files(key, env_id)
        if not model_path.is_file():
            raise ModelFileError(
                f"{model_path}: no shipped {key} agent for {env_id} (expected this file; train one with "
                f"`python train.py --algo {SHIPPED[key]['algo']} --env {env_id}`)"
            )
        model = load_model(model_path, SHIPPED[key]["algo"], device)
        stats = load_vecnormalize(stats_path) if SHIPPED[key]["normalize"] else None
        return _policy(model, stats, name or key, model_path, shipped_config(model_path), action_repeat)

    path = Path(name_or_path)
    if not path.exists():
        raise ModelFileError(
            f"{path}: no such file or directory; expected a shipped agent name {sorted(SHIPPED)}, a run "
            f"directory written by train.py or a Stable-Baselines3 model zip"
        )
    model_path = _resolve_path(path)
    config = _run_config(model_path)
    algo = config.get("algo") if config else None
    model = load_model(model_path, algo, device)
    if config and env_id is not None and config.get("env_id") not in (None, env_id):
        import warnings

        warnings.warn(
            f"{model_path} was trained on {config.get('env_id')}, and is being used on {env_id}", stacklevel=2
        )
    stats = None
    for candidate in stats_candidates(model_path, env_id or (config or {}).get("env_id")):
        if candidate.is_file():
            stats = load_vecnormalize(candidate)
            break
    if stats is None and config and config.get("hyperparams", {}).get("normalize"):
        expected = stats_candidates(model_path)[0]
        raise ModelFileError(
            f"{expected}: missing; the run in {model_path.parent} was trained with VecNormalize and its "
            f"statistics are expected there"
        )
    label = name or (f"{config['algo']}:{model_path.parent.name}" if config else model_path.stem)
    if config is None and action_repeat is None:  # a zoo run: its env_wrapper is replayed too
        zoo = zoo_hyperparams(model_path)
        if zoo is not None:
            config = {"source": "rl_zoo3", "hyperparams": zoo}
    return _policy(model, stats, label, model_path, config, action_repeat)


def _policy(
    model: Any, stats: Any, name: str, path: Path, config: dict[str, Any] | None, repeat: int | None
) -> SB3Policy:
    try:
        return SB3Policy(model, stats, name=name, path=path, config=config, action_repeat=repeat)
    except ValueError as exc:  # a config whose env_wrapper cannot be replayed
        raise ModelFileError(f"{path}: {exc}") from exc


def path_loader(path: str | Path, env_id: str | None = None) -> SB3Policy | None:
    """For :func:`agents.registry.register_path_loader`: an SB3Policy for a model zip or a run directory
    (train.py's, or rl_baselines3_zoo's), None for any other path."""
    p = Path(path)
    if p.is_dir() and any(p.glob("*.zip")):
        return load_sb3_policy(p, env_id)
    if p.suffix == ".zip":
        return load_sb3_policy(p, env_id)
    return None
