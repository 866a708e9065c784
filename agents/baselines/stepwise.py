"""The paper's stepwise optimizer (Eqs 67-70 and the algorithm after Eq 93): the baseline.

The functional ``J(x0) = int_0^T F dt`` (Eq 67) has an integrand with no ``x0_dot`` in it: the tip
objective ``F = y(l)^2`` (Eq 68) or the whole-beam objective ``F = int_0^l y^2 dx`` (Eq 69). Its
Euler-Lagrange equation (Eq 70) therefore collapses to ``dF/dx0 = 0`` at every instant, and the paper
solves it step by step (algorithm 1-3 after Eq 93): with the state at the end of step j - 1 as the
initial condition, choose the x0 of step j that makes F at the end of step j smallest, "by varying x0
through its range using the finite difference gradient method", and repeat until T.

Here "its range" is the set of positions the actuator can reach in one control step (the env's
actuator speed and acceleration limits; the paper's procedure has no actuator, which is
``actuator_speed`` large), and F at the end of the step is computed with the env's exact solver:
the optimizer copies the env's state (``env.unwrapped.get_state()``) into a
:class:`~beam_agents.base.Lookahead` batch and steps the candidates there, exactly as the env will.

Two searches over the reachable interval ``[x_min, x_max]``:

* ``method="robust"`` (the default): F on a coarse grid of commands spanning the interval (one
  batch step; its end points are the saturated commands, full speed toward either bound, which is
  how an acceleration-limited actuator reaches the ends of the interval), then a bounded Brent
  search (``scipy.optimize.minimize_scalar``) on the bracket around the grid's best point; the
  better of the two is taken. The current command is kept unless a grid point is strictly better
  (ties happen where every candidate leaves the block in the same cell of the x0 grid).
* ``method="gradient"``: the paper's finite-difference gradient search from the current x0:
  central differences with step ``fd_step``, a projected step downhill with backtracking, until the
  step or the gradient vanishes. It stalls (see ``stats``) where F is flat on the scale of the
  difference step, which on the env's tabulated x0 grid (cells of l / 1000) is every step with
  ``fd_step`` below half a cell (``"flat"``), and at local minima of F inside the reach, where no
  backtracked step decreases F (``"stationary"``). ``benchmarks/headroom.py`` reports how often and
  at what cost in F.

The optimizer is myopic by construction (it minimizes F one step ahead), which is the point of
the benchmark: see ``benchmarks/results/headroom.md``.
"""

from __future__ import annotations

from collections import Counter
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize_scalar

from beam_agents.base import Lookahead, Policy, clip_action

__all__ = ["OBJECTIVES", "SEARCHES", "StepwiseOptimizer"]

OBJECTIVES = ("tip", "beam", "vibration")
SEARCHES = ("robust", "gradient")


class StepwiseOptimizer(Policy):
    """At each step, the reachable x0 that minimizes F at the end of the step (Eqs 67-70).

    Parameters
    ----------
    objective : str or None, optional
        ``None`` (the default: the env's own objective, its per-step form), ``"tip"`` (Eq 68,
        y(l)^2), ``"beam"`` (Eq 69, the integral of y^2 over the beam) or ``"vibration"``
        ((y(l) - y_qs)^2: the tip's deviation from its quasi-static equilibrium, see
        :data:`beam_env.envs.base.OBJECTIVES`).
    method : str, optional
        ``"robust"`` (coarse grid + bounded Brent, the default) or ``"gradient"`` (the paper's
        finite-difference gradient search).
    n_grid : int, optional
        Points of the robust search's coarse grid (>= 3).
    xtol : float or None, optional
        Position tolerance of both searches, m (None: a quarter of the env's x0 grid cell).
    fd_step : float or None, optional
        The gradient search's difference step, m (None: 1e-4 m, a "small" step on a 1 m beam).
    max_iter : int, optional
        Iterations of the gradient search per control step.
    name : str, optional
        The name it is reported under.

    Attributes
    ----------
    stats : collections.Counter
        How the gradient search ended each step (``"flat"``: zero difference quotient,
        ``"stationary"``: no downhill step longer than ``xtol``, ``"max-iter"``) and the robust
        search's winner (``"grid"``, ``"brent"``).
    evaluations : int
        Total number of F evaluations (candidate steps) so far.

    Raises
    ------
    ValueError
        An unknown ``objective`` or ``method``, ``n_grid`` < 3, or ``fd_step`` <= 0.
    """

    needs_env = True

    def __init__(
        self,
        objective: str | None = None,
        method: str = "robust",
        n_grid: int = 9,
        xtol: float | None = None,
        fd_step: float | None = None,
        max_iter: int = 20,
        name: str = "baseline",
    ) -> None:
        if objective is not None and objective not in OBJECTIVES:
            raise ValueError(f"objective must be None or one of {OBJECTIVES}, got {objective!r}")
        if method not in SEARCHES:
            raise ValueError(f"method must be one of {SEARCHES}, got {method!r}")
        if int(n_grid) != n_grid or n_grid < 3:
            raise ValueError(f"n_grid must be an integer >= 3, got {n_grid!r}")
        self.objective = objective
        self.method = method
        self.n_grid = int(n_grid)
        self.xtol = xtol
        self.fd_step = 1e-4 if fd_step is None else float(fd_step)
        if not self.fd_step > 0:
            raise ValueError(f"fd_step must be > 0, got {fd_step!r}")
        self.max_iter = int(max_iter)
        self.name = name
        self.stats: Counter[str] = Counter()
        self.evaluations = 0
        self._env = None
        self._looks: dict[int, Lookahead] = {}

    # ------------------------------------------------------------------ episode
    def reset(self, env: gym.Env | None = None) -> None:
        inner = self._require_env(env)
        if inner is not self._env:
            self._env = inner
            self._looks = {}

    def _look(self, k: int) -> Lookahead:
        if k not in self._looks:
            self._looks[k] = Lookahead(self._env, k)
        return self._looks[k]

    def predict(
        self,
        observation: NDArray[np.float32],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        if self._env is None:
            raise RuntimeError(f"{type(self).__name__}.predict before reset(env)")
        x0, _ = self.choose()
        return clip_action(x0, self._env.x0_bounds).reshape(1), state

    # ------------------------------------------------------------------ the search
    def evaluate(self, env_state: dict[str, Any], x0_commands: NDArray[np.float64]) -> NDArray[np.float64]:
        """F at the end of one step from ``env_state`` for each x0 command (m).

        Parameters
        ----------
        env_state : dict
            A saved ``env.unwrapped.get_state()``.
        x0_commands : ndarray or float
            The candidate x0 commands, m.

        Returns
        -------
        ndarray
            F of each candidate (the objective's value at the end of the step).
        """
        cmds = np.atleast_1d(np.asarray(x0_commands, dtype=np.float64))
        look = self._look(cmds.size)
        look.load(env_state)
        look.step(cmds)
        self.evaluations += cmds.size
        objective = self.objective or self._env.config.objective
        if objective == "tip":
            return look.tip**2
        if objective == "vibration":
            return look.tip_vibration**2
        return look.beam_objective()

    def reach(self, env_state: dict[str, Any]) -> tuple[float, float]:
        """The interval of x0 the actuator can reach in one step from ``env_state``, m."""
        look = self._look(2)
        look.load(env_state)
        look.step(np.array(self._env.x0_bounds))
        return float(look.x0[0]), float(look.x0[1])

    def choose(
        self, env_state: dict[str, Any] | None = None, method: str | None = None
    ) -> tuple[float, float]:
        """The x0 command (m) for the next step and its F, from the env's (or a saved) state.

        Parameters
        ----------
        env_state : dict or None, optional
            A saved ``env.unwrapped.get_state()`` (default: the env's current state).
        method : str or None, optional
            ``"robust"`` or ``"gradient"`` (default: the optimizer's ``method``).

        Returns
        -------
        tuple of float
            The command, m, and its F.

        Raises
        ------
        RuntimeError
            Before :meth:`reset` was given the env.
        """
        if self._env is None:
            raise RuntimeError(f"{type(self).__name__}.choose before reset(env)")
        if env_state is None:
            env_state = self._env.get_state()
        method = self.method if method is None else method
        lo, hi = self.reach(env_state)
        x_now = float(env_state["batch"]["x0"][0])
        if hi - lo <= 0.0:
            return x_now, float(self.evaluate(env_state, np.array([x_now]))[0])
        if method == "robust":
            return self._robust(env_state, lo, hi)
        return self._gradient(env_state, lo, hi, min(max(x_now, lo), hi))

    def _tol(self) -> float:
        if self.xtol is not None:
            return float(self.xtol)
        return 0.25 * self._look(1).batch.table.spacing

    def _robust(self, env_state: dict[str, Any], lo: float, hi: float) -> tuple[float, float]:
        # the grid spans the reachable interval; its end points are the saturated commands (the
        # bounds: "as fast as the actuator goes"), which is what reaches lo and hi exactly also when
        # the actuator's acceleration is limited (a command at lo itself would brake toward it)
        grid = np.linspace(lo, hi, self.n_grid)
        cmds = grid.copy()
        cmds[0], cmds[-1] = self._env.x0_bounds
        f = self.evaluate(env_state, cmds)
        i = int(np.argmin(f))
        best_x, best_f = float(cmds[i]), float(f[i])
        x_now = float(env_state["batch"]["x0_command"][0])
        f_hold = float(self.evaluate(env_state, np.array([x_now]))[0])
        if best_f >= f_hold:
            # no grid point is better than keeping the current command (ties happen where every
            # candidate leaves the block in the same cell of the x0 grid, e.g. an actuator starting
            # from rest with limited acceleration, or at a bound): keep it
            self.stats["hold"] += 1
            return x_now, f_hold
        a, b = float(grid[max(i - 1, 0)]), float(grid[min(i + 1, grid.size - 1)])
        res = minimize_scalar(
            lambda x: float(self.evaluate(env_state, np.array([x]))[0]),
            bounds=(a, b),
            method="bounded",
            options={"xatol": self._tol()},
        )
        if float(res.fun) < best_f:
            self.stats["brent"] += 1
            return float(res.x), float(res.fun)
        self.stats["grid"] += 1
        return best_x, best_f

    def _gradient(self, env_state: dict[str, Any], lo: float, hi: float, x: float) -> tuple[float, float]:
        h = self.fd_step
        tol = self._tol()
        fx = float(self.evaluate(env_state, np.array([x]))[0])
        reason = "max-iter"
        for _ in range(self.max_iter):
            xm, xp = max(x - h, lo), min(x + h, hi)
            fm, fp = self.evaluate(env_state, np.array([xm, xp]))
            g = (fp - fm) / (xp - xm) if xp > xm else 0.0
            if g == 0.0:
                reason = "flat"
                break
            # projected step downhill: start with a step that reaches across the interval, halve
            step = (hi - lo) / abs(g)
            found = False
            while True:
                xn = min(max(x - step * g, lo), hi)
                if abs(xn - x) < tol:
                    break
                fn = float(self.evaluate(env_state, np.array([xn]))[0])
                if fn < fx:
                    found = True
                    break
                step *= 0.5
            if not found:
                reason = "stationary"
                break
            x, fx = xn, fn
        self.stats[reason] += 1
        return x, fx
