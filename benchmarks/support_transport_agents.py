"""The shipped MovableSupportVibration-v0 agents (trained at 8 substeps, quasi-static) on the env with one
substep and the moving support's transport step, against best-fixed, on the held-out seeds 100-139,
and those episodes replayed on the continuous FEM (``benchmarks/results/support_transport.md``).

Each part runs both settings on its seeds and replays the transport setting's episodes on the FEM
(``--fem``; about 15 s an episode); ``--table`` merges the parts into ``support_transport.json``
(key ``agents``):

    python benchmarks/support_transport_agents.py --seeds 100-119 --part a --fem
    python benchmarks/support_transport_agents.py --seeds 120-139 --part b --fem
    python benchmarks/support_transport_agents.py --table
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import vibration_tier  # the study script beside this one: its recorded episodes and FEM replay

import beam_env  # noqa: F401  (registers the ids)
from beam_agents import BestFixedPolicy
from beam_agents.evaluation.episodes import relative_gains
from beam_agents.registry import load_policy
from beam_env.physics import PhysicsOptions

ENV_ID = "beam_env/MovableSupportVibration-v0"
RESULTS = Path(__file__).resolve().parents[1] / "benchmarks" / "results"
OUT = RESULTS / "support_transport.json"
AGENTS = ("es", "ppo", "sac")
SETTINGS = {
    "8 substeps, quasi-static": {},
    "1 substep, transport": {"n_substeps": 1, "options": PhysicsOptions(moving_support=True)},
}


def run_part(seeds: list[int], part: str, fem: bool) -> None:
    path = RESULTS / f"support_transport_agents.{part}.json"
    data = json.loads(path.read_text()) if path.exists() else {"seeds": {}}
    policies = {"best-fixed": BestFixedPolicy(), **{n: load_policy(n, ENV_ID) for n in AGENTS}}
    envs = {}
    for label, physics in SETTINGS.items():
        for name, policy in policies.items():
            trained = dict(getattr(policy, "env_kwargs", None) or {})
            envs[label, name] = gym.make(ENV_ID, **{**trained, **physics})
    for seed in seeds:
        if str(seed) in data["seeds"]:
            continue
        row: dict = {}
        for (label, name), env in envs.items():
            rec = vibration_tier.run_recorded(env, policies[name], seed)
            entry = {"return": rec["return"]}
            if fem and label == "1 substep, transport":
                env.reset(seed=seed)
                _, entry["fem"] = vibration_tier.fem_replay(env.unwrapped, rec)
            row.setdefault(label, {})[name] = entry
        data["seeds"][str(seed)] = row
        path.write_text(json.dumps(data, indent=1) + "\n")
        print(seed, {k: {n: round(e["return"], 5) for n, e in v.items()} for k, v in row.items()}, flush=True)


def table() -> None:
    seeds: dict = {}
    for path in sorted(RESULTS.glob("support_transport_agents.*.json")):
        seeds.update(json.loads(path.read_text())["seeds"])
    order = sorted(seeds, key=int)
    gains: dict = {}
    for label in SETTINGS:
        for model in ("return", "fem"):
            rows = [seeds[s][label] for s in order]
            if not all(model in e for r in rows for e in r.values()):
                continue
            for name in AGENTS:
                g = relative_gains(
                    np.array([r[name][model] for r in rows]), np.array([r["best-fixed"][model] for r in rows])
                )
                key = f"{label}, {'env' if model == 'return' else 'FEM'}"
                gains.setdefault(key, {})[name] = {k: g[k] for k in ("n", "mean", "ci95", "wins", "per_seed")}
    for key, g in gains.items():
        for name, e in g.items():
            lo, hi = e["ci95"]
            gain = f"{100 * e['mean']:+.1f} % [{100 * lo:+.1f}, {100 * hi:+.1f}]"
            print(f"{key}: {name} vs best-fixed {gain}, {e['wins']}/{e['n']}")
    data = json.loads(OUT.read_text()) if OUT.exists() else {}
    data["agents"] = {
        "command": "python benchmarks/support_transport_agents.py --table (parts: see the module docstring)",
        "seeds": order,
        "gains_vs_best_fixed": gains,
    }
    OUT.write_text(json.dumps(data, indent=1) + "\n")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", default="100-139")
    ap.add_argument("--part", default="a")
    ap.add_argument("--fem", action="store_true", help="replay the transport setting's episodes on the FEM")
    ap.add_argument("--table", action="store_true")
    args = ap.parse_args()
    if args.table:
        table()
        return
    t0 = time.perf_counter()
    run_part(vibration_tier.parse_seeds(args.seeds), args.part, args.fem)
    print(f"{time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
