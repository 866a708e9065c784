"""RLlib (Ray) PPO through examples/rllib_ppo.py: env runners in their own processes make the env by
its ``beam_env:`` id, or through a registered creator, for a few iterations. Runs in RLlib's own venv
(constraints-rllib.txt, gymnasium 1.2.2; .ci/run's RLlib step); skipped without ray[rllib]."""

from __future__ import annotations

import importlib.util
import math
import re
from pathlib import Path

import pytest

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "rllib_ppo.py"


def _example():
    spec = importlib.util.spec_from_file_location("rllib_ppo", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize(
    "args",
    [
        ["--env", "beam_env/SlidingMassBeam-v0", "--runners", "2"],
        ["--env", "beam_env/SlidingMassVibration-v1", "--runners", "2", "--env-creator", "--batch", "600"],
    ],
    ids=["plain-id-prefixed", "v1-id-env-creator"],
)
def test_rllib_ppo_with_env_runners(args, capsys):
    pytest.importorskip("ray.rllib")
    assert _example().main([*args, "--iterations", "2"]) == 0
    lines = re.findall(
        r"iteration (\d+): (\d+)\.?\d* env steps, mean episode return (\S+)", capsys.readouterr().out
    )
    assert [int(i) for i, _, _ in lines] == [1, 2]
    assert int(lines[-1][1]) >= 2 * (600 if "--batch" in args else 800)
    assert all(math.isfinite(float(r)) and float(r) < 0 for _, _, r in lines)  # minus squared deflections
