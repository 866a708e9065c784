"""Tests of the finite-element reference model (beam_env.physics.reference.fem).

The oracles are independent of the FEM code: the literature tables in the paper notes
(shared/paper/NOTES.md), closed-form static deflections, exact free vibration of one mode and
conservation laws. Runtime: a few seconds on one core.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from beam_env.physics.params import BeamParams
from beam_env.physics.reference.fem import BeamFEM, build_mesh, hermite_shape_functions

P = BeamParams.paper()  # SI; m = 3 kg/m, l = 1 m, m_p = 2 kg, m_b = 60 kg/m, delta = 1 cm
G = P.gravity

# NOTES.md: cantilever with tip mass M, alpha = M / (m l), L = beta l
CANTILEVER_TABLE = {
    0.0: (1.875104, 4.694091, 7.854757),
    0.1: (1.722742, 4.399523, 7.451057),
    0.5: (1.419964, 4.111133, 7.190335),
    2.0 / 3.0: (1.349636, 4.073644, 7.163285),
    1.0: (1.247917, 4.031139, 7.134132),
    10.0: (0.735782, 3.938466, 7.075616),
}
CLAMPED_PINNED = (3.926602, 7.068583, 10.210176)


def _char_tip_mass(L: float, alpha: float) -> float:
    return (
        1 + math.cos(L) * math.cosh(L) + alpha * L * (math.cos(L) * math.sinh(L) - math.sin(L) * math.cosh(L))
    )


def _roots(alpha: float, n: int = 3) -> list[float]:
    xs = np.linspace(0.05, 12.0, 4000)
    v = [_char_tip_mass(x, alpha) for x in xs]
    return [
        brentq(_char_tip_mass, xs[i], xs[i + 1], args=(alpha,), xtol=1e-15)
        for i in range(len(xs) - 1)
        if v[i] * v[i + 1] < 0
    ][:n]


def _L(fem: BeamFEM, params: BeamParams, n: int = 3) -> np.ndarray:
    return np.sqrt(fem.natural_frequencies(n) / params.frequency_scale)


# ------------------------------------------------------------------------------------- basics
def test_shape_functions_partition_and_derivatives() -> None:
    xi = np.linspace(0.0, 1.0, 7)
    h = 0.3
    n0 = hermite_shape_functions(xi, h)
    np.testing.assert_allclose(n0[:, 0] + n0[:, 2], 1.0, atol=1e-15)  # rigid translation
    # exact derivative of the interpolant of x^3 on [0, h]: coefficients (0, 0, h^3, 3 h^2)
    coef = np.array([0.0, 0.0, h**3, 3 * h**2])
    x = xi * h
    for k, exact in enumerate((x**3, 3 * x**2, 6 * x, 6 + 0 * x)):
        np.testing.assert_allclose(hermite_shape_functions(xi, h, k) @ coef, exact, atol=1e-12)


def test_build_mesh_puts_nodes_at_breakpoints() -> None:
    nodes = build_mesh(1.0, 40, (0.537, 0.2))
    assert nodes.size == 41 and nodes[0] == 0.0 and nodes[-1] == 1.0
    assert np.any(np.isclose(nodes, 0.537, atol=1e-15)) and np.any(np.isclose(nodes, 0.2, atol=1e-15))
    assert np.all(np.diff(nodes) > 0)
    fem = BeamFEM(P, "mass", x0=0.3, n_elements=50)
    for edge in (0.3 - 0.005, 0.3 + 0.005):
        assert np.min(np.abs(fem.nodes - edge)) < 1e-15
    with pytest.raises(ValueError):
        BeamFEM(P, "support", x0=0.0)
    with pytest.raises(ValueError):
        BeamFEM(P, "mass", x0=0.001)


def test_modes_are_mass_normalized_and_signed() -> None:
    fem = BeamFEM(P, "support", x0=0.537, n_elements=30, conforming=False)
    omega = fem.natural_frequencies()
    assert np.all(np.diff(omega) > 0)
    x = np.linspace(0.0, 1.0, 2001)
    phi = fem.mode_shapes(3, x)
    # int m phi_i phi_j + m_p phi_i(l) phi_j(l) = delta_ij (Simpson on a fine grid, FE cubics)
    w = np.full(x.size, 2.0)
    w[1::2], w[0], w[-1] = 4.0, 1.0, 1.0
    w *= (x[1] - x[0]) / 3.0
    gram = (phi * P.mass_per_length * w) @ phi.T + P.tip_mass * np.outer(phi[:, -1], phi[:, -1])
    np.testing.assert_allclose(gram, np.eye(3), atol=1e-9)
    assert np.all(phi[:, -1] > 0)
    np.testing.assert_allclose(fem.mode_shapes(3, np.array([0.537]))[:, 0], 0.0, atol=1e-12)


# ------------------------------------------------------------------------------ frequencies
@pytest.mark.parametrize("alpha", sorted(CANTILEVER_TABLE))
def test_cantilever_with_tip_mass_matches_table(alpha: float) -> None:
    params = P.replace(tip_mass=alpha * P.mass_per_length * P.length, block_mass_per_length=0.0)
    fem = BeamFEM(params, "mass", x0=0.5, n_elements=80, conforming=False)
    L = _L(fem, params)
    np.testing.assert_allclose(L, CANTILEVER_TABLE[alpha], rtol=1e-6)
    # and to the roots of the characteristic equation beyond the table's 7 digits
    np.testing.assert_allclose(L, _roots(alpha), rtol=1e-7)


def test_clamped_pinned_at_the_tip_matches_table() -> None:
    for tip_mass in (0.0, 2.0):  # a payload on the pinned tip does not move
        params = P.replace(tip_mass=tip_mass)
        fem = BeamFEM(params, "support", x0=params.length, n_elements=80)
        np.testing.assert_allclose(_L(fem, params), CLAMPED_PINNED, rtol=1e-6)


def test_frequencies_are_fast_on_200_elements() -> None:
    import time

    t0 = time.perf_counter()
    BeamFEM(P, "support", x0=0.537, n_elements=200, conforming=False).natural_frequencies(5)
    assert time.perf_counter() - t0 < 5.0  # typically ~0.1 s; generous for loaded CI machines


def test_nonconforming_pin_converges_at_third_order() -> None:
    x0 = 0.55  # mid-element for n = 10, 30, 90: the same relative position on every mesh
    ref = BeamFEM(P, "support", x0=x0, n_elements=90).natural_frequencies(4)
    errs = np.array(
        [
            np.abs(
                BeamFEM(P, "support", x0=x0, n_elements=n, conforming=False).natural_frequencies(4) / ref - 1
            )
            for n in (10, 30, 90)
        ]
    )
    assert np.all(errs[1:] < errs[:-1])
    order = np.log(errs[0] / errs[1]) / np.log(3.0), np.log(errs[1] / errs[2]) / np.log(3.0)
    # measured: 3.00 / 3.00 (mode 1), 4.0 (mode 2), 3.07 / 3.02 (mode 3)
    for o in order:
        assert 2.7 < o[0] < 3.3 and 2.7 < o[2] < 3.3
    # a node at the pin restores the accuracy of smooth problems (mode 2 hardly sees the pin)
    conf = np.abs(BeamFEM(P, "support", x0=x0, n_elements=30).natural_frequencies(4) / ref - 1)
    assert conf[0] < 1e-3 * errs[1][0] and conf[2] < 0.1 * errs[1][2]


def test_nonconforming_block_converges() -> None:
    x0 = 0.537
    ref = BeamFEM(P, "mass", x0=x0, n_elements=160).natural_frequencies(4)
    errs = [
        np.abs(BeamFEM(P, "mass", x0=x0, n_elements=n, conforming=False).natural_frequencies(4) / ref - 1)
        for n in (10, 20, 40)
    ]
    assert np.all(errs[2] < errs[1]) and np.all(errs[1] < errs[0])
    assert np.max(errs[2][:3]) < 1e-6 and errs[2][3] < 3e-5


# ---------------------------------------------------------------------------------- statics
def _cantilever_closed_form(x: np.ndarray, params: BeamParams, accel: float, tdd: float) -> np.ndarray:
    EI, m, mp, l = params.flexural_rigidity, params.mass_per_length, params.tip_mass, params.length
    q, P_tip, c = -m * accel, -mp * (accel + l * tdd), -m * tdd  # load q + c x, tip force P_tip
    return (
        q * x**2 * (6 * l**2 - 4 * l * x + x**2) / (24 * EI)
        + P_tip * x**2 * (3 * l - x) / (6 * EI)
        + c * (x**5 / 120 - l**2 * x**3 / 12 + l**3 * x**2 / 6) / EI
    )


def test_static_cantilever_uniform_tip_and_linear_load() -> None:
    params = P.replace(block_mass_per_length=0.0)
    fem = BeamFEM(params, "mass", x0=0.5, n_elements=20, conforming=False)
    for accel, tdd in ((G, 0.0), (0.0, 5.0), (G, -3.0)):
        exact_nodes = _cantilever_closed_form(fem.nodes, params, accel, tdd)
        scale = np.max(np.abs(exact_nodes))
        # Hermite elements are nodally exact for these loads
        np.testing.assert_allclose(
            fem.static_deflection(fem.nodes, accel, tdd), exact_nodes, atol=1e-11 * scale
        )
        x = np.linspace(0.0, 1.0, 333)
        np.testing.assert_allclose(
            fem.static_deflection(x, accel, tdd),
            _cantilever_closed_form(x, params, accel, tdd),
            atol=1e-6 * scale,
        )
    assert fem.static_deflection(np.array([1.0]), G)[0] < 0  # gravity deflects downwards (Eq 99)


def test_static_propped_cantilever() -> None:
    params = P.replace(tip_mass=0.0)
    EI, m, l = params.flexural_rigidity, params.mass_per_length, params.length
    fem = BeamFEM(params, "support", x0=l, n_elements=20)
    x = np.linspace(0.0, l, 257)
    exact = -m * G * x**2 * (3 * l**2 - 5 * l * x + 2 * x**2) / (48 * EI)
    np.testing.assert_allclose(fem.static_deflection(x, G), exact, rtol=0, atol=1e-5 * np.max(np.abs(exact)))
    nodal = -m * G * fem.nodes**2 * (3 * l**2 - 5 * l * fem.nodes + 2 * fem.nodes**2) / (48 * EI)
    np.testing.assert_allclose(fem.static_deflection(fem.nodes, G), nodal, atol=1e-12 * np.max(np.abs(exact)))


def test_static_pin_inside_an_element_holds_and_converges() -> None:
    x0 = 0.55
    ref = BeamFEM(P, "support", x0=x0, n_elements=40)
    x = np.linspace(0, 1, 101)
    yr = ref.static_deflection(x, G, 2.0)
    fem = BeamFEM(P, "support", x0=x0, n_elements=30, conforming=False)
    assert abs(fem.static_deflection(np.array([x0]), G, 2.0)[0]) < 1e-15
    assert np.max(np.abs(fem.static_deflection(x, G, 2.0) - yr)) < 1e-4 * np.max(np.abs(yr))


# ----------------------------------------------------------------------------- fixed x0, exact
@pytest.mark.parametrize("kind", ["support", "mass"])
def test_fixed_free_vibration_conserves_energy(kind: str) -> None:
    params = P.replace(damping_ratio=0.0)
    fem = BeamFEM(params, kind, x0=0.6, n_elements=20)
    l, EI = params.length, params.flexural_rigidity

    def y0(x: np.ndarray) -> np.ndarray:  # Eq 99 (inadmissible for the pin; projected)
        return params.tip_mass * G * x**2 / (2 * EI) * (x / 3 - l)

    r = fem.simulate_fixed(np.linspace(0.0, 0.5, 501), None, None, y0, lambda x: 0.3 * x**2)
    energy = r.kinetic + r.strain
    assert np.ptp(energy) < 1e-12 * energy[0]


def test_fixed_single_mode_is_exact_damped_oscillation() -> None:
    params = P.replace(damping_ratio=0.05)
    fem = BeamFEM(params, "support", x0=0.537, n_elements=24, conforming=False)
    w1 = fem.natural_frequencies(1)[0]
    tip1 = fem.mode_shapes(1, np.array([1.0]))[0, 0]
    phi1 = fem._modes(fem.x0)[1][:, 0]
    t = np.linspace(0.0, 0.2, 101)
    r = fem.simulate_fixed(t, None, None, lambda x: fem.evaluate(phi1, x))
    z, wd = 0.05, w1 * math.sqrt(1 - 0.05**2)
    exact = tip1 * np.exp(-z * w1 * t) * (np.cos(wd * t) + z * w1 / wd * np.sin(wd * t))
    np.testing.assert_allclose(r.tip, exact, atol=1e-10 * abs(tip1))


@pytest.mark.parametrize("kind", ["support", "mass"])
def test_fixed_constant_load_averages_to_static(kind: str) -> None:
    params = P.replace(damping_ratio=0.0)
    fem = BeamFEM(params, kind, x0=0.6, n_elements=16)
    static_tip = fem.static_deflection(np.array([1.0]), G, 1.5)[0]
    T1 = 2 * np.pi / fem.natural_frequencies(1)[0]
    t = np.linspace(0.0, 40 * T1, 8001)
    r = fem.simulate_fixed(t, lambda t: G, lambda t: 1.5)
    mean = np.sum(0.5 * (r.tip[1:] + r.tip[:-1])) / (t.size - 1)
    assert abs(mean / static_tip - 1) < 2e-3
    # started from the static shape, it stays there; with damping it settles there
    ys = fem.static_vector(G, 1.5)
    r = fem.simulate_fixed(t[:200], lambda t: G, lambda t: 1.5, lambda x: fem.evaluate(ys, x))
    np.testing.assert_allclose(r.tip, static_tip, rtol=1e-8)
    damped = BeamFEM(params.replace(damping_ratio=0.2), kind, x0=0.6, n_elements=16)
    r = damped.simulate_fixed(np.linspace(0.0, 1.0, 51), lambda t: G, lambda t: 1.5)
    assert abs(r.tip[-1] / static_tip - 1) < 1e-8


def test_fixed_load_interpolation_is_converged() -> None:
    fem = BeamFEM(P, "mass", x0=0.4, n_elements=20)

    def acc(t: np.ndarray) -> np.ndarray:
        return G * np.cos(0.25 * np.pi * t) + 0.5 * np.sin(40 * t)

    t = np.linspace(0.0, 1.0, 101)
    a = fem.simulate_fixed(t, acc, lambda t: 0.3 * np.cos(3 * t))
    b = fem.simulate_fixed(t, acc, lambda t: 0.3 * np.cos(3 * t), max_step=2.5e-4, degree=7)
    assert np.max(np.abs(a.tip - b.tip)) < 1e-10 * np.max(np.abs(b.tip))


# --------------------------------------------------------------------------- moving x0, Newmark
def _acc(t: float) -> float:
    return G * math.cos(0.25 * math.pi * t) + 0.5 * math.sin(7 * t)


def _tdd(t: float) -> float:
    return 0.3 * math.cos(3 * t)


@pytest.mark.parametrize("kind", ["support", "mass"])
def test_moving_with_constant_x0_agrees_with_fixed(kind: str) -> None:
    fem = BeamFEM(P, kind, x0=0.6, n_elements=12)
    t = np.linspace(0.0, 0.05, 11)
    ref = fem.simulate_fixed(t, _acc, _tdd)
    scale = np.max(np.abs(ref.tip))
    tips = [fem.simulate_moving(t, lambda t: 0.6, None, None, _acc, _tdd, dt=dt).tip for dt in (1e-4, 5e-5)]
    e1, e2 = (np.max(np.abs(tip - ref.tip)) / scale for tip in tips)
    assert e2 < 1e-3 and 3.3 < e1 / e2 < 4.7  # second order
    richardson = (4 * tips[1] - tips[0]) / 3
    assert np.max(np.abs(richardson - ref.tip)) < 0.1 * e2


@pytest.mark.parametrize("kind", ["support", "mass"])
def test_moving_undamped_fixed_x0_conserves_energy(kind: str) -> None:
    params = P.replace(damping_ratio=0.0)
    fem = BeamFEM(params, kind, x0=0.6, n_elements=12)
    r = fem.simulate_moving(
        np.linspace(0, 0.02, 21), lambda t: 0.6, y0_fn=lambda x: 1e-3 * x**2 * (x - 0.6), dt=1e-4
    )
    energy = r.kinetic + r.strain
    assert np.ptp(energy) < 1e-9 * energy[0]  # trapezoidal rule: exact up to round-off


def _motion(x_mid: float, amp: float, period: float):
    w = 2 * math.pi / period
    return (
        lambda t: x_mid + amp * math.sin(w * t),
        lambda t: amp * w * math.cos(w * t),
        lambda t: -amp * w * w * math.sin(w * t),
    )


@pytest.mark.parametrize("kind", ["support", "mass"])
def test_moving_converges_at_second_order_in_dt(kind: str) -> None:
    # the support/block sweeps over several nodes (10 elements) at up to ~6 m/s
    fem = BeamFEM(P, kind, x0=0.5, n_elements=10, conforming=False)
    x0f, x0d, x0dd = _motion(0.5, 0.15, 0.15)
    t = np.linspace(0.0, 0.04, 9)
    ys = fem.static_vector(G)
    runs = {
        dt: fem.simulate_moving(t, x0f, x0d, x0dd, _acc, _tdd, y0_fn=lambda x: fem.evaluate(ys, x), dt=dt)
        for dt in (4e-4, 2e-4, 1e-4, 5e-5)
    }
    tips = [runs[dt].tip for dt in sorted(runs, reverse=True)]
    scale = np.max(np.abs(tips[-1]))
    diffs = [np.max(np.abs(a - b)) / scale for a, b in zip(tips[:-1], tips[1:], strict=True)]
    ratios = np.array(diffs[:-1]) / np.array(diffs[1:])
    assert np.all((ratios > 3.2) & (ratios < 4.8)), (diffs, ratios)
    if kind == "support":
        for r in runs.values():
            assert np.max(np.abs(r.constraint_residual)) < 1e-13 * scale
            np.testing.assert_allclose(r.x0, [x0f(ti) for ti in t])


@pytest.mark.parametrize("kind", ["support", "mass"])
def test_slow_motion_follows_the_quasistatic_deflection(kind: str) -> None:
    params = P.replace(damping_ratio=0.3)
    x0f, x0d, x0dd = _motion(0.55, 0.1, 8.0)  # 0.08 m/s at most
    fem = BeamFEM(params, kind, x0=x0f(0.0), n_elements=10, conforming=False)
    t = np.linspace(0.0, 1.0, 6)
    r = fem.simulate_moving(
        t, x0f, x0d, x0dd, lambda t: G, None, y0_fn=lambda x: fem.static_deflection(x, G), dt=2e-3
    )
    quasi = [
        BeamFEM(params, kind, x0=x0f(ti), n_elements=10, conforming=False).static_deflection(
            np.array([1.0]), G
        )[0]
        for ti in t
    ]
    # measured lag of the damped response: 6e-4 (support), 6e-5 (block) of a 34 % / 1.6 % change
    np.testing.assert_allclose(r.tip, quasi, rtol=2e-3 if kind == "support" else 2e-4)
    assert abs(quasi[0] - quasi[-1]) > 0.01 * abs(quasi[0])  # the position matters


def test_centrifugal_equilibrium_stays_put() -> None:
    # with K - Omega^2 M the modal static solution q_j = beta_j a / (omega_j^2 - Omega^2) is at rest
    fem = BeamFEM(P, "mass", x0=0.3, n_elements=12)
    omega, phi = fem._modes(0.3)
    M, _, ba, _ = fem.system()
    Om = 0.5 * omega[0]
    d_star = phi @ ((phi.T @ ba) * G / (omega**2 - Om**2))
    r = fem.simulate_moving(
        np.linspace(0, 0.02, 5),
        lambda t: 0.3,
        None,
        None,
        lambda t: G,
        None,
        lambda t: Om,
        lambda x: fem.evaluate(d_star, x),
        dt=1e-4,
        centrifugal=True,
    )
    np.testing.assert_allclose(r.tip, d_star[fem.tip_dof], rtol=1e-9)
    plain = fem.static_deflection(np.array([1.0]), G)[0]
    assert abs(d_star[fem.tip_dof]) > 1.2 * abs(plain)  # centrifugal stiffening is negative: softer


def test_coriolis_load_matches_a_static_block_load() -> None:
    # x0 held fixed but a prescribed x0_dot: the Coriolis load -2 m_b theta_dot x0_dot on the block is
    # the difference of two static block-model solutions with accel = 2 theta_dot x0_dot.
    x0, om, u = 0.4, 2.0, 0.5
    fem = BeamFEM(P, "mass", x0=x0, n_elements=12)
    no_block = BeamFEM(P.replace(block_mass_per_length=0.0), "mass", x0=x0, nodes=fem.nodes)
    ref = fem.static_vector(G) + fem.static_vector(2 * om * u) - no_block.static_vector(2 * om * u)
    r = fem.simulate_moving(
        np.linspace(0, 0.01, 3),
        lambda t: x0,
        lambda t: u,
        None,
        lambda t: G,
        None,
        lambda t: om,
        lambda x: fem.evaluate(ref, x),
        dt=1e-4,
        coriolis=True,
    )
    np.testing.assert_allclose(r.tip, ref[fem.tip_dof], rtol=1e-9)
    assert ref[fem.tip_dof] < fem.static_vector(G)[fem.tip_dof]  # theta_dot x0_dot > 0 pushes down


def test_options_vanish_for_a_resting_block() -> None:
    fem = BeamFEM(P, "mass", x0=0.4, n_elements=10)
    t = np.linspace(0, 0.01, 3)
    args = (t, lambda t: 0.4, None, None, _acc, _tdd, lambda t: 0.0)
    base = fem.simulate_moving(*args, dt=1e-4).tip
    opt = fem.simulate_moving(*args, dt=1e-4, coriolis=True, moving_mass=True, centrifugal=True).tip
    np.testing.assert_allclose(opt, base, rtol=1e-10, atol=1e-18)
    with pytest.raises(ValueError):
        BeamFEM(P, "support", x0=0.4).simulate_moving(
            t, lambda t: 0.4, coriolis=True, theta_dot_fn=lambda t: 1.0
        )


def test_block_convective_matrices_integrate_by_parts() -> None:
    # G = int_block m_b N^T N', H = int_block m_b N^T N'' over a block that cuts elements
    fem = BeamFEM(P, "mass", x0=0.537, n_elements=15, conforming=False)
    blk = fem._block(0.537, with_convective=True)
    a, b = 0.537 - 0.005, 0.537 + 0.005
    mb = P.block_mass_per_length
    na, nb = fem.shape_vector(a), fem.shape_vector(b)
    np.testing.assert_allclose(blk["G"] + blk["G"].T, mb * (np.outer(nb, nb) - np.outer(na, na)), atol=1e-12)
    e, xq, wq = fem._quad_points(a, b)
    d1d1 = fem._matrix(e, xq, wq * mb, 1, 1)
    byparts = mb * (np.outer(nb, fem.shape_vector(b, 1)) - np.outer(na, fem.shape_vector(a, 1))) - d1d1
    np.testing.assert_allclose(blk["H"], byparts, atol=1e-9 * np.abs(blk["H"]).max())
    rigid = np.tile([1.0, 0.0], fem.n_elements)  # y = 1 away from the clamp
    np.testing.assert_allclose(rigid @ blk["M"] @ rigid, P.block_mass, rtol=1e-12)


def test_moving_mass_steady_state_at_a_prescribed_speed() -> None:
    # fixed position, prescribed speed u: M a + (C + 2 u G) v + (K + u^2 H) d = f, at rest if
    # (K + u^2 H) d = f; the convected curvature term lifts a beam that sags (y'' < 0)
    x0, u = 0.3, 30.0
    fem = BeamFEM(P, "mass", x0=x0, n_elements=12)
    blk = fem._block(x0, with_convective=True)
    f = G * fem.system()[2]
    d_star = np.linalg.solve(fem.stiffness_matrix + u**2 * blk["H"], f)
    r = fem.simulate_moving(
        np.linspace(0, 0.01, 3),
        lambda t: x0,
        lambda t: u,
        lambda t: 0.0,
        lambda t: G,
        y0_fn=lambda x: fem.evaluate(d_star, x),
        dt=1e-4,
        moving_mass=True,
    )
    np.testing.assert_allclose(r.tip, d_star[fem.tip_dof], rtol=1e-9)
    assert d_star[fem.tip_dof] > fem.static_vector(G)[fem.tip_dof]


def test_projections_make_the_initial_shape_admissible() -> None:
    fem = BeamFEM(P, "support", x0=0.55, n_elements=15, conforming=False)

    def eq99(x: np.ndarray) -> np.ndarray:
        return P.tip_mass * G * x**2 / (2 * P.flexural_rigidity) * (x / 3 - P.length)

    for method in ("mass", "energy"):
        d = fem.project(eq99, method=method)
        assert abs(fem.evaluate(d, np.array([0.55]))[0]) < 1e-18
        # an admissible FEM field is reproduced exactly
        np.testing.assert_allclose(
            fem.project(lambda x, d=d: fem.evaluate(d, x), method=method), d, atol=1e-15
        )
    # the energy correction is the smooth static response to a point force at the pin
    x = np.linspace(0, 1, 401)
    rough = [
        np.max(np.abs(np.diff(fem.evaluate(fem.project(eq99, method=m), x), 2))) for m in ("mass", "energy")
    ]
    assert rough[1] < rough[0]
