"""Exact frequencies, modes and static deflections against independent oracles.

Oracles: the frequency equations of NOTES.md (tip-mass cantilever, clamped-pinned), solved here
independently with brentq; textbook static deflections in closed form; orthogonality and the
Wittrick-Williams count as internal laws.
"""

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from beam_env.physics import BeamParams, natural_frequencies, static_deflection
from beam_env.physics.modes import (
    clamped_clamped_count,
    compute_modes,
    mass_inner_product,
    member_dynamic_stiffness,
    members,
    modes_at,
    wittrick_williams_count,
)

P = BeamParams.paper()
S = P.frequency_scale


def tip_mass_roots(alpha: float, n: int) -> np.ndarray:
    """Roots of 1 + cos L cosh L + alpha L (cos L sinh L - sin L cosh L) = 0 (NOTES.md).

    Bracketed by sign changes on a grid, then polished in 40-digit arithmetic (mpmath): in double
    precision the cosh-sized terms cancel and cost ~1e-11 at L = 17.
    """

    def f(x):
        return 1 + np.cos(x) * np.cosh(x) + alpha * x * (np.cos(x) * np.sinh(x) - np.sin(x) * np.cosh(x))

    mp.mp.dps = 40
    a_mp = mp.mpf(alpha)

    def f_mp(x):
        return 1 + mp.cos(x) * mp.cosh(x) + a_mp * x * (mp.cos(x) * mp.sinh(x) - mp.sin(x) * mp.cosh(x))

    grid = np.linspace(0.05, (n + 1) * np.pi, 4000)
    vals = f(grid)
    pairs = zip(grid[:-1], grid[1:], vals[:-1], vals[1:], strict=True)
    brackets = [(a, b) for a, b, fa, fb in pairs if fa * fb < 0][:n]
    roots = [mp.findroot(f_mp, (mp.mpf(a), mp.mpf(b)), solver="anderson") for a, b in brackets]
    return np.array([float(r) for r in roots])


# NOTES.md table (6 decimals): an oracle from the literature
NOTES_TABLE = {
    0.0: (1.875104, 4.694091, 7.854757),
    0.1: (1.722742, 4.399523, 7.451057),
    0.5: (1.419964, 4.111133, 7.190335),
    2 / 3: (1.349636, 4.073644, 7.163285),
    1.0: (1.247917, 4.031139, 7.134132),
    10.0: (0.735782, 3.938466, 7.075616),
}


@pytest.mark.parametrize("alpha", sorted(NOTES_TABLE))
def test_cantilever_with_tip_mass_matches_notes_table(alpha):
    p = P.replace(block_mass_per_length=0.0, tip_mass=alpha * P.mass_per_length * P.length)
    got = np.sqrt(natural_frequencies(p, "mass", 0.37, 3) / S)
    np.testing.assert_allclose(got, NOTES_TABLE[alpha], rtol=1e-6)  # the table's own rounding
    np.testing.assert_allclose(
        got, tip_mass_roots(alpha, 3), rtol=1e-9
    )  # the equation itself (measured: <= 3e-11)


def test_six_modes_match_frequency_equation():
    for alpha in (0.0, 2 / 3, 10.0):
        p = P.replace(block_mass_per_length=0.0, tip_mass=alpha * P.mass_per_length * P.length)
        got = np.sqrt(natural_frequencies(p, "mass", 0.5, 6) / S)
        np.testing.assert_allclose(got, tip_mass_roots(alpha, 6), rtol=1e-13)


def test_support_near_tip_tends_to_clamped_pinned():
    p = P.replace(tip_mass=0.0)
    roots = [3.926602, 7.068583, 10.210176]  # tan L = tanh L (NOTES.md)
    errs = []
    for eps in (1e-2, 1e-3, 1e-4):
        got = np.sqrt(natural_frequencies(p, "support", 1.0 - eps, 3) / S)
        errs.append(np.max(np.abs(got / roots - 1)))
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 2e-4


def test_static_stiffness_is_the_limit_of_the_dynamic_stiffness():
    ei, length = P.flexural_rigidity, 0.3
    k0 = (ei / length**3) * np.array(
        [
            [12, 6 * length, -12, 6 * length],
            [6 * length, 4 * length**2, -6 * length, 2 * length**2],
            [-12, -6 * length, 12, -6 * length],
            [6 * length, 2 * length**2, -6 * length, 4 * length**2],
        ]
    )
    kd = member_dynamic_stiffness(length, P.mass_per_length, ei, 1e-2)
    np.testing.assert_allclose(kd, k0, rtol=1e-6, atol=1e-6 * np.abs(k0).max())


def test_clamped_clamped_count_formula():
    cc = [4.730041, 7.853205, 10.995608]  # cos L cosh L = 1 (NOTES.md)
    lam = np.array([1.0, 4.7, 4.76, 7.8, 7.9, 10.9, 11.1])
    np.testing.assert_array_equal(clamped_clamped_count(lam), [np.sum(np.array(cc) < v) for v in lam])


@pytest.mark.parametrize("kind", ["support", "mass"])
def test_count_brackets_every_frequency(kind):
    """J(omega) jumps by exactly one at every computed frequency, at many x0 (no skipped mode)."""
    x0 = np.linspace(0.06, 0.94, 89)
    omega = natural_frequencies(P, kind, x0, 8)
    chain = members(P, kind, x0)
    k = np.arange(1, 9)
    # the count's eigenvalue signs are reliable to ~1e-9 relative next to a root (see modes.py)
    below = wittrick_williams_count(chain, omega * (1 - 1e-7))
    above = wittrick_williams_count(chain, omega * (1 + 1e-7))
    np.testing.assert_array_equal(below, np.broadcast_to(k - 1, below.shape))
    np.testing.assert_array_equal(above, np.broadcast_to(k, above.shape))
    assert np.all(np.diff(omega, axis=1) > 0)


def test_closest_pair_of_frequencies_is_resolved():
    """Where two frequencies come closest (found by a dense x0 scan), the count still brackets each."""
    x0 = np.linspace(0.02, 0.98, 961)
    omega = natural_frequencies(P, "support", x0, 6)
    gaps = np.diff(omega, axis=1) / omega[:, 1:]
    i = np.unravel_index(np.argmin(gaps), gaps.shape)[0]
    # refine around the closest point and check the count between every pair of neighbours
    xs = np.linspace(x0[max(i - 1, 0)], x0[min(i + 1, x0.size - 1)], 41)
    w = natural_frequencies(P, "support", xs, 6)
    mids = 0.5 * (w[:, :-1] + w[:, 1:])
    chain = members(P, "support", xs)
    np.testing.assert_array_equal(
        wittrick_williams_count(chain, mids), np.broadcast_to(np.arange(1, 6), mids.shape)
    )
    assert np.all(np.abs(np.diff(w, axis=0)) / w[1:] < 0.01)  # continuous: no mode jumped over


def test_determinant_poles_do_not_fool_the_count():
    """det K(omega) changes sign at a member's clamped-clamped frequency with no natural frequency there.

    A sign-change root search on det K would report a false mode; the Wittrick-Williams count does not.
    """
    x0 = 0.6
    chain = members(P, "support", np.array([x0]))
    lam_cc = 4.730040744862704  # first clamped-clamped root, cos L cosh L = 1
    omega_pole = (lam_cc / x0) ** 2 * np.sqrt(P.flexural_rigidity / P.mass_per_length)
    from beam_env.physics.modes import _global_dynamic_stiffness

    eps = 1e-6
    grid = np.array([[omega_pole * (1 - eps), omega_pole * (1 + eps)]])
    dets = np.linalg.det(_global_dynamic_stiffness(chain, grid))[0]
    counts = wittrick_williams_count(chain, grid)[0]
    omega = natural_frequencies(P, "support", x0, 8)
    nearest = np.min(np.abs(omega / omega_pole - 1))
    assert nearest > 1e-3  # no natural frequency at the pole
    assert np.sign(dets[0]) != np.sign(dets[1])  # yet det K changes sign: a false root for a sign search
    assert counts[0] == counts[1]  # the count is not fooled


@pytest.mark.parametrize("kind", ["support", "mass"])
def test_modes_are_mass_orthonormal_and_satisfy_boundary_conditions(kind):
    x0 = np.array([0.2, 0.55, 0.9])
    ms = compute_modes(P, kind, x0, 8)[0]
    _, w, phi = ms.quadrature()
    tip = ms.tip()
    gram = np.einsum("bq,bqk,bqj->bkj", w, phi, phi) + P.tip_mass * np.einsum("bk,bj->bkj", tip, tip)
    np.testing.assert_allclose(gram, np.broadcast_to(np.eye(8), gram.shape), atol=1e-9)
    np.testing.assert_allclose(ms.shape(np.array([0.0])), 0.0, atol=1e-10)
    np.testing.assert_allclose(ms.shape(np.array([0.0]), derivative=1), 0.0, atol=1e-8)
    if kind == "support":
        np.testing.assert_allclose(ms.shape(x0[:, None])[:, 0, :], 0.0, atol=1e-10)
    # free end: zero moment; shear balances the payload's inertia (conventions.md)
    m2 = ms.shape(np.array([P.length]), derivative=2)[:, 0, :]
    m3 = ms.shape(np.array([P.length]), derivative=3)[:, 0, :]
    scale = np.abs(ms.shape(np.linspace(0, 1, 50), derivative=2)).max()
    assert np.abs(m2).max() < 1e-7 * scale
    np.testing.assert_allclose(
        P.flexural_rigidity * m3,
        -P.tip_mass * ms.omega**2 * tip,
        rtol=1e-6,
        atol=1e-6 * np.abs(P.flexural_rigidity * m3).max(),
    )


def test_each_mode_solves_the_beam_equation():
    """EI phi'''' = mu omega^2 phi inside the members (fourth derivative by finite differences of phi'')."""
    ms = modes_at(P, "mass", 0.4, 4)
    x = np.linspace(0.05, 0.35, 7)
    h = 1e-4
    d2 = [ms.shape(x + s * h, derivative=2)[0] for s in (-1, 0, 1)]
    d4 = (d2[0] - 2 * d2[1] + d2[2]) / h**2
    phi = ms.shape(x)[0]
    np.testing.assert_allclose(
        P.flexural_rigidity * d4, P.mass_per_length * ms.omega[0] ** 2 * phi, rtol=1e-4, atol=1e-3
    )


def test_static_deflection_closed_forms():
    l, ei = P.length, P.flexural_rigidity
    x = np.linspace(0, l, 21)
    q, tip = -P.mass_per_length * 9.81, -P.tip_mass * 9.81
    cant = q * x**2 * (6 * l**2 - 4 * l * x + x**2) / (24 * ei) + tip * x**2 * (3 * l - x) / (6 * ei)
    got = static_deflection(P.replace(block_mass_per_length=0.0), "mass", 0.5, x)
    np.testing.assert_allclose(got, cant, rtol=1e-9, atol=1e-15)
    # propped cantilever (pin at x0 -> l, no payload) under uniform load: w = q x^2 (3l^2 - 5lx + 2x^2)/(48EI)
    x0 = l * (1 - 1e-7)
    prop = q * x**2 * (3 * l**2 - 5 * l * x + 2 * x**2) / (48 * ei)
    got = static_deflection(P.replace(tip_mass=0.0), "support", x0, x)
    np.testing.assert_allclose(got, prop, rtol=1e-5, atol=1e-6 * np.abs(prop).max())
    # theta_ddot alone: the linearly varying load q1 x on a cantilever (closed form by integration)
    alpha = 2.0
    p0 = P.replace(block_mass_per_length=0.0, tip_mass=0.0)
    q1 = -P.mass_per_length * alpha  # load q1 * x
    lin = q1 * x**2 * (20 * l**3 - 10 * l**2 * x + x**3) / (120 * ei)
    np.testing.assert_allclose(
        static_deflection(p0, "mass", 0.5, x, accel=0.0, theta_ddot=alpha), lin, rtol=1e-9, atol=1e-15
    )


@settings(max_examples=25, deadline=None)
@given(
    a1=st.floats(-20, 20),
    a2=st.floats(-20, 20),
    b1=st.floats(-50, 50),
    b2=st.floats(-50, 50),
    x0=st.floats(0.05, 0.95),
    kind=st.sampled_from(["support", "mass"]),
)
def test_static_deflection_is_linear_in_the_loads(a1, a2, b1, b2, x0, kind):
    x = np.linspace(0, 1, 9)
    lhs = static_deflection(P, kind, x0, x, a1 + a2, b1 + b2)
    rhs = static_deflection(P, kind, x0, x, a1, b1) + static_deflection(P, kind, x0, x, a2, b2)
    np.testing.assert_allclose(lhs, rhs, rtol=1e-9, atol=1e-15)


@settings(max_examples=15, deadline=None)
@given(x0=st.floats(0.05, 0.95))
def test_positive_accel_deflects_down(x0):
    # the cantilever with a block sags everywhere (with a support, the payload on the overhang can lift
    # the inner span, or the span's weight the overhang: no sign law there)
    x = np.linspace(0.01, 1.0, 12)
    assert np.all(static_deflection(P, "mass", x0, x) < 0)


def test_support_at_the_tip_makes_tip_deflection_vanish():
    tips = [abs(static_deflection(P, "support", 1 - e, [P.length])[0]) for e in (1e-1, 1e-2, 1e-3, 1e-4)]
    assert all(a > b for a, b in zip(tips, tips[1:], strict=False))
    assert tips[-1] < 1e-3 * abs(static_deflection(P, "mass", 0.5, [P.length])[0])


@settings(max_examples=10, deadline=None)
@given(x0=st.floats(0.05, 0.95))
def test_vanishing_block_gives_the_plain_cantilever(x0):
    light = P.replace(block_mass_per_length=1e-9)
    none = P.replace(block_mass_per_length=0.0)
    np.testing.assert_allclose(
        natural_frequencies(light, "mass", x0, 4), natural_frequencies(none, "mass", 0.5, 4), rtol=1e-9
    )


def test_projection_between_identical_positions_is_identity():
    a = modes_at(P, "support", 0.5, 6)
    np.testing.assert_allclose(mass_inner_product(a, a)[0], np.eye(6), atol=1e-10)


@pytest.mark.parametrize("bad", [0.0, 1.0, -0.1, 1.5, float("nan")])
def test_support_off_the_beam_is_rejected(bad):
    with pytest.raises(ValueError, match="x0"):
        natural_frequencies(P, "support", bad, 3)


def test_block_off_the_beam_and_bad_kind_are_rejected():
    with pytest.raises(ValueError, match="x0"):
        natural_frequencies(P, "mass", 0.001, 3)
    with pytest.raises(ValueError, match="kind"):
        natural_frequencies(P, "wheel", 0.5, 3)
    with pytest.raises(ValueError, match="n must"):
        natural_frequencies(P, "mass", 0.5, 0)
