"""beam_agents.training: the seeds, the zoo hyperparameters and the frozen run config (config.yml)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from beam_agents.files.run_directory import RunDirectory
from beam_agents.training.errors import UsageError
from beam_agents.training.hyperparams import check_hyperparams, normalize_kwargs, zoo_eval
from beam_agents.training.run_config import CONFIG_DIR, RunConfig
from beam_agents.training.seeds import MAX_SEED_BLOCK, RESERVED_SEEDS, seed_plan, train_seed, validation_seeds

ENV_ID = "beam_env/SlidingMassBeam-v0"


def test_seed_ranges_are_disjoint() -> None:
    plan = seed_plan(seed=0, n_envs=MAX_SEED_BLOCK, eval_episodes=MAX_SEED_BLOCK,
                     validation_episodes=MAX_SEED_BLOCK)  # fmt: skip
    ranges = [tuple(RESERVED_SEEDS), tuple(plan["evaluation"]), tuple(plan["validation"]),
              tuple(plan["training_first_resets"])]  # fmt: skip
    ranges.sort()
    for (_, hi), (lo, _) in zip(ranges, ranges[1:], strict=False):
        assert hi < lo, ranges
    # different run seeds use disjoint blocks of training seeds
    assert train_seed(1, 0) > train_seed(0, MAX_SEED_BLOCK - 1)
    assert RESERVED_SEEDS[0] <= 100 and 119 <= RESERVED_SEEDS[1]  # evaluate.py's held-out seeds
    assert validation_seeds(3) == list(range(plan["validation"][0], plan["validation"][0] + 3))


def test_zoo_expressions_are_parsed_safely() -> None:
    from torch import nn

    assert zoo_eval("dict(net_arch=[64, 64], activation_fn=nn.Tanh)", "x") == {
        "net_arch": [64, 64],
        "activation_fn": nn.Tanh,
    }
    assert normalize_kwargs({"normalize": "dict(norm_obs=True, norm_reward=False)", "gamma": 0.9}) == {
        "norm_obs": True,
        "norm_reward": False,
        "gamma": 0.9,
    }
    assert normalize_kwargs({"normalize": False}) is None
    with pytest.raises(UsageError, match="not allowed"):
        zoo_eval("__import__('os').system('true')", "policy_kwargs")


def test_check_hyperparams_gives_the_action_repeat() -> None:
    repeat = "beam_env.envs.wrappers.ActionRepeat"
    assert check_hyperparams({}) == 1
    assert check_hyperparams({"env_wrapper": [{repeat: {"repeat": 10}}]}) == 10
    with pytest.raises(UsageError, match="env_wrapper: 'no.Such' is not supported"):
        check_hyperparams({"env_wrapper": "no.Such"})
    with pytest.raises(UsageError, match="learning_rate: expected a number or 'lin_<value>'"):
        check_hyperparams({"learning_rate": "exp_3"})


def make(tmp_path: Path, **kwargs) -> RunConfig:
    return RunConfig.create(algo="ppo", env_id=ENV_ID, timesteps=640, n_envs=2, seed=3, **kwargs)


def test_create_resolves_the_defaults(tmp_path: Path) -> None:
    cfg = make(tmp_path)
    assert cfg.config_file == str(CONFIG_DIR / "ppo.yml") and cfg.hyperparams["n_timesteps"] == 640
    assert cfg.n_timesteps == 640 and cfg.n_envs == 2 and cfg.hyperparams["n_envs"] == 2
    assert (
        cfg.eval_freq == 32 and cfg.save_freq == 64 and cfg.compare_episodes == 10 and cfg.eval_episodes == 10
    )
    assert cfg.seeds == seed_plan(3, 2, 10, 10) and cfg.action_repeat == 10  # configs/ppo.yml
    assert cfg.env_kwargs == {}
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.n_timesteps = 5  # type: ignore[misc]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"env_id": "beam_env/NoSuchBeam-v0"}, "unknown env id"),
        ({"timesteps": 0}, "must be >= 1"),
        ({"n_envs": 5000}, "n_envs (--n-envs) must be an integer in [1, 1000]"),
        ({"seed": -1}, "--seed must be >= 0"),
        ({"compare_episodes": -1}, "--compare-episodes must be in [0, 1000]"),
        ({"config_file": Path("no/such.yml")}, "no such file"),
    ],
)
def test_create_names_the_bad_option(kwargs: dict, message: str) -> None:
    args = {"algo": "ppo", "env_id": ENV_ID, **kwargs}
    with pytest.raises(UsageError) as info:
        RunConfig.create(**args)
    assert message in str(info.value)


def test_config_yml_round_trip(tmp_path: Path) -> None:
    cfg = make(tmp_path, compare_episodes=2)
    run = RunDirectory(tmp_path / "run")
    run.write_config(cfg.to_dict(), cfg.env_id, cfg.hyperparams)
    assert list(run.read_config()) == [f.name for f in dataclasses.fields(RunConfig) if f.name != "extra"]
    back = RunConfig.load(run)
    assert back == cfg
    # resumed: only the step target, the device and the final comparison change
    resumed = back.resumed(timesteps=1280, device="cuda", compare_episodes=None)
    assert resumed.n_timesteps == resumed.hyperparams["n_timesteps"] == 1280 and resumed.device == "cuda"
    assert resumed.compare_episodes == 2 and back.n_timesteps == back.hyperparams["n_timesteps"] == 640
    assert list(resumed.hyperparams) == list(back.hyperparams)  # the keys keep their order
    none = back.resumed(timesteps=None, device="cpu", compare_episodes=0)
    assert none.seeds["validation"] == [] and none.seeds["evaluation"] == back.seeds["evaluation"]
    with pytest.raises(UsageError, match="--timesteps must be >= 1"):
        back.resumed(timesteps=0, device="cpu", compare_episodes=None)


def test_keys_it_does_not_know_are_kept(tmp_path: Path) -> None:
    cfg = make(tmp_path)
    run = RunDirectory(tmp_path)
    run.write_config({**cfg.to_dict(), "note": "by hand"}, cfg.env_id, cfg.hyperparams)
    back = RunConfig.load(run)
    assert back.extra == {"note": "by hand"} and back.to_dict()["note"] == "by hand"


def test_check_unchanged(tmp_path: Path) -> None:
    cfg = make(tmp_path)
    cfg.check_unchanged(
        {"--algo": "ppo", "--env": ENV_ID, "--seed": 3, "--n-envs": None, "--out": None}, tmp_path
    )
    for flag, value in (("--algo", "sac"), ("--seed", 4), ("--n-envs", 8), ("--config", Path("x.yml"))):
        with pytest.raises(UsageError, match=f"{flag} cannot change when resuming"):
            cfg.check_unchanged({flag: value}, tmp_path)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (None, "no config.yml there"),
        ("{not: yaml: here", "config.yml is damaged (ParserError)"),
        ("[1, 2]", "is damaged or not train.py's"),
        ("algo: ppo\n", "missing or bad: ['env_id', 'seed'"),
    ],
)
def test_load_names_a_damaged_config(text: str | None, message: str, tmp_path: Path) -> None:
    run = RunDirectory(tmp_path)
    if text is not None:
        run.config_file.write_text(text)
    with pytest.raises(UsageError) as info:
        RunConfig.load(run)
    assert message in str(info.value) and str(tmp_path) in str(info.value)
