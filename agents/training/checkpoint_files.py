"""The files of a checkpoint, written atomically and in formats whose loading runs no code.

The model is SB3's zip (``model.save``), the VecNormalize statistics JSON
(:func:`beam_agents.files.vecnormalize.save_vecnormalize_json`, not ``VecNormalize.save``'s pickle) and SAC's
replay buffer an npz of its arrays (not SB3's pickle).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from beam_agents.files.atomic import atomic_write
from beam_agents.files.safe_loading import ModelFileError
from beam_agents.files.vecnormalize import save_vecnormalize_json

__all__ = ["load_replay_buffer", "save_model", "save_replay_buffer", "save_vecnormalize"]

_BUFFER_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


def save_model(model: Any, path: Path) -> None:
    """``model.save`` to ``path``, atomically."""
    atomic_write(path, lambda handle: model.save(handle))


def save_vecnormalize(vecnormalize: Any, path: Path) -> None:
    """The VecNormalize statistics and settings as JSON, atomically."""
    atomic_write(path, lambda handle: save_vecnormalize_json(vecnormalize, handle))


def save_replay_buffer(model: Any, path: Path) -> None:
    """The replay buffer's arrays and position as npz, atomically."""
    buffer = model.replay_buffer
    arrays = {k: getattr(buffer, k) for k in _BUFFER_ARRAYS if getattr(buffer, k, None) is not None}
    arrays.update(pos=np.array(buffer.pos), full=np.array(buffer.full))
    atomic_write(path, lambda handle: np.savez(handle, **arrays))


def load_replay_buffer(model: Any, path: Path) -> None:
    """Fill the model's (freshly allocated) replay buffer from :func:`save_replay_buffer`'s npz.

    Raises
    ------
    ModelFileError
        The file is missing, damaged, of other shapes or without a valid position (the message
        names it).
    """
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
