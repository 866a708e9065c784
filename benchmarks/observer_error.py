"""How well the modal observer (agents/observer.py) estimates the tip on the -v1 ids.

On validation seeds, for each ``process_noise`` of a grid, two command patterns (the block or
support held still, and a new uniform random command every 10 steps), the RMS error over the
episode of the observer's estimate of the tip deflection and of the tip vibration about the
quasi-static deflection, each relative to the RMS of the true one (``info["tip_deflection"]``,
``info["tip_vibration"]``); under the -v1 defaults (noise, latency, randomized plant), with the
noise but the nominal plant, and with exact instruments on the nominal plant (a check).

    python benchmarks/observer_error.py

Writes ``benchmarks/results/observer_error.json`` and ``observer_error.md``.
"""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np

import beam_env
from beam_agents.observer import ModalObserver

ROOT = Path(__file__).resolve().parents[1]
SEEDS = range(20000, 20003)
GRID = (0.005, 0.02, 0.08)
SETTINGS = {
    "-v1 defaults": {},
    "noise and latency, nominal plant": {"randomize": False},
    "exact instruments, nominal plant": {"sensor_noise": 0.0, "randomize": False},
}


def _rel(e: list[float], t: list[float]) -> float:
    a, b = np.array(e), np.array(t)
    return float(np.sqrt(np.mean((a - b) ** 2)) / np.sqrt(np.mean(b**2)))


def episode(env, seed: int, process_noise: float, pattern: str) -> tuple[float, float]:
    obs, info = env.reset(seed=seed)
    observer = ModalObserver(env.unwrapped.config, process_noise=process_noise)
    observer.reset(env, obs)
    rng = np.random.default_rng(seed)
    hold = env.unwrapped.action_for(info["x0"])
    est, true, est_tip, true_tip = [], [], [], []
    a = hold
    for k in range(env.unwrapped.config.n_steps):
        if pattern == "random" and k % 10 == 0:
            a = rng.uniform(-1, 1, 1).astype(np.float32)
        obs, _, _, _, info = env.step(a)
        observer.update(obs, a)
        est.append(observer.tip_vibration())
        true.append(info["tip_vibration"])
        est_tip.append(observer.tip_deflection())
        true_tip.append(info["tip_deflection"])
    return _rel(est_tip, true_tip), _rel(est, true)


def main() -> None:
    out: dict = {"command": "python benchmarks/observer_error.py", "seeds": list(SEEDS), "rows": {}}
    lines = [
        "# The modal observer's error on the -v1 ids",
        "",
        "RMS error over an episode of the estimated tip deflection / tip vibration, relative to the RMS",
        f"of the true one; mean over validation seeds {SEEDS[0]}-{SEEDS[-1]}.",
        "Command: `python benchmarks/observer_error.py`.",
        "",
        "| id | setting | commands | " + " | ".join(f"process_noise {g:g}" for g in GRID) + " |",
        "|---|---|---|" + "---|" * len(GRID),
    ]
    for env_id in beam_env.V1_ENV_IDS:
        for setting, kwargs in SETTINGS.items():
            env = gym.make(env_id, **kwargs)
            for pattern in ("hold", "random"):
                cells = []
                for g in GRID:
                    errs = np.array([episode(env, s, g, pattern) for s in SEEDS])
                    out["rows"][f"{env_id} | {setting} | {pattern} | {g}"] = errs.tolist()
                    cells.append(f"{100 * errs[:, 0].mean():.1f} % / {100 * errs[:, 1].mean():.1f} %")
                lines.append(
                    f"| {env_id.split('/')[-1]} | {setting} | {pattern} | " + " | ".join(cells) + " |"
                )
                print(lines[-1], flush=True)
    (ROOT / "benchmarks" / "results" / "observer_error.json").write_text(json.dumps(out, indent=1) + "\n")
    (ROOT / "benchmarks" / "results" / "observer_error.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
