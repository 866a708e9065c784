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
  the policy class among the algorithm's own and this project's (given by the caller),
  schedules rebuilt from their text, None for the training-only buffers. An entry it cannot
  replace is refused (:class:`UnsafeFileError`), naming the opt-in ``trust_pickle=True``
  (``--trust-pickle``) for files the user trusts;
* VecNormalize statistics are written and read as JSON in :mod:`beam_agents.files.vecnormalize`; a
  ``.pkl`` is read only with ``trust_pickle=True``.
"""

from __future__ import annotations

import hashlib
import io
import json
import re
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from beam_agents._moved import new_name

__all__ = [
    "TRUST_HINT",
    "ModelFile",
    "ModelFileError",
    "SpaceMismatchError",
    "UnsafeFileError",
    "read_model_file",
    "safe_custom_objects",
    "sha256_of",
    "space_from_entry",
    "spaces_match",
]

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


def _policy_class(algorithm: type, entry: dict[str, Any], own: Sequence[type]) -> type:
    """The algorithm's own policy class the entry describes (by its module and __init__'s name), or
    one of this project's (``own``): code that is installed, not carried by the file. A module the
    project has since moved or renamed (:func:`beam_agents._moved.new_name`) names the class at its
    home now."""
    init = entry.get("__init__")
    module = entry.get("__module__")
    module = new_name(module) if isinstance(module, str) else module
    for cls in [*dict.fromkeys(algorithm.policy_aliases.values()), *own]:
        if module == cls.__module__ and isinstance(init, str):
            if init.startswith(f"<function {cls.__name__}.__init__ "):
                return cls
    raise ValueError(
        f"a policy class that is not one of {algorithm.__name__}'s own "
        f"({', '.join(sorted(algorithm.policy_aliases))}) nor this project's "
        f"({', '.join(c.__name__ for c in own) or 'none'}); "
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
    own_policies: Sequence[type] = (),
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
    own_policies : sequence of type, optional
        This project's policy classes for ``algorithm`` that a model may name besides the
        algorithm's own (the SB3 loader of :mod:`beam_agents.learned.sb3_policy` passes the gated ones).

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
                objects[key] = _policy_class(algorithm, entry, own_policies)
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
