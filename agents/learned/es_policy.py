"""A deterministic MLP policy trained by evolution strategies (optionally taught first), as plain JSON.

The policy reads the env's own observation and commands the support or block relative to where it
is: with ``z = clip((obs - mean) / std, -10, 10)``,

    action = clip(obs[2] + relative * tanh(w2 . tanh(W1 [z, g z] + b1) + b2), -1, 1)

where ``g = obs[6]`` is the arm's angular rate theta_dot (scaled; its entry ``gate_index`` of the
observation, 7 with the -v1 instruments' two gauges): the input layer sees the
observation and its products with theta_dot. Why: during the arm's moves the block's strongest
force on the beam is its Coriolis force ``2 m_b theta_dot x0_dot``, so what a move of the block does
to the vibration changes sign with theta_dot; a small tanh network cannot form that product from
the observation alone, and without it no policy tried found the feedback (the record:
``benchmarks/results/tier_agents/README.md``).

``obs[2]`` (entry ``x0_index``, 3 on -v1) is the achieved x0 scaled exactly as the action (on -v1:
the linear encoder's reading, one step old), so ``relative`` bounds the command's
distance from the block's position (in action units; 2 is the whole range). Holding still is an
output of 0, so small, smooth moves are as easy to express as a position. :mod:`beam_agents.training.es`
trains it (from random weights, a saved policy, or a student of ``oracle-lqr`` taught by DAgger in
:mod:`beam_agents.training.imitation`); ``train.py --algo es`` runs that.

The file (:func:`save_es_policy`, :func:`load_es_policy`) is JSON: weights, the observation
statistics, the env id and keywords the policy was trained on, and its provenance. Loading runs no
code and checks every field (:class:`~beam_agents.files.safe_loading.ModelFileError` naming the file and the
field); a shipped file is also checked against the sha256 its provenance file records.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from beam_agents.base import Policy
from beam_agents.files.atomic import atomic_text
from beam_agents.files.safe_loading import ModelFileError
from beam_env.envs.config import OBS_NAMES

__all__ = [
    "ES_FORMAT",
    "ESPolicy",
    "MLPParams",
    "load_es_policy",
    "load_start_policy",
    "config_layout",
    "layout_keywords",
    "mlp_actions",
    "obs_layout",
    "save_es_policy",
    "split_weights",
]

ES_FORMAT = "beam_env-es-mlp-v1"
"""The ``format`` entry of an ES policy file."""

X0 = OBS_NAMES.index("x0")
"""The observation entry of the achieved x0, scaled as the action is (-v0 observations: 2)."""
THETA_DOT = OBS_NAMES.index("theta_dot")
"""The observation entry of theta_dot, scaled (-v0 observations: 6): the MLP's gate, whose products with
the other entries it sees."""
GATE = THETA_DOT  # the name the policy files' keyword (gate_index) and older code use
OBS_CLIP = 10.0


def layout_keywords(x0_index: int, gate_index: int) -> dict[str, int]:
    """``{"x0_index", "gate_index"}`` where they differ from the -v0 observation's (2, 6), else empty:
    what the policy file and the SB3 policies' saved keywords record, so that -v0 ones are as before."""
    if (x0_index, gate_index) == (X0, GATE):
        return {}
    return {"x0_index": int(x0_index), "gate_index": int(gate_index)}


def obs_layout(env_id: str, env_kwargs: dict[str, Any]) -> tuple[int, int]:
    """The entries of the achieved x0 and of theta_dot in the observation of ``env_id`` made with
    ``env_kwargs`` (JSON values as in a config file): ``(2, 6)`` on the state observation, ``(3, 7)``
    with the -v1 instruments and their two gauges.

    Raises
    ------
    ValueError
        The env observes no x0 or theta_dot entry (not a beam_env id).
    """
    from beam_agents.files.env_kwargs import plain_env_kwargs
    from beam_env.envs.config import env_config

    return config_layout(env_config(env_id, **plain_env_kwargs(env_kwargs)))


def config_layout(config: Any) -> tuple[int, int]:
    """:func:`obs_layout` of an env's config (``env.unwrapped.config``)."""
    names = config.observation_names()
    return names.index("x0"), names.index("theta_dot")


@dataclass(frozen=True)
class MLPParams:
    """The weights of a one-hidden-layer tanh MLP and the observation statistics it normalizes with.

    Attributes
    ----------
    w1 : ndarray, shape (2 d, h)
        The input weights of the observation (first d rows) and of its products with theta_dot.
    b1 : ndarray, shape (h,)
    w2 : ndarray, shape (h,)
    b2 : float
    mean, std : ndarray, shape (d,)
        The observation statistics (``std > 0``).
    relative : float
        The largest command offset from the achieved x0, in action units (> 0).
    x0_index, gate_index : int
        The observation's entries of the achieved x0 and of theta_dot (:func:`obs_layout`).
    """

    w1: NDArray[np.float64]
    b1: NDArray[np.float64]
    w2: NDArray[np.float64]
    b2: float
    mean: NDArray[np.float64]
    std: NDArray[np.float64]
    relative: float
    x0_index: int = X0
    gate_index: int = GATE

    @property
    def obs_size(self) -> int:
        return int(self.mean.size)

    @property
    def hidden(self) -> int:
        return int(self.w1.shape[1])

    @staticmethod
    def n_weights(obs_size: int, hidden: int) -> int:
        """The length of the flat weight vector (:meth:`flat`)."""
        return 2 * obs_size * hidden + 2 * hidden + 1

    def flat(self) -> NDArray[np.float64]:
        """The weights as one vector, in the order W1, b1, w2, b2."""
        return np.concatenate([self.w1.ravel(), self.b1, self.w2, [self.b2]])

    @classmethod
    def from_flat(
        cls, theta: NDArray[np.float64], mean: NDArray[np.float64], std: NDArray[np.float64], hidden: int,
        relative: float, x0_index: int = X0, gate_index: int = GATE,
    ) -> MLPParams:  # fmt: skip
        """The parameters from a flat weight vector (:meth:`flat`'s order)."""
        d = int(np.asarray(mean).size)
        theta = np.asarray(theta, dtype=np.float64)
        if theta.shape != (cls.n_weights(d, hidden),):
            raise ValueError(f"theta must have {cls.n_weights(d, hidden)} entries, got shape {theta.shape}")
        w1, b1, w2, b2 = split_weights(theta, d, hidden)
        return cls(
            w1=w1.copy(),
            b1=b1.copy(),
            w2=w2.copy(),
            b2=float(b2),
            mean=np.asarray(mean, dtype=np.float64).copy(),
            std=np.asarray(std, dtype=np.float64).copy(),
            relative=float(relative),
            x0_index=int(x0_index),
            gate_index=int(gate_index),
        )


def split_weights(theta: NDArray, obs_size: int, hidden: int) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """W1, b1, w2, b2 (views) of flat weight vectors in :meth:`MLPParams.flat`'s order.

    Parameters
    ----------
    theta : ndarray, shape (..., n)
        One flat vector per leading index (n = :meth:`MLPParams.n_weights`).
    obs_size, hidden : int

    Returns
    -------
    tuple of ndarray
        Shapes (..., 2 obs_size, hidden), (..., hidden), (..., hidden), (...).
    """
    i = 2 * obs_size * hidden
    lead = theta.shape[:-1]
    return (
        theta[..., :i].reshape(*lead, 2 * obs_size, hidden),
        theta[..., i : i + hidden],
        theta[..., i + hidden : i + 2 * hidden],
        theta[..., -1],
    )


def mlp_actions(
    w1: NDArray,
    b1: NDArray,
    w2: NDArray,
    b2: NDArray,
    obs: NDArray,
    mean: NDArray,
    std: NDArray,
    relative: float,
    x0_index: int = X0,
    gate_index: int = GATE,
) -> NDArray[np.float64]:
    """The actions of a population of MLPs, each on its own observations.

    Parameters
    ----------
    w1, b1, w2, b2 : ndarray
        Shapes (P, 2 d, h), (P, h), (P, h), (P,): P members.
    obs : ndarray, shape (P, E, d)
        E observations for each member.
    mean, std : ndarray, shape (d,)
    relative : float
    x0_index, gate_index : int
        The observation's entries of the achieved x0 and of theta_dot (:func:`obs_layout`).

    Returns
    -------
    ndarray, shape (P, E)
        The actions in [-1, 1].
    """
    z = np.clip((obs - mean) / std, -OBS_CLIP, OBS_CLIP)
    z = np.concatenate([z, obs[..., gate_index : gate_index + 1] * z], axis=-1)
    h = np.tanh(np.einsum("ped,pdh->peh", z, w1) + b1[:, None, :])
    out = np.einsum("peh,ph->pe", h, w2) + b2[:, None]
    return np.clip(obs[..., x0_index] + relative * np.tanh(out), -1.0, 1.0)


class ESPolicy(Policy):
    """An MLP policy trained by evolution strategies (see the module docstring).

    Parameters
    ----------
    params : MLPParams
    env_id : str
        The env it was trained for.
    env_kwargs : dict
        The env keywords it was trained with (the observation options): it is evaluated on that env.
    name : str, optional
    provenance : dict, optional
        How it was made (the command, the seeds, the validation score).
    """

    def __init__(
        self, params: MLPParams, env_id: str, env_kwargs: dict[str, Any], name: str = "es",
        provenance: dict[str, Any] | None = None,
    ) -> None:  # fmt: skip
        self.params = params
        self.env_id = env_id
        self.env_kwargs = dict(env_kwargs)
        self.name = name
        self.provenance = dict(provenance or {})

    def predict(
        self,
        observation: NDArray[np.float32],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        """The command for one observation (shape (d,)) or a batch (shape (n, d)).

        Raises
        ------
        ValueError
            The observation does not have the length the policy was trained on.
        """
        p = self.params
        obs = np.asarray(observation, dtype=np.float64)
        if obs.shape[-1:] != (p.obs_size,) or obs.ndim not in (1, 2):
            raise ValueError(
                f"{self.name}: expected observations of shape ({p.obs_size},) or (n, {p.obs_size}) (the env "
                f"{self.env_id} with {self.env_kwargs}), got {obs.shape}"
            )
        batch = obs.reshape(1, -1, p.obs_size)
        a = mlp_actions(
            p.w1[None], p.b1[None], p.w2[None], np.array([p.b2]), batch, p.mean, p.std, p.relative,
            p.x0_index, p.gate_index,
        )  # fmt: skip
        return a.reshape(obs.shape[:-1] + (1,)).astype(np.float32), state


@dataclass
class _Reader:
    path: Path
    data: dict[str, Any] = field(default_factory=dict)

    def error(self, why: str) -> ModelFileError:
        return ModelFileError(f"{self.path}: not a valid ES policy file ({ES_FORMAT}): {why}")

    def array(self, key: str, shape: tuple[int, ...]) -> NDArray[np.float64]:
        value = self.data.get(key)
        try:
            a = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError):
            raise self.error(f"{key!r} must be an array of numbers") from None
        if a.shape != shape:
            raise self.error(f"{key!r} must have shape {shape}, got {a.shape}")
        if not np.isfinite(a).all():
            raise self.error(f"{key!r} has entries that are not finite")
        return a


def save_es_policy(path: str | Path, policy: ESPolicy) -> Path:
    """Write ``policy`` to ``path`` as JSON (atomically: a crash leaves no half-written file).

    Returns
    -------
    Path
    """
    p = policy.params
    record = {
        "format": ES_FORMAT,
        "env_id": policy.env_id,
        "env_kwargs": policy.env_kwargs,
        "relative": p.relative,
        "obs_mean": p.mean.tolist(),
        "obs_std": p.std.tolist(),
        "w1": p.w1.tolist(),
        "b1": p.b1.tolist(),
        "w2": p.w2.tolist(),
        "b2": p.b2,
        "provenance": policy.provenance,
    }
    record.update(layout_keywords(p.x0_index, p.gate_index))  # only where they differ: -v0 files as before
    text = json.dumps(record, indent=1, allow_nan=False) + "\n"
    path = Path(path)
    atomic_text(path, text)
    return path


def load_es_policy(path: str | Path, name: str = "es", sha256: str | None = None) -> ESPolicy:
    """Read an ES policy file (:func:`save_es_policy`), checking every field.

    Parameters
    ----------
    path
        The JSON file.
    name
        The name the policy reports under.
    sha256
        If given, the file's bytes must have this sha256 (a shipped agent's provenance records it).

    Raises
    ------
    ModelFileError
        The file is missing, not JSON, not an ES policy, damaged, or fails its checksum (naming the
        file and what is wrong).
    """
    import hashlib

    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as e:
        raise ModelFileError(f"{path}: cannot read the ES policy file: {e.strerror or e}") from None
    r = _Reader(path)
    if sha256 is not None and hashlib.sha256(raw).hexdigest() != sha256:
        raise r.error("its sha256 differs from the one its provenance records (damaged or replaced)")
    try:
        data = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise r.error(f"not JSON ({e})") from None
    if not isinstance(data, dict) or data.get("format") != ES_FORMAT:
        got = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise r.error(f"'format' must be {ES_FORMAT!r}, got {got!r}")
    r.data = data
    env_id, env_kwargs = data.get("env_id"), data.get("env_kwargs")
    if not isinstance(env_id, str) or not isinstance(env_kwargs, dict):
        raise r.error("'env_id' must be a string and 'env_kwargs' an object")
    mean = np.asarray(data.get("obs_mean", []), dtype=object)
    d = int(mean.size) if mean.ndim == 1 else -1
    w1 = np.asarray(data.get("w1", []), dtype=object)
    h = int(w1.shape[1]) if w1.ndim == 2 else -1
    if d < 1 or h < 1:
        raise r.error("'obs_mean' must be a vector and 'w1' a matrix (2 x observation size, hidden units)")
    relative = data.get("relative")
    if isinstance(relative, bool) or not isinstance(relative, (int, float)) or not (0 < relative <= 2):
        raise r.error(f"'relative' must be a number in (0, 2], got {relative!r}")
    b2 = data.get("b2")
    if isinstance(b2, bool) or not isinstance(b2, (int, float)) or not math.isfinite(b2):
        raise r.error(f"'b2' must be a finite number, got {b2!r}")
    std = r.array("obs_std", (d,))
    if not (std > 0).all():
        raise r.error("'obs_std' must be > 0")
    index = {}
    for key, default in (("x0_index", X0), ("gate_index", GATE)):
        v = data.get(key, default)
        if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v < d:
            raise r.error(f"{key!r} must be an observation entry, an integer in [0, {d}), got {v!r}")
        index[key] = v
    params = MLPParams(
        w1=r.array("w1", (2 * d, h)), b1=r.array("b1", (h,)), w2=r.array("w2", (h,)), b2=float(b2),
        mean=r.array("obs_mean", (d,)), std=std, relative=float(relative), **index,
    )  # fmt: skip
    provenance = data.get("provenance") if isinstance(data.get("provenance"), dict) else {}
    return ESPolicy(params, env_id, env_kwargs, name=name, provenance=provenance)


def load_start_policy(
    path: str | Path, env_id: str, env_kwargs: dict[str, Any], hidden: int | None = None,
    relative: float | None = None,
) -> ESPolicy:  # fmt: skip
    """The ES policy file a training run starts from (the ``init`` key of ES, PPO and SAC), checked
    against the run.

    Parameters
    ----------
    path
        The file.
    env_id, env_kwargs
        The run's env and env keywords: the file's must be the same.
    hidden, relative
        The run's MLP size and command range, when it sets them: the file's must be the same.

    Raises
    ------
    ModelFileError
        The file cannot be read as an ES policy (naming it and why).
    ValueError
        It was made for another env id, other env keywords, another ``hidden`` or ``relative``.
    """
    policy = load_es_policy(path, name=f"init {path}")
    p = policy.params
    pairs = {
        "env id": (policy.env_id, env_id),
        "env keywords": (policy.env_kwargs, dict(env_kwargs)),
        "hidden": (p.hidden, p.hidden if hidden is None else hidden),
        "relative": (p.relative, p.relative if relative is None else relative),
    }
    for key, (theirs, mine) in pairs.items():
        if theirs != mine:
            raise ValueError(f"init {path}: made with {key} {theirs!r}, this run has {mine!r}")
    return policy
