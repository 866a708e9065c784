"""Native vector environments: N beams of one model stepped as arrays.

``gym.make_vec("beam_env/SlidingMassBeam-v0", num_envs=256)`` returns a
:class:`SlidingMassBeamVectorEnv` (the registered ``vector_entry_point``); every keyword of the single
env is accepted. The beams run the same code as the single env (a
:class:`~beam_env.envs.engine.BeamBatch` of N instead of 1), so for the same seeds and actions the
vector env gives exactly (bit for bit) what N single envs give: ``reset(seed=s)`` seeds beam i with
``s + i`` (a list of seeds seeds them one by one), as :class:`gymnasium.vector.SyncVectorEnv` does.

Autoreset (Gymnasium 1.x's modes, the ``autoreset_mode`` keyword and attribute, also in
``metadata``): ``AutoresetMode.NEXT_STEP`` (the default, Gymnasium's and ``SyncVectorEnv``'s): the
step that ends a beam's episode returns its last observation with ``truncated=True``; the next
``step`` resets that beam (ignoring its action) and returns the first observation of the new episode
with reward 0 and both flags False. ``AutoresetMode.SAME_STEP``: the step that ends a beam's
episode resets it at once and returns the new episode's first observation with that step's reward
and ``truncated=True``; the last observation and info are in ``infos["final_obs"]`` (an object
array, None for the beams that did not end) and ``infos["final_info"]``, as ``SyncVectorEnv`` does.
``reset(options=...)`` accepts ``"x0"`` (a number or one per beam, m) and ``"reset_mask"`` ((N,)
bool: reset only those beams).

Infos follow the vector convention: a dict of (N,) arrays, each key ``k`` with a boolean mask
``"_k"`` (always all True here: every beam reports every key every step).

Stable-Baselines3 uses its own VecEnv API, not Gymnasium's vector envs: ``beam_agents.native_vec_env.
NativeVecEnv("beam_env/SlidingMassBeam-v0", n_envs=16, seed=0)`` is an SB3 VecEnv over this env
(SB3's immediate autoreset, Monitor's statistics, ActionRepeat's decisions; the same numbers as
``make_vec_env``'s DummyVecEnv over single envs, in one call; train.py trains on it). The native
vector env itself is for code that speaks Gymnasium's vector API (CleanRL-style loops, batched
evaluation, planners).
"""

from __future__ import annotations

from collections import deque
from typing import Any, ClassVar

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from beam_env._deprecation import variant_classes

from .base import ConfigProperties, _pickled, _unpickled, check_action, check_rng_state, check_trace
from .config import BeamConfig, _count
from .engine import BeamBatch
from .movable_support import MovableSupportBeamEnv
from .rendering import TRACE_LENGTH, BeamRenderer
from .sliding_mass import SlidingMassBeamEnv

__all__ = ["BeamVectorEnv", "MovableSupportBeamVectorEnv", "SlidingMassBeamVectorEnv"]


class BeamVectorEnv(ConfigProperties, VectorEnv):
    """N beams of one model as a Gymnasium vector env (see the module docstring).

    Parameters
    ----------
    num_envs : int, optional
        Number of beams, >= 1.
    render_mode : str or None, optional
        None or ``"rgb_array"`` (one frame per beam).
    autoreset_mode : AutoresetMode or str, optional
        ``NEXT_STEP`` (the default) or ``SAME_STEP`` (see the module docstring).
    **kwargs
        Every keyword of the single env (:class:`~beam_env.envs.config.BeamConfig`'s fields).

    Raises
    ------
    ValueError
        Naming the keyword, for a bad ``num_envs``, ``render_mode`` or env keyword.
    """

    metadata: ClassVar[dict[str, Any]] = {
        "autoreset_mode": AutoresetMode.NEXT_STEP,
        "render_modes": ["rgb_array"],
        "render_fps": 50,
    }
    single_env_class: ClassVar[type] = MovableSupportBeamEnv

    def __init__(
        self,
        num_envs: int = 1,
        render_mode: str | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        **kwargs: Any,
    ) -> None:
        num_envs = _count("num_envs", num_envs, 1)
        by_name = {m.name.lower(): m for m in AutoresetMode}  # 'next_step' as well as 'NextStep'
        try:
            mode = by_name.get(str(autoreset_mode).lower()) or AutoresetMode(autoreset_mode)
        except ValueError:
            mode = None
        if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise ValueError(
                "autoreset_mode must be AutoresetMode.NEXT_STEP or SAME_STEP ('NextStep', 'SameStep'), "
                f"got {autoreset_mode!r}"
            )
        self.autoreset_mode = mode
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}"
            )
        self.config = BeamConfig.for_env(self.single_env_class, **kwargs)
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        fps = max(1, int(round(1.0 / self.config.dt / 4)))
        self.metadata = dict(self.metadata, render_fps=fps, autoreset_mode=mode)
        self.single_action_space = self.config.action_space()
        self.single_observation_space = self.config.observation_space()
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._batch = BeamBatch(self.config, self.num_envs)
        self._rngs: list[np.random.Generator | None] = [None] * self.num_envs
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._needs_reset = True
        self._traces: list[deque[tuple[float, float]]] | None = (
            [deque(maxlen=TRACE_LENGTH) for _ in range(self.num_envs)] if render_mode else None
        )
        self._renderer = None

    # ------------------------------------------------------------------ the engine
    @property
    def batch(self) -> BeamBatch:
        """The engine: the batch of ``num_envs`` beams (:class:`~.engine.BeamBatch`). A wrapper that
        steps it directly (SB3's :class:`beam_agents.native_vec_env.NativeVecEnv`) does its own resets."""
        return self._batch

    def beam_rng(self, i: int) -> np.random.Generator:
        """Beam i's generator (what its resets draw from), made unseeded if it has none yet (as a
        single env's ``np_random`` before its first seeded reset)."""
        rng = self._rngs[i]
        if rng is None:
            rng, _ = seeding.np_random()
            self._rngs[i] = rng
        return rng

    # ------------------------------------------------------------------ API
    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        n = self.num_envs
        # every argument is checked before any beam is reset
        if seed is None:
            seeds: list[int | None] = [None] * n
        elif _is_seed(seed):
            seeds = [int(seed) + i for i in range(n)]
        elif isinstance(seed, (list, tuple, np.ndarray)) and np.ndim(seed) == 1 and len(seed) == n:
            seeds = list(seed)
            for i, s in enumerate(seeds):
                if s is not None and not _is_seed(s):
                    raise ValueError(f"seed[{i}] must be an integer >= 0 or None, got {s!r}")
            seeds = [None if s is None else int(s) for s in seeds]
        else:
            raise ValueError(f"seed must be an integer >= 0, None or a list of {n} of them, got {seed!r}")
        b = self._batch
        mask = np.ones(n, dtype=bool)
        x0s: list[float | None] = [None] * n
        if options is not None:
            if not isinstance(options, dict):
                raise ValueError(f"options must be a dict, got {type(options).__name__}")
            unknown = set(options) - {"x0", "reset_mask"}
            if unknown:
                raise ValueError(f"unknown reset option(s) {sorted(unknown)}; known: 'x0' (m), 'reset_mask'")
            if options.get("reset_mask") is not None:
                mask = np.asarray(options["reset_mask"])
                if mask.shape != (n,) or mask.dtype != np.bool_:
                    raise ValueError(f"options['reset_mask'] must be a bool array of shape ({n},)")
                if self._needs_reset and not mask.all():
                    raise ValueError("the first reset must reset every beam (no reset_mask)")
            if options.get("x0") is not None:
                x0 = options["x0"]
                values = np.broadcast_to(np.asarray(x0, dtype=object), (n,)) if np.ndim(x0) == 0 else list(x0)
                if len(values) != n:
                    raise ValueError(f"options['x0'] must be a number or {n} numbers (m), got {x0!r}")
                x0s = [b.check_x0(v) for v in values]
        for i in np.flatnonzero(mask):
            if seeds[i] is not None or self._rngs[i] is None:
                self._rngs[i], _ = seeding.np_random(seeds[i])
            b.reset_beam(int(i), self._rngs[i], x0s[i])
            if self._traces is not None:
                self._traces[i].clear()
                self._traces[i].append((0.0, float(b.tip[i])))
        b.finish_reset()
        self._autoreset[mask] = False
        self._needs_reset = False
        return b.observation(), self._infos()

    def step(
        self, actions: Any
    ) -> tuple[
        NDArray[np.float32], NDArray[np.float64], NDArray[np.bool_], NDArray[np.bool_], dict[str, Any]
    ]:
        if self._needs_reset:
            raise RuntimeError("call reset() before step()")
        n = self.num_envs
        a = check_action(actions, (n, 1))[:, 0]  # refuses strings (np.asarray(x, float) converts them)
        b = self._batch
        if self.autoreset_mode is AutoresetMode.SAME_STEP:
            return self._step_same(a)
        resets = self._autoreset
        if resets.any():
            for i in np.flatnonzero(resets):
                b.reset_beam(int(i), self._rngs[i], None)  # type: ignore[arg-type]
                if self._traces is not None:
                    self._traces[i].clear()
            b.finish_reset()
            b.step(b.command(a), active=~resets)
        else:
            b.step(b.command(a))
        truncated = b.truncated() & ~resets
        rewards = np.where(resets, 0.0, b.reward())
        self._autoreset = truncated.copy()
        self._trace_step()
        return b.observation(), rewards, np.zeros(n, dtype=bool), truncated, self._infos()

    def __getstate__(self) -> dict[str, Any]:
        """As :meth:`BeamEnv.__getstate__ <beam_env.envs.base.BeamEnv.__getstate__>`: the batch as its
        state, not its tables."""
        return _pickled(self)

    def __setstate__(self, data: dict[str, Any]) -> None:
        _unpickled(self, data)

    def _step_same(
        self, a: NDArray[np.float64]
    ) -> tuple[
        NDArray[np.float32], NDArray[np.float64], NDArray[np.bool_], NDArray[np.bool_], dict[str, Any]
    ]:
        """:meth:`step` in ``SAME_STEP`` mode: the beams whose episode ends are reset in the same step."""
        b, n = self._batch, self.num_envs
        b.step(b.command(a))
        truncated = b.truncated()
        rewards = b.reward()
        self._trace_step()
        if not truncated.any():
            return b.observation(), rewards, np.zeros(n, dtype=bool), truncated, self._infos()
        ended = np.flatnonzero(truncated)
        last_obs, last = b.observation(), self._infos()
        final_obs = np.full(n, None, dtype=object)
        for i in ended:
            final_obs[i] = last_obs[i]
        final_info: dict[str, Any] = {}
        for key, value in last.items():
            if key.startswith("_"):
                continue
            kept = np.zeros_like(value)
            kept[ended] = value[ended]
            final_info[key], final_info[f"_{key}"] = kept, truncated.copy()
        for i in ended:
            b.reset_beam(int(i), self._rngs[i], None)  # type: ignore[arg-type]
            if self._traces is not None:
                self._traces[i].clear()
                self._traces[i].append((0.0, float(b.tip[i])))
        b.finish_reset()
        infos = {"final_obs": final_obs, "_final_obs": truncated.copy(), "final_info": final_info}
        infos["_final_info"] = truncated.copy()
        return b.observation(), rewards, np.zeros(n, dtype=bool), truncated, {**infos, **self._infos()}

    def _trace_step(self) -> None:
        if self._traces is not None:
            for i in range(self.num_envs):
                self._traces[i].append(
                    (float(self._batch.steps[i] * self.config.dt), float(self._batch.tip[i]))
                )

    def _infos(self) -> dict[str, Any]:
        infos: dict[str, Any] = {}
        mask = np.ones(self.num_envs, dtype=bool)
        for key, value in self._batch.info_arrays().items():
            infos[key] = value
            infos[f"_{key}"] = mask.copy()
        return infos

    def render(self) -> tuple[NDArray[np.uint8], ...] | None:
        if self.render_mode is None:
            return None
        if self._renderer is None:
            self._renderer = BeamRenderer(
                self.config, fps=self.metadata["render_fps"], title=f"beam_env: {type(self).__name__}"
            )
        assert self._traces is not None
        return tuple(self._renderer.draw(self._batch, i, self._traces[i]) for i in range(self.num_envs))  # type: ignore[misc]

    def close_extras(self, **kwargs: Any) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # ------------------------------------------------------------------ state
    def get_state(self) -> dict[str, Any]:
        """Everything needed to continue bit for bit.

        Returns
        -------
        dict
            A deep copy: the batch's state, every beam's rng state, the autoreset flags and the
            render traces.
        """
        return {
            "batch": self._batch.get_state(),
            "rngs": [None if r is None else r.bit_generator.state for r in self._rngs],
            "autoreset": self._autoreset.copy(),
            "needs_reset": self._needs_reset,
            "traces": None if self._traces is None else [tuple(t) for t in self._traces],
            "env": type(self).__name__,
            "num_envs": self.num_envs,
        }

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a state from :meth:`get_state` of a vector env made with the same keywords.

        Parameters
        ----------
        state : dict
            What :meth:`get_state` returned (it is copied in, not referenced).

        Raises
        ------
        ValueError
            Naming the field of a state that does not fit this env (nothing is changed).
        """
        if (
            not isinstance(state, dict)
            or state.get("env") != type(self).__name__
            or state.get("num_envs") != self.num_envs
        ):
            raise ValueError(
                f"set_state needs a state from {type(self).__name__}.get_state() with {self.num_envs} envs"
            )
        n = self.num_envs
        missing = [k for k in ("batch", "rngs", "autoreset", "needs_reset", "traces") if k not in state]
        if missing:
            raise ValueError(f"state lacks the fields {missing} (expected a state from get_state())")
        self._batch.check_state(state["batch"], "state['batch']")
        saved = state["rngs"]
        if not isinstance(saved, (list, tuple)) or len(saved) != n:
            raise ValueError(
                f"state['rngs'] must be a list of {n} generator states (or None), got {saved!r:.80}"
            )
        like = np.random.PCG64()
        rng_states = [
            None if s is None else check_rng_state(s, like, f"state['rngs'][{i}]")
            for i, s in enumerate(saved)
        ]
        autoreset = state["autoreset"]
        if not isinstance(autoreset, np.ndarray) or autoreset.shape != (n,) or autoreset.dtype != np.bool_:
            raise ValueError(
                f"state['autoreset'] must be a bool array of shape ({n},), got {autoreset!r:.80}"
            )
        needs_reset = state["needs_reset"]
        if not isinstance(needs_reset, (bool, np.bool_)):
            raise ValueError(f"state['needs_reset'] must be a bool, got {needs_reset!r}")
        episodes = state["batch"]["episodes"]
        if not needs_reset and any(
            ep is None or r is None for ep, r in zip(episodes, rng_states, strict=True)
        ):
            raise ValueError(
                "state['needs_reset'] is False but some beam has no episode or generator "
                "(state['batch']['episodes'], state['rngs'])"
            )
        traces = state["traces"]
        if traces is not None:
            if not isinstance(traces, (list, tuple)) or len(traces) != n:
                raise ValueError(f"state['traces'] must be None or a list of {n} traces, got {traces!r:.80}")
            traces = [check_trace(t, f"state['traces'][{i}]") for i, t in enumerate(traces)]
        self._batch.restore(state["batch"])  # checked above
        rngs: list[np.random.Generator | None] = []
        for s in rng_states:
            if s is None:
                rngs.append(None)
            else:
                r, _ = seeding.np_random(0)
                r.bit_generator.state = s
                rngs.append(r)
        self._rngs = rngs
        self._autoreset = autoreset.copy()
        self._needs_reset = bool(needs_reset)
        if self._traces is not None and traces is not None:
            for t, saved_trace in zip(self._traces, traces, strict=True):
                t.clear()
                t.extend(saved_trace)


# The registered classes name gymnasium's VectorEnv among their direct bases (it is already one of
# BeamVectorEnv's): libraries that tell an env's kind from its class's direct bases (skrl's
# ``wrap_env(env)``, wrapper="auto") then see a Gymnasium vector env.


def _is_seed(value: Any) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)) and value >= 0


class MovableSupportBeamVectorEnv(BeamVectorEnv, VectorEnv):
    """N beams of :class:`~beam_env.envs.movable_support.MovableSupportBeamEnv` (model 1) as arrays."""

    single_env_class: ClassVar[type] = MovableSupportBeamEnv


class SlidingMassBeamVectorEnv(BeamVectorEnv, VectorEnv):
    """N beams of :class:`~beam_env.envs.sliding_mass.SlidingMassBeamEnv` (model 2) as arrays."""

    single_env_class: ClassVar[type] = SlidingMassBeamEnv


__getattr__, __dir__ = variant_classes(
    __name__,
    {
        f"{model}Vibration{v}VectorEnv": (
            f"{__name__}:{model}BeamVectorEnv",
            f"beam_env/{model}Vibration-{version}",
        )
        for model in ("MovableSupport", "SlidingMass")
        for v, version in (("", "v0"), ("V1", "v1"))
    },
)  # the tier ids' vector classes of 0.1.0, deprecated: the ids are these classes with keywords
