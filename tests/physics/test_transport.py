"""The moving support's transport step (``PhysicsOptions(moving_support=True)``) against independent routes.

* its coupling matrix G against the mode shapes' derivative in x0 (finite differences of the modes);
* its held step against the closed-form oscillator step;
* a fast move with one step per 5 ms against the paper's quasi-static procedure refined to 256
  substeps (which converges to the same equations), where the unrefined procedure errs 2 %;
* an env episode with the support moving at full speed against the continuous FEM
  (:func:`~beam_env.physics.reference.fem_replay.replay_on_fem`), where the quasi-static step with
  one substep is far off.

The 40-seed study on the FEM is ``benchmarks/results/support_transport.md``.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import beam_env  # noqa: F401  (registers the ids)
from beam_env.physics import BeamParams, PhysicsOptions
from beam_env.physics.modal_step import transport_step
from beam_env.physics.modes import compute_modes, mass_inner_product
from beam_env.physics.table import ModeTable, TabulatedStepper, _slice

P = BeamParams.paper().replace(tip_mass=0.0)  # the tier's lightest payload
TRANSPORT = PhysicsOptions(moving_support=True)


@pytest.fixture(scope="module")
def table() -> ModeTable:
    # the support tier's table: x0 in [0.1, 0.5] m, 8 modes, 1001 points (0.4 mm)
    return ModeTable.build(P, "support", (0.1, 0.5), n_modes=8, n_grid=1001)


def test_coupling_is_the_derivative_of_the_modes(table):
    eps = 1e-5
    for g in (3, 250, 500, 997):
        x0 = float(table.x0[g])
        ms = compute_modes(P, "support", np.array([x0 - eps, x0, x0 + eps]), 8)[0]
        lo, mid, hi = (_slice(ms, slice(i, i + 1)) for i in range(3))
        fd = (mass_inner_product(mid, hi) - mass_inner_product(mid, lo))[0] / (2 * eps)  # <phi_k, d phi_j>
        got = table.transport_matrix()[g]
        assert np.abs(got + got.T).max() == 0.0  # skew
        # measured: 7e-6 to 2e-4 of the largest entry (the cells' O(dx^2), the finite difference's error)
        assert np.abs(got - fd).max() < 1e-3 * np.abs(fd).max()


def test_held_step_is_the_closed_form_step(table):
    held = TabulatedStepper(table, 0.005)
    base, coefs = transport_step(
        table.omega, P.damping_ratio, table.transport_matrix(), table.gamma, table.spacing, 0.005, 1.0
    )
    assert coefs.shape == (1001, 4, 16, 26)
    scale = np.abs(held._m).max(axis=2, keepdims=True)  # row by row: q and u differ by omega
    assert (np.abs(base - held._m) / scale).max() < 1e-9  # measured 1e-13


def _move(table, ns, transport, reverse_every=0, steps=60):
    """Mode 1 ringing while the support moves at 1 m/s from 0.2 m (no loads); the tip after each step."""
    n, dt = table.n_modes, 0.005
    h = dt / ns
    opts = TRANSPORT if transport else PhysicsOptions()
    stepper = TabulatedStepper(table, h, options=opts, max_speed=1.0 if transport else None)

    def grid(x):
        return int((x - table.x0[0]) / table.spacing + 0.5)

    def offset(x):
        return np.array([(x - table.x0[0]) / table.spacing - grid(x)])

    q, u = np.zeros((1, n)), np.zeros((1, n))
    q[0, 0] = 1e-3
    x, i, loads = 0.2, np.array([grid(0.2)]), np.zeros((1, 5))
    tips = []
    for k in range(steps):
        v = -1.0 if reverse_every and (k // reverse_every) % 2 else 1.0
        for _ in range(ns):
            x_new = x + v * h
            mid = np.array([grid(0.5 * (x + x_new))])
            if transport:
                at = offset(0.5 * (x + x_new))
                q, u = stepper.advance(mid, q, u, loads, loads, x0_dot=np.array([v]), x0_offset=at)
            else:
                if mid[0] != i[0]:
                    q, u, _ = stepper.move(i, mid, q, u)
                i = mid
                q, u = stepper.advance(mid, q, u, loads, loads)
            x = x_new
        tips.append(float(table.tip[grid(x) if transport else i[0]] @ q[0]))
    return np.array(tips)


@pytest.mark.parametrize("reverse_every", [0, 3])
def test_one_step_agrees_with_the_refined_quasi_static_procedure(table, reverse_every):
    ref = _move(table, 256, False, reverse_every)

    def err(y):
        return np.sqrt(np.mean((y - ref) ** 2) / np.mean(ref**2))

    one = err(_move(table, 1, True, reverse_every))
    split = err(_move(table, 1, False, reverse_every))
    # measured: constant speed 3.2e-4 (transport, 1 step) against 2.0e-2 (projection, 1 step);
    # reversing every 3 steps 2.6e-4 against 7.7e-3 (8 substeps of the projection: 1.1e-3, 5.7e-4)
    assert one < 1e-3
    assert one < 0.1 * split


def test_env_episode_matches_the_fem():
    from beam_env.physics.reference.fem_replay import replay_on_fem

    results = {}
    for name, kwargs in {"transport": {"options": TRANSPORT}, "quasi-static": {}}.items():
        env = gym.make("beam_env/MovableSupportVibration-v0", n_substeps=1, horizon=0.4, **kwargs).unwrapped
        env.reset(seed=107)
        xs, ret = [float(env.batch.x0[0])], 0.0
        for k in range(env.config.n_steps):  # bang-bang every 6 steps: the support at full speed
            _, r, *_ = env.step(np.array([1.0 if (k // 6) % 2 == 0 else -1.0]))
            ret += r
            xs.append(float(env.batch.x0[0]))
        dt = env.config.dt
        times = np.arange(len(xs)) * dt
        rep = replay_on_fem(
            env.params, "support", env.episode.arm, times, np.array(xs), t_out=times, n_elements=24, dt=1e-4
        )
        fem = -rep.objectives(env.config.y_ref)["vibration"]
        results[name] = (ret - fem) / abs(fem)
    # measured: transport -0.17 %, quasi-static with one substep +5.4 % (the error 8 substeps cure)
    assert abs(results["transport"]) < 0.01
    assert abs(results["quasi-static"]) > 3 * abs(results["transport"])


def test_invalid_uses_name_the_option(table):
    mass = ModeTable.build(P, "mass", (0.2, 0.8), n_modes=4, n_grid=41)
    with pytest.raises(ValueError, match="moving_support applies to kind='support'"):
        TabulatedStepper(mass, 0.005, options=TRANSPORT, max_speed=1.0)
    with pytest.raises(ValueError, match="moving_support needs max_speed"):
        TabulatedStepper(table, 0.005, options=TRANSPORT)
    with pytest.raises(ValueError, match="centrifugal"):
        both = PhysicsOptions(moving_support=True, centrifugal=True)
        TabulatedStepper(table, 0.005, options=both, max_speed=1.0)
    stepper = TabulatedStepper(table, 0.005, options=TRANSPORT, max_speed=1.0)
    z = np.zeros((1, 8))
    with pytest.raises(ValueError, match="max_speed"):
        stepper.advance(np.array([5]), z, z, np.zeros((1, 5)), np.zeros((1, 5)), x0_dot=np.array([1.5]))
    with pytest.raises(ValueError, match="moving_support applies to the movable-support model"):
        gym.make("beam_env/SlidingMassBeam-v0", options=TRANSPORT)


def test_degree_follows_the_travel_per_substep(table):
    # the tier: 1 m/s x 5 ms; kappa = max |G| v h = 0.14: degree 4; 2.5 m/s: 0.36, degree 6
    assert TabulatedStepper(table, 0.005, options=TRANSPORT, max_speed=1.0)._transport.shape[1] == 4 * 16
    assert TabulatedStepper(table, 0.005, options=TRANSPORT, max_speed=2.5)._transport.shape[1] == 6 * 16
    with pytest.raises(ValueError, match="use more n_substeps"):
        TabulatedStepper(table, 0.005, options=TRANSPORT, max_speed=10.0)


def test_mean_speed_bound_holds_for_the_drive():
    from beam_env.envs.actuator import Actuator

    rng = np.random.default_rng(0)
    for h, accel in ((0.005, 100.0), (0.005, 1000.0), (0.000625, 100.0), (0.005, float("inf"))):
        act = Actuator(0.04, 0.2, 1.0, accel, h)
        x, v = rng.uniform(0.04, 0.2, 20000), rng.uniform(-1.0, 1.0, 20000)
        cmd = np.clip(x + rng.uniform(-3.0, 3.0, 20000) * min(accel * h * h, 0.05), 0.04, 0.2)
        x_new, _ = act.move(x, v, cmd)
        assert (np.abs(x_new - x) / h <= act.mean_speed_bound * (1 + 1e-12)).all()


@pytest.fixture(scope="module")
def undamped() -> TabulatedStepper:
    table = ModeTable.build(P.replace(damping_ratio=0.0), "support", (0.1, 0.5), n_modes=8, n_grid=1001)
    return TabulatedStepper(table, 0.005, options=TRANSPORT, max_speed=1.0)


@settings(max_examples=40, deadline=None)
@given(
    g=st.integers(20, 980),
    v=st.floats(-1.0, 1.0).filter(lambda v: v != 0.0),
    seed=st.integers(0, 2**16),
)
def test_undamped_step_is_reversible(undamped, g, v, seed):
    # Lagrange's equations are time-reversible: run back (u -> -u) along the reversed path (v -> -v)
    # and the state returns; measured 1.6e-6 in the energy norm (the polynomial's fit)
    n, om = 8, undamped.table.omega[g]
    rng = np.random.default_rng(seed)
    q0, u0 = rng.normal(size=n) / om, rng.normal(size=n)
    loads, idx = np.zeros((1, 5)), np.array([g])
    q1, u1 = undamped.advance(idx, q0[None], u0[None], loads, loads, x0_dot=np.array([v]))
    q2, u2 = undamped.advance(idx, q1, -u1, loads, loads, x0_dot=np.array([-v]))
    err = np.concatenate([om * (q2[0] - q0), -u2[0] - u0])
    assert np.linalg.norm(err) < 1e-5 * np.linalg.norm(np.concatenate([om * q0, u0]))


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"degree": 3}, "even integer"),
        ({"n_sub": 0}, "n_sub"),
        ({"max_speed": np.nan}, "max_speed"),
        ({"h": 0.0}, "h"),
    ],
)
def test_transport_step_validates_its_inputs(table, changes, match):
    kwargs = {"spacing": table.spacing, "h": 0.005, "max_speed": 1.0, **changes}
    args = (table.omega[:20], P.damping_ratio, table.transport_matrix()[:20], table.gamma[:20])
    with pytest.raises(ValueError, match=match):
        transport_step(*args, **kwargs)
