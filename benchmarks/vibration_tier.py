"""The vibration tier's study: headroom on the tier's default envs, in the env and on the continuous FEM.

Phases (each writes its raw output under ``benchmarks/results/vibration_tier/``):

* ``--phase env``: on each tier id and seed, run ``fixed``, ``best-fixed``, ``baseline`` (the paper's
  stepwise optimizer on the vibration objective, per step) and ``oracle`` (CEM over x0(t) with
  :data:`beam_agents.references.oracle.VIBRATION_BUDGET`), and record each step's x0 command and achieved
  x0, the return, and the sums of the squared tip deflection and vibration (``{EnvName}_env.json.gz``;
  resumable, seed by seed). The tip traces are not kept (50 MB of JSON): replaying the commands on
  the env at the seed gives them again, bit for bit on the machine that recorded them.
* ``--phase agents``: the same records for learned agents (``--agents ppo,sac``: shipped names or
  model paths; ``{EnvName}_agents.json.gz``); ``--phase agents-fem`` replays them on the FEM
  (``{EnvName}_agents_fem.json.gz``), and the table compares them with best-fixed, the baseline and the
  oracle on the seeds both phases recorded.
* ``--phase budget``: the oracle's gain over best-fixed for growing budgets on a few seeds
  (``{EnvName}_budget.json.gz``): is the search converged?
* ``--phase fem``: replay every recorded x0(t) on the continuous FEM
  (:func:`beam_env.physics.reference.fem_replay.replay_on_fem`: Newmark, Coriolis and moving-mass terms where
  they apply, the path the env's actuator took) and score it with the same objective
  (``{EnvName}_fem.json.gz``).
* ``--phase shares``: the quasi-static share of the tip return, ``1 - sum(y_vib^2) / sum(y_tip^2)``
  for the fixed and best-fixed policies (best-fixed searched on the tip objective), on every candidate
  of the headroom study and on the tier's scenarios (``shares.json.gz``): how much of what the -v0 envs
  score is the sag, not vibration.
* ``--phase scenarios``: the tier's other scenarios (trapezoidal/S-curve profiles, pick and release)
  with the fixed policy, env against FEM on 6 seeds each (``scenarios_fem.json.gz``).
* ``--phase table``: per-seed relative gains ``(R_a - R_b) / |R_b|`` with 95 % intervals (Student t,
  and a bootstrap of the median), win counts, env vs FEM, written to
  ``benchmarks/results/vibration_tier.md`` and ``vibration_tier.json``.

    python benchmarks/vibration_tier.py --phase env --seeds 100-139
    python benchmarks/vibration_tier.py --phase fem
    python benchmarks/vibration_tier.py --phase budget --seeds 20000-20007
    python benchmarks/vibration_tier.py --phase shares
    python benchmarks/vibration_tier.py --phase table
"""

from __future__ import annotations

import argparse
import gzip
import json
import math
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import beam_env
from beam_agents import BestFixedPolicy, CEMOracle, FixedPolicy, StepwiseOptimizer
from beam_agents.evaluation.episodes import relative_gains, run_episode
from beam_agents.references.oracle import VIBRATION_BUDGET
from beam_env.physics import PhysicsOptions

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results" / "vibration_tier"
POLICIES = ("fixed", "best-fixed", "baseline", "oracle")
COMPARISONS = (("oracle", "best-fixed"), ("oracle", "baseline"), ("baseline", "best-fixed"))
ENV_VARIANTS = {
    "transport1": {"n_substeps": 1, "options": PhysicsOptions(moving_support=True)},
    "transport2": {"n_substeps": 2, "options": PhysicsOptions(moving_support=True)},
}
"""``--variant``: the support tier with the moving support's transport step (``moving_support``) and
one or two substeps instead of 8; its raw files are ``{variant}_{EnvName}_*.json.gz``."""


def env_name(env_id: str) -> str:
    return env_id.split("/")[-1]


def parse_seeds(text: str) -> list[int]:
    out: list[int] = []
    for part in text.split(","):
        a, _, b = part.partition("-")
        out.extend(range(int(a), int(b) + 1) if b else [int(a)])
    return out


def make_policy(name: str, budget: dict | None = None):
    if name == "fixed":
        return FixedPolicy()
    if name == "best-fixed":
        return BestFixedPolicy()
    if name == "baseline":
        return StepwiseOptimizer()
    return CEMOracle(**(VIBRATION_BUDGET if budget is None else budget))


def tip_sums(tip: np.ndarray, tip_static: np.ndarray) -> dict:
    """The sums the quasi-static share is made of, over the steps' ends (the reset's value left
    out): ``sum_vib2 = sum (y_tip - y_qs)^2`` and ``sum_tip2 = sum y_tip^2``, m^2."""
    tip, qs = np.asarray(tip)[1:], np.asarray(tip_static)[1:]
    return {"sum_vib2": float(((tip - qs) ** 2).sum()), "sum_tip2": float((tip**2).sum())}


def run_recorded(env: gym.Env, policy, seed: int) -> dict:
    """One episode: every step's command and achieved x0 (m), the return, and the tip's sums
    (:func:`tip_sums`). The tip traces themselves are not kept: replaying the commands on the env
    (its seed) gives them again."""
    t0 = time.perf_counter()  # the planners plan at the reset: timed with the episode
    ep = run_episode(env, policy, seed)
    return {
        "x0": ep["x0"].tolist(),
        "command": ep["x0_command"][1:].tolist(),  # the commands of the steps (not the reset's)
        **tip_sums(ep["tip"], ep["tip_static"]),
        "return": ep["return"],
        "wall_s": time.perf_counter() - t0,
        "tip_mass": ep["tip_mass"],
    }


def load_raw(path: Path) -> dict:
    """A raw file (gzipped JSON), {} if there is none yet."""
    if not path.exists():
        return {}
    with gzip.open(path, "rt") as f:
        return json.load(f)


def save_raw(path: Path, data: dict) -> None:
    """Write a raw file as gzipped JSON, atomically (a run stopped midway keeps the last whole file)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    with gzip.open(tmp, "wt") as f:
        json.dump(data, f, separators=(",", ":"))
    tmp.replace(path)


BUDGETS = {
    "21x30": {"n_knots": 21, "population": 96, "iterations": 30},
    "+81x60": {"n_knots": 21, "population": 96, "iterations": 30, "refinements": ((81, 60),)},
    "tier": VIBRATION_BUDGET,
    "tier x2": {"n_knots": 21, "population": 96, "iterations": 60, "refinements": ((81, 120), (301, 300))},
}


def env_records(name: str, prefix: str = "") -> dict:
    """The env phase's records of a tier id (or a variant's, ``prefix``): ``{prefix}{name}_env*.json.gz``
    and its parts (``--part``) merged."""
    merged: dict = {}
    for path in sorted(OUT.glob(f"{prefix}{name}_env*.json.gz")):
        data = load_raw(path)
        if not merged:
            merged = {**data, "seeds": {}}
        merged["seeds"].update(data["seeds"])
    return merged


def phase_env(
    env_id: str, seeds: list[int], command: str, part: str = "", budget: str = "tier", variant: str = ""
) -> None:
    prefix = f"{variant}_" if variant else ""
    path = OUT / f"{prefix}{env_name(env_id)}_env{part}.json.gz"
    data = load_raw(path) or {"command": command, "env": env_id, "budget": BUDGETS[budget], "seeds": {}}
    if variant:
        data["variant"] = variant
    env = gym.make(env_id, **ENV_VARIANTS.get(variant, {}))
    policies = {name: make_policy(name, BUDGETS[budget]) for name in POLICIES}
    for seed in seeds:
        if str(seed) in data["seeds"]:
            continue
        row = {name: run_recorded(env, p, seed) for name, p in policies.items()}
        data["seeds"][str(seed)] = row
        save_raw(path, data)
        r = {k: v["return"] for k, v in row.items()}
        gain = (r["oracle"] - r["best-fixed"]) / abs(r["best-fixed"])
        print(
            f"{env_name(env_id)} seed {seed}: "
            + ", ".join(f"{k} {v:.4g}" for k, v in r.items())
            + f"; oracle vs best-fixed {100 * gain:+.1f} %",
            flush=True,
        )


def phase_agents(env_id: str, seeds: list[int], command: str, names: list[str]) -> None:
    """Record learned agents' episodes (``{EnvName}_agents.json.gz``), as the env phase records the others.

    ``names`` are what ``evaluate.py --policies`` takes: a shipped agent (``ppo``, ``sac``) or a model
    path; each is recorded under its name, with its repr and the env settings it was trained with.
    """
    from beam_agents.evaluation.envs import agent_env
    from beam_agents.registry import load_policy

    path = OUT / f"{env_name(env_id)}_agents.json.gz"
    data = load_raw(path) or {"command": command, "env": env_id, "agents": {}, "seeds": {}}
    policies = {n: load_policy(n, env_id) for n in names}
    envs = {}  # each agent on the env it was trained on (observation settings such as observe_modes)
    for n, p in policies.items():
        trained = dict(getattr(p, "env_kwargs", None) or {})
        envs[n] = agent_env(env_id, n, trained, {})
        data["agents"][n] = {"policy": repr(p), "env_kwargs": trained}
    for seed in seeds:
        row = data["seeds"].setdefault(str(seed), {})
        todo = [n for n in policies if n not in row]
        if not todo:
            continue
        for n in todo:
            row[n] = run_recorded(envs[n], policies[n], seed)
        save_raw(path, data)
        print(
            f"{env_name(env_id)} seed {seed}: " + ", ".join(f"{n} {row[n]['return']:.4g}" for n in todo),
            flush=True,
        )


def phase_budget(env_id: str, seeds: list[int], command: str) -> None:
    path = OUT / f"{env_name(env_id)}_budget.json.gz"
    data = load_raw(path) or {
        "command": command,
        "env": env_id,
        "budgets": {k: {**v} for k, v in BUDGETS.items()},
        "seeds": {},
    }
    env = gym.make(env_id)
    for seed in seeds:
        if str(seed) in data["seeds"]:
            continue
        bf = run_recorded(env, BestFixedPolicy(), seed)["return"]
        row = {"best-fixed": bf}
        for name, budget in BUDGETS.items():
            oracle = CEMOracle(**budget)
            t0 = time.perf_counter()
            r = run_recorded(env, oracle, seed)["return"]
            row[name] = {
                "return": r,
                "gain": (r - bf) / abs(bf),
                "rollouts": oracle.rollouts,
                "wall_s": time.perf_counter() - t0,
            }
        data["seeds"][str(seed)] = row
        save_raw(path, data)
        print(
            f"{env_name(env_id)} seed {seed}: "
            + ", ".join(f"{k} {100 * v['gain']:+.1f} %" for k, v in row.items() if isinstance(v, dict)),
            flush=True,
        )


def phase_shares(command: str) -> None:
    import headroom  # registers the headroom study's candidate scenarios

    cands = {name: dict(spec) for name, spec in headroom.CANDIDATES.items()}
    seeds = list(range(100, 120))
    for env_id in beam_env.VIBRATION_ENV_IDS:
        for sc in ("fast-indexing", "fast-indexing-trapezoidal", "pick-and-release"):
            cands[f"{env_name(env_id)}:{sc}"] = dict(env=env_id, scenario=sc, seeds=seeds)
    path = OUT / "shares.json.gz"
    data = load_raw(path) or {"command": command, "candidates": {}}
    for name, spec in cands.items():
        if name in data["candidates"]:
            continue
        env = gym.make(spec["env"], scenario=spec["scenario"], objective="tip", **spec.get("kwargs", {}))
        row = {}
        for pol in ("fixed", "best-fixed"):
            sums = np.zeros(2)
            for seed in spec.get("seeds", seeds):
                rec = run_recorded(env, make_policy(pol), seed)
                sums += [rec["sum_vib2"], rec["sum_tip2"]]
            row[pol] = float(1.0 - sums[0] / sums[1])
        data["candidates"][name] = {
            "env": spec["env"],
            "scenario": spec["scenario"],
            "seeds": len(spec.get("seeds", seeds)),
            "quasi_static_share": row,
        }
        save_raw(path, data)
        print(
            f"{name}: quasi-static share fixed {100 * row['fixed']:.2f} %, best-fixed "
            f"{100 * row['best-fixed']:.2f} %",
            flush=True,
        )


def actuator_path(cfg, rec: dict) -> tuple[np.ndarray, np.ndarray]:
    """(times, positions) of the path the env's speed-limited actuator took, at its substep boundaries.

    The env's actuator moves at constant speed inside each substep (``Actuator.path``):
    from the recorded start of each step and its command the substep boundaries follow exactly.
    """
    if math.isfinite(cfg.actuator_accel):
        raise ValueError("the replay reconstructs the speed-limited actuator only (actuator_accel = inf)")
    ns, h = cfg.n_substeps, cfg.h
    reach = cfg.actuator_speed * h
    xs = [rec["x0"][0]]
    for k, cmd in enumerate(rec["command"]):
        x = rec["x0"][k]
        for _ in range(ns):
            e = cmd - x
            x = cmd if abs(e) <= reach else x + min(max(e, -reach), reach)
            xs.append(x)
        if abs(x - rec["x0"][k + 1]) > 1e-12:
            raise ValueError(
                f"step {k}: the reconstructed actuator path ends at {x}, the env at {rec['x0'][k + 1]}"
            )
    return np.arange(len(xs)) * h, np.array(xs)


def fem_replay(inner, rec: dict, **fem_kwargs):
    """(FemReplay, return) of a recorded episode on the FEM, the env ``inner`` just reset to its seed.

    The replay follows the actuator's substep path, with the block's Coriolis and moving-mass terms
    (the physics the FEM checks the env against) and the episode's payload events; the return is
    minus the vibration objective at the step ends, as the env's.
    """
    from beam_env.physics.reference.fem_replay import replay_on_fem

    cfg = inner.config
    times, knots = actuator_path(cfg, rec)
    block = cfg.kind == "mass"
    rep = replay_on_fem(
        inner.params,
        cfg.kind,
        inner.episode.arm,
        times,
        knots,
        t_out=np.arange(cfg.n_steps + 1) * cfg.dt,
        coriolis=block,
        moving_mass=block,
        payload_events=[(t, inner.batch.payloads[g]) for t, g in inner.episode.payload_events],
        **fem_kwargs,
    )
    return rep, -rep.objectives(cfg.y_ref)["vibration"]


def phase_scenarios(command: str) -> None:
    """The tier's other scenarios on the FEM: the fixed policy's return in the env and on the FEM."""
    data: dict = {"command": command, "policy": "fixed", "rows": {}}
    for env_id in beam_env.VIBRATION_ENV_IDS:
        for sc in ("fast-indexing-trapezoidal", "pick-and-release"):
            env = gym.make(env_id, scenario=sc)
            inner = env.unwrapped
            rows = {}
            for seed in range(100, 106):
                rec = run_recorded(env, make_policy("fixed"), seed)
                env.reset(seed=seed)
                _, fem = fem_replay(inner, rec)
                rows[str(seed)] = {
                    "env": rec["return"],
                    "fem": fem,
                    "env_vs_fem": (rec["return"] - fem) / abs(fem),
                }
            data["rows"][f"{env_name(env_id)}:{sc}"] = rows
            worst = max(abs(r["env_vs_fem"]) for r in rows.values())
            print(f"{env_name(env_id)} {sc}: env vs FEM at most {100 * worst:.1f} % over 6 seeds", flush=True)
    save_raw(OUT / "scenarios_fem.json.gz", data)


def phase_fem(
    env_id: str, command: str, fem_kwargs: dict, prefix: str = "", agents: bool = False, variant: str = ""
) -> None:
    """Replay the env phase's records (or, with ``agents``, the agents phase's) on the FEM (a
    ``variant``'s records on its env's actuator path)."""
    if variant:
        prefix = f"{variant}_"
    name = env_name(env_id)
    if agents:
        src, path = load_raw(OUT / f"{name}_agents.json.gz"), OUT / f"{name}_agents_fem.json.gz"
    else:
        src = env_records(name, prefix)
        path = OUT / f"{prefix}{name}_fem.json.gz"
    data = load_raw(path) or {"command": command, "env": env_id, "fem": fem_kwargs, "seeds": {}}
    env = gym.make(env_id, **ENV_VARIANTS.get(variant, {}))
    inner = env.unwrapped
    for seed, row in src["seeds"].items():
        out = data["seeds"].get(seed, {})
        todo = [policy for policy in row if policy not in out]  # a policy added later is replayed too
        if not todo:
            continue
        env.reset(seed=int(seed))
        for policy in todo:
            rec = row[policy]
            t0 = time.perf_counter()
            rep, fem_return = fem_replay(inner, rec, **fem_kwargs)
            out[policy] = {
                "return": fem_return,
                "wall_s": time.perf_counter() - t0,
                **tip_sums(rep.tip, rep.tip_static),
            }
        data["seeds"][seed] = out
        save_raw(path, data)
        print(
            f"{env_name(env_id)} seed {seed} FEM: "
            + ", ".join(f"{k} {out[k]['return']:.4g} (env {row[k]['return']:.4g})" for k in todo),
            flush=True,
        )


# ---------------------------------------------------------------------- statistics
def median_interval(values: np.ndarray, n_boot: int = 10000, seed: int = 0) -> tuple[float, float, float]:
    v = np.asarray(values, dtype=float)
    rng = np.random.default_rng(seed)
    boots = np.median(rng.choice(v, size=(n_boot, v.size), replace=True), axis=1)
    return float(np.median(v)), float(np.quantile(boots, 0.025)), float(np.quantile(boots, 0.975))


def gains(returns: dict[str, dict[str, float]], a: str, b: str) -> dict:
    seeds = sorted(returns, key=int)
    ra = np.array([returns[s][a] for s in seeds])
    rb = np.array([returns[s][b] for s in seeds])
    g = relative_gains(ra, rb)
    med, mlo, mhi = median_interval(np.array(g["per_seed"]))
    return {
        "n": g["n"],
        "mean": g["mean"],
        "ci95": g["ci95"],
        "median": med,
        "median_ci95": [mlo, mhi],
        "wins": g["wins"],
        "per_seed": dict(zip(seeds, g["per_seed"], strict=True)),
    }


VARIANTS = (
    ("SlidingMassVibration-v0", "", "the tier's settings (Coriolis and moving-mass terms, fast path)"),
    (
        "SlidingMassVibration-v0",
        "nomm_",
        "evidence: the env without the moving-mass terms (the FEM has them)",
    ),
    ("MovableSupportVibration-v0", "", "the tier's settings (n_substeps=8); oracle budget 21x30 + 81x60"),
    ("MovableSupportVibration-v0", "ns1_", "evidence: one substep per step"),
    ("MovableSupportVibration-v0", "fullbudget_", "the tier's settings with the tier's full oracle budget"),
    (
        "MovableSupportVibration-v0",
        "transport1_",
        "one substep with the moving support's transport step (moving_support); the tier's full "
        "oracle budget",
    ),
)


def summarize(
    env_data: dict,
    fem_data: dict,
    policies: tuple[str, ...] = POLICIES,
    comparisons: tuple[tuple[str, str], ...] = COMPARISONS,
) -> dict:
    """Mean returns env / FEM, quasi-static shares and per-seed gains of one set of records."""
    env_r = {s: {p: row[p]["return"] for p in row} for s, row in env_data["seeds"].items()}
    fem_r = {s: {p: row[p]["return"] for p in row} for s, row in fem_data.get("seeds", {}).items()}
    both = sorted(set(env_r) & set(fem_r), key=int)
    entry: dict = {"seeds": sorted(env_r, key=int), "fem_seeds": both, "mean_return": {}, "gains": {}}
    for p in policies:
        entry["mean_return"][p] = {"env": float(np.mean([env_r[s][p] for s in env_r]))}
        if both:
            fe = float(np.mean([fem_r[s][p] for s in both]))
            en = float(np.mean([env_r[s][p] for s in both]))
            entry["mean_return"][p].update(
                {"fem": fe, "env_on_fem_seeds": en, "env_vs_fem": (en - fe) / abs(fe)}
            )
    # quasi-static share of the tip return, per policy: 1 - sum(y_vib^2) / sum(y_tip^2) over all seeds
    shares = {}
    for p in policies:
        vib2 = sum(env_data["seeds"][s][p]["sum_vib2"] for s in env_r)
        tip2 = sum(env_data["seeds"][s][p]["sum_tip2"] for s in env_r)
        shares[p] = float(1.0 - vib2 / tip2)
    entry["quasi_static_share"] = shares
    for a, b in comparisons:
        key = f"{a} vs {b}"
        entry["gains"][key] = {"env": gains(env_r, a, b)}
        if both:
            entry["gains"][key]["fem"] = gains({s: fem_r[s] for s in both}, a, b)
            sign_env = np.sign([env_r[s][a] - env_r[s][b] for s in both])
            sign_fem = np.sign([fem_r[s][a] - fem_r[s][b] for s in both])
            entry["gains"][key]["same_sign"] = int((sign_env == sign_fem).sum())
    return entry


def agents_entry(name: str) -> dict | None:
    """The agents' records of a tier id beside the env phase's, on the seeds both have, summarized.

    Adds, per agent, ``oracle_share``: its mean per-seed gain over best-fixed over the oracle's (env
    and FEM), the fraction of the oracle's headroom the agent reaches.
    """
    agents_data = load_raw(OUT / f"{name}_agents.json.gz")
    if not agents_data:
        return None
    base_env, base_fem = env_records(name), load_raw(OUT / f"{name}_fem.json.gz")
    agents_fem = load_raw(OUT / f"{name}_agents_fem.json.gz")
    names = tuple(agents_data["agents"])
    seeds = [
        s for s, row in agents_data["seeds"].items() if s in base_env["seeds"] and set(names) <= set(row)
    ]
    env_data = {"seeds": {s: {**base_env["seeds"][s], **agents_data["seeds"][s]} for s in seeds}}
    fem_seeds = [
        s
        for s in seeds
        if s in base_fem.get("seeds", {}) and set(names) <= set(agents_fem.get("seeds", {}).get(s, {}))
    ]
    fem_data = {"seeds": {s: {**base_fem["seeds"][s], **agents_fem["seeds"][s]} for s in fem_seeds}}
    comparisons = tuple((a, b) for a in names for b in ("best-fixed", "baseline", "oracle")) + (
        ("oracle", "best-fixed"),
    )
    entry = summarize(env_data, fem_data, POLICIES + names, comparisons)
    entry["agents"] = agents_data["agents"]
    entry["oracle_share"] = {}
    for a in names:
        entry["oracle_share"][a] = {
            model: entry["gains"][f"{a} vs best-fixed"][model]["mean"]
            / entry["gains"]["oracle vs best-fixed"][model]["mean"]
            for model in ("env", "fem")
            if model in entry["gains"][f"{a} vs best-fixed"]
        }
    return entry


def entry_lines(title: str, entry: dict) -> list[str]:
    seeds, both = entry["seeds"], entry["fem_seeds"]
    lines = [
        f"### {title}",
        "",
        f"Seeds {seeds[0]}-{seeds[-1]} ({len(seeds)}); replayed on the FEM: {len(both)} of them.",
        "",
        "| policy | mean return, env (all seeds) | env (FEM seeds) | FEM | env vs FEM "
        "| quasi-static share of the tip return |",
        "|---|---|---|---|---|---|",
    ]
    for p in entry["mean_return"]:
        m = entry["mean_return"][p]
        env_f = f"{m['env_on_fem_seeds']:.4g}" if "fem" in m else "-"
        fem_txt = f"{m['fem']:.4g}" if "fem" in m else "-"
        dev = f"{100 * m['env_vs_fem']:+.1f} %" if "fem" in m else "-"
        share = 100 * entry["quasi_static_share"][p]
        lines.append(f"| {p} | {m['env']:.4g} | {env_f} | {fem_txt} | {dev} | {share:.1f} % |")
    lines += [
        "",
        "| comparison | model | mean per-seed gain [95 %] | median [95 %] | seeds won | same sign env/FEM |",
        "|---|---|---|---|---|---|",
    ]
    for key, g in entry["gains"].items():
        for model in ("env", "fem"):
            if model not in g:
                continue
            x = g[model]
            same = f"{g['same_sign']}/{len(both)}" if model == "fem" else ""
            lines.append(
                f"| {key} | {model} | {100 * x['mean']:+.1f} % "
                f"[{100 * x['ci95'][0]:+.1f}, {100 * x['ci95'][1]:+.1f}]"
                f" | {100 * x['median']:+.1f} % [{100 * x['median_ci95'][0]:+.1f}, "
                f"{100 * x['median_ci95'][1]:+.1f}] | {x['wins']}/{x['n']} | {same} |"
            )
    for a, share in entry.get("oracle_share", {}).items():
        lines.append("")
        lines.append(
            f"{a}'s mean gain over best-fixed is "
            + " and ".join(f"{100 * v:.0f} % of the oracle's ({m})" for m, v in share.items())
            + "."
        )
    return [*lines, ""]


def phase_table(env_ids: list[str], command: str) -> None:
    summary: dict = {"command": command, "envs": {}, "agents": {}, "budget": {}, "shares": {}}
    lines: list[str] = ["## Headroom", ""]
    for name, prefix, what in VARIANTS:
        env_data = env_records(name, prefix)
        if not env_data:
            continue
        entry = summarize(env_data, load_raw(OUT / f"{prefix}{name}_fem.json.gz"))
        entry["what"] = what
        summary["envs"][f"{prefix}{name}"] = entry
        lines += entry_lines(f"{name}: {what}", entry)
    agent_lines: list[str] = []
    for name in (env_name(e) for e in env_ids):
        entry = agents_entry(name)
        if entry is not None:
            summary["agents"][name] = entry
            agent_lines += entry_lines(f"{name}: agents ({', '.join(entry['agents'])})", entry)
    if agent_lines:
        heading = "## Learned agents and feedback references (oracle-lqr knows the episode)"
        lines += [heading, "", *agent_lines]
    budget_lines = []
    for name in (env_name(e) for e in env_ids):
        data = load_raw(OUT / f"{name}_budget.json.gz")
        if not data:
            continue
        summary["budget"][name] = data
        names = list(data["budgets"])
        budget_lines += [
            f"### {name} (validation seeds {', '.join(data['seeds'])})",
            "",
            "| seed | " + " | ".join(names) + " |",
            "|---|" + "---|" * len(names),
        ]
        for seed, row in data["seeds"].items():
            cells = [
                f"{100 * row[b]['gain']:+.1f} % ({row[b]['rollouts']} rollouts, {row[b]['wall_s']:.0f} s)"
                for b in names
            ]
            budget_lines.append(f"| {seed} | " + " | ".join(cells) + " |")
        budget_lines.append("")
    if budget_lines:
        lines += ["## The oracle's gain over best-fixed against its budget", "", *budget_lines]
    shares = load_raw(OUT / "shares.json.gz")
    if shares:
        summary["shares"] = shares
        lines += [
            "## Quasi-static share of the tip return (tip objective; fixed and best-fixed)",
            "",
            f"`{shares['command']}`; seeds 100-119 (the paper cases: seed 0).",
            "",
            "| candidate | env | scenario | fixed | best-fixed |",
            "|---|---|---|---|---|",
        ]
        for cand, row in shares["candidates"].items():
            q = row["quasi_static_share"]
            lines.append(
                f"| {cand} | {row['env'].split('/')[-1]} | {row['scenario']} | "
                f"{100 * q['fixed']:.2f} % | {100 * q['best-fixed']:.2f} % |"
            )
        lines.append("")
    ROOT.joinpath("benchmarks", "results", "vibration_tier.json").write_text(json.dumps(summary, indent=1))
    md = [
        "# The vibration tier: headroom in the env and on the continuous FEM (generated)",
        "",
        f"Written by `{command}` from the raw files in `benchmarks/results/vibration_tier/`; the",
        "narrative is in `benchmarks/results/vibration_tier.md`.",
        "",
        *lines,
    ]
    (ROOT / "benchmarks" / "results" / "vibration_tier_table.md").write_text("\n".join(md) + "\n")
    print("\n".join(md))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument(
        "--phase",
        choices=("env", "agents", "budget", "fem", "agents-fem", "shares", "scenarios", "table"),
        required=True,
    )
    ap.add_argument(
        "--agents", default="ppo,sac", help="agents phase: comma-separated agent names or model paths"
    )
    ap.add_argument("--env", action="append", help="tier id (repeatable; default both)")
    ap.add_argument("--seeds", default="100-139")
    ap.add_argument(
        "--budget",
        default="tier",
        choices=("21x30", "+81x60", "tier", "tier x2"),
        help="env phase: the oracle's budget (default the tier's, VIBRATION_BUDGET)",
    )
    ap.add_argument("--part", default="", help="env phase: write {EnvName}_env{PART}.json.gz")
    ap.add_argument(
        "--prefix", default="", help="fem phase: replay {PREFIX}{EnvName}_env.json.gz (a variant)"
    )
    ap.add_argument(
        "--variant",
        default="",
        choices=("", *ENV_VARIANTS),
        help="env and fem phases: the env with these settings (ENV_VARIANTS), raw files {VARIANT}_*",
    )
    ap.add_argument("--fem-dt", type=float, default=None)
    ap.add_argument("--fem-elements", type=int, default=None)
    args = ap.parse_args()
    command = "python benchmarks/vibration_tier.py " + " ".join(sys.argv[1:])
    env_ids = args.env or list(beam_env.VIBRATION_ENV_IDS)
    if args.phase == "table":
        phase_table(env_ids, command)
        return
    if args.phase == "shares":
        phase_shares(command)
        return
    if args.phase == "scenarios":
        phase_scenarios(command)
        return
    for env_id in env_ids:
        if args.phase == "env":
            phase_env(env_id, parse_seeds(args.seeds), command, args.part, args.budget, args.variant)
        elif args.phase == "agents":
            phase_agents(env_id, parse_seeds(args.seeds), command, args.agents.split(","))
        elif args.phase == "budget":
            phase_budget(env_id, parse_seeds(args.seeds), command)
        else:
            kw = {}
            if args.fem_dt is not None:
                kw["dt"] = args.fem_dt
            if args.fem_elements is not None:
                kw["n_elements"] = args.fem_elements
            agents = args.phase == "agents-fem"
            phase_fem(env_id, command, kw, args.prefix, agents=agents, variant=args.variant)


if __name__ == "__main__":
    main()
