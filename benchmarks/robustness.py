"""The robustness benchmark: any policy's per-seed gain over best-fixed under what hardware adds.

Every row changes one thing of the env the policy was made for, and compares the policy with the
best constant x0 of the *same perturbed episode* (best-fixed knows the episode and its plant):

==================  ===========================================================================
row                 what changes
==================  ===========================================================================
as shipped          nothing (the -v1 ids: their own randomized plant; the -v0 ids: nominal)
delay d             ``observation_delay=d``, d = 0..3 steps of 5 ms (the -v0 ids delay their
                    state observation; the plan, the clock and the payload stay current)
noise xf            ``sensor_noise=f``, f = 0, 1, 2, 4 (instrument noise; -v1 ids only)
EI -20 %, ..., +20 %  the plant's EI fixed at that factor (damping and payload nominal)
damping x0.5, x2    the damping ratio fixed at that factor
payload -20 %, +20 %  the true payload fixed at that factor of the nominal (the observation keeps
                    the nominal)
accel x0.5          ``actuator_accel`` halved (ids with a finite limit only)
==================  ===========================================================================

    python benchmarks/robustness.py --env beam_env/SlidingMassVibration-v0 --policies es,ppo,sac
    python benchmarks/robustness.py --table

Raw output: ``benchmarks/results/robustness/{EnvName}.json`` (per row, seed and policy the return,
and best-fixed's); ``--table`` writes ``benchmarks/results/robustness.md`` and a plot per id,
``docs/figures/robustness_{EnvName}.png`` (the gain against each perturbation). Resumable: finished
(row, seed, policy) entries are kept.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

import gymnasium as gym

import beam_env
from beam_agents import BestFixedPolicy
from beam_agents.evaluation.args import parse_seeds
from beam_agents.evaluation.episodes import relative_gains, run_episode
from beam_agents.files.env_kwargs import plain_env_kwargs
from beam_agents.registry import load_policy

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results" / "robustness"


def _fixed_plant(ei: float = 1.0, damping: float = 1.0, payload: float = 1.0) -> dict[str, Any]:
    return {
        "randomize": {
            "ei": (ei, ei),
            "damping": (damping, damping),
            "payload": (payload, payload),
            "ei_levels": 1,
            "damping_levels": 1,
            "payload_levels": 1,
        }
    }


def rows(env_id: str) -> dict[str, dict[str, Any]]:
    """The perturbations that apply to ``env_id`` (name -> env keywords)."""
    cfg = gym.make(env_id).unwrapped.config
    out: dict[str, dict[str, Any]] = {"as shipped": {}}
    out.update({f"delay {d}": {"observation_delay": d} for d in range(4)})
    if cfg.sensors:
        out.update({f"noise x{f:g}": {"sensor_noise": float(f)} for f in (0, 1, 2, 4)})
    for f in (0.8, 0.9, 1.1, 1.2):
        out[f"EI {100 * (f - 1):+.0f} %"] = _fixed_plant(ei=f)
    for f in (0.5, 2.0):
        out[f"damping x{f:g}"] = _fixed_plant(damping=f)
    for f in (0.8, 1.2):
        out[f"payload {100 * (f - 1):+.0f} %"] = _fixed_plant(payload=f)
    if math.isfinite(cfg.actuator_accel):
        out["accel x0.5"] = {"actuator_accel": 0.5 * cfg.actuator_accel}
    return out


def _path(env_id: str) -> Path:
    return OUT / f"{env_id.split('/')[-1]}.json"


def run(env_id: str, names: list[str], seeds: list[int], only: list[str] | None, command: str) -> None:
    path = _path(env_id)
    data = json.loads(path.read_text()) if path.exists() else {"env": env_id, "rows": {}}
    data["command"] = command
    policies = {n: load_policy(n, env_id) for n in names}
    trained = {n: plain_env_kwargs(dict(getattr(p, "env_kwargs", None) or {})) for n, p in policies.items()}
    for row, kwargs in rows(env_id).items():
        if only and row not in only:
            continue
        entry = data["rows"].setdefault(row, {"kwargs": json.loads(json.dumps(kwargs)), "seeds": {}})
        envs = {n: gym.make(env_id, **{**trained[n], **kwargs}) for n in names}
        ref_env = gym.make(env_id, **kwargs)
        for seed in seeds:
            cell = entry["seeds"].setdefault(str(seed), {})
            if "best-fixed" not in cell:
                cell["best-fixed"] = run_episode(ref_env, BestFixedPolicy(), seed)["return"]
            for n in names:
                if n not in cell:
                    cell[n] = run_episode(envs[n], policies[n], seed)["return"]
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(data, indent=1) + "\n")
        g = {
            n: relative_gains(
                [entry["seeds"][str(s)][n] for s in seeds],
                [entry["seeds"][str(s)]["best-fixed"] for s in seeds],
            )
            for n in names
        }
        print(
            f"{env_id} {row}: "
            + ", ".join(f"{n} {100 * v['mean']:+.1f} % ({v['wins']}/{v['n']})" for n, v in g.items()),
            flush=True,
        )


def table() -> None:
    lines = [
        "# Robustness of the tier's agents",
        "",
        "Mean per-seed gain over best-fixed of the same perturbed episode (seeds won in brackets).",
        "Each row changes one thing; `python benchmarks/robustness.py --help` says what. Raw output:",
        "`benchmarks/results/robustness/`.",
        "",
    ]
    summary: dict = {}
    for path in sorted(OUT.glob("*.json")):
        data = json.loads(path.read_text())
        env_id = data["env"]
        names = sorted(
            {n for r in data["rows"].values() for c in r["seeds"].values() for n in c} - {"best-fixed"}
        )
        seeds = sorted({s for r in data["rows"].values() for s in r["seeds"]}, key=int)
        lines += [
            f"## {env_id} (seeds {seeds[0]}-{seeds[-1]}, {len(seeds)} seeds)",
            "",
            f"Command: `{data['command']}`",
            "",
            "| row | " + " | ".join(names) + " |",
            "|---|" + "---|" * len(names),
        ]
        summary[env_id] = {}
        for row, entry in data["rows"].items():
            cells = []
            for n in names:
                have = [s for s, c in entry["seeds"].items() if n in c]
                if not have:
                    cells.append("-")
                    continue
                g = relative_gains(
                    [entry["seeds"][s][n] for s in have], [entry["seeds"][s]["best-fixed"] for s in have]
                )
                summary[env_id].setdefault(row, {})[n] = g
                cells.append(f"{100 * g['mean']:+.1f} % ({g['wins']}/{g['n']})")
            lines.append(f"| {row} | " + " | ".join(cells) + " |")
        lines.append("")
        figure = plot(env_id, summary[env_id], names, len(seeds))
        lines += [f"![gain over best-fixed against each perturbation, {env_id}](../../{figure})", ""]
    (ROOT / "benchmarks" / "results" / "robustness.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def plot(env_id: str, rows: dict[str, dict[str, dict]], names: list[str], n_seeds: int) -> str:
    """``docs/figures/robustness_{EnvName}.png``: each policy's mean per-seed gain over best-fixed (its
    95 % interval as a bar) on every row, the row's name on the left; returns its path in the repo."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = list(rows)
    fig, ax = plt.subplots(figsize=(8, 0.35 * len(labels) + 1.5))
    height = 0.8 / max(1, len(names))
    for j, name in enumerate(names):
        y = [i + (j - (len(names) - 1) / 2) * height for i in range(len(labels))]
        gains = [rows[r].get(name) for r in labels]
        mean = [100 * g["mean"] if g else math.nan for g in gains]
        low = [100 * (g["mean"] - g["ci95"][0]) if g else 0 for g in gains]
        high = [100 * (g["ci95"][1] - g["mean"]) if g else 0 for g in gains]
        ax.barh(y, mean, height=height, xerr=[low, high], label=name, capsize=2)
    ax.axvline(0.0, color="black", linewidth=0.8)
    ax.set_yticks(range(len(labels)), labels)
    ax.invert_yaxis()
    ax.set_xlabel("mean per-seed gain over best-fixed of the same perturbed episode, % (95 % interval)")
    ax.set_title(f"{env_id}: robustness ({n_seeds} seeds)")
    ax.legend(loc="lower right", fontsize="small")
    fig.tight_layout()
    path = Path("docs") / "figures" / f"robustness_{env_id.split('/')[-1]}.png"
    fig.savefig(ROOT / path, dpi=100)
    plt.close(fig)
    return path.as_posix()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--env", choices=beam_env.ENV_IDS[2:])
    ap.add_argument(
        "--policies", default="", help="comma-separated names evaluate.py takes (shipped agents or paths)"
    )
    ap.add_argument("--seeds", default="100-109")
    ap.add_argument("--rows", default="", help="comma-separated row names (default: every row)")
    ap.add_argument("--table", action="store_true", help="write the markdown table of every result file")
    args = ap.parse_args()
    if args.table:
        table()
        return
    if not args.env or not args.policies:
        ap.error("--env and --policies are needed (or --table)")
    command = "python benchmarks/robustness.py " + " ".join(sys.argv[1:])
    only = [r.strip() for r in args.rows.split(",") if r.strip()] or None
    run(
        args.env,
        [n.strip() for n in args.policies.split(",") if n.strip()],
        parse_seeds(args.seeds),
        only,
        command,
    )


if __name__ == "__main__":
    main()
