"""How ``oracle-rollout``'s settings were picked: a small grid on the support tier's validation seeds.

Plays :class:`beam_agents.references.rollout.RolloutBatch` (the controller of ``oracle-rollout``) for
every point of the grid below on ``beam_env/MovableSupportVibration-v0``, all seeds in one native
vector env, and scores it as the tier's study does: the per-seed relative gain over best-fixed
(searched here on the same seeds). The grid is the points tried, in the order they were tried: the
horizon with the support parked at the high bound (where the best constants lie), then two other
parking positions.

    python benchmarks/tier_rollout.py --json benchmarks/results/tier_agents/rollout_sweep.json

About 2 minutes on one core.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import beam_env  # noqa: F401 - registers the env ids
from beam_agents.evaluation.args import parse_seeds
from beam_agents.evaluation.episodes import relative_gains
from beam_agents.references.rollout import RolloutBatch
from beam_agents.registry import load_policy
from beam_agents.training.comparison import episode_returns

ENV = "beam_env/MovableSupportVibration-v0"
GRID = [(20, 1.0), (40, 1.0), (60, 1.0), (100, 1.0), (40, 0.8), (40, 0.5)]  # (horizon, park)


def returns(seeds: list[int], horizon: int, park: float) -> np.ndarray:
    """The controller's return on every seed."""
    env = gym.make_vec(ENV, num_envs=len(seeds))
    env.reset(seed=seeds)
    inner = env.unwrapped
    ctl = RolloutBatch(inner.config, len(seeds), horizon, park)
    total = np.zeros(len(seeds))
    for _ in range(inner.config.n_steps):
        action = ctl.commands(inner.get_state()["batch"])
        _, reward, *_ = env.step(action[:, None].astype(np.float32))
        total += reward
    env.close()
    return total


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seeds", default="20000-20019", help="A-B (inclusive), A,B,C (default 20000-20019)")
    p.add_argument("--json", type=Path, required=True, help="where the results go")
    args = p.parse_args(argv)
    seeds = parse_seeds(args.seeds)
    t0 = time.perf_counter()
    reference = np.array(episode_returns(load_policy("best-fixed", ENV), ENV, {}, seeds))
    print(f"best-fixed on {len(seeds)} seeds: {time.perf_counter() - t0:.0f} s", flush=True)
    rows = []
    for horizon, park in GRID:
        t0 = time.perf_counter()
        r = returns(seeds, horizon, park)
        g = relative_gains(r, reference)
        rows.append({"horizon": horizon, "park": park, "returns": r.tolist(), "vs_best_fixed": g,
                     "wall_s": time.perf_counter() - t0})  # fmt: skip
        print(f"horizon {horizon:3d} park {park:+.1f}: {100 * g['mean']:+.1f} % [{100 * g['ci95'][0]:+.1f}, "
              f"{100 * g['ci95'][1]:+.1f}], {g['wins']}/{g['n']} seeds won, {rows[-1]['wall_s']:.0f} s",
              flush=True)  # fmt: skip
    out = {"command": shlex.join(["python", "benchmarks/tier_rollout.py", *sys.argv[1:]]), "env": ENV,
           "seeds": seeds, "best_fixed": reference.tolist(), "grid": rows}  # fmt: skip
    args.json.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
