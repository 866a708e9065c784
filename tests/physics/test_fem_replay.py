"""The FEM replay of an episode's x0 path (beam_env/physics/reference/fem_replay.py).

References are independent of the replay's own integrator: the unmodified
``BeamFEM.simulate_moving`` (same algorithm, matrices assembled over the whole mesh, damping from an
eigen-decomposition at every step), ``BeamFEM.simulate_fixed`` (exact in time per FEM mode), the
exact modal solver ``BeamModel`` and its exact static deflection. The convergence study is
benchmarks/fem_replay_convergence.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from beam_env.physics import BeamModel, BeamParams, Excitation
from beam_env.physics.linkage import (
    PAPER_L1,
    PAPER_L2,
    PAPER_THETA3,
    ArmMotion,
    ConstantMotion,
    FourBarLinkage,
    PointToPointMotion,
)
from beam_env.physics.modes import static_deflection
from beam_env.physics.reference.fem import BeamFEM
from beam_env.physics.reference.fem_replay import FemReplay, _engine, replay_on_fem

P = BeamParams.paper(tip_mass=1.0)
ARM = ArmMotion.direct(PointToPointMotion(0.0, 0.3, 0.1))
FOUR_BAR = ArmMotion.four_bar(
    FourBarLinkage(PAPER_L1, PAPER_L2, PAPER_L2, PAPER_L1),
    PointToPointMotion(math.pi, math.pi + math.radians(10.0), 0.05, 0.01),
    ConstantMotion(PAPER_THETA3),
    branch=1,
)
NE = 12


def _accel(arm, t):
    return float(arm.body_accel(t, P.gravity))


def _simulate_moving(kind, times, x, dt, t_eval=None, arm=ARM, params=P, **terms):
    """The unmodified simulate_moving on the replay's path, from the replay's initial state."""
    fem = BeamFEM(params, kind, x0=0.5, n_elements=NE, conforming=False)
    speeds = np.diff(x) / np.diff(times)

    def x0_dot(t):
        i = min(max(int(np.searchsorted(times, t, side="left")) - 1, 0), speeds.size - 1)
        return float(speeds[i])

    d0 = _engine(params, kind, NE).static_vector(
        float(x[0]), _accel(arm, times[0]), float(arm.theta_ddot(times[0]))
    )
    return fem.simulate_moving(
        times if t_eval is None else t_eval,
        lambda t: float(np.interp(t, times, x)),
        x0_dot,
        lambda t: 0.0,
        lambda t: _accel(arm, t),
        lambda t: float(arm.theta_ddot(t)),
        lambda t: float(arm.theta_dot(t)),
        y0_fn=lambda xx: fem.evaluate(d0, xx),
        dt=dt,
        **terms,
    )


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


# ----------------------------------------------------------------------------- against simulate_moving
def test_block_path_matches_simulate_moving_to_roundoff():
    times = np.linspace(0.0, 0.04, 9)
    x = 0.3 + 0.1 * np.sin(40.0 * times)  # knots with speed jumps; the plain block model ignores x0_dot
    r = replay_on_fem(P, "mass", ARM, times, x, n_elements=NE, dt=2e-4, damping_grid=None)
    ref = _simulate_moving("mass", times, x, 2e-4)
    assert _rel(r.y_tip, ref.tip) < 1e-9
    np.testing.assert_allclose(r.x0, ref.x0, rtol=0, atol=1e-15)


@pytest.mark.parametrize(
    ("kind", "x", "terms", "treatment"),
    [
        ("mass", (0.3, 0.34), {"coriolis": True, "moving_mass": True}, "drop"),
        ("mass", (0.3, 0.34), {"coriolis": True, "centrifugal": True, "rho_inf": 0.6}, "impulse"),
        ("support", (0.5, 0.46), {}, "impulse"),
        ("support", (0.5, 0.46), {"centrifugal": True}, "impulse"),
    ],
)
def test_constant_speed_matches_simulate_moving_to_roundoff(kind, x, terms, treatment):
    # one segment: no interior knot, so the replay's knot treatment plays no part
    times, x = np.array([0.0, 0.04]), np.array(x)
    t_out = np.linspace(0.0, 0.04, 9)
    r = replay_on_fem(
        P,
        kind,
        ARM,
        times,
        x,
        n_elements=NE,
        dt=2e-4,
        damping_grid=None,
        x0_ddot=treatment,
        t_out=t_out,
        **terms,
    )
    ref = _simulate_moving(kind, times, x, 2e-4, t_eval=t_out, **terms)
    assert _rel(r.y_tip, ref.tip) < 1e-9


def test_tabulated_damping_is_close_to_the_exact_one():
    times = np.linspace(0.0, 0.04, 9)
    for kind, x in (
        ("mass", 0.3 + 0.1 * np.sin(40.0 * times)),
        ("support", 0.5 + 0.1 * np.sin(40.0 * times)),
    ):
        exact = replay_on_fem(P, kind, ARM, times, x, n_elements=NE, dt=2e-4, damping_grid=None)
        table = replay_on_fem(P, kind, ARM, times, x, n_elements=NE, dt=2e-4, damping_grid=1e-3)
        assert _rel(table.y_tip, exact.y_tip) < 1e-6
        assert _rel(table.y_vib, exact.y_vib) < 1e-5


# ----------------------------------------------------------------------------- fixed x0
@pytest.mark.parametrize("kind", ["support", "mass"])
def test_fixed_x0_matches_simulate_fixed(kind):
    times = np.linspace(0.0, 0.08, 17)
    x = np.full(times.size, 0.5)
    r = replay_on_fem(P, kind, FOUR_BAR, times, x, n_elements=NE, dt=5e-5)
    fem = BeamFEM(P, kind, x0=0.5, n_elements=NE, conforming=False)
    d0 = _engine(P, kind, NE).static_vector(0.5, _accel(FOUR_BAR, 0.0), float(FOUR_BAR.theta_ddot(0.0)))
    ref = fem.simulate_fixed(
        times,
        lambda t: FOUR_BAR.body_accel(t, P.gravity),
        FOUR_BAR.theta_ddot,
        y0_fn=lambda xx: fem.evaluate(d0, xx),
    )
    vib = ref.tip - ref.tip[0]
    # trapezoidal rule: error ~ (omega_1 dt)^2 of the vibration
    assert np.max(np.abs(r.y_tip - ref.tip)) < 1e-3 * np.max(np.abs(vib))


@pytest.mark.parametrize(("kind", "x0"), [("support", 0.5), ("mass", 0.505)])
def test_fixed_x0_matches_the_exact_modal_solver(kind, x0):
    # 100 elements: nodes at the pin / at both block edges, where the Hermite FEM is exact in statics
    times = 0.005 * np.arange(17)
    r = replay_on_fem(P, kind, FOUR_BAR, times, np.full(times.size, x0), n_elements=100, dt=5e-5)
    bm = BeamModel(P, kind, n_modes=8)
    a0, tdd0 = _accel(FOUR_BAR, 0.0), float(FOUR_BAR.theta_ddot(0.0))
    state = bm.initial_state(x0, lambda xx: static_deflection(P, kind, x0, xx, a0, tdd0))
    _, tips = bm.simulate(state, 0.005, times.size - 1, Excitation.from_arm(FOUR_BAR, P.gravity))
    vib = tips - r.y_tip[0]
    assert abs(r.y_tip[0] - float(static_deflection(P, kind, x0, [P.length], a0, tdd0)[0])) < 1e-8 * abs(
        r.y_tip[0]
    )
    assert np.max(np.abs(r.y_tip[1:] - tips)) < 1e-3 * np.max(np.abs(vib))


# ----------------------------------------------------------------------------- y_qs
@pytest.mark.parametrize(
    ("kind", "x0"), [("support", 0.5), ("support", 0.83), ("mass", 0.505), ("mass", 0.215)]
)
def test_quasi_static_tip_is_the_exact_static_deflection_at_conforming_positions(kind, x0):
    # with 100 elements x0 (support) or both block edges (block) are nodes; 1e-8: the round-off of
    # a solve with K (condition ~ n_elements^4)
    times = np.array([0.0, 0.02, 0.04, 0.06])
    r = replay_on_fem(P, kind, FOUR_BAR, times, np.full(4, x0), n_elements=100, dt=1e-3)
    st = FOUR_BAR.state(times)
    accel = P.gravity * np.cos(st.theta) + st.a_B_t
    exact = [
        static_deflection(P, kind, x0, [P.length], a, b)[0] for a, b in zip(accel, st.theta_ddot, strict=True)
    ]
    np.testing.assert_allclose(r.y_qs, exact, rtol=1e-8)
    assert abs(r.y_vib[0]) < 1e-12 * abs(r.y_tip[0])  # starts in static equilibrium


def test_quasi_static_tip_of_the_block_is_exact_anywhere():
    # Hermite cubics give exact nodal statics for any load (the block is a load): no mesh error
    x0, a, b = 0.4321, 9.0, 3.0
    exact = float(static_deflection(P, "mass", x0, [P.length], a, b)[0])
    for ne in (12, 24, 48):
        assert _engine(P, "mass", ne).static_tip(x0, a, b, 0.0) == pytest.approx(exact, rel=1e-8)


def test_quasi_static_tip_of_the_support_converges_between_nodes():
    # a pin inside an element is not in the FEM space: y_qs converges with the mesh
    x0, a, b = 0.4321, 9.0, 3.0
    exact = float(static_deflection(P, "support", x0, [P.length], a, b)[0])
    errs = [abs(_engine(P, "support", ne).static_tip(x0, a, b, 0.0) / exact - 1.0) for ne in (12, 24, 48)]
    assert errs[0] > errs[1] > errs[2] and errs[2] < 1e-3


def test_quasi_static_tip_equals_the_fem_static_solution_with_coriolis():
    times = np.array([0.0, 0.02, 0.04])
    x = np.array([0.2, 0.22, 0.25])
    r = replay_on_fem(P, "mass", FOUR_BAR, times, x, n_elements=NE, dt=1e-3, coriolis=True)
    for j, t in enumerate(times):
        fem = BeamFEM(P, "mass", x0=0.5, n_elements=NE, conforming=False)
        st = FOUR_BAR.state(t)
        accel = P.gravity * math.cos(float(st.theta)) + float(st.a_B_t)
        _, K, ba, bt = fem.system(x[j])
        cor = 2.0 * float(st.theta_dot) * r.x0_dot[j]
        f = accel * ba + float(st.theta_ddot) * bt + cor * fem._block(x[j])["ba"]
        assert r.y_qs[j] == pytest.approx(np.linalg.solve(K, f)[fem.tip_dof], rel=1e-10)
    assert r.x0_dot[0] == 0.0 and r.x0_dot[1] == pytest.approx(1.0) and r.x0_dot[2] == pytest.approx(1.5)


def test_block_matrices_match_the_fem():
    fem = BeamFEM(P, "mass", x0=0.5, n_elements=NE, conforming=False)
    eng = _engine(P, "mass", NE)
    h = 1.0 / NE
    for x0 in (0.005, 0.006, 0.5 * h, h, h + 0.004, 0.5, 0.995):
        s, e, blk = eng.block(x0, True)
        ref = fem._block(x0, with_convective=True)
        for key in ("M", "G", "H"):
            full = np.zeros_like(ref[key])
            full[s:e, s:e] = blk[key]
            np.testing.assert_allclose(full, ref[key], rtol=0, atol=1e-12 * np.max(np.abs(ref[key])))
        for key in ("ba", "bt"):
            full = np.zeros_like(ref[key])
            full[s:e] = blk[key]
            np.testing.assert_allclose(full, ref[key], rtol=0, atol=1e-13)


# ----------------------------------------------------------------------------- payload events, x0_ddot
@pytest.mark.parametrize("kind", ["support", "mass"])
def test_payload_event_matches_a_split_exact_run(kind):
    times = np.linspace(0.0, 0.06, 13)
    te, m_new = 0.03, 0.2
    r = replay_on_fem(
        P, kind, FOUR_BAR, times, np.full(13, 0.6), n_elements=NE, dt=5e-5, payload_events=[(te, m_new)]
    )
    fem1 = BeamFEM(P, kind, x0=0.6, n_elements=NE, conforming=False)
    d0 = _engine(P, kind, NE).static_vector(0.6, _accel(FOUR_BAR, 0.0), float(FOUR_BAR.theta_ddot(0.0)))
    load = (lambda t: FOUR_BAR.body_accel(t, P.gravity), FOUR_BAR.theta_ddot)
    a = fem1.simulate_fixed(times[:7], *load, y0_fn=lambda xx: fem1.evaluate(d0, xx), return_state=True)
    fem2 = BeamFEM(P.replace(tip_mass=m_new), kind, x0=0.6, n_elements=NE, conforming=False)
    b = fem2.simulate_fixed(
        times[6:],
        *load,
        y0_fn=lambda xx: fem2.evaluate(a.d[-1], xx),
        v0_fn=lambda xx: fem2.evaluate(a.v[-1], xx),
    )
    ref = np.concatenate([a.tip, b.tip[1:]])
    assert np.max(np.abs(r.y_tip - ref)) < 3e-3 * np.max(np.abs(ref - ref[0]))
    assert list(r.tip_mass) == [1.0] * 7 + [m_new] * 6  # the output at te has the payload before it
    # y_qs switches with the payload
    eng2 = _engine(P.replace(tip_mass=m_new), kind, NE)
    st = FOUR_BAR.state(times[7])
    assert r.y_qs[7] == pytest.approx(
        eng2.static_tip(
            0.6, P.gravity * math.cos(float(st.theta)) + float(st.a_B_t), float(st.theta_ddot), 0.0
        ),
        rel=1e-12,
    )


def test_ramp_converges_to_the_impulse():
    times = np.array([0.0, 0.006, 0.012, 0.018, 0.03])
    x = np.array([0.30, 0.30, 0.312, 0.30, 0.30])  # speed jumps 0 -> 2 -> -2 -> 0 m/s
    opts = {
        "kind": "mass",
        "arm": FOUR_BAR,
        "times": times,
        "x0_knots": x,
        "n_elements": NE,
        "coriolis": True,
        "moving_mass": True,
        "dt": 2e-5,
    }
    imp = replay_on_fem(P, **opts)
    errs = [
        _rel(replay_on_fem(P, **opts, x0_ddot="ramp", ramp_time=tau).y_tip, imp.y_tip) for tau in (2e-3, 1e-3)
    ]
    drop = replay_on_fem(P, **opts, x0_ddot="drop")
    assert errs[1] < 0.35 * errs[0]  # ~ tau^2
    assert errs[1] < 0.1 * _rel(drop.y_tip, imp.y_tip)  # the impulse is what the ramp tends to


# ----------------------------------------------------------------------------- objectives, validation
def test_objectives_are_the_sums_after_the_start():
    times = np.linspace(0.0, 0.02, 5)
    r = replay_on_fem(P, "mass", FOUR_BAR, times, np.full(5, 0.3), n_elements=NE, dt=1e-3)
    assert isinstance(r, FemReplay)
    assert r.tip is r.y_tip and r.tip_static is r.y_qs
    np.testing.assert_array_equal(r.y_vib, r.y_tip - r.y_qs)
    obj = r.objectives(1e-3)
    assert obj["tip"] == pytest.approx(np.sum((r.y_tip[1:] / 1e-3) ** 2), rel=1e-14)
    assert obj["vibration"] == pytest.approx(np.sum(((r.y_tip[1:] - r.y_qs[1:]) / 1e-3) ** 2), rel=1e-14)
    assert r.objectives(1e-3, t_start=0.01)["tip"] == pytest.approx(np.sum((r.y_tip[3:] / 1e-3) ** 2))
    with pytest.raises(ValueError, match="y_ref"):
        r.objectives(0.0)


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"kind": "pin"}, "kind"),
        ({"times": [0.0, 0.01, 0.01]}, "times"),
        ({"times": [0.0, 0.02, 0.01]}, "times"),
        ({"x0_knots": [0.3, 0.3]}, "x0_knots"),
        ({"x0_knots": [0.3, 0.3, 1.2]}, "x0_knots"),
        ({"x0_knots": [0.3, 0.3, 0.001]}, "x0_knots"),
        ({"kind": "support", "x0_knots": [0.3, 0.3, 1.0]}, "x0_knots"),
        ({"kind": "support", "coriolis": True}, "coriolis"),
        ({"kind": "support", "moving_mass": True}, "moving_mass"),
        ({"dt": 0.0}, "dt"),
        ({"n_elements": 1}, "n_elements"),
        ({"t_out": [0.0, 0.05]}, "t_out"),
        ({"payload_events": [(0.0, 1.0)]}, "payload_events"),
        ({"payload_events": [(0.01, -1.0)]}, "payload_events"),
        ({"x0_ddot": "smooth"}, "x0_ddot"),
        ({"x0_ddot": "ramp", "ramp_time": 0.01}, "ramp_time"),
        ({"damping_grid": -1.0}, "damping_grid"),
        ({"rho_inf": 1.5}, "rho_inf"),
        ({"arm": None}, "arm"),
    ],
)
def test_invalid_inputs_name_the_parameter(changes, match):
    args = {"params": P, "kind": "mass", "arm": ARM, "times": [0.0, 0.01, 0.02], "x0_knots": [0.3, 0.3, 0.3]}
    args.update(changes)
    with pytest.raises(ValueError, match=match):
        replay_on_fem(**args)
