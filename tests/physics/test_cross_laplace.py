"""The exact modal step against the paper's own route: the Laplace-domain solution, inverted numerically.

laplace.py documents where its numerical inversion is reliable (de Hoog, double precision: up to
omega_1 t ~ 6 for the tip): the comparisons stay inside that range. The Laplace route solves the
undamped PDE, so the modal model runs with damping_ratio = 0.
"""

import numpy as np
import pytest

from beam_env.physics import BeamModel, BeamParams, Excitation
from beam_env.physics.reference.laplace import constant_transform, cosine_transform, laplace_tip_response

P0 = BeamParams.paper(damping_ratio=0.0)


def test_eq99_start_under_the_papers_loading_matches_laplace():
    """Model 2 with the paper's data: Eq 99's initial shape, accel = g cos(pi t / 4) (Eq 95)."""
    p, x0 = P0, 0.3
    l, ei, mp = p.length, p.flexural_rigidity, p.tip_mass
    # f1 = m_p g x^2 (x/3 - l) / (2 EI), ascending coefficients (Eq 99)
    f1 = (0.0, 0.0, -mp * p.gravity * l / (2 * ei), mp * p.gravity / (6 * ei))
    model = BeamModel(p, "mass", n_modes=10)
    w = np.pi / 4
    load = Excitation(accel=lambda t: p.gravity * np.cos(w * t))
    dt, n = 0.005, 7  # multi-step: 7 steps of 5 ms (omega_1 t <= 6)
    _, tips = model.simulate(model.initial_state(x0), dt, n, load)
    t = dt * np.arange(1, n + 1)
    ref = laplace_tip_response(
        p, "mass", x0, t, f1_coeffs=f1, accel_transform=cosine_transform(p.gravity, w), precision="double"
    )
    peak = np.abs(ref).max()
    np.testing.assert_allclose(tips, ref, atol=1e-4 * peak)
    # single step of 30 ms from Eq 99
    _, info = model.step(model.initial_state(x0), 0.03, load)
    one = laplace_tip_response(
        p,
        "mass",
        x0,
        np.array([0.03]),
        f1_coeffs=f1,
        accel_transform=cosine_transform(p.gravity, w),
        precision="double",
    )
    assert abs(info.tip_deflection - one[0]) < 1e-4 * peak


@pytest.mark.parametrize("x0", [0.4, 0.75])
def test_support_from_rest_under_a_suddenly_applied_load_matches_laplace(x0):
    p = P0
    model = BeamModel(p, "support", n_modes=10)
    dt = 0.002  # the support stiffens the beam: omega_1 is higher, so the reliable range is shorter
    omega1 = model.natural_frequencies(x0, 1)[0]
    n = int(6.0 / omega1 / dt)
    _, tips = model.simulate(model.initial_state(x0, "rest"), dt, n, Excitation.constant(p.gravity))
    t = dt * np.arange(1, n + 1)
    # mpmath (dps 30): the support's higher modes need the longer reach (omega_n t <= 57, laplace.py)
    ref = laplace_tip_response(
        p, "support", x0, t, accel_transform=constant_transform(p.gravity), precision="mp"
    )
    np.testing.assert_allclose(
        tips, ref, atol=1e-4 * np.abs(ref).max()
    )  # measured 4.6e-5, 2.9e-5 of the peak
