"""Can a policy know where to park? The episode's best constant command, predicted from the robot's plan.

``oracle-lqr`` parked at each episode's best constant command beats best-fixed on -v1 by +16 %
(``benchmarks/results/tier_agents_v1/README.md``), but that park is found by playing 21 constant
commands, knowing the episode. The robot's controller knows its whole motion plan, not only the
0.4 s the -v1 observation previews. This tests whether the plan determines the park: at each
training episode's reset, read the plan over the whole episode (``preview=75``, ``preview_stride=4``:
300 steps) and the nominal payload; fit a model from them to the 21 constants' scores (return over
the episode's best): a ridge regression (``--model ridge``) or an MLP (``--model mlp``: two tanh
layers of 64, Adam with weight decay, full batch, in torch); pick the constant with the best
predicted score; and play, on validation seeds, that constant alone and ``oracle-lqr`` parked there
(rho_change 0.01).

    python -m benchmarks.tier_v1_park --json benchmarks/results/tier_agents_v1/park.json

About 5 minutes on 2 cores.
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
from beam_agents.references.lqr import RHO_CHANGE, LQRBatch, LQROracle
from beam_agents.training.es import constant_returns
from benchmarks.tier_v1_teachers import COMMANDS, play

ENV = "beam_env/SlidingMassVibration-v1"
PLAN = {"preview": 75, "preview_stride": 4}


def plan_features(seeds: list[int]) -> np.ndarray:
    """The plan over the whole episode and the nominal payload at each seed's reset, shape (seeds, 76)."""
    env = gym.make_vec(ENV, num_envs=len(seeds), **PLAN)
    obs, _ = env.reset(seed=seeds)
    names = env.unwrapped.config.observation_names()
    cols = [i for i, n in enumerate(names) if n.startswith("theta_ddot_plan_") or n == "payload"]
    env.close()
    return obs[:, cols].astype(np.float64)


def _mlp(x: np.ndarray, y: np.ndarray, x_new: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """An MLP's fit on (x, y) and its prediction at x_new (seeded: the same numbers every run)."""
    import torch

    torch.manual_seed(0)
    torch.set_num_threads(1)
    net = torch.nn.Sequential(
        torch.nn.Linear(x.shape[1], 64), torch.nn.Tanh(), torch.nn.Linear(64, 64), torch.nn.Tanh(),
        torch.nn.Linear(64, y.shape[1]),
    )  # fmt: skip
    xt, yt = torch.tensor(x, dtype=torch.float32), torch.tensor(y, dtype=torch.float32)
    opt = torch.optim.Adam(net.parameters(), lr=1e-3, weight_decay=1e-3)
    for _ in range(2000):
        loss = ((net(xt) - yt) ** 2).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
    with torch.no_grad():
        return net(xt).numpy(), net(torch.tensor(x_new, dtype=torch.float32)).numpy()


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", type=Path, required=True)
    p.add_argument("--train", type=int, default=600, help="training episodes (seeds 1,000,000 on)")
    p.add_argument("--ridge", type=float, default=1.0, help="the regression's ridge weight")
    p.add_argument("--model", choices=("ridge", "mlp"), default="ridge")
    args = p.parse_args(argv)
    t0 = time.perf_counter()
    train = list(range(1_000_000, 1_000_000 + args.train))
    val = list(range(20000, 20020))
    scores = {}
    for name, seeds in (("train", train), ("val", val)):
        r = constant_returns(ENV, {}, seeds, len(COMMANDS))
        scores[name] = (r, r / np.abs(r.max(axis=1, keepdims=True)))  # 1 at the best, lower elsewhere
    x_tr, x_va = plan_features(train), plan_features(val)
    mean, std = x_tr.mean(axis=0), x_tr.std(axis=0) + 1e-9
    z_tr, z_va = (x_tr - mean) / std, (x_va - mean) / std
    if args.model == "ridge":
        design = np.hstack([z_tr, np.ones((len(train), 1))])
        normal = design.T @ design + args.ridge * np.eye(design.shape[1])
        w = np.linalg.solve(normal, design.T @ scores["train"][1])
        fit, pred = design @ w, np.hstack([z_va, np.ones((len(val), 1))]) @ w
    else:
        fit, pred = _mlp(z_tr, scores["train"][1], z_va)
    park = COMMANDS[pred.argmax(axis=1)]
    returns, _ = scores["val"]
    ref = returns.max(axis=1)
    fixed = returns[np.arange(len(val)), pred.argmax(axis=1)]
    d = LQROracle()
    lqr = play(ENV, val, lambda c, s: LQRBatch(c, d.rho, d.horizon, park, d.gain, RHO_CHANGE))
    best_park = COMMANDS[returns.argmax(axis=1)]
    out = {
        "command": shlex.join(["python", "-m", "benchmarks.tier_v1_park", *sys.argv[1:]]),
        "env": ENV, "plan": PLAN, "train_seeds": [train[0], train[-1]], "val_seeds": val, "ridge": args.ridge,
        "predicted_park": park.tolist(), "best_park": best_park.tolist(),
        "park_exact": int((park == best_park).sum()),
        "predicted_constant_vs_best_fixed": relative_gains(fixed, ref),
        "lqr_at_predicted_park_vs_best_fixed": relative_gains(lqr, ref),
        "model": args.model,
        "train_park_exact": int((fit.argmax(axis=1) == scores["train"][0].argmax(axis=1)).sum()),
        "wall_s": time.perf_counter() - t0,
    }  # fmt: skip
    for key in ("predicted_constant_vs_best_fixed", "lqr_at_predicted_park_vs_best_fixed"):
        g = out[key]
        print(f"{key}: {100 * g['mean']:+.1f} % [{100 * g['ci95'][0]:+.1f}, {100 * g['ci95'][1]:+.1f}], "
              f"{g['wins']}/{g['n']} seeds won")  # fmt: skip
    print(f"predicted park = best park on {out['park_exact']}/{len(val)} seeds; {out['wall_s']:.0f} s")
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
