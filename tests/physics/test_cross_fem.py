"""The exact modal solver against the independent Hermite FEM (beam_env/physics/reference/fem.py)."""

import numpy as np
import pytest

from beam_env.physics import BeamModel, BeamParams, Excitation, natural_frequencies
from beam_env.physics.linkage import PointToPointMotion
from beam_env.physics.modes import static_deflection_parts
from beam_env.physics.reference.fem import BeamFEM

P = BeamParams.paper()
MANEUVER = PointToPointMotion(0.0, 1.2, 0.4, t_start=0.05)


def accel(t):
    return P.gravity * np.cos(MANEUVER.angle(t))


EXCITATION = Excitation(accel=accel, theta_ddot=MANEUVER.accel)


@pytest.mark.parametrize("kind", ["support", "mass"])
def test_first_six_frequencies_match_fem_at_twenty_random_positions(kind):
    rng = np.random.default_rng({"support": 11, "mass": 12}[kind])
    x0s = rng.uniform(0.08, 0.92, 20)
    exact = natural_frequencies(P, kind, x0s, 6)
    # 160 conforming elements: FEM frequency error ~ h^4, measured < 5e-7 for mode 6
    fem = np.array([BeamFEM(P, kind, x0=x0, n_elements=160).natural_frequencies(6) for x0 in x0s])
    np.testing.assert_allclose(exact, fem, rtol=1e-6)


@pytest.mark.parametrize("kind, x0", [("support", 0.6), ("mass", 0.45)])
def test_multi_step_tip_response_matches_fem(kind, x0):
    """0.6 s of the maneuver from Eq 99 made admissible, 120 steps of 5 ms, against all FEM modes."""
    model = BeamModel(P, kind, n_modes=8)
    dt, n = 0.005, 120
    _, tips = model.simulate(model.initial_state(x0), dt, n, EXCITATION)

    def f1(x):
        return static_deflection_parts(P, kind, x0, x, payload_only=True)[0] * P.gravity

    fem = BeamFEM(P, kind, x0=x0, n_elements=160)
    ref = fem.simulate_fixed(
        dt * np.arange(n + 1), accel_fn=accel, theta_ddot_fn=MANEUVER.accel, y0_fn=f1
    ).tip
    peak = np.abs(ref).max()
    assert np.abs(tips - ref[1:]).max() < 1e-4 * peak  # measured: ~1e-9 (support), ~5e-11 (mass)
    # single step: one exact step of 20 ms from the same state
    _, info = model.step(model.initial_state(x0), 0.02, EXCITATION)
    ref1 = fem.simulate_fixed(
        np.array([0.0, 0.02]), accel_fn=accel, theta_ddot_fn=MANEUVER.accel, y0_fn=f1
    ).tip
    assert abs(info.tip_deflection - ref1[1]) < 1e-4 * peak


def test_static_deflection_matches_fem():
    x = np.linspace(0, 1, 9)
    for kind, x0 in (("support", 0.35), ("mass", 0.8)):
        exact = BeamModel(P, kind).static_deflection(x0, x, 9.81, -3.0)
        fem = BeamFEM(P, kind, x0=x0, n_elements=100).static_deflection(x, 9.81, -3.0)
        np.testing.assert_allclose(exact, fem, rtol=1e-6, atol=1e-6 * np.abs(exact).max())
