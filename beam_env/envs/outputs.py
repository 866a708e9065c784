"""What a batch reports at the current time: the objective and the reward, and the info.

The tip's outputs themselves (deflection, velocity, quasi-static deflection, energy) are the
step's (:meth:`~.engine.BeamBatch.step`); these functions read them.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["beam_integral", "info", "info_arrays", "objective_value", "reward"]


def objective_value(batch: Any) -> NDArray[np.float64]:
    """The objective F (:data:`~beam_env.envs.config.OBJECTIVES`) of every beam at the current time,
    without the effort term, shape (N,)."""
    b = batch
    if b.objective == "beam":
        return beam_integral(b) * (b.inv_y_ref * b.inv_y_ref / b.cfg.params.length)
    y = b.tip - b.tip_static if b.objective == "vibration" else b.tip
    t = y * b.inv_y_ref
    return t * t


def reward(batch: Any) -> NDArray[np.float64]:
    """The reward of the step just taken, shape (N,): ``-F - effort_weight * (delta x0 / range)^2``
    with F the objective (:func:`objective_value`) at the step's end."""
    w = batch.cfg.effort_weight
    r = -objective_value(batch)
    if w:
        r = r - w * batch.effort
    return r


def beam_integral(batch: Any) -> NDArray[np.float64]:
    """Eq 69's integrand at the current time, ``int_0^l y(x)^2 dx`` (m^3, the trapezoid rule on the
    render points), shape (N,)."""
    b = batch
    out = np.empty(b.n)
    x = b.table.render_x
    for g in np.unique(b.group):
        sel = np.flatnonzero(b.group == g)
        st = b.steppers[int(g)]
        y = st.deflection_curve(b.idx[sel], b.q[sel], b.accel[sel], b.theta_ddot[sel])
        out[sel] = np.trapezoid(y**2, x, axis=1)
    return out


def _plant_arrays(b: Any) -> dict[str, NDArray]:
    """The true plant's parameters (with ``randomize``; empty otherwise)."""
    if b.randomization is None:
        return {}
    return {
        "tip_mass_nominal": b.group_nominal_payload[b.group],
        "flexural_rigidity": b.group_ei[b.group] * b.cfg.params.flexural_rigidity,
        "damping_ratio": b.group_damping[b.group],
    }


def info_arrays(batch: Any) -> dict[str, NDArray]:
    """The info of every beam: the keys of :func:`info`, arrays of shape (N,)."""
    b = batch
    return {
        "time": b.steps * b.cfg.dt,
        "tip_deflection": b.tip.copy(),
        "tip_velocity": b.tip_velocity.copy(),
        "tip_static": b.tip_static.copy(),
        "tip_vibration": b.tip - b.tip_static,
        "x0": b.x0.copy(),
        "x0_command": b.x0_command.copy(),
        "x0_dot": b.x0_dot.copy(),
        "theta": b.arm[:, 0].copy(),
        "theta_dot": b.arm[:, 1].copy(),
        "theta_ddot": b.theta_ddot.copy(),
        "energy": b.energy.copy(),
        "projection_energy": b.projection_energy.copy(),
        "tip_mass": b.group_payload[b.group],
        **_plant_arrays(b),
    }


def info(batch: Any, i: int) -> dict[str, float]:
    """The info of beam ``i``: time, tip deflection, velocity, quasi-static and vibration, x0, its
    command and rate, the arm's angle, rate and acceleration, energies and the payload (floats)."""
    b = batch
    arm = b.arm
    return {
        "time": b.steps.item(i) * b.cfg.dt,
        "tip_deflection": b.tip.item(i),
        "tip_velocity": b.tip_velocity.item(i),
        "tip_static": b.tip_static.item(i),
        "tip_vibration": b.tip.item(i) - b.tip_static.item(i),
        "x0": b.x0.item(i),
        "x0_command": b.x0_command.item(i),
        "x0_dot": b.x0_dot.item(i),
        "theta": arm.item(i, 0),
        "theta_dot": arm.item(i, 1),
        "theta_ddot": b.theta_ddot.item(i),
        "energy": b.energy.item(i),
        "projection_energy": b.projection_energy.item(i),
        "tip_mass": b.group_payload.item(b.group.item(i)),
        **{key: value.item(i) for key, value in _plant_arrays(b).items()},
    }
