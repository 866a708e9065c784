"""Convergence of the quasistatic procedure (Eqs 90-93) to a continuously moving support or block.

    python benchmarks/convergence.py                 # both parts; writes benchmarks/results/convergence.json
    python benchmarks/convergence.py --part sweep    # only the self-convergence sweep (merged into the file)

Part "sweep" (self-convergence): the support or block sweeps x0(t) = 0.5 + 0.2 sin(2 pi 2 t) m
(2.5 m/s peak) for 0.2 s under constant gravity, undamped, with x0 taken at each step's middle;
runs at dt = 4, 2, 1 ms are compared with dt = 0.5 ms at the 4 ms instants.

Part "fem":

The exact modal solver holds x0 fixed inside each step and projects the state when x0 changes
(docs/physics.md). The reference is the FEM (beam_env/physics/fem.py) with the support constraint
y(x0(t), t) = 0 (or the block's mass) moving continuously, integrated at a fine time step. The
support and the block sweep x0(t) = 0.5 + 0.1 sin(2 pi 5 t) m (3.1 m/s peak) for 0.1 s under
gravity and an arm maneuver; damping 1 %. Both the plain model and the block's Coriolis and
moving-mass options (model 2) are measured against the FEM with the same terms. The error is the
largest difference in tip deflection over the run, relative to the FEM's peak. The comparison
with the FEM flattens at the FEM's own error; the order is measured by self-convergence: the log2
ratio of the differences between successive halvings of dt.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from beam_env.physics import BeamModel, BeamParams, Excitation, PhysicsOptions
from beam_env.physics.linkage import PointToPointMotion
from beam_env.physics.reference.fem import BeamFEM

OUT = Path(__file__).resolve().parent / "results" / "convergence.json"

PARAMS = BeamParams.paper()
T_END = 0.1
AMPLITUDE, FREQUENCY, CENTER = 0.1, 5.0, 0.5
MANEUVER = PointToPointMotion(0.0, 0.3, 0.1, t_start=0.0)


def path(t):
    return CENTER + AMPLITUDE * np.sin(2 * np.pi * FREQUENCY * t)


def path_dot(t):
    return AMPLITUDE * 2 * np.pi * FREQUENCY * np.cos(2 * np.pi * FREQUENCY * t)


def path_ddot(t):
    return -AMPLITUDE * (2 * np.pi * FREQUENCY) ** 2 * np.sin(2 * np.pi * FREQUENCY * t)


def accel(t):
    return PARAMS.gravity * np.cos(MANEUVER.angle(t))


EXCITATION = Excitation(accel=accel, theta_ddot=MANEUVER.accel, theta_dot=MANEUVER.rate, theta=MANEUVER.angle)


def fem_reference(
    kind: str, options: PhysicsOptions, times: np.ndarray, dt: float, n_elements: int
) -> np.ndarray:
    fem = BeamFEM(PARAMS, kind, x0=path(0.0), n_elements=n_elements, conforming=False)
    sim = fem.simulate_moving(
        times,
        path,
        path_dot,
        path_ddot,
        accel_fn=accel,
        theta_ddot_fn=MANEUVER.accel,
        theta_dot_fn=MANEUVER.rate,
        dt=dt,
        coriolis=options.coriolis,
        moving_mass=options.moving_mass,
    )
    return sim.tip


def modal_run(kind: str, options: PhysicsOptions, dt: float) -> np.ndarray:
    model = BeamModel(PARAMS, kind, n_modes=8, options=options)
    state = model.initial_state(path(0.0), "rest")
    n = int(round(T_END / dt))
    _, tips = model.simulate(state, dt, n, EXCITATION, path, path_dot, path_ddot)
    return tips


def study(kind: str, options: PhysicsOptions, dts: list[float], fem_dt: float, n_elements: int) -> dict:
    """Errors against the FEM, and self-convergence between successive halvings of dt.

    The FEM comparison flattens at the FEM's own error (its mesh and time step); the differences
    between successive modal runs, sampled at common times, need no reference and give the order.
    """
    coarse = max(dts)
    times = np.arange(0.0, T_END + 1e-12, coarse)
    ref = fem_reference(kind, options, times, fem_dt, n_elements)
    peak = float(np.abs(ref).max())
    sampled = []
    for dt in dts:
        tips = modal_run(kind, options, dt)
        every = int(round(coarse / dt))
        sampled.append(tips[every - 1 :: every])
    errors = [float(np.abs(a - ref[1:]).max() / peak) for a in sampled]
    diffs = [float(np.abs(a - b).max() / peak) for a, b in zip(sampled, sampled[1:], strict=False)]
    orders = [float(np.log2(a / b)) for a, b in zip(diffs, diffs[1:], strict=False)]
    return {
        "dt_s": dts,
        "error_vs_fem_over_peak": errors,
        "self_difference_over_peak": diffs,
        "self_convergence_order": orders,
        "fem_peak_m": peak,
    }


def sweep_self_convergence(kind: str) -> dict:
    params = BeamParams.paper(damping_ratio=0.0)
    model = BeamModel(params, kind, n_modes=8)
    load = Excitation.constant(params.gravity)

    def sweep(t):
        return 0.5 + 0.2 * np.sin(2 * np.pi * 2.0 * t)

    runs = {}
    for dt in (4e-3, 2e-3, 1e-3, 5e-4):
        _, runs[dt] = model.simulate(model.initial_state(sweep(0.0)), dt, int(round(0.2 / dt)), load, sweep)
    ref = runs[5e-4][7::8]
    errors = []
    for dt in (4e-3, 2e-3, 1e-3):
        every = int(round(4e-3 / dt))
        errors.append(float(np.abs(runs[dt][every - 1 :: every] - ref).max() / np.abs(ref).max()))
    return {"dt_s": [4e-3, 2e-3, 1e-3], "reference_dt_s": 5e-4, "max_error_over_peak": errors}


def main() -> None:
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--part", choices=["all", "fem", "sweep"], default="all")
    part = parser.parse_args().part
    results = json.loads(OUT.read_text()) if OUT.exists() else {}
    results["command"] = "python benchmarks/convergence.py"
    if part in ("all", "sweep"):
        results["sweep_self_convergence"] = {
            "setup": "x0 = 0.5 + 0.2 sin(2 pi 2 t) m, 0.2 s, gravity, undamped, x0 at step middles",
            **{kind: sweep_self_convergence(kind) for kind in ("support", "mass")},
        }
        print(json.dumps(results["sweep_self_convergence"], indent=1))
    if part == "sweep":
        OUT.write_text(json.dumps(results, indent=2) + "\n")
        print(f"wrote {OUT}")
        return
    dts = [2e-3, 1e-3, 5e-4, 2.5e-4]
    cases = {
        "support": ("support", PhysicsOptions()),
        "mass": ("mass", PhysicsOptions()),
        "mass+coriolis+moving_mass": ("mass", PhysicsOptions(coriolis=True, moving_mass=True)),
    }
    results.update(
        {
            "setup": {
                "path": f"x0(t) = {CENTER} + {AMPLITUDE} sin(2 pi {FREQUENCY} t) m",
                "maneuver": "theta: quintic rest-to-rest 0 -> 0.3 rad in 0.1 s",
                "t_end_s": T_END,
                "fem": "30 Hermite elements, non-conforming moving constraint or block, trapezoid dt 2e-5 s",
            },
        }
    )
    for name, (kind, options) in cases.items():
        results[name] = study(kind, options, dts, fem_dt=2e-5, n_elements=30)
        print(name, json.dumps(results[name]))
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
