"""A Stable-Baselines3 ``VecEnv`` over the project's native vector env: N beams stepped as arrays.

    from beam_agents.native_vec_env import NativeVecEnv, has_native_vector_env
    venv = NativeVecEnv("beam_env/SlidingMassBeam-v0", n_envs=16, seed=0, repeat=10)
    model = PPO("MlpPolicy", venv)

SB3 steps its training envs through the ``VecEnv`` API; ``DummyVecEnv`` steps N Python envs one after
the other, this steps the N beams of one :class:`~beam_env.envs.vector.BeamVectorEnv` in one call.
For the same seeds and actions it gives exactly (bit for bit) what

    DummyVecEnv([lambda: ActionRepeat(Monitor(gym.make(env_id, **env_kwargs)), repeat)] * ...)

gives with env i reset(seed=seed + i) first (``make_vec_env(env_id, n_envs, seed=seed,
wrapper_class=...)``; without ActionRepeat when ``repeat`` is 1): the observations, the rewards
(float32, as DummyVecEnv stores them), the dones and every info key (the env's info of the last step,
``"TimeLimit.truncated"``, ``"terminal_observation"`` and Monitor's ``"episode"``, whose ``"t"`` is
wall time), across autoresets (tests/agents/test_native_vec_env.py checks it step by step):

* **Autoreset as SB3 does it.** The native env resets a finished beam on the next step (Gymnasium's
  NEXT_STEP); SB3's VecEnvs reset it at once: the step that ends an episode returns the first
  observation of the next one and puts the last in ``info["terminal_observation"]``. This adapter
  resets the finished beams (and only those) right away, without a seed, so each beam's next episode
  is drawn from its own generator as a single env's ``reset()`` would draw it.
* **Decisions of ``repeat`` steps** (:class:`~beam_env.envs.wrappers.ActionRepeat`): each agent step
  holds the action for ``repeat`` env steps and returns the sum of their rewards (float64, then
  float32). A beam whose episode ends inside a decision stops there, as ActionRepeat over a single
  env does; the others go on (those stopped are not stepped: no step into the next episode).
* **Monitor's statistics.** ``info["episode"] = {"r", "l", "t"}`` at the end of each episode, ``l``
  in env steps and ``r`` summed as Monitor sums them (so Monitor sits inside ActionRepeat, as in
  train.py and rl_zoo3); with ``monitor_dir`` each env writes ``{monitor_dir}/{i}.monitor.csv`` with
  Monitor's ``ResultsWriter`` (the same files as ``Monitor(env, f"{monitor_dir}/{i}")``).
  ``env_is_wrapped(Monitor)`` is True (so ``evaluate_policy`` counts episodes by ``"episode"``), as is
  ``env_is_wrapped(ActionRepeat)`` when ``repeat > 1``.
* **Seeds** as in ``make_vec_env``: ``seed`` (or a later :meth:`seed` call, as SB3's algorithms make)
  seeds env i with ``seed + i`` at the next :meth:`reset`; the later episodes continue each env's
  generator. ``fixed_seeds=True`` ignores :meth:`seed` calls (train.py's training seeds, which SB3's
  model seed must not override).

Per-env methods (:meth:`env_method`): ``rng_state()`` (a copy of the env's generator state, the
``bit_generator.state`` dict of a single env's ``np_random``), ``set_rng_state(state)`` (set it; the
env's next reset continues it instead of taking a pending seed) and Monitor's
``get_episode_rewards()``, ``get_episode_lengths()``, ``get_episode_times()`` and
``get_total_steps()`` (env steps). :meth:`get_attr` gives the single env's spaces
(``observation_space``, ``action_space``) and ``spec``, ``np_random`` (each env's generator),
``render_mode``, ``repeat`` and any attribute of the native vector env shared by all beams (``dt``,
``config``, ``x0_bounds``, ...); :meth:`set_attr` sets a shared attribute (every index at once).
No rendering (``render`` and ``get_images`` give None).

The adapter steps the native env's engine itself (``BeamVectorEnv.batch``, a
:class:`~beam_env.envs.engine.BeamBatch`: one engine for the single and the vector envs) and reads
and sets its per-beam generators (``beam_rng``), resetting through the native env's
``reset(options={"reset_mask": ...})``: the vector env's public API, pinned by the equality tests.
"""

from __future__ import annotations

import copy
import dataclasses
import os
import time
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray
from stable_baselines3.common.monitor import Monitor, ResultsWriter
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvObs, VecEnvStepReturn

from beam_env.envs.base import check_action
from beam_env.envs.vector import BeamVectorEnv
from beam_env.envs.wrappers import ActionRepeat

__all__ = ["NativeVecEnv", "has_native_vector_env"]


def has_native_vector_env(env_id: str) -> bool:
    """Whether ``env_id`` is registered with a native vector env (a ``vector_entry_point``)."""
    try:
        spec = gym.spec(env_id)
    except gym.error.Error:
        return False
    return spec.vector_entry_point is not None


class NativeVecEnv(VecEnv):
    """SB3 VecEnv over ``gym.make_vec(env_id, num_envs=n_envs, **env_kwargs)`` (see the module docstring).

    Parameters
    ----------
    env_id : str
        A registered id with a native vector env (a BeamVectorEnv ``vector_entry_point``).
    n_envs : int, optional
        Number of envs (beams), >= 1.
    seed : int or None, optional
        Env i is reset(seed=seed + i) at the first reset (None: fresh entropy).
    env_kwargs : dict or None, optional
        Keywords of the env (those of the single env).
    repeat : int, optional
        Env steps per agent step (ActionRepeat's ``repeat``; 1: every step).
    monitor_dir : str or os.PathLike or None, optional
        Where to write Monitor's CSV of env i, ``{i}.monitor.csv`` (None: no files).
    monitor_append : bool, optional
        Append to existing CSVs (Monitor's ``override_existing=False``; resume).
    fixed_seeds : bool, optional
        Ignore :meth:`seed` calls (only ``seed`` seeds the first reset).

    Raises
    ------
    ValueError
        An id without a native vector env, bad ``n_envs`` or ``repeat``.
    """

    def __init__(
        self,
        env_id: str,
        n_envs: int = 1,
        seed: int | None = None,
        env_kwargs: dict[str, Any] | None = None,
        repeat: int = 1,
        monitor_dir: str | os.PathLike[str] | None = None,
        monitor_append: bool = False,
        fixed_seeds: bool = False,
    ) -> None:
        if not has_native_vector_env(env_id):
            raise ValueError(f"{env_id!r} has no native vector env (no vector_entry_point registered)")
        if isinstance(n_envs, bool) or int(n_envs) != n_envs or n_envs < 1:
            raise ValueError(f"n_envs must be an integer >= 1, got {n_envs!r}")
        n = int(n_envs)
        self.repeat = ActionRepeat.check_repeat(repeat)
        self.env_id = env_id
        self._env_kwargs = dict(env_kwargs or {})
        native = gym.make_vec(
            env_id, num_envs=n, vectorization_mode="vector_entry_point", **(env_kwargs or {})
        )
        if not isinstance(native.unwrapped, BeamVectorEnv):
            raise ValueError(
                f"{env_id!r}: the native vector env is not a BeamVectorEnv ({type(native).__name__})"
            )
        self.native: BeamVectorEnv = native.unwrapped
        self._batch = self.native.batch  # the beams themselves: stepped here without the NEXT_STEP autoreset
        super().__init__(n, self.native.single_observation_space, self.native.single_action_space)
        self.metadata = {"render_modes": [], "render_fps": self.native.metadata.get("render_fps")}
        self._fixed_seeds = bool(fixed_seeds)
        self._actions: NDArray[np.float64] | None = None
        self._started = False
        self._info_keys: tuple[str, ...] | None = None
        # Monitor: each beam's rewards of its episode (indexed by step), the time origin, the files
        self._episode_rewards = np.zeros((n, int(self.native.config.n_steps)))
        self._episodes: list[tuple[list[float], list[int], list[float]]] = [([], [], []) for _ in range(n)]
        self._total_steps = np.zeros(n, dtype=np.int64)
        self.t_start = time.time()
        self._writers: list[ResultsWriter] | None = None
        if monitor_dir is not None:
            os.makedirs(monitor_dir, exist_ok=True)
            spec_id = str(self.native.spec.id) if self.native.spec is not None else env_id
            self._writers = [
                ResultsWriter(
                    os.path.join(os.fspath(monitor_dir), str(i)),
                    header={"t_start": self.t_start, "env_id": spec_id},
                    override_existing=not monitor_append,
                )
                for i in range(n)
            ]
        self._seeds = [None if seed is None else int(seed) + i for i in range(n)]

    # ------------------------------------------------------------------ VecEnv API
    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        if self._fixed_seeds:
            return list(self._seeds)
        return super().seed(seed)

    def reset(self) -> VecEnvObs:
        n = self.num_envs
        options = self._x0_options()
        obs, infos = self.native.reset(seed=list(self._seeds), options=options)
        self._started = True
        self._reset_seeds()
        self._reset_options()
        rows = self._info_rows(infos)
        self.reset_infos = rows
        self._actions = None
        assert obs.shape[0] == n
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        if not self._started:
            raise RuntimeError("call reset() before step()")
        if self._actions is None:
            raise RuntimeError("call step_async(actions) before step_wait()")
        n, b = self.num_envs, self._batch
        a = check_action(self._actions, (n, 1))[:, 0]
        self._actions = None
        command = b.command(a)
        buf = self._episode_rewards
        total = np.zeros(n)
        done = np.zeros(n, dtype=bool)
        everyone = np.arange(n)
        for k in range(self.repeat):
            if k == 0 or not done.any():
                b.step(command)
                active = None
            else:
                active = ~done
                b.step(command, active=active)
            r = b.reward()
            steps = b.steps
            if active is None:
                total += r
                buf[everyone, steps - 1] = r
                self._total_steps += 1
            else:
                total = np.where(active, total + r, total)
                sel = np.flatnonzero(active)
                buf[sel, steps[sel] - 1] = r[sel]
                self._total_steps += active
            done |= b.truncated()
            if done.all():
                break
        obs = b.observation()
        infos = self._info_rows(b.info_arrays())
        for info, d in zip(infos, done.tolist(), strict=True):
            info["TimeLimit.truncated"] = d  # the beam envs never terminate: every end is a truncation
        if done.any():
            now = time.time()
            for i in np.flatnonzero(done).tolist():
                info = infos[i]
                length = int(b.steps[i])
                ep_rew = sum(buf[i, :length].tolist())  # as Monitor sums them (Python's sum, in order)
                ep_info = {"r": round(ep_rew, 6), "l": length, "t": round(now - self.t_start, 6)}
                returns, lengths, times = self._episodes[i]
                returns.append(ep_rew)
                lengths.append(length)
                times.append(now - self.t_start)
                if self._writers is not None:
                    self._writers[i].write_row(ep_info)
                info["episode"] = ep_info
                info["terminal_observation"] = obs[i].copy()
            new_obs, reset_infos = self.native.reset(options={"reset_mask": done})
            rows = self._info_rows(reset_infos)
            for i in np.flatnonzero(done).tolist():
                self.reset_infos[i] = rows[i]
            obs = new_obs
        return obs, total.astype(np.float32), done, infos

    def close(self) -> None:
        self.native.close()
        if self._writers is not None:
            for w in self._writers:
                w.close()
            self._writers = None

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None] * self.num_envs

    def render(self, mode: str | None = None) -> np.ndarray | None:
        return None

    # ------------------------------------------------------------------ per-env access
    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        idx = list(self._get_indices(indices))
        if attr_name == "np_random":
            return [self._rng(i) for i in idx]
        if attr_name in ("observation_space", "action_space"):
            value = getattr(self.native, f"single_{attr_name}")
        elif attr_name == "render_mode":
            value = None
        elif attr_name == "repeat":
            value = self.repeat
        elif attr_name == "spec":  # the single env's, as gym.make(env_id, **env_kwargs) records it
            spec = gym.spec(self.env_id)
            value = dataclasses.replace(spec, kwargs={**spec.kwargs, **self._env_kwargs})
        elif attr_name.startswith("_") or attr_name in (
            "num_envs",
            "single_observation_space",
            "single_action_space",
        ):
            raise AttributeError(f"NativeVecEnv: no per-env attribute {attr_name!r}")
        else:
            value = getattr(self.native, attr_name)  # AttributeError as a single env would raise it
        return [value for _ in idx]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        if sorted(self._get_indices(indices)) != list(range(self.num_envs)):
            raise ValueError(
                f"NativeVecEnv: {attr_name!r} can only be set for every env at once (the beams share it)"
            )
        setattr(self.native, attr_name, value)

    def env_method(
        self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs
    ) -> list[Any]:
        idx = list(self._get_indices(indices))
        if method_name == "rng_state":
            return [copy.deepcopy(self._rng(i).bit_generator.state) for i in idx]
        if method_name == "set_rng_state":
            for i in idx:
                self._set_rng_state(i, *method_args, **method_kwargs)
            return [None for _ in idx]
        monitor = {"get_episode_rewards": 0, "get_episode_lengths": 1, "get_episode_times": 2}
        if method_name in monitor:  # Monitor's: every episode since the VecEnv was made
            return [self._episodes[i][monitor[method_name]] for i in idx]
        if method_name == "get_total_steps":
            return [int(self._total_steps[i]) for i in idx]
        raise AttributeError(
            f"NativeVecEnv has no per-env method {method_name!r} (it has 'rng_state', 'set_rng_state' and "
            f"Monitor's get_episode_rewards, get_episode_lengths, get_episode_times, get_total_steps)"
        )

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        wrappers = [Monitor] + ([ActionRepeat] if self.repeat > 1 else [])
        wrapped = any(issubclass(w, wrapper_class) for w in wrappers)
        return [wrapped for _ in self._get_indices(indices)]

    # ------------------------------------------------------------------ helpers
    def _rng(self, i: int) -> np.random.Generator:
        return self.native.beam_rng(i)

    def _set_rng_state(self, i: int, state: dict[str, Any]) -> None:
        rng = self.native.beam_rng(i)
        rng.bit_generator.state = copy.deepcopy(state)
        self._seeds[i] = None  # the next reset continues this generator

    def _x0_options(self) -> dict[str, Any] | None:
        """The native reset's options from SB3's per-env options (only ``"x0"`` is known)."""
        opts = self._options
        if not any(opts):
            return None
        unknown = {k for o in opts for k in o} - {"x0"}
        if unknown:
            raise ValueError(f"unknown reset option(s) {sorted(unknown)}; the only option is 'x0' (m)")
        if not all("x0" in o for o in opts):
            raise ValueError("set_options: give every env an 'x0' or none of them")
        return {"x0": [o["x0"] for o in opts]}

    def _info_rows(self, infos: dict[str, Any]) -> list[dict[str, Any]]:
        """The native env's infos (dict of (N,) arrays) as one dict of Python floats per env."""
        keys = self._info_keys
        if keys is None:
            keys = self._info_keys = tuple(k for k in infos if not k.startswith("_"))
        table = np.empty((len(keys), self.num_envs))
        for j, key in enumerate(keys):
            table[j] = infos[key]
        return [dict(zip(keys, row, strict=True)) for row in table.T.tolist()]
