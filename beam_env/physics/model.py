"""``BeamModel``: the exact quasistatic solver of both models of the paper, at any x0.

One step (Eqs 90-93) holds x0 fixed, takes the state at the end of the previous step as the
initial condition, and propagates the modal coordinates exactly (:mod:`.modal_step`). When x0
changes between steps the state is projected onto the modes of the new x0:

* velocity: the mass-orthogonal projection, i.e. the velocity left by an impulsive constraint
  (Carnot); in the truncated basis ``qdot_new = P qdot_old`` with ``P = <phi_new, phi_old>_M``;
* displacement: the same mass-orthogonal projection ``q_new = P q_old``. This is what the paper's
  Laplace solution does to an initial shape that violates the new boundary condition (the
  transform expands the initial condition on the new modes), it keeps both halves of the state in
  one consistent space, and for model 1 its result satisfies the new constraint ``y(x0) = 0``.

The energy that a projection changes is returned with every step. The deflection is recovered
with the static (mode-acceleration) correction: ``y = sum phi_k q_k + R(x; accel, theta_ddot)``
where R is the part of the exact static deflection that the retained modes miss, so the
quasi-static response carries no modal truncation error.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import modal_step
from .modes import (
    ModeSet,
    _check_kind,
    mass_inner_product,
    modes_at,
    natural_frequencies,
    static_deflection,
    static_deflection_parts,
    validate_x0,
    x0_limits,
)
from .params import BeamParams, PhysicsOptions  # PhysicsOptions: re-exported, its old home

__all__ = ["BeamModel", "BeamState", "Excitation", "PhysicsOptions", "StepInfo"]

ArrayFn = Callable[[NDArray[np.float64]], NDArray[np.float64]]


def _const(value: float) -> ArrayFn:
    return lambda t: np.full(np.shape(t), float(value))


@dataclass(frozen=True)
class Excitation:
    """The rigid-body motion that loads the beam, as functions of time (vectorized over t).

    Attributes
    ----------
    accel : callable
        ``g cos(theta(t)) + a_B^t(t)``, m/s^2 (Eq 16).
    theta_ddot : callable
        Angular acceleration of the arm, rad/s^2.
    theta_dot : callable
        Angular velocity, rad/s (used by the centrifugal and Coriolis options only).
    theta : callable
        Arm angle, rad (for reporting).
    """

    accel: ArrayFn
    theta_ddot: ArrayFn = field(default_factory=lambda: _const(0.0))
    theta_dot: ArrayFn = field(default_factory=lambda: _const(0.0))
    theta: ArrayFn = field(default_factory=lambda: _const(0.0))

    @classmethod
    def constant(cls, accel: float = 9.81, theta_ddot: float = 0.0, theta_dot: float = 0.0) -> Excitation:
        """Loads that do not change with time.

        Parameters
        ----------
        accel : float, optional
            ``g cos(theta) + a_B^t``, m/s^2.
        theta_ddot : float, optional
            Angular acceleration of the arm, rad/s^2.
        theta_dot : float, optional
            Angular velocity, rad/s.

        Returns
        -------
        Excitation
        """
        return cls(_const(accel), _const(theta_ddot), _const(theta_dot))

    @classmethod
    def from_arm(cls, arm: Any, gravity: float) -> Excitation:
        """From an arm motion.

        Parameters
        ----------
        arm : object
            An arm motion with ``body_accel(t, gravity)``, ``theta_ddot``, ``theta_dot``, ``theta``.
        gravity : float
            Passed to ``arm.body_accel``, m/s^2.
        """
        return cls(
            lambda t: arm.body_accel(t, gravity),
            arm.theta_ddot,
            arm.theta_dot,
            arm.theta,
        )


@dataclass
class BeamState:
    """Everything that changes from step to step (a small, copyable object).

    Attributes
    ----------
    t : float
        Time, s.
    x0 : float
        Support or block position, m.
    q : ndarray, shape (n,)
        Modal displacements, m sqrt(kg).
    qdot : ndarray, shape (n,)
        Modal velocities.
    """

    t: float
    x0: float
    q: NDArray[np.float64]
    qdot: NDArray[np.float64]

    def copy(self) -> BeamState:
        """A copy that shares no array with this state."""
        return BeamState(self.t, self.x0, self.q.copy(), self.qdot.copy())


@dataclass(frozen=True)
class StepInfo:
    """What one step reports.

    Attributes
    ----------
    tip_deflection : float
        y(l) at the end of the step, m (with the static correction).
    energy : float
        Modal energy at the end of the step, J.
    projection_energy_change : float
        Energy after minus before the projection onto the new x0, J.
    """

    tip_deflection: float
    energy: float
    projection_energy_change: float


class BeamModel:
    """Exact analytic solver of model 1 (``kind="support"``) or model 2 (``kind="mass"``).

    Parameters
    ----------
    params : BeamParams
        The physical parameters.
    kind : {"support", "mass"}
        ``"support"`` (movable pin support, Eqs 14-21) or ``"mass"`` (sliding block, Eqs 71-78).
    n_modes : int, optional
        Modes kept in the time step (the frequencies themselves are exact for any n).
    options : PhysicsOptions, optional
        Optional physics the paper drops (:class:`PhysicsOptions`).

    Raises
    ------
    ValueError
        If ``params`` is not a :class:`BeamParams`, ``kind`` is unknown, ``n_modes`` is not a
        positive integer, or the Coriolis or moving-mass option is asked of model 1.

    Examples
    --------
    >>> from beam_env.physics import BeamParams, BeamModel
    >>> bm = BeamModel(BeamParams.paper(), kind="support")
    >>> bm.natural_frequencies(0.5, 3).shape
    (3,)
    """

    def __init__(
        self,
        params: BeamParams,
        kind: str = "support",
        n_modes: int = 8,
        options: PhysicsOptions | None = None,
    ) -> None:
        if not isinstance(params, BeamParams):
            raise ValueError(f"params must be a BeamParams, got {type(params).__name__}")
        self.params = params
        self.kind = _check_kind(kind)
        if int(n_modes) != n_modes or n_modes < 1:
            raise ValueError(f"n_modes must be a positive integer, got {n_modes!r}")
        self.n_modes = int(n_modes)
        self.options = options or PhysicsOptions()
        if self.kind == "support" and (self.options.coriolis or self.options.moving_mass):
            raise ValueError("options coriolis and moving_mass apply to kind='mass' only")
        self._modes = lru_cache(maxsize=4096)(self._compute_modes)
        self._step_matrices = lru_cache(maxsize=4096)(self._compute_step_matrices)

    # ------------------------------------------------------------------ static queries
    @property
    def x0_limits(self) -> tuple[float, float]:
        """Range of x0, m (open at both ends for the support, closed for the block)."""
        return x0_limits(self.params, self.kind)

    def natural_frequencies(self, x0: float, n: int | None = None) -> NDArray[np.float64]:
        """The n lowest natural frequencies at x0, rad/s, ascending, exact (Wittrick-Williams).

        Parameters
        ----------
        x0 : float
            Support or block position, m.
        n : int or None, optional
            Number of frequencies; None: ``n_modes``.

        Returns
        -------
        ndarray, shape (n,)
        """
        return natural_frequencies(self.params, self.kind, x0, self.n_modes if n is None else n)

    def static_deflection(
        self, x0: float, x: ArrayLike, accel: float = 9.81, theta_ddot: float = 0.0
    ) -> NDArray[np.float64]:
        """Deflection (m) at x under the body loads of Eq 16 / Eq 71 with ``g cos(theta) + a_B^t = accel``.

        A positive accel gives a negative deflection, as in Eq 99.

        Parameters
        ----------
        x0 : float
            Support or block position, m.
        x : array_like
            Points along the beam, m.
        accel : float, optional
            ``g cos(theta) + a_B^t``, m/s^2.
        theta_ddot : float, optional
            Angular acceleration of the arm, rad/s^2.

        Returns
        -------
        ndarray
            The deflection at ``x``, m.
        """
        return static_deflection(self.params, self.kind, x0, x, accel, theta_ddot)

    def modes(self, x0: float) -> ModeSet:
        """Exact mass-normalized modes at x0 (cached).

        Parameters
        ----------
        x0 : float
            Support or block position, m.

        Returns
        -------
        ModeSet
        """
        return self._modes(float(validate_x0(self.params, self.kind, x0))).modes

    def _compute_modes(self, x0: float) -> _ModeData:
        ms = modes_at(self.params, self.kind, x0, self.n_modes)
        length = self.params.length
        gamma = ms.participation()[0]
        tip = ms.tip()[0]
        unit = static_deflection_parts(self.params, self.kind, x0, np.array([length]))[:, 0]  # (2,)
        residual = unit + tip @ (gamma / ms.omega[0, :, None] ** 2)
        data = _ModeData(ms, ms.omega[0], tip, gamma, residual, ms.block_participation()[0])
        if self.options.moving_mass:
            gm, hm = ms.block_matrices()
            data = replace(data, block_first=gm[0], block_second=hm[0])
        return data

    def _compute_step_matrices(self, x0: float, dt: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        return modal_step.oscillator_step(self._modes(x0).omega, self.params.damping_ratio, dt)

    # ------------------------------------------------------------------ states
    def initial_state(
        self,
        x0: float,
        shape: ArrayFn | str | None = "payload-static",
        velocity: ArrayFn | None = None,
        t: float = 0.0,
    ) -> BeamState:
        """A state at x0 from an initial shape f1(x) and velocity f2(x) (Eqs 22-23, 77-78).

        The functions are expanded on the modes in the mass inner product (payload included).

        Parameters
        ----------
        x0 : float
            Support or block position, m.
        shape : callable, str or None, optional
            A callable f1(x) (m), ``"payload-static"`` for Eq 99 made admissible (the static
            deflection under the payload's weight alone, with the support or block in place; for
            model 2 this is exactly Eq 99), or None / ``"rest"`` for the undeformed beam.
        velocity : callable or None, optional
            A callable f2(x) (m/s) or None for rest (Eq 100).
        t : float, optional
            Starting time, s.

        Returns
        -------
        BeamState

        Raises
        ------
        ValueError
            If ``x0`` is out of range, ``shape`` is an unknown string, or a function returns
            non-finite values.
        """
        data = self._modes(float(validate_x0(self.params, self.kind, x0)))
        n = self.n_modes
        if isinstance(shape, str):
            if shape == "payload-static":
                g, params, kind = self.params.gravity, self.params, self.kind

                def shape_fn(x: NDArray[np.float64]) -> NDArray[np.float64]:
                    return static_deflection_parts(params, kind, x0, x, payload_only=True)[0] * g

            elif shape == "rest":
                shape_fn = None  # type: ignore[assignment]
            else:
                raise ValueError(f"shape must be a callable, 'payload-static' or 'rest', got {shape!r}")
        else:
            shape_fn = shape
        q = self._project_function(data.modes, shape_fn) if shape_fn is not None else np.zeros(n)
        qdot = self._project_function(data.modes, velocity) if velocity is not None else np.zeros(n)
        return BeamState(float(t), float(x0), q, qdot)

    def _project_function(self, ms: ModeSet, fn: ArrayFn) -> NDArray[np.float64]:
        x, w, phi = ms.quadrature()
        values = np.asarray(fn(x[0]), dtype=float)
        tip_value = float(np.asarray(fn(np.array([self.params.length])), dtype=float).ravel()[0])
        if not np.all(np.isfinite(values)) or not np.isfinite(tip_value):
            raise ValueError("the initial shape or velocity function returned non-finite values")
        return np.einsum("q,qn->n", w[0] * values, phi[0]) + self.params.tip_mass * tip_value * ms.tip()[0]

    def energy(self, state: BeamState) -> float:
        """Modal energy ``sum (qdot^2 + omega^2 q^2) / 2``, J (kinetic + strain of the kept modes).

        Parameters
        ----------
        state : BeamState

        Returns
        -------
        float
        """
        omega = self._modes(state.x0).omega
        return float(0.5 * np.sum(state.qdot**2 + (omega * state.q) ** 2))

    def tip_deflection(self, state: BeamState, excitation: Excitation) -> float:
        """y(l) at the state's time, m, with the static (mode-acceleration) correction.

        Parameters
        ----------
        state : BeamState
        excitation : Excitation
            The loads.

        Returns
        -------
        float
        """
        data = self._modes(state.x0)
        t = np.array([state.t])
        loads = np.array([excitation.accel(t)[0], excitation.theta_ddot(t)[0]])
        return float(data.tip @ state.q + data.residual @ loads)

    def deflection(self, state: BeamState, x: ArrayLike, excitation: Excitation) -> NDArray[np.float64]:
        """y(x) at the state's time, m, with the static correction.

        Parameters
        ----------
        state : BeamState
        x : array_like
            Points along the beam, m.
        excitation : Excitation
            The loads.

        Returns
        -------
        ndarray
        """
        data = self._modes(state.x0)
        x = np.atleast_1d(np.asarray(x, dtype=float))
        t = np.array([state.t])
        accel, theta_ddot = float(excitation.accel(t)[0]), float(excitation.theta_ddot(t)[0])
        phi = data.modes.shape(x)[0]
        static = static_deflection(self.params, self.kind, state.x0, x, accel, theta_ddot)
        q_static = -(data.gamma @ np.array([accel, theta_ddot])) / data.omega**2
        return phi @ state.q + static - phi @ q_static

    # ------------------------------------------------------------------ stepping
    def project(self, state: BeamState, x0: float) -> tuple[BeamState, float]:
        """Project a state onto the modes at a new x0.

        Parameters
        ----------
        state : BeamState
            The state to project (not modified).
        x0 : float
            The new support or block position, m.

        Returns
        -------
        state : BeamState
            The new state.
        energy_change : float
            The energy change, J.
        """
        x0 = float(validate_x0(self.params, self.kind, x0))
        if x0 == state.x0:
            return state.copy(), 0.0
        old, new = self._modes(state.x0), self._modes(x0)
        p = mass_inner_product(new.modes, old.modes)[0]
        out = BeamState(state.t, x0, p @ state.q, p @ state.qdot)
        return out, self.energy(out) - self.energy(state)

    def step(
        self,
        state: BeamState,
        dt: float,
        excitation: Excitation,
        x0: float | None = None,
        x0_dot: float = 0.0,
        x0_ddot: float = 0.0,
    ) -> tuple[BeamState, StepInfo]:
        """Advance the state by dt with the support or block at x0 (held fixed inside the step).

        Parameters
        ----------
        state : BeamState
            The state at the start of the step (not modified).
        dt : float
            Step, s (> 0).
        excitation : Excitation
            The loads.
        x0 : float or None, optional
            Position for this step, m; None keeps the state's. A change projects the state first.
        x0_dot, x0_ddot : float, optional
            The actuator's velocity and acceleration in this step (only used by the Coriolis and
            moving-mass options of model 2).

        Returns
        -------
        state : BeamState
            The state at t + dt.
        info : StepInfo

        Raises
        ------
        ValueError
            If ``dt`` is not a finite number > 0, or the centrifugal term destabilizes the beam.
        """
        if not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be a finite number > 0, got {dt!r}")
        de = 0.0
        if x0 is not None:
            state, de = self.project(state, x0)
        data = self._modes(state.x0)
        nodes = state.t + dt * modal_step.lobatto_nodes()
        loads = np.stack([excitation.accel(nodes), excitation.theta_ddot(nodes)])  # (2, p+1)
        force = -(data.gamma @ loads)  # (n, p+1)
        opts = self.options
        theta_dot = excitation.theta_dot(nodes) if (opts.centrifugal or opts.coriolis) else None
        if opts.coriolis:
            force = force - np.outer(data.block_gamma, 2.0 * theta_dot * x0_dot)
        omega2 = data.omega**2
        if opts.centrifugal:
            omega2 = omega2 - float(theta_dot[len(nodes) // 2]) ** 2
            if np.any(omega2 <= 0):
                raise ValueError(
                    "theta_dot exceeds the fundamental frequency: the centrifugal term destabilizes"
                )
        zeta = self.params.damping_ratio
        if opts.moving_mass and (x0_dot != 0.0 or x0_ddot != 0.0):
            stiffness = np.diag(omega2) + x0_ddot * data.block_first + x0_dot**2 * data.block_second
            damping = np.diag(2.0 * zeta * data.omega) + 2.0 * x0_dot * data.block_first
            q, qdot = modal_step.coupled_step(state.q, state.qdot, stiffness, damping, dt, force)
        else:
            if opts.centrifugal:
                omega_eff = np.sqrt(omega2)
                phi, g = modal_step.oscillator_step(omega_eff, zeta * data.omega / omega_eff, dt)
            else:
                phi, g = self._step_matrices(state.x0, float(dt))
            q, qdot = modal_step.propagate(state.q, state.qdot, phi, g, force)
        new = BeamState(state.t + dt, state.x0, q, qdot)
        info = StepInfo(self.tip_deflection(new, excitation), self.energy(new), de)
        return new, info

    def simulate(
        self,
        state: BeamState,
        dt: float,
        n_steps: int,
        excitation: Excitation,
        x0_path: Callable[[float], float] | None = None,
        x0_dot_path: Callable[[float], float] | None = None,
        x0_ddot_path: Callable[[float], float] | None = None,
    ) -> tuple[BeamState, NDArray[np.float64]]:
        """Run n_steps of the quasistatic procedure.

        Parameters
        ----------
        state : BeamState
            The initial state.
        dt : float
            Step, s.
        n_steps : int
            Number of steps.
        excitation : Excitation
            The loads.
        x0_path : callable or None, optional
            ``x0_path(t)`` gives x0 for the step that starts at t, evaluated at the step's middle
            ``t + dt/2`` (None: fixed).
        x0_dot_path, x0_ddot_path : callable or None, optional
            The actuator's velocity and acceleration there (used by the Coriolis and moving-mass
            options).

        Returns
        -------
        state : BeamState
            The final state.
        tips : ndarray, shape (n_steps,)
            The tip deflection after each step.
        """
        tips = np.empty(int(n_steps))
        for i in range(int(n_steps)):
            mid = state.t + 0.5 * dt
            x0 = None if x0_path is None else x0_path(mid)
            xd = 0.0 if x0_dot_path is None else x0_dot_path(mid)
            xdd = 0.0 if x0_ddot_path is None else x0_ddot_path(mid)
            state, info = self.step(state, dt, excitation, x0=x0, x0_dot=xd, x0_ddot=xdd)
            tips[i] = info.tip_deflection
        return state, tips


@dataclass(frozen=True)
class _ModeData:
    modes: ModeSet
    omega: NDArray[np.float64]
    tip: NDArray[np.float64]
    gamma: NDArray[np.float64]  # (n, 2)
    residual: NDArray[np.float64]  # (2,) tip static correction per unit accel / theta_ddot
    block_gamma: NDArray[np.float64]
    block_first: NDArray[np.float64] | None = None
    block_second: NDArray[np.float64] | None = None
