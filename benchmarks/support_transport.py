"""The support tier with the moving support's transport step: one substep instead of 8, checked on the FEM.

``PhysicsOptions(moving_support=True)`` steps the modes that follow a moving support exactly over each
substep (:func:`beam_env.physics.modal_step.transport_step`) instead of holding the support and then
projecting the state (the paper's quasi-static procedure, Eqs 90-93), which is what needed 8 substeps
on ``MovableSupportVibration-v0`` (``benchmarks/results/vibration_tier.md``). Phases (raw output in
``benchmarks/results/support_transport.json``; the narrative is ``support_transport.md``):

* ``--phase replay``: the plans that the tier's oracle found on the quasi-static env with one substep
  (``vibration_tier/ns1_*``: they profit from its error, +40 % over best-fixed in that env, -47 % on
  the FEM) re-scored on the transport env with one substep, against their FEM returns (the same
  actuator path): does the env now see what the FEM sees?
* ``--phase speed``: steps/s of the support's tier ids as registered (8 substeps, quasi-static) and
  with ``n_substeps=1, options=PhysicsOptions(moving_support=True)``, by ``env_speed.py``'s
  timings: the single env through ``gym.make`` (CPU time, median of 5 alternating bursts,
  Pendulum-v1 in the same run) and the native vector env with 256 and 1024 beams (best of 2
  bursts, resets included).

The oracle's new search on the transport env and its FEM replay are ``vibration_tier.py --variant
transport1`` (``--phase env``, then ``--phase fem``, then ``--phase table``).

    python benchmarks/support_transport.py --phase replay
    python benchmarks/support_transport.py --phase speed
"""

from __future__ import annotations

import argparse
import gzip
import json
import sys
import time
from pathlib import Path

import env_speed  # the speed study beside this one: its single-env and vector-env timings
import gymnasium as gym
import numpy as np

import beam_env  # noqa: F401  (registers the ids)
from beam_agents.evaluation.episodes import relative_gains
from beam_env.physics import PhysicsOptions

ROOT = Path(__file__).resolve().parents[1]
RAW = ROOT / "benchmarks" / "results" / "vibration_tier"
OUT = ROOT / "benchmarks" / "results" / "support_transport.json"
SUPPORT_IDS = ("beam_env/MovableSupportVibration-v0", "beam_env/MovableSupportVibration-v1")
TRANSPORT = {"n_substeps": 1, "options": PhysicsOptions(moving_support=True)}


def load_gz(path: Path) -> dict:
    with gzip.open(path, "rt") as f:
        return json.load(f)


def replay_commands(env, seed: int, commands: list[float]) -> float:
    """The return of a recorded episode's x0 commands (m) on ``env`` (unwrapped) at its seed."""
    env.reset(seed=seed)
    lo, hi = env.config.x0_bounds
    ret = 0.0
    for cmd in commands:
        _, r, *_ = env.step(np.array([2.0 * (cmd - lo) / (hi - lo) - 1.0]))  # the action of the command
        ret += float(r)
    return ret


def phase_replay() -> dict:
    src = load_gz(RAW / "ns1_MovableSupportVibration-v0_env.json.gz")
    fem = load_gz(RAW / "ns1_MovableSupportVibration-v0_fem.json.gz")
    env = gym.make("beam_env/MovableSupportVibration-v0", **TRANSPORT).unwrapped
    seeds = sorted(src["seeds"], key=int)
    returns: dict[str, dict[str, dict[str, float]]] = {}
    for seed in seeds:
        row = src["seeds"][seed]
        returns[seed] = {
            p: {
                "transport": replay_commands(env, int(seed), rec["command"]),
                "quasi_static": rec["return"],
                "fem": fem["seeds"][seed][p]["return"],
            }
            for p, rec in row.items()
        }
        got = returns[seed].items()
        row_text = ", ".join(f"{p} {v['transport']:.4g} (FEM {v['fem']:.4g})" for p, v in got)
        print(f"seed {seed}: {row_text}", flush=True)
    policies = list(returns[seeds[0]])
    summary: dict = {"mean_return": {}, "gains": {}}
    for p in policies:
        col = {k: np.array([returns[s][p][k] for s in seeds]) for k in ("transport", "quasi_static", "fem")}
        summary["mean_return"][p] = {
            **{k: float(v.mean()) for k, v in col.items()},
            **{
                f"{k}_vs_fem": float((col[k].mean() - col["fem"].mean()) / abs(col["fem"].mean()))
                for k in ("transport", "quasi_static")
            },
            "transport_vs_fem_worst_seed": float(
                np.max(np.abs(col["transport"] - col["fem"]) / np.abs(col["fem"]))
            ),
        }
    for a, b in (("oracle", "best-fixed"), ("oracle", "baseline"), ("baseline", "best-fixed")):
        entry = {}
        for k in ("transport", "quasi_static", "fem"):
            g = relative_gains(
                np.array([returns[s][a][k] for s in seeds]), np.array([returns[s][b][k] for s in seeds])
            )
            entry[k] = {"mean": g["mean"], "ci95": g["ci95"], "wins": g["wins"], "per_seed": g["per_seed"]}
        fem_sign = np.sign(entry["fem"]["per_seed"])
        for k in ("transport", "quasi_static"):
            entry[k]["same_sign_as_fem"] = int(np.sum(np.sign(entry[k]["per_seed"]) == fem_sign))
        summary["gains"][f"{a} vs {b}"] = entry
    return {"seeds": seeds, "returns": returns, "summary": summary}


def phase_speed(rounds: int = 5, burst: int = 3000) -> dict:
    variants = {}
    for env_id in SUPPORT_IDS:
        variants[f"{env_id} (8 substeps, quasi-static)"] = (env_id, {})
        variants[f"{env_id} (1 substep, transport)"] = (env_id, TRANSPORT)
    single = env_speed.single_env_speed(rounds, burst, variants)
    vector = env_speed.vector_env_speed((256, 1024), None, rounds=2, variants=variants)
    for name, entry in vector.items():
        print(f"{name}: {entry['env_steps_per_s_cpu']:,.0f} env-steps/s", flush=True)
    return {
        "single": {
            name: {k: e[k] for k in ("steps_per_s_cpu_median", "ratio_to_pendulum_cpu")}
            for name, e in single.items()
        },
        "vector_env_steps_per_s_cpu": {name: e["env_steps_per_s_cpu"] for name, e in vector.items()},
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--phase", choices=("replay", "speed"), required=True)
    args = ap.parse_args()
    data = json.loads(OUT.read_text()) if OUT.exists() else {}
    t0 = time.perf_counter()
    result = phase_replay() if args.phase == "replay" else phase_speed()
    result["command"] = "python benchmarks/support_transport.py " + " ".join(sys.argv[1:])
    result["wall_s"] = time.perf_counter() - t0
    data[args.phase] = result
    OUT.write_text(json.dumps(data, indent=1) + "\n")
    if args.phase == "replay":
        print(json.dumps(result["summary"]["mean_return"], indent=1))
        for k, v in result["summary"]["gains"].items():
            print(k, {m: (round(100 * e["mean"], 1), e.get("same_sign_as_fem")) for m, e in v.items()})
    else:
        print(json.dumps(result["single"], indent=1))


if __name__ == "__main__":
    main()
