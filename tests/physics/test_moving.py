"""The quasistatic procedure with a moving support or block against the FEM's continuous motion.

The FEM (beam_env/physics/reference/fem.py) enforces the moving constraint y(x0(t), t) = 0 at every one of its
time steps (or moves the block's mass continuously), with the same optional terms. The full study
with the order of convergence is benchmarks/convergence.py (results in benchmarks/results/).
"""

import numpy as np

from beam_env.physics import BeamModel, BeamParams, Excitation, PhysicsOptions
from beam_env.physics.linkage import PointToPointMotion
from beam_env.physics.reference.fem import BeamFEM

P = BeamParams.paper()
T_END = 0.05
MANEUVER = PointToPointMotion(0.0, 0.3, 0.1)


def path(t):
    return 0.5 + 0.1 * np.sin(2 * np.pi * 5 * t)


def path_dot(t):
    return 0.1 * 2 * np.pi * 5 * np.cos(2 * np.pi * 5 * t)


def path_ddot(t):
    return -0.1 * (2 * np.pi * 5) ** 2 * np.sin(2 * np.pi * 5 * t)


def accel(t):
    return P.gravity * np.cos(MANEUVER.angle(t))


LOAD = Excitation(accel=accel, theta_ddot=MANEUVER.accel, theta_dot=MANEUVER.rate)


def fem_tip(kind, times, **terms):
    fem = BeamFEM(P, kind, x0=path(0.0), n_elements=24, conforming=False)
    sim = fem.simulate_moving(
        times, path, path_dot, path_ddot, accel_fn=accel, theta_ddot_fn=MANEUVER.accel,
        theta_dot_fn=MANEUVER.rate, dt=4e-5, **terms,
    )  # fmt: skip
    return sim.tip[1:]


def modal_tip(kind, dt, every, options=None):
    model = BeamModel(P, kind, n_modes=8, options=options)
    _, tips = model.simulate(
        model.initial_state(path(0.0), "rest"), dt, int(round(T_END / dt)), LOAD, path, path_dot, path_ddot
    )
    return tips[every - 1 :: every]


def test_moving_support_approaches_the_continuous_constraint():
    times = np.arange(0.0, T_END + 1e-12, 2e-3)
    ref = fem_tip("support", times)
    peak = np.abs(ref).max()
    coarse = np.abs(modal_tip("support", 2e-3, 1) - ref).max() / peak
    fine = np.abs(modal_tip("support", 1e-3, 2) - ref).max() / peak
    assert fine < 0.7 * coarse  # measured: 2.8e-4 -> 1.45e-4 (first order; the FEM's floor ~1.5e-4)
    assert fine < 5e-4


def test_block_coriolis_and_moving_mass_terms_match_the_fem_with_the_same_terms():
    times = np.arange(0.0, T_END + 1e-12, 2e-3)
    terms = {"coriolis": True, "moving_mass": True}
    ref = fem_tip("mass", times, **terms)
    peak = np.abs(ref).max()
    with_terms = modal_tip("mass", 2e-3, 1, PhysicsOptions(**terms))
    without = modal_tip("mass", 2e-3, 1)
    err_with = np.abs(with_terms - ref).max() / peak
    err_without = np.abs(without - ref).max() / peak
    assert err_with < 1e-4
    assert err_without > 5 * err_with  # the terms matter at this resolution, and are right
