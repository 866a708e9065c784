"""Why the shipped support agents gain more on the transport env: open-loop cross-replays on 5 seeds.

The ``es`` agent's episodes on MovableSupportVibration-v0 as registered (8 substeps, quasi-static) and
with one substep and the moving support's transport step; each episode's x0 commands replayed open loop
on the other env, and the support's total travel (``benchmarks/results/support_transport.md``,
section 4; output ``benchmarks/results/support_transport_probe.json``):

    python benchmarks/support_transport_probe.py
"""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import vibration_tier  # the study script beside this one: its recorded episodes
from support_transport import replay_commands

import beam_env  # noqa: F401  (registers the ids)
from beam_agents.registry import load_policy
from beam_env.physics import PhysicsOptions

ENV_ID = "beam_env/MovableSupportVibration-v0"
TRANSPORT = {"n_substeps": 1, "options": PhysicsOptions(moving_support=True)}
OUT = Path(__file__).resolve().parents[1] / "benchmarks" / "results" / "support_transport_probe.json"


def main() -> None:
    policy = load_policy("es", ENV_ID)
    trained = dict(policy.env_kwargs)
    quasi, transport = gym.make(ENV_ID, **trained), gym.make(ENV_ID, **trained, **TRANSPORT)
    rows = {}
    for seed in (100, 101, 102, 103, 119):
        a = vibration_tier.run_recorded(quasi, policy, seed)
        b = vibration_tier.run_recorded(transport, policy, seed)
        rows[str(seed)] = {
            "quasi_static_closed_loop": a["return"],
            "transport_closed_loop": b["return"],
            "quasi_static_plan_on_transport": replay_commands(transport.unwrapped, seed, a["command"]),
            "transport_plan_on_quasi_static": replay_commands(quasi.unwrapped, seed, b["command"]),
            "travel_m_quasi_static": float(np.abs(np.diff(a["x0"])).sum()),
            "travel_m_transport": float(np.abs(np.diff(b["x0"])).sum()),
        }
        print(seed, {k: round(v, 5) for k, v in rows[str(seed)].items()}, flush=True)
    OUT.write_text(
        json.dumps({"command": "python benchmarks/support_transport_probe.py", "seeds": rows}, indent=1)
        + "\n"
    )


if __name__ == "__main__":
    main()
