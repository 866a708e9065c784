"""What lies in and beside a Stable-Baselines3 model zip: its algorithm, train.py's run config, an
rl_baselines3_zoo run's hyperparameters (read without running YAML tags), and where its VecNormalize
statistics are (:func:`stats_candidates`, :func:`load_vecnormalize`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from beam_agents.files.run_directory import RunDirectory, RunFileError
from beam_agents.files.safe_loading import ModelFileError, read_model_file
from beam_agents.files.vecnormalize import load_vecnormalize_json, load_vecnormalize_pickle

__all__ = [
    "ENV_ATTRIBUTE",
    "REPEAT_ATTRIBUTE",
    "algorithms",
    "detect_algo",
    "load_vecnormalize",
    "run_config",
    "stats_candidates",
    "zip_data",
    "zoo_hyperparams",
]

REPEAT_ATTRIBUTE = "beam_env_action_repeat"
"""The model attribute train.py sets to the run's action repeat (saved in the zip's data, so a zip
copied away from its run still decides at its rate)."""

ENV_ATTRIBUTE = "beam_env_env_id"
"""The model attribute train.py sets to the run's env id (saved in the zip's data, so a zip copied
away from its run still says which env it was made for)."""


def algorithms() -> dict[str, type]:
    from stable_baselines3 import PPO, SAC

    return {"ppo": PPO, "sac": SAC}


def zip_data(path: Path) -> dict[str, Any]:
    """The JSON ``data`` entry of an SB3 model zip.

    Raises
    ------
    ModelFileError
        The file is not one or is damaged.
    """
    return read_model_file(path).data


def detect_algo(path: str | Path, data: dict[str, Any] | None = None) -> str:
    """``"ppo"`` or ``"sac"``: the algorithm that saved the model zip at ``path`` (from its data).

    Parameters
    ----------
    path : str or Path
        The model zip.
    data : dict or None, optional
        Its ``data`` JSON, if read already (default: read from ``path``).

    Raises
    ------
    ModelFileError
        The file is not an SB3 model zip, is damaged, or is neither PPO nor SAC.
    """
    path = Path(path)
    data = zip_data(path) if data is None else data
    if "clip_range" in data or "n_epochs" in data:
        return "ppo"
    if "target_entropy" in data or ("ent_coef" in data and "tau" in data):
        return "sac"
    raise ModelFileError(f"{path}: a Stable-Baselines3 model, but neither PPO nor SAC (expected one of them)")


def run_config(model_path: Path) -> dict[str, Any] | None:
    """train.py's config.yml of the run the model belongs to (its folder or the one above), if any."""
    run = RunDirectory.of_model(model_path)
    if run is None:
        return None
    try:
        data = run.read_config()
    except RunFileError as exc:
        raise ModelFileError(
            f"{exc.path}: damaged run config ({exc.reason}); expected the config.yml train.py writes "
            f"(it says how the agent was trained)"
        ) from exc
    return data if isinstance(data, dict) and "algo" in data else None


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

    Parameters
    ----------
    model_path : Path
        The model zip.

    Returns
    -------
    dict or None
        The hyperparameters; None when the zip is not in a zoo run folder (no sub-folder with both
        ``config.yml`` and ``args.yml``).

    Raises
    ------
    ModelFileError
        The zoo's config.yml is there but is not a readable mapping (guessing would risk an agent
        acting at the wrong rate).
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
    """Where the VecNormalize statistics of a model zip may be, in the order they are looked for.

    For each name the JSON first, then a pickle, which is read only with ``trust_pickle``.

    Parameters
    ----------
    model_path : Path
        The model zip.
    env_id : str or None, optional
        The env id, for an rl_baselines3_zoo run's ``<EnvName>/vecnormalize``.

    Returns
    -------
    list of Path
        The candidate files (which need not exist).
    """
    folder = model_path.parent
    names = RunDirectory.stats_stems(model_path)  # train.py's layout (and the shipped agents')
    if env_id is not None:  # rl_baselines3_zoo: <log>/<EnvName>/vecnormalize.pkl
        names.append(f"{env_id.replace('/', '-')}/vecnormalize")
    names.append("vecnormalize")
    return [folder / f"{name}{suffix}" for name in names for suffix in (".json", ".pkl")]


def load_vecnormalize(path: Path, trust_pickle: bool = False, observation_space: Any = None) -> Any:
    """A frozen VecNormalize (statistics only, no env).

    Parameters
    ----------
    path : Path
        JSON statistics (train.py), or a pickle written by ``VecNormalize.save`` (a ``.pkl``).
    trust_pickle : bool, optional
        Read a pickle (only then).
    observation_space : gymnasium.spaces.Box, optional
        The env's observation space, to check the statistics' shape against.

    Returns
    -------
    VecNormalize
        The frozen statistics.

    Raises
    ------
    UnsafeFileError
        A pickle without ``trust_pickle=True``.
    ModelFileError
        Missing, damaged or foreign statistics, or statistics whose shape is not the observations'.
    """
    path = Path(path)
    if path.suffix == ".pkl":
        stats = load_vecnormalize_pickle(path, trust_pickle=trust_pickle)
        if observation_space is not None and tuple(stats.obs_rms.mean.shape) != tuple(
            observation_space.shape
        ):
            raise ModelFileError(
                f"{path}: statistics of observations of shape {stats.obs_rms.mean.shape}, but the env's "
                f"are {tuple(observation_space.shape)}"
            )
        return stats
    return load_vecnormalize_json(path, observation_space=observation_space)
