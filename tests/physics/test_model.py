"""BeamModel: the public API, limits, projections and the static correction."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from beam_env.physics import BeamModel, BeamParams, Excitation, PhysicsOptions
from beam_env.physics.modes import static_deflection_parts

P = BeamParams.paper()
GRAVITY = Excitation.constant(9.81)


def test_public_api_names():
    p = BeamParams.paper()
    for name in (
        "length",
        "youngs_modulus",
        "area_moment",
        "mass_per_length",
        "tip_mass",
        "block_mass_per_length",
        "block_length",
        "gravity",
        "damping_ratio",
    ):
        assert isinstance(getattr(p, name), float)
    bm = BeamModel(p, kind="support")
    assert bm.natural_frequencies(0.5, 4).shape == (4,)
    assert bm.static_deflection(0.5, np.array([0.2, 1.0]), accel=9.81, theta_ddot=0.0).shape == (2,)
    assert BeamModel(p, kind="mass").natural_frequencies(0.5, 2)[0] > 0


def test_paper_preset_is_eq94_in_si():
    p = BeamParams.paper()
    assert (
        p.length == 1.0
        and p.youngs_modulus == pytest.approx(2.1e11)
        and p.area_moment == pytest.approx(1.22656e-7)
    )
    assert p.mass_per_length == pytest.approx(3.0) and p.block_mass_per_length == pytest.approx(60.0)
    assert p.block_length == pytest.approx(0.01) and p.tip_mass == 2.0
    assert p.frequency_scale == pytest.approx(92.66, abs=0.01)  # NOTES.md


@pytest.mark.parametrize(
    "field, value",
    [
        ("length", 0.0),
        ("youngs_modulus", -1.0),
        ("area_moment", float("nan")),
        ("mass_per_length", 0.0),
        ("tip_mass", -0.1),
        ("block_mass_per_length", -1.0),
        ("block_length", 2.0),
        ("gravity", float("inf")),
        ("damping_ratio", 1.5),
    ],
)
def test_invalid_params_name_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        BeamParams.paper(**{field: value})


def test_invalid_model_arguments():
    with pytest.raises(ValueError, match="kind"):
        BeamModel(P, kind="spring")
    with pytest.raises(ValueError, match="n_modes"):
        BeamModel(P, n_modes=0)
    with pytest.raises(ValueError, match="params"):
        BeamModel({"length": 1.0})
    with pytest.raises(ValueError, match="kind='mass'"):
        BeamModel(P, "support", options=PhysicsOptions(coriolis=True))
    bm = BeamModel(P, "support")
    state = bm.initial_state(0.5)
    with pytest.raises(ValueError, match="dt"):
        bm.step(state, float("nan"), GRAVITY)
    with pytest.raises(ValueError, match="x0"):
        bm.step(state, 0.01, GRAVITY, x0=1.2)
    with pytest.raises(ValueError, match="accel"):
        bm.static_deflection(0.5, [1.0], accel=float("nan"))


def test_damped_response_settles_on_the_exact_static_deflection():
    """The static (mode-acceleration) correction removes truncation from the quasi-static part."""
    for kind, n in (("support", 2), ("mass", 2), ("mass", 6)):
        bm = BeamModel(P.replace(damping_ratio=0.3), kind, n_modes=n)
        state = bm.initial_state(0.45, "rest")
        state, tips = bm.simulate(state, 0.005, 300, GRAVITY)
        static = bm.static_deflection(0.45, [P.length])[0]
        assert abs(tips[-1] - static) < 1e-9 * abs(static)


def test_one_step_equals_two_half_steps():
    bm = BeamModel(P, "mass", n_modes=8)
    s0 = bm.initial_state(0.3)
    one, _ = bm.step(s0, 0.01, GRAVITY)
    half, _ = bm.step(s0, 0.005, GRAVITY)
    two, _ = bm.step(half, 0.005, GRAVITY)
    np.testing.assert_allclose(two.q, one.q, rtol=1e-10, atol=1e-14 * np.abs(one.q).max())
    np.testing.assert_allclose(two.qdot, one.qdot, rtol=1e-10, atol=1e-12 * np.abs(one.qdot).max())


def test_payload_static_initial_state_is_eq99_for_the_cantilever():
    p = P.replace(block_mass_per_length=0.0)
    x = np.linspace(0, p.length, 11)
    eq99 = p.tip_mass * p.gravity * x**2 / (2 * p.flexural_rigidity) * (x / 3 - p.length)
    np.testing.assert_allclose(
        static_deflection_parts(p, "mass", 0.5, x, payload_only=True)[0] * p.gravity,
        eq99,
        rtol=1e-9,
        atol=1e-15,
    )
    bm = BeamModel(p, "mass", n_modes=8)
    state = bm.initial_state(0.5)
    # the modal expansion of Eq 99 plus the static correction reproduces it at t = 0 (no load at t=0 here)
    y = bm.deflection(state, x, Excitation.constant(0.0))
    np.testing.assert_allclose(y, eq99, atol=1e-4 * np.abs(eq99).max())


def test_support_initial_state_is_admissible():
    bm = BeamModel(P, "support", n_modes=8)
    state = bm.initial_state(0.6)
    y = bm.deflection(state, [0.0, 0.6], Excitation.constant(0.0))
    assert np.all(np.abs(y) < 1e-12)


def test_support_at_the_tip_stops_the_tip_moving():
    tips = []
    for x0 in (0.9, 0.99, 0.999, 0.9999):
        bm = BeamModel(P, "support", n_modes=6)
        state = bm.initial_state(x0, "rest")
        _, tip = bm.simulate(state, 0.002, 50, GRAVITY)
        tips.append(np.abs(tip).max())
    assert all(a > b for a, b in zip(tips, tips[1:], strict=False))
    # the tip moves with the overhang l - x0 (slope at the pin times the overhang): linear -> 0
    assert tips[3] / tips[2] == pytest.approx(0.1, rel=0.05)


def test_vanishing_block_gives_the_plain_cantilever_response():
    ref = BeamModel(P.replace(block_mass_per_length=0.0), "mass", n_modes=6)
    light = BeamModel(P.replace(block_mass_per_length=1e-9), "mass", n_modes=6)
    _, a = ref.simulate(ref.initial_state(0.2), 0.005, 60, GRAVITY)
    _, b = light.simulate(light.initial_state(0.7), 0.005, 60, GRAVITY)
    np.testing.assert_allclose(b, a, rtol=1e-7, atol=1e-9 * np.abs(a).max())


@settings(max_examples=20, deadline=None)
@given(x_from=st.floats(0.1, 0.9), x_to=st.floats(0.1, 0.9))
def test_projection_never_adds_kinetic_energy(x_from, x_to):
    """P is the M-orthogonal projection onto the new modes: a contraction of the velocity field.

    (For the support the mass distribution is the same before and after; a moving block changes
    it, so there the old field's kinetic energy is measured with the new mass, see the next test.)
    """
    kind = "support"
    bm = BeamModel(P, kind, n_modes=6)
    rng = np.random.default_rng(int(1000 * x_from))
    state = bm.initial_state(x_from, "rest")
    state.qdot = rng.normal(size=6)
    state.q = rng.normal(size=6) * 1e-4
    new, de = bm.project(state, x_to)
    assert 0.5 * np.sum(new.qdot**2) <= 0.5 * np.sum(state.qdot**2) * (1 + 1e-12)
    assert de == pytest.approx(bm.energy(new) - bm.energy(state), rel=1e-12, abs=1e-18)


def test_block_projection_is_a_contraction_in_the_new_mass_norm():
    bm = BeamModel(P.replace(block_mass_per_length=600.0), "mass", n_modes=6)
    rng = np.random.default_rng(3)
    state = bm.initial_state(0.7, "rest")
    state.qdot = rng.normal(size=6)
    new, _ = bm.project(state, 0.3)
    ms_old, ms_new = bm.modes(0.7), bm.modes(0.3)
    # kinetic energy of the old velocity field with the new mass distribution, by quadrature
    x, w, phi_new = ms_new.quadrature()
    v_old = ms_old.shape(x[0])[0] @ state.qdot
    tip_old = ms_old.tip()[0] @ state.qdot
    ke_old_in_new_mass = 0.5 * (np.sum(w[0] * v_old**2) + P.tip_mass * tip_old**2)
    assert 0.5 * np.sum(new.qdot**2) <= ke_old_in_new_mass * (1 + 1e-9)


def test_projection_onto_the_same_position_is_the_identity():
    bm = BeamModel(P, "support", n_modes=6)
    state = bm.initial_state(0.4)
    new, de = bm.project(state, 0.4)
    np.testing.assert_array_equal(new.q, state.q)
    assert de == 0.0


def test_more_modes_converge():
    tips = {}
    for n in (4, 8, 12):
        bm = BeamModel(P, "mass", n_modes=n)
        _, tips[n] = bm.simulate(bm.initial_state(0.5), 0.002, 100, GRAVITY)
    peak = np.abs(tips[12]).max()
    assert np.abs(tips[8] - tips[12]).max() < np.abs(tips[4] - tips[12]).max()
    assert np.abs(tips[8] - tips[12]).max() < 1e-4 * peak


def test_centrifugal_option_lowers_the_frequencies():
    spin = Excitation(accel=lambda t: 0 * t, theta_dot=lambda t: 0 * t + 50.0)
    plain = BeamModel(P.replace(damping_ratio=0.0), "mass", n_modes=4)
    soft = BeamModel(
        P.replace(damping_ratio=0.0), "mass", n_modes=4, options=PhysicsOptions(centrifugal=True)
    )
    s = plain.initial_state(0.5)
    # a free vibration's energy ratio stays bounded, but phases drift: compare periods via zero crossings
    _, a = plain.simulate(s, 0.0005, 400, spin)
    _, b = soft.simulate(s, 0.0005, 400, spin)
    crossings = [np.sum(np.diff(np.sign(x - x.mean())) != 0) for x in (a, b)]
    assert crossings[1] <= crossings[0]
    assert not np.allclose(a, b)
