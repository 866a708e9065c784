"""Does an agent beat every constant command, on the vibration tier's held-out seeds?

The tier's claim compares an agent with best-fixed, the best constant x0 of each episode searched
with the whole episode known. A user without that knowledge picks one command for every episode. This
script plays an ES agent (a policy file, on the env keywords it was trained with) and each of
``--constants`` constant commands ``linspace(-1, 1, n)`` on the seeds, and writes, per command, the
agent's per-seed relative gain over it (``beam_agents.evaluation.episodes.relative_gains``); also the
agent's gain over the best command of each episode on that grid (the grid's best-fixed) and over the one
command that is best on the same seeds (chosen knowing them: an optimistic constant).

    python benchmarks/tier_constants.py --agent agents/pretrained/es-SlidingMassVibration-v0.json \
        --seeds 100-139 --json benchmarks/results/tier_agents/constants_heldout_SlidingMassVibration-v0.json

All beams are stepped as one native vector env: a minute on one core.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from pathlib import Path

import numpy as np

from beam_agents.evaluation.args import parse_seeds
from beam_agents.evaluation.episodes import relative_gains
from beam_agents.learned.es_policy import load_es_policy
from beam_agents.training.es import constant_returns, episode_returns_batch


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--agent", type=Path, required=True, help="an ES policy file (JSON)")
    p.add_argument("--seeds", default="100-139", help="A-B (inclusive), A,B,C or a mix (default 100-139)")
    p.add_argument("--constants", type=int, default=41, help="constant commands on [-1, 1] (default 41)")
    p.add_argument("--json", type=Path, required=True, help="where the results go")
    args = p.parse_args(argv)
    if args.constants < 2:
        p.error(f"--constants must be at least 2, got {args.constants}")
    import beam_env  # noqa: F401 - registers the env ids

    seeds = parse_seeds(args.seeds)
    policy = load_es_policy(args.agent)
    env_id, kw = policy.env_id, policy.env_kwargs
    t0 = time.perf_counter()
    agent = episode_returns_batch(env_id, kw, seeds, lambda obs: policy.predict(obs)[0][:, 0])
    grid = constant_returns(env_id, {}, seeds, args.constants)  # (seeds, commands)
    commands = np.linspace(-1.0, 1.0, args.constants)
    best_each = grid.max(axis=1)
    mean_gain_of = [relative_gains(grid[:, j], best_each)["mean"] for j in range(args.constants)]
    best_one = int(np.argmax(mean_gain_of))
    out = {
        "command": shlex.join(["python", "benchmarks/tier_constants.py", *sys.argv[1:]]),
        "env": env_id,
        "agent": str(args.agent),
        "agent_env_kwargs": kw,
        "seeds": seeds,
        "commands": commands.tolist(),
        "agent_returns": agent.tolist(),
        "constant_returns": grid.tolist(),
        "agent_vs_each_constant": {
            f"{c:+.3f}": relative_gains(agent, grid[:, j]) for j, c in enumerate(commands)
        },
        "agent_vs_grid_best_fixed": relative_gains(agent, best_each),
        "best_single_constant": {
            "command": float(commands[best_one]),
            "vs_grid_best_fixed": relative_gains(grid[:, best_one], best_each),
            "agent_vs_it": relative_gains(agent, grid[:, best_one]),
        },
        "wall_s": time.perf_counter() - t0,
    }
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(out, indent=1) + "\n")

    def pct(g: dict) -> str:
        low, high = g["ci95"]
        return f"{100 * g['mean']:+.1f} % [{100 * low:+.1f}, {100 * high:+.1f}], {g['wins']}/{g['n']} won"

    print(f"{env_id}, seeds {args.seeds}, agent {args.agent}:")
    for key, g in out["agent_vs_each_constant"].items():
        print(f"  vs the constant command {key}: {pct(g)}")
    b = out["best_single_constant"]
    best = pct(b["agent_vs_it"])
    print(f"  vs the best single command ({b['command']:+.3f}, chosen on these seeds): {best}")
    print(f"  vs the grid's best-fixed (each episode's best command): {pct(out['agent_vs_grid_best_fixed'])}")
    print(f"wrote {args.json} ({out['wall_s']:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
