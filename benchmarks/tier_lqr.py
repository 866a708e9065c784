"""How ``oracle-lqr``'s settings were picked: a small grid on the vibration tier's validation seeds.

Plays :class:`beam_agents.references.lqr.LQRBatch` (the controller of ``oracle-lqr``) for every point of
the grid below on ``beam_env/SlidingMassVibration-v0``, all seeds in one native vector env, and scores it as
the tier's study does: the per-seed relative gain over best-fixed, whose returns on the validation
seeds are in ``benchmarks/results/tier_agents/best_fixed_SlidingMassVibration-v0.json``. The grid is
the points tried, in the order they were tried: first the weight and the horizon with the block
parked at the best single constant command (-0.2), then where to park and how hard to pull.

    python benchmarks/tier_lqr.py --json benchmarks/results/tier_agents/lqr_sweep.json

About 3 minutes on one core.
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
from beam_agents.evaluation.episodes import relative_gains
from beam_agents.references.lqr import LQRBatch

ENV = "beam_env/SlidingMassVibration-v0"
HERE = Path(__file__).resolve().parent
BEST_FIXED = HERE / "results" / "tier_agents" / "best_fixed_SlidingMassVibration-v0.json"
GRID = [  # (rho, horizon, park, gain)
    *[(rho, h, -0.2, 0.3) for rho in (0.03, 0.01, 0.003) for h in (40, 80)],
    (0.01, 40, -0.2, 0.1), (0.01, 40, -0.2, 1.0), (0.01, 40, -0.4, 0.3), (0.01, 40, 0.0, 0.3),
    *[(0.01, 80, park, gain) for park in (0.0, 0.2) for gain in (0.1, 0.3)],
    (0.01, 120, 0.0, 0.3),
]  # fmt: skip


def returns(
    seeds: list[int], rho: float, horizon: int, park: float, gain: float, env_id: str = ENV,
    rho_change: float = 0.0,
) -> np.ndarray:  # fmt: skip
    """The controller's return on every seed."""
    env = gym.make_vec(env_id, num_envs=len(seeds))
    env.reset(seed=seeds)
    ctl = LQRBatch(env.unwrapped.config, rho, horizon, park, gain, rho_change)
    ctl.start(env.unwrapped.get_state()["batch"])
    total = np.zeros(len(seeds))
    for _ in range(env.unwrapped.config.n_steps):
        action = ctl.commands(env.unwrapped.get_state()["batch"])
        _, reward, *_ = env.step(action[:, None].astype(np.float32))
        total += reward
    env.close()
    return total


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", type=Path, required=True, help="where the results go")
    args = p.parse_args(argv)
    best_fixed = json.loads(BEST_FIXED.read_text())
    seeds = sorted(int(s) for s in best_fixed)
    reference = np.array([best_fixed[str(s)] for s in seeds])
    rows = []
    for rho, horizon, park, gain in GRID:
        t0 = time.perf_counter()
        r = returns(seeds, rho, horizon, park, gain)
        g = relative_gains(r, reference)
        rows.append({"rho": rho, "horizon": horizon, "park": park, "gain": gain, "returns": r.tolist(),
                     "vs_best_fixed": g, "wall_s": time.perf_counter() - t0})  # fmt: skip
        print(f"rho {rho:<6} horizon {horizon:3d} park {park:+.1f} gain {gain:.1f}: "
              f"{100 * g['mean']:+.1f} % [{100 * g['ci95'][0]:+.1f}, {100 * g['ci95'][1]:+.1f}], "
              f"{g['wins']}/{g['n']} seeds won", flush=True)  # fmt: skip
    out = {"command": shlex.join(["python", "benchmarks/tier_lqr.py", *sys.argv[1:]]), "env": ENV,
           "seeds": seeds, "grid": rows}  # fmt: skip
    args.json.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
