"""The exact modal time step: against Van Loan's matrix exponential and closed-form responses."""

import math

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

from beam_env.physics.modal_step import coupled_step, lobatto_nodes, oscillator_step, propagate


def van_loan(omega: float, zeta: float, h: float, p: int = 4):
    """Independent reference: expm of the oscillator augmented with the force's Taylor chain."""
    n = p + 3
    a = np.zeros((n, n))
    a[0, 1], a[1, 0], a[1, 1], a[1, 2] = 1.0, -(omega**2), -2 * zeta * omega, 1.0
    for j in range(p):
        a[2 + j, 3 + j] = 1.0
    e = scipy.linalg.expm(a * h)
    taylor = np.diag([math.factorial(m) / h**m for m in range(p + 1)])
    vander = lobatto_nodes(p)[:, None] ** np.arange(p + 1)
    return e[:2, :2], e[:2, 2:] @ taylor @ np.linalg.inv(vander)


@settings(max_examples=40, deadline=None)
@given(omega=st.floats(50.0, 5e4), zeta=st.floats(0.0, 0.3), h=st.floats(1e-4, 2e-2))
def test_step_matrices_match_van_loan(omega, zeta, h):
    phi, g = oscillator_step(np.array([omega]), zeta, h)
    ref_phi, ref_g = van_loan(omega, zeta, h)
    np.testing.assert_allclose(phi[0], ref_phi, rtol=1e-9, atol=1e-12 * np.abs(ref_phi).max())
    np.testing.assert_allclose(g[0], ref_g, rtol=1e-7, atol=1e-9 * np.abs(ref_g).max())


def test_many_small_oscillators_at_once_equal_each_alone():
    """The oscillators with omega h < 1 go through one batched expm: each g is bit for bit the one
    its own expm gives (the van Loan reference above with the env's force degree)."""
    from beam_env.physics.modal_step import LOBATTO_DEGREE

    rng = np.random.default_rng(3)
    h = 0.005 / 8
    omega = rng.uniform(5.0, 1500.0, 60)  # omega h from 0.003 to 0.94: every one takes the batch
    zeta = rng.uniform(0.0, 0.2, 60)
    _, g = oscillator_step(omega, zeta, h)
    for k in range(omega.size):
        assert np.array_equal(g[k], van_loan(float(omega[k]), float(zeta[k]), h, LOBATTO_DEGREE)[1])


def test_harmonic_forcing_matches_closed_form():
    """q'' + w^2 q = cos(W t) from rest: q = (cos W t - cos w t) / (w^2 - W^2)."""
    w, big_w, h, n = 170.0, 2 * np.pi * 2.0, 0.005, 400
    phi, g = oscillator_step(np.array([w]), 0.0, h)
    q, v = np.zeros(1), np.zeros(1)
    for k in range(n):
        f = np.cos(big_w * (k * h + h * lobatto_nodes()))[None, :]
        q, v = propagate(q, v, phi[None, 0], g[None, 0], f)
    t = n * h
    exact = (np.cos(big_w * t) - np.cos(w * t)) / (w**2 - big_w**2)
    peak = 2 / (w**2 - big_w**2)
    assert abs(q[0] - exact) < 1e-9 * peak


@pytest.mark.parametrize("degree", [0, 1, 2, 3, 4])
def test_one_step_equals_two_half_steps_for_polynomial_loads(degree):
    omega = np.array([170.0, 1200.0, 9000.0])
    coef = np.random.default_rng(degree).normal(size=degree + 1)

    def force(t):
        return np.polynomial.polynomial.polyval(t, coef)[None, :].repeat(3, axis=0)

    q0, v0 = np.array([1e-3, -2e-4, 5e-5]), np.array([0.1, -0.3, 0.2])
    h = 0.004
    phi, g = oscillator_step(omega, 0.01, h)
    q1, v1 = propagate(q0, v0, phi, g, force(h * lobatto_nodes()))
    phi2, g2 = oscillator_step(omega, 0.01, h / 2)
    qa, va = propagate(q0, v0, phi2, g2, force(h / 2 * lobatto_nodes()))
    qb, vb = propagate(qa, va, phi2, g2, force(h / 2 + h / 2 * lobatto_nodes()))
    np.testing.assert_allclose(qb, q1, rtol=1e-11, atol=1e-16)
    np.testing.assert_allclose(vb, v1, rtol=1e-11, atol=1e-13)


def test_energy_conserved_over_a_million_undamped_steps():
    omega = np.array([170.0, 1100.0, 3100.0, 6000.0, 9900.0, 14800.0, 20700.0, 27500.0])
    phi, _ = oscillator_step(omega, 0.0, 0.005)
    q = np.full(8, 1e-4)
    v = np.linspace(-0.01, 0.01, 8)
    e0 = 0.5 * np.sum(v**2 + (omega * q) ** 2)
    a, b, c, d = phi[:, 0, 0], phi[:, 0, 1], phi[:, 1, 0], phi[:, 1, 1]
    for _ in range(1_000_000):
        q, v = a * q + b * v, c * q + d * v
    e1 = 0.5 * np.sum(v**2 + (omega * q) ** 2)
    assert abs(e1 / e0 - 1) < 1e-9


def test_coupled_step_with_diagonal_matrices_equals_decoupled():
    omega = np.array([170.0, 900.0, 2500.0])
    zeta, h = 0.02, 0.005
    rng = np.random.default_rng(1)
    q, v, f = rng.normal(size=3) * 1e-3, rng.normal(size=3), rng.normal(size=(3, 5))
    phi, g = oscillator_step(omega, zeta, h)
    q1, v1 = propagate(q, v, phi, g, f)
    q2, v2 = coupled_step(q, v, np.diag(omega**2), np.diag(2 * zeta * omega), h, f)
    np.testing.assert_allclose(q2, q1, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(v2, v1, rtol=1e-9, atol=1e-12)


def test_bad_step_arguments():
    with pytest.raises(ValueError, match="h must"):
        oscillator_step(np.array([1.0]), 0.0, 0.0)
    with pytest.raises(ValueError, match="zeta"):
        oscillator_step(np.array([1.0]), 1.0, 0.1)
    with pytest.raises(ValueError, match="omega"):
        oscillator_step(np.array([-1.0]), 0.0, 0.1)
