"""Rigid-body motion of the arm: the four-bar linkage of Eqs 2-13 and prescribed input motions.

Geometry (read from Eqs 2-3 and 10-13; the paper's Figs 1-2 are lost)
---------------------------------------------------------------------
All angles are measured counter-clockwise from the horizontal axis xi of the fixed xi-eta frame
of Eq 11; eta points up, so gravity acts along -eta and its component along the beam's +y axis is
``-g cos(theta)`` (the ``g cos(theta)`` term of Eq 16). The loop of Eqs 2-3,
``l1 e(theta1) + l2 e(theta2) + l4 e(theta) = l3 e(theta3) = p_B`` with ``e(a) = (cos a, sin a)``,
is read as the closed chain

* ``O``: the fixed base pivot, the origin of the xi-eta frame;
* ``l1``: the crank ``O -> J1`` at angle ``theta1`` (driven at ``O``; Eq 94 prescribes it);
* ``l2``: the coupler ``J1 -> J2`` at angle ``theta2``;
* ``l4``: the link ``J2 -> B`` at angle ``theta``; it is rigid with the beam, whose x axis starts at
  ``B`` and points along ``e(theta)`` (Eq 12 resolves ``a_B`` along ``e(theta)`` and its normal);
* ``l3``: ``O -> B`` at angle ``theta3``, the position vector ``p_B`` of the joint B (Eq 10): the
  ground link when ``theta3`` is fixed (Eq 94: ``theta3_dot = 0``), in general an upper arm driven
  at ``O``.

With ``O`` pinned and no link fixed, the chain has four angles and two closure equations: two
degrees of freedom. The independent inputs taken here are ``theta1`` and ``theta3`` (both driven
at the base, the usual parallelogram-arm design), because Eqs 11 and 13 use ``theta3`` and its
derivatives as known and Eq 94 prescribes exactly ``theta1(t)`` and ``theta3_dot = 0``; ``theta2``
and ``theta`` follow from closure. With ``theta3`` fixed this is the ordinary one-degree-of-freedom
four-bar with ground link ``l3``. The paper's Eq 6 solves the same loop the other way round (given
``theta1`` and ``theta2``, with ``theta3`` then following from Eqs 2-3);
:meth:`FourBarLinkage.theta_from_coupler` implements it.

Closure solve
-------------
Eliminating ``theta2`` from Eqs 2-3 (``|l3 e3 - l1 e1 - l4 e(theta)| = l2``) gives an equation of
the form of Eq 4::

    A3 cos(theta) + B3 sin(theta) = C3,
    A3 = l3 cos(theta3) - l1 cos(theta1),  B3 = l3 sin(theta3) - l1 sin(theta1),
    C3 = (A3**2 + B3**2 + l4**2 - l2**2) / (2 l4),

solved as in Eq 6 by ``theta = atan2(B3, A3) - sigma * atan2(sqrt(A3**2 + B3**2 - C3**2), C3)``.
It closes iff ``|C3| <= sqrt(A3**2 + B3**2)`` (the diagonal ``|J1 B|`` lies in
``[|l2 - l4|, l2 + l4]``); otherwise a :class:`ValueError` is raised.

Branches (assembly modes)
-------------------------
``branch = sigma = +1`` puts ``J2`` to the left of the directed diagonal ``J1 -> B``
(``cross(B - J1, J2 - J1) > 0``), ``-1`` to the right. Along a motion that avoids the singular
configurations ``sin(theta2 - theta) = 0`` (coupler and rocker collinear) the branch is constant.

A parallelogram (``l1 == l4`` and ``l2 == l3``, the paper's example) is a change-point linkage:
its two smooth solution curves, the parallelogram ``theta2 = theta3, theta = theta1 - pi`` (Eq 95)
and the crossed (anti-parallelogram) one, meet at ``theta1 = theta3 (mod pi)``, so the side of the
diagonal is not a smooth label there (the parallelogram branch has ``sigma = sign(sin(theta1 -
theta3))``). For a parallelogram, ``branch=+1`` therefore selects the parallelogram curve, exactly
and through the change points, and ``branch=-1`` the crossed curve; both conventions agree where
``sin(theta1 - theta3) > 0`` (the start of the paper's motion, ``theta1(0) = pi``,
``theta3 = pi/2``).

Angles are defined modulo ``2 pi``; ``theta`` is returned as the representative nearest to
``theta1 - pi`` and ``theta2`` as the one nearest to ``theta3``, so the parallelogram branch gives
``theta = theta1 - pi`` exactly and continuously in time.

Derivatives
-----------
``theta_dot`` and ``theta_ddot`` (the paper's Eq 9) are obtained exactly by differentiating the
vector loop twice in time and projecting it on ``e(theta2)`` (which removes ``theta2_dot``,
``theta2_ddot``) and on ``e(theta)``; no finite differences. The acceleration of B is Eq 11 and
its tangential component along the beam's +y axis ``a_B^t`` is Eqs 12-13.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal, NamedTuple, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .params import STANDARD_GRAVITY

__all__ = [
    "Branch",
    "FourBarLinkage",
    "LinkageKinematics",
    "InputMotion",
    "LinearMotion",
    "ConstantMotion",
    "PointToPointMotion",
    "Profile",
    "PROFILES",
    "profile_peaks",
    "ArmMotion",
    "ArmState",
    "PAPER_L1",
    "PAPER_L2",
    "PAPER_THETA3",
]

Branch = Literal[1, -1]
Profile = Literal["quintic", "cycloidal", "trapezoidal", "bang-bang", "s-curve"]
PROFILES: tuple[str, ...] = ("quintic", "cycloidal", "trapezoidal", "bang-bang", "s-curve")

PAPER_L1 = 0.3  # m, l1 = l4 of ArmMotion.paper() (the paper gives only l1 = l4, l2 = l3, Eq 94)
PAPER_L2 = 0.5  # m, l2 = l3 of ArmMotion.paper()
PAPER_THETA3 = 0.5 * math.pi  # rad, fixed ground link O -> B of ArmMotion.paper() (B above O)

_TWO_PI = 2.0 * math.pi
# Relative slack of the closure test |C3| <= R3, for configurations exactly at the boundary
# (e.g. the change points of a parallelogram) that rounding pushes a hair outside it.
_CLOSURE_RTOL = 1e-12

FloatArray = NDArray[np.float64]


def _real(owner: str, name: str, value: object, *, positive: bool = False) -> float:
    """Validate a finite real number (``> 0`` if ``positive``); ValueError naming the field."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{owner}.{name} must be a real number, got {value!r}")
    out = float(value)
    if not math.isfinite(out):
        raise ValueError(f"{owner}.{name} must be finite, got {value!r}")
    if positive and out <= 0.0:
        raise ValueError(f"{owner}.{name} must be > 0, got {value!r}")
    return out


def _check_branch(branch: object) -> int:
    if isinstance(branch, (bool, np.bool_)) or branch not in (1, -1):
        raise ValueError(f"branch must be +1 or -1, got {branch!r}")
    return int(branch)  # type: ignore[call-overload]


def _wrap_near(angle: FloatArray, reference: FloatArray) -> FloatArray:
    """The representative of ``angle`` (mod 2 pi) in ``[reference - pi, reference + pi)``."""
    return reference + np.mod(angle - reference + math.pi, _TWO_PI) - math.pi


def _t(t: ArrayLike) -> FloatArray:
    return np.asarray(t, dtype=np.float64)


def _broadcast(*values: ArrayLike) -> list[FloatArray]:
    return np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in values))


# ====================================================================== four-bar linkage
class LinkageKinematics(NamedTuple):
    """Positions, rates and accelerations of the linkage (arrays of the broadcast input shape).

    Attributes
    ----------
    theta2, theta2_dot, theta2_ddot : ndarray
        Coupler angle (rad) and its first two time derivatives.
    theta, theta_dot, theta_ddot : ndarray
        Beam angle (Eq 6), angular velocity and angular acceleration (Eq 9).
    a_B_xi, a_B_eta : ndarray
        Acceleration of joint B in the fixed xi-eta frame, m/s^2 (Eq 11).
    a_B_n, a_B_t : ndarray
        Its components along the beam axis ``e(theta)`` and along the beam's +y axis (Eqs 12-13).
    """

    theta2: FloatArray
    theta2_dot: FloatArray
    theta2_ddot: FloatArray
    theta: FloatArray
    theta_dot: FloatArray
    theta_ddot: FloatArray
    a_B_xi: FloatArray
    a_B_eta: FloatArray
    a_B_n: FloatArray
    a_B_t: FloatArray


@dataclass(frozen=True)
class FourBarLinkage:
    """Four-bar linkage of Eqs 2-3: crank ``l1``, coupler ``l2``, link ``l3 = O B``, beam link ``l4``.

    See the module docstring for the geometry and the branch convention. The inputs are the crank
    angle ``theta1`` and the angle ``theta3`` of ``O -> B``; ``theta2`` and ``theta`` follow from
    closure.

    Parameters
    ----------
    l1, l2, l3, l4 : float
        Link lengths, m (finite, > 0).

    Raises
    ------
    ValueError
        Naming the field, if a length is not a finite positive real number.
    """

    l1: float
    l2: float
    l3: float
    l4: float

    def __post_init__(self) -> None:
        for name in ("l1", "l2", "l3", "l4"):
            object.__setattr__(self, name, _real("FourBarLinkage", name, getattr(self, name), positive=True))

    @property
    def is_parallelogram(self) -> bool:
        """Whether ``l1 == l4`` and ``l2 == l3`` (to a relative 1e-12): the paper's example (Eq 94)."""
        return math.isclose(self.l1, self.l4, rel_tol=1e-12) and math.isclose(self.l2, self.l3, rel_tol=1e-12)

    # ------------------------------------------------------------------ residual
    def closure_residual(
        self, theta1: ArrayLike, theta2: ArrayLike, theta3: ArrayLike, theta: ArrayLike
    ) -> FloatArray:
        """Residual of the loop equations, Eqs 2-3, left side minus right side.

        Parameters
        ----------
        theta1, theta2, theta3, theta : array_like
            Link angles, rad (broadcast together).

        Returns
        -------
        ndarray
            Shape ``broadcast_shape + (2,)``: the xi and eta components, m.
        """
        a1, a2, a3, a = _broadcast(theta1, theta2, theta3, theta)
        rx = self.l1 * np.cos(a1) + self.l2 * np.cos(a2) + self.l4 * np.cos(a) - self.l3 * np.cos(a3)
        ry = self.l1 * np.sin(a1) + self.l2 * np.sin(a2) + self.l4 * np.sin(a) - self.l3 * np.sin(a3)
        return np.stack([rx, ry], axis=-1)

    # ------------------------------------------------------------------ positions
    def solve(
        self, theta1: ArrayLike, theta3: ArrayLike, *, branch: Branch = 1
    ) -> tuple[FloatArray, FloatArray]:
        """Close the loop (Eqs 2-6) for the coupler angle ``theta2`` and the beam angle ``theta``.

        Parameters
        ----------
        theta1 : array_like
            Crank angle, rad.
        theta3 : array_like
            Angle of ``O -> B`` (the ground link when fixed), rad.
        branch : {1, -1}, optional
            Assembly mode (module docstring). ``+1`` (default) is the paper's branch: for a
            parallelogram it is ``theta2 = theta3``, ``theta = theta1 - pi`` (Eq 95).

        Returns
        -------
        theta2, theta : ndarray
            Broadcast shape of the inputs. ``theta2`` is the representative nearest ``theta3``,
            ``theta`` the one nearest ``theta1 - pi``.

        Raises
        ------
        ValueError
            If the linkage cannot close at some input (``|C3| > sqrt(A3**2 + B3**2)``), or if it
            is indeterminate there (``B`` on ``J1``), or if ``branch`` is not +1 or -1.
        """
        sigma = _check_branch(branch)
        a1, a3 = _broadcast(theta1, theta3)
        ref = a1 - math.pi
        if self.is_parallelogram:
            if sigma == 1:  # the parallelogram curve of Eq 95, exact through the change points
                return a3.copy(), ref.copy()
            # crossed curve: the side of the diagonal opposite to the parallelogram's
            sigma_arr = np.where(np.sin(a1 - a3) >= 0.0, -1.0, 1.0)
        else:
            sigma_arr = np.full(a1.shape, float(sigma))
        A = self.l3 * np.cos(a3) - self.l1 * np.cos(a1)
        B = self.l3 * np.sin(a3) - self.l1 * np.sin(a1)
        R2 = A * A + B * B
        R = np.sqrt(R2)
        C = (R2 + self.l4**2 - self.l2**2) / (2.0 * self.l4)
        scale = self.l1 + self.l2 + self.l3 + self.l4
        self._check_closure(a1, a3, C, R, scale, names=("theta1", "theta3"))
        h = np.sqrt(np.maximum((R - C) * (R + C), 0.0))
        theta = np.arctan2(B, A) - sigma_arr * np.arctan2(h, C)
        theta2 = np.arctan2(B - self.l4 * np.sin(theta), A - self.l4 * np.cos(theta))
        return _wrap_near(theta2, a3), _wrap_near(theta, ref)

    def theta(self, theta1: ArrayLike, theta3: ArrayLike, *, branch: Branch = 1) -> FloatArray:
        """Beam angle ``theta(theta1, theta3)`` (Eqs 2-6).

        Parameters
        ----------
        theta1, theta3, branch
            As :meth:`solve`.

        Returns
        -------
        ndarray
            ``theta`` of :meth:`solve`.
        """
        return self.solve(theta1, theta3, branch=branch)[1]

    def theta_from_coupler(self, theta1: ArrayLike, theta2: ArrayLike, *, branch: Branch = 1) -> FloatArray:
        """The paper's Eq 6: ``theta`` from ``theta1`` and ``theta2`` by Eqs 4-8.

        ``theta = arcsin(C / sqrt(A**2 + B**2)) - atan2(A, B)`` for ``branch=+1`` (Eq 6 as printed,
        with ``A_2`` read as ``A**2`` and ``arctan(A/B)`` as the quadrant-correct ``atan2(A, B)``)
        and ``pi - arcsin(...) - atan2(A, B)`` for ``branch=-1``, the other root of Eq 4. ``A`` and
        ``B`` are Eqs 7-8 and ``C = [l3**2 - l4**2 - l2**2 - l1**2 - 2 l1 l2 cos(theta2 - theta1)]
        / (2 l4)``: Eq 5 with the sign of its prefactor corrected (Eq 5 prints ``-1/(2 l4)``, which
        does not follow from Eqs 2-3). ``theta3`` is not an input: it then follows from Eqs 2-3.
        Here the branch is the sign of the arcsin root, not the assembly mode of :meth:`solve`.

        Parameters
        ----------
        theta1, theta2 : array_like
            Crank and coupler angles, rad.
        branch : {1, -1}, optional
            Root of Eq 4 (see above).

        Returns
        -------
        ndarray
            ``theta``, the representative nearest ``theta1 - pi``.

        Raises
        ------
        ValueError
            If ``|C| > sqrt(A**2 + B**2)`` somewhere (the loop cannot close), or for a bad branch.
        """
        sigma = _check_branch(branch)
        a1, a2 = _broadcast(theta1, theta2)
        A = self.l2 * np.cos(a2) + self.l1 * np.cos(a1)  # Eq 7
        B = self.l2 * np.sin(a2) + self.l1 * np.sin(a1)  # Eq 8
        C = (
            self.l3**2 - self.l4**2 - self.l2**2 - self.l1**2 - 2.0 * self.l1 * self.l2 * np.cos(a2 - a1)
        ) / (2.0 * self.l4)  # Eq 5, sign corrected
        R = np.hypot(A, B)
        scale = self.l1 + self.l2 + self.l3 + self.l4
        self._check_closure(a1, a2, C, R, scale, names=("theta1", "theta2"))
        E = np.clip(C / R, -1.0, 1.0)
        root = np.arcsin(E) if sigma == 1 else math.pi - np.arcsin(E)
        return _wrap_near(root - np.arctan2(A, B), a1 - math.pi)

    def _check_closure(
        self,
        x: FloatArray,
        y: FloatArray,
        C: FloatArray,
        R: FloatArray,
        scale: float,
        names: tuple[str, str],
    ) -> None:
        bad = ~(np.abs(C) <= R * (1.0 + _CLOSURE_RTOL) + _CLOSURE_RTOL * scale)
        degenerate = R <= _CLOSURE_RTOL * scale
        if not (np.any(bad) or np.any(degenerate)):
            return
        if np.any(bad):
            idx = np.unravel_index(int(np.argmax(bad)), bad.shape) if bad.ndim else ()
            why = (
                f"|C| = {float(np.abs(C[idx])):.6g} > sqrt(A^2 + B^2) = {float(R[idx]):.6g}; "
                "the loop of Eqs 2-3 cannot close"
            )
            count = int(np.count_nonzero(bad))
        else:
            idx = np.unravel_index(int(np.argmax(degenerate)), degenerate.shape) if degenerate.ndim else ()
            why = "B coincides with J1 (A = B = 0): theta is indeterminate"
            count = int(np.count_nonzero(degenerate))
        raise ValueError(
            f"{self!r} cannot close at {names[0]}={float(x[idx]):.6g}, {names[1]}={float(y[idx]):.6g}: {why} "
            f"({count} of {max(bad.size, 1)} configuration(s) fail)"
        )

    # ------------------------------------------------------------------ derivatives
    def kinematics(
        self,
        theta1: ArrayLike,
        theta1_dot: ArrayLike,
        theta1_ddot: ArrayLike,
        theta3: ArrayLike,
        theta3_dot: ArrayLike = 0.0,
        theta3_ddot: ArrayLike = 0.0,
        *,
        branch: Branch = 1,
    ) -> LinkageKinematics:
        """Exact angles, rates and accelerations of the linkage and of joint B (Eqs 2-13).

        With ``e_a = e(a)``, ``n_a = (-sin a, cos a)``, the loop of Eqs 2-3 differentiated once,
        ``l1 w1 n1 + l2 w2 n2 + l4 w n = l3 w3 n3``, and projected on ``e(theta2)`` gives::

            theta_dot = [l3 w3 sin(theta2 - theta3) - l1 w1 sin(theta2 - theta1)] / [l4 sin(theta2 - theta)]

        and differentiated twice, ``sum l_i (alpha_i n_i - w_i**2 e_i) = l3 (alpha3 n3 - w3**2 e3)``,
        projected on ``e(theta2)``, gives ``theta_ddot`` (the paper's Eq 9, which differentiates Eq 6
        instead); the projections on ``e(theta)`` give ``theta2_dot`` and ``theta2_ddot``. The
        parallelogram branch is exact: ``theta_dot = theta1_dot``, ``theta_ddot = theta1_ddot``,
        ``theta2_dot = theta3_dot``, ``theta2_ddot = theta3_ddot``. Joint B: Eq 11 (with the
        ``theta3_ddot`` that its first row misprints as ``theta3_dot``), resolved along the beam by
        Eq 12, which gives Eq 13,
        ``a_B^t = l3 [theta3_dot**2 sin(theta - theta3) + theta3_ddot cos(theta - theta3)]``.

        Parameters
        ----------
        theta1, theta1_dot, theta1_ddot : array_like
            Crank angle (rad), rate (rad/s) and angular acceleration (rad/s^2).
        theta3, theta3_dot, theta3_ddot : array_like
            The same for ``O -> B``; the rates default to 0 (fixed ground link, Eq 94).
        branch : {1, -1}, optional
            Assembly mode, as in :meth:`solve`.

        Returns
        -------
        LinkageKinematics
            Arrays of the broadcast input shape. At a singular configuration
            (``sin(theta2 - theta) = 0``, the edge of the workspace, or a change point of the
            crossed parallelogram branch) the rates are not defined and come out inf or nan.

        Raises
        ------
        ValueError
            As :meth:`solve`.
        """
        inputs = (theta1, theta1_dot, theta1_ddot, theta3, theta3_dot, theta3_ddot)
        a1, w1, al1, a3, w3, al3 = _broadcast(*inputs)
        theta2, theta = self.solve(a1, a3, branch=branch)
        l1, l2, l3, l4 = self.l1, self.l2, self.l3, self.l4
        if self.is_parallelogram and branch == 1:
            theta_dot, theta_ddot = w1.copy(), al1.copy()
            theta2_dot, theta2_ddot = w3.copy(), al3.copy()
        else:
            s_2m = np.sin(theta2 - theta)  # sin(theta2 - theta) = -sin(theta - theta2)
            c_2m = np.cos(theta2 - theta)
            s21, c21 = np.sin(theta2 - a1), np.cos(theta2 - a1)
            s23, c23 = np.sin(theta2 - a3), np.cos(theta2 - a3)
            s1, c1 = np.sin(theta - a1), np.cos(theta - a1)
            s3, c3 = np.sin(theta - a3), np.cos(theta - a3)
            with np.errstate(divide="ignore", invalid="ignore"):
                theta_dot = (l3 * w3 * s23 - l1 * w1 * s21) / (l4 * s_2m)
                theta2_dot = (l3 * w3 * s3 - l1 * w1 * s1) / (-l2 * s_2m)
                theta_ddot = (
                    l3 * (al3 * s23 - w3**2 * c23)
                    - l1 * (al1 * s21 - w1**2 * c21)
                    + l2 * theta2_dot**2
                    + l4 * theta_dot**2 * c_2m
                ) / (l4 * s_2m)
                theta2_ddot = (
                    l3 * (al3 * s3 - w3**2 * c3)
                    - l1 * (al1 * s1 - w1**2 * c1)
                    + l4 * theta_dot**2
                    + l2 * theta2_dot**2 * c_2m
                ) / (-l2 * s_2m)
        # Eq 11 (first row: theta3_ddot, misprinted as theta3_dot in the paper)
        a_xi = -l3 * (np.cos(a3) * w3**2 + np.sin(a3) * al3)
        a_eta = -l3 * (np.sin(a3) * w3**2 - np.cos(a3) * al3)
        # Eq 12: rotate into the beam frame; the second row is Eq 13
        ct, st = np.cos(theta), np.sin(theta)
        a_n = ct * a_xi + st * a_eta
        a_t = -st * a_xi + ct * a_eta
        return LinkageKinematics(
            theta2, theta2_dot, theta2_ddot, theta, theta_dot, theta_ddot, a_xi, a_eta, a_n, a_t
        )


# ====================================================================== input motions
@runtime_checkable
class InputMotion(Protocol):
    """A prescribed angle ``q(t)`` with exact derivatives, vectorized over arrays of ``t``.

    Every method takes an array_like ``t`` (s) and returns a float array of the same shape.
    """

    def angle(self, t: ArrayLike) -> FloatArray:
        """``q(t)``, rad."""
        ...

    def rate(self, t: ArrayLike) -> FloatArray:
        """``dq/dt``, rad/s."""
        ...

    def accel(self, t: ArrayLike) -> FloatArray:
        """``d^2q/dt^2``, rad/s^2."""
        ...

    def jerk(self, t: ArrayLike) -> FloatArray:
        """``d^3q/dt^3``, rad/s^3."""
        ...


def input_motion(motion: InputMotion, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(angle, rate, accel)`` of an input motion at ``t``.

    Its ``motion(t)`` if it has one (one pass, the same numbers), else the three methods.

    Parameters
    ----------
    motion : InputMotion
        The motion.
    t : array_like
        Times, s.

    Returns
    -------
    angle, rate, accel : ndarray
    """
    both = getattr(motion, "motion", None)
    if both is not None:
        return both(t)
    return motion.angle(t), motion.rate(t), motion.accel(t)


@dataclass(frozen=True)
class LinearMotion:
    """Constant-rate motion ``q(t) = omega * (t + phase)``.

    The paper's crank, ``theta1 = 0.25 pi (t + 4)`` (Eq 94), is ``LinearMotion(0.25 * pi, 4.0)``;
    Fig 7's ``theta1 = 0.1 pi (t + 10)`` is ``LinearMotion(0.1 * pi, 10.0)``.

    Parameters
    ----------
    omega : float
        Rate, rad/s.
    phase : float, optional
        Time shift, s (default 0).
    """

    omega: float
    phase: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "omega", _real("LinearMotion", "omega", self.omega))
        object.__setattr__(self, "phase", _real("LinearMotion", "phase", self.phase))

    def angle(self, t: ArrayLike) -> FloatArray:
        """``omega * (t + phase)``."""
        return self.omega * (_t(t) + self.phase)

    def rate(self, t: ArrayLike) -> FloatArray:
        """``omega``."""
        return np.full(np.shape(t), self.omega)

    def accel(self, t: ArrayLike) -> FloatArray:
        """0."""
        return np.zeros(np.shape(t))

    def jerk(self, t: ArrayLike) -> FloatArray:
        """0."""
        return np.zeros(np.shape(t))


@dataclass(frozen=True)
class ConstantMotion:
    """A fixed angle ``q(t) = value`` (e.g. the ground link, ``theta3_dot = 0`` of Eq 94).

    Parameters
    ----------
    value : float
        The angle, rad.
    """

    value: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "value", _real("ConstantMotion", "value", self.value))

    def angle(self, t: ArrayLike) -> FloatArray:
        """``value``."""
        return np.full(np.shape(t), self.value)

    def rate(self, t: ArrayLike) -> FloatArray:
        """0."""
        return np.zeros(np.shape(t))

    def accel(self, t: ArrayLike) -> FloatArray:
        """0."""
        return np.zeros(np.shape(t))

    def jerk(self, t: ArrayLike) -> FloatArray:
        """0."""
        return np.zeros(np.shape(t))


# ---------------------------------------------------------------------- motion profiles
class _Piecewise(NamedTuple):
    """A piecewise-cubic profile ``p(s)`` on ``[0, 1]``, point-symmetric about ``s = 1/2``.

    Segment ``k`` covers ``[breaks[k], breaks[k + 1])`` (the last one ``[breaks[-1], 1]``). On it
    ``p(s) = f_k(s)``, or, on a mirrored segment, ``p(s) = 1 - f_k(1 - s)`` (so ``p^(n)(s) =
    (-1)^(n + 1) f_k^(n)(1 - s)``; ``1 - s`` is exact for ``s >= 1/2``), with ``f_k`` the cubic of
    ascending coefficients ``coeffs[0][k]``; ``coeffs[n]`` are those of its n-th derivative.
    """

    breaks: FloatArray
    mirrored: NDArray[np.bool_]
    coeffs: tuple[FloatArray, FloatArray, FloatArray, FloatArray]


def _piecewise(*segments: tuple[float, bool, tuple[float, float, float, float]]) -> _Piecewise:
    """Build a :class:`_Piecewise` from ``(left break, mirrored, (c0, c1, c2, c3))`` per segment."""
    c = np.array([seg[2] for seg in segments], dtype=np.float64)
    orders = [c]
    for _ in range(3):
        d = np.zeros_like(c)
        d[:, :3] = orders[-1][:, 1:] * np.arange(1.0, 4.0)  # small integers times dyadic or exact
        orders.append(d)
    return _Piecewise(
        np.array([seg[0] for seg in segments], dtype=np.float64),
        np.array([seg[1] for seg in segments], dtype=bool),
        (orders[0], orders[1], orders[2], orders[3]),
    )


# Trapezoidal velocity (bang-coast-bang acceleration), thirds of the move:
#   p = 9/4 s^2 on [0, 1/3),  3/2 s - 1/4 on [1/3, 2/3),  1 - 9/4 (1 - s)^2 on [2/3, 1].
_TRAPEZOIDAL = _piecewise(
    (0.0, False, (0.0, 0.0, 2.25, 0.0)),
    (1.0 / 3.0, False, (-0.25, 1.5, 0.0, 0.0)),
    (2.0 / 3.0, True, (0.0, 0.0, 2.25, 0.0)),
)
# Triangular velocity: p = 2 s^2 on [0, 1/2),  1 - 2 (1 - s)^2 on [1/2, 1].
_BANG_BANG = _piecewise(
    (0.0, False, (0.0, 0.0, 2.0, 0.0)),
    (0.5, True, (0.0, 0.0, 2.0, 0.0)),
)
# Jerk-limited seven segments (jerk +-72, peak acceleration 6, cruise rate 3/2), with u = 1 - s:
#   [0, 1/12):     12 s^3                            p''' = +72
#   [1/12, 1/4):   1/144 - s/4 + 3 s^2               p''  = +6
#   [1/4, 1/3):    7/36 - 5/2 s + 12 s^2 - 12 s^3    p''' = -72  (= 1/4 - 3/2 v + 12 v^3, v = 1/3 - s)
#   [1/3, 2/3):    3/2 s - 1/4                       cruise
#   [2/3, 3/4):    1 - (7/36 - 5/2 u + 12 u^2 - 12 u^3)  p''' = -72
#   [3/4, 11/12):  1 - (1/144 - u/4 + 3 u^2)         p''  = -6
#   [11/12, 1]:    1 - 12 u^3                        p''' = +72
_S_CURVE = _piecewise(
    (0.0, False, (0.0, 0.0, 0.0, 12.0)),
    (1.0 / 12.0, False, (1.0 / 144.0, -0.25, 3.0, 0.0)),
    (0.25, False, (7.0 / 36.0, -2.5, 12.0, -12.0)),
    (1.0 / 3.0, False, (-0.25, 1.5, 0.0, 0.0)),
    (2.0 / 3.0, True, (7.0 / 36.0, -2.5, 12.0, -12.0)),
    (0.75, True, (1.0 / 144.0, -0.25, 3.0, 0.0)),
    (11.0 / 12.0, True, (0.0, 0.0, 0.0, 12.0)),
)
_PIECEWISE: dict[str, _Piecewise] = {
    "trapezoidal": _TRAPEZOIDAL,
    "bang-bang": _BANG_BANG,
    "s-curve": _S_CURVE,
}

# max |p'| and max |p''| over [0, 1] of each profile (see profile_peaks)
_PEAKS: dict[str, tuple[float, float]] = {
    "quintic": (1.875, 10.0 / math.sqrt(3.0)),  # p'(1/2); p'' at s = 1/2 -+ 1/(2 sqrt 3)
    "cycloidal": (2.0, _TWO_PI),  # p'(1/2); p''(1/4)
    "trapezoidal": (1.5, 4.5),
    "bang-bang": (2.0, 4.0),
    "s-curve": (1.5, 6.0),
}


def _eval_piecewise(pw: _Piecewise, s: FloatArray, order: int) -> FloatArray:
    """``d^order p / ds^order`` of a piecewise profile; at a break the segment starting there."""
    seg = np.clip(np.searchsorted(pw.breaks, s, side="right") - 1, 0, pw.breaks.size - 1)
    c = pw.coeffs[order][seg]
    mirrored = pw.mirrored[seg]
    x = np.where(mirrored, 1.0 - s, s)
    f = ((c[..., 3] * x + c[..., 2]) * x + c[..., 1]) * x + c[..., 0]
    if order == 0:
        return np.where(mirrored, 1.0 - f, f)
    return np.where(mirrored, -f, f) if order == 2 else f


def profile_peaks(profile: str) -> tuple[float, float]:
    """Peak rate and peak acceleration coefficients of a :class:`PointToPointMotion` profile.

    A move over ``A = |stop - start|`` in ``T = duration`` peaks at
    ``|rate| = peak_rate_coeff * A / T`` and ``|accel| = peak_accel_coeff * A / T**2``:

    ============  ===============  ===========================
    profile       peak_rate_coeff  peak_accel_coeff
    ============  ===============  ===========================
    quintic       15/8 = 1.875     10/sqrt(3) = 5.7735...
    cycloidal     2                2 pi = 6.2832...
    trapezoidal   3/2              9/2
    bang-bang     2                4
    s-curve       3/2              6 (peak jerk 72 A/T**3)
    ============  ===============  ===========================

    Parameters
    ----------
    profile : str
        One of :data:`PROFILES`.

    Returns
    -------
    peak_rate_coeff, peak_accel_coeff : float

    Raises
    ------
    ValueError
        Naming ``profile``, if it is not one of :data:`PROFILES`.
    """
    if not isinstance(profile, str) or profile not in _PEAKS:
        raise ValueError(f"profile must be one of {PROFILES}, got {profile!r}")
    return _PEAKS[profile]


@dataclass(frozen=True)
class PointToPointMotion:
    """Rest-to-rest maneuver from ``start`` to ``stop``.

    ``q(t) = start + (stop - start) p(s)``, ``s = (t - t_start) / duration`` clipped to ``[0, 1]``,
    with the profile ``p`` (``p(0) = 0``, ``p(1) = 1`` exactly, ``p(1 - s) = 1 - p(s)``, monotone;
    the peak coefficients are :func:`profile_peaks`; ``A = |stop - start|``, ``T = duration``)

    * ``"quintic"``: ``p = 10 s^3 - 15 s^4 + 6 s^5`` (peak rate ``1.875 |stop - start| / duration``);
    * ``"cycloidal"``: ``p = s - sin(2 pi s) / (2 pi)`` (peak rate ``2 |stop - start| / duration``);
    * ``"trapezoidal"``: trapezoidal velocity (bang-coast-bang acceleration): ``p = 9/4 s^2`` on
      ``[0, 1/3)``, ``3/2 s - 1/4`` (cruise) on ``[1/3, 2/3)``, ``1 - 9/4 (1 - s)^2`` on
      ``[2/3, 1]``; ``p'' = 9/2, 0, -9/2``: peak rate ``1.5 A / T``, peak acceleration
      ``4.5 A / T^2``. The acceleration jumps at ``s = 0, 1/3, 2/3, 1``: make ``duration`` a
      multiple of ``3 dt`` (see below);
    * ``"bang-bang"``: triangular velocity: ``p = 2 s^2`` on ``[0, 1/2)``, ``1 - 2 (1 - s)^2`` on
      ``[1/2, 1]``; ``p'' = 4, -4``: peak rate ``2 A / T``, peak acceleration ``4 A / T^2``. The
      acceleration jumps at ``s = 0, 1/2, 1``: make ``duration`` a multiple of ``2 dt``;
    * ``"s-curve"``: the jerk-limited seven-segment profile: an acceleration phase on ``[0, 1/3)``
      whose acceleration ramps linearly up over ``[0, 1/12)`` and down over ``[1/4, 1/3)``
      (constant in between), cruise on ``[1/3, 2/3)``, and the mirror image as deceleration phase.
      With ``u = 1 - s``: ``p = 12 s^3`` on ``[0, 1/12)``, ``1/144 - s/4 + 3 s^2`` on
      ``[1/12, 1/4)``, ``7/36 - 5/2 s + 12 s^2 - 12 s^3`` on ``[1/4, 1/3)``, ``3/2 s - 1/4`` on
      ``[1/3, 2/3)``, then ``1 - p(u)`` with the first three on ``[2/3, 3/4)``, ``[3/4, 11/12)``,
      ``[11/12, 1]``; ``p''' = 72, 0, -72, 0, -72, 0, 72``. Continuous acceleration, peak rate
      ``1.5 A / T``, peak acceleration ``6 A / T^2``, jerk ``+-72 A / T^3``. The jerk jumps at the
      eight breaks: make ``duration`` a multiple of ``12 dt``.

    The quintic and cycloidal have ``p' = p'' = 0`` at ``s = 0`` and ``s = 1``, the s-curve too, with
    ``p''`` continuous, so rate and acceleration are continuous; the trapezoidal and bang-bang have
    a continuous rate only. The motion is at rest before ``t_start`` and after ``t_stop``: rate and
    acceleration are exactly 0 outside the open interval ``(t_start, t_stop)``, at ``t_start`` and
    ``t_stop`` themselves included. Inside, a piecewise profile takes at a break the segment that
    starts there, so where the acceleration jumps (trapezoidal at ``s = 1/3, 2/3``, bang-bang at
    ``s = 1/2``) ``accel`` is its right-hand limit: for the trapezoidal ``0`` at ``s = 1/3`` and
    ``-4.5 (stop - start) / T^2`` at ``s = 2/3``, for the bang-bang ``-4 (stop - start) / T^2`` at
    ``s = 1/2``. A break is the double nearest to it (``1.0 / 3.0``, ...), and an ``s`` computed
    from a time in floating point may round to either side of it. The jerk is evaluated with the
    interior formula on the closed interval ``[t_start, t_stop]`` (the right-hand segment at a break
    and at ``s = 0``, the last segment at ``s = 1``) and is 0 outside; for the trapezoidal and
    bang-bang it is 0 everywhere (the impulses at the jumps are not represented).

    Time grid: the env's solver samples the loads with a polynomial inside each (sub)step, exact
    only where they are smooth, so a scenario using a piecewise profile should put its breaks on
    control-step boundaries: ``t_start`` a multiple of ``dt`` and ``duration`` a multiple of
    ``3 dt`` (trapezoidal), ``2 dt`` (bang-bang) or ``12 dt`` (s-curve). For the s-curve that makes
    the loads smooth inside every step. Where the acceleration jumps, the solver's node on a step
    boundary is shared by the steps on both sides and gets one value (here the right-hand limit), so
    the step that ends at a jump still sees the new value at its last node: an error of order
    ``jump * h`` per jump that aligning the grid does not remove.

    Parameters
    ----------
    start, stop : float
        Initial and final angle, rad.
    duration : float
        Length of the maneuver, s (> 0).
    t_start : float, optional
        Time at which it begins, s (default 0).
    profile : {"quintic", "cycloidal", "trapezoidal", "bang-bang", "s-curve"}, optional
        The shape ``p(s)`` (default ``"quintic"``).

    Raises
    ------
    ValueError
        Naming the field, if a number is not finite, ``duration <= 0`` or the profile is unknown.
    """

    start: float
    stop: float
    duration: float
    t_start: float = 0.0
    profile: Profile = "quintic"

    def __post_init__(self) -> None:
        for name in ("start", "stop", "t_start"):
            object.__setattr__(self, name, _real("PointToPointMotion", name, getattr(self, name)))
        object.__setattr__(
            self, "duration", _real("PointToPointMotion", "duration", self.duration, positive=True)
        )
        if self.profile not in PROFILES:
            raise ValueError(f"PointToPointMotion.profile must be one of {PROFILES}, got {self.profile!r}")

    @property
    def t_stop(self) -> float:
        """End of the maneuver, ``t_start + duration``, s."""
        return self.t_start + self.duration

    def _s(self, t: ArrayLike) -> FloatArray:
        return (_t(t) - self.t_start) / self.duration

    def _p(self, s: FloatArray, order: int) -> FloatArray:
        """``d^order p / ds^order`` at ``s`` (no clipping)."""
        if self.profile == "quintic":
            if order == 0:
                return s**3 * (10.0 + s * (-15.0 + 6.0 * s))
            if order == 1:
                return 30.0 * s**2 * (1.0 - s) ** 2
            if order == 2:
                return 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s)
            return 60.0 * (1.0 + s * (-6.0 + 6.0 * s))
        if self.profile != "cycloidal":
            return _eval_piecewise(_PIECEWISE[self.profile], s, order)
        w = _TWO_PI * s
        if order == 0:
            return s - np.sin(w) / _TWO_PI
        if order == 1:
            return 1.0 - np.cos(w)
        if order == 2:
            return _TWO_PI * np.sin(w)
        return _TWO_PI**2 * np.cos(w)

    def angle(self, t: ArrayLike) -> FloatArray:
        """``q(t)``: ``start`` before ``t_start``, ``stop`` after ``t_stop``."""
        s = np.clip(self._s(t), 0.0, 1.0)
        return self.start + (self.stop - self.start) * self._p(s, 0)

    def _derivative(self, t: ArrayLike, order: int, closed: bool) -> FloatArray:
        s = self._s(t)
        if closed:  # also on t itself: s underflows to -0.0 (or rounds to 1) just outside the interval
            tt = _t(t)
            inside = (s >= 0.0) & (s <= 1.0) & (tt >= self.t_start) & (tt <= self.t_stop)
        else:
            inside = (s > 0.0) & (s < 1.0)
        value = (self.stop - self.start) / self.duration**order * self._p(np.clip(s, 0.0, 1.0), order)
        return np.where(inside, value, 0.0)

    def rate(self, t: ArrayLike) -> FloatArray:
        """``dq/dt``; exactly 0 outside ``(t_start, t_stop)``."""
        return self._derivative(t, 1, closed=False)

    def motion(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(angle, rate, accel)`` at ``t`` in one pass: the numbers of the three methods."""
        s = self._s(t)
        clipped = np.clip(s, 0.0, 1.0)
        inside = (s > 0.0) & (s < 1.0)
        d = self.stop - self.start
        angle = self.start + d * self._p(clipped, 0)
        rate = np.where(inside, d / self.duration**1 * self._p(clipped, 1), 0.0)
        accel = np.where(inside, d / self.duration**2 * self._p(clipped, 2), 0.0)
        return angle, rate, accel

    def accel(self, t: ArrayLike) -> FloatArray:
        """``d^2q/dt^2``; exactly 0 outside ``(t_start, t_stop)``."""
        return self._derivative(t, 2, closed=False)

    def jerk(self, t: ArrayLike) -> FloatArray:
        """``d^3q/dt^3``; the interior formula on ``[t_start, t_stop]``, 0 outside."""
        return self._derivative(t, 3, closed=True)


# ====================================================================== the arm
class ArmState(NamedTuple):
    """Rigid-body motion of the beam at times ``t`` (arrays of the shape of ``t``).

    Attributes
    ----------
    theta, theta_dot, theta_ddot : ndarray
        Beam angle (rad), angular velocity (rad/s), angular acceleration (rad/s^2).
    a_B_t : ndarray
        Acceleration of the beam root B along the beam's +y axis, m/s^2 (Eq 13).
    """

    theta: FloatArray
    theta_dot: FloatArray
    theta_ddot: FloatArray
    a_B_t: FloatArray


def _default_theta3() -> InputMotion:
    return ConstantMotion(PAPER_THETA3)


@dataclass(frozen=True)
class ArmMotion:
    """The prescribed rigid-body motion of the beam: ``theta(t)`` and ``a_B^t(t)``.

    Either driven through a four-bar linkage (``linkage`` with the input motions ``theta1_motion``
    of the crank and ``theta3_motion`` of ``O -> B``; ``theta2`` follows from closure, see the
    module docstring) or direct (``linkage=None``: ``theta_motion`` prescribes ``theta`` itself and
    the root B is fixed, ``a_B^t = 0``). Use the constructors :meth:`four_bar`, :meth:`paper` and
    :meth:`direct`. All methods are vectorized over arrays of ``t``.

    Parameters
    ----------
    linkage : FourBarLinkage or None
        The linkage, or None for the direct path.
    theta1_motion : InputMotion or None
        Crank angle ``theta1(t)`` (linkage only).
    theta3_motion : InputMotion
        Angle ``theta3(t)`` of ``O -> B`` (linkage only; default fixed at ``PAPER_THETA3``).
    theta_motion : InputMotion or None
        Beam angle ``theta(t)`` (direct path only).
    branch : {1, -1}
        Assembly mode of the linkage (:meth:`FourBarLinkage.solve`).

    Raises
    ------
    ValueError
        If the combination of fields is not one of the two paths, a motion lacks the
        :class:`InputMotion` methods, or the branch is not +1 or -1.
    """

    linkage: FourBarLinkage | None = None
    theta1_motion: InputMotion | None = None
    theta3_motion: InputMotion = field(default_factory=_default_theta3)
    theta_motion: InputMotion | None = None
    branch: Branch = 1

    def __post_init__(self) -> None:
        _check_branch(self.branch)
        if self.linkage is not None:
            if not isinstance(self.linkage, FourBarLinkage):
                raise ValueError(f"ArmMotion.linkage must be a FourBarLinkage or None, got {self.linkage!r}")
            if self.theta_motion is not None:
                raise ValueError("ArmMotion.theta_motion must be None when a linkage drives the arm")
            motions = {"theta1_motion": self.theta1_motion, "theta3_motion": self.theta3_motion}
        else:
            if self.theta1_motion is not None:
                raise ValueError("ArmMotion.theta1_motion needs a linkage (direct() prescribes theta)")
            motions = {"theta_motion": self.theta_motion}
        for name, motion in motions.items():
            if not isinstance(motion, InputMotion):
                raise ValueError(f"ArmMotion.{name} must be an InputMotion, got {motion!r}")

    # ------------------------------------------------------------------ constructors
    @classmethod
    def four_bar(
        cls,
        linkage: FourBarLinkage,
        theta1_motion: InputMotion,
        theta3_motion: InputMotion,
        *,
        branch: Branch = 1,
    ) -> ArmMotion:
        """Arm driven by a four-bar linkage.

        Parameters
        ----------
        linkage : FourBarLinkage
            The linkage.
        theta1_motion : InputMotion
            Crank motion ``theta1(t)``.
        theta3_motion : InputMotion
            ``theta3(t)`` of ``O -> B``.
        branch : {1, -1}, optional
            Assembly mode (:meth:`FourBarLinkage.solve`).

        Returns
        -------
        ArmMotion
        """
        return cls(linkage=linkage, theta1_motion=theta1_motion, theta3_motion=theta3_motion, branch=branch)

    @classmethod
    def paper(cls, theta1_rate: float = 0.25 * math.pi, theta1_phase: float = 4.0) -> ArmMotion:
        """The paper's example (Eqs 94-96): a parallelogram with ``theta1 = rate * (t + phase)``.

        The paper gives only ``l1 = l4``, ``l2 = l3`` and ``theta3_dot = 0``; here
        ``l1 = l4 = PAPER_L1 = 0.3 m``, ``l2 = l3 = PAPER_L2 = 0.5 m`` and the ground link ``O -> B``
        is fixed at ``theta3 = PAPER_THETA3 = pi/2``. In a parallelogram the coupler is parallel to
        the ground link, ``theta2 = theta3`` (it is not an independent input), and the beam link is
        antiparallel to the crank, so ``theta = theta1 - pi`` (Eq 95) and ``a_B^t = 0`` (Eq 96).
        The defaults give ``theta = 0.25 pi t`` (Eq 95); Fig 7 is ``paper(0.1 * pi, 10.0)``,
        ``theta = 0.1 pi t``. The results do not depend on the chosen lengths or ``theta3``.

        Parameters
        ----------
        theta1_rate : float, optional
            ``rate``, rad/s.
        theta1_phase : float, optional
            ``phase``, s.

        Returns
        -------
        ArmMotion
        """
        return cls.four_bar(
            FourBarLinkage(PAPER_L1, PAPER_L2, PAPER_L2, PAPER_L1),
            LinearMotion(theta1_rate, theta1_phase),
            ConstantMotion(PAPER_THETA3),
            branch=1,
        )

    @classmethod
    def direct(cls, theta_motion: InputMotion) -> ArmMotion:
        """The beam angle prescribed directly, ``theta(t) = theta_motion.angle(t)``, with ``a_B^t = 0``."""
        return cls(theta_motion=theta_motion)

    # ------------------------------------------------------------------ evaluation
    def linkage_kinematics(self, t: ArrayLike) -> LinkageKinematics:
        """Full :class:`LinkageKinematics` at times ``t`` (four-bar path only).

        Raises
        ------
        ValueError
            On the direct path, or where the linkage cannot close.
        """
        if self.linkage is None or self.theta1_motion is None:
            raise ValueError("ArmMotion.linkage_kinematics needs a linkage (this is a direct ArmMotion)")
        return self.linkage.kinematics(
            *input_motion(self.theta1_motion, t), *input_motion(self.theta3_motion, t), branch=self.branch
        )

    def state(self, t: ArrayLike) -> ArmState:
        """``theta``, ``theta_dot``, ``theta_ddot`` and ``a_B^t`` at times ``t`` in one evaluation."""
        if self.linkage is None:
            m = self.theta_motion
            assert m is not None
            return ArmState(m.angle(t), m.rate(t), m.accel(t), np.zeros(np.shape(t)))
        k = self.linkage_kinematics(t)
        return ArmState(k.theta, k.theta_dot, k.theta_ddot, k.a_B_t)

    def theta(self, t: ArrayLike) -> FloatArray:
        """Beam angle ``theta(t)``, rad (Eq 6; Eq 95 for :meth:`paper`)."""
        if self.linkage is None:
            assert self.theta_motion is not None
            return self.theta_motion.angle(t)
        return self.state(t).theta

    def theta_dot(self, t: ArrayLike) -> FloatArray:
        """Angular velocity ``theta_dot(t)``, rad/s."""
        if self.linkage is None:
            assert self.theta_motion is not None
            return self.theta_motion.rate(t)
        return self.state(t).theta_dot

    def theta_ddot(self, t: ArrayLike) -> FloatArray:
        """Angular acceleration ``theta_ddot(t)``, rad/s^2 (Eq 9)."""
        if self.linkage is None:
            assert self.theta_motion is not None
            return self.theta_motion.accel(t)
        return self.state(t).theta_ddot

    def tangential_accel_B(self, t: ArrayLike) -> FloatArray:
        """``a_B^t(t)``, m/s^2 (Eq 13; 0 on the direct path and whenever ``theta3`` is fixed)."""
        if self.linkage is None:
            return np.zeros(np.shape(t))
        return self.state(t).a_B_t

    def body_accel(self, t: ArrayLike, gravity: float = STANDARD_GRAVITY) -> FloatArray:
        """``a(t) = g cos(theta) + a_B^t``, m/s^2: the uniform part of the body load (Eq 16).

        The load per unit length is ``-mu(x) * (a(t) + x * theta_ddot)`` (docs/conventions.md).

        Parameters
        ----------
        t : array_like
            Times, s.
        gravity : float, optional
            ``g``, m/s^2 (default ``STANDARD_GRAVITY``).
        """
        s = self.state(t)
        return gravity * np.cos(s.theta) + s.a_B_t
