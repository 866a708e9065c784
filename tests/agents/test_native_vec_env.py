"""beam_agents.native_vec_env.NativeVecEnv: the same numbers as DummyVecEnv over single envs, step by step.

The reference is what train.py and make_vec_env build: ``DummyVecEnv`` of ``Monitor(gym.make(id))``
(inside ``ActionRepeat`` when decisions hold ``repeat`` steps), env i reset(seed=s + i) first. Short
episodes (``horizon=0.1``: 20 steps) so that a few dozen steps cross several autoresets.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

import beam_env  # noqa: F401 - registers the ids
from beam_agents.native_vec_env import NativeVecEnv, has_native_vector_env
from beam_env.envs.wrappers import ActionRepeat

SUPPORT = "beam_env/MovableSupportBeam-v0"
MASS = "beam_env/SlidingMassBeam-v0"
KWARGS = {"horizon": 0.1}  # 20 steps per episode


def dummy_vec_env(
    env_id: str, n: int, seed: int, repeat: int, monitor_dir=None, kwargs: dict | None = None
) -> DummyVecEnv:
    def factory(rank: int):
        def make() -> gym.Env:
            env = gym.make(env_id, **(KWARGS if kwargs is None else kwargs))
            env = Monitor(env, None if monitor_dir is None else str(monitor_dir / str(rank)))
            return ActionRepeat(env, repeat) if repeat > 1 else env

        return make

    venv = DummyVecEnv([factory(i) for i in range(n)])
    venv.seed(seed)
    return venv


def assert_same_infos(got: list[dict], want: list[dict]) -> None:
    assert len(got) == len(want)
    for g, w in zip(got, want, strict=True):
        g, w = dict(g), dict(w)
        assert set(g) == set(w), (sorted(g), sorted(w))
        if "terminal_observation" in w:
            to_g, to_w = g.pop("terminal_observation"), w.pop("terminal_observation")
            assert to_g.dtype == to_w.dtype and to_g.shape == to_w.shape
            np.testing.assert_array_equal(to_g, to_w)
        if "episode" in w:
            eg, ew = g.pop("episode"), w.pop("episode")
            assert set(eg) == set(ew) == {"r", "l", "t"}
            assert eg["r"] == ew["r"] and eg["l"] == ew["l"]  # "t" is wall time
            assert type(eg["l"]) is int and type(eg["r"]) is float
        assert g == w
        for k, v in g.items():
            assert type(v) is type(w[k]), k


def actions_for(rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.uniform(-1.3, 1.3, size=(n, 1)).astype(np.float32)  # some outside [-1, 1]: clipped alike


def run_both(
    env_id: str, n: int, repeat: int, steps: int, seed: int = 7, min_episodes: int = 3, kwargs=None
) -> tuple[NativeVecEnv, DummyVecEnv]:
    kwargs = KWARGS if kwargs is None else kwargs
    native = NativeVecEnv(env_id, n_envs=n, seed=seed, env_kwargs=kwargs, repeat=repeat)
    dummy = dummy_vec_env(env_id, n, seed, repeat, kwargs=kwargs)
    np.testing.assert_array_equal(native.reset(), dummy.reset())
    assert_same_infos(native.reset_infos, dummy.reset_infos)
    rng = np.random.default_rng(0)
    episodes = 0
    methods = ("get_episode_rewards", "get_episode_lengths", "get_total_steps")
    for _ in range(steps):
        a = actions_for(rng, n)
        got, want = native.step(a), dummy.step(a)
        obs, rew, done, infos = got
        assert obs.dtype == want[0].dtype == np.float32 and obs.shape == want[0].shape
        np.testing.assert_array_equal(obs, want[0])
        assert rew.dtype == want[1].dtype == np.float32
        np.testing.assert_array_equal(rew, want[1])
        assert done.dtype == want[2].dtype
        np.testing.assert_array_equal(done, want[2])
        assert_same_infos(infos, want[3])
        if want[2].any():
            assert_same_infos([native.reset_infos[i] for i in range(n)], dummy.reset_infos)
        episodes += int(want[2].sum())
        for method in methods:  # Monitor's statistics (train.py counts its CSV rows with them)
            assert native.env_method(method) == dummy.env_method(method), method
    assert episodes >= min_episodes * n  # autoresets crossed
    return native, dummy


@pytest.mark.parametrize(
    ("env_id", "repeat"),
    [(SUPPORT, 1), (MASS, 1), (SUPPORT, 3), (MASS, 3), (MASS, 10)],
)
def test_equal_to_dummy_vec_env_across_autoresets(env_id: str, repeat: int) -> None:
    """Observations, float32 rewards, dones and infos (terminal_observation, TimeLimit.truncated,
    Monitor's episode) step by step; repeat 3 ends each 20-step episode inside a decision."""
    per_episode = -(-20 // repeat)
    native, dummy = run_both(env_id, 3, repeat, steps=3 * per_episode + 2)
    native.close()
    dummy.close()


@pytest.mark.parametrize(
    ("env_id", "kwargs", "repeat"),
    [
        (MASS, {"scenario": "pick-and-release"}, 7),  # payload changes inside decisions
        ("beam_env/MovableSupportVibration-v0", {"horizon": 0.1}, 1),
        ("beam_env/SlidingMassVibration-v0", {"horizon": 0.1}, 3),
    ],
)
def test_equal_on_other_scenarios_and_the_vibration_tier(env_id: str, kwargs: dict, repeat: int) -> None:
    native = NativeVecEnv(env_id, n_envs=1, env_kwargs=kwargs)
    per_episode = -(-native.native.config.n_steps // repeat)
    run_both(env_id, 3, repeat, steps=2 * per_episode + 2, min_episodes=2, kwargs=kwargs)


def test_beams_out_of_step_reset_one_at_a_time() -> None:
    """A beam reset early (the others mid-episode) ends its episodes at other steps than the rest:
    each is reset alone at its end, and a decision that ends one beam's episode holds the others on."""
    native = NativeVecEnv(MASS, n_envs=3, seed=3, env_kwargs=KWARGS, repeat=3)
    dummy = dummy_vec_env(MASS, 3, 3, 3)
    native.reset()
    dummy.reset()
    rng = np.random.default_rng(1)
    for _ in range(2):
        a = actions_for(rng, 3)
        native.step(a)
        dummy.step(a)
    # beam 1 starts a new episode now (its generator continued), as the single env's reset() would
    obs_n, _ = native.native.reset(options={"reset_mask": np.array([False, True, False])})
    obs_d, _ = dummy.envs[1].reset()
    np.testing.assert_array_equal(obs_n[1], obs_d)
    ends = set()
    for _ in range(25):
        a = actions_for(rng, 3)
        got, want = native.step(a), dummy.step(a)
        for x, y in zip(got[:3], want[:3], strict=True):
            np.testing.assert_array_equal(x, y)
        assert_same_infos(got[3], want[3])
        if want[2].any():
            ends.add(tuple(want[2].tolist()))
    assert (True, False, True) in ends and (False, True, False) in ends


def test_seeds_as_sb3_seeds_them() -> None:
    """seed(s) seeds env i with s + i at the next reset; fixed_seeds ignores it; rng_state and
    set_rng_state (train.py's per-env methods) continue a generator as a single env's would."""
    venv = NativeVecEnv(SUPPORT, n_envs=2, seed=5, env_kwargs=KWARGS)
    assert venv.seed(11) == [11, 12]
    obs = venv.reset()
    ref = [gym.make(SUPPORT, **KWARGS).reset(seed=s)[0] for s in (11, 12)]
    np.testing.assert_array_equal(obs, np.stack(ref))
    fixed = NativeVecEnv(SUPPORT, n_envs=2, seed=5, env_kwargs=KWARGS, fixed_seeds=True)
    fixed.seed(11)
    ref = [gym.make(SUPPORT, **KWARGS).reset(seed=s)[0] for s in (5, 6)]
    np.testing.assert_array_equal(fixed.reset(), np.stack(ref))
    states = fixed.env_method("rng_state")
    single = gym.make(SUPPORT, **KWARGS)
    single.reset(seed=6)
    assert states[1] == single.unwrapped.np_random.bit_generator.state
    # a fresh adapter given those states starts each env's next episode from them (train.py's resume)
    resumed = NativeVecEnv(SUPPORT, n_envs=2, seed=999, env_kwargs=KWARGS, fixed_seeds=True)
    for i, s in enumerate(states):
        resumed.env_method("set_rng_state", s, indices=[i])
    np.testing.assert_array_equal(resumed.reset()[1], single.reset()[0])
    assert fixed.get_attr("np_random", indices=1)[0].bit_generator.state == states[1]
    assert fixed.get_attr("observation_space") == [single.observation_space] * 2
    assert fixed.get_attr("dt") == [single.unwrapped.dt] * 2
    assert fixed.get_attr("spec", indices=[0]) == [single.spec]
    assert fixed.env_is_wrapped(Monitor) == [True, True] and fixed.env_is_wrapped(ActionRepeat) == [False] * 2
    assert NativeVecEnv(MASS, n_envs=1, env_kwargs=KWARGS, repeat=10).env_is_wrapped(ActionRepeat) == [True]
    with pytest.raises(AttributeError, match="no per-env method"):
        fixed.env_method("nope")
    with pytest.raises(ValueError, match="no native vector env"):
        NativeVecEnv("Pendulum-v1")
    assert has_native_vector_env(MASS) and not has_native_vector_env("Pendulum-v1")
    assert not has_native_vector_env("NoSuchEnv-v0")


def test_monitor_files_match_monitor(tmp_path) -> None:
    """{i}.monitor.csv: the rows Monitor writes (but the wall times)."""
    import csv

    native = NativeVecEnv(MASS, n_envs=2, seed=0, env_kwargs=KWARGS, repeat=3, monitor_dir=tmp_path / "n")
    dummy = dummy_vec_env(MASS, 2, 0, 3, monitor_dir=tmp_path / "d")
    native.reset()
    dummy.reset()
    rng = np.random.default_rng(2)
    for _ in range(15):
        a = actions_for(rng, 2)
        native.step(a)
        dummy.step(a)
    native.close()
    dummy.close()

    def rows(path):
        with open(path) as handle:
            header = handle.readline()
            return header, [(r["r"], r["l"]) for r in csv.DictReader(handle)]

    for i in range(2):
        hn, rn = rows(tmp_path / "n" / f"{i}.monitor.csv")
        hd, rd = rows(tmp_path / "d" / f"{i}.monitor.csv")
        assert rn == rd and len(rn) == 2
        assert hn.startswith("#{") and '"env_id": "beam_env/SlidingMassBeam-v0"' in hn and '"env_id"' in hd


def test_ppo_learns_on_it_with_vecnormalize() -> None:
    from stable_baselines3 import PPO
    from stable_baselines3.common.evaluation import evaluate_policy

    venv = VecNormalize(NativeVecEnv(MASS, n_envs=4, seed=0, env_kwargs=KWARGS, repeat=3))
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=2, seed=0, device="cpu")
    model.learn(256)
    assert model.num_timesteps == 256
    assert len(model.ep_info_buffer) >= 4 and all(e["l"] == 20 for e in model.ep_info_buffer)
    venv.training = False
    mean, _ = evaluate_policy(model, venv, n_eval_episodes=4)
    assert np.isfinite(mean)


def test_sac_learns_on_it() -> None:
    from stable_baselines3 import SAC

    venv = NativeVecEnv(SUPPORT, n_envs=2, seed=0, env_kwargs=KWARGS)
    model = SAC("MlpPolicy", venv, learning_starts=20, batch_size=16, seed=0, device="cpu")
    model.learn(60)
    assert model.num_timesteps == 60 and len(model.ep_info_buffer) >= 2
