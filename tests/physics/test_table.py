"""The tabulated fast path against the exact solver, and its cache."""

import numpy as np
import pytest

from beam_env.physics import BeamModel, BeamParams, Excitation, PhysicsOptions
from beam_env.physics.stacked import StackedStepper
from beam_env.physics.table import ModeTable, TabulatedStepper

P = BeamParams.paper()


@pytest.fixture(scope="module", params=["support", "mass"])
def table(request, tmp_path_factory):
    import os

    os.environ["BEAM_ENV_CACHE"] = str(tmp_path_factory.mktemp("cache"))
    yield ModeTable.build(P, request.param, (0.2, 0.8), n_modes=6, n_grid=121)
    del os.environ["BEAM_ENV_CACHE"]


def test_table_reproduces_the_exact_solver_on_the_same_path(table):
    """x0 on grid points, moving by at most one cell a step: the same physics, so the same numbers.

    (For longer moves the table sweeps through every cell while BeamModel.project jumps directly;
    in a truncated basis those differ slightly, see test_long_moves_follow_every_cell.)
    """
    model = BeamModel(P, table.kind, n_modes=6)
    h = 0.0025
    stepper = TabulatedStepper(table, h)
    load = Excitation(accel=lambda t: 9.81 * np.cos(2.0 * t), theta_ddot=lambda t: 3.0 * np.sin(5.0 * t))
    i = 60
    state = model.initial_state(float(table.x0[i]))
    q, v, idx = state.q[None].copy(), state.qdot[None].copy(), np.array([i])
    rng = np.random.default_rng(0)
    for k in range(120):
        j = int(np.clip(idx[0] + rng.integers(-1, 2), 0, table.x0.size - 1))
        t = k * h
        state, info = model.step(state, h, load, x0=float(table.x0[j]))
        q, v, de = stepper.move(idx, np.array([j]), q, v)
        idx = np.array([j])
        nodes = t + h * stepper.nodes
        q, v = stepper.advance(idx, q, v, load.accel(nodes)[None], load.theta_ddot(nodes)[None])
        tip, _, energy = stepper.outputs(
            idx, q, v, load.accel(np.array([t + h])), load.theta_ddot(np.array([t + h]))
        )
        assert tip[0] == pytest.approx(info.tip_deflection, rel=1e-9, abs=1e-15)
        assert energy[0] == pytest.approx(info.energy, rel=1e-9)


def test_batched_stepping_equals_single_beams(table):
    stepper = TabulatedStepper(table, 0.005)
    rng = np.random.default_rng(1)
    n = 5
    idx = rng.integers(20, 100, n)
    q, v = rng.normal(size=(n, 6)) * 1e-4, rng.normal(size=(n, 6)) * 1e-2
    target = idx + rng.integers(-12, 13, n)
    acc, tdd = rng.normal(size=(n, 5)), rng.normal(size=(n, 5))
    qb, vb, eb = stepper.move(idx, target, q, v)
    qb, vb = stepper.advance(target, qb, vb, acc, tdd)
    for b in range(n):
        qs, vs, es = stepper.move(idx[b : b + 1], target[b : b + 1], q[b : b + 1], v[b : b + 1])
        qs, vs = stepper.advance(target[b : b + 1], qs, vs, acc[b : b + 1], tdd[b : b + 1])
        np.testing.assert_array_equal(qs[0], qb[b])
        np.testing.assert_array_equal(vs[0], vb[b])
        assert es[0] == eb[b]


def test_stacked_steppers_give_each_stepper_s_numbers(table):
    """Mixed payloads on the stacked steppers: bit for bit what each beam's own stepper gives."""
    other = ModeTable.build(P.replace(tip_mass=0.5), table.kind, (0.2, 0.8), n_modes=6, n_grid=121)
    options = PhysicsOptions(coriolis=table.kind == "mass")
    steppers = [TabulatedStepper(t, 0.005, options) for t in (table, other)]
    stack = StackedStepper(steppers)
    rng = np.random.default_rng(3)
    n = 6
    group = np.array([0, 1, 1, 0, 1, 0])
    idx = rng.integers(20, 100, n)
    target = idx + rng.integers(-12, 13, n)
    q, v = rng.normal(size=(n, 6)) * 1e-4, rng.normal(size=(n, 6)) * 1e-2
    acc, tdd, thd = rng.normal(size=(n, 5)), rng.normal(size=(n, 5)), rng.normal(size=(n, 5))
    xd = rng.normal(size=n)
    rows = stack.row_offset[group]
    qb, vb, eb = stack.move(idx + rows, target + rows, q, v)
    qb, vb = stack.advance(target + rows, qb, vb, acc, tdd, thd, x0_dot=xd)
    yb = stack.outputs(target + rows, qb, vb, acc[:, -1], tdd[:, -1])
    for g, st in enumerate(steppers):
        s = np.flatnonzero(group == g)
        qs, vs, es = st.move(idx[s], target[s], q[s], v[s])
        qs, vs = st.advance(target[s], qs, vs, acc[s], tdd[s], thd[s], x0_dot=xd[s])
        ys = st.outputs(target[s], qs, vs, acc[s, -1], tdd[s, -1])
        np.testing.assert_array_equal(qb[s], qs)
        np.testing.assert_array_equal(vb[s], vs)
        np.testing.assert_array_equal(eb[s], es)
        for a, b in zip(yb, ys, strict=True):
            np.testing.assert_array_equal(a[s], b)


def test_stacked_plants_in_families_give_each_stepper_s_numbers(table):
    """Randomized plants (EI and damping of two payloads' tables) in slots filled on first use, the
    plants of one payload a family sharing its move products; with the moving-mass force on the
    block. Bit for bit what each beam's own stepper gives, and a move within one family's rows."""
    options = (
        PhysicsOptions(coriolis=True, moving_mass=True, moving_mass_step="perturbation")
        if table.kind == "mass"
        else PhysicsOptions()
    )
    other = ModeTable.build(P.replace(tip_mass=0.5), table.kind, (0.2, 0.8), n_modes=6, n_grid=121)
    nominal = [TabulatedStepper(t, 0.005, options) for t in (table, other)]
    plants = []
    for base, st in zip((table, other), nominal, strict=True):
        for ei, zeta in ((0.9, 0.02), (1.1, 0.005)):
            true = base.with_stiffness(
                base.params.replace(youngs_modulus=base.params.youngs_modulus * ei, damping_ratio=zeta)
            )
            plants.append(TabulatedStepper(true, 0.005, options, like=st))
    families = [0, 0, 1, 1]
    stack = StackedStepper([None] * 4, families, like=nominal[0])
    rng = np.random.default_rng(4)
    n = 8
    group = np.array([3, 0, 2, 1, 0, 3, 2, 1])
    for g in np.unique(group):
        stack.fill(int(g), plants[g])
    stack.fill(0, plants[1])  # a filled slot stays as it is
    assert stack.steppers[0] is plants[0]
    np.testing.assert_array_equal(stack.slot_damping, [0.02, 0.005, 0.02, 0.005])
    idx = rng.integers(20, 100, n)
    target = idx + rng.integers(-12, 13, n)
    q, v = rng.normal(size=(n, 6)) * 1e-4, rng.normal(size=(n, 6)) * 1e-2
    acc, tdd, thd = rng.normal(size=(n, 5)), rng.normal(size=(n, 5)), rng.normal(size=(n, 5))
    xd, xdd = rng.normal(size=n), rng.normal(size=n)
    xd[1] = xdd[1] = 0.0  # one block at rest: the moving-mass force skips it
    kw = {"x0_dot": xd, "x0_ddot": xdd} if table.kind == "mass" else {}
    rows = stack.row_offset[group]
    qb, vb, eb = stack.move(idx + rows, target + rows, q, v)
    qb, vb = stack.advance(target + rows, qb, vb, acc, tdd, thd if table.kind == "mass" else None, **kw)
    yb = stack.outputs(target + rows, qb, vb, acc[:, -1], tdd[:, -1])
    sb = stack.static_tip(target + rows, acc[:, -1], tdd[:, -1])
    for g, st in enumerate(plants):
        s = np.flatnonzero(group == g)
        qs, vs, es = st.move(idx[s], target[s], q[s], v[s])
        kws = {k: a[s] for k, a in kw.items()}
        qs, vs = st.advance(
            target[s], qs, vs, acc[s], tdd[s], thd[s] if table.kind == "mass" else None, **kws
        )
        np.testing.assert_array_equal(qb[s], qs)
        np.testing.assert_array_equal(vb[s], vs)
        np.testing.assert_array_equal(eb[s], es)
        for a, b in zip(yb, st.outputs(target[s], qs, vs, acc[s, -1], tdd[s, -1]), strict=True):
            np.testing.assert_array_equal(a[s], b)
        np.testing.assert_array_equal(sb[s], st.static_tip(target[s], acc[s, -1], tdd[s, -1]))
    # one beam, the scalar branch of move: family 1's rows
    q1, v1, _ = stack.move(idx[:1] + rows[0], target[:1] + rows[0], q[:1], v[:1])
    q2, v2, _ = plants[3].move(idx[:1], target[:1], q[:1], v[:1])
    np.testing.assert_array_equal(q1, q2)
    np.testing.assert_array_equal(v1, v2)


def test_stacked_stepper_refuses_what_it_cannot_stack(table):
    st = TabulatedStepper(table, 0.005)
    with pytest.raises(ValueError, match="at least 2"):
        StackedStepper([st])
    with pytest.raises(ValueError, match="one grid"):
        StackedStepper([st, TabulatedStepper(table, 0.0025)])
    with pytest.raises(ValueError, match="centrifugal"):
        slow = TabulatedStepper(table, 0.005, PhysicsOptions(centrifugal=True))
        StackedStepper([slow, slow])
    with pytest.raises(ValueError, match="a stepper in steppers or like"):
        StackedStepper([None, None])
    with pytest.raises(ValueError, match="families must be 2 integers"):
        StackedStepper([st, st], families=[0])
    other = ModeTable.build(P.replace(tip_mass=0.5), table.kind, (0.2, 0.8), n_modes=6, n_grid=121)
    stack = StackedStepper([st, None], families=[0, 0])
    with pytest.raises(ValueError, match="other modes than its family"):
        stack.fill(1, TabulatedStepper(other, 0.005))
    with pytest.raises(ValueError, match="one grid"):
        stack.fill(1, TabulatedStepper(table, 0.0025))
    if table.kind == "mass":
        exact = TabulatedStepper(table, 0.005, PhysicsOptions(moving_mass=True))
        with pytest.raises(ValueError, match="perturbation"):
            StackedStepper([exact, exact])


def test_long_moves_follow_every_cell(table):
    """A move of many cells equals the neighbouring projections applied one by one (to rounding)."""
    stepper = TabulatedStepper(table, 0.005)
    rng = np.random.default_rng(2)
    q, v = rng.normal(size=(1, 6)), rng.normal(size=(1, 6))
    qa, va, _ = stepper.move(np.array([10]), np.array([47]), q, v)
    z = np.stack([q[0], v[0]], axis=1)
    for c in range(10, 47):
        z = table.p_up[c] @ z
    np.testing.assert_allclose(qa[0], z[:, 0], rtol=1e-12, atol=1e-15)
    qb, vb, _ = stepper.move(np.array([47]), np.array([10]), qa, va)
    for c in range(47, 10, -1):
        z = table.p_down[c - 1] @ z
    np.testing.assert_allclose(qb[0], z[:, 0], rtol=1e-12, atol=1e-15)


def test_corrupt_cache_file_is_rebuilt(tmp_path, monkeypatch):
    monkeypatch.setenv("BEAM_ENV_CACHE", str(tmp_path))
    first = ModeTable.build(P, "support", (0.3, 0.7), n_modes=3, n_grid=11)
    (path,) = tmp_path.glob("table-*.npz")
    path.write_bytes(b"not a numpy file")
    with pytest.warns(UserWarning, match=rf"{path.name}: damaged file"):
        again = ModeTable.build(P, "support", (0.3, 0.7), n_modes=3, n_grid=11)
    np.testing.assert_array_equal(first.omega, again.omega)


def test_bad_table_arguments():
    with pytest.raises(ValueError, match="x0_range"):
        ModeTable.build(P, "support", (0.0, 0.5), use_cache=False)
    with pytest.raises(ValueError, match="n_grid"):
        ModeTable.build(P, "support", (0.2, 0.5), n_grid=1, use_cache=False)
    with pytest.raises(ValueError, match="h must"):
        TabulatedStepper(ModeTable.build(P, "support", (0.2, 0.5), n_modes=2, n_grid=5, use_cache=False), 0.0)
