"""Convergence and cost of the FEM replay (beam_env/physics/fem_replay.py) on a fast move.

    OMP_NUM_THREADS=1 python benchmarks/fem_replay_convergence.py          # ~5 min on one core
    python benchmarks/fem_replay_convergence.py --quick                    # a smoke run, not written

The case (both models): BeamParams.paper() with a 1 kg payload; the arm makes a rest-to-rest
quintic move of 10 degrees in 0.2 s from theta = 0 starting at t = 0.05 s (the four-bar linkage of
beam_env/envs/scenarios.py); the block is parked at 0.05 m and slides to 0.5 m at 1 m/s from
t = 0.1 s (the support: from 0.1 m, the env's lower bound); 1 s, knots every 5 ms (the env's
control step, the actuator at constant speed inside each). Damping 1 %.

Parts, each measured against a reference run (dt = 2.5e-5 s, 96 elements):

* "grid": dt in (4e-4, 2e-4, 1e-4, 5e-5) s x n_elements in (12, 24, 48): the vibration objective
  J_vib = sum (y_vib / y_ref)^2 and J_tip = sum (y_tip / y_ref)^2 over the 200 knots, their relative
  errors, the largest tip error over the peak tip deflection, and the wall time; for the block with
  and without the Coriolis and moving-mass options.
* "x0_ddot": the treatment of the speed jumps: "ramp" with tau = 2, 1, 0.5, 0.25 ms against
  "impulse" (all at dt = 1.25e-5 s), and "drop" against "impulse" at dt = 2e-4, 1e-4, 5e-5 s.
* "damping_grid": the tabulated damping matrix (2, 1, 0.5 mm) against the exact one at every step.
* "simulate_moving": on 0.1 s of the block case, the replay with the exact damping matrix against
  the unmodified BeamFEM.simulate_moving, and their wall times.
* "episode_cost": a 2 s episode (400 steps, the same move, the block returning from t = 1.2 s) at
  the recommended (dt = 1e-4 s, 24 elements) and the cheap (dt = 2e-4 s) settings, with the damping
  table built during the run (cold) and already cached (warm).

y_ref is the env's convention: the static tip deflection of the cantilever under its own weight and
the payload, ``g (m l^4 / (8 EI) + m_p l^3 / (3 EI))``.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # small matrices: threads only slow BLAS down
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from beam_env.physics import BeamParams  # noqa: E402
from beam_env.physics.linkage import (  # noqa: E402
    PAPER_L1,
    PAPER_L2,
    PAPER_THETA3,
    ArmMotion,
    ConstantMotion,
    FourBarLinkage,
    PointToPointMotion,
)
from beam_env.physics.reference.fem import BeamFEM  # noqa: E402
from beam_env.physics.reference.fem_replay import _engine, replay_on_fem  # noqa: E402

OUT = Path(__file__).resolve().parent / "results" / "fem_replay_convergence.json"
PARAMS = BeamParams.paper(tip_mass=1.0)
DT_ENV = 0.005
T_END = 1.0
ARM_START, ARM_DURATION, ARM_AMPLITUDE = 0.05, 0.2, math.radians(10.0)
SLIDE_START, SPEED, X_END = 0.1, 1.0, 0.5
X_START = {"mass": 0.05, "support": 0.1}
DTS = (4e-4, 2e-4, 1e-4, 5e-5)
ELEMENTS = (12, 24, 48)
REFERENCE = {"dt": 2.5e-5, "n_elements": 96}
RECOMMENDED = {"dt": 1e-4, "n_elements": 24}
CHEAP = {"dt": 2e-4, "n_elements": 24}
RAMP_DT = 1.25e-5


def arm_motion() -> ArmMotion:
    th = 0.0
    return ArmMotion.four_bar(
        FourBarLinkage(PAPER_L1, PAPER_L2, PAPER_L2, PAPER_L1),
        PointToPointMotion(th + math.pi, th + math.pi + ARM_AMPLITUDE, ARM_DURATION, ARM_START),
        ConstantMotion(PAPER_THETA3),
        branch=1,
    )


def knots(kind: str, t_end: float = T_END, back: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """The actuator's positions at the control-step ends: parked, a slide at SPEED, parked (and back)."""
    times = DT_ENV * np.arange(round(t_end / DT_ENV) + 1)
    x0 = X_START[kind]
    x = np.minimum(x0 + SPEED * np.clip(times - SLIDE_START, 0.0, None), X_END)
    if back:  # slide back to the start from t = 1.2 s
        x = np.maximum(x - SPEED * np.clip(times - 1.2, 0.0, None), x0)
    return times, x


def y_ref() -> float:
    p = PARAMS
    ei = p.flexural_rigidity
    return p.gravity * (p.mass_per_length * p.length**4 / (8 * ei) + p.tip_mass * p.length**3 / (3 * ei))


def run(kind: str, options: dict, **settings) -> dict:
    times, x = knots(kind)
    r = replay_on_fem(PARAMS, kind, arm_motion(), times, x, **options, **settings)
    obj = r.objectives(y_ref())
    return {
        "J_vib": obj["vibration"],
        "J_tip": obj["tip"],
        "y_tip": r.y_tip,
        "y_vib": r.y_vib,
        "wall_s": r.settings["wall_time_s"],
        "cpu_s": r.settings["cpu_time_s"],
        "n_steps": r.settings["n_steps"],
    }


def compare(res: dict, ref: dict) -> dict:
    peak = float(np.max(np.abs(ref["y_tip"])))
    peak_v = float(np.max(np.abs(ref["y_vib"])))
    return {
        "J_vib": res["J_vib"],
        "J_tip": res["J_tip"],
        "J_vib_rel_err": res["J_vib"] / ref["J_vib"] - 1.0,
        "J_tip_rel_err": res["J_tip"] / ref["J_tip"] - 1.0,
        "max_tip_err_over_peak": float(np.max(np.abs(res["y_tip"] - ref["y_tip"]))) / peak,
        "max_vib_err_over_peak_vib": float(np.max(np.abs(res["y_vib"] - ref["y_vib"]))) / peak_v,
        "wall_s": round(res["wall_s"], 3),
        "cpu_s": round(res["cpu_s"], 3),
        "n_steps": res["n_steps"],
    }


CASES = {
    "mass": ("mass", {}),
    "mass+coriolis+moving_mass": ("mass", {"coriolis": True, "moving_mass": True}),
    "support": ("support", {}),
}


def part_grid(quick: bool) -> dict:
    out = {}
    for name, (kind, opts) in CASES.items():
        ref = run(kind, opts, **(RECOMMENDED if quick else REFERENCE))
        rows = []
        for ne in ELEMENTS[:1] if quick else ELEMENTS:
            for dt in DTS[:2] if quick else DTS:
                row = {"n_elements": ne, "dt": dt, **compare(run(kind, opts, dt=dt, n_elements=ne), ref)}
                rows.append(row)
                print(
                    f"{name:28s} ne={ne:3d} dt={dt:.1e}  J_vib err {row['J_vib_rel_err']:+.2e}  "
                    f"J_tip err {row['J_tip_rel_err']:+.2e}  "
                    f"tip err/peak {row['max_tip_err_over_peak']:.1e}  {row['wall_s']:.2f} s",
                    flush=True,
                )
        out[name] = {
            "reference": {
                **REFERENCE,
                "J_vib": ref["J_vib"],
                "J_tip": ref["J_tip"],
                "peak_tip_m": float(np.max(np.abs(ref["y_tip"]))),
                "peak_vib_m": float(np.max(np.abs(ref["y_vib"]))),
                "wall_s": round(ref["wall_s"], 2),
            },
            "rows": rows,
        }
    return out


def part_x0_ddot(quick: bool) -> dict:
    out = {}
    taus = (2e-3, 1e-3) if quick else (2e-3, 1e-3, 5e-4, 2.5e-4)
    ne = RECOMMENDED["n_elements"]
    for name in ("mass+coriolis+moving_mass", "support"):
        kind, opts = CASES[name]
        res = {}
        dt = 4 * RAMP_DT if quick else RAMP_DT  # tau / 20 at the shortest ramp
        imp = run(kind, opts, dt=dt, n_elements=ne)
        for tau in taus:
            ramp = run(kind, opts, dt=dt, n_elements=ne, x0_ddot="ramp", ramp_time=tau)
            row = res[f"ramp_{tau:g}"] = {"tau": tau, "dt": dt, **compare(ramp, imp)}
            print(
                f"{name:28s} ramp tau={tau:.1e} vs impulse (dt={dt:.2e}): J_vib {row['J_vib_rel_err']:+.2e}"
                f"  tip/peak {row['max_tip_err_over_peak']:.1e}",
                flush=True,
            )
        for dt in (CHEAP["dt"], RECOMMENDED["dt"], 5e-5):
            imp = run(kind, opts, dt=dt, n_elements=ne)
            drop = run(kind, opts, dt=dt, n_elements=ne, x0_ddot="drop")
            row = res[f"drop_dt_{dt:g}"] = {"dt": dt, "J_vib_impulse": imp["J_vib"], **compare(drop, imp)}
            print(
                f"{name:28s} drop vs impulse dt={dt:.1e}: J_vib {row['J_vib_rel_err']:+.2e}"
                f"  tip/peak {row['max_tip_err_over_peak']:.1e}",
                flush=True,
            )
        out[name] = res
    return out


def part_damping(quick: bool) -> dict:
    out = {}
    for name in ("mass", "support"):
        kind, opts = CASES[name]
        base = {"dt": RECOMMENDED["dt"], "n_elements": RECOMMENDED["n_elements"]}
        exact = run(kind, opts, damping_grid=None, **base)
        res = {"exact_wall_s": round(exact["wall_s"], 2)}
        for grid in (2e-3, 1e-3) if quick else (2e-3, 1e-3, 5e-4):
            _engine(PARAMS, kind, base["n_elements"])._damping.clear()  # time the table build too
            row = res[f"grid_{grid:g}"] = compare(run(kind, opts, damping_grid=grid, **base), exact)
            print(
                f"{name:28s} damping grid {grid:.1e} vs exact: J_vib {row['J_vib_rel_err']:+.2e}"
                f"  tip/peak {row['max_tip_err_over_peak']:.1e}  {row['wall_s']:.2f} s"
                f" (exact {exact['wall_s']:.2f} s)",
                flush=True,
            )
        out[name] = res
    return out


def _simulate_moving(kind: str, arm: ArmMotion, times: np.ndarray, x: np.ndarray, dt: float, ne: int):
    """The unmodified BeamFEM.simulate_moving on the same path and initial state."""
    fem = BeamFEM(PARAMS, kind, x0=0.5, n_elements=ne, conforming=False)
    speeds = np.diff(x) / np.diff(times)
    st0 = arm.state(times[0])
    accel0 = PARAMS.gravity * math.cos(float(st0.theta)) + float(st0.a_B_t)
    d0 = _engine(PARAMS, kind, ne).static_vector(float(x[0]), accel0, float(st0.theta_ddot))

    def x0_dot(t: float) -> float:  # the speed of the segment that ends at or contains t
        i = min(max(int(np.searchsorted(times, t, side="left")) - 1, 0), speeds.size - 1)
        return float(speeds[i])

    return fem.simulate_moving(
        times,
        lambda t: float(np.interp(t, times, x)),
        x0_dot,
        lambda t: 0.0,
        lambda t: float(arm.body_accel(t, PARAMS.gravity)),
        lambda t: float(arm.theta_ddot(t)),
        lambda t: float(arm.theta_dot(t)),
        y0_fn=lambda xx: fem.evaluate(d0, xx),
        dt=dt,
    )


def part_simulate_moving() -> dict:
    """0.1 s of the block case from t = 0.08 s (the block starts at 0.1 s) against simulate_moving."""
    out = {}
    arm = arm_motion()
    for name in ("mass", "support"):
        kind, _ = CASES[name]
        times, x = knots(kind)
        sel = (times >= 0.08 - 1e-12) & (times <= 0.18 + 1e-12)
        times, x = times[sel], x[sel]
        ne, dt = RECOMMENDED["n_elements"], RECOMMENDED["dt"]
        t0 = time.perf_counter()
        r = replay_on_fem(
            PARAMS, kind, arm, times, x, dt=dt, n_elements=ne, damping_grid=None, x0_ddot="drop"
        )
        w_exact = time.perf_counter() - t0
        r_grid = replay_on_fem(PARAMS, kind, arm, times, x, dt=dt, n_elements=ne)
        t0 = time.perf_counter()
        sm = _simulate_moving(kind, arm, times, x, dt, ne)
        w_sm = time.perf_counter() - t0
        peak = float(np.max(np.abs(sm.tip)))
        out[name] = {
            "t": [float(times[0]), float(times[-1])],
            "dt": dt,
            "n_elements": ne,
            "max_diff_exact_damping_over_peak": float(np.max(np.abs(r.y_tip - sm.tip))) / peak,
            "max_diff_tabulated_damping_1mm_over_peak": float(np.max(np.abs(r_grid.y_tip - sm.tip))) / peak,
            "wall_s_replay_exact_damping": round(w_exact, 3),
            "wall_s_replay_tabulated": round(r_grid.settings["wall_time_s"], 3),
            "wall_s_simulate_moving": round(w_sm, 3),
        }
        print(f"{name:28s} vs simulate_moving: {out[name]}", flush=True)
    return out


def part_cost() -> dict:
    out = {}
    arm = arm_motion()
    for name, (kind, opts) in CASES.items():
        times, x = knots(kind, t_end=2.0, back=True)
        rows = {}
        for label, s in (("recommended", RECOMMENDED), ("cheap", CHEAP)):
            _engine(PARAMS, kind, s["n_elements"])._damping.clear()
            cold = replay_on_fem(PARAMS, kind, arm, times, x, **opts, **s).settings
            warm = replay_on_fem(PARAMS, kind, arm, times, x, **opts, **s).settings
            rows[label] = {
                **s,
                "n_steps": warm["n_steps"],
                "wall_s_cold_damping_table": round(cold["wall_time_s"], 2),
                "cpu_s_cold_damping_table": round(cold["cpu_time_s"], 2),
                "wall_s_warm": round(warm["wall_time_s"], 2),
                "cpu_s_warm": round(warm["cpu_time_s"], 2),
            }
        out[name] = rows
        print(f"{name:28s} 2 s episode: {rows}", flush=True)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a smoke run; results are not written")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    result = {
        "command": "OMP_NUM_THREADS=1 python benchmarks/fem_replay_convergence.py",
        "setup": {
            "params": "BeamParams.paper(tip_mass=1.0), damping 1 %",
            "arm": "four-bar (scenarios.py): quintic theta 0 -> 10 deg in 0.2 s from t = 0.05 s",
            "path": "knots every 5 ms; parked at 0.05 m (block) / 0.1 m (support), from t = 0.1 s at 1 m/s"
            " to 0.5 m, parked; 1 s",
            "y_ref_m": y_ref(),
            "objective": "sum over the 200 knots after t = 0 of (y / y_ref)^2",
            "defaults": "x0_ddot='impulse', damping_grid=1e-3 m, rho_inf=1 unless stated",
            "reference": REFERENCE,
            "recommended": RECOMMENDED,
            "cheap": CHEAP,
            "machine": "2 cores shared with other jobs (load ~4 during the run: wall times are inflated;"
            " cpu_s is this process's CPU time), one BLAS thread",
        },
        "grid": part_grid(args.quick),
        "x0_ddot": part_x0_ddot(args.quick),
        "damping_grid": part_damping(args.quick),
        "simulate_moving": part_simulate_moving(),
        "episode_cost": part_cost(),
    }
    result["total_wall_s"] = round(time.perf_counter() - t0, 1)
    if not args.quick:
        OUT.write_text(json.dumps(result, indent=2) + "\n")
        print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
