"""Stable-Baselines3 agents (PPO, SAC) behind the project's policy interface.

``load_sb3_policy(name_or_path, env_id)`` gives a :class:`SB3Policy` (``predict`` like every policy in
:mod:`agents`) from

* a shipped agent's name, ``"ppo"`` or ``"sac"`` (:data:`~beam_agents.learned.catalogue.SHIPPED`): the files
  ``agents/pretrained/{algo}-{EnvName}.zip`` and ``{algo}-{EnvName}_vecnormalize.json`` for the env id
  (``EnvName`` is the id without its ``beam_env/`` namespace, e.g. ``ppo-SlidingMassBeam-v0.zip``),
  each checked against the sha256 its provenance JSON records;
* a run directory written by ``train.py``: its best model on the evaluation seeds
  (``best_model.zip``) if it has one, else its latest model (``model.zip``);
* a model zip: the VecNormalize statistics are looked up beside it, as ``{stem}_vecnormalize.json``
  (shipped agents, ``train.py``'s ``model.zip`` / ``best_model.zip``), as
  ``{prefix}_vecnormalize_{N}_steps.json`` (train.py's checkpoints) or, for a run of
  rl_baselines3_zoo, ``{EnvName}/vecnormalize.pkl`` / ``vecnormalize.pkl``.

Loading runs no code from the files (:mod:`beam_agents.files.safe_loading`): the zip is loaded with every
pickled entry of its ``data`` replaced (SB3's ``custom_objects``: the env's spaces, the algorithm's own
policy class, schedules rebuilt from their text), and the statistics are JSON. Whatever would need
a pickle (a custom policy class, ``policy_kwargs`` holding classes, a ``.pkl`` of statistics, as
SB3's ``VecNormalize.save`` and rl_zoo3 write) is refused with :class:`UnsafeFileError` unless
``trust_pickle=True`` (``evaluate.py --trust-pickle``), for files the user trusts.

The model must fit the env: its observation and action spaces are compared with the env's
(:class:`SpaceMismatchError`), and the env it was made for (the run's ``config.yml``, a provenance
JSON beside the zip, or :data:`~beam_agents.learned.sb3_files.ENV_ATTRIBUTE` in the zip) must be the env
id it is loaded for.

The observation statistics are applied with ``training=False`` (frozen) and rewards are never
normalized: the policy is fed the env's raw observations, exactly as the other policies are. When
``train.py``'s ``config.yml`` (next to the zip, or one folder up for a checkpoint) says the run used
VecNormalize, missing statistics are an error rather than a silently wrong agent.

An agent trained through :class:`beam_env.envs.wrappers.ActionRepeat` (the config's zoo-style
``env_wrapper`` entry) decides every ``repeat`` steps: :class:`SB3Policy` holds each of its actions
for that many steps of the plain env (:func:`beam_agents.action_repeat.action_repeat_of` reads it from
the run's ``config.yml``, the shipped agent's provenance JSON or an rl_zoo3 run's
``<EnvName>/config.yml``; a zip on its own carries it as
:data:`~beam_agents.learned.sb3_files.REPEAT_ATTRIBUTE`), so it is evaluated on exactly the env every
other policy sees.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from beam_agents.action_repeat import (
    action_repeat_of,
    check_action_repeat,
)
from beam_agents.base import Policy
from beam_agents.files.run_directory import RunDirectory
from beam_agents.files.safe_loading import (
    ModelFileError,
    SpaceMismatchError,
    describe_space,
    read_model_file,
    safe_custom_objects,
    sha256_of,
    spaces_match,
)
from beam_agents.learned.catalogue import NOT_SHIPPED, SHIPPED, shipped_config, shipped_files
from beam_agents.learned.sb3_files import (
    ENV_ATTRIBUTE,
    REPEAT_ATTRIBUTE,
    algorithms,
    detect_algo,
    load_vecnormalize,
    run_config,
    stats_candidates,
    zip_data,
    zoo_hyperparams,
)

__all__ = ["SB3Policy", "WrongEnvError", "load_model", "load_sb3_policy", "path_loader"]


class WrongEnvError(ModelFileError):
    """A model made for another env than the one it is loaded for."""


class SB3Policy(Policy):
    """A trained Stable-Baselines3 model with its (frozen) observation normalization.

    With ``action_repeat`` k > 1 the model is asked for an action at the first step after
    :meth:`reset` (or with a true ``episode_start``) and every k-th step after it; the steps
    between return the held action, as :class:`~beam_env.envs.wrappers.ActionRepeat` did in
    training. For a batch of observations (one row per env) each row keeps its own hold, and
    ``episode_start`` (one flag per row) restarts only the rows whose episode starts. Call
    ``reset`` at the start of each episode (evaluate.py does) and use one policy object per env or
    batch of envs.

    Parameters
    ----------
    model : PPO or SAC
        The loaded model.
    vecnormalize : VecNormalize or None, optional
        The VecNormalize statistics it was trained with, or None.
    name : str, optional
        The name it is reported under.
    path : Path or None, optional
        The model file, for reports.
    config : dict or None, optional
        The run's resolved config (train.py's config.yml, or a shipped agent's provenance JSON), if
        known.
    action_repeat : int or None, optional
        Env steps each decision holds its action (default:
        :func:`~beam_agents.action_repeat.action_repeat_of` of the config's hyperparameters; else the
        model's :data:`~beam_agents.learned.sb3_files.REPEAT_ATTRIBUTE`, which train.py saves in the zip;
        else 1).

    Attributes
    ----------
    action_repeat : int
        Env steps each decision holds its action.
    env_id : str or None
        The env it was made for (set by :func:`load_sb3_policy`).

    Raises
    ------
    ValueError
        ``action_repeat`` is not an integer >= 1, or the config's ``env_wrapper`` cannot be replayed.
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
            self.action_repeat = check_action_repeat(action_repeat)
        elif config and isinstance(config.get("hyperparams"), dict):
            self.action_repeat = action_repeat_of(config["hyperparams"])
        else:
            self.action_repeat = check_action_repeat(getattr(model, REPEAT_ATTRIBUTE, 1))
        self.env_id: str | None = None  # the env it was made for (set by load_sb3_policy)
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


def _resolve_path(path: Path) -> Path:
    if path.is_dir():
        model = RunDirectory(path).final_model()
        if model is not None:
            return model
        zips = sorted(path.glob("*.zip"))  # an rl_baselines3_zoo run: <EnvName>.zip, best_model.zip
        if len(zips) == 1:
            return zips[0]
        raise ModelFileError(
            f"{path}: a directory without a model; expected best_model.zip or model.zip "
            f"(a run directory written by train.py)"
        )
    return path


def load_model(
    path: str | Path,
    algo: str | None = None,
    device: str = "cpu",
    *,
    trust_pickle: bool = False,
    observation_space: Any = None,
    action_space: Any = None,
    sha256: str | None = None,
    overrides: dict[str, Any] | None = None,
    env: Any = None,
    env_label: str | None = None,
) -> Any:
    """The SB3 model in a zip, loaded without unpickling anything (see :mod:`beam_agents.files.safe_loading`).

    Parameters
    ----------
    path : str or Path
        The zip.
    algo : str or None, optional
        ``"ppo"`` or ``"sac"`` (default: detected from the zip).
    device : str, optional
        The torch device, passed to ``Algorithm.load``.
    trust_pickle : bool, optional
        Let SB3 unpickle the zip's entries (only for files you trust).
    observation_space, action_space : gymnasium.spaces.Space, optional
        The env's spaces; the model's must match them.
    sha256 : str or None, optional
        The file's expected sha256.
    overrides : dict or None, optional
        Objects for some of the zip's entries (SB3's ``custom_objects``).
    env : optional
        Passed to ``Algorithm.load`` (to continue training).
    env_label : str or None, optional
        The env, for messages.

    Returns
    -------
    PPO or SAC
        The model.

    Raises
    ------
    ModelFileError
        Missing, damaged, not an SB3 model, of another sha256.
    UnsafeFileError
        It needs a pickle.
    SpaceMismatchError
        Its spaces are not the env's.
    ValueError
        An unknown ``algo``.
    """
    path = Path(path)
    model_file = read_model_file(path, sha256=sha256)
    algo = algo or detect_algo(path, model_file.data)
    known = algorithms()
    if algo not in known:
        raise ValueError(f"unknown algorithm {algo!r}; known: {sorted(known)}")
    algorithm = known[algo]
    if trust_pickle:
        objects = dict(overrides or {})
    else:
        from beam_agents.learned.sb3_gated import GatedMlpPolicy, GatedSACPolicy  # this project's own

        own = {"PPO": (GatedMlpPolicy,), "SAC": (GatedSACPolicy,)}.get(algorithm.__name__, ())
        objects = safe_custom_objects(
            model_file, algorithm, observation_space, action_space, overrides, env_label, own_policies=own
        )
    try:
        model = algorithm.load(model_file.stream(), env=env, device=device, custom_objects=objects)
    except ModelFileError:
        raise
    except Exception as exc:
        raise ModelFileError(
            f"{path}: could not load it as a {algo.upper()} model ({type(exc).__name__}: {exc}); expected a "
            f"Stable-Baselines3 {algo.upper()} model zip written by model.save"
        ) from exc
    for what, space in (("observation space", observation_space), ("action space", action_space)):
        saved = getattr(model, what.replace(" ", "_"))
        if space is not None and not spaces_match(saved, space):  # a trusted pickle's spaces too
            raise SpaceMismatchError(
                f"{path}: the model's {what} is {describe_space(saved)}, but {env_label or 'the env'}'s is "
                f"{describe_space(space)}: the model was made for another env"
            )
    return model


def _env_spaces(env: Any, env_id: str | None, env_kwargs: dict[str, Any]) -> tuple[Any, Any]:
    """(observation space, action space) of ``env``, or of ``gym.make(env_id, **env_kwargs)``."""
    if env is not None:
        return env.observation_space, env.action_space
    if env_id is None:
        return None, None
    import gymnasium as gym

    try:
        probe = gym.make(env_id, **env_kwargs)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"cannot make {env_id} with the agent's env settings {env_kwargs!r}: {exc}") from exc
    try:
        return probe.observation_space, probe.action_space
    finally:
        probe.close()


def _provenance_beside(model_path: Path) -> dict[str, Any] | None:
    """The provenance JSON of a shipped agent beside a zip (``{stem}.json`` with ``env_id``), if any."""
    meta = model_path.with_suffix(".json")
    if not meta.is_file():
        return None
    try:
        data = json.loads(meta.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ModelFileError(
            f"{meta}: corrupt provenance file ({exc}) beside the model {model_path.name}"
        ) from exc
    if isinstance(data, dict) and "env_id" in data and "sha256" in data:
        return data
    return None


def _check_env(model_path: Path, made_for: str | None, env_id: str | None, source: str) -> None:
    if made_for is not None and env_id is not None and made_for != env_id:
        raise WrongEnvError(
            f"{model_path}: made for {made_for} ({source}), not for {env_id}: its observations mean "
            f"other things there; evaluate it with --env {made_for}"
        )


def load_sb3_policy(
    name_or_path: str | Path,
    env_id: str | None = None,
    *,
    device: str = "cpu",
    name: str | None = None,
    action_repeat: int | None = None,
    trust_pickle: bool = False,
    env: Any = None,
) -> SB3Policy:
    """A shipped agent (``"ppo"``, ``"sac"``: needs ``env_id``), a run directory or a model zip, as a policy.

    The model's spaces are checked against ``env``'s (default: ``gym.make(env_id, **the agent's
    env_kwargs)``), and the env it was made for against ``env_id``. Nothing is unpickled unless
    ``trust_pickle=True``.

    Parameters
    ----------
    name_or_path : str or Path A shipped name (:data:`~beam_agents.learned.catalogue.SHIPPED`), a run
    directory written by train.py or a model zip. env_id : str or None, optional The env it will act
    in (needed for a shipped name). device : str, optional The torch device. name : str or None,
    optional The name it is reported under (default: the shipped name, or the run or zip's).
    action_repeat : int or None, optional Overrides the steps each decision holds (default: from the
    run's config or the shipped agent's provenance JSON, or an rl_zoo3 run's
    ``<EnvName>/config.yml``; give it for a model zip trained through ActionRepeat whose config is
    not beside it). trust_pickle : bool, optional Let the zip's entries and a ``.pkl`` of statistics
    be unpickled (only for files you trust). env : gymnasium.Env, optional The env whose spaces the
    model's are checked against.

    Returns
    -------
    SB3Policy
        The policy.

    Raises
    ------
    ModelFileError
        The model or its statistics are missing, corrupt or of the wrong kind (the message names
        the path and what was expected).
    UnsafeFileError
        Loading would need a pickle.
    SpaceMismatchError, WrongEnvError
        A model for another env.
    ValueError
        An unknown shipped name, or a shipped name without an env id.
    """
    if action_repeat is not None:
        check_action_repeat(action_repeat)  # a bad argument is the caller's error, not the file's
    key = str(name_or_path)
    if key in SHIPPED:
        if env_id is None:
            raise ValueError(f"the shipped agent {key!r} needs an env id (one per environment)")
        model_path, stats_path = shipped_files(key, env_id)
        if not model_path.is_file():
            why = NOT_SHIPPED.get((key, env_id))
            raise ModelFileError(
                f"{model_path}: no shipped {key} agent for {env_id} "
                + (f"({why}); " if why else "(expected this file); ")
                + f"train one with `python train.py --algo {SHIPPED[key]['algo']} --env {env_id}`"
            )
        config = shipped_config(model_path)
        _check_env(model_path, config.get("env_id"), env_id, "its provenance JSON")
        kwargs = dict(config["hyperparams"].get("env_kwargs") or {})
        obs_space, act_space = _env_spaces(env, env_id, kwargs)
        model = load_model(
            model_path,
            SHIPPED[key]["algo"],
            device,
            observation_space=obs_space,
            action_space=act_space,
            sha256=config.get("sha256"),
            env_label=env_id,
        )
        stats = None
        if SHIPPED[key]["normalize"]:
            expected = config.get("vecnormalize_sha256")
            if (
                expected is not None
                and stats_path.is_file()
                and sha256_of(stats_path.read_bytes()) != expected
            ):
                raise ModelFileError(
                    f"{stats_path}: sha256 differs from the {expected} its provenance JSON records: the "
                    f"file was changed or damaged since it was shipped (restore it, e.g. with git checkout)"
                )
            stats = load_vecnormalize(stats_path, observation_space=obs_space)
        return _policy(model, stats, name or key, model_path, config, action_repeat, env_id)

    path = Path(name_or_path)
    if not path.exists():
        raise ModelFileError(
            f"{path}: no such file or directory; expected a shipped agent name {sorted(SHIPPED)}, a run "
            f"directory written by train.py or a Stable-Baselines3 model zip"
        )
    model_path = _resolve_path(path)
    config = run_config(model_path)
    provenance = None if config else _provenance_beside(model_path)
    zoo = None
    if config is None and provenance is None:
        zoo = zoo_hyperparams(model_path)
    data = zip_data(model_path)
    made_for, source = None, ""
    if config and config.get("env_id"):
        made_for, source = config["env_id"], f"the run's {model_path.parent.name}/config.yml"
    elif provenance:
        made_for, source = provenance["env_id"], f"its provenance JSON {model_path.with_suffix('.json').name}"
    elif isinstance(data.get(ENV_ATTRIBUTE), str):
        made_for, source = data[ENV_ATTRIBUTE], f"the zip's {ENV_ATTRIBUTE}"
    _check_env(model_path, made_for, env_id, source)
    meta = config or provenance or ({"source": "rl_zoo3", "hyperparams": zoo} if zoo is not None else None)
    kwargs = dict(((meta or {}).get("hyperparams") or {}).get("env_kwargs") or {})
    obs_space, act_space = _env_spaces(env, env_id, kwargs)
    algo = (config or provenance or {}).get("algo")
    model = load_model(
        model_path,
        algo,
        device,
        trust_pickle=trust_pickle,
        observation_space=obs_space,
        action_space=act_space,
        sha256=provenance.get("sha256") if provenance else None,
        env_label=env_id,
    )
    stats = None
    for candidate in stats_candidates(model_path, env_id or made_for):
        if candidate.is_file():
            stats = load_vecnormalize(candidate, trust_pickle=trust_pickle, observation_space=obs_space)
            break
    normalized = ((meta or {}).get("hyperparams") or {}).get("normalize")
    if stats is None and normalized:
        expected = stats_candidates(model_path)[0]
        raise ModelFileError(
            f"{expected}: missing; the run in {model_path.parent} was trained with VecNormalize and its "
            f"statistics are expected there"
        )
    label = name or (f"{config['algo']}:{model_path.parent.name}" if config else model_path.stem)
    return _policy(model, stats, label, model_path, meta, action_repeat, made_for or env_id)


def _policy(
    model: Any,
    stats: Any,
    name: str,
    path: Path,
    config: dict[str, Any] | None,
    repeat: int | None,
    env_id: str | None = None,
) -> SB3Policy:
    try:
        policy = SB3Policy(model, stats, name=name, path=path, config=config, action_repeat=repeat)
    except ValueError as exc:  # a config whose env_wrapper cannot be replayed
        raise ModelFileError(f"{path}: {exc}") from exc
    policy.env_id = env_id
    return policy


def path_loader(path: str | Path, env_id: str | None = None, **kwargs: Any) -> SB3Policy | None:
    """For :func:`beam_agents.registry.register_path_loader`: an SB3Policy for a model zip or a run directory.

    Parameters
    ----------
    path : str or Path
        A model zip or a run directory (train.py's, or rl_baselines3_zoo's).
    env_id : str or None, optional
        The env it will act in.
    **kwargs
        Passed to :func:`load_sb3_policy` (``trust_pickle``, ``env``).

    Returns
    -------
    SB3Policy or None
        The policy; None for any other path.
    """
    p = Path(path)
    if (p.is_dir() and any(p.glob("*.zip"))) or p.suffix == ".zip":
        return load_sb3_policy(p, env_id, **kwargs)
    return None
