"""Loading model files without running code from them.

A Stable-Baselines3 zip keeps its non-JSON attributes (policy class, spaces, schedules, buffers) as
cloudpickle payloads (``{":serialized:": base64}`` entries of its ``data`` JSON), and
``VecNormalize.save`` is a plain pickle: loading either runs whatever code the file carries. This
module loads both safely, as torch's ``weights_only`` does:

* :func:`read_model_file` reads a zip once (the bytes later handed to SB3 are the ones checked),
  tells a damaged file (truncated, failing its CRC checks) from a file that is not an SB3 model, and
  optionally checks its sha256;
* :func:`safe_custom_objects` gives, for every pickled entry of ``data``, the object to use instead
  (SB3's ``custom_objects``): the spaces of the env (or rebuilt from the entry's readable text),
  the policy class among the algorithm's own and this project's (:mod:`agents.sb3_gated`),
  schedules rebuilt from their text, None for the training-only buffers. An entry it cannot
  replace is refused (:class:`UnsafeFileError`), naming the opt-in ``trust_pickle=True``
  (``--trust-pickle``) for files the user trusts;
* VecNormalize statistics are written and read as JSON (:func:`save_vecnormalize_json`,
  :func:`load_vecnormalize_json`); a ``.pkl`` is read only with ``trust_pickle=True``.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import re
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "STATS_FORMAT",
    "TRUST_HINT",
    "ModelFile",
    "ModelFileError",
    "SpaceMismatchError",
    "UnsafeFileError",
    "convert_vecnormalize",
    "load_vecnormalize_json",
    "load_vecnormalize_pickle",
    "read_model_file",
    "safe_custom_objects",
    "save_vecnormalize_json",
    "sha256_of",
    "space_from_entry",
    "spaces_match",
    "vecnormalize_to_dict",
]

STATS_FORMAT = "beam_env.vecnormalize"
"""The ``format`` field of the JSON VecNormalize statistics."""

TRUST_HINT = (
    "unpickling runs any code the file carries; if you trust this file, pass trust_pickle=True "
    "(evaluate.py --trust-pickle)"
)


class ModelFileError(ValueError):
    """A model or statistics file that is missing, corrupt or of the wrong kind."""


class UnsafeFileError(ModelFileError):
    """A file that could only be loaded by running code from it (a pickle), refused without opt-in."""


class SpaceMismatchError(ModelFileError):
    """A model whose observation or action space is not the env's (a model made for another env)."""


def sha256_of(raw: bytes) -> str:
    return hashlib.sha256(raw).hexdigest()


# ---------------------------------------------------------------------- model zips
@dataclass(frozen=True)
class ModelFile:
    """A Stable-Baselines3 model zip read once: its bytes, entry names and ``data`` JSON.

    Attributes
    ----------
    path : Path
        The zip.
    raw : bytes
        Its bytes (the ones checked).
    names : tuple of str
        Its entry names.
    data : dict
        Its ``data`` JSON.
    """

    path: Path
    raw: bytes
    names: tuple[str, ...]
    data: dict[str, Any]

    def stream(self) -> io.BytesIO:
        """The bytes that were checked, for ``Algorithm.load``."""
        return io.BytesIO(self.raw)

    @property
    def pickled(self) -> list[str]:
        """The keys of ``data`` that SB3 would unpickle."""
        return [k for k, v in self.data.items() if isinstance(v, dict) and ":serialized:" in v]


def _damaged(path: Path, why: str) -> ModelFileError:
    return ModelFileError(
        f"{path}: damaged model file ({why}); expected a Stable-Baselines3 model zip written by "
        f"model.save (train.py writes them atomically): copy it again or retrain"
    )


def read_model_file(path: str | Path, sha256: str | None = None) -> ModelFile:
    """Read and check an SB3 model zip (ModelFileError naming the path and what is wrong).

    Parameters
    ----------
    path : str or Path
        The zip.
    sha256 : str or None, optional
        If given, the file's expected sha256 (hex); another is an error.

    Returns
    -------
    ModelFile
        The zip's bytes, entry names and ``data`` JSON.

    Raises
    ------
    ModelFileError
        Missing; damaged (truncated, a failed CRC check, unreadable ``data``); not an SB3 model; or
        another sha256 than expected.
    """
    path = Path(path)
    if not path.is_file():
        raise ModelFileError(
            f"{path}: no such model file; expected a Stable-Baselines3 model zip "
            f"(model.zip / best_model.zip written by train.py, or a shipped agent)"
        )
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ModelFileError(f"{path}: cannot read it ({exc})") from exc
    if sha256 is not None and sha256_of(raw) != sha256:
        raise ModelFileError(
            f"{path}: sha256 {sha256_of(raw)} differs from the {sha256} its provenance JSON records: the "
            f"file was changed or damaged since it was shipped (restore it, e.g. with git checkout)"
        )
    if not raw.startswith(b"PK\x03\x04"):
        if len(raw) == 0:
            raise _damaged(path, "the file is empty")
        raise ModelFileError(
            f"{path}: not a Stable-Baselines3 model (not a zip file); expected a Stable-Baselines3 "
            f"model zip written by model.save"
        )
    try:
        with zipfile.ZipFile(io.BytesIO(raw)) as archive:
            names = tuple(archive.namelist())
            comment = archive.comment
            # a zip ends with its end-of-central-directory record (22 bytes + comment); a truncated
            # SB3 zip can still open, on the end record of one of its nested torch archives
            end = raw[len(raw) - 22 - len(comment) :]
            if (
                not end.startswith(b"PK\x05\x06")
                or "data" not in names
                and any(n.startswith("archive/") or "/.data/" in n for n in names)
            ):
                raise _damaged(path, "truncated: it does not end with the zip's end record")
            bad = archive.testzip()
            if bad is not None:
                raise _damaged(path, f"the entry {bad!r} fails its CRC check")
            if "data" not in names or "policy.pth" not in names:
                raise ModelFileError(
                    f"{path}: a zip file but not a Stable-Baselines3 model "
                    f"(expected the entries 'data' and 'policy.pth', found {sorted(names)[:6]})"
                )
            data = json.loads(archive.read("data").decode("utf-8"))
    except ModelFileError:
        raise
    except (zipfile.BadZipFile, zipfile.LargeZipFile, OSError, EOFError, UnicodeDecodeError) as exc:
        raise _damaged(path, f"{type(exc).__name__}: {exc}") from exc
    except json.JSONDecodeError as exc:
        raise _damaged(path, f"its 'data' entry is not JSON: {exc}") from exc
    if not isinstance(data, dict):
        raise _damaged(path, "its 'data' entry is not a JSON object")
    return ModelFile(path, raw, names, data)


# ---------------------------------------------------------------------- replacing pickled entries
_BOX_TYPE = "<class 'gymnasium.spaces.box.Box'>"
_DISCRETE_TYPE = "<class 'gymnasium.spaces.discrete.Discrete'>"


def _array_text(text: Any, shape: tuple[int, ...]) -> np.ndarray:
    """``'[-1.e+04  0.e+00]'`` (numpy's str of an array) as a float64 array of ``shape``."""
    if not isinstance(text, str):
        raise ValueError(f"expected the text of an array, got {text!r}")
    body = text.replace("[", " ").replace("]", " ").replace("\n", " ").split()
    values = np.array([float(v) for v in body], dtype=np.float64)
    return values.reshape(shape)


def space_from_entry(entry: dict[str, Any]) -> Any:
    """A Box or Discrete rebuilt from the readable text SB3 stores beside a pickled space.

    Parameters
    ----------
    entry : dict
        The space's entry of a model's ``data`` JSON.

    Returns
    -------
    gymnasium.spaces.Box or gymnasium.spaces.Discrete
        The space.

    Raises
    ------
    ValueError
        Another kind of space, or text that cannot be read.
    """
    from gymnasium import spaces

    kind = entry.get(":type:")
    if kind == _BOX_TYPE:
        shape = tuple(int(v) for v in entry["_shape"])
        dtype = np.dtype(entry["dtype"])
        low = _array_text(entry["low"], shape).astype(dtype)
        high = _array_text(entry["high"], shape).astype(dtype)
        return spaces.Box(low, high, shape=shape, dtype=dtype)
    if kind == _DISCRETE_TYPE:
        return spaces.Discrete(int(entry["n"]), start=int(entry.get("start", 0)))
    raise ValueError(f"a space of type {kind}: only Box and Discrete can be read without unpickling")


def describe_space(space: Any) -> str:
    from gymnasium import spaces

    if isinstance(space, spaces.Box):
        lo, hi = np.unique(space.low), np.unique(space.high)
        bounds = f"{lo[0]:g}, {hi[0]:g}" if lo.size == 1 and hi.size == 1 else "low/high per entry"
        return f"Box({bounds}, shape={space.shape}, {space.dtype})"
    return repr(space)


def spaces_match(saved: Any, space: Any) -> bool:
    """Whether a space rebuilt from a model's data is the env's (type, shape, dtype and bounds)."""
    from gymnasium import spaces

    if type(saved) is not type(space):
        return False
    if isinstance(space, spaces.Box):
        return (
            saved.shape == space.shape
            and saved.dtype == space.dtype
            and np.allclose(saved.low, space.low, rtol=1e-6, atol=0.0)
            and np.allclose(saved.high, space.high, rtol=1e-6, atol=0.0)
        )
    return saved == space


_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?inf|nan"


def _schedule_from_text(text: str) -> Any:
    """A schedule of SB3 rebuilt from its repr.

    ``ConstantSchedule(val=0.2)``, ``LinearSchedule(start=.., end=.., end_fraction=..)`` or
    ``FloatSchedule(<one of those>)``.

    Raises
    ------
    ValueError
        For anything else.
    """
    from stable_baselines3.common.utils import ConstantSchedule, FloatSchedule, LinearSchedule

    text = text.strip()
    m = re.fullmatch(r"FloatSchedule\((.*)\)", text)
    if m:
        return FloatSchedule(_schedule_from_text(m.group(1)))
    m = re.fullmatch(rf"ConstantSchedule\(val=({_NUMBER})\)", text)
    if m:
        return ConstantSchedule(float(m.group(1)))
    m = re.fullmatch(rf"LinearSchedule\(start=({_NUMBER}), end=({_NUMBER}), end_fraction=({_NUMBER})\)", text)
    if m:
        return LinearSchedule(*(float(g) for g in m.groups()))
    raise ValueError(f"not a schedule SB3 defines: {text!r}")


def _schedule_from_entry(entry: dict[str, Any]) -> Any:
    from stable_baselines3.common.utils import FloatSchedule, LinearSchedule

    kind = entry.get(":type:", "")
    if kind.endswith("utils.FloatSchedule'>") and isinstance(entry.get("value_schedule"), str):
        return FloatSchedule(_schedule_from_text(entry["value_schedule"]))
    if kind.endswith("utils.LinearSchedule'>"):
        return LinearSchedule(float(entry["start"]), float(entry["end"]), float(entry["end_fraction"]))
    if kind.endswith("utils.ConstantSchedule'>"):
        return _schedule_from_text(f"ConstantSchedule(val={float(entry['val'])})")
    raise ValueError(f"a {kind} (a function or a custom class)")


def _own_policy_classes(algorithm: type) -> list[type]:
    """This project's SB3 policy classes for ``algorithm`` (:mod:`agents.sb3_gated`)."""
    from .sb3_gated import GatedMlpPolicy, GatedSACPolicy

    return {"PPO": [GatedMlpPolicy], "SAC": [GatedSACPolicy]}.get(algorithm.__name__, [])


def _policy_class(algorithm: type, entry: dict[str, Any]) -> type:
    """The algorithm's own policy class the entry describes (by its module and __init__'s name), or
    one of this project's (:func:`_own_policy_classes`): code that is installed, not carried by the file."""
    init = entry.get("__init__")
    for cls in [*dict.fromkeys(algorithm.policy_aliases.values()), *_own_policy_classes(algorithm)]:
        if entry.get("__module__") == cls.__module__ and isinstance(init, str):
            if init.startswith(f"<function {cls.__name__}.__init__ "):
                return cls
    raise ValueError(
        f"a policy class that is not one of {algorithm.__name__}'s own "
        f"({', '.join(sorted(algorithm.policy_aliases))}) nor this project's "
        f"({', '.join(c.__name__ for c in _own_policy_classes(algorithm)) or 'none'}); "
        f"module {entry.get('__module__')!r}"
    )


# entries that only training uses: SB3 rebuilds them (None) when the model is set up or trained
_TRAINING_ONLY = (
    "_last_obs",
    "_last_original_obs",
    "_last_episode_starts",
    "ep_info_buffer",
    "ep_success_buffer",
    "rollout_buffer_class",
    "replay_buffer_class",
    "action_noise",
)
_SCHEDULES = ("lr_schedule", "learning_rate", "clip_range", "clip_range_vf")


def safe_custom_objects(
    model: ModelFile,
    algorithm: type,
    observation_space: Any = None,
    action_space: Any = None,
    overrides: dict[str, Any] | None = None,
    env_label: str | None = None,
) -> dict[str, Any]:
    """``custom_objects`` for ``algorithm.load`` that leave SB3 nothing to unpickle.

    Parameters
    ----------
    model : ModelFile
        The zip, read by :func:`read_model_file`.
    algorithm : type
        PPO or SAC (its policy classes and this project's for it are the only ones accepted).
    observation_space, action_space : gymnasium.spaces.Space or None, optional
        The env's; the saved ones must match them (:class:`SpaceMismatchError` otherwise). None:
        rebuilt from the saved text.
    overrides : dict or None, optional
        Objects to use for some entries (e.g. train.py's schedules when it resumes).
    env_label : str or None, optional
        The env, for messages.

    Returns
    -------
    dict
        The object to use for every pickled entry of the model's ``data``, by key.

    Raises
    ------
    UnsafeFileError
        An entry that cannot be rebuilt without unpickling it.
    SpaceMismatchError
        The model's spaces are not the env's.
    """
    from stable_baselines3.common.type_aliases import TrainFreq, TrainFrequencyUnit

    overrides = dict(overrides or {})
    objects: dict[str, Any] = {}
    refused: list[str] = []
    given = {"observation_space": observation_space, "action_space": action_space}
    for key in model.pickled:
        entry = model.data[key]
        if key in overrides:
            objects[key] = overrides[key]
        elif key in given:
            try:
                saved = space_from_entry(entry)
            except (KeyError, TypeError, ValueError) as exc:
                refused.append(f"{key} ({exc})")
                continue
            space = given[key]
            if space is not None and not spaces_match(saved, space):
                what = key.replace("_", " ")
                raise SpaceMismatchError(
                    f"{model.path}: the model's {what} is {describe_space(saved)}, but "
                    f"{env_label or 'the env'}'s is {describe_space(space)}: the model was made for "
                    f"another env"
                )
            objects[key] = saved if space is None else space
        elif key == "policy_class":
            try:
                objects[key] = _policy_class(algorithm, entry)
            except ValueError as exc:
                refused.append(f"{key} ({exc})")
        elif key in _SCHEDULES:
            try:
                objects[key] = _schedule_from_entry(entry)
            except (KeyError, TypeError, ValueError) as exc:
                refused.append(f"{key} ({exc})")
        elif key in _TRAINING_ONLY:
            objects[key] = None
        elif key == "train_freq":  # a namedtuple keeps no readable text; prediction does not use it
            objects[key] = TrainFreq(1, TrainFrequencyUnit.STEP)
        else:
            refused.append(key)
    if refused:
        raise UnsafeFileError(
            f"{model.path}: refused: loading it would unpickle {', '.join(refused)} from its 'data' "
            f"entry; {TRUST_HINT}"
        )
    missing = set(model.pickled) - set(objects)
    assert not missing, missing  # every pickled entry is replaced: SB3 unpickles nothing
    return objects


# ---------------------------------------------------------------------- VecNormalize statistics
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
            f"{TRUST_HINT}, or convert it once: python -m agents.safe_files {path} (train.py writes JSON)"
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
    text = json.dumps(vecnormalize_to_dict(stats), indent=1) + "\n"
    tmp = out.with_name(f".{out.name}.tmp")
    try:
        tmp.write_text(text)
        tmp.replace(out)
    finally:
        tmp.unlink(missing_ok=True)
    return out


def main(argv: list[str] | None = None) -> int:
    """``python -m agents.safe_files FILE.pkl ...``: convert trusted VecNormalize pickles to JSON."""
    import argparse

    parser = argparse.ArgumentParser(
        prog="python -m agents.safe_files",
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
