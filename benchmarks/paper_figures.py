"""The paper's Figs 5-7 for model 2 (the sliding block) with the data of Eq 94, and the gradient stall.

    python benchmarks/paper_figures.py

writes ``docs/figures/paper_fig5.png``, ``paper_fig6.png``, ``paper_fig7.png`` (x0(t) in dm; the tip
deflection in cm without minimization, i.e. the block held at its start, and with the stepwise
minimization of Eqs 67-70), ``docs/figures/gradient_stall.png`` (the paper's finite-difference
gradient search against the robust search on the Fig 5 case) and the numbers in
``benchmarks/results/paper_figures.json``. ``docs/paper_figures.md`` compares them with the paper.

"With minimization" is computed twice: with the paper's procedure, in which x0 may take any value
of its range at every step (an actuator of 1000 m/s: one 5 ms step crosses the beam), and with
the env's default actuator (1 m/s, the speed of a belt or linear-motor drive).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import gymnasium as gym
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import beam_env  # noqa: F401 - registers the environments
from beam_agents import FixedPolicy, StepwiseOptimizer
from beam_agents.evaluation.episodes import run_episode

ROOT = Path(__file__).resolve().parents[1]
FIGURES = ROOT / "docs" / "figures"
RESULTS = ROOT / "benchmarks" / "results" / "paper_figures.json"
MASS = "beam_env/SlidingMassBeam-v0"
UNLIMITED = 1000.0  # m/s: the paper's procedure (x0 anywhere in its range at every step)

CASES = {
    "fig5": ("paper-fig5", "Fig 5: m_p = 2 kg, theta = 0.25 pi t"),
    "fig6": ("paper-fig6", "Fig 6: m_p = 3 kg, theta = 0.25 pi t"),
    "fig7": ("paper-fig7", "Fig 7: m_p = 2 kg, theta = 0.1 pi t"),
}


def stats(h: dict) -> dict:
    tip = h["tip"][1:]
    return {
        "return": h["return"],
        "rms_tip_cm": float(100 * np.sqrt(np.mean(tip**2))),
        "peak_tip_cm": float(100 * np.max(np.abs(tip))),
        "x0_final_dm": float(10 * h["x0"][-1]),
    }


def figure(case: str, scenario: str, title: str) -> dict:
    runs = {}
    env = gym.make(MASS, scenario=scenario)
    runs["without minimization (block held at x0 = 0.5 l)"] = run_episode(env, FixedPolicy(), 0)
    runs["with minimization, actuator 1 m/s"] = run_episode(env, StepwiseOptimizer(), 0)
    fast = gym.make(MASS, scenario=scenario, actuator_speed=UNLIMITED)
    runs["with minimization, x0 free (the paper's procedure)"] = run_episode(fast, StepwiseOptimizer(), 0)

    fig, (ax0, ax1) = plt.subplots(2, 1, sharex=True, figsize=(8, 6.5), height_ratios=(1, 1.4))
    # the paper: x0 solid, "without" dotted, "with" dashed; here thin lines in three colours instead,
    # since a dotted line cannot show the 24 Hz vibration of the first mode
    widths = (1.4, 0.9, 0.9)
    for (label, h), lw in zip(runs.items(), widths, strict=True):
        ax0.plot(h["time"], 10 * h["x0"], lw=lw + 0.6, label=label)
        ax1.plot(h["time"], 100 * h["tip"], lw=lw, label=label)
    ax0.set_ylabel("x0 [dm]")
    ax0.set_ylim(0, 10)
    ax1.set_ylabel("tip deflection [cm]")
    ax1.set_xlabel("t [s]")
    ax0.set_title(f"model 2 (sliding block), {title}")
    ax1.legend(fontsize="small", loc="best")
    for ax in (ax0, ax1):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    path = FIGURES / f"paper_{case}.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"saved {path}")
    return {label: stats(h) for label, h in runs.items()}


def gradient_figure() -> dict:
    env = gym.make(MASS, scenario="paper-fig5", actuator_speed=UNLIMITED)
    runs = {
        "robust search (default)": (StepwiseOptimizer(), None),
        "gradient search, step 0.1 mm": (StepwiseOptimizer(method="gradient", fd_step=1e-4), None),
        "gradient search, step 3 mm": (StepwiseOptimizer(method="gradient", fd_step=3e-3), None),
    }
    out = {}
    fig, (ax0, ax1) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    for label, (policy, _) in runs.items():
        h = run_episode(env, policy, 0)
        out[label] = stats(h) | {"search_ends": dict(policy.stats), "evaluations": policy.evaluations}
        ax0.plot(h["time"], 10 * h["x0"], label=label)
        ax1.plot(h["time"], 100 * h["tip"], label=label)
    ax0.set_ylabel("x0 [dm]")
    ax1.set_ylabel("tip deflection [cm]")
    ax1.set_xlabel("t [s]")
    ax0.set_title("Fig 5 case, x0 free: where the finite-difference gradient search stalls")
    ax0.legend(fontsize="small")
    for ax in (ax0, ax1):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    path = FIGURES / "gradient_stall.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"saved {path}")
    return out


def main() -> int:
    FIGURES.mkdir(parents=True, exist_ok=True)
    results = {"command": "python benchmarks/paper_figures.py", "env": MASS}
    for case, (scenario, title) in CASES.items():
        results[case] = figure(case, scenario, title)
    results["gradient_stall"] = gradient_figure()
    RESULTS.write_text(json.dumps(results, indent=2) + "\n")
    print(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
