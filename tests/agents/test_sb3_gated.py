"""GatedMlpPolicy: PPO's actor is the ES policy's MLP, it saves and loads without pickles, and a
PPO run started from a saved or taught MLP acts as that MLP before its first update."""

from __future__ import annotations

import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

from beam_agents.files.run_directory import RunDirectory
from beam_agents.files.safe_loading import UnsafeFileError
from beam_agents.learned.es_policy import ESPolicy, MLPParams, save_es_policy
from beam_agents.learned.sb3_gated import GatedMlpPolicy, copy_es_weights, gated_policy_kwargs
from beam_agents.learned.sb3_policy import load_model, load_sb3_policy

ROOT = Path(__file__).resolve().parents[2]
ENV = "beam_env/SlidingMassVibration-v0"
KW = {"observe_vibration": True, "preview": 2, "horizon": 0.1}  # 20-step episodes


def _es(hidden=5, relative=0.3, seed=0) -> ESPolicy:
    d = gym.make(ENV, **KW).observation_space.shape[0]
    rng = np.random.default_rng(seed)
    theta = rng.normal(0, 0.5, MLPParams.n_weights(d, hidden))
    params = MLPParams.from_flat(theta, rng.normal(0, 1, d), rng.uniform(0.5, 2, d), hidden, relative)
    return ESPolicy(params, ENV, KW)


def _ppo(es: ESPolicy, **extra):
    from stable_baselines3 import PPO

    env = gym.make(ENV, **KW)
    model = PPO(GatedMlpPolicy, env, n_steps=32, batch_size=32, n_epochs=1, seed=0,
                policy_kwargs=gated_policy_kwargs(es.params, vf_arch=[8], **extra))  # fmt: skip
    copy_es_weights(model.policy, es.params)
    return model, env


def _observations(es: ESPolicy, n: int = 64) -> np.ndarray:
    rng = np.random.default_rng(5)
    obs = rng.normal(0, 2, (n, es.params.obs_size)).astype(np.float32)
    obs[:, 2] = rng.uniform(-1, 1, n)  # x0 in action units: some commands clip at the ends
    return obs


def test_deterministic_action_is_the_es_policys():
    es = _es()
    model, _ = _ppo(es)
    obs = _observations(es)
    got, _ = model.predict(obs, deterministic=True)
    want, _ = es.predict(obs)
    np.testing.assert_allclose(got, want, atol=2e-6)


def test_the_noise_is_gaussian_about_that_mean_with_log_std_init():
    import torch

    es = _es()
    model, _ = _ppo(es, log_std_init=-3.0)
    obs = _observations(es, 4)
    dist = model.policy.get_distribution(torch.as_tensor(obs))
    x0 = torch.as_tensor(obs[:, 2:3])
    assert torch.all(torch.abs(dist.distribution.mean - x0) <= es.params.relative + 1e-6)
    np.testing.assert_allclose(dist.distribution.stddev.detach().numpy(), np.exp(-3.0), rtol=1e-6)


def test_saves_and_loads_without_pickles(tmp_path):
    es = _es()
    model, env = _ppo(es)
    model.save(tmp_path / "m.zip")
    back = load_model(tmp_path / "m.zip", "ppo", observation_space=env.observation_space,
                      action_space=env.action_space)  # fmt: skip
    assert isinstance(back.policy, GatedMlpPolicy)
    obs = _observations(es)
    want = model.predict(obs, deterministic=True)[0]
    np.testing.assert_array_equal(back.predict(obs, deterministic=True)[0], want)


def test_a_foreign_policy_class_is_still_refused(tmp_path):
    """Only this project's class is accepted beside PPO's own: a subclass defined elsewhere is not."""
    from stable_baselines3 import PPO

    class Other(GatedMlpPolicy):
        pass

    es = _es()
    env = gym.make(ENV, **KW)
    model = PPO(Other, env, n_steps=32, batch_size=32, policy_kwargs=gated_policy_kwargs(es.params))
    model.save(tmp_path / "o.zip")
    with pytest.raises(UnsafeFileError, match="nor this project's"):
        load_model(tmp_path / "o.zip", "ppo")


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"relative": 3.0}, "relative must be in"),
        ({"obs_mean": [0.0]}, "obs_mean and obs_std"),
        ({"net_arch": [8]}, "sets net_arch itself"),
        ({"hidden": 0}, "hidden and the critic.s layers"),
    ],
)
def test_bad_keywords_name_the_keyword(change, message):
    from stable_baselines3 import PPO

    kwargs = {**gated_policy_kwargs(_es().params), **change}
    with pytest.raises(ValueError, match=message):
        PPO(GatedMlpPolicy, gym.make(ENV, **KW), policy_kwargs=kwargs)


def test_copy_refuses_another_mlp():
    model, _ = _ppo(_es())
    with pytest.raises(ValueError, match="hidden units"):
        copy_es_weights(model.policy, _es(hidden=6).params)
    with pytest.raises(ValueError, match="statistics or relative"):
        copy_es_weights(model.policy, _es(seed=1).params)


def _gated_config(tmp_path: Path, **start) -> Path:
    hp = {
        "env_kwargs": KW, "policy": "GatedMlpPolicy", "n_timesteps": 64, "n_envs": 2, "n_steps": 32,
        "batch_size": 32, "n_epochs": 1, "learning_rate": 1e-4,
        "normalize": "dict(norm_obs=False, norm_reward=True)",
        "policy_kwargs": "dict(vf_arch=[8], log_std_init=-4.0)", **start,
    }  # fmt: skip
    path = tmp_path / "gated.yml"
    path.write_text(yaml.safe_dump({ENV: hp}))
    return path


def _train(*args: str) -> int:
    sys.path.insert(0, str(ROOT))
    import train

    return train.main([*args, "--no-progress", "--compare-episodes", "0", "--eval-episodes", "2"])


def test_train_py_starts_ppo_from_an_es_file_and_from_dagger(tmp_path):
    """``init``: the run's student.json is the file's MLP, and the zero-learning-rate model acts as it;
    ``imitate``: DAgger teaches the student first. Both runs load back by path in evaluate's loader."""
    from beam_agents.learned.es_policy import load_es_policy

    es = _es(hidden=4, relative=0.03)
    src = save_es_policy(tmp_path / "start.json", es)
    cfg = _gated_config(tmp_path, init=str(src), learning_rate=0.0)
    assert _train("--algo", "ppo", "--env", ENV, "--config", str(cfg), "--out", str(tmp_path / "a")) == 0
    student = load_es_policy(tmp_path / "a" / "student.json")
    np.testing.assert_array_equal(student.params.flat(), es.params.flat())
    agent = load_sb3_policy(str(tmp_path / "a" / "model.zip"), ENV)
    obs = _observations(es, 16)
    np.testing.assert_allclose(agent.predict(obs)[0], es.predict(obs)[0], atol=2e-6)  # lr 0: unchanged
    assert _train("--resume", str(tmp_path / "a"), "--timesteps", "128") == 0  # resumes without pickles
    assert RunDirectory(tmp_path / "a").read_state()["num_timesteps"] == 128

    cfg = _gated_config(
        tmp_path, imitate="oracle-lqr", imitate_rounds=1, imitate_episodes=2, imitate_epochs=1,
        imitate_pool=2,
        policy_kwargs="dict(hidden=3, relative=0.03, vf_arch=[8])",
    )  # fmt: skip
    assert _train("--algo", "ppo", "--env", ENV, "--config", str(cfg), "--out", str(tmp_path / "b")) == 0
    taught = load_es_policy(tmp_path / "b" / "student.json")
    assert taught.params.hidden == 3 and [r["round"] for r in taught.provenance["start"]["rounds"]] == [0, 1]


@pytest.mark.parametrize(
    ("start", "message"),
    [
        ({}, "exactly one of init"),
        ({"init": "x.json", "imitate": "oracle-lqr"}, "exactly one of init"),
        ({"init": "missing.json"}, "init: .*missing.json"),
        ({"imitate": "oracle-lqr"}, "needs hidden"),
        ({"imitate": "teacher", "policy_kwargs": "dict(hidden=3, relative=0.03)"}, "imitate must be one of"),
        ({"imitate": "oracle-lqr", "imitate_pool": 0, "policy_kwargs": "dict(hidden=3, relative=0.03)"},
         "imitate_pool must be"),
        ({"policy": "MlpPolicy", "init": "x.json"}, r"\['init'\] set the start of policy GatedMlpPolicy"),
    ],
)  # fmt: skip
def test_bad_starts_are_usage_errors_before_the_run_starts(tmp_path, capsys, start, message):
    import re

    cfg = _gated_config(tmp_path, **start)
    assert _train("--algo", "ppo", "--env", ENV, "--config", str(cfg), "--out", str(tmp_path / "r")) == 2
    assert re.search(message, capsys.readouterr().err)
    assert not (tmp_path / "r").exists()  # refused before the run directory is made


def test_init_for_other_env_keywords_is_refused(tmp_path, capsys):
    es = _es()
    other = ESPolicy(es.params, ENV, {**KW, "preview": 3})
    src = save_es_policy(tmp_path / "other.json", other)
    cfg = _gated_config(tmp_path, init=str(src))
    assert _train("--algo", "ppo", "--env", ENV, "--config", str(cfg), "--out", str(tmp_path / "r")) == 2
    assert "made with env keywords" in capsys.readouterr().err


def _sac(es: ESPolicy, **extra):
    from stable_baselines3 import SAC

    from beam_agents.learned.sb3_gated import GatedSACPolicy

    env = gym.make(ENV, **KW)
    model = SAC(GatedSACPolicy, env, learning_starts=20, batch_size=16, seed=0,
                policy_kwargs=gated_policy_kwargs(es.params, qf_arch=[8], **extra))  # fmt: skip
    copy_es_weights(model.policy, es.params)
    return model, env


def test_sac_deterministic_action_is_the_es_policys_and_loads_without_pickles(tmp_path):
    """SAC squashes by tanh: its mean is atanh of the ES command, so its deterministic action is the
    command (to float32 rounding, and within 1e-4 of the ends)."""
    from beam_agents.learned.sb3_gated import GatedSACPolicy

    es = _es()
    model, env = _sac(es)
    obs = _observations(es)
    got, _ = model.predict(obs, deterministic=True)
    want, _ = es.predict(obs)
    np.testing.assert_allclose(got, want, atol=1.5e-4)
    inside = np.abs(want[:, 0]) < 0.999
    np.testing.assert_allclose(got[inside], want[inside], atol=2e-6)
    model.save(tmp_path / "s.zip")
    back = load_model(tmp_path / "s.zip", "sac", observation_space=env.observation_space,
                      action_space=env.action_space)  # fmt: skip
    assert isinstance(back.policy, GatedSACPolicy)
    np.testing.assert_array_equal(back.predict(obs, deterministic=True)[0], got)


def test_sac_actor_warmup_trains_the_critics_only():
    """With actor_warmup=N the first N gradient steps leave the actor as taught and move the critics;
    after them the actor learns too. The count is in the actor's state (a resumed run goes on)."""
    import torch

    model, _ = _sac(_es(), actor_warmup=15)
    actor0 = [p.detach().clone() for p in model.policy.actor.parameters()]
    critic0 = [p.detach().clone() for p in model.policy.critic.parameters()]
    model.learn(30)  # 10 gradient steps after learning_starts=20
    assert int(model.policy.actor.warmup_left) == 5
    assert all(torch.equal(a, b) for a, b in zip(actor0, model.policy.actor.parameters(), strict=True))
    assert not all(torch.equal(a, b) for a, b in zip(critic0, model.policy.critic.parameters(), strict=True))
    assert "warmup_left" in model.policy.actor.state_dict()
    model.learn(10, reset_num_timesteps=False)
    assert int(model.policy.actor.warmup_left) == 0
    assert not all(torch.equal(a, b) for a, b in zip(actor0, model.policy.actor.parameters(), strict=True))


def _move_actor(model, scale: float = 0.3, seed: int = 3) -> None:
    import torch

    g = torch.Generator().manual_seed(seed)
    actor = model.policy.actor
    with torch.no_grad():
        for w in (actor.pi[0].weight, actor.out.weight, actor.out.bias):
            w.add_(scale * torch.randn(w.shape, generator=g))


def test_sac_anchor_loss_is_the_distance_to_the_es_start_and_pulls_toward_it():
    """With ``anchor`` the actor keeps the ES start (numpy ES policy here) and its loss term is
    ``anchor * mean(((u - u_start) / relative)^2)``; an optimizer step on that term alone moves the
    command toward the start's."""
    import torch

    es = _es()
    model, _ = _sac(es, anchor=2.0)
    actor = model.policy.actor
    obs = _observations(es)
    _move_actor(model)
    start = es.predict(obs)[0][:, 0]
    moved = model.predict(obs, deterministic=True)[0][:, 0]
    inside = (np.abs(start) < 0.999) & (np.abs(moved) < 0.999)
    assert inside.mean() > 0.5
    actor.anchor_obs = torch.as_tensor(obs[inside])
    want = 2.0 * np.mean(((moved[inside] - start[inside]) / es.params.relative) ** 2)
    np.testing.assert_allclose(actor.anchor_loss().item(), want, rtol=1e-4)
    before = actor.anchor_loss().item()
    actor.optimizer.zero_grad()
    actor.optimizer.step()  # no loss gradient: the anchor's alone
    assert actor.anchor_obs is None
    actor.anchor_obs = torch.as_tensor(obs[inside])
    assert actor.anchor_loss().item() < before


def test_sac_anchor_is_in_the_actors_loss_during_training_and_survives_saving(tmp_path):
    """After the warm-up, SAC's updates pass the batch to the anchor; the start is in the saved model,
    so a loaded model still knows it (a resumed run pulls toward the same start)."""
    import torch

    es = _es()
    model, env = _sac(es, anchor=1.0, actor_warmup=2)
    seen = []
    step = model.policy.actor.optimizer.step

    def spy(*args, **kwargs):
        seen.append(model.policy.actor.anchor_obs is not None)
        return step(*args, **kwargs)

    model.policy.actor.optimizer.step = spy
    model.learn(30)  # 10 gradient steps, 2 of them the warm-up
    assert seen == [False] * 2 + [True] * 8
    model.save(tmp_path / "a.zip")
    back = load_model(tmp_path / "a.zip", "sac", observation_space=env.observation_space,
                      action_space=env.action_space)  # fmt: skip
    assert back.policy.anchor == 1.0
    obs = torch.as_tensor(_observations(es, 16))
    with torch.no_grad():
        start = np.clip(back.policy.actor.command(obs, start=True).numpy()[:, 0], -1, 1)  # as ES clips
        np.testing.assert_allclose(start, es.predict(obs.numpy())[0][:, 0], atol=2e-6)
        assert not torch.allclose(back.policy.actor.command(obs), back.policy.actor.command(obs, start=True))


@pytest.mark.parametrize("anchor", [-1.0, float("nan"), float("inf")])
def test_sac_bad_anchor_names_the_keyword(anchor):
    with pytest.raises(ValueError, match="anchor must be a finite number >= 0"):
        _sac(_es(), anchor=anchor)


def test_train_py_starts_sac_from_an_es_file(tmp_path):
    """configs/sac.yml's GatedMlpPolicy is SAC's GatedSACPolicy; with the actor warm-up longer than the
    run, the trained model still acts as the file's MLP."""
    es = _es(hidden=4, relative=0.03)
    src = save_es_policy(tmp_path / "start.json", es)
    hp = {
        "env_kwargs": KW, "policy": "GatedMlpPolicy", "init": str(src), "n_timesteps": 64, "n_envs": 2,
        "learning_starts": 32, "batch_size": 16, "buffer_size": 1000, "target_entropy": -4.0,
        "normalize": "dict(norm_obs=False, norm_reward=False)",
        "policy_kwargs": "dict(qf_arch=[8], log_std_init=-5.0, actor_warmup=1000)",
    }  # fmt: skip
    cfg = tmp_path / "sac.yml"
    cfg.write_text(yaml.safe_dump({ENV: hp}))
    assert _train("--algo", "sac", "--env", ENV, "--config", str(cfg), "--out", str(tmp_path / "s")) == 0
    agent = load_sb3_policy(str(tmp_path / "s" / "model.zip"), ENV)
    obs = _observations(es, 16)
    np.testing.assert_allclose(agent.predict(obs)[0], es.predict(obs)[0], atol=1.5e-4)


def test_policies_save_and_load_on_their_own(tmp_path):
    """``policy.save`` / ``Policy.load`` (SB3's policy-only files) rebuild the same network."""
    from beam_agents.learned.sb3_gated import GatedSACPolicy

    es = _es()
    obs = _observations(es, 8)
    for model, cls in ((_ppo(es)[0], GatedMlpPolicy), (_sac(es)[0], GatedSACPolicy)):
        model.policy.save(tmp_path / "p.pt")
        back = cls.load(tmp_path / "p.pt")
        np.testing.assert_array_equal(
            back.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0]
        )


def test_ppo_actor_warmup_trains_the_critic_only():
    import torch

    model, _ = _ppo(_es(), actor_warmup=3)  # n_steps 32, batch 32, 1 epoch: one gradient step per rollout
    pi0 = [p.detach().clone() for p in (*model.policy.mlp_extractor.pi.parameters(), model.policy.log_std)]
    vf0 = [p.detach().clone() for p in model.policy.value_net.parameters()]
    model.learn(96)  # three rollouts: three gradient steps
    assert int(model.policy.warmup_left) == 0 and "warmup_left" in model.policy.state_dict()
    pi = [*model.policy.mlp_extractor.pi.parameters(), model.policy.log_std]
    assert all(torch.equal(a, b) for a, b in zip(pi0, pi, strict=True))
    assert not all(torch.equal(a, b) for a, b in zip(vf0, model.policy.value_net.parameters(), strict=True))
    model.learn(32, reset_num_timesteps=False)
    pi = [*model.policy.mlp_extractor.pi.parameters(), model.policy.log_std]
    assert not all(torch.equal(a, b) for a, b in zip(pi0, pi, strict=True))


def test_sac_actor_lr_scale_scales_the_actors_steps_only():
    """Adam's first step moves each weight by about lr: the actor's by actor_lr_scale * lr."""
    import torch

    model, _ = _sac(_es(), actor_lr_scale=0.1)
    opt = model.policy.actor.optimizer
    assert opt.scale == 0.1 and opt.param_groups[0]["lr"] == model.lr_schedule(1)  # SB3 sets the lr as usual
    before = model.policy.actor.out.weight.detach().clone()
    model.policy.actor.out.weight.grad = torch.ones_like(before)
    opt.step()
    step = (model.policy.actor.out.weight.detach() - before).abs()
    np.testing.assert_allclose(step.numpy(), 0.1 * model.lr_schedule(1), rtol=0.02)  # float32 weights
    assert opt.param_groups[0]["lr"] == model.lr_schedule(1)


def test_the_shipped_tier_ppo_is_a_gated_policy_that_beats_holding_still():
    """``ppo`` on SlidingMassVibration-v0 loads safely by name (its provenance records the DAgger start)
    and, on two held-out seeds, does better than holding the block where it starts."""
    from beam_agents.evaluation.batch import episode_returns_batch

    env_id = "beam_env/SlidingMassVibration-v0"
    policy = load_sb3_policy("ppo", env_id)
    assert isinstance(policy.model.policy, GatedMlpPolicy) and policy.vecnormalize is not None
    assert policy.config["start"]["imitate"] == "oracle-lqr" and policy.env_kwargs["observe_modes"]
    seeds = [100, 101]
    agent = episode_returns_batch(env_id, policy.env_kwargs, seeds, lambda obs: policy.predict(obs)[0][:, 0])
    hold = episode_returns_batch(env_id, policy.env_kwargs, seeds, lambda obs: obs[:, 2])
    assert np.all(agent > hold)


def test_the_shipped_tier_sac_is_an_anchored_gated_policy_that_beats_holding_still():
    """``sac`` on SlidingMassVibration-v0 loads safely by name, keeps the student it started from (the
    file its provenance names, by sha256) as its anchor, and does better than holding the block still."""
    import hashlib

    import torch

    from beam_agents.evaluation.batch import episode_returns_batch
    from beam_agents.learned.es_policy import load_es_policy
    from beam_agents.learned.sb3_gated import GatedSACPolicy

    env_id = "beam_env/SlidingMassVibration-v0"
    policy = load_sb3_policy("sac", env_id)
    sac = policy.model.policy
    assert isinstance(sac, GatedSACPolicy) and sac.anchor > 0
    student_file = ROOT / "agents" / "pretrained" / "starts" / "dagger-student-SlidingMassVibration-v0.json"
    assert policy.config["start"]["sha256"] == hashlib.sha256(student_file.read_bytes()).hexdigest()
    student = load_es_policy(student_file)
    obs = _observations(student, 32)
    with torch.no_grad():
        kept = sac.actor.command(torch.as_tensor(obs), start=True).numpy()[:, 0]
    np.testing.assert_allclose(np.clip(kept, -1, 1), student.predict(obs)[0][:, 0], atol=2e-6)
    seeds = [100, 101]
    agent = episode_returns_batch(env_id, policy.env_kwargs, seeds, lambda o: policy.predict(o)[0][:, 0])
    hold = episode_returns_batch(env_id, policy.env_kwargs, seeds, lambda o: o[:, 2])
    assert np.all(agent > hold)
