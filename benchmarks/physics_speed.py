"""Cost of the exact solver, of the tabulated fast path, and the accuracy the table costs.

    python benchmarks/physics_speed.py            # writes benchmarks/results/physics_speed.json

Measures, on this machine:
1. exact modes (8) for a new x0 (``modes_at``: Wittrick-Williams bracketing, determinant refinement,
   closed-form shapes, participations);
2. one exact step of ``BeamModel`` with x0 fixed, and with a new x0 (new modes + projection);
3. building a ``ModeTable`` (1001 grid points) and loading it from the disk cache;
4. one substep of ``TabulatedStepper`` (N = 1 and N = 256 beams), with and without a move of one cell;
5. the accuracy cost of quantizing x0 to the table grid: the tip deflection of the same smooth x0(t)
   path stepped by the table (x0 snapped to the grid) and by the exact model (x0 exactly on the path,
   new exact modes every step), over 2 s of the paper's Fig 5 loading.
"""

from __future__ import annotations

import json
import platform
import tempfile
import time
from functools import partial
from pathlib import Path

import numpy as np

from beam_env.physics import BeamModel, BeamParams, Excitation
from beam_env.physics.modes import modes_at
from beam_env.physics.table import ModeTable, TabulatedStepper

OUT = Path(__file__).resolve().parent / "results" / "physics_speed.json"


def per_call(fn, repeat: int) -> float:
    """Best of 3 runs of the mean time per call, s."""
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(repeat):
            fn()
        best = min(best, (time.perf_counter() - t0) / repeat)
    return best


def quantization_error(kind: str, params: BeamParams, table: ModeTable, dt: float, n_steps: int) -> dict:
    """Tip deflection with x0 snapped to the grid vs exact x0, same smooth path and loads."""
    model = BeamModel(params, kind, n_modes=table.n_modes)
    stepper = TabulatedStepper(table, dt)
    theta_rate = 0.25 * np.pi
    load = Excitation(accel=lambda t: params.gravity * np.cos(theta_rate * t))

    def path(t: float) -> float:  # a smooth sweep across the table range, 0.2 m/s peak
        lo, hi = table.x0[0], table.x0[-1]
        return 0.5 * (lo + hi) + 0.3 * (hi - lo) * np.sin(2 * np.pi * 0.25 * t)

    exact = model.initial_state(path(0.0))
    idx = np.array([table.index(path(0.0))])
    q, qd = model.initial_state(float(table.x0[idx[0]])).q[None], np.zeros((1, table.n_modes))
    tips_exact, tips_table = np.empty(n_steps), np.empty(n_steps)
    for k in range(n_steps):
        t = k * dt
        exact, info = model.step(exact, dt, load, x0=path(t))
        tips_exact[k] = info.tip_deflection
        target = np.array([table.index(path(t))])
        q, qd, _ = stepper.move(idx, target, q, qd)
        idx = target
        nodes = t + dt * stepper.nodes
        q, qd = stepper.advance(idx, q, qd, load.accel(nodes)[None], np.zeros((1, nodes.size)))
        tips_table[k] = stepper.tip_deflection(idx, q, load.accel(np.array([t + dt])), np.zeros(1))[0]
    peak = np.abs(tips_exact).max()
    return {
        "grid_spacing_m": table.spacing,
        "dt_s": dt,
        "steps": n_steps,
        "max_abs_error_over_peak": float(np.abs(tips_table - tips_exact).max() / peak),
        "rms_error_over_rms": float(
            np.sqrt(np.mean((tips_table - tips_exact) ** 2) / np.mean(tips_exact**2))
        ),
    }


def main() -> None:
    params = BeamParams.paper()
    results: dict = {
        "command": "python benchmarks/physics_speed.py",
        "machine": {
            "python": platform.python_version(),
            "processor": platform.processor() or platform.machine(),
        },
        "numpy": np.__version__,
    }
    rng = np.random.default_rng(0)
    load = Excitation.constant(9.81)
    for kind in ("support", "mass"):
        r: dict = {}
        xs = iter(rng.uniform(0.1, 0.9, 10_000))
        r["exact_modes_new_x0_s"] = per_call(
            partial(lambda k, it: modes_at(params, k, next(it), 8), kind, xs), 20
        )
        model = BeamModel(params, kind, n_modes=8)
        state = model.initial_state(0.5)
        r["exact_step_fixed_x0_s"] = per_call(partial(model.step, state, 0.005, load), 200)
        r["exact_step_new_x0_s"] = per_call(
            partial(lambda m, s, it: m.step(s, 0.005, load, x0=next(it)), model, state, xs), 20
        )
        with tempfile.TemporaryDirectory() as tmp:
            import os

            os.environ["BEAM_ENV_CACHE"] = tmp
            t0 = time.perf_counter()
            table = ModeTable.build(params, kind, (0.05, 0.95))
            r["table_build_s"] = time.perf_counter() - t0
            t0 = time.perf_counter()
            ModeTable.build(params, kind, (0.05, 0.95))
            r["table_load_from_cache_s"] = time.perf_counter() - t0
            del os.environ["BEAM_ENV_CACHE"]
        stepper = TabulatedStepper(table, 0.0025)
        for n in (1, 256):
            idx = np.full(n, 500)
            q, qd = np.full((n, 8), 1e-5), np.zeros((n, 8))
            acc, tdd = np.ones((n, 5)), np.zeros((n, 5))
            r[f"table_substep_N{n}_s"] = per_call(
                partial(stepper.advance, idx, q, qd, acc, tdd), 2000 // n + 10
            )
            r[f"table_move_one_cell_N{n}_s"] = per_call(
                partial(stepper.move, idx, idx + 1, q, qd), 2000 // n + 10
            )
        r["quantization"] = quantization_error(kind, params, table, 0.0025, 800)
        results[kind] = r
        print(kind, json.dumps(r, indent=1))
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
