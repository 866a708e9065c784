"""beam_agents.files.run_directory: the run layout train.py writes and beam_agents.learned.sb3_policy reads
back."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from beam_agents.files.atomic import atomic_write
from beam_agents.files.run_directory import RunDirectory, RunFileError
from beam_agents.files.safe_loading import ModelFileError
from beam_agents.learned.sb3_files import run_config as _run_config
from beam_agents.learned.sb3_files import stats_candidates
from beam_agents.learned.sb3_policy import _resolve_path


def test_atomic_write_keeps_the_old_file_on_failure(tmp_path: Path) -> None:
    path = tmp_path / "model.zip"
    atomic_write(path, lambda h: h.write(b"good"))

    def crash(handle) -> None:
        handle.write(b"half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        atomic_write(path, crash)
    assert path.read_bytes() == b"good"
    assert [p.name for p in tmp_path.iterdir()] == ["model.zip"]


def test_the_layout() -> None:
    run = RunDirectory("/runs/r")
    root = Path("/runs/r")
    assert run.config_file == root / "config.yml" and run.hyperparams_file == root / "hyperparams.yml"
    assert run.state_file == root / "state.json" and run.comparison_file == root / "comparison.json"
    assert run.model == root / "model.zip" and run.best_model == root / "best_model.zip"
    assert RunDirectory.stats_file(run.model) == root / "model_vecnormalize.json"
    assert RunDirectory.stats_file(run.best_model) == root / "best_model_vecnormalize.json"
    assert run.learning_curve_file == root / "learning_curve.png"
    assert run.eval_history == root / "eval" / "evaluations.npz"
    assert run.monitor_csv(3) == root / "monitor" / "3.monitor.csv"
    assert run.log_dir(2) == root / "logs" / "segment-2"
    # SB3 CheckpointCallback's naming, under checkpoints/
    assert run.checkpoint_file(128) == root / "checkpoints" / "model_128_steps.zip"
    assert (
        run.checkpoint_file(128, "vecnormalize_", "json")
        == root / "checkpoints" / "model_vecnormalize_128_steps.json"
    )
    assert (
        run.checkpoint_file(9, "replay_buffer_", "npz")
        == root / "checkpoints" / "model_replay_buffer_9_steps.npz"
    )
    assert run.relative(run.checkpoint_file(128)) == "checkpoints/model_128_steps.zip"


def test_config_and_state_round_trip(tmp_path: Path) -> None:
    run = RunDirectory(tmp_path / "run")
    assert run.read_config() is None and run.read_state() == {}
    config = {
        "algo": "ppo",
        "env_id": "beam_env/SlidingMassBeam-v0",
        "hyperparams": {"n_envs": 2, "gamma": 0.99},
    }
    run.write_config(config, config["env_id"], config["hyperparams"])
    assert run.read_config() == config
    assert list(yaml.safe_load(run.config_file.read_text())) == ["algo", "env_id", "hyperparams"]  # in order
    assert yaml.safe_load(run.hyperparams_file.read_text()) == {config["env_id"]: config["hyperparams"]}
    state = RunDirectory.new_state()
    assert state["checkpoint"] is None and state["num_timesteps"] == 0 and state["status"] == "starting"
    run.write_state(state)
    assert run.read_state() == state
    state.update(checkpoint={"num_timesteps": 64, "model": "checkpoints/model_64_steps.zip"})
    run.write_state(state)
    assert run.read_state()["checkpoint"]["num_timesteps"] == 64
    assert not list(run.path.glob(".*.tmp-*"))


@pytest.mark.parametrize("text", ["", "{not json", "[1, 2]", '{"checkpoint": 5}'])
def test_a_damaged_state_is_named(text: str, tmp_path: Path) -> None:
    run = RunDirectory(tmp_path)
    run.state_file.write_text(text)
    with pytest.raises(RunFileError, match=r"state\.json is damaged") as info:
        run.read_state()
    assert info.value.path == run.state_file


def test_a_damaged_config_is_named(tmp_path: Path) -> None:
    run = RunDirectory(tmp_path)
    run.config_file.write_text("{not: yaml: here")
    with pytest.raises(RunFileError, match=r"config\.yml: damaged run config") as info:
        run.read_config()
    assert info.value.reason.endswith("Error")
    # beam_agents.learned.sb3_policy reads the same file through it and names it too
    with pytest.raises(ModelFileError, match=r"config\.yml: damaged run config .*train\.py writes"):
        _run_config(tmp_path / "model.zip")


def test_what_sb3_policy_reads_back(tmp_path: Path) -> None:
    run = RunDirectory(tmp_path / "run")
    run.write_config({"algo": "sac", "env_id": "x"}, "x", {})
    with pytest.raises(ModelFileError, match="a directory without a model"):  # no model yet
        _resolve_path(run.path)
    run.model.write_bytes(b"latest")
    assert run.final_model() == run.model and _resolve_path(run.path) == run.model
    run.best_model.write_bytes(b"best")
    assert run.final_model() == run.best_model and _resolve_path(run.path) == run.best_model
    # a model belongs to the run of its folder, a checkpoint to the run one folder up
    ckpt = run.checkpoint_file(64)
    ckpt.parent.mkdir()
    assert RunDirectory.of_model(run.model).path == run.path
    assert RunDirectory.of_model(ckpt).path == run.path
    assert RunDirectory.of_model(tmp_path / "elsewhere" / "model.zip") is None
    assert _run_config(ckpt) == {"algo": "sac", "env_id": "x"}
    # the statistics sb3_policy looks for first are those train.py writes
    assert stats_candidates(run.model)[0] == RunDirectory.stats_file(run.model)
    assert stats_candidates(run.best_model)[0] == RunDirectory.stats_file(run.best_model)
    assert run.checkpoint_file(64, "vecnormalize_", "json") in stats_candidates(ckpt)


def test_monitor_rows_and_truncation(tmp_path: Path) -> None:
    run = RunDirectory(tmp_path)
    run.monitor.mkdir()
    run.monitor_csv(0).write_text("#{}\nr,l,t\n1,2,3\n4,5,6\n")
    assert run.monitor_rows(2) == [4, 0]  # a missing CSV has no rows
    run.truncate_monitors([3, 0])
    assert run.monitor_csv(0).read_text() == "#{}\nr,l,t\n1,2,3\n"
    run.truncate_monitors([10])  # never lengthened
    assert run.monitor_rows(1) == [3]


def test_remove_models(tmp_path: Path) -> None:
    run = RunDirectory(tmp_path)
    for path in (run.model, run.best_model, RunDirectory.stats_file(run.model), run.config_file):
        path.write_text("x")
    run.remove_models()
    assert [p.name for p in tmp_path.iterdir()] == ["config.yml"]
