"""Agents against best-fixed (and each other) on validation seeds of a vibration-tier id: model selection.

Plays each agent (a registry name such as ``es``, a model zip, a run directory or an ES policy file;
each on the env keywords it was trained with) and ``best-fixed`` on the seeds and writes, per agent,
its per-seed relative gain over best-fixed (``beam_agents.evaluation.relative_gains``: mean, 95 %
Student-t interval, seeds won) and over the first agent. The validation seeds 20000-20999 are the
ones train.py compares on; the held-out 100-139 are for the final table
(``benchmarks/vibration_tier.py``), not for choosing.

    python benchmarks/tier_validation.py --agents es,runs/ppo-x --seeds 20000-20019 \
        --json benchmarks/results/tier_agents/ppo/validation.json
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from pathlib import Path

from beam_agents.evaluation.args import parse_seeds
from beam_agents.evaluation.episodes import relative_gains
from beam_agents.registry import load_policy
from beam_agents.training.comparison import episode_returns


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--env", default="beam_env/SlidingMassVibration-v0", help="a vibration-tier env id")
    p.add_argument("--agents", required=True, help="agents, comma-separated, each NAME_OR_PATH or LABEL=...")
    p.add_argument("--seeds", default="20000-20019", help="A-B (inclusive), A,B,C (default 20000-20019)")
    p.add_argument("--json", type=Path, required=True, help="where the results go")
    args = p.parse_args(argv)
    import beam_env  # noqa: F401 - registers the env ids

    seeds = parse_seeds(args.seeds)
    t0 = time.perf_counter()
    reference = load_policy("best-fixed", args.env)
    returns = {"best-fixed": episode_returns(reference, args.env, {}, seeds)}
    labels = []
    for item in args.agents.split(","):
        label, _, name = item.rpartition("=")
        label = label or name
        policy = load_policy(name, args.env)
        kwargs = getattr(policy, "env_kwargs", {}) or {}
        returns[label] = episode_returns(policy, args.env, dict(kwargs), seeds)
        labels.append(label)
        print(f"{label}: {len(seeds)} episodes", flush=True)
    results = {
        "command": shlex.join(["python", "benchmarks/tier_validation.py", *sys.argv[1:]]),
        "env_id": args.env,
        "seeds": seeds,
        "returns": returns,
        "vs_best_fixed": {a: relative_gains(returns[a], returns["best-fixed"]) for a in labels},
        f"vs_{labels[0]}": {a: relative_gains(returns[a], returns[labels[0]]) for a in labels[1:]},
        "wall_s": time.perf_counter() - t0,
    }
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(results, indent=1) + "\n")
    for key in ("vs_best_fixed", f"vs_{labels[0]}"):
        for a, g in results[key].items():
            lo, hi = g["ci95"]
            print(f"{a:>24} {key:<16} {100 * g['mean']:+6.1f} % [{100 * lo:+6.1f}, {100 * hi:+6.1f}]  "
                  f"won {g['wins']}/{g['n']}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
