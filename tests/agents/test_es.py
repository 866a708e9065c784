"""The ES policy (its file, its actions) and the ES trainer (its gradient, its determinism, its resume)."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

from beam_agents.evaluation.batch import constant_returns, episode_returns_batch
from beam_agents.evaluation.episodes import run_episode
from beam_agents.files.safe_loading import ModelFileError
from beam_agents.learned.es_policy import ESPolicy, MLPParams, load_es_policy, mlp_actions, save_es_policy
from beam_agents.registry import load_policy
from beam_agents.training.es import ESSettings, ESTrainer

ENV = "beam_env/SlidingMassVibration-v0"
KW = {"observe_vibration": True, "preview": 2, "horizon": 0.1}  # 20-step episodes


def _policy(seed=0, d=None, hidden=4, relative=0.3):
    env = gym.make(ENV, **KW)
    d = d or env.observation_space.shape[0]
    rng = np.random.default_rng(seed)
    theta = rng.normal(0, 0.3, MLPParams.n_weights(d, hidden))
    params = MLPParams.from_flat(theta, rng.normal(0, 1, d), rng.uniform(0.5, 2, d), hidden, relative)
    return ESPolicy(params, ENV, KW, provenance={"made": "test"})


def test_actions_by_hand():
    """The action is clip(x0 + relative tanh(w2 tanh(W1 [z, theta_dot z] + b1) + b2)), computed directly."""
    pol = _policy()
    p = pol.params
    obs = np.random.default_rng(1).normal(0, 1, (5, p.obs_size)).astype(np.float32)
    got, _ = pol.predict(obs)
    for row, a in zip(obs.astype(np.float64), got[:, 0], strict=True):
        z = np.clip((row - p.mean) / p.std, -10, 10)
        z = np.concatenate([z, row[6] * z])
        expected = np.clip(row[2] + p.relative * np.tanh(np.tanh(z @ p.w1 + p.b1) @ p.w2 + p.b2), -1, 1)
        assert a == pytest.approx(expected, abs=1e-6)
    single, _ = pol.predict(obs[0])
    assert single.shape == (1,) and single[0] == got[0, 0]
    with pytest.raises(ValueError, match="shape"):
        pol.predict(obs[:, :3])


def test_zero_output_holds_the_block():
    pol = _policy()
    pol.params.w2[:] = 0.0
    object.__setattr__(pol.params, "b2", 0.0)
    env = gym.make(ENV, **KW)
    out = run_episode(env, pol, 7)
    assert np.ptp(out["x0"]) < 1e-6  # the command is the achieved x0 (to float32 rounding)


def test_file_round_trip_and_registry_loader(tmp_path):
    pol = _policy()
    path = save_es_policy(tmp_path / "p.json", pol)
    back = load_es_policy(path)
    obs = np.random.default_rng(2).normal(0, 1, (4, pol.params.obs_size))
    np.testing.assert_array_equal(pol.predict(obs)[0], back.predict(obs)[0])
    assert back.env_kwargs == KW and back.provenance == {"made": "test"}
    loaded = load_policy(str(path), ENV)
    assert isinstance(loaded, ESPolicy)
    with pytest.raises(ValueError, match="made for"):
        load_policy(str(path), "beam_env/SlidingMassBeam-v0")


@pytest.mark.parametrize(
    "damage, message",
    [
        (lambda d: d.update(format="other"), "format"),
        (lambda d: d.update(w2=d["w2"][:-1]), "'w2' must have shape"),
        (lambda d: d.update(obs_std=[0.0] * len(d["obs_std"])), "obs_std"),
        (lambda d: d.update(b1=["a"] * len(d["b1"])), "'b1' must be an array of numbers"),
        (lambda d: d.update(relative=5), "relative"),
        (lambda d: d.pop("env_kwargs"), "env_kwargs"),
    ],
)
def test_damaged_files_are_refused_naming_the_field(tmp_path, damage, message):
    path = save_es_policy(tmp_path / "p.json", _policy())
    data = json.loads(path.read_text())
    damage(data)
    path.write_text(json.dumps(data))
    with pytest.raises(ModelFileError, match=message):
        load_es_policy(path)


def test_truncated_and_checksum(tmp_path):
    path = save_es_policy(tmp_path / "p.json", _policy())
    raw = path.read_bytes()
    with pytest.raises(ModelFileError, match="sha256"):
        load_es_policy(path, sha256="0" * 64)
    path.write_bytes(raw[: len(raw) // 2])
    with pytest.raises(ModelFileError, match="not JSON"):
        load_es_policy(path)


def test_population_actions_match_single_policies():
    pols = [_policy(seed=s) for s in range(3)]
    obs = np.random.default_rng(3).normal(0, 1, (3, 4, pols[0].params.obs_size))
    ps = [p.params for p in pols]
    p0 = ps[0]
    w = [np.stack([getattr(p, k) for p in ps]) for k in ("w1", "b1", "w2")]
    batch = mlp_actions(*w, np.array([p.b2 for p in ps]), obs, p0.mean, p0.std, p0.relative)
    for i, pol in enumerate(pols):
        pol.params.__dict__.update(mean=p0.mean, std=p0.std)
        np.testing.assert_allclose(batch[i], pol.predict(obs[i])[0][:, 0], atol=1e-6)


def test_batched_returns_equal_single_envs():
    seeds = [11, 12, 13]
    batch = constant_returns(ENV, KW, seeds, 3)
    for i, s in enumerate(seeds):
        for j, c in enumerate(np.linspace(-1, 1, 3)):
            env = gym.make(ENV, **KW)
            env.reset(seed=s)
            total, done = 0.0, False
            while not done:
                _, r, term, trunc, _ = env.step(np.array([c], np.float32))
                total, done = total + r, term or trunc
            assert batch[i, j] == total


def _trainer(**kw):
    s = ESSettings(population=4, episodes=2, pool=4, constants=3, hidden=3, eval_every=2, **kw)
    return ESTrainer(
        ENV, KW, s, [100_000 + i for i in range(4)], [200_000, 200_001], seed=5, log=lambda m: None
    )


def test_trainer_is_deterministic_and_resumes_bit_for_bit():
    a = _trainer()
    a.train(4)
    b = _trainer()
    b.train(2)
    state = json.loads(json.dumps(b.state_dict()))  # through JSON, as es_state.json
    c = ESTrainer(ENV, KW, b.s, b.train_seeds, b.eval_seeds, state=state, log=lambda m: None)
    c.train(4)
    np.testing.assert_array_equal(a.theta, c.theta)
    strip = lambda rows: [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]  # noqa: E731
    assert strip(a.history) == strip(c.history) and a.best["theta"] == c.best["theta"]
    assert len(a.history) == 2  # evaluated at generations 2 and 4


def test_trainer_references_are_the_best_constants():
    t = _trainer()
    grid = constant_returns(ENV, KW, t.train_seeds, 3)
    np.testing.assert_array_equal(t.train_reference, grid.max(axis=1))
    ev = t.evaluate()
    returns = episode_returns_batch(
        ENV, KW, t.eval_seeds, lambda obs: t.policy(best=False).predict(obs)[0][:, 0]
    )
    assert ev["mean_return"] == pytest.approx(returns.mean(), rel=1e-12)


def test_gradient_step_moves_toward_a_better_member(monkeypatch):
    """With fitness given by hand, the update is the antithetic rank estimate followed by Adam."""
    t = _trainer(fitness="mean-gain")
    theta0 = t.theta.copy()
    target = np.random.default_rng(0).normal(0, 1, theta0.size)
    monkeypatch.setattr(
        t, "_returns", lambda thetas, seeds: -np.abs(thetas @ target - 50.0)[:, None] * np.ones(len(seeds))
    )
    monkeypatch.setattr(t, "train_reference", -np.ones(t.s.pool))
    for _ in range(30):
        t.step()
    assert abs(t.theta @ target - 50.0) < abs(theta0 @ target - 50.0)


@pytest.mark.parametrize(
    "bad",
    [
        {"population": 3},
        {"episodes": 10, "pool": 4},
        {"sigma": 0},
        {"relative": 3},
        {"fitness": "x"},
        {"hidden": 0},
    ],
)
def test_bad_settings_name_the_field(bad):
    name = next(iter(bad))
    with pytest.raises(ValueError, match=name if name != "pool" else "episodes"):
        ESSettings(**bad)


def test_a_config_key_that_is_no_setting_is_refused():
    hp = {"env_kwargs": {}, "n_timesteps": 10, "n_envs": 4, "population": 4, "imitate_prak": "teacher"}
    with pytest.raises(ValueError, match=r"unknown es hyperparameter\(s\) \['imitate_prak'\]"):
        ESSettings.from_hyperparams(hp)
    assert ESSettings.from_hyperparams({k: v for k, v in hp.items() if k != "imitate_prak"}).population == 4


def test_envs_without_an_es_agent_say_so_and_why(monkeypatch):
    """No file: a clear error; an env deliberately left without one (NOT_SHIPPED_ES) gives its reason."""
    import beam_agents.registry as registry
    from beam_agents.training.es_run import shipped_es_file

    env_id = "beam_env/SlidingMassBeam-v0"
    assert not shipped_es_file(env_id).exists()
    with pytest.raises(ValueError, match="no shipped es agent for .*none trained for it"):
        load_policy("es", env_id)
    monkeypatch.setitem(registry.NOT_SHIPPED_ES, env_id, "not shipped: a reason")
    with pytest.raises(ValueError, match="not shipped: a reason"):
        load_policy("es", env_id)


def test_config_style_env_kwargs_make_the_env_and_stay_json():
    """An ``options`` mapping (as configs/es.yml would give it) makes PhysicsOptions for the env and
    is saved as given in the policy (its file stays JSON)."""
    kw = {**KW, "options": {"coriolis": False, "moving_mass": False}}
    s = ESSettings(population=2, episodes=1, pool=2, constants=2, hidden=2, eval_every=1)
    t = ESTrainer(ENV, kw, s, [300_000, 300_001], [300_002], seed=1, log=lambda m: None)
    t.train(1)
    assert t.policy().env_kwargs == kw
    json.dumps(t.policy().env_kwargs)
    plain = constant_returns(ENV, {**KW, "options": None}, [300_000], 2).max()
    from beam_env.physics import PhysicsOptions

    off = constant_returns(ENV, {**KW, "options": PhysicsOptions()}, [300_000], 2).max()
    assert t.train_reference[0] == off and off != plain  # the options took effect


def test_init_starts_the_search_from_a_policy_file(tmp_path):
    """``init``: the first centre is the file's policy (same actions), the search moves on from it."""
    a = _trainer()
    a.train(2)
    path = save_es_policy(tmp_path / "start.json", a.policy(best=False))
    b = _trainer(init=str(path))
    assert b.generation == 0
    np.testing.assert_array_equal(b.theta, a.theta)
    np.testing.assert_array_equal(b.mean, a.mean)
    obs = gym.make(ENV, **KW).reset(seed=7)[0]
    assert b.policy(best=False).predict(obs)[0] == a.policy(best=False).predict(obs)[0]
    b.train(2)
    assert not np.array_equal(b.theta, a.theta)


@pytest.mark.parametrize(
    "change, message",
    [({"hidden": 4}, "hidden 3, this run has 4"), ({"relative": 0.2}, "relative 0.3, this run has 0.2")],
)
def test_init_of_another_shape_is_refused(tmp_path, change, message):
    path = save_es_policy(tmp_path / "start.json", _trainer().policy(best=False))
    s = ESSettings(
        **{"population": 4, "episodes": 2, "pool": 4, "constants": 3, "hidden": 3, "eval_every": 2, **change},
        init=str(path),
    )
    with pytest.raises(ValueError, match=message):
        ESTrainer(ENV, KW, s, [100_000 + i for i in range(4)], [200_000], log=lambda m: None)


def test_init_that_is_not_an_es_file_is_refused(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    with pytest.raises(ValueError, match="init: .*bad.json"):
        _trainer(init=str(bad))
    with pytest.raises(ValueError, match="init: .*missing.json"):
        _trainer(init=str(tmp_path / "missing.json"))
    with pytest.raises(ValueError, match="init must be"):
        ESSettings(init=3)


def test_the_shipped_tier_agent_loads_by_name_and_beats_holding_still():
    """``es`` on SlidingMassVibration-v0: the shipped file, its provenance, its own env; on two
    held-out seeds it does better than holding the block where it starts."""
    from beam_agents.training.es_run import shipped_es_file

    env_id = "beam_env/SlidingMassVibration-v0"
    policy = load_policy("es", env_id)
    assert policy.env_id == env_id and policy.env_kwargs["observe_modes"]
    prov = policy.provenance
    assert prov["command"].startswith("python train.py --algo es") and prov["validation"]["seeds"]
    assert shipped_es_file(env_id).name == "es-SlidingMassVibration-v0.json"
    seeds = [100, 101]
    agent = episode_returns_batch(env_id, policy.env_kwargs, seeds, lambda obs: policy.predict(obs)[0][:, 0])
    hold = episode_returns_batch(env_id, policy.env_kwargs, seeds, lambda obs: obs[:, 2])
    assert np.all(agent > hold)
    from beam_agents.registry import shipped_agents  # what evaluate.py runs by default beside the baselines

    assert shipped_agents(env_id) == ["ppo", "sac", "es"]
    assert shipped_agents("beam_env/MovableSupportVibration-v0") == ["ppo", "sac", "es"]


def test_imitation_starts_the_search_and_is_deterministic():
    """``imitate="oracle-lqr"``: DAgger gives the first centre (evaluated as generation 0, so it can
    be the best), the rounds are recorded in the state, and two runs give the same bits."""

    def run():
        s = ESSettings(
            population=2, episodes=1, pool=3, constants=2, hidden=3, eval_every=1, relative=0.03,
            imitate="oracle-lqr", imitate_rounds=1, imitate_episodes=2, imitate_epochs=2,
        )  # fmt: skip
        t = ESTrainer(ENV, KW, s, [400_000, 400_001, 400_002], [400_010], seed=3, log=lambda m: None)
        t.train(1)
        return t

    a, b = run(), run()
    assert [r["round"] for r in a.imitation] == [0, 1] and a.imitation[0]["samples"] == 2 * 20
    assert [r["generation"] for r in a.history] == [0, 1]
    np.testing.assert_array_equal(a.theta, b.theta)
    assert a.state_dict()["imitation"] == a.imitation
    with pytest.raises(ValueError, match="init and imitate"):
        ESSettings(init="x.json", imitate="oracle-lqr")
    with pytest.raises(ValueError, match="imitate must be one of"):
        ESSettings(imitate="teacher")
    with pytest.raises(ValueError, match="imitate_rounds"):
        ESSettings(imitate="oracle-lqr", imitate_rounds=0)


def test_the_dagger_students_torch_forward_is_the_policys_numpy_forward():
    """imitation._Student fits the MLP in torch; its output times relative, added to x0, must be the
    command beam_agents.learned.es_policy.mlp_actions gives with the same flat weights."""
    import torch

    from beam_agents.training.imitation import _Student

    d, hidden, rel = 7, 5, 0.3
    rng = np.random.default_rng(4)
    obs = rng.normal(0, 2, (11, d))
    obs[:, 2] = rng.uniform(-0.5, 0.5, 11)  # x0, in action units
    mean, std = rng.normal(0, 1, d), rng.uniform(0.5, 2, d)
    net = _Student(mean, std, hidden, seed=3)
    with torch.no_grad():
        out = net(torch.tensor(obs, dtype=torch.float64)).numpy()
    p = MLPParams.from_flat(net.flat(), mean, std, hidden, rel)
    a = mlp_actions(p.w1[None], p.b1[None], p.w2[None], np.array([p.b2]), obs[None], mean, std, rel)[0]
    np.testing.assert_allclose(a, np.clip(obs[:, 2] + rel * out, -1, 1), rtol=1e-12, atol=1e-12)


def test_the_shipped_support_agent_started_from_the_committed_student_and_beats_holding_still():
    """``es`` on MovableSupportVibration-v0: taught by oracle-rollout (the committed student, named by
    its sha256 in the provenance), then ES; on two held-out seeds it does better than holding still."""
    import hashlib
    from pathlib import Path

    env_id = "beam_env/MovableSupportVibration-v0"
    policy = load_policy("es", env_id)
    starts = Path(__file__).resolve().parents[2] / "agents" / "pretrained" / "starts"
    student = starts / "dagger-student-MovableSupportVibration-v0.json"
    assert policy.provenance["init"]["sha256"] == hashlib.sha256(student.read_bytes()).hexdigest()
    assert load_es_policy(student).provenance["made_by"] == "DAgger from oracle-rollout"
    seeds = [100, 101]
    agent = episode_returns_batch(env_id, policy.env_kwargs, seeds, lambda obs: policy.predict(obs)[0][:, 0])
    hold = episode_returns_batch(env_id, policy.env_kwargs, seeds, lambda obs: obs[:, 2])
    assert np.all(agent > hold)


def test_the_layout_follows_the_observation_and_travels_with_the_file(tmp_path):
    """On -v1 the MLP reads x0 (the encoder) and theta_dot at their -v1 entries; the file records
    them (a -v0 file stays without them) and a policy acts on them."""
    from beam_agents.learned.es_policy import GATE, X0, obs_layout

    v1 = "beam_env/SlidingMassVibration-v1"
    names = gym.make(v1, n_grid=101).unwrapped.config.observation_names()
    assert obs_layout(v1, {"history": 2}) == (names.index("x0"), names.index("theta_dot")) == (3, 7)
    assert obs_layout(ENV, KW) == (X0, GATE)
    d, h, rel = len(names), 4, 0.2
    rng = np.random.default_rng(0)
    theta = rng.normal(0, 0.3, MLPParams.n_weights(d, h))
    p = MLPParams.from_flat(theta, np.zeros(d), np.ones(d), h, rel, 3, 7)
    pol = ESPolicy(p, v1, {})
    back = load_es_policy(save_es_policy(tmp_path / "v1.json", pol))
    assert (back.params.x0_index, back.params.gate_index) == (3, 7)
    obs = rng.normal(0, 0.3, (5, d))
    a = pol.predict(obs)[0][:, 0]
    np.testing.assert_array_equal(a, back.predict(obs)[0][:, 0])
    assert np.all(np.abs(a - np.clip(obs[:, 3], -1, 1)) <= rel + 1e-6)  # relative to the encoder entry
    old = json.loads(save_es_policy(tmp_path / "v0.json", _policy()).read_text())
    assert "x0_index" not in old and "gate_index" not in old


def test_constant_returns_in_chunks_equal_one_batch(monkeypatch):
    """constant_returns splits its beams into vector envs of at most MAX_BEAMS: the same numbers."""
    import beam_agents.evaluation.batch as es

    seeds = [700, 701, 702, 703, 704]
    whole = constant_returns(ENV, {**KW, "horizon": 0.2}, seeds, 5)
    monkeypatch.setattr(es, "MAX_BEAMS", 10)  # two seeds (10 beams) per env
    np.testing.assert_array_equal(constant_returns(ENV, {**KW, "horizon": 0.2}, seeds, 5), whole)


def test_the_v1_ids_say_why_they_have_no_es_agent():
    for env_id in ("beam_env/SlidingMassVibration-v1", "beam_env/MovableSupportVibration-v1"):
        with pytest.raises(ValueError, match="not shipped: the -v0 tier's recipe"):
            load_policy("es", env_id)
