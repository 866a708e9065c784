"""Which teacher for the -v1 tier? The -v0 tier's DAgger teachers, and variants, on -v1 validation seeds.

On -v0 the tier agents were taught by ``oracle-lqr`` (the block) and ``oracle-rollout`` (the
support), which win by dithering the block or support every 5 ms step. The -v1 drive's
acceleration is bounded (100 m/s^2: the speed changes by at most 0.5 m/s per step). This plays each
teacher below on ``--seeds`` (all in one native vector env; the teachers know the episode, its
true plant and the exact state) and scores the per-seed relative gain over the best of 21 constant
commands (the best-fixed reference the ES trainer uses):

* ``oracle-lqr`` (:class:`beam_agents.references.lqr.LQRBatch`, its -v0 settings: rho 0.01, horizon 80,
  gain 0.3) for each ``rho_change`` (:func:`beam_agents.references.lqr.lqr_speeds_smooth`: the drive's
  speed a state of the LQ problem), parked mid-beam (its default), at each episode's best constant
  command (which only a teacher that knows the episode can know), at fixed commands and at the best
  constant of the episode's payload (from 120 training episodes: a park the observation determines);
* ``oracle-rollout`` (:class:`beam_agents.references.rollout.RolloutBatch`, horizon 40) parked at -1, 0
  and +1.

    python -m benchmarks.tier_v1_teachers --json benchmarks/results/tier_agents_v1/teachers.json

About 10 minutes on one core.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import beam_env  # noqa: F401 - registers the env ids
from beam_agents.evaluation.episodes import relative_gains
from beam_agents.references.lqr import LQRBatch, LQROracle
from beam_agents.references.rollout import RolloutBatch
from beam_agents.training.es import constant_returns

BLOCK, SUPPORT = "beam_env/SlidingMassVibration-v1", "beam_env/MovableSupportVibration-v1"
RHO_CHANGES = (0.0, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0)
COMMANDS = np.linspace(-1.0, 1.0, 21)


def play(env_id: str, seeds: list[int], make: Any) -> np.ndarray:
    """The returns of the batch controller ``make(config, state)`` on every seed."""
    env = gym.make_vec(env_id, num_envs=len(seeds))
    env.reset(seed=seeds)
    inner = env.unwrapped
    ctl = make(inner.config, inner.get_state()["batch"])
    ctl.start(inner.get_state()["batch"])
    total = np.zeros(len(seeds))
    for _ in range(inner.config.n_steps):
        action = np.asarray(ctl.commands(inner.get_state()["batch"]), dtype=np.float32)
        _, reward, *_ = env.step(action[:, None])
        total += reward
    env.close()
    return total


def payload_parks(seeds: list[int]) -> dict[float, float]:
    """Per nominal payload, the constant command with the best mean score over training episodes."""
    returns = constant_returns(BLOCK, {}, seeds, len(COMMANDS))
    env = gym.make_vec(BLOCK, num_envs=len(seeds))
    env.reset(seed=seeds)
    payload = np.array([ep.tip_mass for ep in env.unwrapped.get_state()["batch"]["episodes"]])
    score = returns / np.abs(returns.max(axis=1, keepdims=True))
    return {float(p): float(COMMANDS[score[payload == p].mean(axis=0).argmax()]) for p in np.unique(payload)}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", type=Path, required=True, help="where the results go")
    p.add_argument("--seeds", default="20000-20019", help="A-B, inclusive (default 20000-20019)")
    args = p.parse_args(argv)
    a, b = (int(x) for x in args.seeds.split("-"))
    seeds = list(range(a, b + 1))
    d = LQROracle()
    out: dict[str, Any] = {
        "command": shlex.join(["python", "-m", "benchmarks.tier_v1_teachers", *sys.argv[1:]]),
        "seeds": seeds, "lqr_settings": {"rho": d.rho, "horizon": d.horizon, "gain": d.gain}, "rows": [],
    }  # fmt: skip

    def row(env_id: str, teacher: str, park: str, rho_change: float | None, r: np.ndarray, ref: np.ndarray,
            t0: float) -> None:  # fmt: skip
        g = relative_gains(r, ref)
        wall = time.perf_counter() - t0
        out["rows"].append({"env": env_id, "teacher": teacher, "park": park, "rho_change": rho_change,
                            "returns": r.tolist(), "vs_best_fixed": g, "wall_s": wall})  # fmt: skip
        lo, hi = (100 * x for x in g["ci95"])
        name = env_id.split("/")[-1]
        print(f"{name} {teacher} park {park} rho_change {rho_change}: {100 * g['mean']:+.1f} % "
              f"[{lo:+.1f}, {hi:+.1f}], {g['wins']}/{g['n']} seeds won", flush=True)  # fmt: skip

    constants = {env_id: constant_returns(env_id, {}, seeds, len(COMMANDS)) for env_id in (BLOCK, SUPPORT)}
    out["best_fixed"] = {k: v.max(axis=1).tolist() for k, v in constants.items()}
    ref = constants[BLOCK].max(axis=1)
    best = COMMANDS[constants[BLOCK].argmax(axis=1)]
    env = gym.make_vec(BLOCK, num_envs=len(seeds))
    env.reset(seed=seeds)
    payload = np.array([ep.tip_mass for ep in env.unwrapped.get_state()["batch"]["episodes"]])
    by_payload = payload_parks(list(range(1_000_000, 1_000_120)))
    out["payload_parks"] = {str(k): v for k, v in by_payload.items()}
    parks: dict[str, Any] = {"mid-beam": d.park, "best-constant": best, "-1": -1.0, "-0.5": -0.5,
                             "by-payload": np.array([by_payload[float(m)] for m in payload])}  # fmt: skip
    for name, park in parks.items():
        changes = RHO_CHANGES if name in ("mid-beam", "best-constant") else (0.0, 0.01)
        for change in changes:
            t0 = time.perf_counter()
            r = play(
                BLOCK, seeds, lambda c, s, p=park, ch=change: LQRBatch(c, d.rho, d.horizon, p, d.gain, ch)
            )
            row(BLOCK, "oracle-lqr", name, change, r, ref, t0)
    for env_id, rollout_parks in ((BLOCK, (-1.0, 0.0, 1.0)), (SUPPORT, (1.0, 0.0))):
        for park in rollout_parks:
            t0 = time.perf_counter()
            r = play(env_id, seeds, lambda c, s, p=park: RolloutBatch(c, len(seeds), 40, p))
            row(env_id, "oracle-rollout", f"{park:g}", None, r, constants[env_id].max(axis=1), t0)
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
