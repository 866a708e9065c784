"""train.py end to end: PPO and SAC smoke runs, Ctrl-C and --resume, corrupt files, the CLI's errors.

The library behind it is tested on its own in tests/agents/test_run_directory.py and test_training_*.py.

The runs use the shipped configs (configs/ppo.yml, configs/sac.yml) with the rollout and warm-up
shrunk so that a few hundred steps exercise every part (updates, evaluations, checkpoints).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import train  # noqa: E402 - the script: its command line, end to end
from beam_agents.action_repeat import action_repeat_of  # noqa: E402
from beam_agents.files.run_directory import RunDirectory  # noqa: E402
from beam_agents.training.comparison import episode_returns  # noqa: E402
from beam_agents.training.hyperparams import read_hyperparams  # noqa: E402
from beam_agents.training.seeds import EVAL_SEED_BASE, VALIDATION_SEED_BASE  # noqa: E402

ENV_ID = "beam_env/SlidingMassBeam-v0"
VIBRATION_IDS = ["beam_env/SlidingMassVibration-v0", "beam_env/MovableSupportVibration-v0"]
V1_IDS = ["beam_env/SlidingMassVibration-v1", "beam_env/MovableSupportVibration-v1"]


def small_config(tmp_path: Path, algo: str, **overrides) -> Path:
    """The shipped config of ``algo`` for ENV_ID, shrunk for a smoke run."""
    hp = yaml.safe_load((ROOT / "configs" / f"{algo}.yml").read_text())[ENV_ID]
    if algo == "ppo":
        hp.update(n_envs=2, n_steps=64, batch_size=64, n_epochs=2)
    else:
        hp.update(n_envs=2, learning_starts=64, batch_size=32, buffer_size=5000)
    hp.update(overrides)
    path = tmp_path / f"{algo}-small.yml"
    path.write_text(yaml.safe_dump({ENV_ID: hp}))
    return path


def run_train(*args: str) -> int:
    return train.main([*map(str, args), "--no-progress"])


@pytest.fixture(scope="module")
def ppo_run(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("ppo")
    out = tmp / "run"
    rc = run_train(
        "--algo", "ppo", "--config", small_config(tmp, "ppo"), "--timesteps", 384, "--out", out,
        "--eval-freq", 128, "--eval-episodes", 2, "--save-freq", 128, "--compare-episodes", 1,
    )  # fmt: skip
    assert rc == 0
    return out


def test_ppo_smoke_run_directory(ppo_run: Path) -> None:
    for name in (
        "config.yml", "hyperparams.yml", "state.json", "model.zip", "model_vecnormalize.json",
        "best_model.zip", "best_model_vecnormalize.json", "eval/evaluations.npz",
        "logs/segment-0/progress.csv", "learning_curve.png", "comparison.json",
    ):  # fmt: skip
        assert (ppo_run / name).is_file(), name
    assert sorted(p.name for p in (ppo_run / "monitor").iterdir()) == ["0.monitor.csv", "1.monitor.csv"]
    state = json.loads((ppo_run / "state.json").read_text())
    assert state["status"] == "finished" and state["num_timesteps"] == 384
    ckpt = state["checkpoint"]
    assert ckpt["num_timesteps"] == 384 and (ppo_run / ckpt["model"]).is_file()
    assert (ppo_run / ckpt["vecnormalize"]).is_file() and len(ckpt["env_rng"]) == 2
    steps = sorted(int(p.stem.split("_")[1]) for p in (ppo_run / "checkpoints").glob("model_*_steps.zip"))
    assert steps == [128, 256, 384]
    with np.load(ppo_run / "eval" / "evaluations.npz") as h:
        assert list(h["timesteps"]) == [128, 256, 384] and h["results"].shape == (3, 2)
    cfg = yaml.safe_load((ppo_run / "config.yml").read_text())
    assert cfg["algo"] == "ppo" and cfg["env_id"] == ENV_ID and cfg["n_timesteps"] == 384
    assert cfg["hyperparams"]["n_steps"] == 64
    # hyperparams.yml is a zoo-layout config that train.py accepts again
    assert read_hyperparams(ppo_run / "hyperparams.yml", ENV_ID)["n_envs"] == 2
    comparison = json.loads((ppo_run / "comparison.json").read_text())
    assert comparison["seeds"] == [VALIDATION_SEED_BASE]
    assert set(comparison["policies"]) == {"agent", "baseline"}
    assert "mean" in comparison["difference"]
    # the agent against the per-episode best constant position too, with per-seed relative gains
    assert len(comparison["best_fixed"]["returns"]) == 1 and comparison["best_fixed"]["name"] == "best-fixed"
    assert set(comparison["relative_gains"]) == {"baseline", "best-fixed"}
    agent_return = comparison["policies"]["agent"]["returns"][0]
    for other, gain in comparison["relative_gains"].items():
        r = (comparison["best_fixed"] if other == "best-fixed" else comparison["policies"]["baseline"])[
            "returns"
        ][0]
        assert gain["n"] == 1 and gain["per_seed"] == [pytest.approx((agent_return - r) / abs(r))]
        assert gain["wins"] == int(agent_return > r)
    assert not list(ppo_run.rglob(".*.tmp-*")), "temporary files left behind"


def test_ppo_run_loads_as_policy(ppo_run: Path) -> None:
    import gymnasium as gym

    from beam_agents.learned.sb3_policy import SB3Policy, load_sb3_policy

    policy = load_sb3_policy(ppo_run, ENV_ID)
    assert isinstance(policy, SB3Policy) and policy.path.name == "best_model.zip"
    assert policy.vecnormalize is not None and not policy.vecnormalize.training
    env = gym.make(ENV_ID)
    obs, _ = env.reset(seed=5)
    policy.reset(env)
    action, state = policy.predict(obs)
    assert action.shape == (1,) and action.dtype == np.float32 and -1 <= action[0] <= 1 and state is None
    batch, _ = policy.predict(np.stack([obs, obs]))
    assert batch.shape == (2, 1)
    final = load_sb3_policy(ppo_run / "model.zip", ENV_ID)
    assert final.path.name == "model.zip" and final.vecnormalize is not None
    ckpt = load_sb3_policy(ppo_run / "checkpoints" / "model_256_steps.zip", ENV_ID)
    assert ckpt.vecnormalize is not None


def test_ppo_run_decides_as_configured_on_the_plain_env(ppo_run: Path) -> None:
    """The config's ActionRepeat: Monitor counts env steps, and the EvalCallback's returns are the
    returns of the same model replayed by SB3Policy on the plain env (the seeds 10000+k)."""
    import csv

    from beam_agents.learned.sb3_policy import load_sb3_policy

    cfg = yaml.safe_load((ppo_run / "config.yml").read_text())
    repeat = action_repeat_of(cfg["hyperparams"])
    assert repeat == 10  # configs/ppo.yml: the agent decides every 10 steps
    with open(ppo_run / "monitor" / "0.monitor.csv") as handle:
        next(handle)  # Monitor's JSON header line
        lengths = [int(row["l"]) for row in csv.DictReader(handle)]
    assert lengths and set(lengths) == {400}  # whole episodes of 400 env steps (2 s)
    policy = load_sb3_policy(ppo_run / "model.zip", ENV_ID)  # the model evaluated at the last step
    assert policy.action_repeat == repeat
    replayed = episode_returns(policy, ENV_ID, {}, [EVAL_SEED_BASE, EVAL_SEED_BASE + 1])
    # a zip copied away from its run keeps its rate: train.py saves it in the model's data
    copied = ppo_run.parent / "copied"
    copied.mkdir(exist_ok=True)
    for name in ("model.zip", "model_vecnormalize.json"):
        (copied / name).write_bytes((ppo_run / name).read_bytes())
    assert load_sb3_policy(copied / "model.zip", ENV_ID).action_repeat == repeat
    with np.load(ppo_run / "eval" / "evaluations.npz") as h:
        np.testing.assert_allclose(h["results"][-1], replayed, rtol=1e-5)  # Monitor rounds to 6 digits


def test_native_vec_env_run_equals_the_dummy_vec_env_run(ppo_run: Path, tmp_path: Path) -> None:
    """ppo_run trained on the native vector env (the env has one); --dummy-vec-env trains on
    DummyVecEnv over single envs: the same episodes (Monitor CSVs), evaluations and final weights."""
    import csv

    import torch

    from beam_agents.learned.sb3_policy import load_model

    out = tmp_path / "dummy"
    rc = run_train(
        "--algo", "ppo", "--config", small_config(tmp_path, "ppo"), "--timesteps", 384, "--out", out,
        "--eval-freq", 128, "--eval-episodes", 2, "--save-freq", 128, "--compare-episodes", 0,
        "--dummy-vec-env",
    )  # fmt: skip
    assert rc == 0

    def episodes(run: Path, rank: int) -> list[tuple[str, str]]:
        with open(run / "monitor" / f"{rank}.monitor.csv") as handle:
            next(handle)
            return [(row["r"], row["l"]) for row in csv.DictReader(handle)]

    for rank in (0, 1):
        assert episodes(ppo_run, rank) == episodes(out, rank) and episodes(out, rank)
    with np.load(ppo_run / "eval" / "evaluations.npz") as a, np.load(out / "eval" / "evaluations.npz") as b:
        np.testing.assert_array_equal(a["results"], b["results"])
    native, dummy = load_model(ppo_run / "model.zip"), load_model(out / "model.zip")
    for (k, x), (_, y) in zip(
        native.policy.state_dict().items(), dummy.policy.state_dict().items(), strict=True
    ):
        assert torch.equal(x, y), k
    states = [json.loads((run / "state.json").read_text())["checkpoint"]["env_rng"] for run in (ppo_run, out)]
    assert states[0] == states[1]


def test_sac_smoke(tmp_path: Path) -> None:
    out = tmp_path / "run"
    rc = run_train(
        "--algo", "sac", "--config", small_config(tmp_path, "sac"), "--timesteps", 200, "--out", out,
        "--eval-freq", 100, "--eval-episodes", 1, "--save-freq", 100, "--compare-episodes", 0,
    )  # fmt: skip
    assert rc == 0
    state = json.loads((out / "state.json").read_text())
    assert state["status"] == "finished" and state["num_timesteps"] == 200
    assert (out / state["checkpoint"]["replay_buffer"]).is_file()
    # replay buffers are large: only the latest is kept
    assert [p.name for p in (out / "checkpoints").glob("model_replay_buffer_*")] == [
        "model_replay_buffer_200_steps.npz"
    ]
    assert (out / "best_model.zip").is_file() and not (out / "comparison.json").exists()
    from beam_agents.learned.sb3_files import detect_algo
    from beam_agents.learned.sb3_policy import load_sb3_policy

    assert detect_algo(out / "model.zip") == "sac"
    action, _ = load_sb3_policy(out, ENV_ID).predict(np.zeros(9, dtype=np.float32))
    assert action.shape == (1,)
    # resumed, loading nothing by pickle: the model from its zip with the config's objects, the replay
    # buffer from its npz (it continues from where it was: 100 steps of 2 envs, then 50 more each)
    with np.load(out / state["checkpoint"]["replay_buffer"]) as first:
        before = first["observations"][:100].copy()
    assert run_train("--resume", out, "--timesteps", 300) == 0
    state = json.loads((out / "state.json").read_text())
    assert state["num_timesteps"] == 300
    with np.load(out / state["checkpoint"]["replay_buffer"]) as last:
        assert int(last["pos"]) == 150 and np.array_equal(last["observations"][:100], before)


def test_interrupt_then_resume_loses_no_steps(tmp_path: Path) -> None:
    """SIGINT to a running train.py saves a checkpoint (exit 130); --resume reaches the target exactly."""
    out = tmp_path / "run"
    config = small_config(tmp_path, "ppo")
    cmd = [sys.executable, str(ROOT / "train.py"), "--config", str(config), "--out", str(out),
           "--timesteps", "100000", "--eval-freq", "100000", "--save-freq", "128", "--compare-episodes", "0",
           "--no-progress"]  # fmt: skip
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen(
        cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:  # training has started once a checkpoint is recorded
            state_file = out / "state.json"
            if state_file.is_file() and (json.loads(state_file.read_text()).get("checkpoint") or {}).get(
                "model"
            ):
                break
            assert proc.poll() is None, proc.communicate()[0]
            time.sleep(0.2)
        else:
            pytest.fail("train.py did not start training within 120 s")
        proc.send_signal(signal.SIGINT)
        output, _ = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == train.EXIT_INTERRUPTED, output
    assert "--resume" in output
    state = json.loads((out / "state.json").read_text())
    n = state["num_timesteps"]
    assert state["status"] == "interrupted" and 0 < n < 100000 and n % 128 == 0  # whole rollouts only
    assert state["checkpoint"]["num_timesteps"] == n and (out / state["checkpoint"]["model"]).is_file()
    from beam_agents.learned.sb3_policy import load_model

    assert load_model(out / "model.zip").num_timesteps == n

    target = n + 256
    assert run_train("--resume", out, "--timesteps", target) == 0
    state = json.loads((out / "state.json").read_text())
    assert state["status"] == "finished" and state["num_timesteps"] == target and state["segments"] == 2
    model = load_model(out / "model.zip")
    assert model.num_timesteps == target
    import csv

    with open(out / "logs" / "segment-1" / "progress.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert sorted({int(r["time/total_timesteps"]) for r in rows}) == [n + 128, n + 256]
    text = (out / "monitor" / "0.monitor.csv").read_text()
    assert text.count("#{") == 1, "the monitor CSV is appended to, not restarted"
    # no episode of the rollout dropped at Ctrl-C: the episodes fit in the env steps the run counts
    lengths = [int(line.split(",")[1]) for line in text.splitlines()[2:]]
    assert sum(lengths) <= target // 2 * 10  # 2 envs, decisions of 10 env steps
    # resuming a finished run is a no-op
    assert run_train("--resume", out, "--timesteps", target) == 0


def test_corrupt_or_missing_model_gives_a_clear_error(ppo_run: Path, tmp_path: Path) -> None:
    from beam_agents.files.safe_loading import ModelFileError
    from beam_agents.learned.sb3_policy import load_sb3_policy

    garbage = tmp_path / "garbage.zip"
    garbage.write_bytes(b"this is not a zip file")
    with pytest.raises(
        ModelFileError,
        match=r"garbage\.zip: not a Stable-Baselines3 model .*expected a Stable-Baselines3 model zip",
    ):
        load_sb3_policy(garbage, ENV_ID)
    truncated = tmp_path / "truncated.zip"
    data = (ppo_run / "model.zip").read_bytes()
    truncated.write_bytes(data[: len(data) // 2])
    with pytest.raises(ModelFileError, match=r"truncated\.zip: damaged model file"):
        load_sb3_policy(truncated, ENV_ID)
    with pytest.raises(ModelFileError, match=r"missing\.zip: no such file"):
        load_sb3_policy(tmp_path / "missing.zip", ENV_ID)
    # a good model next to corrupt statistics
    run = tmp_path / "run"
    run.mkdir()
    (run / "model.zip").write_bytes(data)
    (run / "model_vecnormalize.json").write_bytes(b"\x80\x04 not JSON")
    with pytest.raises(ModelFileError, match=r"model_vecnormalize\.json: damaged or foreign.*VecNormalize"):
        load_sb3_policy(run / "model.zip", ENV_ID)
    # a run trained with VecNormalize whose statistics are gone
    (run / "config.yml").write_text((ppo_run / "config.yml").read_text())
    (run / "model_vecnormalize.json").unlink()
    with pytest.raises(ModelFileError, match=r"model_vecnormalize\.json: missing.*VecNormalize"):
        load_sb3_policy(run, ENV_ID)


def test_resume_with_a_corrupt_checkpoint_fails_clearly(ppo_run: Path, tmp_path: Path, capsys) -> None:
    import shutil

    run = tmp_path / "run"
    shutil.copytree(ppo_run, run)
    state = json.loads((run / "state.json").read_text())
    (run / state["checkpoint"]["model"]).write_bytes(b"corrupt")
    assert run_train("--resume", run, "--timesteps", 512) == 1
    err = capsys.readouterr().err
    assert state["checkpoint"]["model"] in err and "expected a Stable-Baselines3" in err


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--env", "beam_env/NoSuchBeam-v0"], "unknown env id"),
        (["--algo", "ppo", "--config", "no/such.yml"], "no such file"),
        (["--timesteps", "0"], "must be >= 1"),
        (["--n-envs", "5000"], "n_envs"),
        (["--seed", "-1"], "--seed must be >= 0"),
    ],
)
def test_usage_errors(args: list[str], message: str, tmp_path: Path, capsys) -> None:
    assert run_train(*args, "--out", tmp_path / "x") == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize(
    ("wrapper", "message"),
    [
        ("gymnasium.wrappers.ClipReward", "'gymnasium.wrappers.ClipReward' is not supported"),
        ([{"beam_env.envs.wrappers.ActionRepeat": {"repeat": 0}}], "repeat must be an integer >= 1"),
        ([{"beam_env.envs.wrappers.ActionRepeat": {"k": 5}}], "takes only 'repeat'"),
    ],
)
def test_a_bad_env_wrapper_is_a_usage_error(wrapper, message: str, tmp_path: Path, capsys) -> None:
    config = small_config(tmp_path, "ppo", env_wrapper=wrapper)
    assert run_train("--config", config, "--timesteps", 64, "--out", tmp_path / "run") == 2
    err = capsys.readouterr().err
    assert "train.py: error: env_wrapper" in err and message in err
    assert not (tmp_path / "run").exists()  # refused before anything was written


def test_resume_cannot_change_settings(ppo_run: Path, capsys) -> None:
    assert run_train("--resume", ppo_run, "--algo", "sac") == 2
    assert "cannot change when resuming" in capsys.readouterr().err


def test_out_must_be_new(ppo_run: Path, capsys) -> None:
    assert run_train("--out", ppo_run, "--timesteps", 10) == 2
    assert "exists and is not empty" in capsys.readouterr().err


def test_ship_copies_the_best_model_with_provenance(ppo_run: Path, tmp_path: Path, monkeypatch) -> None:
    import beam_agents.learned.catalogue as catalogue

    monkeypatch.setattr(catalogue, "PRETRAINED_DIR", tmp_path)
    assert run_train("--resume", ppo_run, "--ship") == 0  # a finished run: ship it, train nothing
    assert (tmp_path / "ppo-SlidingMassBeam-v0.zip").read_bytes() == (ppo_run / "best_model.zip").read_bytes()
    assert (tmp_path / "ppo-SlidingMassBeam-v0_vecnormalize.json").is_file()
    assert not list(tmp_path.glob("*.pkl"))
    meta = json.loads((tmp_path / "ppo-SlidingMassBeam-v0.json").read_text())
    assert meta["algo"] == "ppo" and meta["env_id"] == ENV_ID and meta["num_timesteps"] == 384
    assert meta["command"].startswith("python train.py") and meta["wall_s"] > 0
    from beam_agents.files.safe_loading import ModelFileError
    from beam_agents.learned.sb3_policy import load_sb3_policy

    policy = load_sb3_policy("ppo", ENV_ID)
    assert policy.name == "ppo" and policy.vecnormalize is not None
    with pytest.raises(ModelFileError, match="no shipped sac agent"):
        load_sb3_policy("sac", ENV_ID)


@pytest.mark.parametrize("name", ["ppo", "sac"])
@pytest.mark.parametrize(
    "env_id", ["beam_env/SlidingMassBeam-v0", "beam_env/MovableSupportBeam-v0", *VIBRATION_IDS, *V1_IDS]
)
def test_shipped_agents_load_and_act(name: str, env_id: str) -> None:
    import gymnasium as gym

    from beam_agents.files.safe_loading import ModelFileError
    from beam_agents.learned.catalogue import NOT_SHIPPED, shipped_files
    from beam_agents.learned.sb3_policy import load_sb3_policy

    model_path, stats_path = shipped_files(name, env_id)
    if (name, env_id) in NOT_SHIPPED:  # deliberately not shipped: a clear error that says why
        assert not model_path.exists()
        with pytest.raises(ModelFileError, match="not shipped: ") as raised:
            load_sb3_policy(name, env_id)
        assert NOT_SHIPPED[(name, env_id)] in str(raised.value)
        return
    assert model_path.is_file() and stats_path.is_file(), f"missing shipped agent {model_path}"
    meta = json.loads(model_path.with_suffix(".json").read_text())
    assert meta["algo"] == name and meta["env_id"] == env_id and meta["command"].startswith("python train.py")
    policy = load_sb3_policy(name, env_id)
    env = gym.make(env_id, **policy.env_kwargs)  # the observation options it was trained with
    obs, _ = env.reset(seed=3)
    policy.reset(env)
    for _ in range(3):
        action, _ = policy.predict(obs)
        assert env.action_space.contains(action)
        obs, *_ = env.step(action)


def test_a_run_killed_before_its_first_checkpoint_restarts_on_resume(ppo_run: Path, tmp_path: Path) -> None:
    import shutil

    run = tmp_path / "run"
    run.mkdir()
    shutil.copy(ppo_run / "config.yml", run / "config.yml")
    (run / "state.json").write_text(json.dumps(RunDirectory.new_state()))
    (run / "monitor").mkdir()
    (run / "monitor" / "0.monitor.csv").write_text("junk of the killed run\n")
    assert run_train("--resume", run, "--timesteps", 128) == 0
    state = json.loads((run / "state.json").read_text())
    assert state["status"] == "finished" and state["num_timesteps"] == 128 and state["segments"] == 1
    assert "junk" not in (run / "monitor" / "0.monitor.csv").read_text()


def test_resume_completes_an_interrupted_final_comparison(ppo_run: Path, tmp_path: Path, capsys) -> None:
    import shutil

    run = tmp_path / "run"
    shutil.copytree(ppo_run, run)
    (run / "comparison.json").unlink()
    (run / "learning_curve.png").unlink()
    assert run_train("--resume", run) == 0
    assert "completing the final comparison" in capsys.readouterr().out
    redone, first = (json.loads((r / "comparison.json").read_text()) for r in (run, ppo_run))
    for label in ("agent", "baseline"):
        assert redone["policies"][label]["returns"] == first["policies"][label]["returns"]
    assert redone["best_fixed"]["returns"] == first["best_fixed"]["returns"]
    assert (run / "learning_curve.png").is_file()


def test_resume_drops_the_monitor_rows_of_rollouts_after_the_checkpoint(
    ppo_run: Path, tmp_path: Path
) -> None:
    import shutil

    run = tmp_path / "run"
    shutil.copytree(ppo_run, run)
    state = json.loads((run / "state.json").read_text())
    recorded = state["checkpoint"]["monitor_rows"]
    monitor = run / "monitor" / "0.monitor.csv"
    assert recorded[0] == len(monitor.read_text().splitlines())
    with open(monitor, "a") as handle:  # an episode of a rollout that was dropped when it was stopped
        handle.write("-12345.0,400,999.0\n")
    assert run_train("--resume", run, "--timesteps", 512) == 0
    assert "-12345.0" not in monitor.read_text()


@pytest.mark.parametrize("name", ["state.json", "config.yml"])
@pytest.mark.parametrize("text", ["", "{not json", "[1, 2]", '{"checkpoint": 5}'])
def test_a_damaged_state_or_config_is_named_on_resume(
    name: str, text: str, ppo_run: Path, tmp_path: Path, capsys
) -> None:
    import shutil

    run = tmp_path / "run"
    shutil.copytree(ppo_run, run)
    (run / name).write_text(text)
    rc = run_train("--resume", run, "--timesteps", 512)
    err = capsys.readouterr().err
    assert rc == 2 and f"{name} is damaged" in err and "Traceback" not in err, err


# ---------------------------------------------------------------------- evolution strategies
ES_ENV = "beam_env/SlidingMassVibration-v0"


def es_config(tmp_path: Path) -> Path:
    """The shipped ES config of the tier, shrunk: 20-step episodes, 4 members, 2 episodes each, and
    one DAgger round of 2 episodes to start from."""
    hp = yaml.safe_load((ROOT / "configs" / "es.yml").read_text())[ES_ENV]
    hp["env_kwargs"] = {**hp["env_kwargs"], "horizon": 0.1}
    hp.update(population=4, episodes=2, pool=4, constants=3, hidden=3, eval_every=2, workers=1)
    if hp.get("imitate"):
        hp.update(imitate_rounds=1, imitate_episodes=2, imitate_epochs=1)
    path = tmp_path / "es-small.yml"
    path.write_text(yaml.safe_dump({ES_ENV: hp}))
    return path


def test_es_run_resumes_bit_for_bit_and_loads_as_policy(tmp_path: Path, monkeypatch) -> None:
    """4 generations (one generation is 5 x 2 x 20 = 200 env steps), then 6 more by --resume, equal
    to 10 in one go (the first segment ends on an evaluation, so both evaluate the same centres); the
    run directory loads as a policy and ships to agents/pretrained/es-*.json."""
    from beam_agents.registry import load_policy

    cfg = es_config(tmp_path)
    common = ("--algo", "es", "--env", ES_ENV, "--config", cfg, "--eval-episodes", 2)
    assert run_train(*common, "--timesteps", 800, "--out", tmp_path / "a", "--compare-episodes", 0) == 0
    assert run_train("--resume", tmp_path / "a", "--timesteps", 2000, "--compare-episodes", 1) == 0
    assert run_train(*common, "--timesteps", 2000, "--out", tmp_path / "b", "--compare-episodes", 0) == 0
    a, b = (json.loads((tmp_path / r / "es_state.json").read_text()) for r in "ab")
    assert a["generation"] == b["generation"] == 10 and a["theta"] == b["theta"] and a["best"] == b["best"]
    run = RunDirectory(tmp_path / "a")
    state = run.read_state()
    assert state["status"] == "finished" and state["num_timesteps"] == 2000
    comparison = json.loads(run.comparison_file.read_text())
    assert comparison["policies"]["agent"]["name"] == "es (es_best_model.json)"
    assert run.learning_curve_file.is_file()
    policy = load_policy(str(run.path), ES_ENV)
    assert (
        policy.env_kwargs["horizon"] == 0.1
        and policy.provenance["best_generation"] == a["best"]["generation"]
    )
    import beam_agents.learned.catalogue as catalogue

    monkeypatch.setattr(catalogue, "PRETRAINED_DIR", tmp_path / "pretrained")
    assert run_train("--resume", run.path, "--ship", "--compare-episodes", 0) == 0
    shipped = json.loads((tmp_path / "pretrained" / "es-SlidingMassVibration-v0.json").read_text())
    assert shipped["provenance"]["validation"]["env"] == ES_ENV
    assert shipped["w1"] == json.loads(run.es_best_model.read_text())["w1"]


def test_es_run_split_over_processes_or_ray_tasks_is_the_same_run(tmp_path: Path, capsys) -> None:
    """--workers 2 as Ray tasks (--ray-address local) is the same run as --workers 2 in processes, DAgger
    start included (the DAgger student depends on the split, configs/es.yml says; where the pieces run
    does not matter); the flags are refused where they would mean nothing."""
    pytest.importorskip("ray")
    cfg = es_config(tmp_path)
    common = ("--algo", "es", "--env", ES_ENV, "--config", cfg, "--eval-episodes", 2, "--timesteps", 800)
    common = (*common, "--compare-episodes", 0, "--workers", 2)
    assert run_train(*common, "--out", tmp_path / "one") == 0
    assert run_train(*common, "--out", tmp_path / "ray", "--ray-address", "local") == 0
    a, b = (json.loads((tmp_path / r / "es_state.json").read_text()) for r in ("one", "ray"))
    assert a["theta"] == b["theta"] and a["best"] == b["best"] and a["generation"] == b["generation"] == 4
    capsys.readouterr()
    ppo = ("--algo", "ppo", "--env", "beam_env/SlidingMassBeam-v0", "--timesteps", 64)
    assert run_train(*ppo, "--workers", 2, "--out", tmp_path / "p1") == 2
    assert "--workers is for ES runs" in capsys.readouterr().err
    assert run_train(*ppo, "--ray-address", "local", "--out", tmp_path / "p2") == 2
    assert "--ray-address is for ES runs" in capsys.readouterr().err
    assert not (tmp_path / "p1").exists() and not (tmp_path / "p2").exists()  # refused before any file
    assert run_train("--resume", tmp_path / "one", "--workers", 2) == 2
    assert "--workers cannot change when resuming" in capsys.readouterr().err


def test_es_usage_errors(tmp_path: Path, capsys) -> None:
    hp = yaml.safe_load(es_config(tmp_path).read_text())
    hp[ES_ENV]["population"] = 3
    bad = tmp_path / "bad.yml"
    bad.write_text(yaml.safe_dump(hp))
    assert run_train("--algo", "es", "--env", ES_ENV, "--config", bad, "--out", tmp_path / "r") == 2
    assert "population must be even" in capsys.readouterr().err
    small = es_config(tmp_path)
    assert (
        run_train(
            "--algo", "es", "--env", ES_ENV, "--config", small, "--timesteps", 10, "--out", tmp_path / "s"
        )
        == 2
    )
    assert "less than one ES generation" in capsys.readouterr().err
