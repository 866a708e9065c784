"""``lqr-identify``'s park planned over the k best candidates: k against the validation seeds.

``beam_agents.references.lqr_identify.IdentifyLQR(candidates=k)`` plans the park on the constant with the
best likelihood-weighted return over the k best-scoring candidate plants (k=1, the default: the
best one alone). Each k is played on SlidingMassVibration-v1's validation seeds and compared, per
seed, with ``best-fixed`` (the registered policy, as ``evaluate.py`` and ``v1_headroom.py`` play it).

    python -m benchmarks.tier_v1_identify --candidates 1 4 8 \
        --json benchmarks/results/tier_agents_v1/identify_candidates.json

About 90 seconds on 2 cores.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys

import gymnasium as gym
import numpy as np

import beam_env  # noqa: F401 - registers the env ids
from beam_agents.evaluation.episodes import relative_gains, run_episode
from beam_agents.references.lqr_identify import IdentifyLQR
from beam_agents.registry import load_policy

ENV = "beam_env/SlidingMassVibration-v1"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--candidates", type=int, nargs="+", default=[1, 4, 8])
    ap.add_argument("--seeds", type=int, nargs=2, default=(20000, 20020), metavar=("FIRST", "STOP"))
    ap.add_argument("--json", default=None, help="write the results here")
    args = ap.parse_args()
    seeds = list(range(*args.seeds))
    env = gym.make(ENV)
    reference = load_policy("best-fixed", ENV)
    best_fixed = np.array([run_episode(env, reference, seed)["return"] for seed in seeds])
    out = {
        "command": shlex.join(["python", "-m", "benchmarks.tier_v1_identify", *sys.argv[1:]]),
        "env": ENV,
        "seeds": seeds,
        "best_fixed": best_fixed.tolist(),
        "rows": {},
    }
    for k in args.candidates:
        policy = IdentifyLQR(candidates=k)
        returns = [run_episode(env, policy, seed)["return"] for seed in seeds]
        g = relative_gains(returns, best_fixed)
        out["rows"][str(k)] = {"returns": returns, "vs_best_fixed": g}
        lo, hi = g["ci95"]
        won = f"{g['wins']}/{g['n']} won"
        print(f"candidates={k}: {100 * g['mean']:+.1f} % [{100 * lo:+.1f}, {100 * hi:+.1f}], {won}")
        print(f"  mean return {np.mean(returns):.3f} (best-fixed {best_fixed.mean():.3f})", flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
