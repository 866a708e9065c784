"""evaluate.py: seed parsing, the errors of the command line, and the JSON of a tiny run."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import evaluate  # noqa: E402 - the script: its command line, end to end
from beam_agents.evaluation.args import parse_seeds  # noqa: E402
from beam_agents.evaluation.envs import env_kwargs  # noqa: E402

TINY = ["--scenario", "paper-fig5", "--env-kwargs", '{"n_grid": 101, "horizon": 0.05}']
"""The paper's Fig 5 case (one payload), a coarse x0 grid and 10 steps: a run takes a second."""


@pytest.mark.parametrize(
    ("text", "seeds"),
    [
        ("100-119", list(range(100, 120))),
        ("7", [7]),
        ("1,2,5", [1, 2, 5]),
        ("1-3,10", [1, 2, 3, 10]),
        ("4-4", [4]),
    ],
)
def test_seed_ranges_are_inclusive(text, seeds):
    assert parse_seeds(text) == seeds


@pytest.mark.parametrize("text", ["5-3", "a", "1,,2", "1-b", "-1", "1,1"])
def test_bad_seeds_are_errors(text):
    with pytest.raises(ValueError):
        parse_seeds(text)


def _error(argv, capsys) -> str:
    with pytest.raises(SystemExit) as e:
        evaluate.main(argv)
    assert e.value.code == 2
    return capsys.readouterr().err


def test_unknown_env_lists_the_valid_ids(capsys):
    err = _error(["--env", "beam_env/NoSuchBeam-v0", "--policies", "fixed", "--seeds", "0"], capsys)
    assert "unknown env id 'beam_env/NoSuchBeam-v0'" in err
    assert "beam_env/MovableSupportBeam-v0" in err and "beam_env/SlidingMassBeam-v0" in err


def test_unknown_policy_lists_the_valid_names(capsys):
    err = _error(["--policies", "fixed,ppo9", "--seeds", "0"], capsys)
    assert "unknown policy 'ppo9'" in err
    for name in ("fixed", "best-fixed", "baseline", "oracle"):
        assert name in err


def test_other_errors(capsys):
    assert "--seeds" in _error(["--policies", "fixed", "--seeds", "9-1"], capsys)
    assert "scenario" in _error(["--policies", "fixed", "--seeds", "0", "--scenario", "nope"], capsys)
    assert "JSON" in _error(["--policies", "fixed", "--seeds", "0", "--env-kwargs", "{dt"], capsys)
    assert "repeats" in _error(["--policies", "fixed,fixed", "--seeds", "0"], capsys)


def test_tiny_run_writes_the_json_schema_and_a_plot(tmp_path, capsys):
    out = tmp_path / "results.json"
    argv = [
        "--env",
        "beam_env/SlidingMassBeam-v0",
        "--policies",
        "fixed,best-fixed,baseline",
        "--seeds",
        "3-4",
        "--json",
        str(out),
        "--plots",
        str(tmp_path / "plots"),
        *TINY,
    ]
    assert evaluate.main(argv) == 0
    printed = capsys.readouterr().out
    assert "mean return" in printed and "vs baseline" in printed
    data = json.loads(out.read_text())
    assert data["env"] == "beam_env/SlidingMassBeam-v0"
    assert data["seeds"] == [3, 4]
    assert list(data["policies"]) == ["fixed", "best-fixed", "baseline"]
    for r in data["policies"].values():
        assert len(r["returns"]) == 2 and all(isinstance(v, float) for v in r["returns"])
        assert r["mean_return"] == pytest.approx(sum(r["returns"]) / 2)
        assert r["rms_tip"] > 0 and r["max_tip"] >= r["rms_tip"]
        assert r["action_repeat"] == 1  # these decide every step (shipped agents: 10 on this env)
    assert data["policies"]["baseline"]["diff_vs_reference"]["mean"] == 0.0
    assert (tmp_path / "plots" / "SlidingMassBeam-v0_seed3.png").stat().st_size > 1000


def test_the_command_line_runs_as_a_script(tmp_path):
    proc = subprocess.run(
        [sys.executable, str(ROOT / "evaluate.py"), "--policies", "nope", "--seeds", "0"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
    )
    assert proc.returncode == 2 and "valid policies" in proc.stderr


def test_env_and_scenario_keywords_from_json():
    from beam_env.envs.scenarios import Scenario
    from beam_env.physics import BeamParams, PhysicsOptions

    kw = env_kwargs(
        '{"actuator_speed": 2.0, "options": {"coriolis": true}, "params": {"tip_mass": 1.0}}',
        "random-maneuver",
        '{"payloads": [0, 0.5, 1], "n_moves": 2}',
    )
    assert kw["actuator_speed"] == 2.0
    assert kw["options"] == PhysicsOptions(coriolis=True)
    assert kw["params"] == BeamParams.paper(tip_mass=1.0)
    sc = kw["scenario"]
    assert isinstance(sc, Scenario) and sc.payloads == (0.0, 0.5, 1.0) and sc.n_moves == 2
    assert env_kwargs(None, "paper-fig5", None) == {"scenario": "paper-fig5"}
    with pytest.raises(ValueError, match="--scenario"):
        env_kwargs('{"scenario": "paper-fig5"}', None, None)
    with pytest.raises(TypeError):
        env_kwargs(None, None, '{"no_such_knob": 1}')


def _agent_run(folder: Path, env_kwargs: dict) -> Path:
    """A run directory as train.py writes it: a PPO model trained on the env with ``env_kwargs``."""
    import gymnasium as gym
    import yaml
    from stable_baselines3 import PPO

    folder.mkdir()
    env = gym.make("beam_env/SlidingMassBeam-v0", **env_kwargs)
    PPO("MlpPolicy", env, n_steps=64, batch_size=64, device="cpu", seed=0).save(folder / "model.zip")
    config = {
        "algo": "ppo",
        "env_id": "beam_env/SlidingMassBeam-v0",
        "hyperparams": {"env_kwargs": env_kwargs},
    }
    (folder / "config.yml").write_text(yaml.safe_dump(config))
    return folder


def test_an_agent_is_evaluated_on_the_env_it_was_trained_for(tmp_path, capsys):
    trained = {
        "observe_modes": True,
        "actuator_speed": 0.2,
        "n_grid": 101,
        "horizon": 0.05,
        "scenario": "paper-fig5",
    }
    run = _agent_run(tmp_path / "run", trained)
    out = tmp_path / "r.json"
    argv = ["--policies", f"fixed,{run}", "--seeds", "3", "--no-plots", "--json", str(out)]
    assert evaluate.main(argv) == 0
    data = json.loads(out.read_text())
    agent = data["policies"][str(run)]
    assert agent["trained_env_kwargs"] == trained and agent["env_kwargs"] == trained
    assert len(agent["returns"]) == 1 and len(data["policies"]["fixed"]["returns"]) == 1
    # every policy ran on the agent's env (10 steps of paper-fig5 at 0.2 m/s), as the JSON says
    assert data["policies"]["fixed"]["env_kwargs"] == trained and data["scenario"] == "paper-fig5"
    capsys.readouterr()
    # asking for another env than the agent's is an error naming what differs
    err = _error([*argv, "--env-kwargs", '{"actuator_speed": 1.0}'], capsys)
    assert f"policy '{run}' was trained on" in err and "actuator_speed (0.2 trained, 1.0 asked)" in err
    err = _error([*argv, "--env-kwargs", '{"observe_modes": false}'], capsys)
    assert "observe_modes (True trained, False asked)" in err
    # a field of the physics options is named as such (not cut off in the options' repr)
    err = _error([*argv, "--env-kwargs", '{"options": {"centrifugal": true}}'], capsys)
    assert "options.centrifugal (False trained, True asked)" in err
    # the trained values themselves are fine
    assert evaluate.main([*argv, "--env-kwargs", '{"actuator_speed": 0.2}']) == 0


def test_an_unwritable_json_path_is_an_error_before_any_episode(tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    for bad in (blocker / "results.json", tmp_path):
        err = _error(["--policies", "fixed", "--seeds", "0", "--json", str(bad), *TINY], capsys)
        assert "--json: " in err and "episodes in" not in capsys.readouterr().out


def test_an_es_agent_runs_under_a_label_on_its_own_env(tmp_path, capsys):
    """LABEL=PATH reports a saved ES policy under LABEL; it runs on the env keywords it was trained with."""
    import numpy as np

    from beam_agents.learned.es_policy import ESPolicy, MLPParams, save_es_policy

    env_id = "beam_env/SlidingMassVibration-v0"
    trained = {"observe_vibration": True, "preview": 2, "horizon": 0.05}
    d = 9 + 1 + 3
    rng = np.random.default_rng(0)
    params = MLPParams.from_flat(
        rng.normal(0, 0.1, MLPParams.n_weights(d, 2)), np.zeros(d), np.ones(d), 2, 0.3
    )
    path = save_es_policy(tmp_path / "agent.json", ESPolicy(params, env_id, trained))
    out = tmp_path / "r.json"
    argv = [
        "--env",
        env_id,
        "--policies",
        f"best-fixed,es={path}",
        "--seeds",
        "3",
        "--no-plots",
        "--json",
        str(out),
    ]
    assert evaluate.main(argv) == 0
    data = json.loads(out.read_text())
    assert set(data["policies"]) == {"best-fixed", "es"}
    assert data["policies"]["es"]["env_kwargs"] == trained and len(data["policies"]["es"]["returns"]) == 1
    err = _error(["--env", env_id, "--policies", "es=", "--no-plots"], capsys)
    assert "empty" in err
