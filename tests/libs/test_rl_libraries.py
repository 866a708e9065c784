"""The envs through the RL libraries people bring, each by its own standard entry, a few hundred steps
(the optional extra ``.[libs]``, which ``.ci/run`` installs; each test is skipped without its library).

TorchRL: ``GymEnv`` on a ``beam_env:`` id and its collector, and ``GymWrapper`` over the native vector
env (TorchRL takes a vector env whose autoreset mode is ``SameStep``). skrl: ``wrap_env`` detecting
the native vector env and the single env by itself. CleanRL: the env stack and loop of its
``ppo_continuous_action.py`` on a ``SyncVectorEnv``. Tianshou: its PPO, vector collector and one update.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import beam_env  # noqa: F401  (registers the ids)

ENV = "beam_env/SlidingMassBeam-v0"
SHORT = {"horizon": 0.1, "n_grid": 101}  # 20 steps an episode: several autoresets in a few hundred


def _collected_frames(env, frames_per_batch: int, total_frames: int) -> int:
    """The frames TorchRL's Collector gathers from ``env`` with a random policy."""
    from torchrl.collectors import Collector

    collector = Collector(env, policy=None, frames_per_batch=frames_per_batch, total_frames=total_frames)
    frames = sum(batch.numel() for batch in collector)
    collector.shutdown()
    return frames


def test_torchrl_gymenv_and_its_collector():
    pytest.importorskip("torchrl")
    from torchrl.envs import GymEnv

    env = GymEnv(f"beam_env:{ENV}", **SHORT)  # TorchRL retries without the keywords an env refuses
    rollout = env.rollout(50, break_when_any_done=False)
    assert rollout.batch_size == (50,) and rollout["next", "reward"].shape == (50, 1)
    assert int(rollout["next", "truncated"].sum()) == 2  # two 20-step episodes ended
    assert _collected_frames(env, 100, 300) == 300


def test_torchrl_wraps_the_native_vector_env_in_same_step_mode():
    pytest.importorskip("torchrl")
    from torchrl.envs import GymWrapper

    native = gym.make_vec(ENV, 4, vectorization_mode="vector_entry_point", autoreset_mode="SameStep", **SHORT)
    env = GymWrapper(native)
    assert env.batch_size == (4,)
    rollout = env.rollout(30, break_when_any_done=False)
    assert rollout.batch_size == (4, 30) and int(rollout["next", "done"].sum()) == 4
    assert _collected_frames(env, 200, 400) == 400


def test_skrl_wrap_env_detects_the_native_vector_env_and_the_single_env():
    pytest.importorskip("skrl")
    torch = pytest.importorskip("torch")
    from skrl.envs.wrappers.torch import wrap_env

    runs = {}
    for mode in ("vector_entry_point", "sync"):  # the native vector env, and Gymnasium's over single envs
        vec = gym.make_vec(ENV, 4, vectorization_mode=mode, **SHORT)
        vec.reset(seed=3)  # seeded here: skrl's reset takes no seed (its next reset continues these)
        env = wrap_env(vec)
        assert env.num_envs == 4
        obs, _ = env.reset()
        rewards, ends = [], 0
        for _ in range(100):
            obs, reward, terminated, truncated, _ = env.step(torch.zeros((4, 1)))
            rewards.append(reward.numpy().copy())
            ends += int(truncated.sum())
        assert obs.shape == (4, 9) and reward.shape == (4, 1)
        runs[mode] = (np.concatenate(rewards), ends)
    # NextStep autoreset: an episode of 20 steps takes 21 calls (its reset step), 4 episodes a beam
    assert runs["vector_entry_point"][1] == runs["sync"][1] == 4 * 4
    np.testing.assert_array_equal(runs["vector_entry_point"][0], runs["sync"][0])
    single = wrap_env(gym.make(ENV, **SHORT))
    obs, _ = single.reset()
    for _ in range(20):
        obs, reward, terminated, truncated, _ = single.step(torch.zeros((1, 1)))
    assert bool(truncated.all())


def test_cleanrl_ppo_continuous_env_stack_and_loop():
    """CleanRL's ``make_env`` of ``ppo_continuous_action.py`` (its wrappers, in its order) and its loop."""
    gamma = 0.99

    def make_env():
        def thunk():
            env = gym.make(ENV, **SHORT)
            env = gym.wrappers.FlattenObservation(env)
            env = gym.wrappers.RecordEpisodeStatistics(env)
            env = gym.wrappers.ClipAction(env)
            env = gym.wrappers.NormalizeObservation(env)
            env = gym.wrappers.TransformObservation(
                env, lambda obs: np.clip(obs, -10, 10), env.observation_space
            )
            env = gym.wrappers.NormalizeReward(env, gamma=gamma)
            env = gym.wrappers.TransformReward(env, lambda reward: np.clip(reward, -10, 10))
            return env

        return thunk

    envs = gym.vector.SyncVectorEnv([make_env() for _ in range(4)])
    assert isinstance(envs.single_action_space, gym.spaces.Box)
    next_obs, _ = envs.reset(seed=1)
    rng = np.random.default_rng(0)
    episodes = []
    for _ in range(100):
        action = rng.uniform(-1.5, 1.5, (4, 1)).astype(np.float32)  # ClipAction clips it, as in CleanRL
        next_obs, reward, terminations, truncations, infos = envs.step(action)
        assert np.isfinite(next_obs).all() and np.isfinite(reward).all()
        if "episode" in infos:
            episodes += list(infos["episode"]["l"][infos["_episode"]])
    envs.close()
    assert episodes and set(episodes) == {20}


def test_tianshou_vector_collector_and_a_ppo_update():
    """Tianshou 2.0's PPO as its examples build it (Pendulum's continuous actor and critic), its vector
    collector over a ``DummyVectorEnv`` of the env (the single env is Tianshou's unit), and one update."""
    pytest.importorskip("tianshou")
    torch = pytest.importorskip("torch")
    from tianshou.algorithm.algorithm_base import policy_within_training_step
    from tianshou.algorithm.modelfree.ppo import PPO
    from tianshou.algorithm.modelfree.reinforce import ProbabilisticActorPolicy
    from tianshou.algorithm.optim import AdamOptimizerFactory
    from tianshou.data import Collector, VectorReplayBuffer
    from tianshou.env import DummyVectorEnv
    from tianshou.utils.net.common import Net
    from tianshou.utils.net.continuous import ContinuousActorProbabilistic, ContinuousCritic

    torch.manual_seed(0)
    envs = DummyVectorEnv([lambda: gym.make(ENV, **SHORT) for _ in range(4)])
    envs.seed(0)
    obs_space, act_space = envs.observation_space[0], envs.action_space[0]
    net = Net(state_shape=obs_space.shape, hidden_sizes=(16, 16))
    actor = ContinuousActorProbabilistic(preprocess_net=net, action_shape=act_space.shape, unbounded=True)
    critic = ContinuousCritic(preprocess_net=Net(state_shape=obs_space.shape, hidden_sizes=(16, 16)))

    def dist(loc_scale):
        loc, scale = loc_scale
        return torch.distributions.Independent(torch.distributions.Normal(loc, scale), 1)

    # the env's actions are in [-1, 1] already: clipped, not scaled (scaling warns for max_action=1)
    policy = ProbabilisticActorPolicy(actor=actor, dist_fn=dist, action_space=act_space, action_scaling=False)
    algorithm = PPO(policy=policy, critic=critic, optim=AdamOptimizerFactory(lr=1e-3))
    collector = Collector(algorithm, envs, VectorReplayBuffer(400, len(envs)))
    collector.reset()
    stats = collector.collect(n_step=400)
    assert stats.n_collected_steps == 400
    assert stats.n_collected_episodes >= 16 and set(stats.lens) == {20}  # 20-step episodes, autoreset
    assert np.isfinite(stats.returns).all() and (stats.returns < 0).all()
    before = [p.detach().clone() for p in actor.parameters()]
    with policy_within_training_step(policy):  # what Tianshou's trainer does around an update
        algorithm.update(buffer=collector.buffer, batch_size=100, repeat=1)
    assert any(not torch.equal(a, b.detach()) for a, b in zip(before, actor.parameters(), strict=True))
    envs.close()
