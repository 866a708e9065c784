"""rl-baselines3-zoo can train on the registered envs (the optional `zoo` extra).

    pip install -c constraints.txt -e ".[dev,zoo]"
    python -m rl_zoo3.train --algo ppo --env beam_env/SlidingMassBeam-v0 --gym-packages beam_env -n 256
    python -m rl_zoo3.train --algo ppo --env beam_env/SlidingMassBeam-v0 --gym-packages beam_env \\
        -conf configs/ppo.yml -n 256

Skipped when rl_zoo3 is not importable (CI installs ".[dev]" only).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("rl_zoo3", reason="rl_zoo3 is not installed (the optional extra: pip install '.[zoo]')")

ROOT = Path(__file__).resolve().parents[2]
ENV_ID = "beam_env/SlidingMassBeam-v0"


def zoo_train(tmp_path: Path, *extra: str) -> Path:
    """Run the zoo's trainer for 256 steps into tmp_path; returns its run folder."""
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", ENV_ID,
           "--gym-packages", "beam_env", "-n", "256", "-f", str(tmp_path), "--seed", "0", "--device", "cpu",
           *extra]  # fmt: skip
    env = dict(os.environ, PYTHONPATH=str(ROOT), OMP_NUM_THREADS="1", MPLBACKEND="Agg")
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    runs = sorted((tmp_path / "ppo").glob("beam_env-SlidingMassBeam-v0_*"))
    assert len(runs) == 1, runs
    return runs[0]


def test_zoo_trains_with_its_default_hyperparameters(tmp_path: Path) -> None:
    run = zoo_train(tmp_path)
    assert (run / "beam_env-SlidingMassBeam-v0.zip").is_file()


def test_zoo_trains_with_the_project_config(tmp_path: Path) -> None:
    run = zoo_train(tmp_path, "-conf", str(ROOT / "configs" / "ppo.yml"))
    assert (run / "beam_env-SlidingMassBeam-v0.zip").is_file()
    # the zoo used configs/ppo.yml: VecNormalize statistics were saved, and the project loads the run
    assert (run / "beam_env-SlidingMassBeam-v0" / "vecnormalize.pkl").is_file()
    import numpy as np

    from beam_agents.files.safe_loading import UnsafeFileError
    from beam_agents.learned.sb3_policy import load_sb3_policy

    with pytest.raises(UnsafeFileError, match=r"vecnormalize\.pkl: refused.*trust_pickle=True"):
        load_sb3_policy(run, ENV_ID)  # the zoo pickles its statistics: read only when trusted
    policy = load_sb3_policy(run, ENV_ID, trust_pickle=True)
    assert policy.vecnormalize is not None
    # the zoo applied configs/ppo.yml's ActionRepeat; the project reads it back from the zoo's config.yml
    assert policy.action_repeat == 10
    action, _ = policy.predict(np.zeros(9, dtype=np.float32))
    assert action.shape == (1,)
