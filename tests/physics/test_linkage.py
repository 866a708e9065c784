"""Tests of the four-bar linkage (Eqs 2-13), the input motions and ArmMotion (Eqs 94-96)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from scipy.optimize import root

from beam_env.physics.linkage import (
    PAPER_THETA3,
    PROFILES,
    ArmMotion,
    ConstantMotion,
    FourBarLinkage,
    InputMotion,
    LinearMotion,
    PointToPointMotion,
    profile_peaks,
)

G = 9.81
PI = math.pi

# A Grashof crank-rocker that closes for every theta1 and every theta3: the diagonal |J1 B| lies
# in [l3 - l1, l3 + l1] = [0.3, 0.7], inside [l2 - l4, l2 + l4] = [0.15, 0.95], so it is never
# singular.
GENERAL = FourBarLinkage(l1=0.2, l2=0.55, l3=0.5, l4=0.4)


def _e(a):
    return np.cos(a), np.sin(a)


def _n(a):
    return -np.sin(a), np.cos(a)


class _Analytic:
    """A test motion given by analytic functions (they accept complex t, for complex-step)."""

    def __init__(self, f, df, ddf, dddf):
        self._f, self._df, self._ddf, self._dddf = f, df, ddf, dddf

    def angle(self, t):
        return self._f(np.asarray(t))

    def rate(self, t):
        return self._df(np.asarray(t))

    def accel(self, t):
        return self._ddf(np.asarray(t))

    def jerk(self, t):
        return self._dddf(np.asarray(t))


THETA1 = _Analytic(
    lambda t: 0.7 + 1.3 * t + 0.4 * np.sin(2 * t),
    lambda t: 1.3 + 0.8 * np.cos(2 * t),
    lambda t: -1.6 * np.sin(2 * t),
    lambda t: -3.2 * np.cos(2 * t),
)
THETA3 = _Analytic(
    lambda t: 0.3 + 0.2 * np.sin(1.5 * t),
    lambda t: 0.3 * np.cos(1.5 * t),
    lambda t: -0.45 * np.sin(1.5 * t),
    lambda t: -0.675 * np.cos(1.5 * t),
)


# ---------------------------------------------------------------- independent reference
def _loop(x, th1, th3, lk):
    """Eqs 2-3, left minus right, unknowns x = (theta2, theta); works for complex values."""
    th2, th = x
    return np.array(
        [
            lk.l1 * np.cos(th1) + lk.l2 * np.cos(th2) + lk.l4 * np.cos(th) - lk.l3 * np.cos(th3),
            lk.l1 * np.sin(th1) + lk.l2 * np.sin(th2) + lk.l4 * np.sin(th) - lk.l3 * np.sin(th3),
        ]
    )


def _loop_jac(x, th1, th3, lk):
    th2, th = x
    return np.array([[-lk.l2 * np.sin(th2), -lk.l4 * np.sin(th)], [lk.l2 * np.cos(th2), lk.l4 * np.cos(th)]])


def _close_numerically(lk, th1, th3, guess):
    """Solve Eqs 2-3 directly for (theta2, theta) with scipy, from a guess."""
    sol = root(_loop, np.asarray(guess, float), args=(th1, th3, lk), jac=_loop_jac, method="hybr", tol=1e-12)
    assert sol.success, sol.message
    x = sol.x
    for _ in range(2):  # polish to rounding with Newton steps
        x = x - np.linalg.solve(_loop_jac(x, th1, th3, lk), _loop(x, th1, th3, lk))
    assert np.max(np.abs(_loop(x, th1, th3, lk))) < 1e-15
    return x


def _close_complex(lk, th1, th3, x_real, iters=8):
    """Newton on Eqs 2-3 in complex arithmetic from a real solution (complex-step reference)."""
    x = np.asarray(x_real, dtype=complex)
    for _ in range(iters):
        x = x - np.linalg.solve(_loop_jac(x, th1, th3, lk), _loop(x, th1, th3, lk))
    return x


def _reference(lk, t, guess, h=1e-20, k=1e-3):
    """(theta2, theta), their rates by complex step, accelerations by FD4 of complex-step rates."""

    def position(tt, g):
        return _close_numerically(lk, THETA1.angle(tt), THETA3.angle(tt), g)

    def rate(tt, g):
        x = position(tt, g)
        xc = _close_complex(lk, THETA1.angle(tt + 1j * h), THETA3.angle(tt + 1j * h), x)
        return xc.imag / h

    x = position(t, guess)
    v = rate(t, x)
    a = (-rate(t + 2 * k, x) + 8 * rate(t + k, x) - 8 * rate(t - k, x) + rate(t - 2 * k, x)) / (12 * k)
    return x, v, a


def _wrapped_diff(a, b):
    return np.mod(np.asarray(a) - np.asarray(b) + PI, 2 * PI) - PI


# ---------------------------------------------------------------- parallelogram, Eqs 94-96
@pytest.mark.parametrize("rate, phase", [(0.25 * PI, 4.0), (0.1 * PI, 10.0)])
def test_paper_parallelogram_eq95_eq96(rate, phase):
    arm = ArmMotion.paper(rate, phase)
    # theta1 sweeps a full turn and passes both change points theta1 = theta3 (mod pi)
    t = np.linspace(0.0, 2 * PI / rate, 1601)
    s = arm.state(t)
    np.testing.assert_allclose(s.theta, rate * t, rtol=0, atol=1e-12)  # Eq 95: theta = theta1 - pi
    np.testing.assert_array_equal(s.theta_dot, np.full_like(t, rate))
    np.testing.assert_array_equal(s.theta_ddot, np.zeros_like(t))
    np.testing.assert_array_equal(np.abs(s.a_B_t), np.zeros_like(t))  # Eq 96
    np.testing.assert_allclose(arm.body_accel(t, G), G * np.cos(rate * t), atol=1e-12)
    k = arm.linkage_kinematics(t)
    np.testing.assert_array_equal(k.theta2, np.full_like(t, PAPER_THETA3))  # coupler parallel to ground
    res = arm.linkage.closure_residual(arm.theta1_motion.angle(t), k.theta2, PAPER_THETA3, k.theta)
    assert np.max(np.abs(res)) < 1e-14


def test_paper_individual_methods_and_shapes():
    arm = ArmMotion.paper()
    t = np.linspace(0.0, 3.0, 12).reshape(3, 4)
    for method in (arm.theta, arm.theta_dot, arm.theta_ddot, arm.tangential_accel_B, arm.body_accel):
        assert method(t).shape == (3, 4)
        assert np.shape(method(1.5)) == ()
    np.testing.assert_allclose(arm.theta(t), 0.25 * PI * t, atol=1e-12)
    assert float(arm.theta(0.0)) == 0.0  # the paper's static start, theta = 0 (Eq 99)


def test_parallelogram_crossed_branch():
    lk = FourBarLinkage(0.3, 0.5, 0.5, 0.3)
    assert lk.is_parallelogram
    th3 = 0.4
    th1 = np.array([0.9, 2.0, 3.0, 4.0, 5.5])  # sin(theta1 - theta3) away from 0, both signs
    th2, th = lk.solve(th1, th3, branch=-1)
    assert np.max(np.abs(lk.closure_residual(th1, th2, th3, th))) < 1e-14
    assert np.min(np.abs(_wrapped_diff(th, th1 - PI))) > 0.1  # a different configuration
    # at the change points theta1 = theta3 (mod pi) the two curves meet
    for th1c in (th3, th3 + PI):
        _, thc = lk.solve(th1c, th3, branch=-1)
        assert abs(_wrapped_diff(thc, th1c - PI)) < 1e-7
    # the crossed branch's rates satisfy the differentiated loop as well
    k = lk.kinematics(th1, 0.8, -0.3, th3, 0.2, 0.1, branch=-1)
    _check_rate_loops(lk, th1, 0.8, -0.3, th3, 0.2, 0.1, k, tol=1e-12)


# ---------------------------------------------------------------- general four-bar vs. numerics
@pytest.mark.parametrize("branch", [1, -1])
def test_general_linkage_against_numerical_closure_and_complex_step(branch):
    lk = GENERAL
    assert not lk.is_parallelogram
    for t in np.linspace(0.0, 5.0, 7):
        k = lk.kinematics(
            THETA1.angle(t), THETA1.rate(t), THETA1.accel(t),
            THETA3.angle(t), THETA3.rate(t), THETA3.accel(t),
            branch=branch,
        )  # fmt: skip
        # the numerical solve starts 0.1 rad away from the analytic one and must come back to it
        x, v, a = _reference(lk, t, guess=[float(k.theta2) + 0.1, float(k.theta) - 0.1])
        assert abs(_wrapped_diff(k.theta2, x[0])) < 1e-12
        assert abs(_wrapped_diff(k.theta, x[1])) < 1e-12
        assert abs(k.theta2_dot - v[0]) < 1e-9
        assert abs(k.theta_dot - v[1]) < 1e-9
        assert abs(k.theta2_ddot - a[0]) < 1e-6
        assert abs(k.theta_ddot - a[1]) < 1e-6
        # joint B: second derivative of p_B = l3 e(theta3) (Eq 10), resolved on the beam's normal
        dk = 1e-3

        def vel_b(tt, h=1e-20):
            z = THETA3.angle(tt + 1j * h)
            return np.array([(lk.l3 * np.cos(z)).imag, (lk.l3 * np.sin(z)).imag]) / h

        acc_b = (-vel_b(t + 2 * dk) + 8 * vel_b(t + dk) - 8 * vel_b(t - dk) + vel_b(t - 2 * dk)) / (12 * dk)
        assert abs(k.a_B_xi - acc_b[0]) < 1e-8 and abs(k.a_B_eta - acc_b[1]) < 1e-8
        nx, ny = _n(k.theta)
        assert abs(k.a_B_t - (nx * acc_b[0] + ny * acc_b[1])) < 1e-8
        ex, ey = _e(k.theta)
        assert abs(k.a_B_n - (ex * acc_b[0] + ey * acc_b[1])) < 1e-8


def test_general_branches_are_the_two_assembly_modes():
    lk = GENERAL
    th1, th3 = np.linspace(0, 2 * PI, 50), 0.3
    sols = {}
    for branch in (1, -1):
        th2, th = lk.solve(th1, th3, branch=branch)
        j1x, j1y = lk.l1 * np.cos(th1), lk.l1 * np.sin(th1)
        bx, by = lk.l3 * np.cos(th3), lk.l3 * np.sin(th3)
        j2x, j2y = j1x + lk.l2 * np.cos(th2), j1y + lk.l2 * np.sin(th2)
        cross = (bx - j1x) * (j2y - j1y) - (by - j1y) * (j2x - j1x)
        assert np.all(branch * cross > 0)  # J2 left (+1) or right (-1) of the diagonal J1 -> B
        sols[branch] = th
    assert np.min(np.abs(_wrapped_diff(sols[1], sols[-1]))) > 0.1


def test_arm_motion_four_bar_matches_linkage():
    arm = ArmMotion.four_bar(GENERAL, THETA1, THETA3, branch=-1)
    t = np.linspace(0.0, 4.0, 33)
    k = GENERAL.kinematics(
        THETA1.angle(t), THETA1.rate(t), THETA1.accel(t), THETA3.angle(t), THETA3.rate(t), THETA3.accel(t),
        branch=-1,
    )  # fmt: skip
    np.testing.assert_array_equal(arm.theta(t), k.theta)
    np.testing.assert_array_equal(arm.theta_dot(t), k.theta_dot)
    np.testing.assert_array_equal(arm.theta_ddot(t), k.theta_ddot)
    np.testing.assert_array_equal(arm.tangential_accel_B(t), k.a_B_t)
    assert np.max(np.abs(k.a_B_t)) > 1e-3  # theta3 moves, so B accelerates
    np.testing.assert_allclose(arm.body_accel(t, 9.0), 9.0 * np.cos(k.theta) + k.a_B_t, rtol=1e-15)
    # Eq 13 in closed form
    a3, w3, al3 = THETA3.angle(t), THETA3.rate(t), THETA3.accel(t)
    eq13 = GENERAL.l3 * (w3**2 * np.sin(k.theta - a3) + al3 * np.cos(k.theta - a3))
    np.testing.assert_allclose(k.a_B_t, eq13, atol=1e-15)


# ---------------------------------------------------------------- Eqs 4-6 as printed
def test_eq6_form_and_eq5_sign_erratum():
    lk = GENERAL
    th1, th3 = np.linspace(-3, 3, 13), 0.3
    th2, th = lk.solve(th1, th3)
    A = lk.l2 * np.cos(th2) + lk.l1 * np.cos(th1)  # Eq 7
    B = lk.l2 * np.sin(th2) + lk.l1 * np.sin(th1)  # Eq 8
    bracket = lk.l3**2 - lk.l4**2 - lk.l2**2 - lk.l1**2 - 2 * lk.l1 * lk.l2 * np.cos(th2 - th1)
    lhs = A * np.cos(th) + B * np.sin(th)  # Eq 4
    np.testing.assert_allclose(lhs, bracket / (2 * lk.l4), atol=1e-14)  # corrected sign
    assert np.max(np.abs(lhs - (-bracket / (2 * lk.l4)))) > 0.1  # Eq 5 as printed does not hold
    # Eq 6: one of its two roots is the closed configuration
    roots = [lk.theta_from_coupler(th1, th2, branch=b) for b in (1, -1)]
    err = np.minimum(np.abs(_wrapped_diff(roots[0], th)), np.abs(_wrapped_diff(roots[1], th)))
    assert np.max(err) < 1e-12
    # the paper's start (theta1 = pi, theta2 = theta3 = pi/2) is Eq 6's principal root, theta = 0
    assert abs(FourBarLinkage(0.3, 0.5, 0.5, 0.3).theta_from_coupler(PI, PI / 2)) < 1e-15


# ---------------------------------------------------------------- errors
def test_linkage_that_cannot_close_raises():
    lk = FourBarLinkage(l1=1.0, l2=0.1, l3=0.2, l4=0.1)  # |J1 B| >= 0.8 > l2 + l4
    with pytest.raises(ValueError, match="cannot close"):
        lk.theta(0.0, 0.0)
    with pytest.raises(ValueError, match="cannot close"):
        lk.kinematics(np.linspace(0, 1, 5), 1.0, 0.0, 0.0)
    with pytest.raises(ValueError, match=r"\|C\| = .* > sqrt\(A\^2 \+ B\^2\)"):
        lk.solve(1.0, 0.0)
    with pytest.raises(ValueError, match="cannot close"):
        lk.theta_from_coupler(0.0, 0.0)
    # crank-rocker driven past its range: only some of the inputs fail, and it is still an error
    rocker = FourBarLinkage(l1=0.6, l2=0.5, l3=0.4, l4=0.3)
    with pytest.raises(ValueError, match=r"\d+ of 100 configuration"):
        rocker.theta(np.linspace(0, 2 * PI, 100), 0.0)


@pytest.mark.parametrize("name", ["l1", "l2", "l3", "l4"])
@pytest.mark.parametrize("bad", [0.0, -0.5, math.nan, math.inf, True, "0.3", None])
def test_invalid_link_length_names_field(name, bad):
    kwargs = dict(l1=0.3, l2=0.5, l3=0.5, l4=0.3)
    kwargs[name] = bad
    with pytest.raises(ValueError, match=rf"FourBarLinkage\.{name}\b"):
        FourBarLinkage(**kwargs)


@pytest.mark.parametrize("bad", [0, 2, True, "1", 1.5])
def test_invalid_branch(bad):
    with pytest.raises(ValueError, match="branch"):
        GENERAL.solve(0.0, 0.0, branch=bad)
    with pytest.raises(ValueError, match="branch"):
        ArmMotion.four_bar(GENERAL, LinearMotion(1.0), ConstantMotion(0.0), branch=bad)


def test_linkage_is_frozen_and_converts_ints():
    lk = FourBarLinkage(1, 2, 2, 1)
    assert isinstance(lk.l1, float) and lk.is_parallelogram
    with pytest.raises(dataclasses.FrozenInstanceError):
        lk.l1 = 2.0  # type: ignore[misc]


def test_arm_motion_validation():
    with pytest.raises(ValueError, match="theta_motion"):
        ArmMotion()
    with pytest.raises(ValueError, match="theta1_motion"):
        ArmMotion(linkage=GENERAL)
    with pytest.raises(ValueError, match="theta_motion must be None"):
        ArmMotion(linkage=GENERAL, theta1_motion=LinearMotion(1.0), theta_motion=LinearMotion(1.0))
    with pytest.raises(ValueError, match="needs a linkage"):
        ArmMotion(theta1_motion=LinearMotion(1.0), theta_motion=LinearMotion(1.0))
    with pytest.raises(ValueError, match="InputMotion"):
        ArmMotion.direct(lambda t: t)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="needs a linkage"):
        ArmMotion.direct(ConstantMotion(0.0)).linkage_kinematics(0.0)


# ---------------------------------------------------------------- direct path
def test_direct_arm_motion():
    m = PointToPointMotion(0.0, 1.2, 2.0, t_start=0.5)
    arm = ArmMotion.direct(m)
    t = np.linspace(0.0, 3.0, 61)
    np.testing.assert_array_equal(arm.theta(t), m.angle(t))
    np.testing.assert_array_equal(arm.theta_dot(t), m.rate(t))
    np.testing.assert_array_equal(arm.theta_ddot(t), m.accel(t))
    np.testing.assert_array_equal(arm.tangential_accel_B(t), np.zeros_like(t))
    np.testing.assert_allclose(arm.body_accel(t, G), G * np.cos(m.angle(t)), rtol=1e-15)
    s = arm.state(t)
    np.testing.assert_array_equal(s.theta, m.angle(t))
    assert arm.body_accel(t).shape == t.shape


# ---------------------------------------------------------------- input motions
def test_linear_and_constant_motion():
    m = LinearMotion(0.25 * PI, 4.0)  # Eq 94
    t = np.array([[0.0, 1.0], [2.0, 4.0]])
    np.testing.assert_allclose(m.angle(t), 0.25 * PI * (t + 4))
    assert m.angle(0.0) == PI
    np.testing.assert_array_equal(m.rate(t), np.full((2, 2), 0.25 * PI))
    np.testing.assert_array_equal(m.accel(t), 0.0)
    np.testing.assert_array_equal(m.jerk(t), 0.0)
    c = ConstantMotion(0.7)
    np.testing.assert_array_equal(c.angle(t), np.full((2, 2), 0.7))
    for f in (c.rate, c.accel, c.jerk):
        assert f(t).shape == (2, 2) and not np.any(f(t))
    for motion in (m, c, PointToPointMotion(0, 1, 1)):
        assert isinstance(motion, InputMotion)
        assert np.shape(motion.angle(0.3)) == ()
    with pytest.raises(ValueError, match=r"LinearMotion\.omega"):
        LinearMotion(math.nan)
    with pytest.raises(ValueError, match=r"ConstantMotion\.value"):
        ConstantMotion(math.inf)


def _fd4(f, t, h):
    return (-f(t + 2 * h) + 8 * f(t + h) - 8 * f(t - h) + f(t - 2 * h)) / (12 * h)


@pytest.mark.parametrize("profile, peak", [("quintic", 1.875), ("cycloidal", 2.0)])
def test_point_to_point_motion(profile, peak):
    start, stop, T, t0 = 0.3, -1.1, 1.7, 0.4
    m = PointToPointMotion(start, stop, T, t_start=t0, profile=profile)
    assert m.t_stop == pytest.approx(t0 + T)
    before = np.linspace(-2.0, t0, 20)
    after = np.linspace(t0 + T, 5.0, 20)
    np.testing.assert_array_equal(m.angle(before), start)
    np.testing.assert_array_equal(m.angle(after), stop)
    for f in (m.rate, m.accel):
        np.testing.assert_array_equal(f(before), 0.0)
        np.testing.assert_array_equal(f(after), 0.0)
    np.testing.assert_array_equal(m.jerk(before[:-1]), 0.0)
    np.testing.assert_array_equal(m.jerk(after[1:]), 0.0)
    assert m.angle(t0 + T / 2) == pytest.approx((start + stop) / 2, abs=1e-15)
    assert m.rate(t0 + T / 2) == pytest.approx(peak * (stop - start) / T, rel=1e-14)
    # continuous acceleration: it tends to 0 at both ends
    eps = 1e-7
    assert abs(m.accel(t0 + eps)) < 1e-5 and abs(m.accel(t0 + T - eps)) < 1e-5
    # exact derivatives against finite differences in the interior
    t = np.linspace(t0 + 0.02 * T, t0 + 0.98 * T, 41)
    h = 1e-4
    np.testing.assert_allclose(m.rate(t), _fd4(m.angle, t, h), rtol=0, atol=1e-9)
    np.testing.assert_allclose(m.accel(t), _fd4(m.rate, t, h), rtol=0, atol=1e-8)
    np.testing.assert_allclose(m.jerk(t), _fd4(m.accel, t, h), rtol=0, atol=1e-7)


@settings(max_examples=40, deadline=None)
@given(
    start=st.floats(-3.0, 3.0),
    stop=st.floats(-3.0, 3.0),
    duration=st.floats(0.05, 3.0),
    t_start=st.floats(-1.0, 2.0),
    profile=st.sampled_from(PROFILES),
)
def test_point_to_point_motion_in_one_pass_equals_the_three_methods(start, stop, duration, t_start, profile):
    m = PointToPointMotion(start, stop, duration, t_start=t_start, profile=profile)
    # a grid, and the breaks of the piecewise profiles and the ends exactly as the motion sees them
    t = np.concatenate(
        [np.linspace(-1.5, 5.5, 301), t_start + duration * np.asarray((0.0, *BREAKS[profile], 1.0))]
    )
    for got, want in zip(m.motion(t), (m.angle(t), m.rate(t), m.accel(t)), strict=True):
        np.testing.assert_array_equal(got, want)


# ---------------------------------------------------------------- motion profiles
# the breaks of p(s) inside (0, 1), where a piecewise profile changes segment
BREAKS = {
    "quintic": (),
    "cycloidal": (),
    "trapezoidal": (1 / 3, 2 / 3),
    "bang-bang": (1 / 2,),
    "s-curve": (1 / 12, 1 / 4, 1 / 3, 2 / 3, 3 / 4, 11 / 12),
}
# where the acceleration jumps inside (0, 1), with p'' left and right of the jump
ACCEL_JUMPS = {
    "trapezoidal": ((1 / 3, 4.5, 0.0), (2 / 3, 0.0, -4.5)),
    "bang-bang": ((1 / 2, 4.0, -4.0),),
}
PIECEWISE = ("trapezoidal", "bang-bang", "s-curve")
# the documented peak coefficients (rate, accel) of profile_peaks
PEAKS = {
    "quintic": (1.875, 10 / math.sqrt(3)),
    "cycloidal": (2.0, 2 * PI),
    "trapezoidal": (1.5, 4.5),
    "bang-bang": (2.0, 4.0),
    "s-curve": (1.5, 6.0),
}


def _unit(profile):
    """The unit move: angle(s) = p(s), rate = p'(s), accel = p''(s), jerk = p'''(s) for s in (0, 1)."""
    return PointToPointMotion(0.0, 1.0, 1.0, profile=profile)


def _away_from_breaks(profile, s, margin):
    """The s of the array that lie at least margin from 0, 1 and every break of the profile."""
    points = np.asarray((0.0, *BREAKS[profile], 1.0))
    return s[np.min(np.abs(s[:, None] - points[None, :]), axis=1) > margin]


def test_profiles_registered():
    assert PROFILES == ("quintic", "cycloidal", "trapezoidal", "bang-bang", "s-curve")
    for profile in PROFILES:
        assert isinstance(PointToPointMotion(0, 1, 1, profile=profile), InputMotion)


@pytest.mark.parametrize("profile", PROFILES)
def test_profile_end_values_exact(profile):
    m = _unit(profile)
    assert m.angle(0.0) == 0.0 and m.angle(1.0) == 1.0 and m.angle(0.5) == 0.5
    # a general move lands exactly on its ends
    g = PointToPointMotion(0.3, -1.1, 1.7, t_start=0.4, profile=profile)
    assert g.angle(0.4) == 0.3 and g.angle(g.t_stop) == -1.1


@pytest.mark.parametrize(
    "profile, s, p, dp",
    [
        ("trapezoidal", 1 / 3, 1 / 4, 3 / 2),
        ("trapezoidal", 2 / 3, 3 / 4, 3 / 2),
        ("trapezoidal", 1 / 6, 1 / 16, 3 / 4),
        ("bang-bang", 1 / 4, 1 / 8, 1.0),
        ("bang-bang", 3 / 4, 7 / 8, 1.0),
        ("s-curve", 1 / 12, 1 / 144, 1 / 4),
        ("s-curve", 1 / 4, 19 / 144, 5 / 4),
        ("s-curve", 1 / 3, 1 / 4, 3 / 2),
        ("s-curve", 3 / 4, 125 / 144, 5 / 4),
        ("s-curve", 11 / 12, 143 / 144, 1 / 4),
    ],
)
def test_piecewise_profile_values(profile, s, p, dp):
    m = _unit(profile)
    assert m.angle(s) == pytest.approx(p, rel=1e-15, abs=1e-16)
    assert m.rate(s) == pytest.approx(dp, rel=1e-14)


def test_piecewise_segments_join_exactly():
    """The segment cubics, read back as rationals, join with C^1 (C^2 for the s-curve) and end at 1."""
    from fractions import Fraction

    from beam_env.physics.linkage import _PIECEWISE

    for profile, pw in _PIECEWISE.items():
        breaks = [Fraction(b).limit_denominator(144) for b in pw.breaks]
        coeffs = [[Fraction(c).limit_denominator(144) for c in row] for row in pw.coeffs[0]]
        assert [float(c) for row in coeffs for c in row] == list(pw.coeffs[0].ravel())

        def p(k, s, n, breaks=breaks, coeffs=coeffs, pw=pw):
            """n-th derivative of segment k at the rational s."""
            x = 1 - s if pw.mirrored[k] else s
            c = coeffs[k]
            d = [c[0] + c[1] * x + c[2] * x**2 + c[3] * x**3, c[1] + 2 * c[2] * x + 3 * c[3] * x**2]
            d += [2 * c[2] + 6 * c[3] * x, 6 * c[3]]
            if pw.mirrored[k]:
                return 1 - d[0] if n == 0 else (-1) ** (n + 1) * d[n]
            return d[n]

        assert breaks[0] == 0 and p(0, Fraction(0), 0) == 0 and p(len(breaks) - 1, Fraction(1), 0) == 1
        assert p(0, Fraction(0), 1) == 0 and p(len(breaks) - 1, Fraction(1), 1) == 0
        orders = 3 if profile == "s-curve" else 2
        for k in range(1, len(breaks)):
            for n in range(orders):
                assert p(k - 1, breaks[k], n) == p(k, breaks[k], n), (profile, k, n)
        if profile == "s-curve":
            assert p(0, Fraction(0), 2) == 0 and p(len(breaks) - 1, Fraction(1), 2) == 0
            assert breaks == [Fraction(k, 12) for k in (0, 1, 3, 4, 8, 9, 11)]
            jerks = [
                p(k, (breaks[k] + (breaks[k + 1] if k + 1 < len(breaks) else 1)) / 2, 3) for k in range(7)
            ]
            assert jerks == [72, 0, -72, 0, -72, 0, 72]


@settings(max_examples=200, deadline=None)
@given(profile=st.sampled_from(PROFILES), s=st.floats(0.0, 1.0))
def test_property_profile_symmetric_and_bounded(profile, s):
    m = _unit(profile)
    p, q = float(m.angle(s)), float(m.angle(1.0 - s))
    # the piecewise profiles stay in [0, 1] exactly; the quintic rounds to 1 + 1.3e-15 at s = 1 - ulp
    slack = 0.0 if profile in PIECEWISE else 4e-15
    assert -slack <= p <= 1.0 + slack
    # 1 - s is rounded for s < 1/2 (by at most 2^-54; p' <= 2); the quintic's polynomial in s
    # rounds by a few ulp near s = 1
    assert abs(q - (1.0 - p)) <= (4e-16 if profile in PIECEWISE else 4e-15)
    assert float(m.rate(s)) == pytest.approx(float(m.rate(1.0 - s)), abs=1e-14)
    # the acceleration is odd about s = 1/2 (away from the ends, at rest, and the breaks, right-hand)
    if _away_from_breaks(profile, np.array([s]), 1e-12).size:
        assert float(m.accel(s)) == pytest.approx(-float(m.accel(1.0 - s)), abs=1e-12)


@settings(max_examples=100, deadline=None)
@given(profile=st.sampled_from(PROFILES), s=st.lists(st.floats(0.0, 1.0), min_size=2, max_size=50))
def test_property_profile_monotone(profile, s):
    s = np.sort(np.concatenate([np.asarray(s), np.asarray(BREAKS[profile])]))
    m = _unit(profile)
    # monotone to the polynomial's rounding (a few ulp of the O(1) angle; s = 1 - 1e-16 vs 1: -1.3e-15)
    assert np.all(np.diff(m.angle(s)) >= -1e-14)
    assert np.all(m.rate(s) >= 0.0)


@settings(max_examples=60, deadline=None)
@given(
    profile=st.sampled_from(PROFILES),
    start=st.floats(-3.0, 3.0),
    stop=st.floats(-3.0, 3.0),
    duration=st.floats(0.05, 3.0),
    t_start=st.floats(-1.0, 2.0),
)
def test_property_derivatives_match_central_differences(profile, start, stop, duration, t_start):
    m = PointToPointMotion(start, stop, duration, t_start=t_start, profile=profile)
    hs = 1e-4  # step in s; the five-point stencil spans 2 hs either side
    s = _away_from_breaks(profile, np.linspace(0.0, 1.0, 401), 3 * hs)
    t, h = t_start + duration * s, hs * duration
    d = abs(stop - start)
    scale = 1.0 + abs(start) + abs(stop)
    # the piecewise cubics are differentiated exactly by the stencil: only rounding is left, ~eps q / h
    tol = 1e-12 * scale / hs + 1e-9 * d
    np.testing.assert_allclose(m.rate(t) * duration, _fd4(m.angle, t, h) * duration, rtol=0, atol=tol)
    tol = 1e-12 * (1.0 + d) / hs + 1e-8 * d
    np.testing.assert_allclose(m.accel(t) * duration**2, _fd4(m.rate, t, h) * duration**2, rtol=0, atol=tol)
    tol = 1e-11 * (1.0 + d) / hs + 1e-7 * d
    np.testing.assert_allclose(m.jerk(t) * duration**3, _fd4(m.accel, t, h) * duration**3, rtol=0, atol=tol)


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("start, stop, duration, t_start", [(0.3, -1.1, 1.7, 0.4), (-2.0, 1.0, 0.06, 5.0)])
def test_profile_integrals(profile, start, stop, duration, t_start):
    m = PointToPointMotion(start, stop, duration, t_start=t_start, profile=profile)
    points = [t_start + duration * b for b in BREAKS[profile]] or None
    a, b = t_start, m.t_stop
    d = abs(stop - start)

    def integral(f, scale):
        return quad(lambda x: float(f(x)), a, b, points=points, epsabs=1e-12 * scale, epsrel=0, limit=200)[0]

    assert integral(m.rate, d) == pytest.approx(stop - start, rel=1e-11)
    assert abs(integral(m.accel, d / duration)) < 1e-11 * d / duration
    # the jerk integrates to the net change of the acceleration inside: 0, except for the profiles
    # whose acceleration jumps (their jerk leaves the impulses out; it is 0 everywhere)
    assert abs(integral(m.jerk, d / duration**2)) < 1e-10 * d / duration**2


@pytest.mark.parametrize("profile", PROFILES)
def test_profile_peaks_match_dense_sampling(profile):
    rate_coeff, accel_coeff = profile_peaks(profile)
    assert (rate_coeff, accel_coeff) == pytest.approx(PEAKS[profile], rel=1e-15)
    s = np.linspace(0.0, 1.0, 240_001)  # contains every break and the quintic's s = 1/2
    m = _unit(profile)
    rate, accel = np.abs(m.rate(s)), np.abs(m.accel(s))
    assert rate.max() == pytest.approx(rate_coeff, rel=1e-12)
    assert accel.max() == pytest.approx(accel_coeff, rel=1e-9)
    assert rate.max() <= rate_coeff * (1 + 1e-14) and accel.max() <= accel_coeff * (1 + 1e-14)
    # a general move: coeff * A / T and coeff * A / T^2
    start, stop, T = 0.3, -1.1, 1.7
    g = PointToPointMotion(start, stop, T, t_start=0.4, profile=profile)
    t = 0.4 + T * s
    assert np.abs(g.rate(t)).max() == pytest.approx(rate_coeff * 1.4 / T, rel=1e-9)
    assert np.abs(g.accel(t)).max() == pytest.approx(accel_coeff * 1.4 / T**2, rel=1e-9)


def test_profile_peaks_closed_forms():
    assert profile_peaks("quintic") == (1.875, 10 / math.sqrt(3))
    assert profile_peaks("quintic")[1] == pytest.approx(5.7735, abs=1e-4)
    assert profile_peaks("cycloidal") == (2.0, 2 * PI)
    assert profile_peaks("trapezoidal") == (1.5, 4.5)
    assert profile_peaks("bang-bang") == (2.0, 4.0)
    assert profile_peaks("s-curve") == (1.5, 6.0)
    # the s-curve's jerk is 72 A / T^3 on its ramps
    m = PointToPointMotion(1.0, 3.0, 2.0, profile="s-curve")
    t = np.array([0.0, 0.1, 0.6, 0.75, 1.4, 1.9, 2.0])  # s = 0, 1/20, 3/10, 3/8, 7/10, 19/20, 1
    np.testing.assert_array_equal(m.jerk(t), 72 * 2.0 / 8 * np.array([1, 1, -1, 0, -1, 1, 1]))


@pytest.mark.parametrize("bad", ["cubic", "Quintic", "", None, 3])
def test_profile_peaks_unknown_profile(bad):
    with pytest.raises(ValueError, match=r"profile must be one of .*s-curve"):
        profile_peaks(bad)


@pytest.mark.parametrize("profile", ["trapezoidal", "bang-bang"])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_accel_jumps_take_the_right_hand_limit(profile, sign):
    # T = 1 and t_start = 0: s = t exactly, so t can be the break's double and its neighbours
    T, d = 1.0, sign * 0.9
    m = PointToPointMotion(0.5, 0.5 + d, T, profile=profile)
    c = d / T**2
    for s_break, left, right in ACCEL_JUMPS[profile]:
        tb = s_break
        below = np.nextafter(tb, -math.inf)
        assert float(m.accel(tb)) == pytest.approx(right * c, rel=1e-15, abs=0)
        assert float(m.accel(below)) == pytest.approx(left * c, rel=1e-15, abs=0)
        assert float(m.accel(np.nextafter(tb, math.inf))) == pytest.approx(right * c, rel=1e-15, abs=0)
        # a longer move whose breaks fall at integer times: T = 3 (2), where t / T is the break's double
        long_T = 3.0 if profile == "trapezoidal" else 2.0
        g = PointToPointMotion(0.5, 0.5 + d, long_T, profile=profile)
        assert round(s_break * long_T) / long_T == s_break
        assert float(g.accel(round(s_break * long_T))) == pytest.approx(right * d / long_T**2, rel=1e-15)
        _, _, acc = m.motion(np.array([below, tb]))
        np.testing.assert_array_equal(acc, [m.accel(below), m.accel(tb)])
        # the rate and the angle are continuous through the jump
        assert float(m.rate(tb)) == pytest.approx(float(m.rate(below)), rel=1e-14)
        assert float(m.angle(tb)) == pytest.approx(float(m.angle(below)), rel=1e-15)
    # the ends are at rest (the jumps from and to 0 happen there): exactly 0 at t_start and t_stop
    assert m.accel(0.0) == 0.0 and m.accel(T) == 0.0 and m.rate(0.0) == 0.0 and m.rate(T) == 0.0
    assert abs(float(m.accel(1e-12))) == pytest.approx(PEAKS[profile][1] * abs(c), rel=1e-15)
    assert abs(float(m.accel(np.nextafter(T, 0.0)))) == pytest.approx(PEAKS[profile][1] * abs(c), rel=1e-15)
    # between the jumps the acceleration is exactly constant and the jerk exactly 0
    t = np.linspace(0.0, T, 3001)
    np.testing.assert_array_equal(m.jerk(t), 0.0)
    assert set(np.unique(m.accel(t) / c).round(12)) <= {0.0, 4.5, -4.5, 4.0, -4.0}


def test_s_curve_accel_continuous():
    start, stop, T, t0 = 0.2, 1.4, 1.2, 0.3
    m = PointToPointMotion(start, stop, T, t_start=t0, profile="s-curve")
    c = (stop - start) / T**2
    jerk = 72 * (stop - start) / T**3
    for b in (0.0, *BREAKS["s-curve"], 1.0):
        tb = t0 + T * b
        for delta in (1e-6, 1e-9):
            left, right = m.accel(tb - delta * T), m.accel(tb + delta * T)
            assert abs(left - right) <= jerk * 2 * delta * T * (1 + 1e-6) + 1e-12 * c
    # a dense sample: the largest step in the acceleration is the jerk times the sample step
    t = np.linspace(t0 - 0.1, t0 + T + 0.1, 200_001)
    assert np.max(np.abs(np.diff(m.accel(t)))) <= jerk * (t[1] - t[0]) * (1 + 1e-6)
    assert np.max(np.abs(np.diff(m.accel(t)))) > 0.5 * jerk * (t[1] - t[0])
    # the acceleration phase: ramps of T/12, constant 6 A/T^2 in between, 0 in the cruise
    np.testing.assert_allclose(m.accel(t0 + T * np.array([1 / 12, 1 / 6, 1 / 4])), 6 * c, rtol=1e-13)
    np.testing.assert_allclose(m.accel(t0 + T * np.array([1 / 3, 1 / 2, 0.6])), 0.0, atol=1e-13 * c)
    np.testing.assert_allclose(
        m.rate(t0 + T * np.array([1 / 3, 1 / 2, 0.6])), 1.5 * (stop - start) / T, rtol=1e-14
    )


@pytest.mark.parametrize("profile", PIECEWISE)
def test_piecewise_profile_outside_at_rest(profile):
    m = PointToPointMotion(0.3, -1.1, 2.0, t_start=0.5, profile=profile)  # s exact at both ends
    before = np.linspace(-2.0, 0.5, 20)
    after = np.linspace(m.t_stop, 5.0, 20)
    np.testing.assert_array_equal(m.angle(before), 0.3)
    np.testing.assert_array_equal(m.angle(after), -1.1)
    for f in (m.rate, m.accel):
        np.testing.assert_array_equal(f(before), 0.0)
        np.testing.assert_array_equal(f(after), 0.0)
    np.testing.assert_array_equal(m.jerk(before[:-1]), 0.0)
    np.testing.assert_array_equal(m.jerk(after[1:]), 0.0)
    # the jerk on the closed interval: the first segment at t_start, the last at t_stop
    j = 72 * -1.4 / 2.0**3 if profile == "s-curve" else 0.0
    assert m.jerk(0.5) == pytest.approx(j, rel=1e-14) and m.jerk(m.t_stop) == pytest.approx(j, rel=1e-14)
    assert m.angle(0.3).shape == () and m.accel(np.zeros((2, 3))).shape == (2, 3)


def test_point_to_point_validation():
    with pytest.raises(ValueError, match=r"PointToPointMotion\.duration"):
        PointToPointMotion(0.0, 1.0, 0.0)
    with pytest.raises(ValueError, match=r"PointToPointMotion\.duration"):
        PointToPointMotion(0.0, 1.0, -1.0)
    with pytest.raises(ValueError, match=r"PointToPointMotion\.stop"):
        PointToPointMotion(0.0, math.nan, 1.0)
    with pytest.raises(ValueError, match=r"PointToPointMotion\.t_start"):
        PointToPointMotion(0.0, 1.0, 1.0, t_start=math.inf)
    with pytest.raises(ValueError, match=r"PointToPointMotion\.profile"):
        PointToPointMotion(0.0, 1.0, 1.0, profile="cubic")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"PointToPointMotion\.profile must be one of .*'s-curve'.*'scurve'"):
        PointToPointMotion(0.0, 1.0, 1.0, profile="scurve")  # type: ignore[arg-type]


# ---------------------------------------------------------------- property tests
lengths = st.floats(0.05, 2.0)
angles = st.floats(-10.0, 10.0)
rates = st.floats(-5.0, 5.0)


def _check_rate_loops(lk, th1, w1, al1, th3, w3, al3, k, tol):
    """The loop differentiated once and twice in time holds with the returned rates."""
    inputs = (th1, w1, al1, th3, w3, al3)
    th1, w1, al1, th3, w3, al3 = np.broadcast_arrays(*(np.asarray(v, float) for v in inputs))
    terms_v = [
        (lk.l1 * w1, th1), (lk.l2 * k.theta2_dot, k.theta2),
        (lk.l4 * k.theta_dot, k.theta), (-lk.l3 * w3, th3),
    ]  # fmt: skip
    vel = sum(np.stack(_n(a)) * c for c, a in terms_v)
    terms_a = [
        (lk.l1, al1, w1, th1), (lk.l2, k.theta2_ddot, k.theta2_dot, k.theta2),
        (lk.l4, k.theta_ddot, k.theta_dot, k.theta), (-lk.l3, al3, w3, th3),
    ]  # fmt: skip
    acc = sum(c * (al * np.stack(_n(a)) - w**2 * np.stack(_e(a))) for c, al, w, a in terms_a)
    scale_v = sum(np.abs(c) for c, _ in terms_v)
    scale_a = sum(np.abs(c) * (np.abs(al) + w**2) for c, al, w, _ in terms_a)
    assert np.all(np.abs(vel) <= tol * (1 + scale_v))
    assert np.all(np.abs(acc) <= tol * (1 + scale_a))


@settings(max_examples=150, deadline=None)
@given(lengths, lengths, lengths, lengths, angles, angles, st.sampled_from([1, -1]))
def test_property_closure_or_error(l1, l2, l3, l4, th1, th3, branch):
    lk = FourBarLinkage(l1, l2, l3, l4)
    d = math.hypot(l3 * math.cos(th3) - l1 * math.cos(th1), l3 * math.sin(th3) - l1 * math.sin(th1))
    lo, hi = abs(l2 - l4), l2 + l4
    margin = 1e-9
    if d < lo - margin or d > hi + margin:
        with pytest.raises(ValueError, match="cannot close"):
            lk.solve(th1, th3, branch=branch)
        return
    assume(lo + margin < d < hi - margin)
    th2, th = lk.solve(th1, th3, branch=branch)
    assert np.max(np.abs(lk.closure_residual(th1, th2, th3, th))) < 1e-12 * (l1 + l2 + l3 + l4)
    assert th1 - 2 * PI - 1e-12 <= th <= th1 + 1e-12
    assert th3 - PI - 1e-12 <= th2 <= th3 + PI + 1e-12


@settings(max_examples=150, deadline=None)
@given(*([lengths] * 4), angles, angles, *([rates] * 4), st.sampled_from([1, -1]))
def test_property_rates_satisfy_differentiated_loop(l1, l2, l3, l4, th1, th3, w1, al1, w3, al3, branch):
    lk = FourBarLinkage(l1, l2, l3, l4)
    d = math.hypot(l3 * math.cos(th3) - l1 * math.cos(th1), l3 * math.sin(th3) - l1 * math.sin(th1))
    assume(abs(l2 - l4) + 1e-6 < d < l2 + l4 - 1e-6)
    k = lk.kinematics(th1, w1, al1, th3, w3, al3, branch=branch)
    sin_toggle = abs(math.sin(k.theta2 - k.theta))
    assume(sin_toggle > 0.05)  # away from the singular (toggle) configurations
    _check_rate_loops(lk, th1, w1, al1, th3, w3, al3, k, tol=1e-11 / sin_toggle**2)
    # Eq 13 is Eq 12 applied to Eq 11
    eq13 = l3 * (w3**2 * math.sin(k.theta - th3) + al3 * math.cos(k.theta - th3))
    assert abs(k.a_B_t - eq13) <= 1e-12 * (1 + l3 * (w3**2 + abs(al3)))


@settings(max_examples=100, deadline=None)
@given(st.floats(0.05, 2.0), st.floats(0.05, 2.0), angles, angles, rates, rates, rates, rates)
def test_property_parallelogram(a, b, th1, th3, w1, al1, w3, al3):
    lk = FourBarLinkage(a, b, b, a)
    k = lk.kinematics(th1, w1, al1, th3, w3, al3)
    assert k.theta == th1 - PI and k.theta2 == th3  # Eq 95 and the parallel coupler
    assert (k.theta_dot, k.theta_ddot, k.theta2_dot, k.theta2_ddot) == (w1, al1, w3, al3)
    assert np.max(np.abs(lk.closure_residual(th1, k.theta2, th3, k.theta))) < 1e-12 * (a + b)
    # crossed branch; a rhombus (a == b) with theta1 = theta3 puts J1 on B: indeterminate, an error
    try:
        th2x, thx = lk.solve(th1, th3, branch=-1)
    except ValueError as err:
        assert "indeterminate" in str(err)
        assert math.hypot(b * math.cos(th3) - a * math.cos(th1), b * math.sin(th3) - a * math.sin(th1)) < 1e-9
    else:
        assert np.max(np.abs(lk.closure_residual(th1, th2x, th3, thx))) < 1e-12 * (a + b)
    if w3 == 0.0 and al3 == 0.0:
        assert k.a_B_t == 0.0  # Eq 96


@settings(max_examples=100, deadline=None)
@given(
    st.floats(-5, 5), st.floats(-5, 5), st.floats(0.01, 10), st.floats(-5, 5),
    st.sampled_from(PROFILES), st.lists(st.floats(-20, 20), min_size=1, max_size=20),
)  # fmt: skip
@example(0.0, 1.0, 1.0, 5e-324, "quintic", [0.0])  # s underflows to -0.0 just before t_start
def test_property_point_to_point_stays_between_and_monotone(start, stop, T, t0, profile, ts):
    m = PointToPointMotion(start, stop, T, t_start=t0, profile=profile)
    t = np.sort(np.asarray(ts))
    q = m.angle(t)
    lo, hi = min(start, stop), max(start, stop)
    tol = 1e-12 * (1 + abs(start) + abs(stop))
    assert np.all((q >= lo - tol) & (q <= hi + tol))
    assert np.all(np.diff(q) * np.sign(stop - start) >= -tol)
    assert np.all(m.rate(t) * (stop - start) >= 0)
    outside = (t < t0) | (t > t0 + T)
    for f in (m.rate, m.accel, m.jerk):
        assert not np.any(f(t)[outside])
