"""The support tier with the moving support's transport step: one substep instead of 8, checked on the FEM.

``PhysicsOptions(moving_support=True)`` steps the modes that follow a moving support exactly over each
substep (:func:`beam_env.physics.modal_step.transport_step`) instead of holding the support and then
projecting the state (the paper's quasi-static procedure, Eqs 90-93), which is what needed 8 substeps
on ``MovableSupportVibration-v0`` (``benchmarks/results/vibration_tier.md``). Phases (raw output in
``benchmarks/results/support_transport.json``; the narrative is ``support_transport.md``):

* ``--phase replay``: the plans that the tier's oracle found on the quasi-static env with one substep
  (``vibration_tier/ns1_*``: they profit from its error, +40 % over best-fixed in that env, -47 % on
  the FEM) re-scored on the transport env with one substep, against their FEM returns (the same
  actuator path): does the env now see what the FEM sees?
* ``--phase speed``: steps/s of the support's tier ids as registered (8 substeps, quasi-static) and
  with ``n_substeps=1, options=PhysicsOptions(moving_support=True)``: the single env through
  ``gym.make`` (CPU time, median of alternating bursts, Pendulum-v1 in the same run) and the native
  vector env with 256 and 1024 beams (resets included).

The oracle's new search on the transport env and its FEM replay are ``vibration_tier.py --variant
transport1`` (``--phase env``, then ``--phase fem``, then ``--phase table``).

    python benchmarks/support_transport.py --phase replay
    python benchmarks/support_transport.py --phase speed
"""

from __future__ import annotations

import argparse
import gzip
import json
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import beam_env  # noqa: F401  (registers the ids)
from beam_agents.evaluation.episodes import relative_gains
from beam_env.physics import PhysicsOptions

ROOT = Path(__file__).resolve().parents[1]
RAW = ROOT / "benchmarks" / "results" / "vibration_tier"
OUT = ROOT / "benchmarks" / "results" / "support_transport.json"
SUPPORT_IDS = ("beam_env/MovableSupportVibration-v0", "beam_env/MovableSupportVibration-v1")
TRANSPORT = {"n_substeps": 1, "options": PhysicsOptions(moving_support=True)}


def load_gz(path: Path) -> dict:
    with gzip.open(path, "rt") as f:
        return json.load(f)


def replay_commands(env, seed: int, commands: list[float]) -> float:
    """The return of a recorded episode's x0 commands (m) on ``env`` (unwrapped) at its seed."""
    env.reset(seed=seed)
    lo, hi = env.config.x0_bounds
    ret = 0.0
    for cmd in commands:
        _, r, *_ = env.step(np.array([2.0 * (cmd - lo) / (hi - lo) - 1.0]))  # the action of the command
        ret += float(r)
    return ret


def phase_replay() -> dict:
    src = load_gz(RAW / "ns1_MovableSupportVibration-v0_env.json.gz")
    fem = load_gz(RAW / "ns1_MovableSupportVibration-v0_fem.json.gz")
    env = gym.make("beam_env/MovableSupportVibration-v0", **TRANSPORT).unwrapped
    seeds = sorted(src["seeds"], key=int)
    returns: dict[str, dict[str, dict[str, float]]] = {}
    for seed in seeds:
        row = src["seeds"][seed]
        returns[seed] = {
            p: {
                "transport": replay_commands(env, int(seed), rec["command"]),
                "quasi_static": rec["return"],
                "fem": fem["seeds"][seed][p]["return"],
            }
            for p, rec in row.items()
        }
        got = returns[seed].items()
        row_text = ", ".join(f"{p} {v['transport']:.4g} (FEM {v['fem']:.4g})" for p, v in got)
        print(f"seed {seed}: {row_text}", flush=True)
    policies = list(returns[seeds[0]])
    summary: dict = {"mean_return": {}, "gains": {}}
    for p in policies:
        col = {k: np.array([returns[s][p][k] for s in seeds]) for k in ("transport", "quasi_static", "fem")}
        summary["mean_return"][p] = {
            **{k: float(v.mean()) for k, v in col.items()},
            **{
                f"{k}_vs_fem": float((col[k].mean() - col["fem"].mean()) / abs(col["fem"].mean()))
                for k in ("transport", "quasi_static")
            },
            "transport_vs_fem_worst_seed": float(
                np.max(np.abs(col["transport"] - col["fem"]) / np.abs(col["fem"]))
            ),
        }
    for a, b in (("oracle", "best-fixed"), ("oracle", "baseline"), ("baseline", "best-fixed")):
        entry = {}
        for k in ("transport", "quasi_static", "fem"):
            g = relative_gains(
                np.array([returns[s][a][k] for s in seeds]), np.array([returns[s][b][k] for s in seeds])
            )
            entry[k] = {"mean": g["mean"], "ci95": g["ci95"], "wins": g["wins"], "per_seed": g["per_seed"]}
        fem_sign = np.sign(entry["fem"]["per_seed"])
        for k in ("transport", "quasi_static"):
            entry[k]["same_sign_as_fem"] = int(np.sum(np.sign(entry[k]["per_seed"]) == fem_sign))
        summary["gains"][f"{a} vs {b}"] = entry
    return {"seeds": seeds, "returns": returns, "summary": summary}


def _burst(env, actions) -> float:
    """Steps per CPU second over the actions; resets at episode ends (not counted)."""
    cpu, c0 = 0.0, time.process_time()
    for a in actions:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            cpu += time.process_time() - c0
            env.reset()
            c0 = time.process_time()
    return len(actions) / (cpu + time.process_time() - c0)


def phase_speed(rounds: int = 5, burst: int = 3000) -> dict:
    variants = {"Pendulum-v1": ("Pendulum-v1", {})}
    for env_id in SUPPORT_IDS:
        variants[f"{env_id} (8 substeps, quasi-static)"] = (env_id, {})
        variants[f"{env_id} (1 substep, transport)"] = (env_id, TRANSPORT)
    envs = {name: gym.make(env_id, **kw) for name, (env_id, kw) in variants.items()}
    actions = {}
    for name, env in envs.items():
        env.reset(seed=0)
        env.action_space.seed(0)
        actions[name] = [env.action_space.sample() for _ in range(burst)]
        _burst(env, actions[name][:400])  # warm up (the -v1 plants are built on first use)
    rates: dict[str, list[float]] = {name: [] for name in envs}
    for _ in range(rounds):
        for name, env in envs.items():
            rates[name].append(_burst(env, actions[name]))
    pend = np.array(rates["Pendulum-v1"])
    single = {
        name: {
            "steps_per_s_cpu_median": float(np.median(r)),
            "ratio_to_pendulum": float(np.median(np.array(r) / pend)),
        }
        for name, r in rates.items()
    }
    vector = {}
    for name, (env_id, kw) in variants.items():
        if env_id == "Pendulum-v1":
            continue
        for n_envs in (256, 1024):
            vec = gym.make_vec(env_id, num_envs=n_envs, **kw)
            vec.reset(seed=0)
            steps = vec.unwrapped.batch.cfg.n_steps
            rng = np.random.default_rng(0)
            acts = [rng.uniform(-1, 1, (n_envs, 1)).astype(np.float32) for _ in range(steps)]
            for k in range(steps + 2):  # warm-up: one episode and its autoreset
                vec.step(acts[k % steps])
            best = 0.0
            for _ in range(2):
                c0 = time.process_time()
                for a in acts:
                    vec.step(a)
                best = max(best, n_envs * steps / (time.process_time() - c0))
            vector[f"{name} x{n_envs}"] = best
            vec.close()
            print(f"{name} x{n_envs}: {best:,.0f} env-steps/s", flush=True)
    return {"single": single, "vector_env_steps_per_s_cpu": vector}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--phase", choices=("replay", "speed"), required=True)
    args = ap.parse_args()
    data = json.loads(OUT.read_text()) if OUT.exists() else {}
    t0 = time.perf_counter()
    result = phase_replay() if args.phase == "replay" else phase_speed()
    result["command"] = "python benchmarks/support_transport.py " + " ".join(sys.argv[1:])
    result["wall_s"] = time.perf_counter() - t0
    data[args.phase] = result
    OUT.write_text(json.dumps(data, indent=1) + "\n")
    if args.phase == "replay":
        print(json.dumps(result["summary"]["mean_return"], indent=1))
        for k, v in result["summary"]["gains"].items():
            print(k, {m: (round(100 * e["mean"], 1), e.get("same_sign_as_fem")) for m, e in v.items()})
    else:
        print(json.dumps(result["single"], indent=1))


if __name__ == "__main__":
    main()
