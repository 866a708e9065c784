"""What the receding-horizon planner's gain on the vibration tier is made of (one validation episode).

``oracle-mpc`` beats ``best-fixed`` on most validation seeds while dithering the block at full
actuator speed. This replays its achieved x0(t) on ``beam_env/SlidingMassVibration-v0`` with the
block's Coriolis load or its moving-mass terms switched off, and with the dither smoothed away
(moving averages over 4-40 steps), beside best-fixed's x0(t) under the same switches. The env is
otherwise the tier's, so a gain that vanishes without a term is made by that term. It also reports
the share of the score that is the Coriolis load's own static deflection (the vibration is measured
about the quasi-static equilibrium, which includes that load), to show the planner does not win by
moving the reference.

    python benchmarks/tier_mechanism.py                 # seed 20002, ~1 min on one core

Writes ``benchmarks/results/tier_agents/mechanism_seed{seed}.json``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import shlex
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

import beam_env  # noqa: F401
from beam_agents.evaluation.episodes import run_episode
from beam_agents.registry import load_policy

ROOT = Path(__file__).resolve().parents[1]
ENV = "beam_env/SlidingMassVibration-v0"
OUT = ROOT / "benchmarks" / "results" / "tier_agents"


def replay(seed: int, x0: np.ndarray, **options: bool) -> float:
    """The return of commanding the recorded achieved x0 path (one step ahead) with the options changed."""
    base = gym.make(ENV).unwrapped.config.options
    env = gym.make(ENV, options=dataclasses.replace(base, **options))
    env.reset(seed=seed)
    lo, hi = env.unwrapped.x0_bounds
    total = 0.0
    for k in range(env.unwrapped.config.n_steps):
        a = 2 * (x0[min(k + 1, len(x0) - 1)] - lo) / (hi - lo) - 1
        total += float(env.step(np.array([a], np.float32))[1])
    return total


def smoothed(x: np.ndarray, w: int) -> np.ndarray:
    return np.convolve(np.pad(x, (w // 2, w - w // 2 - 1), mode="edge"), np.ones(w) / w, mode="valid")


def coriolis_static_share(seed: int, h: dict) -> float:
    """1 - sum((y - y_qs + y_cor)^2) / sum((y - y_qs)^2): how much of the score the Coriolis load's
    static tip deflection ``y_cor = 2 m_b theta_dot x0_dot x0^2 (3 l - x0) / (6 EI)`` accounts for."""
    env = gym.make(ENV)
    env.reset(seed=seed)
    p = env.unwrapped.config.params
    arm = env.unwrapped.batch.episodes[0].arm
    t, x = np.asarray(h["time"]), np.asarray(h["x0"])
    x_dot = np.concatenate([[0.0], np.diff(x) / env.unwrapped.dt])
    y_cor = (
        2 * p.block_mass * arm.theta_dot(t) * x_dot * x**2 * (3 * p.length - x) / (6 * p.flexural_rigidity)
    )
    vib = np.asarray(h["tip"]) - np.asarray(h["tip_static"])
    return float(1 - min(np.sum((vib - y_cor) ** 2), np.sum((vib + y_cor) ** 2)) / np.sum(vib**2))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seed", type=int, default=20002, help="a validation seed (default 20002)")
    a = p.parse_args()
    env = gym.make(ENV)
    record: dict = {"command": shlex.join(["python", "benchmarks/tier_mechanism.py", *sys.argv[1:]]),
                    "env": ENV, "seed": a.seed, "policies": {}}  # fmt: skip
    switches = {
        "tier": {},
        "no Coriolis": {"coriolis": False},
        "no moving-mass terms": {"moving_mass": False},
        "neither": {"coriolis": False, "moving_mass": False},
    }
    for name in ("oracle-mpc", "best-fixed"):
        h = run_episode(env, load_policy(name, ENV), a.seed)
        x0 = np.asarray(h["x0"])
        row = {"return": h["return"], "replayed": {k: replay(a.seed, x0, **o) for k, o in switches.items()},
               "coriolis_static_share": coriolis_static_share(a.seed, h)}  # fmt: skip
        if name == "oracle-mpc":
            row["smoothed"] = {str(w): replay(a.seed, smoothed(x0, w)) for w in (4, 8, 16, 40)}
            row["its mean position held"] = replay(a.seed, np.full_like(x0, x0.mean()))
        record["policies"][name] = row
        print(name, json.dumps(row, indent=1), flush=True)
    OUT.mkdir(parents=True, exist_ok=True)
    path = OUT / f"mechanism_seed{a.seed}.json"
    path.write_text(json.dumps(record, indent=1) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
