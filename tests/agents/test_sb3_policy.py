"""SB3Policy replays ActionRepeat on the plain env; the config's env_wrapper entry is parsed strictly."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import yaml

from beam_agents.action_repeat import action_repeat_of, env_wrapper_specs
from beam_agents.files.safe_loading import ModelFileError
from beam_agents.learned.sb3_policy import SB3Policy, load_sb3_policy
from beam_env.envs import ActionRepeat

ENV_ID = "beam_env/SlidingMassBeam-v0"
REPEAT = "beam_env.envs.wrappers.ActionRepeat"


class CountingModel:
    """A stand-in for an SB3 model: a new action at every call, and the calls counted."""

    def __init__(self) -> None:
        self.calls = 0

    def predict(self, observation, deterministic=True):
        self.calls += 1
        n = np.shape(observation)[:-1]
        return np.full((*n, 1), np.sin(self.calls), dtype=np.float32), None


def test_the_policy_holds_each_action_for_repeat_steps() -> None:
    model = CountingModel()
    policy = SB3Policy(model, action_repeat=4)
    obs = np.zeros(9, dtype=np.float32)
    policy.reset()
    actions = [policy.predict(obs)[0][0] for _ in range(10)]
    assert model.calls == 3  # steps 0, 4, 8
    assert actions[:4] == [actions[0]] * 4 and actions[4:8] == [actions[4]] * 4 and actions[8] != actions[4]
    policy.reset()  # a new episode asks the model at once
    policy.predict(obs)
    assert model.calls == 4
    policy.predict(obs, episode_start=np.array([True]))
    assert model.calls == 5
    batch, _ = policy.predict(np.zeros((3, 9), dtype=np.float32))  # a new batch shape asks again
    assert batch.shape == (3, 1) and model.calls == 6


def test_the_plain_env_return_is_the_wrapped_env_return() -> None:
    """An agent trained through ActionRepeat, evaluated on the plain env, sees the same episode."""
    from stable_baselines3 import PPO

    repeat = 10
    wrapped = ActionRepeat(gym.make(ENV_ID), repeat)
    model = PPO("MlpPolicy", wrapped, n_steps=64, batch_size=64, seed=0, device="cpu")
    obs, _ = wrapped.reset(seed=7)
    expected, done = [], False
    while not done:
        action, _ = model.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, _ = wrapped.step(action)
        expected.append(reward)
        done = terminated or truncated
    policy = SB3Policy(model, action_repeat=repeat)
    env = gym.make(ENV_ID)
    obs, _ = env.reset(seed=7)
    policy.reset(env)
    rewards, done = [], False
    while not done:
        action, _ = policy.predict(obs)
        obs, reward, terminated, truncated, _ = env.step(action)
        rewards.append(reward)
        done = terminated or truncated
    per_decision = [sum(rewards[i : i + repeat], 0.0) for i in range(0, len(rewards), repeat)]
    assert per_decision == expected


def test_env_wrapper_forms() -> None:
    assert env_wrapper_specs({}) == [] and env_wrapper_specs({"env_wrapper": None}) == []
    assert env_wrapper_specs({"env_wrapper": REPEAT}) == [(REPEAT, {})]
    assert env_wrapper_specs({"env_wrapper": [{REPEAT: {"repeat": 5}}, REPEAT]}) == [
        (REPEAT, {"repeat": 5}),
        (REPEAT, {}),
    ]
    assert action_repeat_of({}) == 1
    assert action_repeat_of({"env_wrapper": REPEAT}) == ActionRepeat.DEFAULT_REPEAT
    assert action_repeat_of({"env_wrapper": [{REPEAT: {"repeat": 5}}]}) == 5
    two = [{"beam_env.envs.ActionRepeat": {"repeat": 2}}, {REPEAT: None}]  # an alias, and the default 10
    assert action_repeat_of({"env_wrapper": two}) == 20
    with pytest.raises(ValueError, match="expected a class path"):
        env_wrapper_specs({"env_wrapper": [{"a.B": {}, "c.D": {}}]})
    with pytest.raises(ValueError, match="expected a class path"):
        env_wrapper_specs({"env_wrapper": 3})
    with pytest.raises(ValueError, match="'gymnasium.wrappers.ClipReward' is not supported"):
        action_repeat_of({"env_wrapper": "gymnasium.wrappers.ClipReward"})
    with pytest.raises(ValueError, match="'no.such.Wrapper' is not supported"):
        action_repeat_of({"env_wrapper": "no.such.Wrapper"})
    with pytest.raises(ValueError, match="takes only 'repeat'"):
        action_repeat_of({"env_wrapper": [{REPEAT: {"repeats": 5}}]})
    with pytest.raises(ValueError, match="repeat must be an integer >= 1"):
        action_repeat_of({"env_wrapper": [{REPEAT: {"repeat": 0}}]})


def test_a_run_whose_wrapper_cannot_be_replayed_is_refused(tmp_path) -> None:
    from stable_baselines3 import PPO

    PPO("MlpPolicy", gym.make(ENV_ID), n_steps=64, batch_size=64, device="cpu").save(tmp_path / "model.zip")
    hyperparams = {"env_wrapper": "gymnasium.wrappers.ClipReward"}
    config = {"algo": "ppo", "env_id": ENV_ID, "hyperparams": hyperparams}
    (tmp_path / "config.yml").write_text(yaml.safe_dump(config))
    with pytest.raises(ModelFileError, match=r"model\.zip: env_wrapper: 'gymnasium.wrappers.ClipReward'"):
        load_sb3_policy(tmp_path, ENV_ID)
    config["hyperparams"]["env_wrapper"] = [{REPEAT: {"repeat": 3}}]
    (tmp_path / "config.yml").write_text(yaml.safe_dump(config))
    assert load_sb3_policy(tmp_path, ENV_ID).action_repeat == 3
    assert load_sb3_policy(tmp_path, ENV_ID, action_repeat=1).action_repeat == 1


def test_shipped_agents_decide_as_they_were_trained(tmp_path, monkeypatch) -> None:
    """The shipped SlidingMassBeam-v0 agents were trained through ActionRepeat; their provenance JSON
    says so, and a missing or corrupt JSON is an error rather than an agent acting at the wrong rate."""
    import shutil

    import beam_agents.learned.catalogue as catalogue

    for name in ("ppo", "sac"):
        model_path, _ = catalogue.shipped_files(name, ENV_ID)
        expected = action_repeat_of(catalogue.shipped_config(model_path)["hyperparams"])
        assert expected == 10 and load_sb3_policy(name, ENV_ID).action_repeat == expected
    model_path, stats_path = catalogue.shipped_files("ppo", ENV_ID)
    for path in (model_path, stats_path):
        shutil.copy(path, tmp_path / path.name)
    monkeypatch.setattr(catalogue, "PRETRAINED_DIR", tmp_path)
    meta = tmp_path / model_path.with_suffix(".json").name
    with pytest.raises(ModelFileError, match=r"ppo-SlidingMassBeam-v0\.json: missing"):
        load_sb3_policy("ppo", ENV_ID)
    meta.write_text('{"algo": "ppo", "hyperparams": {')
    with pytest.raises(ModelFileError, match="corrupt provenance file"):
        load_sb3_policy("ppo", ENV_ID)
    meta.write_text('{"algo": "ppo"}')
    with pytest.raises(ModelFileError, match="'hyperparams' mapping"):
        load_sb3_policy("ppo", ENV_ID)


def test_each_row_of_a_batch_keeps_its_own_hold() -> None:
    model = CountingModel()
    policy = SB3Policy(model, action_repeat=3)
    obs = np.zeros((2, 9), dtype=np.float32)
    first, _ = policy.predict(obs)
    policy.predict(obs)
    restarted, _ = policy.predict(obs, episode_start=np.array([True, False]))  # env 0's episode starts
    assert model.calls == 2 and restarted[0, 0] != first[0, 0] and restarted[1, 0] == first[1, 0]
    after, _ = policy.predict(obs)  # env 1's hold of 3 ends; env 0 is in the middle of its new one
    assert model.calls == 3 and after[0, 0] == restarted[0, 0] and after[1, 0] != first[1, 0]
    with pytest.raises(ValueError, match="episode_start: expected 1 or 2 flags"):
        policy.predict(obs, episode_start=np.array([True, False, True]))


@pytest.mark.parametrize("bad", [0, -1, 2.5, "10", True])
def test_a_bad_action_repeat_argument_is_named(bad, tmp_path) -> None:
    with pytest.raises(ValueError, match=r"action_repeat must be an integer >= 1.*got") as info:
        SB3Policy(CountingModel(), action_repeat=bad)
    assert not isinstance(info.value, ModelFileError)
    with pytest.raises(ValueError, match=r"action_repeat must be an integer >= 1") as info:
        load_sb3_policy("ppo", ENV_ID, action_repeat=bad)
    assert not isinstance(info.value, ModelFileError)


def test_wrapper_paths_are_matched_as_text_without_importing() -> None:
    import sys

    assert "antigravity" not in sys.modules  # importing it would open a web browser
    with pytest.raises(ValueError, match="'antigravity.Wrapper' is not supported"):
        action_repeat_of({"env_wrapper": "antigravity.Wrapper"})
    assert "antigravity" not in sys.modules


def test_a_zoo_run_s_config_is_read_with_its_python_tags(tmp_path) -> None:
    """rl_zoo3 writes <log>/<EnvName>/config.yml with yaml.dump of an OrderedDict holding Python objects."""
    from collections import OrderedDict

    from stable_baselines3 import PPO
    from torch import nn

    PPO("MlpPolicy", gym.make(ENV_ID), n_steps=64, batch_size=64, device="cpu").save(
        tmp_path / "beam_env-SlidingMassBeam-v0.zip"
    )
    params = tmp_path / "beam_env-SlidingMassBeam-v0"
    params.mkdir()
    (params / "args.yml").write_text(yaml.dump(OrderedDict([("algo", "ppo")])))
    hyperparams = OrderedDict(
        [
            ("env_wrapper", [{REPEAT: {"repeat": 4}}]),
            ("policy_kwargs", {"activation_fn": nn.Tanh}),
            ("train_freq", (1, "step")),
        ]
    )
    (params / "config.yml").write_text(yaml.dump(hyperparams))  # what rl_zoo3's ExperimentManager does
    policy = load_sb3_policy(tmp_path, ENV_ID)
    assert policy.action_repeat == 4 and policy.config["hyperparams"]["train_freq"] == (1, "step")
    (params / "config.yml").write_text("env_wrapper: [unclosed")
    with pytest.raises(ModelFileError, match="cannot read this rl_zoo3 config"):
        load_sb3_policy(tmp_path, ENV_ID)
