"""VecNormalize statistics as JSON: written and read without pickles (a ``.pkl`` only when trusted).

:func:`save_vecnormalize_json` and :func:`load_vecnormalize_json` are what train.py and the shipped
agents use (``*_vecnormalize.json``); :func:`load_vecnormalize_pickle` reads SB3's own pickle with
``trust_pickle=True`` only, and ``python -m beam_agents.files.vecnormalize FILE.pkl`` converts a trusted
one to JSON once (:func:`convert_vecnormalize`).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from beam_agents.files.atomic import atomic_text
from beam_agents.files.safe_loading import TRUST_HINT, ModelFileError, UnsafeFileError

__all__ = [
    "STATS_FORMAT",
    "convert_vecnormalize",
    "load_vecnormalize_json",
    "load_vecnormalize_pickle",
    "save_vecnormalize_json",
    "vecnormalize_to_dict",
]

STATS_FORMAT = "beam_env.vecnormalize"
"""The ``format`` field of the JSON VecNormalize statistics."""


def vecnormalize_to_dict(vecnormalize: Any) -> dict[str, Any]:
    """The statistics and settings of a VecNormalize as plain JSON values (floats exact).

    Raises
    ------
    ValueError
        Statistics of dict observations (not supported).
    """

    def rms(r: Any) -> dict[str, Any]:
        return {
            "mean": np.asarray(r.mean, dtype=np.float64).tolist(),
            "var": np.asarray(r.var, dtype=np.float64).tolist(),
            "count": float(r.count),
            "shape": list(np.shape(r.mean)),
        }

    if getattr(vecnormalize, "norm_obs_keys", None):
        raise ValueError("VecNormalize statistics of dict observations are not supported")
    obs_rms = vecnormalize.__dict__.get("obs_rms")
    if obs_rms is None:  # norm_obs=False keeps none: unit statistics of the right shape (never applied)
        from stable_baselines3.common.running_mean_std import RunningMeanStd

        obs_rms = RunningMeanStd(shape=vecnormalize.observation_space.shape)
    return {
        "format": STATS_FORMAT,
        "version": 1,
        "norm_obs": bool(vecnormalize.norm_obs),
        "norm_reward": bool(vecnormalize.norm_reward),
        "clip_obs": float(vecnormalize.clip_obs),
        "clip_reward": float(vecnormalize.clip_reward),
        "gamma": float(vecnormalize.gamma),
        "epsilon": float(vecnormalize.epsilon),
        "obs_rms": rms(obs_rms),
        "ret_rms": rms(vecnormalize.ret_rms),
    }


def save_vecnormalize_json(vecnormalize: Any, handle: Any) -> None:
    """Write :func:`vecnormalize_to_dict` as JSON to a binary handle."""
    handle.write((json.dumps(vecnormalize_to_dict(vecnormalize), indent=1) + "\n").encode("utf-8"))


def _stats_error(path: Path, why: str) -> ModelFileError:
    return ModelFileError(
        f"{path}: damaged or foreign statistics file ({why}); expected the VecNormalize statistics "
        f"JSON that train.py writes ({STATS_FORMAT!r})"
    )


def _read_stats(path: Path) -> dict[str, Any]:
    if not path.is_file():
        raise ModelFileError(f"{path}: no such file; expected VecNormalize statistics (JSON, train.py)")
    try:
        d = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise _stats_error(path, f"{type(exc).__name__}: {exc}") from exc
    if not isinstance(d, dict) or d.get("format") != STATS_FORMAT or d.get("version") != 1:
        raise _stats_error(path, "no 'format' field of version 1")
    try:
        for key in ("norm_obs", "norm_reward"):
            if not isinstance(d[key], bool):
                raise ValueError(f"{key} must be true or false")
        for key in ("clip_obs", "clip_reward", "gamma", "epsilon"):
            d[key] = float(d[key])
            if not math.isfinite(d[key]) or d[key] < 0:
                raise ValueError(f"{key} must be a finite number >= 0")
        for key in ("obs_rms", "ret_rms"):
            r = d[key]
            shape = tuple(int(v) for v in r["shape"])
            r["mean"] = np.asarray(r["mean"], dtype=np.float64).reshape(shape)
            r["var"] = np.asarray(r["var"], dtype=np.float64).reshape(shape)
            r["count"] = float(r["count"])
            if not (np.isfinite(r["mean"]).all() and np.isfinite(r["var"]).all() and (r["var"] >= 0).all()):
                raise ValueError(f"{key}: mean and var must be finite, var >= 0")
    except (KeyError, TypeError, ValueError) as exc:
        raise _stats_error(path, f"{type(exc).__name__}: {exc}") from exc
    return d


def load_vecnormalize_json(path: str | Path, venv: Any = None, observation_space: Any = None) -> Any:
    """A VecNormalize from the JSON statistics at ``path``.

    Without ``venv``: frozen (``training=False``, rewards not normalized), for ``normalize_obs`` only.
    With ``venv``: wrapping it, with the saved settings, ready to continue training.

    Parameters
    ----------
    path : str or Path
        The JSON statistics (:func:`save_vecnormalize_json`).
    venv : VecEnv, optional
        The env to wrap (to continue training).
    observation_space : gymnasium.spaces.Box, optional
        Without ``venv``: the env's observation space, to check the statistics' shape against.

    Returns
    -------
    VecNormalize
        The statistics.

    Raises
    ------
    ModelFileError
        Missing, damaged or foreign file, or statistics whose shape is not the observations'.
    """
    from gymnasium import spaces
    from stable_baselines3.common.running_mean_std import RunningMeanStd
    from stable_baselines3.common.vec_env import VecNormalize

    path = Path(path)
    d = _read_stats(path)
    space = venv.observation_space if venv is not None else observation_space
    shape = d["obs_rms"]["mean"].shape
    if space is not None and tuple(space.shape) != shape:
        raise ModelFileError(
            f"{path}: statistics of observations of shape {shape}, but the env's are {tuple(space.shape)}"
        )

    def rms(r: dict[str, Any]) -> Any:
        out = RunningMeanStd(shape=r["mean"].shape)
        out.mean, out.var, out.count = r["mean"], r["var"], r["count"]
        return out

    settings = {k: d[k] for k in ("norm_obs", "norm_reward", "clip_obs", "clip_reward", "gamma", "epsilon")}
    if venv is not None:
        stats = VecNormalize(venv, training=True, **settings)
        stats.obs_rms, stats.ret_rms = rms(d["obs_rms"]), rms(d["ret_rms"])
        return stats
    stats = VecNormalize.__new__(VecNormalize)
    stats.__setstate__(
        {
            **settings,
            "observation_space": space or spaces.Box(-np.inf, np.inf, shape=shape, dtype=np.float32),
            "norm_obs_keys": None,
            "obs_rms": rms(d["obs_rms"]),
            "ret_rms": rms(d["ret_rms"]),
            "training": False,
        }
    )
    stats.norm_reward = False
    stats.class_attributes, stats.returns = {}, np.zeros(0)  # what VecNormalize.__getstate__ drops
    return stats


def load_vecnormalize_pickle(path: str | Path, trust_pickle: bool = False) -> Any:
    """A frozen VecNormalize from a pickle (``VecNormalize.save``), only with ``trust_pickle=True``.

    Parameters
    ----------
    path : str or Path
        The pickle.
    trust_pickle : bool, optional
        Unpickle it (it runs any code the file carries).

    Returns
    -------
    VecNormalize
        The statistics, frozen (``training=False``, rewards not normalized).

    Raises
    ------
    UnsafeFileError
        Without ``trust_pickle`` (nothing is read).
    ModelFileError
        Missing, damaged, or not VecNormalize statistics.
    """
    import pickle

    from stable_baselines3.common.vec_env import VecNormalize

    path = Path(path)
    if not path.is_file():
        raise ModelFileError(f"{path}: no such file; expected VecNormalize statistics")
    if not trust_pickle:
        raise UnsafeFileError(
            f"{path}: refused: VecNormalize statistics in a pickle, which is not read by default; "
            f"{TRUST_HINT}, or convert it once: python -m beam_agents.files.vecnormalize {path} "
            "(train.py writes JSON)"
        )
    try:
        with open(path, "rb") as handle:
            stats = pickle.load(handle)  # noqa: S301 - the user trusts this file (trust_pickle)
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


# ---------------------------------------------------------------------- converting old statistics
def convert_vecnormalize(path: str | Path) -> Path:
    """Write the JSON statistics of a VecNormalize pickle beside it (``x.pkl`` -> ``x.json``).

    This unpickles ``path``: run it only on a file you trust (your own runs of an older train.py,
    rl_zoo3's ``vecnormalize.pkl``).

    Parameters
    ----------
    path : str or Path
        The pickle (``VecNormalize.save``).

    Returns
    -------
    Path
        The JSON's path.

    Raises
    ------
    ModelFileError
        Missing, damaged, or not VecNormalize statistics.
    """
    path = Path(path)
    stats = load_vecnormalize_pickle(path, trust_pickle=True)
    out = path.with_suffix(".json")
    atomic_text(out, json.dumps(vecnormalize_to_dict(stats), indent=1) + "\n")
    return out


def main(argv: list[str] | None = None) -> int:
    """``python -m beam_agents.files.vecnormalize FILE.pkl ...``: convert trusted VecNormalize pickles to
    JSON."""
    import argparse

    parser = argparse.ArgumentParser(
        prog="python -m beam_agents.files.vecnormalize",
        description="Convert VecNormalize statistics pickles (VecNormalize.save, rl_zoo3, an older "
        "train.py) to the JSON the project loads. This unpickles each file: only for files you trust.",
    )
    parser.add_argument("files", nargs="+", type=Path, metavar="FILE.pkl")
    args = parser.parse_args(argv)
    for path in args.files:
        if path.suffix != ".pkl":
            parser.error(f"{path}: expected a .pkl file")
        try:
            print(f"{path} -> {convert_vecnormalize(path)}")
        except ModelFileError as exc:
            print(f"error: {exc}")
            return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
