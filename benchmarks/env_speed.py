"""Speed of the environments, and the accuracy the fast path costs against the exact solver.

Run from the repository root::

    python benchmarks/env_speed.py          # a few minutes; writes benchmarks/results/env_speed.{json,md}
    python benchmarks/env_speed.py --quick    # a shorter smoke run (does not overwrite the results)
    git worktree add /tmp/base <old-commit>
    python benchmarks/env_speed.py --baseline /tmp/base   # the vector env before and after, one run

Speed
    * single env through ``gym.make`` with a new random action every step, measured in the same run
      as ``Pendulum-v1`` (also through ``gym.make``): rounds of alternating bursts, the ratio taken
      per round; wall-clock and CPU (process) time are both reported, the ratio on CPU time is the
      one least disturbed by other load on the machine;
    * the native vector env with 256 and 1024 beams, env-steps per second (N x vector steps / s),
      with ``--baseline`` also under an older checkout, alternated in fresh processes;
    * the cost of ``n_substeps`` > 1.

Accuracy
    The environments step on a mode table: the support or block sits at the grid point nearest the
    actuator's position (quantization) and, with the default ``n_substeps=1``, moves once per step
    (to its mid-step position). The exact solver :class:`beam_env.physics.BeamModel` is run on the
    same episode (same maneuver, same initial shape, same actuator path) with exact modes at the
    unquantized positions: (a) on the same substeps (the cost of the table alone) and (b) with 10
    substeps per step (a near-continuous sweep: the cost of the table and the coarse path together).
    Errors are of the tip deflection over the episode: RMS error / RMS deflection, and the largest
    error in units of y_ref. Two action sequences: a new random action every step (the actuator
    always at full speed, the worst case) and holding x0 still (quantization of x0 alone).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import beam_env
from beam_env.physics import BeamModel, Excitation
from beam_env.physics.modes import static_deflection

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
TIP_IDS = tuple(i for i in beam_env.ENV_IDS if i not in beam_env.VIBRATION_ENV_IDS)
"""The ids the substep and accuracy studies run on: every id but the -v0 vibration tier's (whose
solver settings and accuracy against the continuous FEM are in benchmarks/results/vibration_tier.md)."""


# ---------------------------------------------------------------------- speed
def _burst(env, actions) -> tuple[float, float]:
    """Steps per second (wall, cpu) over the actions; resets at episode ends (not counted)."""
    wall = cpu = 0.0
    w0, c0 = time.perf_counter(), time.process_time()
    for a in actions:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            wall += time.perf_counter() - w0
            cpu += time.process_time() - c0
            env.reset()
            w0, c0 = time.perf_counter(), time.process_time()
    wall += time.perf_counter() - w0
    cpu += time.process_time() - c0
    return len(actions) / wall, len(actions) / cpu


def _variants(variants: dict[str, tuple[str, dict]] | None) -> dict[str, tuple[str, dict]]:
    """What to time, ``{name: (env_id, gym.make keywords)}``; default every id as registered."""
    return {env_id: (env_id, {}) for env_id in beam_env.ENV_IDS} if variants is None else variants


def single_env_speed(rounds: int, burst: int, variants: dict[str, tuple[str, dict]] | None = None) -> dict:
    """Steps/s of each variant (:func:`_variants`) and of Pendulum-v1, in alternating bursts."""
    envs = {"Pendulum-v1": gym.make("Pendulum-v1")}
    for name, (env_id, kwargs) in _variants(variants).items():
        envs[name] = gym.make(env_id, **kwargs)
    actions = {}
    for name, env in envs.items():
        env.reset(seed=0)
        env.action_space.seed(0)
        actions[name] = [env.action_space.sample() for _ in range(burst)]
        _burst(env, actions[name][:200])  # warm up
    rates = {name: {"wall": [], "cpu": []} for name in envs}
    for _ in range(rounds):
        for name, env in envs.items():
            wall, cpu = _burst(env, actions[name])
            rates[name]["wall"].append(wall)
            rates[name]["cpu"].append(cpu)
    out = {}
    pend = {k: np.array(v) for k, v in rates["Pendulum-v1"].items()}
    for name, r in rates.items():
        entry = {}
        for clock in ("wall", "cpu"):
            v = np.array(r[clock])
            entry[f"steps_per_s_{clock}_median"] = float(np.median(v))
            entry[f"steps_per_s_{clock}_best"] = float(v.max())
            entry[f"ratio_to_pendulum_{clock}"] = float(np.median(v / pend[clock]))
        out[name] = entry
    return out


def vector_env_speed(
    beams: tuple[int, ...],
    n_steps: int | None = None,
    rounds: int = 3,
    variants: dict[str, tuple[str, dict]] | None = None,
) -> dict:
    """Env-steps/s of the native vector env of each variant (:func:`_variants`) and beam count: the
    best of ``rounds`` bursts of ``n_steps`` steps (default: the episode's length, so that every beam
    resets once in a burst), after a warm-up of one episode and its autoreset (the -v1 ids build a
    randomized plant the first time one is drawn: that is start-up, not a step)."""
    out = {}
    for name, (env_id, kwargs) in _variants(variants).items():
        for n_envs in beams:
            vec = gym.make_vec(env_id, num_envs=n_envs, **kwargs)
            vec.reset(seed=0)
            horizon = vec.unwrapped.batch.cfg.n_steps
            steps = n_steps or horizon
            rng = np.random.default_rng(0)
            actions = [rng.uniform(-1, 1, (n_envs, 1)).astype(np.float32) for _ in range(steps)]
            for k in range(horizon + 2):
                vec.step(actions[k % steps])
            best_wall = best_cpu = 0.0
            for _ in range(rounds):
                w0, c0 = time.perf_counter(), time.process_time()
                for a in actions:
                    vec.step(a)  # autoresets included
                best_wall = max(best_wall, n_envs * steps / (time.perf_counter() - w0))
                best_cpu = max(best_cpu, n_envs * steps / (time.process_time() - c0))
            out[f"{name} x{n_envs}"] = {
                "env_id": env_id,
                "num_envs": n_envs,
                "env_steps_per_s_wall": best_wall,
                "env_steps_per_s_cpu": best_cpu,
            }
            vec.close()
    return out


def vector_env_speed_before_after(
    baseline: Path, beams: tuple[int, ...], n_steps: int | None, pairs: int
) -> dict:
    """:func:`vector_env_speed` of the baseline code (a checkout, for instance ``git worktree add``
    of an older commit, on ``PYTHONPATH``) and of this checkout, each in fresh processes, alternated
    ``pairs`` times on the same machine; the best of each."""
    runs: dict[str, list[dict]] = {"before": [], "after": []}
    for _ in range(pairs):
        for which in ("before", "after"):
            env = dict(os.environ)
            if which == "before":
                env["PYTHONPATH"] = str(baseline.resolve())
            else:
                env.pop("PYTHONPATH", None)
            cmd = [
                sys.executable,
                str(Path(__file__).resolve()),
                "--vector-only",
                "--beams",
                *map(str, beams),
            ]
            if n_steps:
                cmd += ["--n-steps", str(n_steps)]
            res = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True, cwd=ROOT)
            runs[which].append(json.loads(res.stdout.strip().splitlines()[-1]))
    out = {}
    for key in runs["after"][0]:
        best = {w: max(r[key]["env_steps_per_s_cpu"] for r in runs[w]) for w in runs}
        out[key] = {**runs["after"][0][key], "before_cpu": best["before"], "after_cpu": best["after"]}
        out[key]["speedup"] = best["after"] / best["before"]
    return out


def substep_cost(burst: int) -> dict:
    out = {}
    for env_id in TIP_IDS:
        for ns in (1, 2, 5):
            env = gym.make(env_id, n_substeps=ns)
            env.reset(seed=0)
            env.action_space.seed(0)
            actions = [env.action_space.sample() for _ in range(burst)]
            out[f"{env_id} n_substeps={ns}"] = max(_burst(env, actions)[1] for _ in range(3))
    return out


# ---------------------------------------------------------------------- accuracy
def _tabulated(env_id: str, scenario: str, n_substeps: int, actions, seed: int):
    env = gym.make(env_id, scenario=scenario, n_substeps=n_substeps).unwrapped
    _, info = env.reset(seed=seed)
    tips = [info["tip_deflection"]]
    for a in actions:
        _, _, _, trunc, info = env.step(a)
        tips.append(info["tip_deflection"])
        if trunc:
            break
    return env, np.array(tips)


def _exact(env, actions, n_substeps: int, seed: int) -> np.ndarray:
    """BeamModel on the same episode, exact modes at the unquantized mid-substep positions."""
    ref = type(env)(scenario=env.scenario, n_substeps=n_substeps)
    ref.reset(seed=seed)
    b, c = ref.batch, ref.config
    params = ref.params
    model = BeamModel(params, c.kind, n_modes=c.n_modes, options=c.options)
    exc = Excitation.from_arm(ref.episode.arm, params.gravity)
    x0 = float(b.x0[0])
    if c.scenario.initial_shape == "payload-static":
        state = model.initial_state(x0, "payload-static")
    elif c.scenario.initial_shape == "static-equilibrium":
        a0, t0 = float(exc.accel(np.zeros(1))[0]), float(exc.theta_ddot(np.zeros(1))[0])
        state = model.initial_state(x0, shape=lambda x: static_deflection(params, c.kind, x0, x, a0, t0))
    else:
        state = model.initial_state(x0, "rest")
    tips = [model.tip_deflection(state, exc)]
    x, v = np.array([x0]), np.zeros(1)
    for a in actions:
        command = b.command(np.asarray(a, dtype=np.float64))
        for _ in range(n_substeps):
            x_new, v_new = b.actuator.move(x, v, command)
            state, step_info = model.step(state, c.h, exc, x0=float(0.5 * (x[0] + x_new[0])))
            x, v = x_new, v_new
        tips.append(step_info.tip_deflection)
        if len(tips) > c.n_steps:
            break
    return np.array(tips)


def _errors(tips: np.ndarray, exact: np.ndarray, y_ref: float) -> dict:
    err = tips - exact
    return {
        "rel_rms": float(np.sqrt(np.mean(err**2) / np.mean(exact**2))),
        "max_abs_over_y_ref": float(np.abs(err).max() / y_ref),
    }


def accuracy(n_steps: int, fine: int = 10) -> dict:
    out = {}
    rng = np.random.default_rng(1)
    random_actions = [rng.uniform(-1, 1, 1).astype(np.float32) for _ in range(n_steps)]
    for env_id in TIP_IDS:
        for scenario in ("paper-fig5", "random-maneuver"):
            for policy in ("random", "hold"):
                if policy == "random":
                    actions = random_actions
                else:
                    probe = gym.make(env_id, scenario=scenario).unwrapped
                    probe.reset(seed=0)
                    actions = [probe.action_for(float(probe.batch.x0[0]))] * n_steps
                key = f"{env_id} {scenario} {policy}"
                entry = {}
                fine_tips = None
                for ns in (1, 2):
                    env, tips = _tabulated(env_id, scenario, ns, actions, seed=0)
                    t0 = time.process_time()
                    same = _exact(env, actions, ns, seed=0)
                    entry[f"n_substeps={ns} table vs exact, same path"] = _errors(tips, same, env.y_ref)
                    entry[f"exact solver s per env step (n_substeps={ns})"] = (time.process_time() - t0) / (
                        len(tips) - 1
                    )
                    if fine_tips is None:
                        fine_tips = same if policy == "hold" else _exact(env, actions, fine, seed=0)
                    entry[f"n_substeps={ns} table vs exact, {fine} substeps"] = _errors(
                        tips, fine_tips, env.y_ref
                    )
                entry["rms_tip_deflection_over_y_ref"] = float(np.sqrt(np.mean(fine_tips**2)) / env.y_ref)
                entry["steps"] = len(tips) - 1
                out[key] = entry
                print(key, json.dumps(entry, indent=None), flush=True)
    return out


# ---------------------------------------------------------------------- main
def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="short run; prints, does not write results")
    parser.add_argument("--beams", type=int, nargs="+", default=[256, 1024], help="vector env sizes")
    parser.add_argument(
        "--n-steps", type=int, default=None, help="vector steps per timed burst (default: one episode)"
    )
    parser.add_argument(
        "--baseline",
        type=Path,
        default=None,
        help="a checkout of older code (git worktree add DIR REV): the vector env section is measured "
        "under it and under this checkout, alternated, and both are recorded",
    )
    parser.add_argument("--vector-only", action="store_true", help=argparse.SUPPRESS)  # --baseline's worker
    args = parser.parse_args()
    quick = args.quick
    beams = tuple(args.beams)
    n_steps = args.n_steps
    if args.vector_only:
        print(json.dumps(vector_env_speed(beams, n_steps, rounds=2)))
        return 0
    t_start = time.time()
    speed = single_env_speed(rounds=3 if quick else 15, burst=1000 if quick else 3000)
    for name, entry in speed.items():
        print(name, json.dumps(entry), flush=True)
    if args.baseline is not None:
        vector = vector_env_speed_before_after(args.baseline, beams, n_steps, pairs=1 if quick else 2)
    else:
        vector = vector_env_speed(beams, n_steps, rounds=1 if quick else 3)
    for name, entry in vector.items():
        single = speed[entry["env_id"]]["steps_per_s_cpu_median"]
        entry["ratio_to_single_env_cpu"] = entry.get("after_cpu", entry["env_steps_per_s_cpu"]) / single
        print(name, json.dumps(entry), flush=True)
    substeps = substep_cost(500 if quick else 2000)
    print(json.dumps(substeps, indent=1), flush=True)
    acc = accuracy(40 if quick else 200)
    results = {
        "command": "python benchmarks/env_speed.py"
        + ("" if args.baseline is None else f" --baseline {args.baseline} (a worktree of the old commit)"),
        "machine": {
            "python": platform.python_version(),
            "numpy": np.__version__,
            "gymnasium": gym.__version__,
            "platform": platform.platform(),
            "cpus": os.cpu_count(),
            "load_average_at_end": os.getloadavg() if hasattr(os, "getloadavg") else None,
        },
        "runtime_s": time.time() - t_start,
        "single_env": speed,
        "vector_env": vector,
        "single_env_cpu_steps_per_s_by_n_substeps": substeps,
        "accuracy": acc,
        "notes": (
            "single_env rates: through gym.make, a new random action every step; the ratio to Pendulum-v1 "
            "is the median over rounds of per-round ratios. vector_env: env-steps/s of the native vector "
            "env (CPU time, best burst, after one episode of warm-up), before_cpu/after_cpu the baseline "
            "code's and this checkout's with --baseline; ratio_to_single_env_cpu divides by the single "
            "env's median CPU rate. "
            "accuracy: tip deflection of the tabulated env against BeamModel with exact modes at the "
            "unquantized actuator path; 'same path' isolates the table (x0 quantization to the grid), "
            "'10 substeps' adds the coarse path of n_substeps."
        ),
    }
    if quick:
        print(json.dumps(results, indent=1))
        return 0
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "env_speed.json").write_text(json.dumps(results, indent=1) + "\n")
    (RESULTS / "env_speed.md").write_text(_markdown(results))
    print(f"wrote {RESULTS / 'env_speed.json'} and env_speed.md in {time.time() - t_start:.0f} s")
    return 0


def _markdown(r: dict) -> str:
    lines = [
        "# Environment speed and accuracy",
        "",
        f"Command: `{r['command']}` (repository root). Machine: {r['machine']['platform']}, "
        f"{r['machine']['cpus']} CPUs, Python {r['machine']['python']}, numpy {r['machine']['numpy']}, "
        f"gymnasium {r['machine']['gymnasium']}; "
        f"load average at the end {r['machine']['load_average_at_end']}.",
        "",
        "## Single env through gym.make (random action every step)",
        "",
        "| env | steps/s CPU (median) | steps/s wall (median) | ratio to Pendulum-v1 (CPU) | (wall) |",
        "|---|---|---|---|---|",
    ]
    for name, e in r["single_env"].items():
        lines.append(
            f"| {name} | {e['steps_per_s_cpu_median']:.0f} | {e['steps_per_s_wall_median']:.0f} | "
            f"{e['ratio_to_pendulum_cpu']:.3f} | {e['ratio_to_pendulum_wall']:.3f} |"
        )
    lines += ["", "## Native vector env (env-steps/s, CPU time, autoresets included)", ""]
    before_after = any("before_cpu" in e for e in r["vector_env"].values())
    if before_after:
        lines += [
            "Before: the baseline code (`--baseline`); after: this checkout; alternated in fresh processes.",
            "",
            "| env | beams | before | after | speedup | x single env |",
            "|---|---|---|---|---|---|",
        ]
    else:
        lines += ["| env | beams | env-steps/s CPU | x single env |", "|---|---|---|---|"]
    for e in r["vector_env"].values():
        if before_after:
            lines.append(
                f"| {e['env_id']} | {e['num_envs']} | {e['before_cpu']:.0f} | {e['after_cpu']:.0f} | "
                f"{e['speedup']:.2f} | {e['ratio_to_single_env_cpu']:.1f} |"
            )
        else:
            lines.append(
                f"| {e['env_id']} | {e['num_envs']} | {e['env_steps_per_s_cpu']:.0f} | "
                f"{e['ratio_to_single_env_cpu']:.1f} |"
            )
    lines += ["", "## n_substeps (single env, CPU steps/s)", ""]
    for name, v in r["single_env_cpu_steps_per_s_by_n_substeps"].items():
        lines.append(f"* {name}: {v:.0f}")
    lines += [
        "",
        "## Accuracy against the exact solver (tip deflection)",
        "",
        "rel. RMS error (max error / y_ref); 'same path': table vs exact modes on the same substeps "
        "(x0 quantization alone); '10 substeps': against a near-continuous sweep.",
        "",
        "| case | steps | RMS y / y_ref | ns=1 same path | ns=1 vs 10 substeps | ns=2 same path "
        "| ns=2 vs 10 substeps |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, e in r["accuracy"].items():

        def cell(k: str, e: dict = e) -> str:
            v = e[k]
            return f"{v['rel_rms']:.2e} ({v['max_abs_over_y_ref']:.1e})"

        lines.append(
            f"| {name} | {e['steps']} | {e['rms_tip_deflection_over_y_ref']:.3f} | "
            f"{cell('n_substeps=1 table vs exact, same path')} | "
            f"{cell('n_substeps=1 table vs exact, 10 substeps')} | "
            f"{cell('n_substeps=2 table vs exact, same path')} | "
            f"{cell('n_substeps=2 table vs exact, 10 substeps')} |"
        )
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.exit(main())
