"""Headroom of the -v1 tier: the oracle against best-fixed and the paper's baseline, in the env and on
the continuous FEM with each episode's true parameters; and the ladder of the drive's acceleration.

The references know the episode and its true plant (they plan on the env's own batch from its
state), so latency and the instruments do not bind them: this is what a controller on -v1 could
reach at most (the oracle), and the bar it must clear (best-fixed: the best constant x0 of the same
episode, chosen knowing it).

Phases (raw output in ``benchmarks/results/v1_tier/``, gzipped JSON: per seed and policy the
return, the commands and the achieved x0; the FEM phase adds the FEM's return):

    python benchmarks/v1_headroom.py --phase env --env beam_env/SlidingMassVibration-v1 --seeds 100-139
    python benchmarks/v1_headroom.py --phase fem --env beam_env/SlidingMassVibration-v1
    python benchmarks/v1_headroom.py --phase ladder --env beam_env/SlidingMassVibration-v1 --seeds 100-102
    python benchmarks/v1_headroom.py --phase agents --env beam_env/SlidingMassVibration-v1 --agents es,ppo,sac
    python benchmarks/v1_headroom.py --phase table

``--phase agents`` records agents and controllers (registered names or paths; each on the env
keywords it was made with, the same episodes and plants) beside the references, in
``{name}_env.agents.json.gz``;
the fem phase then replays them too, and the table compares them with best-fixed, the baseline and
the oracle (its share of the oracle's gain).

``--phase ladder`` runs the oracle (``--budget``, default the tier's) and best-fixed with only
``actuator_accel`` changed (5, 20, 50, 100 m/s^2 and unlimited). ``--phase table`` writes
``benchmarks/results/v1_tier.md`` and ``v1_tier.json``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import vibration_tier as vt  # the -v0 tier study (a sibling script): its policies, FEM replay, statistics

import beam_env
from beam_agents.evaluation.episodes import run_episode

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results" / "v1_tier"
POLICIES = ("best-fixed", "baseline", "oracle")
LADDER = (5.0, 20.0, 50.0, 100.0, math.inf)


def record(env: gym.Env, policy, seed: int) -> dict:
    """One episode: its return, the applied commands and the achieved x0 (m), and its true plant."""
    t0 = time.perf_counter()
    ep = run_episode(env, policy, seed)
    info = env.unwrapped.batch.info(0)
    return {
        "return": ep["return"],
        "x0": [round(float(v), 12) for v in ep["x0"]],
        "command": [float(v) for v in ep["x0_command"][1:]],
        "wall_s": round(time.perf_counter() - t0, 2),
        "plant": {
            k: info.get(k) for k in ("tip_mass", "tip_mass_nominal", "flexural_rigidity", "damping_ratio")
        },
    }


def actuator_path(inner, rec: dict) -> tuple[np.ndarray, np.ndarray]:
    """(times, positions) at the substep boundaries of the path the env's drive took (speed and
    acceleration limited), recomputed with the env's own actuator from the recorded commands."""
    cfg = inner.config
    actuate = inner.batch.actuator.move_one
    x, v = rec["x0"][0], 0.0
    xs = [x]
    for k, cmd in enumerate(rec["command"]):
        for _ in range(cfg.n_substeps):
            x, v = actuate(x, v, cmd)
            xs.append(x)
        if abs(x - rec["x0"][k + 1]) > 1e-9:
            raise ValueError(
                f"step {k}: the recomputed drive path ends at {x}, the env at {rec['x0'][k + 1]}"
            )
    return np.arange(len(xs)) * cfg.h, np.array(xs)


def fem_return(inner, rec: dict) -> float:
    """The recorded episode replayed on the FEM with the episode's true parameters (the env just
    reset to its seed), scored as the env scores it."""
    from beam_env.physics.reference.fem_replay import replay_on_fem

    cfg = inner.config
    times, knots = actuator_path(inner, rec)
    block = cfg.kind == "mass"
    rep = replay_on_fem(
        inner.params,  # the true plant: EI, damping ratio and payload of the episode
        cfg.kind,
        inner.episode.arm,
        times,
        knots,
        t_out=np.arange(cfg.n_steps + 1) * cfg.dt,
        coriolis=block,
        moving_mass=block,
    )
    return -rep.objectives(cfg.y_ref)["vibration"]


def env_records(name: str) -> dict:
    """The env phase's records of an id: ``{name}_env.json.gz`` and its parts (``--part``) merged."""
    merged: dict = {}
    for path in sorted(OUT.glob(f"{name}_env*.json.gz")):
        data = vt.load_raw(path)
        if not merged:
            merged = {**data, "seeds": {}}
        for seed, row in data["seeds"].items():
            merged["seeds"].setdefault(seed, {}).update(row)
    return merged


def phase_agents(env_id: str, seeds: list[int], command: str, agents: list[str]) -> None:
    """Record agents and controllers on the seeds (``{name}_env.agents.json.gz``)."""
    from beam_agents.files.env_kwargs import plain_env_kwargs
    from beam_agents.registry import load_policy

    path = OUT / f"{vt.env_name(env_id)}_env.agents.json.gz"
    data = vt.load_raw(path) or {"command": command, "env": env_id, "seeds": {}}
    for label in agents:
        policy = load_policy(label, env_id)
        kwargs = plain_env_kwargs(dict(getattr(policy, "env_kwargs", {}) or {}))
        env = gym.make(env_id, **kwargs)
        for seed in seeds:
            row = data["seeds"].setdefault(str(seed), {})
            if label in row:
                continue
            row[label] = record(env, policy, seed)
            vt.save_raw(path, data)
            print(f"{vt.env_name(env_id)} seed {seed}: {label} {row[label]['return']:.4g}", flush=True)


def phase_env(env_id: str, seeds: list[int], command: str, budget: str, part: str = "") -> None:
    path = OUT / f"{vt.env_name(env_id)}_env{part}.json.gz"
    data = vt.load_raw(path) or {"command": command, "env": env_id, "budget": vt.BUDGETS[budget], "seeds": {}}
    env = gym.make(env_id)
    policies = {name: vt.make_policy(name, vt.BUDGETS[budget]) for name in POLICIES}
    for seed in seeds:
        if str(seed) in data["seeds"]:
            continue
        row = {name: record(env, p, seed) for name, p in policies.items()}
        data["seeds"][str(seed)] = row
        vt.save_raw(path, data)
        r = {k: v["return"] for k, v in row.items()}
        gain = (r["oracle"] - r["best-fixed"]) / abs(r["best-fixed"])
        print(
            f"{vt.env_name(env_id)} seed {seed}: "
            + ", ".join(f"{k} {v:.4g}" for k, v in r.items())
            + f"; oracle vs best-fixed {100 * gain:+.1f} %",
            flush=True,
        )


def phase_fem(env_id: str, command: str) -> None:
    name = vt.env_name(env_id)
    src = env_records(name)
    path = OUT / f"{name}_fem.json.gz"
    data = vt.load_raw(path) or {"command": command, "env": env_id, "seeds": {}}
    env = gym.make(env_id)
    inner = env.unwrapped
    for seed, row in src["seeds"].items():
        out = data["seeds"].get(seed, {})
        todo = [p for p in row if p not in out]
        if not todo:
            continue
        env.reset(seed=int(seed))
        for p in todo:
            out[p] = {"return": fem_return(inner, row[p])}
        data["seeds"][seed] = out
        vt.save_raw(path, data)
        print(
            f"{name} seed {seed} FEM: "
            + ", ".join(f"{p} {out[p]['return']:.4g} (env {row[p]['return']:.4g})" for p in todo),
            flush=True,
        )


def phase_ladder(env_id: str, seeds: list[int], command: str, budget: str) -> None:
    path = OUT / f"{vt.env_name(env_id)}_ladder.json.gz"
    data = vt.load_raw(path) or {"command": command, "env": env_id, "budget": vt.BUDGETS[budget], "rows": {}}
    for accel in LADDER:
        key = "inf" if math.isinf(accel) else f"{accel:g}"
        row = data["rows"].setdefault(key, {})
        env = gym.make(env_id, actuator_accel=accel)
        for seed in seeds:
            if str(seed) in row:
                continue
            bf = record(env, vt.make_policy("best-fixed"), seed)["return"]
            orc = record(env, vt.make_policy("oracle", vt.BUDGETS[budget]), seed)["return"]
            row[str(seed)] = {"best-fixed": bf, "oracle": orc}
            vt.save_raw(path, data)
            print(
                f"{vt.env_name(env_id)} accel {key} seed {seed}: "
                f"oracle vs best-fixed {100 * (orc - bf) / abs(bf):+.1f} %",
                flush=True,
            )


def _cells(env_r: dict, fem_r: dict, fem_seeds: list, a: str, b: str, entry: dict) -> list[str]:
    """The table cells of ``a`` vs ``b``, env and FEM (``-`` without FEM seeds); the gains go in ``entry``."""
    ge = vt.gains(env_r, a, b)
    entry["env"][f"{a} vs {b}"] = ge
    cells = [
        f"{100 * ge['mean']:+.1f} % [{100 * ge['ci95'][0]:+.1f}, {100 * ge['ci95'][1]:+.1f}]",
        f"{ge['wins']}/{ge['n']}",
    ]
    if not fem_seeds:
        return [*cells, "-", "-", "-"]
    gf = vt.gains(fem_r, a, b)
    entry["fem"][f"{a} vs {b}"] = gf
    agree = sum(np.sign(ge["per_seed"][s]) == np.sign(gf["per_seed"][s]) for s in fem_seeds)
    return [
        *cells,
        f"{100 * gf['mean']:+.1f} % [{100 * gf['ci95'][0]:+.1f}, {100 * gf['ci95'][1]:+.1f}]",
        f"{gf['wins']}/{gf['n']}",
        f"{agree}/{len(fem_seeds)}",
    ]


def _agent_rows(
    name: str, env_data: dict, fem: dict, seeds: list, agents: list[str], entry: dict
) -> list[str]:
    """The agents and controllers' table: against best-fixed, the baseline and the oracle, env and FEM."""
    lines = [
        "",
        f"### {name}: agents and controllers that act on the observation "
        "(each on its own env keywords; the same episodes and plants)",
        "",
        "| comparison | env: mean [95 %] | seeds won | FEM: mean [95 %] | seeds won | sign env = FEM "
        "| share of the oracle's gain |",
        "|---|---|---|---|---|---|---|",
    ]
    for agent in agents:
        have = [s for s in seeds if agent in env_data["seeds"][s]]
        pols = (*POLICIES, agent)
        env_r = {s: {p: env_data["seeds"][s][p]["return"] for p in pols} for s in have}
        on_fem = [s for s in have if all(p in fem.get("seeds", {}).get(s, {}) for p in pols)]
        fem_r = {s: {p: fem["seeds"][s][p]["return"] for p in pols} for s in on_fem}
        oracle_gain = vt.gains(env_r, "oracle", "best-fixed")["mean"]
        for b in ("best-fixed", "baseline", "oracle"):
            cells = _cells(env_r, fem_r, on_fem, agent, b, entry)
            share = entry["env"][f"{agent} vs {b}"]["mean"] / oracle_gain
            cells.append(f"{share:.2f}" if b == "best-fixed" else "")
            lines.append(f"| {agent} vs {b} | " + " | ".join(cells) + " |")
    return lines


def phase_table(command: str) -> None:
    summary: dict = {"command": command, "envs": {}}
    lines = [
        "# Headroom of the -v1 tier",
        "",
        "Per-seed relative gains `(R_a - R_b) / |R_b|` on held-out seeds, with the 95 % Student-t",
        "interval of the mean and the seeds won. The references know the episode and its true plant;",
        "the FEM column replays the same x0(t) on the continuous FEM with the episode's true EI,",
        "damping ratio and payload. Raw output: `benchmarks/results/v1_tier/`.",
        "",
        f"Command: `{command}` (after the env, fem and ladder phases named in its docstring).",
        "",
    ]
    for env_id in beam_env.V1_ENV_IDS:
        name = vt.env_name(env_id)
        env_data = env_records(name)
        if env_data:
            fem = vt.load_raw(OUT / f"{name}_fem.json.gz")
            seeds = sorted(env_data["seeds"], key=int)
            env_r = {s: {p: env_data["seeds"][s][p]["return"] for p in POLICIES} for s in seeds}
            fem_seeds = [
                s for s in seeds if s in fem.get("seeds", {}) and all(p in fem["seeds"][s] for p in POLICIES)
            ]
            fem_r = {s: {p: fem["seeds"][s][p]["return"] for p in POLICIES} for s in fem_seeds}
            entry: dict = {"seeds": [int(s) for s in seeds], "env": {}, "fem": {}}
            lines += [
                f"## {name} (seeds {seeds[0]}-{seeds[-1]}, {len(seeds)} seeds; FEM on {len(fem_seeds)})",
                "",
                "| comparison | env: mean [95 %] | seeds won | FEM: mean [95 %] | seeds won "
                "| sign env = FEM |",
                "|---|---|---|---|---|---|",
            ]
            for a, b in (("oracle", "best-fixed"), ("oracle", "baseline"), ("best-fixed", "baseline")):
                cells = _cells(env_r, fem_r, fem_seeds, a, b, entry)
                lines.append(f"| {a} vs {b} | " + " | ".join(cells) + " |")
            if fem_seeds:
                dev = [abs(env_r[s][p] - fem_r[s][p]) / abs(fem_r[s][p]) for s in fem_seeds for p in POLICIES]
                entry["env_vs_fem_max"] = max(dev)
                lines += [
                    "",
                    f"Env against FEM, every policy and seed: mean |relative difference| "
                    f"{100 * float(np.mean(dev)):.2f} %, at most {100 * max(dev):.2f} %.",
                ]
            agents = sorted({p for s in seeds for p in env_data["seeds"][s]} - set(POLICIES))
            if agents:
                lines += _agent_rows(name, env_data, fem, seeds, agents, entry)
            lines.append("")
            summary["envs"][name] = entry
        ladder = vt.load_raw(OUT / f"{name}_ladder.json.gz")
        if ladder:
            lines += [
                f"### {name}: the drive's acceleration (only `actuator_accel` changed; budget "
                f"{ladder['budget']})",
                "",
                "| actuator_accel (m/s^2) | seeds | oracle vs best-fixed: mean | range | seeds won |",
                "|---|---|---|---|---|",
            ]
            summary.setdefault("ladder", {})[name] = {}
            for key, row in ladder["rows"].items():
                if not row:
                    continue
                g = [(v["oracle"] - v["best-fixed"]) / abs(v["best-fixed"]) for v in row.values()]
                summary["ladder"][name][key] = {"per_seed": dict(zip(row, g, strict=True))}
                lines.append(
                    f"| {key} | {', '.join(row)} | {100 * np.mean(g):+.1f} % | {100 * min(g):+.1f} to "
                    f"{100 * max(g):+.1f} % | {sum(x > 0 for x in g)}/{len(g)} |"
                )
            lines.append("")
    (ROOT / "benchmarks" / "results" / "v1_tier.md").write_text("\n".join(lines) + "\n")
    (ROOT / "benchmarks" / "results" / "v1_tier.json").write_text(json.dumps(summary, indent=1) + "\n")
    print("\n".join(lines))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--phase", choices=("env", "agents", "fem", "ladder", "table"), required=True)
    ap.add_argument("--agents", default="es", help="agents phase: comma-separated names or paths")
    ap.add_argument("--env", action="append", help="a -v1 id (repeat for both; default both)")
    ap.add_argument("--seeds", default="100-139")
    ap.add_argument("--budget", default="tier", choices=sorted(vt.BUDGETS))
    ap.add_argument("--part", default="", help="env phase: write {name}_env{part}.json.gz (parallel runs)")
    args = ap.parse_args()
    command = "python benchmarks/v1_headroom.py " + " ".join(sys.argv[1:])
    if args.phase == "table":
        phase_table(command)
        return
    for env_id in args.env or list(beam_env.V1_ENV_IDS):
        if args.phase == "env":
            phase_env(env_id, vt.parse_seeds(args.seeds), command, args.budget, args.part)
        elif args.phase == "agents":
            phase_agents(env_id, vt.parse_seeds(args.seeds), command, args.agents.split(","))
        elif args.phase == "fem":
            phase_fem(env_id, command)
        else:
            phase_ladder(env_id, vt.parse_seeds(args.seeds), command, args.budget)


if __name__ == "__main__":
    main()
