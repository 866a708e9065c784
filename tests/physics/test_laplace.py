"""Tests of beam_env.physics.reference.laplace, the paper's Laplace-transform route (Eqs 24-48, 79-89, 99).

The references here are independent of the module: closed-form static deflections, the tip-mass
cantilever table of NOTES.md, and a modal series built in this file from the exact frequency equation
``1 + cos L cosh L + alpha L (cos L sinh L - sin L cosh L) = 0`` and the textbook mode shapes
``cosh z - cos z - sigma (sinh z - sin z)``, evaluated in a form that does not cancel for large L.
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from scipy.optimize import brentq

from beam_env.physics.params import BeamParams
from beam_env.physics.reference import laplace as lp

G = 9.81


# ------------------------------------------------------------------ independent modal reference
def tip_mass_eigenvalues(alpha: float, n: int) -> np.ndarray:
    """First n roots L of the tip-mass cantilever frequency equation (divided by cosh L)."""

    def h(L):
        return 1 / np.cosh(L) + np.cos(L) + alpha * L * (np.cos(L) * np.tanh(L) - np.sin(L))

    grid = np.linspace(1e-3, (n + 1.5) * np.pi, 200 * (n + 2))
    v = h(grid)
    idx = np.nonzero(np.sign(v[:-1]) != np.sign(v[1:]))[0][:n]
    assert len(idx) == n
    return np.array([brentq(h, grid[i], grid[i + 1], xtol=1e-15, rtol=1e-15) for i in idx])


def mode_shape(L: float, z):
    """Phi, Phi', Phi'', Phi''' (d/dz) of cosh z - cos z - sig (sinh z - sin z), sig from Phi''(L) = 0."""
    sh = np.sinh(L) + np.sin(L)
    sig = (np.cosh(L) + np.cos(L)) / sh
    one_minus_sig = (np.sin(L) - np.cos(L) - np.exp(-L)) / sh  # sinh L - cosh L = -exp(-L), exactly
    e_part = 0.5 * (one_minus_sig * np.exp(z) + (1 + sig) * np.exp(-z))  # cosh z - sig sinh z
    f_part = 0.5 * (one_minus_sig * np.exp(z) - (1 + sig) * np.exp(-z))  # sinh z - sig cosh z
    c, s = np.cos(z), np.sin(z)
    return e_part - c + sig * s, f_part + s + sig * c, e_part + c - sig * s, f_part - s - sig * c, sig


def mode_integrals(L: float):
    """int_0^1 Phi(L u) du and int_0^1 Phi(L u)^2 du (the latter by the boundary-term identity)."""

    def bnd(z):
        p0, p1, p2, p3, _ = mode_shape(L, z)
        return (3 * p0 * p3 - p1 * p2 + z * (p0**2 - 2 * p1 * p3 + p2**2)) / (4 * L)

    p0, p1, p2, p3, sig = mode_shape(L, L)
    i1 = (p3 + 2 * sig) / L  # [sinh - sin - sig (cosh + cos)]_0^L / L
    return i1, bnd(L) - bnd(0.0)


def step_modes(
    params: BeamParams, a0: float, n_modes: int = 60, tip_load: bool = True, x: float | None = None
):
    """omega_n and c_n with y(x, t) = sum_n c_n (1 - cos omega_n t) for a(t) = a0 * step(t), undamped.

    The load is -m a0 on the beam and (if tip_load) -m_p a0 on the payload.
    """
    EI, m, l, M = params.flexural_rigidity, params.mass_per_length, params.length, params.tip_mass
    x = l if x is None else x
    out = []
    for L in tip_mass_eigenvalues(M / (m * l), n_modes):
        phi_l = mode_shape(L, L)[0]
        phi_x = mode_shape(L, L * x / l)[0]
        i1, i2 = mode_integrals(L)
        norm = m * l * i2 + M * phi_l**2
        force = -a0 * (m * l * i1 + (M * phi_l if tip_load else 0.0))
        w = L**2 * math.sqrt(EI / (m * l**4))
        out.append((w, phi_x * force / (norm * w**2)))
    return np.array(out)


def modal_step(modes: np.ndarray, t, zeta=None) -> np.ndarray:
    """sum_n c_n * (unit step response of mode n), zeta_n per mode (None: undamped)."""
    t = np.atleast_1d(np.asarray(t, dtype=float))[:, None]
    w, c = modes[:, 0][None, :], modes[:, 1][None, :]
    if zeta is None:
        return (c * (1 - np.cos(w * t))).sum(axis=1)
    z = np.asarray(zeta)[None, :]
    root = np.sqrt(z.astype(complex) ** 2 - 1)
    sp, sm = w * (-z + root), w * (-z - root)  # poles of s^2 + 2 z w s + w^2
    unit = 1 + (sm * np.exp(sp * t) - sp * np.exp(sm * t)) / (sp - sm)
    return (c * unit.real).sum(axis=1)


def cantilever_static_tip(params: BeamParams, a0: float, alpha0: float = 0.0) -> float:
    """Closed-form static tip deflection under q = -m (a0 + x alpha0) and -m_p (a0 + l alpha0) at the tip."""
    EI, m, l, M = params.flexural_rigidity, params.mass_per_length, params.length, params.tip_mass
    uniform = m * a0 * l**4 / (8 * EI)
    linear = 11 * m * alpha0 * l**5 / (120 * EI)  # triangular load, m alpha0 l at the tip
    tip = M * (a0 + l * alpha0) * l**3 / (3 * EI)
    return -(uniform + linear + tip)


@pytest.fixture(scope="module")
def beam() -> BeamParams:
    """The paper's beam without the block: a cantilever with tip mass ratio 2/3."""
    return BeamParams.paper(block_mass_per_length=0.0, damping_ratio=0.0)


# -------------------------------------------------------------------------------- the transform
def test_particular_solution_and_conditions_hold_on_every_segment():
    """Y solves EI Y'''' + mu s^2 Y = mu (s f1 + f2 - A - x Th) with mu = m and m + m_b, and every
    boundary / interface condition, at high precision (Y'''' by a central difference of Y''')."""
    p = BeamParams.paper(block_length=0.2, damping_ratio=0.0)
    EI, l, M = p.flexural_rigidity, p.length, p.tip_mass
    x0, s = 0.45, mpmath.mpc(40, 700)
    f1, f2 = (0.0, 0.0, 1e-4, -3e-5), (0.0, 0.0, -2e-3, 1e-3)
    A, Th = lp.cosine_transform(G, 2.0), lp.constant_transform(0.7)
    kw = dict(f1_coeffs=f1, f2_coeffs=f2, accel_transform=A, theta_ddot_transform=Th, dps=50)

    def y(x, d=0):
        return lp.transformed_deflection(p, "mass", x0, x, s, derivative=d, **kw)

    with mpmath.workdps(50):
        for x, mu in (
            (0.2, p.mass_per_length),
            (0.45, p.mass_per_length + p.block_mass_per_length),
            (0.8, p.mass_per_length),
        ):
            xp, xm = x + 1e-9, x - 1e-9  # floats: divide by their exact difference
            y4 = (y(xp, 3) - y(xm, 3)) / (mpmath.mpf(xp) - mpmath.mpf(xm))
            fx = sum(c * x**k for k, c in enumerate(f1)), sum(c * x**k for k, c in enumerate(f2))
            rhs = mu * (s * fx[0] + fx[1] - A(s) - x * Th(s))
            assert abs(EI * y4 + mu * s**2 * y(x) - rhs) < 1e-12 * abs(rhs)
        scale = abs(y(l))
        assert abs(y(0.0)) < 1e-30 * scale and abs(y(0.0, 1)) < 1e-30 * scale
        assert abs(y(l, 2)) < 1e-25 * scale
        f1l, f2l = mpmath.fsum(map(mpmath.mpf, f1)), mpmath.fsum(map(mpmath.mpf, f2))  # at x = l = 1
        tip = M * (s**2 * y(l) - s * f1l - f2l + A(s) + l * Th(s))
        assert abs(EI * y(l, 3) - tip) < 1e-25 * abs(tip)
        for edge in (x0 - 0.1, x0 + 0.1):  # continuity of Y..Y''' at the block edges
            left = float(np.nextafter(edge, 0.0))
            for d in range(4):
                assert abs(y(left, d) - y(edge, d)) < 1e-12 * abs(y(edge, d))


def test_support_conditions():
    p = BeamParams.paper(damping_ratio=0.0)
    x0, s = 0.6, mpmath.mpc(-30, 900)
    kw = dict(
        accel_transform=lp.constant_transform(G),
        theta_ddot_transform=lp.constant_transform(2.0),
        f1_coeffs=(0, 0, 1e-3, -1e-3),
        dps=40,
    )

    def y(x, d=0):
        return lp.transformed_deflection(p, "support", x0, x, s, derivative=d, **kw)

    left = float(np.nextafter(x0, 0.0))
    scale = abs(y(p.length))
    assert abs(y(x0)) < 1e-30 * scale and abs(y(left)) < 1e-14 * scale
    for d in (1, 2):
        assert abs(y(left, d) - y(x0, d)) < 1e-12 * abs(y(x0, d))
    assert abs(y(left, 3) - y(x0, 3)) > 1e-3 * abs(y(x0, 3))  # the reaction: a jump of the shear


@pytest.mark.parametrize("kind,x0", [("mass", 0.5), ("mass", 0.005), ("mass", 0.995), ("support", 0.3)])
def test_double_matches_mp(kind, x0):
    p = BeamParams.paper(damping_ratio=0.0)
    s = np.array([5 + 300j, 2e3 + 4e4j, -1e4 + 3e5j, 800 - 20j])
    kw = dict(
        accel_transform=lp.cosine_transform(G, 1.0),
        theta_ddot_transform=lp.constant_transform(1.0),
        f1_coeffs=(0, 0, -1e-3, 3e-4),
        f2_coeffs=(0, 0, 1e-2),
        kelvin_voigt=1e-4,
    )
    yd = lp.transformed_deflection(p, kind, x0, 0.9, s, precision="double", **kw)
    ym = lp.transformed_deflection(p, kind, x0, 0.9, s, dps=30, **kw)
    ym = np.array([complex(v) for v in ym])
    np.testing.assert_allclose(yd, ym, rtol=1e-11, atol=0)


# ------------------------------------------------------------------------- (a) the static limit
def _final_value(p, kind, x0, x, a0, alpha0):
    s = mpmath.mpf("1e-7")  # s / omega_1 ~ 1e-9: the O(s^2) term of s Y is ~1e-18 relative
    y = lp.transformed_deflection(
        p,
        kind,
        x0,
        x,
        s,
        accel_transform=lp.constant_transform(a0),
        theta_ddot_transform=lp.constant_transform(alpha0),
        dps=60,
    )
    return float((s * y).real)


@pytest.mark.parametrize("a0,alpha0", [(G, 0.0), (0.0, 3.0), (-4.0, 1.5)])
def test_final_value_is_cantilever_static_deflection(beam, a0, alpha0):
    expected = cantilever_static_tip(beam, a0, alpha0)
    for x0 in (0.005, 0.5):  # m_b = 0: the block position must not matter
        got = _final_value(beam, "mass", x0, beam.length, a0, alpha0)
        assert got == pytest.approx(expected, rel=1e-12)


def test_final_value_with_block_is_influence_integral():
    """m_b > 0: tip deflection = int q(xi) G(xi) dxi + tip load, G(xi) = xi^2 (3l - xi) / (6 EI)."""
    p = BeamParams.paper(damping_ratio=0.0, block_length=0.1)
    EI, l, m, M = p.flexural_rigidity, p.length, p.mass_per_length, p.tip_mass
    a0, alpha0, x0 = G, 2.0, 0.3
    green = np.polynomial.Polynomial([0, 0, 3 * l, -1]) / (6 * EI)

    def load_integral(mu, a, b):  # int_a^b -mu (a0 + alpha0 xi) G(xi) dxi
        antider = (-mu * np.polynomial.Polynomial([a0, alpha0]) * green).integ()
        return antider(b) - antider(a)

    a, b = x0 - p.block_length / 2, x0 + p.block_length / 2
    expected = (
        load_integral(m, 0, l)
        + load_integral(p.block_mass_per_length, a, b)
        - M * (a0 + l * alpha0) * l**3 / (3 * EI)
    )
    assert _final_value(p, "mass", x0, l, a0, alpha0) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("x0", [0.3, 0.7, 0.95])
def test_final_value_is_propped_cantilever_static_deflection(x0):
    """Clamped at 0, pinned at x0 = a, overhang c = l - a; uniform w = m a0 and tip P = m_p a0 (down).

    Tip deflection = theta(a) c - w c^4 / (8 EI) - P c^3 / (3 EI), where the slope at the pin of the
    propped span is w a^3 / (48 EI) - M_a a / (4 EI) with the overhang's moment M_a = w c^2 / 2 + P c.
    """
    p = BeamParams.paper(damping_ratio=0.0)
    EI, l = p.flexural_rigidity, p.length
    w, P = p.mass_per_length * G, p.tip_mass * G
    a, c = x0, l - x0
    m_a = w * c**2 / 2 + P * c
    slope = w * a**3 / (48 * EI) - m_a * a / (4 * EI)
    expected = slope * c - w * c**4 / (8 * EI) - P * c**3 / (3 * EI)
    assert _final_value(p, "support", x0, l, G, 0.0) == pytest.approx(expected, rel=1e-12)
    # inside the span the propped cantilever under the end moment and the uniform load:
    xm = a / 2
    y_w = -w * xm**2 * (3 * a**2 - 5 * a * xm + 2 * xm**2) / (48 * EI)
    y_m = m_a * xm**2 * (a - xm) / (4 * EI * a)  # the overhang's hogging moment lifts the span
    got = _final_value(p, "support", x0, xm, G, 0.0)
    assert got == pytest.approx(y_w + y_m, rel=1e-12)


# --------------------------------------------------------------------------------- (b) the poles
TABLE = {
    0.0: (1.875104, 4.694091, 7.854757),
    0.5: (1.419964, 4.111133, 7.190335),
    1.0: (1.247917, 4.031139, 7.134132),
}


@pytest.mark.parametrize("alpha", sorted(TABLE))
def test_determinant_roots_match_tip_mass_table(alpha):
    p = BeamParams.paper(block_mass_per_length=0.0, damping_ratio=0.0).replace(tip_mass=alpha * 3.0)
    scale = p.frequency_scale
    for L_ref in TABLE[alpha]:
        w = brentq(
            lambda om: lp.frequency_determinant(p, "mass", 0.37, om),
            (L_ref - 0.01) ** 2 * scale,
            (L_ref + 0.01) ** 2 * scale,
            xtol=1e-12,
            rtol=1e-15,
        )
        assert math.sqrt(w / scale) == pytest.approx(L_ref, abs=1e-6)
    roots = lp.frequency_roots(p, "mass", 0.37, (TABLE[alpha][-1] + 0.5) ** 2 * scale)
    np.testing.assert_allclose(np.sqrt(roots / scale), TABLE[alpha], atol=1e-6)


def test_support_near_tip_approaches_clamped_pinned():
    p = BeamParams.paper(tip_mass=0.0, damping_ratio=0.0)
    scale = p.frequency_scale
    roots = lp.frequency_roots(p, "support", p.length * (1 - 1e-6), 10.5**2 * scale)
    np.testing.assert_allclose(np.sqrt(roots / scale)[:3], [3.926602, 7.068583, 10.210176], rtol=1e-5)


@pytest.mark.parametrize("kind,x0", [("mass", 0.6), ("support", 0.6)])
def test_roots_of_determinant_are_poles_of_the_transform(kind, x0):
    p = BeamParams.paper(damping_ratio=0.0)
    w = lp.frequency_roots(p, kind, x0, 4e4)[:3]
    A = lp.constant_transform(G)
    near = lp.transformed_deflection(
        p, kind, x0, p.length, 1j * w * (1 + 1e-9), accel_transform=A, precision="double"
    )
    away = lp.transformed_deflection(
        p, kind, x0, p.length, 1j * w * 1.03, accel_transform=A, precision="double"
    )
    assert np.all(np.abs(near) > 1e5 * np.abs(away))


# ---------------------------------------------------------------------- (c) the time response
@pytest.fixture(scope="module")
def step_reference(beam):
    modes = step_modes(beam, G, n_modes=60)
    w1 = modes[0, 0]
    peak = 2 * abs(cantilever_static_tip(beam, G))
    assert abs(modes[:, 1].sum() / cantilever_static_tip(beam, G) - 1) < 1e-9  # series converged
    return modes, w1, peak


def test_step_response_mp_dehoog_matches_modal_series(beam, step_reference):
    modes, w1, peak = step_reference
    t = np.array([0.3, 2.0, 4.5, 2 * np.pi, 8.0]) / w1  # the default rule's 1e-4 range: w1 t <= 8
    y = lp.laplace_tip_response(beam, "mass", 0.5, t, accel_transform=lp.constant_transform(G))
    np.testing.assert_allclose(y, modal_step(modes, t), rtol=0, atol=1e-4 * peak)


def test_step_response_double_and_talbot_match_modal_series(beam, step_reference):
    modes, w1, peak = step_reference
    A = lp.constant_transform(G)
    t = np.linspace(0.1, 6.0, 25) / w1  # precision "double": w1 t <= 6
    y = lp.laplace_tip_response(beam, "mass", 0.2, t, accel_transform=A, precision="double")
    np.testing.assert_allclose(y, modal_step(modes, t), rtol=0, atol=1e-4 * peak)
    t2 = np.array([0.5, 2.5, 4.0]) / w1  # talbot, dps=30: w1 t <= 4 (w2 t <= 36 < its reach 38)
    y2 = lp.laplace_tip_response(beam, "mass", 0.5, t2, accel_transform=A, method="talbot")
    np.testing.assert_allclose(y2, modal_step(modes, t2), rtol=0, atol=1e-4 * peak)
    t4 = np.linspace(0.2, 2.0, 5) / w1  # cohen, double: reach 34.5 (but it amplifies past it)
    y4 = lp.laplace_tip_response(beam, "mass", 0.5, t4, accel_transform=A, method="cohen", precision="double")
    np.testing.assert_allclose(y4, modal_step(modes, t4), rtol=0, atol=1e-4 * peak)
    # an explicit degree goes to the rule (here fewer nodes than its default: a shorter reach)
    y5 = lp.laplace_tip_response(beam, "mass", 0.2, t[:8], accel_transform=A, precision="double", degree=20)
    np.testing.assert_allclose(y5, y[:8], rtol=0, atol=1e-4 * peak)
    assert np.max(np.abs(y5 - y[:8])) > 0
    # the segment that vanishes at either end of the block's range changes nothing (m_b = 0)
    for x0 in (beam.block_length / 2, beam.length - beam.block_length / 2):
        y3 = lp.laplace_tip_response(beam, "mass", x0, t[::6], accel_transform=A, precision="double")
        np.testing.assert_allclose(y3, y[::6], rtol=0, atol=1e-5 * peak)  # double precision's noise


def test_response_at_midspan_matches_modal_series(beam):
    modes = step_modes(beam, G, n_modes=60, x=0.5 * beam.length)
    w1 = modes[0, 0]
    peak = 2 * abs(modes[:, 1].sum())
    # modes 2-4 have 1.1e-2, 2.4e-4, 1.0e-4 of the peak at midspan (tip: 1.1e-3, 4e-5, 5e-6), so the
    # double-precision reach (33) must cover omega_4 = 58 omega_1: omega_1 t <= 0.55
    t = np.linspace(0.05, 0.55, 8) / w1
    y = lp.laplace_response(
        beam, "mass", 0.5, 0.5, t, accel_transform=lp.constant_transform(G), precision="double"
    )
    np.testing.assert_allclose(y, modal_step(modes, t), rtol=0, atol=1e-4 * peak)


def test_kelvin_voigt_damping_gives_zeta_proportional_to_omega(beam, step_reference):
    modes, w1, peak = step_reference
    eta = 2 * 0.05 / w1  # zeta_1 = 0.05, zeta_n = eta omega_n / 2 (mode 3 and up overdamped)
    t = np.linspace(0.2, 6.0, 12) / w1
    y = lp.laplace_tip_response(
        beam, "mass", 0.5, t, accel_transform=lp.constant_transform(G), precision="double", kelvin_voigt=eta
    )
    expected = modal_step(modes, t, zeta=eta * modes[:, 0] / 2)
    np.testing.assert_allclose(y, expected, rtol=0, atol=1e-5 * peak)
    assert np.max(np.abs(expected - modal_step(modes, t))) > 1e-2 * peak  # the damping is visible


def test_cosine_load_and_user_callable(beam):
    """Paper's load (Eqs 95-98, corrected): g cos(pi t / 4); also through a scalar-only user callable."""
    A = lp.paper_accel_transform(beam)
    assert complex(A(2.0 + 1.0j)) == pytest.approx(G * (2 + 1j) / ((2 + 1j) ** 2 + np.pi**2 / 16))
    w = np.pi / 4
    modes = step_modes(beam, 1.0, n_modes=40)
    t = np.linspace(0.3, 6.0, 10) / modes[0, 0]
    # modal response to a0 cos(w t) from rest: c_n w_n^2 (cos w t - cos w_n t) / (w_n^2 - w^2)
    wn, cn = modes[:, 0][None, :], modes[:, 1][None, :]
    expected = G * (cn * wn**2 * (np.cos(w * t[:, None]) - np.cos(wn * t[:, None])) / (wn**2 - w**2)).sum(1)
    y = lp.laplace_tip_response(beam, "mass", 0.5, t, accel_transform=A, precision="double")
    peak = np.max(np.abs(expected))
    np.testing.assert_allclose(y, expected, rtol=0, atol=1e-4 * peak)

    def scalar_only(s):  # fails on numpy arrays: must be called point by point
        return G * mpmath.mpmathify(s) / (mpmath.mpmathify(s) ** 2 + mpmath.pi**2 / 16)

    y2 = lp.laplace_tip_response(beam, "mass", 0.5, t[:3], accel_transform=scalar_only, precision="double")
    np.testing.assert_allclose(y2, y[:3], rtol=0, atol=1e-5 * peak)


# ------------------------------------------------------------ (d) Eq 99's initial condition
def test_eq99_initial_shape_oscillates_about_full_static_deflection(beam, step_reference):
    """From the payload-only static shape (Eq 99) under payload + beam weight, the tip oscillates about
    the static deflection under both: its time average (Abel mean lim s Y(s), and the average over a
    period of the fundamental mode) is that deflection."""
    _, w1, _ = step_reference
    EI, l, M = beam.flexural_rigidity, beam.length, beam.tip_mass
    f1 = (0.0, 0.0, -M * G * l / (2 * EI), M * G / (6 * EI))  # m_p g x^2 / (2 EI) (x / 3 - l)
    A = lp.constant_transform(G)
    y_full = cantilever_static_tip(beam, G)
    y_payload = -M * G * l**3 / (3 * EI)
    assert sum(f1) == pytest.approx(y_payload, rel=1e-15)

    s = mpmath.mpf("1e-7")
    abel = s * lp.transformed_deflection(beam, "mass", 0.5, l, s, f1_coeffs=f1, accel_transform=A, dps=60)
    assert float(abel.real) == pytest.approx(y_full, rel=1e-12)

    # the motion is the payload static shape plus the step response to the beam weight alone
    weight = step_modes(beam, G, n_modes=60, tip_load=False)
    t = np.linspace(0.05, 3.0, 12) / w1  # w2 t <= 27: within the double-precision reach (33)
    y = lp.laplace_tip_response(beam, "mass", 0.5, t, f1_coeffs=f1, accel_transform=A, precision="double")
    amplitude = abs(y_full - y_payload)
    # modes 3, 4 (4e-5, 2.2e-5 of the amplitude) are beyond the reach for the later times
    np.testing.assert_allclose(y, y_payload + modal_step(weight, t), rtol=0, atol=2e-4 * amplitude)
    assert abs(y[0] - y_payload) < 0.01 * amplitude  # it starts from the payload-only shape

    period = 2 * np.pi / w1
    mean = (
        lp.laplace_tip_response(
            beam, "mass", 0.5, period, f1_coeffs=f1, accel_transform=A, time_integral=True
        )[()]
        / period
    )
    wn, cn = weight[:, 0], weight[:, 1]
    exact_mean = y_payload + np.sum(cn * (1 - np.sin(wn * period) / (wn * period)))
    assert mean == pytest.approx(exact_mean, abs=2e-6 * amplitude)  # (modes 2+ leave 1e-4 of it)
    assert mean == pytest.approx(y_full, abs=1e-3 * amplitude)


# ------------------------------------------------------------------------------ API and errors
def test_helpers_and_reach():
    assert lp.constant_transform(2.0)(4.0) == 0.5
    assert lp.sine_transform(3.0, 2.0)(1.0) == pytest.approx(6.0 / 5.0)
    assert lp.cosine_transform(3.0, 2.0)(1.0) == pytest.approx(3.0 / 5.0)
    assert lp.inversion_reach("dehoog", 30) == pytest.approx(57.0)
    assert lp.inversion_reach("dehoog", 60) > lp.inversion_reach("talbot", 60)
    assert lp.inversion_reach("talbot", precision="double") == 23.0
    assert lp.max_reliable_time(100.0, "dehoog", 30) == pytest.approx(0.57)
    assert lp.METHODS[0] == "dehoog"


def test_t_zero_returns_initial_condition(beam):
    f1 = (0.0, 0.0, 1e-3, -2e-4)
    y = lp.laplace_tip_response(beam, "mass", 0.5, [0.0], f1_coeffs=f1, precision="double")
    assert y[0] == pytest.approx(sum(f1))
    assert lp.laplace_tip_response(beam, "mass", 0.5, 0.0, time_integral=True, precision="double")[()] == 0.0


@pytest.mark.parametrize(
    "call",
    [
        lambda p: lp.transformed_deflection(p, "beam", 0.5, 1.0, 1.0),
        lambda p: lp.transformed_deflection(p, "support", 1.0, 1.0, 1.0),
        lambda p: lp.transformed_deflection(p, "support", 0.0, 1.0, 1.0),
        lambda p: lp.transformed_deflection(p, "mass", 0.001, 1.0, 1.0),
        lambda p: lp.transformed_deflection(p, "mass", 0.5, 1.5, 1.0),
        lambda p: lp.transformed_deflection(p, "mass", 0.5, 1.0, 1.0, f1_coeffs=(0, 0, 0, 0, 1)),
        lambda p: lp.transformed_deflection(p, "mass", 0.5, 1.0, 1.0, derivative=4),
        lambda p: lp.transformed_deflection(p, "mass", 0.5, 1.0, 1.0, precision="quad"),
        lambda p: lp.transformed_deflection(p, "mass", 0.5, 1.0, 1.0, kelvin_voigt=-1.0),
        lambda p: lp.laplace_tip_response(p, "mass", 0.5, [-1.0]),
        lambda p: lp.laplace_tip_response(p, "mass", 0.5, [1.0], method="stehfest"),
        lambda p: lp.frequency_determinant(p, "mass", 0.5, 0.0),
    ],
)
def test_invalid_arguments_raise(beam, call):
    with pytest.raises(ValueError):
        call(beam)
