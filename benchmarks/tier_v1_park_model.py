"""Can the controller's model tell where to park? The nominal plant's best constant, played on the true one.

``oracle-lqr`` parked at each episode's best constant command beats best-fixed on -v1 by +16 %
(``benchmarks/results/tier_agents_v1/README.md``). The robot's controller knows its plan and its
nominal model, so it can play the 21 constant commands on that model itself: no prediction from
features (``benchmarks/tier_v1_park.py``), the exact computation, but on the nominal EI, damping and
payload. Each validation episode is played with the same seed on the nominal plant
(``randomize=False``: the scenario and x0 are drawn before the plant, so the plan and the start are
the same), the best constant there is picked, and that constant is played on the episode's true
plant. Compared: with best-fixed (the best constant on the true plant) and with the mid-beam
constant.

    python -m benchmarks.tier_v1_park_model --json benchmarks/results/tier_agents_v1/park_model.json

About 5 seconds on 2 cores.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys

import numpy as np

from beam_agents.evaluation.batch import constant_returns
from beam_agents.evaluation.episodes import relative_gains

ENV = "beam_env/SlidingMassVibration-v1"
CONSTANTS = 21


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, nargs=2, default=(20000, 20040), metavar=("FIRST", "STOP"))
    ap.add_argument("--json", default=None, help="write the results here")
    args = ap.parse_args()
    seeds = list(range(*args.seeds))
    true = constant_returns(ENV, {}, seeds, CONSTANTS)  # (seeds, constants) on the true plants
    nominal = constant_returns(ENV, {"randomize": False}, seeds, CONSTANTS)
    best_fixed = true.max(axis=1)
    rows = np.arange(len(seeds))
    picked = nominal.argmax(axis=1)
    out = {
        "command": shlex.join(["python", "-m", "benchmarks.tier_v1_park_model", *sys.argv[1:]]),
        "env": ENV,
        "seeds": seeds,
        "commands": np.linspace(-1.0, 1.0, CONSTANTS).tolist(),
        "best_on_true_plant": true.argmax(axis=1).tolist(),
        "best_on_nominal_plant": picked.tolist(),
        "exact_picks": int((picked == true.argmax(axis=1)).sum()),
        "nominal_pick_vs_best_fixed": relative_gains(true[rows, picked], best_fixed),
        "mid_beam_vs_best_fixed": relative_gains(true[:, CONSTANTS // 2], best_fixed),
    }
    for key in ("nominal_pick_vs_best_fixed", "mid_beam_vs_best_fixed"):
        g = out[key]
        lo, hi = g["ci95"]
        print(f"{key}: {100 * g['mean']:+.1f} % [{100 * lo:+.1f}, {100 * hi:+.1f}], {g['wins']}/{g['n']} won")
    print(f"the nominal model's best constant is the true one on {out['exact_picks']} of {len(seeds)} seeds")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
