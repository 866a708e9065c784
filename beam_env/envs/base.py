"""The single environment (:class:`BeamEnv`, a batch of one beam) and the checks of its inputs.

A newcomer's path through one step: :meth:`BeamEnv.step` (here) -> :class:`~.engine.BeamBatch`
(:mod:`.engine`, the beams as arrays) -> :class:`~beam_env.physics.table.TabulatedStepper` (the
mode table's stepper) -> :mod:`beam_env.physics.modal_step` (the exact modal step). The settings
are :class:`~.config.BeamConfig` (:mod:`.config`); the frames are drawn by :mod:`.rendering`.

The constants and builders that lived here before the engine split (``OBJECTIVES``, ``OBS_BOUND``,
``OBS_NAMES``, ``CHUNK_STEPS``, ``build_table``, ``headless``) still resolve from this module with a
``DeprecationWarning`` naming their home; they go in beam_env 0.3.0.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from beam_env._deprecation import moved_names
from beam_env.physics import BeamParams

from .config import BeamConfig
from .engine import BeamBatch
from .episode_draw import Episode
from .rendering import TRACE_LENGTH, BeamRenderer
from .scenarios import DEFAULT_SCENARIO, Scenario

__all__ = ["BeamEnv", "ConfigProperties", "check_action", "check_rng_state", "check_trace"]

# the names this module re-exported before the engine split: their homes (each access warns)
__getattr__, _moved_dir = moved_names(
    __name__,
    {
        "OBJECTIVES": "beam_env.envs.config",
        "OBS_BOUND": "beam_env.envs.config",
        "OBS_NAMES": "beam_env.envs.config",
        "CHUNK_STEPS": "beam_env.envs.loads",
        "build_table": "beam_env.envs.plants",
        "headless": "beam_env.envs.rendering",
    },
)


# ---------------------------------------------------------------------- the single env
class ConfigProperties:
    """``dt``, ``x0_bounds`` and ``y_ref`` of an env's :class:`BeamConfig` (single and vector envs)."""

    config: BeamConfig

    @property
    def dt(self) -> float:
        """Control step, s."""
        return self.config.dt

    @property
    def x0_bounds(self) -> tuple[float, float]:
        """(low, high), m: the action range [-1, 1] is mapped linearly onto it."""
        return self.config.x0_bounds

    @property
    def y_ref(self) -> float:
        """Reference deflection of the reward and the observation, m."""
        return self.config.y_ref


class BeamEnv(ConfigProperties, gym.Env):
    """Shared single-environment base of :class:`MovableSupportBeamEnv` and :class:`SlidingMassBeamEnv`.

    See the subclasses' docstrings for the full description (spaces, reward, arguments).
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["human", "rgb_array"], "render_fps": 50}
    kind: ClassVar[str] = ""
    default_scenario: ClassVar[str] = DEFAULT_SCENARIO
    """The scenario of ``scenario=None`` (the registered ids set theirs: :mod:`beam_env.registration`)."""
    default_objective: ClassVar[str] = "tip"

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}"
            )
        self.config = BeamConfig.for_env(type(self), **kwargs)
        self.render_mode = render_mode
        self.metadata = dict(self.metadata, render_fps=max(1, int(round(1.0 / self.config.dt / 4))))
        self.action_space = self.config.action_space()
        self.observation_space = self.config.observation_space()
        self._batch = BeamBatch(self.config, 1)
        self._needs_reset = True
        self._trace: deque[tuple[float, float]] = deque(maxlen=TRACE_LENGTH)
        self._renderer = None

    # ------------------------------------------------------------------ properties
    @property
    def scenario(self) -> Scenario:
        return self.config.scenario

    @property
    def batch(self) -> BeamBatch:
        """The engine: a batch of one beam (:class:`~.engine.BeamBatch`). Its arrays are the env's
        state; reading them is safe, a planner's copy is made with :meth:`get_state`."""
        return self._batch

    @property
    def params(self) -> BeamParams:
        """The physics of the current episode (the drawn payload in ``tip_mass``)."""
        return self._batch.group_params[int(self._batch.group[0])]

    @property
    def episode(self) -> Episode | None:
        """The current episode's draw (payload, arm motion), None before the first reset."""
        return self._batch.episodes[0]

    def action_for(self, x0: float) -> NDArray[np.float32]:
        """The action that commands x0 (m)."""
        lo, hi = self.x0_bounds
        return np.array([2.0 * (x0 - lo) / (hi - lo) - 1.0], dtype=np.float32)

    # ------------------------------------------------------------------ API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        super().reset(seed=seed)
        x0 = None
        if options is not None:
            if not isinstance(options, dict):
                raise ValueError(f"options must be a dict, got {type(options).__name__}")
            unknown = set(options) - {"x0"}
            if unknown:
                raise ValueError(f"unknown reset option(s) {sorted(unknown)}; the only option is 'x0' (m)")
            if options.get("x0") is not None:
                x0 = self._batch.check_x0(options["x0"])
        b = self._batch
        b.reset_beam(0, self.np_random, x0)
        b.finish_reset()
        self._needs_reset = False
        self._trace.clear()
        self._trace.append((0.0, float(b.tip[0])))
        if self.render_mode == "human":
            self.render()
        return b.observation()[0], b.info(0)

    def step(self, action: Any) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        if self._needs_reset:
            raise RuntimeError("call reset() before step() (and again after the episode ended)")
        b = self._batch
        if type(action) is np.ndarray and action.shape == (1,) and action.dtype.kind == "f":
            a = float(action[0])  # the common case, checked without numpy calls
            if not math.isfinite(a):
                raise ValueError(f"the action must be finite, got {action!r}")
        else:
            a = float(check_action(action, (1,))[0])
        one = b.scalar
        one.step(one.command(a))  # type: ignore[union-attr]
        truncated = bool(b.steps[0] >= self.config.n_steps)
        if truncated:
            self._needs_reset = True
        if self.render_mode is not None:
            self._trace.append((float(b.steps[0] * self.config.dt), float(b.tip[0])))
            if self.render_mode == "human":
                self.render()
        return b.observation()[0], float(b.reward()[0]), False, truncated, b.info(0)

    def render(self) -> NDArray[np.uint8] | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        if self._renderer is None:
            self._renderer = BeamRenderer(
                self.config,
                fps=self.metadata["render_fps"],
                title=f"beam_env: {type(self).__name__}",
                human=self.render_mode == "human",
            )
        return self._renderer.draw(self._batch, 0, self._trace)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # ------------------------------------------------------------------ pickling
    def __getstate__(self) -> dict[str, Any]:
        """The env's attributes with its batch as its state (:meth:`BeamBatch.get_state`), not its
        mode tables: a pickle (``AsyncVectorEnv``'s spawn, Ray's workers) is small, and its load
        rebuilds the tables from the in-process memo or the disk cache."""
        return _pickled(self)

    def __setstate__(self, data: dict[str, Any]) -> None:
        _unpickled(self, data)

    # ------------------------------------------------------------------ state
    def get_state(self) -> dict[str, Any]:
        """Everything needed to continue bit for bit.

        Returns
        -------
        dict
            A deep copy: the batch's state (modal state, actuator, time, the episode draw and its
            loads), the rng state and the render trace.
        """
        return {
            "batch": self._batch.get_state(),
            "needs_reset": self._needs_reset,
            "rng": self.np_random.bit_generator.state,  # a fresh dict on every access
            "trace": tuple(self._trace),
            "env": type(self).__name__,
        }

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a state returned by :meth:`get_state` of an environment made with the same keywords.

        Parameters
        ----------
        state : dict
            What :meth:`get_state` returned (it is copied in, not referenced).

        Raises
        ------
        ValueError
            Naming the field of a state that does not fit this env (nothing is changed).
        """
        if not isinstance(state, dict) or state.get("env") != type(self).__name__:
            raise ValueError(f"set_state needs a state from {type(self).__name__}.get_state()")
        missing = [k for k in ("batch", "needs_reset", "rng", "trace") if k not in state]
        if missing:
            raise ValueError(f"state lacks the fields {missing} (expected a state from get_state())")
        self._batch.check_state(state["batch"], "state['batch']")
        needs_reset = state["needs_reset"]
        if not isinstance(needs_reset, (bool, np.bool_)):
            raise ValueError(f"state['needs_reset'] must be a bool, got {needs_reset!r}")
        if not needs_reset and state["batch"]["episodes"][0] is None:
            raise ValueError("state['needs_reset'] is False but state['batch']['episodes'] holds no episode")
        rng = check_rng_state(state["rng"], self.np_random.bit_generator, "state['rng']")
        trace = check_trace(state["trace"], "state['trace']")
        self._batch.restore(state["batch"])
        self._needs_reset = bool(needs_reset)
        self.np_random.bit_generator.state = rng  # copied in, not referenced
        self._trace.clear()
        self._trace.extend(trace)


def _pickled(env: Any) -> dict[str, Any]:
    """A single or vector env's ``__dict__`` for pickling: the batch replaced by its state, no renderer."""
    data = dict(env.__dict__)
    batch = data.pop("_batch")
    data["_batch_state"] = batch.get_state()
    data["_renderer"] = None
    return data


def _unpickled(env: Any, data: dict[str, Any]) -> None:
    """Restore :func:`_pickled`'s ``data`` into ``env``: the batch rebuilt from its config, then its state."""
    data = dict(data)
    state = data.pop("_batch_state")
    env.__dict__.update(data)
    env._batch = BeamBatch(env.config, getattr(env, "num_envs", 1))  # a vector env's N, a single env's 1
    env._batch.restore(state)


def check_rng_state(value: Any, like: np.random.BitGenerator, field: str) -> dict[str, Any]:
    """Check a bit generator state.

    Parameters
    ----------
    value : Any
        The state to check (``bit_generator.state``).
    like : numpy.random.BitGenerator
        A generator of the kind the state must be for.
    field : str
        The field's name in the messages.

    Returns
    -------
    dict
        ``value``.

    Raises
    ------
    ValueError
        Naming ``field``, if ``value`` is not a state of ``like``'s kind.
    """
    scratch = type(like)()
    try:
        scratch.state = value
    except (TypeError, ValueError, KeyError) as exc:
        raise ValueError(
            f"{field} must be a {type(like).__name__} state (bit_generator.state), got {value!r:.80}: {exc}"
        ) from None
    return value


def check_trace(value: Any, field: str) -> list[tuple[float, float]]:
    """Check a render trace.

    Parameters
    ----------
    value : Any
        The trace: (time, tip deflection) pairs.
    field : str
        The field's name in the messages.

    Returns
    -------
    list of tuple of float
        The pairs as floats.

    Raises
    ------
    ValueError
        Naming ``field``, if ``value`` is not at most ``TRACE_LENGTH`` pairs of numbers.
    """
    try:
        trace = [(float(t), float(y)) for t, y in value]
    except (TypeError, ValueError):
        raise ValueError(
            f"{field} must be a sequence of (time, tip deflection) pairs, got {value!r:.80}"
        ) from None
    if len(trace) > TRACE_LENGTH:
        raise ValueError(f"{field} holds {len(trace)} pairs, at most {TRACE_LENGTH} expected")
    return trace


def check_action(action: Any, shape: tuple[int, ...]) -> NDArray[np.float64]:
    """Check actions: a finite real array of ``shape``, returned as float64.

    Raises
    ------
    ValueError
        If the action is not numeric (strings, bools and objects are refused), has another shape
        or is not finite.
    """
    if type(action) is np.ndarray and action.shape == shape and action.dtype.kind == "f":
        if np.isfinite(action).all():
            return action.astype(np.float64)
        raise ValueError(f"the action must be finite, got {action!r}")
    try:
        raw = np.asarray(action)
        if raw.dtype.kind not in "iuf":  # strings, bools, objects: not actions (numpy would convert "0.5")
            raise TypeError
        a = raw.astype(np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"the action must be a float array of shape {shape}, got {action!r}") from None
    if a.shape != shape:
        raise ValueError(f"the action must have shape {shape}, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"the action must be finite, got {action!r}")
    return a
