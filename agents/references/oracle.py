"""A long-horizon oracle: the cross-entropy method over x0(t) on the exact simulator.

The oracle is an upper reference, not a controller a robot could run: at every reset it copies
the env's true state (``env.unwrapped.get_state()``: the beam's modal state and the whole future
maneuver of the episode) and searches the x0 command trajectory of the episode that maximizes the
return, by simulating candidate trajectories with the env's own solver (a
:class:`~beam_agents.base.Lookahead` batch: a whole population per batch step). ``predict`` then plays
the plan back, one command per step.

Parametrization: the command x0(t) is piecewise linear between ``n_knots`` knots spread evenly over
the episode (values in the env's ``x0_bounds``); the actuator follows it within its limits, as it
follows any command.

The search (CEM with elitism):

1. generation 0 is a grid of ``population`` constant commands over ``x0_bounds`` (so the plan is
   never worse than the best constant command on that grid) plus, if given, warm-start trajectories;
2. every generation samples ``population`` knot vectors from a Gaussian (mean, per-knot std)
   clipped into the bounds, keeps the best trajectory found so far in the population, and moves
   the mean and std toward the ``elite`` best (smoothing ``smoothing``);
3. after ``iterations`` generations, each of the ``refinements`` ``(n_knots, iterations)`` continues
   the search on a finer knot grid: its mean starts at the best trajectory so far (sampled at the new
   knots), its std at ``refine_std``; so coarse generations find the course and fine ones the fast
   motions (the vibration tier's budget, :data:`VIBRATION_BUDGET`);
4. the best trajectory ever evaluated is the plan.

Budget (the default): 1 + 30 generations of 64 rollouts of the episode, 1984 rollouts, after the
warm starts (the best-fixed search, 63 rollouts, and one run of the stepwise optimizer); with the
400-step episodes of the default scenarios that is 12 400 batch steps of 64 beams: 4-9 s per
episode on one core of the shared 2-core machine (``benchmarks/results/headroom.md``).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from beam_agents.base import Lookahead, Policy, clip_action, clone_env
from beam_env._deprecation import moved_names

__all__ = ["VIBRATION_BUDGET", "CEMOracle", "MPCOracle", "knot_commands"]

VIBRATION_BUDGET: dict[str, Any] = {
    "n_knots": 21,
    "population": 96,
    "iterations": 30,
    "refinements": ((81, 60), (301, 150)),
}
"""The oracle's search on the vibration tier (``beam_env/*Vibration-v0``): 21 knots, then 81, then one
knot a step (1.5 s episodes: 301 knots), 240 generations of 96 rollouts in all; the study of its
convergence in budget is in ``benchmarks/results/vibration_tier.md``."""


def knot_commands(knots: NDArray[np.float64], n_steps: int) -> NDArray[np.float64]:
    """Piecewise-linear commands at each of n_steps steps from knot values (..., n_knots).

    Parameters
    ----------
    knots : ndarray, shape (..., n_knots)
        The command's values at knots spread evenly over the steps, m.
    n_steps : int
        Number of steps.

    Returns
    -------
    ndarray, shape (..., n_steps)
        The commands, m (with one knot: that value at every step).
    """
    knots = np.asarray(knots, dtype=np.float64)
    n_knots = knots.shape[-1]
    if n_knots == 1:
        return np.repeat(knots, n_steps, axis=-1)
    s = np.linspace(0.0, n_knots - 1.0, n_steps)
    i = np.minimum(s.astype(np.int64), n_knots - 2)
    w = s - i
    return knots[..., i] * (1.0 - w) + knots[..., i + 1] * w


class CEMOracle(Policy):
    """Plans the episode's x0(t) at every reset by CEM on the exact simulator (see module docstring).

    Parameters
    ----------
    n_knots : int, optional
        Knots of the piecewise-linear command (>= 2).
    population : int, optional
        Trajectories per generation (>= 4).
    elite : int, optional
        Trajectories the mean and std are fit to (2 <= elite < population).
    iterations : int, optional
        CEM generations after the constant-command grid.
    init_std : float, optional
        Initial std of every knot, as a fraction of the x0 range.
    min_std : float, optional
        Floor of the std (fraction of the range), so the search keeps exploring.
    smoothing : float, optional
        Weight of the new elite statistics in the mean/std update (0 < s <= 1).
    seed : int, optional
        Seed of the sampler (the plan is a deterministic function of seed and env state).
    warm_start : tuple of str, optional
        Reference plans put into generation 0: ``"best-fixed"`` (the refined best constant
        command of :class:`~beam_agents.baselines.fixed.BestFixedPolicy`) and ``"baseline"`` (the trajectory
        of the stepwise optimizer, run on a clone of the env). With both, the plan is never worse
        than either reference.
    refinements : tuple of (int, int), optional
        Further stages ``(n_knots, iterations)`` on finer knot grids, each started at
        the best trajectory so far (see the module docstring); none by default.
    refine_std : float, optional
        The initial std of a refinement stage, as a fraction of the x0 range.
    name : str, optional
        The name it is reported under.

    Attributes
    ----------
    plan : ndarray, shape (n_steps,)
        The planned x0 commands of the current episode, m.
    planned_return : float
        The return the plan achieved in the simulation.
    history : list of float
        Best return after each generation (the convergence of the search).
    rollouts : int
        Rollouts evaluated at the last reset.

    Raises
    ------
    ValueError
        A setting out of its range (the message names it).
    """

    needs_env = True

    def __init__(
        self,
        n_knots: int = 21,
        population: int = 64,
        elite: int = 8,
        iterations: int = 30,
        init_std: float = 0.3,
        min_std: float = 0.01,
        smoothing: float = 0.7,
        seed: int = 0,
        warm_start: tuple[str, ...] = ("best-fixed", "baseline"),
        refinements: tuple[tuple[int, int], ...] = (),
        refine_std: float = 0.1,
        name: str = "oracle",
    ) -> None:
        unknown = set(warm_start) - {"best-fixed", "baseline"}
        if unknown:
            raise ValueError(f"warm_start entries must be 'best-fixed' or 'baseline', got {sorted(unknown)}")
        self.warm_start = tuple(warm_start)
        if int(n_knots) != n_knots or n_knots < 2:
            raise ValueError(f"n_knots must be an integer >= 2, got {n_knots!r}")
        if int(population) != population or population < 4:
            raise ValueError(f"population must be an integer >= 4, got {population!r}")
        if int(elite) != elite or not 2 <= elite < population:
            raise ValueError(f"elite must be an integer with 2 <= elite < population, got {elite!r}")
        if not 0.0 < smoothing <= 1.0:
            raise ValueError(f"smoothing must be in (0, 1], got {smoothing!r}")
        refinements = tuple(tuple(r) for r in refinements)
        for r in refinements:
            if len(r) != 2 or int(r[0]) != r[0] or r[0] < 2 or int(r[1]) != r[1] or r[1] < 0:
                raise ValueError(
                    f"refinements must be pairs (n_knots >= 2, iterations >= 0), got {refinements!r}"
                )
        if not 0.0 < refine_std:
            raise ValueError(f"refine_std must be > 0, got {refine_std!r}")
        self.refinements = tuple((int(k), int(i)) for k, i in refinements)
        self.refine_std = float(refine_std)
        self.n_knots = int(n_knots)
        self.population = int(population)
        self.elite = int(elite)
        self.iterations = int(iterations)
        self.init_std = float(init_std)
        self.min_std = float(min_std)
        self.smoothing = float(smoothing)
        self.seed = int(seed)
        self.name = name
        self.plan: NDArray[np.float64] | None = None
        self.planned_return: float | None = None
        self.history: list[float] = []
        self.rollouts = 0
        self.warm_starts: list[NDArray[np.float64]] = []
        self._env = None
        self._look: Lookahead | None = None
        self._step = 0

    def reset(self, env: gym.Env | None = None) -> None:
        inner = self._require_env(env)
        if inner is not self._env:
            self._env = inner
            self._look = Lookahead(inner, self.population)
        state = inner.get_state()
        self.plan, self.planned_return = self.search(state, self.reference_plans(state))
        self._step = 0

    def reference_plans(self, env_state: dict[str, Any]) -> list[NDArray[np.float64]]:
        """The warm-start command sequences (see ``warm_start``) from a saved env state.

        Parameters
        ----------
        env_state : dict
            A saved ``env.unwrapped.get_state()`` of the env the oracle was reset with.

        Returns
        -------
        list of ndarray
            One command sequence (T,) per warm start, m, T the steps left in the episode.
        """
        from beam_agents.baselines.fixed import BestFixedPolicy
        from beam_agents.baselines.stepwise import StepwiseOptimizer

        plans = []
        n_left = self._env.config.n_steps - int(env_state["batch"]["steps"][0])
        if "best-fixed" in self.warm_start:
            best = BestFixedPolicy()
            best.bind(self._env)
            x0, _ = best.search(env_state)
            plans.append(np.full(n_left, x0))
        if "baseline" in self.warm_start:
            clone = clone_env(self._env, env_state)
            stepwise = StepwiseOptimizer()
            stepwise.reset(clone)
            obs = np.zeros(clone.observation_space.shape, dtype=np.float32)  # the optimizer reads the state
            cmds = []
            for _ in range(n_left):
                action, _ = stepwise.predict(obs)
                obs, _, _, _, info = clone.step(action)
                cmds.append(info["x0_command"])
            plans.append(np.array(cmds))
        return plans

    def search(
        self, env_state: dict[str, Any], warm_starts: list[NDArray[np.float64]] | None = None
    ) -> tuple[NDArray[np.float64], float]:
        """(commands (T,), return) of the best trajectory found from a saved env state.

        Parameters
        ----------
        env_state : dict
            A saved ``env.unwrapped.get_state()``.
        warm_starts : list of ndarray, optional
            Command sequences (T,) evaluated in generation 0 with the constant grid (for example
            the stepwise optimizer's trajectory); default the attribute ``warm_starts``.

        Returns
        -------
        tuple of (ndarray, float)
            The best commands (T,), m, and their return.
        """
        look = self._look
        assert look is not None
        self.rollouts = 0
        rng = np.random.default_rng(self.seed)
        lo, hi = look.x0_bounds
        span = hi - lo
        n_steps = look.n_steps - int(env_state["batch"]["steps"][0])
        pop = self.population
        warm = list(self.warm_starts if warm_starts is None else warm_starts)
        # generation 0: constant commands on a grid (+ warm starts)
        n_const = pop - len(warm)
        cmds = np.empty((pop, n_steps))
        cmds[:n_const] = np.linspace(lo, hi, n_const)[:, None]
        for j, w in enumerate(warm):
            cmds[n_const + j] = np.clip(np.asarray(w, dtype=np.float64)[:n_steps], lo, hi)
        returns = self._evaluate(env_state, cmds)
        i = int(np.argmax(returns))
        best_cmds, best_r = cmds[i].copy(), float(returns[i])
        best_knots: NDArray[np.float64] | None = None
        if i < n_const:  # the best constant: the mean starts there
            mean = np.full(self.n_knots, cmds[i, 0])
        else:  # a warm start won: the mean starts at its values at the knot times
            mean = cmds[i, np.linspace(0, n_steps - 1, self.n_knots).astype(np.int64)]
        std = np.full(self.n_knots, self.init_std * span)
        self.history = [best_r]
        stages = [(self.n_knots, self.iterations), *self.refinements]
        for stage, (n_knots, iterations) in enumerate(stages):
            if stage:  # a finer grid: start at the best trajectory so far
                mean = best_cmds[np.linspace(0, n_steps - 1, n_knots).round().astype(np.int64)]
                std = np.full(n_knots, self.refine_std * span)
                best_knots = None
            for _ in range(iterations):
                knots = np.clip(mean + std * rng.standard_normal((pop, n_knots)), lo, hi)
                knots[0] = mean if best_knots is None else best_knots  # elitism
                cmds = knot_commands(knots, n_steps)
                returns = self._evaluate(env_state, cmds)
                order = np.argsort(returns)[::-1]
                if returns[order[0]] > best_r:
                    best_r = float(returns[order[0]])
                    best_cmds = cmds[order[0]].copy()
                    best_knots = knots[order[0]].copy()
                el = knots[order[: self.elite]]
                s = self.smoothing
                mean = (1.0 - s) * mean + s * el.mean(axis=0)
                std = np.maximum((1.0 - s) * std + s * el.std(axis=0), self.min_std * span)
                self.history.append(best_r)
        return best_cmds, best_r

    def _evaluate(self, env_state: dict[str, Any], cmds: NDArray[np.float64]) -> NDArray[np.float64]:
        look = self._look
        assert look is not None
        look.load(env_state)
        self.rollouts += cmds.shape[0]
        return look.rollout(cmds)["return"]

    def predict(
        self,
        observation: NDArray[np.float32],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        if self.plan is None or self._env is None:
            raise RuntimeError(f"{type(self).__name__}.predict before reset(env)")
        k = min(self._step, self.plan.size - 1)
        self._step += 1
        return clip_action(self.plan[k], self._env.x0_bounds).reshape(1), state


class MPCOracle(Policy):
    """Receding-horizon CEM on the exact simulator: a short-horizon probe of fast block motions.

    At every step it copies the env's true state, searches the next ``horizon`` steps' actuator
    motions (each step a fraction u in [-1, 1] of the distance the actuator covers in a step, so the
    search space holds every feasible fast motion, vibration-rate oscillations included, which the
    long-horizon :class:`CEMOracle`'s knots cannot express), plays the first command and repeats,
    warm-starting from the previous plan. Two candidates are always in the population: the previous
    plan shifted by a step, and "go to the best constant position and stay" (the best-fixed command,
    searched at the reset), so its short-horizon return is never below holding that course.

    Budget (default): per control step 3 generations of 32 rollouts of 30 steps (2880 beam steps,
    90 batch steps): about 15 ms per step, 6 s per 400-step episode on one core.

    Parameters
    ----------
    horizon : int, optional
        Steps looked ahead (>= 1).
    population, elite, iterations : int, optional
        The CEM of each step.
    seed : int, optional
        Seed of the sampler.
    name : str, optional
        The name it is reported under.

    Raises
    ------
    ValueError
        ``horizon`` < 1, ``population`` < 4, or not 2 <= ``elite`` < ``population``.
    """

    needs_env = True

    def __init__(
        self,
        horizon: int = 30,
        population: int = 32,
        elite: int = 6,
        iterations: int = 3,
        seed: int = 0,
        name: str = "oracle-mpc",
    ) -> None:
        if int(horizon) != horizon or horizon < 1:
            raise ValueError(f"horizon must be an integer >= 1, got {horizon!r}")
        if int(population) != population or population < 4 or not 2 <= elite < population:
            raise ValueError(f"need population >= 4 and 2 <= elite < population, got {population}, {elite}")
        self.horizon = int(horizon)
        self.population = int(population)
        self.elite = int(elite)
        self.iterations = int(iterations)
        self.seed = int(seed)
        self.name = name
        self.home: float | None = None
        self._env = None
        self._look: Lookahead | None = None
        self._mean: NDArray[np.float64] | None = None
        self._rng = np.random.default_rng(seed)

    def reset(self, env: gym.Env | None = None) -> None:
        from beam_agents.baselines.fixed import BestFixedPolicy

        inner = self._require_env(env)
        if inner is not self._env:
            self._env = inner
            self._look = Lookahead(inner, self.population)
        best = BestFixedPolicy()
        best.bind(inner)
        self.home, _ = best.search(inner.get_state())
        self._mean = np.zeros(self.horizon)
        self._rng = np.random.default_rng(self.seed)

    def predict(
        self,
        observation: NDArray[np.float32],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        if self._env is None or self._look is None or self._mean is None:
            raise RuntimeError(f"{type(self).__name__}.predict before reset(env)")
        look, cfg = self._look, self._env.config
        env_state = self._env.get_state()
        h = max(1, min(self.horizon, cfg.n_steps - int(env_state["batch"]["steps"][0])))
        reach = cfg.actuator_speed * cfg.dt
        lo, hi = cfg.x0_bounds
        mean, std = self._mean[:h].copy(), np.full(h, 0.7)
        best_u, best_r, best_first = None, -np.inf, 0.0
        for _ in range(self.iterations):
            u = np.clip(mean + std * self._rng.standard_normal((self.population, h)), -1.0, 1.0)
            u[0] = mean if best_u is None else best_u
            look.load(env_state)
            total = np.zeros(self.population)
            first = np.empty(self.population)
            for k in range(h):
                cmd = np.clip(look.x0 + u[:, k] * reach, lo, hi)
                cmd[1] = self.home  # the "go to the best constant position" candidate
                if k == 0:
                    first[:] = cmd
                look.step(cmd)
                total += look.reward()
            order = np.argsort(total)[::-1]
            i = int(order[0])
            if total[i] > best_r:
                best_r, best_u, best_first = float(total[i]), u[i].copy(), float(first[i])
            elite = u[order[: self.elite]]
            mean = 0.3 * mean + 0.7 * elite.mean(axis=0)
            std = 0.3 * std + 0.7 * elite.std(axis=0) + 0.05
        assert best_u is not None
        shifted = np.concatenate([best_u[1:], best_u[-1:]])
        self._mean = np.pad(shifted, (0, self.horizon - shifted.size), mode="edge")
        return clip_action(best_first, cfg.x0_bounds).reshape(1), state


# the class's name before it matched its command-line name (oracle-mpc); goes in 0.3.0
__getattr__, _ = moved_names(__name__, {"RecedingHorizonOracle": f"{__name__}:MPCOracle"})
