"""The randomized plant's exact shortcut (EI and damping without new modes) and the strain gauges'
curvature, each against an independent route: a table built from scratch, the closed-form bending
moment of a cantilever, the exact modes at one x0, a finite difference of the static deflection."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from beam_env.physics import BeamParams
from beam_env.physics.modes import modes_at, static_curvature_parts, static_deflection_parts
from beam_env.physics.strain import StrainTable
from beam_env.physics.table import ModeTable, TabulatedStepper

P = BeamParams.paper().replace(tip_mass=0.5)


@pytest.mark.parametrize("kind, bounds", [("mass", (0.05, 0.95)), ("support", (0.1, 0.5))])
@pytest.mark.parametrize("ei_scale, zeta", [(0.9, 0.005), (1.1, 0.02)])
def test_with_stiffness_equals_a_table_built_for_that_beam(kind, bounds, ei_scale, zeta):
    base = ModeTable.build(P, kind, bounds, n_modes=6, n_grid=7, use_cache=False)
    true = P.replace(youngs_modulus=P.youngs_modulus * ei_scale, damping_ratio=zeta)
    fast = base.with_stiffness(true)
    built = ModeTable.build(true, kind, bounds, n_modes=6, n_grid=7, use_cache=False)
    # the built table's modes are the mode solver's (its roots and shapes to about 1e-9): the
    # participations (O(0.1-1)) agree to that, absolutely (3e-10 seen on one machine's LAPACK)
    for name in ("omega", "tip", "gamma", "block_gamma"):
        np.testing.assert_allclose(
            getattr(fast, name), getattr(built, name), rtol=1e-9, atol=1e-9, err_msg=name
        )
    # the projections between neighbouring grid points: to the mode solver's own tolerance
    np.testing.assert_allclose(fast.p_up, built.p_up, rtol=0, atol=1e-9)
    # the static correction is a small difference of two static deflections (~1e-4 m per unit load):
    # equal to the rounding of those (1e-10 of them)
    for name in ("residual", "render_static"):
        np.testing.assert_allclose(
            getattr(fast, name), getattr(built, name), rtol=0, atol=1e-13, err_msg=name
        )
    assert fast.params == true
    # and a step on it is the built table's step
    a, b = TabulatedStepper(fast, 0.005), TabulatedStepper(built, 0.005)
    rng = np.random.default_rng(0)
    idx = np.array([0, 3, 6])
    q, qdot = rng.normal(0, 1e-3, (3, 6)), rng.normal(0, 1e-2, (3, 6))
    loads = rng.normal(0, 5, (3, 5)), rng.normal(0, 5, (3, 5))
    for x, y in zip(a.advance(idx, q, qdot, *loads), b.advance(idx, q, qdot, *loads), strict=True):
        np.testing.assert_allclose(x, y, rtol=1e-8, atol=1e-15)


def test_plants_share_the_move_products_of_a_table_with_the_same_projections():
    """TabulatedStepper(like=...): a plant of the same modes (with_stiffness of the table, or of a
    second build of it, as the in-process cache makes after an eviction) shares the nominal
    stepper's move products and steps exactly as with its own; other modes are refused."""
    base = ModeTable.build(P, "mass", (0.05, 0.95), n_modes=6, n_grid=7, use_cache=False)
    again = ModeTable.build(P, "mass", (0.05, 0.95), n_modes=6, n_grid=7, use_cache=False)
    assert again is not base
    nominal = TabulatedStepper(base, 0.005)
    plant = again.with_stiffness(P.replace(youngs_modulus=P.youngs_modulus * 0.9))
    shared, own = TabulatedStepper(plant, 0.005, like=nominal), TabulatedStepper(plant, 0.005)
    assert shared._jumps is nominal._jumps and np.array_equal(shared._jumps, own._jumps)
    rng = np.random.default_rng(1)
    idx, target = np.array([0, 3, 6]), np.array([4, 1, 6])
    q, qdot = rng.normal(0, 1e-3, (3, 6)), rng.normal(0, 1e-2, (3, 6))
    for x, y in zip(shared.move(idx, target, q, qdot), own.move(idx, target, q, qdot), strict=True):
        assert np.array_equal(x, y)
    other = ModeTable.build(
        P.replace(tip_mass=1.0), "mass", (0.05, 0.95), n_modes=6, n_grid=7, use_cache=False
    )
    with pytest.raises(ValueError, match="like must be a stepper of a table with the same modes"):
        TabulatedStepper(other, 0.005, like=nominal)


def test_with_stiffness_refuses_other_changes():
    base = ModeTable.build(P, "mass", (0.05, 0.95), n_modes=4, n_grid=3, use_cache=False)
    with pytest.raises(ValueError, match="tip_mass"):
        base.with_stiffness(P.replace(tip_mass=1.0))


def _cantilever_curvature(p: BeamParams, x0: float, x: float) -> tuple[float, float]:
    """Closed form: y'' = M / EI of the block model (a cantilever, statically determinate) per unit
    accel and per unit theta_ddot: the moment at x of the loads outboard of x."""
    m, mb, d, mp, length = p.mass_per_length, p.block_mass_per_length, p.block_length, p.tip_mass, p.length

    def first(lo, hi):  # int_lo^hi (s - x) ds
        return ((hi - x) ** 2 - (lo - x) ** 2) / 2

    def second(lo, hi):  # int_lo^hi (s - x) s ds
        return (hi**3 - lo**3) / 3 - x * (hi**2 - lo**2) / 2

    a, b = max(x0 - d / 2, x), max(x0 + d / 2, x)
    m_accel = -(m * first(x, length) + mb * first(a, b) + mp * (length - x))
    m_theta = -(m * second(x, length) + mb * second(a, b) + mp * length * (length - x))
    ei = p.flexural_rigidity
    return m_accel / ei, m_theta / ei


@settings(max_examples=30, deadline=None)
@given(x0=st.floats(0.06, 0.94), x=st.floats(0.0, 0.999), payload=st.floats(0.0, 3.0))
def test_static_curvature_of_the_cantilever_is_its_bending_moment(x0, x, payload):
    p = P.replace(tip_mass=payload)
    got = static_curvature_parts(p, "mass", x0, [x])[:, 0]
    np.testing.assert_allclose(got, _cantilever_curvature(p, x0, x), rtol=1e-9, atol=1e-13)


@pytest.mark.parametrize("x", [0.05, 0.2, 0.45, 0.8])
def test_static_curvature_of_the_propped_beam_is_the_deflections_second_difference(x):
    x0, h = 0.3, 1e-3
    curv = static_curvature_parts(P, "support", x0, [x])[:, 0]
    y = static_deflection_parts(P, "support", x0, [x - h, x, x + h])
    second = (y[:, 0] - 2 * y[:, 1] + y[:, 2]) / h**2
    np.testing.assert_allclose(curv, second, rtol=1e-5)


@pytest.mark.parametrize("kind, bounds", [("mass", (0.05, 0.95)), ("support", (0.1, 0.5))])
def test_strain_table_single_mode_and_static_state(kind, bounds):
    table = ModeTable.build(P, kind, bounds, n_modes=6, n_grid=5, use_cache=False)
    gauges = (0.05, 0.55)
    strain = StrainTable.build(table, gauges, use_cache=False)
    i = 2
    exact = modes_at(P, kind, float(table.x0[i]), 6)  # the exact modes at that x0, computed anew
    curv2 = exact.shape(np.array(gauges), derivative=2)[0]  # (S, n)
    zero = np.zeros(1)
    for k in range(6):  # one mode alone, no load: phi_k''(x_s) q_k
        q = np.zeros((1, 6))
        q[0, k] = 1e-3
        got = strain.curvature(np.array([i]), q, zero, zero)[0]
        np.testing.assert_allclose(np.abs(got), np.abs(1e-3 * curv2[:, k]), rtol=1e-8)
    # the static equilibrium of the kept modes plus the correction is the exact static curvature
    accel, thdd = 7.0, -3.0
    q = -(table.gamma[i] @ np.array([accel, thdd])) / table.omega[i] ** 2
    got = strain.curvature(np.array([i]), q[None], np.array([accel]), np.array([thdd]))[0]
    want = static_curvature_parts(P, kind, float(table.x0[i]), gauges).T @ np.array([accel, thdd])
    np.testing.assert_allclose(got, want, rtol=1e-9)


def test_strain_table_refuses_gauges_off_the_beam():
    table = ModeTable.build(P, "mass", (0.05, 0.95), n_modes=4, n_grid=3, use_cache=False)
    with pytest.raises(ValueError, match="inside the beam"):
        StrainTable.build(table, (0.5, 1.2), use_cache=False)


def test_block_matrices_are_cached_on_disk(tmp_path, monkeypatch):
    monkeypatch.setenv("BEAM_ENV_CACHE", str(tmp_path))
    t1 = ModeTable.build(P, "mass", (0.05, 0.95), n_modes=4, n_grid=3)
    g1, h1 = t1.block_matrices()
    files = list(tmp_path.glob("block-mass-*.npz"))
    assert len(files) == 1
    t2 = ModeTable.build(P, "mass", (0.05, 0.95), n_modes=4, n_grid=3)  # a new object: read from disk
    g2, h2 = t2.block_matrices()
    assert np.array_equal(g1, g2) and np.array_equal(h1, h2)
    files[0].write_bytes(b"damaged")  # a damaged file is rebuilt with a warning
    t3 = ModeTable.build(P, "mass", (0.05, 0.95), n_modes=4, n_grid=3)
    with pytest.warns(UserWarning, match="rebuilt"):
        g3, _ = t3.block_matrices()
    assert np.array_equal(g1, g3)
    # and a table with another EI shares them (the shapes are the same)
    t4 = t1.with_stiffness(P.replace(youngs_modulus=P.youngs_modulus * 1.05))
    assert t4.block_matrices()[0] is g1
