"""Replay of an environment episode's support / block path on the continuous FEM.

The environments step the exact modal solver with x0 held fixed inside each solver step (the
paper's quasistatic procedure, Eqs 90-93) and score the tip (Eq 67-68) or its vibration about the
quasi-static equilibrium. :func:`replay_on_fem` runs the same episode on the independent
finite-element model of :mod:`beam_env.physics.reference.fem`, where the pin (Eq 19) or the block
(Eqs 71-72) moves *continuously*, so that an objective computed by the env can be checked against a
solver that shares none of its approximations.

The path
--------
The env's speed-limited actuator moves at constant speed inside each control step, so x0(t) is the
piecewise-linear function through ``(times[i], x0_knots[i])`` and x0_dot is piecewise constant. The
beam is at rest in static equilibrium at ``times[0]`` (the env scenario's
``initial_shape="static-equilibrium"``) and the support / block is at rest before ``times[0]``.

x0_ddot at the knots
--------------------
x0_dot jumps at every knot (and at ``times[0]`` if the first segment moves), so x0_ddot holds Dirac
impulses ``(v_i - v_{i-1}) delta(t - t_i)``. Three treatments (``x0_ddot=``):

* ``"impulse"`` (default): the exact limit of a corner rounded over ``tau -> 0``, applied as a jump
  of the velocity at the knot. Support: the pin's velocity constraint ``y_t(x0) + x0_dot y_x(x0) = 0``
  (the time derivative of Eq 19 on the moving pin) changes with x0_dot; the impulsive reaction at
  the pin is the mass-orthogonal projection of the velocity onto the new constraint (Carnot).
  Block with ``moving_mass``: integrating the material-derivative term ``x0_ddot G d`` across the
  impulse gives ``M dv = -(v_i - v_{i-1}) G d``, ``G = int_block m_b N^T N'``: the generalized
  transverse momentum ``M v + x0_dot G d`` (the block's share being ``int_block m_b N^T (y_t + x0_dot
  y_x)``, the material velocity) is continuous. Between knots x0_ddot = 0.
* ``"ramp"``: every corner of the path is rounded over ``ramp_time`` tau (centred on the knot: the
  mean of the linear path over ``[t - tau/2, t + tau/2]``, so the path is unchanged outside the
  corners, C^1 and inside the knots' range; the start from rest at ``times[0]`` is a one-sided ramp
  over ``[t_0, t_0 + tau]`` that joins the linear path), with the finite x0_ddot of the ramps.
  Converges to ``"impulse"`` as tau -> 0 (``benchmarks/fem_replay_convergence.py``); needs
  ``dt << tau``.
* ``"drop"``: x0_ddot = 0 everywhere, no jump. For the block with ``moving_mass`` this drops the
  impulse above; for the support the velocity constraint is then enforced with the new speed only
  at the end of the first step after the knot (what :meth:`BeamFEM.simulate_moving` does with a
  kinked path). Without ``moving_mass`` the block model does not use x0_ddot and all three agree.

Time integration and damping
----------------------------
The integrator is the one of :meth:`BeamFEM.simulate_moving` (Newmark average acceleration /
generalized-alpha, the pin enforced by a bordered solve and a velocity projection at every step,
the block's mass at its current position), restated here with the loads evaluated in one
vectorized call and with three changes that make it several times faster (measured in the
benchmark):

* the modal damping matrix ``C(x0) = M Phi diag(2 zeta omega) Phi^T M`` is tabulated on a uniform
  grid of x0 (``damping_grid``, default 1 mm, computed lazily where the path goes and cached across
  calls) and interpolated linearly; ``damping_grid=None`` recomputes it at every step's x0, as
  ``simulate_moving`` does;
* the block's matrices are integrated exactly (6-point Gauss) on the one or two elements it covers
  instead of over the whole mesh;
* the effective stiffness is inverted once and reused while nothing in it changes (a parked
  support or block).

Where the speed-dependent terms jump (the knots, with the support, ``coriolis`` or ``moving_mass``;
the ramps' ends; payload events) the step is restarted from the consistent acceleration. The
uniform mesh does not follow x0 (``conforming=False``).

Quasi-static deflection
-----------------------
``y_qs(t)`` is the FEM's own static tip deflection (``K d = f``, the pin as a Lagrange multiplier)
at x0(t) and the current payload under the loads at t: ``-mu (a + x theta_ddot)`` with
``a = g cos(theta) + a_B^t`` (Eq 16, Eq 72) and, with ``coriolis``, the block load
``-2 m_b theta_dot x0_dot`` (x0_dot the speed of the step that ends at t, 0 at ``times[0]``, as the
env does). The centrifugal softening is not part of y_qs (as in the env). ``y_vib = y_tip - y_qs``.
Using the FEM's own static solution keeps the FEM's discretization error out of y_vib. For the
block it is the exact static deflection (``modes.static_deflection``) to round-off on any mesh
(Hermite cubics are nodally exact for any load); for the support it is exact where the pin is a
node and converges with the mesh elsewhere.

Threads: the matrices are small (2 n_elements dofs); a multi-threaded BLAS makes each call slower.
Run with ``OMP_NUM_THREADS=1`` (the benchmark does).
"""

from __future__ import annotations

import math
import time as _time
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg as sla
from numpy.typing import ArrayLike, NDArray

from ..modes import x0_limits
from ..params import BeamParams
from .fem import BeamFEM

__all__ = ["FemReplay", "X0_DDOT_TREATMENTS", "replay_on_fem"]

X0_DDOT_TREATMENTS = ("impulse", "ramp", "drop")
_KINDS = ("support", "mass")
_GX, _GW = np.polynomial.legendre.leggauss(6)
_GX = 0.5 * (_GX + 1.0)  # on [0, 1]
_GW = 0.5 * _GW
_ENGINES: OrderedDict[tuple, _Engine] = OrderedDict()
_MAX_ENGINES = 4
_MAX_DAMPING_ENTRIES = 1200


# ----------------------------------------------------------------------------- result
@dataclass
class FemReplay:
    """Result of :func:`replay_on_fem` at the output times.

    Attributes
    ----------
    t : ndarray (n,)
        Output times (s).
    x0, x0_dot : ndarray (n,)
        Support / block position (m) of the path the FEM was driven with, and the speed of the
        piecewise-linear path (m/s; at a knot the speed of the step that ends there, 0 at
        ``times[0]``; also with ``x0_ddot="ramp"``), which y_qs's Coriolis load uses.
    y_tip : ndarray (n,)
        FEM tip deflection y(l, t) (m).
    y_qs : ndarray (n,)
        The FEM's static tip deflection under the loads at t (m), see the module docstring.
    y_vib : ndarray (n,)
        ``y_tip - y_qs`` (m).
    tip_velocity : ndarray (n,)
        FEM tip velocity (m/s).
    tip_mass : ndarray (n,)
        Payload at each output (kg); an output at an event's time has the payload before it.
    settings : dict
        The numerical settings of the run (n_elements, dt, x0_ddot, ramp_time, damping_grid,
        rho_inf, options) and ``n_steps``, ``wall_time_s`` and ``cpu_time_s`` (process CPU time).
    """

    t: NDArray[np.float64]
    x0: NDArray[np.float64]
    x0_dot: NDArray[np.float64]
    y_tip: NDArray[np.float64]
    y_qs: NDArray[np.float64]
    y_vib: NDArray[np.float64]
    tip_velocity: NDArray[np.float64]
    tip_mass: NDArray[np.float64]
    settings: dict[str, Any] = field(default_factory=dict)

    @property
    def tip(self) -> NDArray[np.float64]:
        """Alias of ``y_tip`` (the env's ``tip`` naming)."""
        return self.y_tip

    @property
    def tip_static(self) -> NDArray[np.float64]:
        """Alias of ``y_qs`` (the env's ``tip_static`` naming)."""
        return self.y_qs

    def objectives(self, y_ref: float, t_start: float | None = None) -> dict[str, float]:
        """The env-style objectives summed over the outputs after ``t_start``.

        ``"tip"``: ``sum (y_tip / y_ref)^2`` (Eq 67 with Eq 68's integrand, per output); ``"vibration"``:
        ``sum (y_vib / y_ref)^2``. With the default outputs (the control-step knots) this is minus
        the env's undiscounted return of the ``"tip"`` / ``"vibration"`` objective without effort.

        Parameters
        ----------
        y_ref : float
            Reference deflection (m, > 0), the env's ``y_ref``.
        t_start : float, optional
            Only outputs with ``t > t_start`` count (default ``t[0]``: every output but the initial
            state, as the env rewards each step's end).
        """
        y_ref = float(y_ref)
        if not (math.isfinite(y_ref) and y_ref > 0.0):
            raise ValueError(f"y_ref must be a positive finite number, got {y_ref!r}")
        t0 = float(self.t[0]) if t_start is None else float(t_start)
        sel = self.t > t0
        return {
            "tip": float(np.sum((self.y_tip[sel] / y_ref) ** 2)),
            "vibration": float(np.sum((self.y_vib[sel] / y_ref) ** 2)),
        }


# ----------------------------------------------------------------------------- the FEM data
class _Engine:
    """FEM matrices of one (params, kind, mesh), the block's local matrices and a damping table."""

    def __init__(self, params: BeamParams, kind: str, n_elements: int) -> None:
        self.params = params
        self.kind = kind
        self.fem = BeamFEM(params, kind, x0=0.5 * params.length, n_elements=n_elements, conforming=False)
        f = self.fem
        self.n = f.n_dof
        self.tip = f.tip_dof
        self.nodes = f.nodes
        self.K = f.stiffness_matrix
        self.M0 = f._M0
        self.ba0 = f._ba0
        self.bt0 = f._bt0
        self.cho = sla.cho_factor(self.K)
        e_tip = np.zeros(self.n)
        e_tip[self.tip] = 1.0
        self.kt = sla.cho_solve(self.cho, e_tip)  # tip row of K^-1 (K symmetric)
        self.zeta = params.damping_ratio
        if kind == "support":
            self.minv = np.linalg.inv(self.M0)
            self.kinv_ba0 = sla.cho_solve(self.cho, self.ba0)
            self.kinv_bt0 = sla.cho_solve(self.cho, self.bt0)
            self.valid = (1e-9 * params.length, params.length)
        else:
            half = 0.5 * params.block_length
            self.valid = (half, params.length - half)
        self._damping: dict[float, NDArray[np.float64]] = {}

    # ------------------------------------------------------------------ block (model 2)
    def block(self, x0: float, convective: bool) -> tuple[int, int, dict[str, NDArray[np.float64]]]:
        """Block matrices on the free dofs ``s:e`` (exact Gauss quadrature over the covered parts).

        Returns ``(s, e, {"M", "ba", "bt"[, "G", "H"]})`` with ``M = int_block m_b N^T N``,
        ``ba = -int_block m_b N^T``, ``bt = -int_block m_b x N^T``, ``G = int_block m_b N^T N'``,
        ``H = int_block m_b N^T N''`` restricted to the dofs the block touches.
        """
        p = self.params
        mb, half = p.block_mass_per_length, 0.5 * p.block_length
        a, b = x0 - half, x0 + half
        nodes = self.nodes
        ne = nodes.size - 1
        ea = min(max(int(np.searchsorted(nodes, a, side="right")) - 1, 0), ne - 1)
        eb = min(max(int(np.searchsorted(nodes, b, side="left")) - 1, ea), ne - 1)
        xs, es = [], []
        ws = []
        for e in range(ea, eb + 1):
            lo, hi = max(a, nodes[e]), min(b, nodes[e + 1])
            if hi > lo:
                xs.append(lo + (hi - lo) * _GX)
                ws.append((hi - lo) * _GW)
                es.append(np.full(_GX.size, e))
        x = np.concatenate(xs)
        w = np.concatenate(ws) * mb
        el = np.concatenate(es)
        h = nodes[el + 1] - nodes[el]
        xi = (x - nodes[el]) / h
        xi2, xi3 = xi * xi, xi * xi * xi
        size = 2 * (eb - ea) + 4
        col = 2 * (el - ea)
        rows = np.arange(x.size)

        def place(vals: tuple) -> NDArray[np.float64]:
            out = np.zeros((x.size, size))
            for k, v in enumerate(vals):
                out[rows, col + k] = v
            return out

        n0 = place((1 - 3 * xi2 + 2 * xi3, h * (xi - 2 * xi2 + xi3), 3 * xi2 - 2 * xi3, h * (xi3 - xi2)))
        wn = w[:, None] * n0
        mats = {"M": wn.T @ n0, "ba": -wn.sum(axis=0), "bt": -(x[:, None] * wn).sum(axis=0)}
        if convective:
            n1 = place(
                ((6 * xi2 - 6 * xi) / h, 1 - 4 * xi + 3 * xi2, (6 * xi - 6 * xi2) / h, 3 * xi2 - 2 * xi)
            )
            n2 = place(((12 * xi - 6) / h**2, (6 * xi - 4) / h, (6 - 12 * xi) / h**2, (6 * xi - 2) / h))
            mats["G"] = wn.T @ n1
            mats["H"] = wn.T @ n2
        s = 2 * ea - 2  # full numbering 2 ea .. 2 eb + 3; clamp dofs 0, 1 removed
        if s < 0:
            mats = {k: (v[2:, 2:] if v.ndim == 2 else v[2:]) for k, v in mats.items()}
            s = 0
            size -= 2
        return s, s + size, mats

    # ------------------------------------------------------------------ damping
    def _damping_at(self, x: float) -> NDArray[np.float64]:
        c = self._damping.get(x)
        if c is None:
            if len(self._damping) >= _MAX_DAMPING_ENTRIES:
                self._damping.clear()
            omega, phi = self.fem._modes(x)
            mphi = self.fem.system(x)[0] @ phi
            c = self._damping[x] = (mphi * (2.0 * self.zeta * omega)) @ mphi.T
        return c

    def damping(self, x0: float, grid: float | None) -> NDArray[np.float64] | None:
        """``C(x0)``: exact (``grid=None``) or linearly interpolated between grid points ``k grid``."""
        if self.zeta == 0.0:
            return None
        if grid is None:
            return self._damping_at(x0)
        lo, hi = self.valid
        k = math.floor(x0 / grid)
        xa, xb = k * grid, (k + 1) * grid
        if xa < lo:
            xa = lo if self.kind == "mass" else x0
        if xb > hi:
            xb = hi if self.kind == "mass" else x0
        if xb <= xa or x0 <= xa:
            return self._damping_at(xa)
        if x0 >= xb:
            return self._damping_at(xb)
        wgt = (x0 - xa) / (xb - xa)
        ca = self._damping_at(xa)
        return ca + wgt * (self._damping_at(xb) - ca)

    # ------------------------------------------------------------------ statics
    def static_tip(self, x0: float, accel: float, theta_ddot: float, coriolis_load: float) -> float:
        """The FEM's static tip deflection at ``x0`` (the pin as a Lagrange multiplier)."""
        if self.kind == "mass":
            s, e, blk = self.block(x0, False)
            f = accel * self.ba0 + theta_ddot * self.bt0
            f[s:e] += accel * blk["ba"] + theta_ddot * blk["bt"] + coriolis_load * blk["ba"]
            return float(self.kt @ f)
        n = self.fem.shape_vector(x0)
        u = accel * self.kinv_ba0 + theta_ddot * self.kinv_bt0
        kn = sla.cho_solve(self.cho, n)
        return float(u[self.tip] - kn[self.tip] * (n @ u) / (n @ kn))

    def static_vector(self, x0: float, accel: float, theta_ddot: float) -> NDArray[np.float64]:
        """Nodal vector of the static deflection (no Coriolis load: the block is at rest)."""
        f = accel * self.ba0 + theta_ddot * self.bt0
        if self.kind == "mass":
            s, e, blk = self.block(x0, False)
            f[s:e] += accel * blk["ba"] + theta_ddot * blk["bt"]
            return sla.cho_solve(self.cho, f)
        n = self.fem.shape_vector(x0)
        u, kn = sla.cho_solve(self.cho, f), sla.cho_solve(self.cho, n)
        return u - kn * ((n @ u) / (n @ kn))


def _engine(params: BeamParams, kind: str, n_elements: int) -> _Engine:
    key = (params, kind, n_elements)
    eng = _ENGINES.get(key)
    if eng is None:
        eng = _Engine(params, kind, n_elements)
        _ENGINES[key] = eng
        while len(_ENGINES) > _MAX_ENGINES:
            _ENGINES.popitem(last=False)
    else:
        _ENGINES.move_to_end(key)
    return eng


# ----------------------------------------------------------------------------- validation
def _array(name: str, value: ArrayLike) -> NDArray[np.float64]:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a 1-D array of numbers, got {value!r}") from exc
    if arr.ndim != 1:
        raise ValueError(f"{name} must be 1-D, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr


def _positive(name: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ValueError(f"{name} must be a positive number, got {value!r}")
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return v


# ----------------------------------------------------------------------------- the path
class _Path:
    """x0(t), x0_dot(t), x0_ddot on steps: piecewise linear, or with ramps (module docstring).

    Ramps: at every interior knot the corner is rounded symmetrically, ``x0 = (1 / tau)
    int_{t - tau/2}^{t + tau/2} x_lin(s) ds`` (exactly the linear path outside
    ``[t_i - tau/2, t_i + tau/2]``, speed linear in t inside); at ``times[0]`` the start from rest
    is the one-sided ramp ``x0 = x_0 + v_1 tau (2 s^2 - s^3)``, ``s = (t - t_0) / tau``, which joins
    the linear path with its speed at ``t_0 + tau``.
    """

    def __init__(self, times: NDArray[np.float64], x: NDArray[np.float64], ramp: float | None) -> None:
        self.times, self.x, self.ramp = times, x, ramp
        self.v = np.diff(x) / np.diff(times)
        if ramp is not None:
            # x_lin extended linearly past the last knot; F = its integral from times[0]
            self.te = np.concatenate([times, [times[-1] + ramp]])
            self.xe = np.concatenate([x, [x[-1] + self.v[-1] * ramp]])
            seg = 0.5 * (self.xe[1:] + self.xe[:-1]) * np.diff(self.te)
            self.F = np.concatenate([[0.0], np.cumsum(seg)])

    def breakpoints(self) -> NDArray[np.float64]:
        """Times where x0_ddot jumps besides the knots (ramp ends)."""
        if self.ramp is None:
            return np.empty(0)
        h = 0.5 * self.ramp
        inner = self.times[1:-1]
        return np.concatenate([[self.times[0] + self.ramp], inner - h, inner + h])

    def _lin(self, t: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.interp(t, self.te, self.xe)

    def _integral(self, t: NDArray[np.float64]) -> NDArray[np.float64]:
        i = np.clip(np.searchsorted(self.te, t, side="right") - 1, 0, self.te.size - 2)
        return self.F[i] + 0.5 * (self.xe[i] + self._lin(t)) * (t - self.te[i])

    def _speed(self, t: NDArray[np.float64]) -> NDArray[np.float64]:
        """Piecewise-constant speed at t (right-continuous, the last speed past the end)."""
        i = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, self.v.size - 1)
        return self.v[i]

    def on_steps(
        self, t_end: NDArray[np.float64], t_mid: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """x0 and x0_dot at each step's end (left limit) and x0_ddot at each step's middle."""
        if self.ramp is None:
            seg = np.clip(np.searchsorted(self.times, t_mid, side="right") - 1, 0, self.v.size - 1)
            return np.interp(t_end, self.times, self.x), self.v[seg], np.zeros(t_end.size)
        tau, h = self.ramp, 0.5 * self.ramp
        x0 = (self._integral(t_end + h) - self._integral(t_end - h)) / tau
        x0d = (self._lin(t_end + h) - self._lin(t_end - h)) / tau
        x0dd = (self._speed(t_mid + h) - self._speed(t_mid - h)) / tau
        first = t_mid < self.times[0] + tau  # the start from rest
        if np.any(first):
            v1, t0 = self.v[0], self.times[0]
            se, sm = (t_end[first] - t0) / tau, (t_mid[first] - t0) / tau
            x0[first] = self.x[0] + v1 * tau * (2 * se**2 - se**3)
            x0d[first] = v1 * (4 * se - 3 * se**2)
            x0dd[first] = v1 * (4 - 6 * sm) / tau
        return x0, x0d, x0dd


# ----------------------------------------------------------------------------- the replay
def replay_on_fem(
    params: BeamParams,
    kind: str,
    arm: Any,
    times: ArrayLike,
    x0_knots: ArrayLike,
    *,
    coriolis: bool = False,
    moving_mass: bool = False,
    centrifugal: bool = False,
    n_elements: int = 24,
    dt: float = 1e-4,
    payload_events: Sequence[tuple[float, float]] = (),
    t_out: ArrayLike | None = None,
    x0_ddot: str = "impulse",
    ramp_time: float = 1e-3,
    damping_grid: float | None = 1e-3,
    rho_inf: float = 1.0,
) -> FemReplay:
    """Replay a support / block path x0(t) on the continuous FEM and return tip and vibration.

    The beam (Eqs 14-21 for the support, Eqs 71-78 for the block) carries the body load of Eq 16,
    ``-mu(x) (g cos(theta) + a_B^t + x theta_ddot)`` with the arm's motion, and the payload at the
    tip; the support / block follows the piecewise-linear path through the knots continuously (no
    quasistatic hold, unlike Eqs 90-93). See the module docstring for the path, the x0_ddot
    treatments, the integrator and y_qs.

    Parameters
    ----------
    params : BeamParams
        Physical data, the episode's (initial) payload in ``tip_mass``.
    kind : {"support", "mass"}
        Model 1 (pin at x0) or model 2 (block centred at x0).
    arm : ArmMotion
        Anything with ``state(t) -> (theta, theta_dot, theta_ddot, a_B_t)`` vectorized over t
        (:class:`beam_env.physics.linkage.ArmMotion`).
    times : array_like (n,)
        Strictly increasing knot times (s), at least two; the simulation runs from ``times[0]`` to
        ``times[-1]``. The env's control-step ends (5 ms apart).
    x0_knots : array_like (n,)
        x0 at the knots (m), inside the model's limits (``x0_limits``).
    coriolis, moving_mass : bool
        Block options (model 2 only, conventions.md): the load ``-2 m_b theta_dot x0_dot`` on the
        block; the material derivative of the block's transverse motion.
    centrifugal : bool
        The ``mu theta_dot^2 y`` term (stiffness ``K - theta_dot^2 M``).
    n_elements : int
        Hermite elements of the uniform mesh (>= 2).
    dt : float
        Largest time step (s); every interval between knots, outputs and events is split evenly.
    payload_events : sequence of (time, tip_mass)
        At each time (strictly inside ``(times[0], times[-1])``, increasing) the payload becomes
        ``tip_mass`` (kg); nodal displacement and velocity are kept.
    t_out : array_like, optional
        Increasing output times in ``[times[0], times[-1]]`` (default ``times``).
    x0_ddot : {"impulse", "ramp", "drop"}
        Treatment of the speed jumps at the knots (module docstring).
    ramp_time : float
        tau of ``x0_ddot="ramp"`` (s), at most 2/3 of the shortest knot interval.
    damping_grid : float or None
        Spacing (m) of the x0 grid on which the modal damping matrix is tabulated and interpolated;
        None: exact at every step (slow).
    rho_inf : float
        Generalized-alpha spectral radius at infinite frequency; 1 (default) is the trapezoidal rule.

    Returns
    -------
    FemReplay
        ``y_tip``, ``y_qs``, ``y_vib``, ``x0`` ... at the output times; ``objectives(y_ref)``.

    Raises
    ------
    ValueError
        Naming the parameter: unknown kind, non-increasing or mismatched times / x0_knots, x0
        outside the model's limits, coriolis or moving_mass with the support, bad settings, t_out
        or payload_events out of range.
    """
    t_wall, t_cpu = _time.perf_counter(), _time.process_time()
    # ------------------------------------------------------------------ validation
    if not isinstance(params, BeamParams):
        raise ValueError(f"params must be a BeamParams, got {type(params).__name__}")
    if kind not in _KINDS:
        raise ValueError(f"kind must be one of {_KINDS}, got {kind!r}")
    support = kind == "support"
    if support and coriolis:
        raise ValueError("coriolis applies to kind='mass' only (the block's Coriolis load)")
    if support and moving_mass:
        raise ValueError("moving_mass applies to kind='mass' only")
    if not callable(getattr(arm, "state", None)):
        raise ValueError(f"arm must have a state(t) method (an ArmMotion), got {arm!r}")
    times = _array("times", times)
    x_k = _array("x0_knots", x0_knots)
    if times.size < 2:
        raise ValueError(f"times must hold at least two knots, got {times.size}")
    if np.any(np.diff(times) <= 0.0):
        raise ValueError("times must be strictly increasing")
    if x_k.size != times.size:
        raise ValueError(f"x0_knots has {x_k.size} entries but times has {times.size}")
    lo, hi = x0_limits(params, kind)
    tol = 1e-12 * params.length
    bad = (x_k <= lo) | (x_k >= hi) if support else (x_k < lo - tol) | (x_k > hi + tol)
    if np.any(bad):
        rule = f"0 < x0 < {hi!r}" if support else f"{lo!r} <= x0 <= {hi!r}"
        raise ValueError(f"x0_knots must satisfy {rule} (model limits), got {x_k[bad][:3]!r}")
    if not support:
        x_k = np.clip(x_k, lo, hi)
    if isinstance(n_elements, bool) or int(n_elements) != n_elements or n_elements < 2:
        raise ValueError(f"n_elements must be an integer >= 2, got {n_elements!r}")
    n_elements = int(n_elements)
    dt = _positive("dt", dt)
    if x0_ddot not in X0_DDOT_TREATMENTS:
        raise ValueError(f"x0_ddot must be one of {X0_DDOT_TREATMENTS}, got {x0_ddot!r}")
    ramp: float | None = None
    if x0_ddot == "ramp":
        ramp = _positive("ramp_time", ramp_time)
        if ramp > 2.0 / 3.0 * float(np.min(np.diff(times))) * (1 + 1e-9):
            raise ValueError(f"ramp_time={ramp!r} exceeds 2/3 of the shortest knot interval")
    if damping_grid is not None:
        damping_grid = _positive("damping_grid", damping_grid)
    if not 0.0 <= float(rho_inf) <= 1.0:
        raise ValueError(f"rho_inf must be in [0, 1], got {rho_inf!r}")
    t0, t1 = float(times[0]), float(times[-1])
    eps_t = 1e-12 * max(1.0, abs(t1))
    t_out = times.copy() if t_out is None else _array("t_out", t_out)
    if t_out.size < 1 or np.any(np.diff(t_out) <= 0.0):
        raise ValueError("t_out must be a non-empty, strictly increasing array")
    if t_out[0] < t0 - eps_t or t_out[-1] > t1 + eps_t:
        raise ValueError(f"t_out must lie in [times[0], times[-1]] = [{t0!r}, {t1!r}]")
    events: list[tuple[float, float]] = []
    for item in payload_events:
        try:
            te, mp = (float(v) for v in item)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"payload_events entries must be (time, tip_mass), got {item!r}") from exc
        if not (t0 + eps_t < te < t1 - eps_t):
            raise ValueError(f"payload_events time {te!r} must lie strictly inside ({t0!r}, {t1!r})")
        if not (math.isfinite(mp) and mp >= 0.0):
            raise ValueError(f"payload_events tip_mass must be finite and >= 0, got {mp!r}")
        if events and te <= events[-1][0]:
            raise ValueError("payload_events times must be strictly increasing")
        events.append((te, mp))

    # ------------------------------------------------------------------ the step grid
    speed_terms = support or coriolis or moving_mass
    path = _Path(times, x_k, ramp)
    marks = [times, t_out, np.array([e[0] for e in events]), path.breakpoints()]
    pts = np.unique(np.concatenate(marks))
    pts = pts[(pts >= t0 - eps_t) & (pts <= t1 + eps_t)]
    keep = np.concatenate([[True], np.diff(pts) > eps_t])
    pts = pts[keep]
    pts[0], pts[-1] = t0, t1
    spans = np.diff(pts)
    n_sub = np.maximum(1, np.ceil(spans / dt - 1e-9).astype(int))
    n_steps = int(n_sub.sum())
    first = np.concatenate([[0], np.cumsum(n_sub)])
    local = np.arange(n_steps) - np.repeat(first[:-1], n_sub)
    h_all = np.repeat(spans / n_sub, n_sub)
    t_end = np.repeat(pts[:-1], n_sub) + h_all * (local + 1)
    last = first[1:] - 1  # step index that ends at pts[i + 1]
    t_end[last] = pts[1:]
    t_mid = t_end - 0.5 * h_all

    def step_of(tt: NDArray[np.float64]) -> NDArray[np.int64]:
        """Step index ending at each time of tt (-1: the initial time)."""
        j = np.searchsorted(pts, np.asarray(tt, dtype=float) - eps_t)  # tt are marks of pts
        return np.where(j == 0, -1, last[np.clip(j - 1, 0, last.size - 1)])

    out_step = step_of(t_out)
    knot_step = set(step_of(times[1:-1]).tolist())  # the speed jumps after these steps
    restart_step: set[int] = set()
    if speed_terms and not (support and x0_ddot == "drop"):
        restart_step |= knot_step
    if ramp is not None and speed_terms:
        ends = path.breakpoints()
        restart_step |= set(step_of(ends[ends < t1 - eps_t]).tolist())
    event_step = {
        int(s): mp for s, (_, mp) in zip(step_of(np.array([e[0] for e in events])), events, strict=True)
    }

    # ------------------------------------------------------------------ path and loads
    x0_s, x0d_s, x0dd_s = path.on_steps(t_end, t_mid)
    if not support:
        x0_s = np.clip(x0_s, lo, hi)
    if x0_ddot == "drop":
        x0dd_s = np.zeros(n_steps)
    t_all = np.concatenate([[t0], t_end])
    arm_state = arm.state(t_all)
    theta, thd_all, tdd_all, a_bt = (np.asarray(v, dtype=float) for v in arm_state)
    acc_all = params.gravity * np.cos(theta) + a_bt
    # step k uses index k + 1 of the *_all arrays; index 0 is t0
    first_speed = float(x0d_s[0]) if ramp is None else 0.0
    first_x0dd = float(x0dd_s[0])

    # ------------------------------------------------------------------ integrator constants
    am, af = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0), rho_inf / (rho_inf + 1.0)
    gam, bet = 0.5 - am + af, 0.25 * (1.0 - am + af) ** 2

    eng = _engine(params, kind, n_elements)
    K = eng.K
    n_dof = eng.n

    def system(x0: float, x0d: float, x0dd: float, acc_v: float, tdd: float, thd: float) -> tuple:
        """(M, C, Kt, f, extra) at one instant; extra: support (n, n1, n2), block local data."""
        C = eng.damping(x0, damping_grid)
        if support:
            M = eng.M0
            f = acc_v * eng.ba0 + tdd * eng.bt0
            Kt = K - thd * thd * M if centrifugal else K
            fem = eng.fem
            extra = (
                fem.shape_vector(x0),
                fem.shape_vector(x0, 1),
                fem.shape_vector(x0, 2, side=1 if x0d >= 0 else -1),
            )
            return M, C, Kt, f, extra
        s, e, blk = eng.block(x0, moving_mass)
        M = eng.M0.copy()
        M[s:e, s:e] += blk["M"]
        f = acc_v * eng.ba0 + tdd * eng.bt0
        f[s:e] += acc_v * blk["ba"] + tdd * blk["bt"]
        if coriolis:
            f[s:e] += (2.0 * thd * x0d) * blk["ba"]
        Kt = K - thd * thd * M if centrifugal else K
        if moving_mass:
            Kt = Kt.copy()
            Kt[s:e, s:e] += x0dd * blk["G"] + x0d * x0d * blk["H"]
            C = np.zeros((n_dof, n_dof)) if C is None else C.copy()
            C[s:e, s:e] += 2.0 * x0d * blk["G"]
        return M, C, Kt, f, (s, e, blk)

    def true_accel(sysm: tuple, x0d: float, x0dd: float, d: NDArray, v: NDArray) -> NDArray:
        M, C, Kt, f, extra = sysm
        r = f - Kt @ d
        if C is not None:
            r = r - C @ v
        if not support:
            return np.linalg.solve(M, r)
        n, n1, n2 = extra
        minv = eng.minv
        mr, mn = minv @ r, minv @ n
        c = -(2.0 * x0d * (n1 @ v) + (x0d * x0d * n2 + x0dd * n1) @ d)
        return mr - mn * ((n @ mr - c) / (n @ mn))

    def project_v(sysm: tuple, x0d: float, d: NDArray, v: NDArray) -> NDArray:
        n, n1, _ = sysm[4]
        mn = eng.minv @ n
        g = n @ v + x0d * (n1 @ d)
        return v - mn * (g / (n @ mn))

    def knot_jump(x0: float, dv: float, d: NDArray, v: NDArray, sysm: tuple, x0d: float) -> NDArray:
        """The velocity right after a speed jump dv (x0_ddot = dv delta), module docstring."""
        if support:
            return project_v(sysm, x0d, d, v)
        if moving_mass and dv != 0.0:
            s, e, blk = sysm[4]
            g = np.zeros(n_dof)
            g[s:e] = blk["G"] @ d[s:e]
            return v - dv * np.linalg.solve(sysm[0], g)
        return v

    # ------------------------------------------------------------------ initial state
    x0_init = float(x_k[0])
    d = eng.static_vector(x0_init, float(acc_all[0]), float(tdd_all[0]))
    v = np.zeros(n_dof)
    n_out = t_out.size
    out_d = np.empty((n_out, n_dof))
    out_v = np.empty((n_out, n_dof))
    out_mass = np.empty(n_out)
    cur_mass = params.tip_mass
    for j in np.flatnonzero(out_step == -1):
        out_d[j], out_v[j], out_mass[j] = d, v, cur_mass
    sys0 = system(x0_init, first_speed, first_x0dd, float(acc_all[0]), float(tdd_all[0]), float(thd_all[0]))
    if x0_ddot == "impulse" or (support and x0_ddot == "drop"):
        v = knot_jump(x0_init, first_speed, d, v, sys0, first_speed)
    acc = true_accel(sys0, first_speed, first_x0dd, d, v)
    aux = acc.copy()

    # ------------------------------------------------------------------ time loop
    out_of_step: dict[int, list[int]] = {}
    for j, s in enumerate(out_step.tolist()):
        if s >= 0:
            out_of_step.setdefault(int(s), []).append(j)
    kinv_key: tuple | None = None
    kinv: NDArray | None = None
    h_prev = -1.0
    cm = cc = 0.0
    x0_list, x0d_list, x0dd_list = x0_s.tolist(), x0d_s.tolist(), x0dd_s.tolist()
    acc_list, tdd_list, thd_list = acc_all.tolist(), tdd_all.tolist(), thd_all.tolist()
    h_list = h_all.tolist()
    for k in range(n_steps):
        h = h_list[k]
        if h != h_prev:
            cm, cc = (1.0 - am) / ((1.0 - af) * h * h * bet), gam / (h * bet)
            h_prev = h
        x0, x0d, x0dd = x0_list[k], x0d_list[k], x0dd_list[k]
        thd = thd_list[k + 1]
        sys1 = system(x0, x0d, x0dd, acc_list[k + 1], tdd_list[k + 1], thd)
        M1, C1, K1, f1, extra = sys1
        dhat = d + h * v + (h * h * (0.5 - bet)) * aux
        vhat = v + (h * (1.0 - gam)) * aux
        rhs = f1 + M1 @ (cm * dhat - (am * aux - af * acc) / (1.0 - af))
        if C1 is not None:
            rhs = rhs - C1 @ (vhat - cc * dhat)
        key = (
            id(eng),
            h,
            x0,
            x0d if moving_mass else 0.0,
            x0dd if moving_mass else 0.0,
            thd if centrifugal else 0.0,
        )
        if key != kinv_key:
            keff = cm * M1 + K1
            if C1 is not None:
                keff = keff + cc * C1
            kinv_key = key
            kinv = None
            kinv_pending = keff
        if support:
            n = extra[0]
            if kinv is None:
                sol = np.linalg.solve(kinv_pending, np.column_stack([rhs, n]))
                if k + 1 < n_steps and x0_list[k + 1] == x0:  # parked: keep the inverse
                    kinv = np.linalg.inv(kinv_pending)
            else:
                sol = kinv @ np.column_stack([rhs, n])
            u, wv = sol[:, 0], sol[:, 1]
            d1 = u - wv * ((n @ u) / (n @ wv))
        else:
            if kinv is None:
                d1 = np.linalg.solve(kinv_pending, rhs)
                if k + 1 < n_steps and x0_list[k + 1] == x0:
                    kinv = np.linalg.inv(kinv_pending)
            else:
                d1 = kinv @ rhs
        v1 = vhat + cc * (d1 - dhat)
        if support:
            v1 = project_v(sys1, x0d, d1, v1)
            acc1 = true_accel(sys1, x0d, x0dd, d1, v1)
            aux = ((1.0 - af) * acc1 + af * acc - am * aux) / (1.0 - am)
        else:
            aux1 = (d1 - dhat) / (h * h * bet)
            acc1 = ((1.0 - am) * aux1 + am * aux - af * acc) / (1.0 - af)
            aux = aux1
        d, v, acc = d1, v1, acc1
        for j in out_of_step.get(k, ()):
            out_d[j], out_v[j], out_mass[j] = d, v, cur_mass
        if k + 1 >= n_steps:
            break
        ev = k in event_step
        if ev:
            cur_mass = event_step[k]
            eng = _engine(params.replace(tip_mass=cur_mass), kind, n_elements)
            kinv_key, kinv = None, None
        if ev or k in restart_step:
            xd_n, xdd_n = x0d_list[k + 1], x0dd_list[k + 1]
            sysr = system(x0, xd_n, xdd_n, acc_list[k + 1], tdd_list[k + 1], thd)
            if k in knot_step and (x0_ddot == "impulse"):
                v = knot_jump(x0, xd_n - x0d, d, v, sysr, xd_n)
            elif support:
                v = project_v(sysr, xd_n, d, v)
            acc = true_accel(sysr, xd_n, xdd_n, d, v)
            aux = acc.copy()

    # ------------------------------------------------------------------ outputs
    x0_out = np.interp(t_out, times, x_k) if ramp is None else np.empty(n_out)
    x0d_out = np.empty(n_out)
    acc_out = np.empty(n_out)
    tdd_out = np.empty(n_out)
    thd_out = np.empty(n_out)
    seg_out = np.clip(np.searchsorted(times, t_out, side="left") - 1, 0, times.size - 2)
    for j, s in enumerate(out_step.tolist()):
        # the speed of the control step that ends at t (the env's convention), also with ramps
        x0d_out[j] = 0.0 if s < 0 else path.v[seg_out[j]]
        if ramp is not None:
            x0_out[j] = x0_init if s < 0 else x0_s[s]
        acc_out[j], tdd_out[j], thd_out[j] = acc_all[s + 1], tdd_all[s + 1], thd_all[s + 1]
    y_qs = np.empty(n_out)
    for j in range(n_out):
        e = _engine(params.replace(tip_mass=float(out_mass[j])), kind, n_elements)
        cor = 2.0 * thd_out[j] * x0d_out[j] if coriolis else 0.0
        y_qs[j] = e.static_tip(float(x0_out[j]), float(acc_out[j]), float(tdd_out[j]), cor)
    tip = eng.tip
    y_tip = out_d[:, tip].copy()
    settings = {
        "kind": kind,
        "n_elements": n_elements,
        "dt": dt,
        "x0_ddot": x0_ddot,
        "ramp_time": ramp,
        "damping_grid": damping_grid,
        "rho_inf": float(rho_inf),
        "coriolis": bool(coriolis),
        "moving_mass": bool(moving_mass),
        "centrifugal": bool(centrifugal),
        "n_steps": n_steps,
        "wall_time_s": _time.perf_counter() - t_wall,
        "cpu_time_s": _time.process_time() - t_cpu,
    }
    return FemReplay(
        t=t_out.copy(),
        x0=x0_out,
        x0_dot=x0d_out,
        y_tip=y_tip,
        y_qs=y_qs,
        y_vib=y_tip - y_qs,
        tip_velocity=out_v[:, tip].copy(),
        tip_mass=out_mass,
        settings=settings,
    )
