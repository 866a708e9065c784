"""PPO from RLlib (Ray) on a beam_env id, with N env runners: the scale-out a user with a cluster takes.

    python examples/rllib_ppo.py                                            # 2 runners, SlidingMassBeam-v0
    python examples/rllib_ppo.py --env beam_env/SlidingMassVibration-v1 --iterations 20
    python examples/rllib_ppo.py --env-creator --runners 4 --address auto  # a running Ray cluster

RLlib lives in its own venv: ray[rllib] 2.61 pins gymnasium 1.2.2, the project's other pins take 1.4
(``pip install -c constraints-rllib.txt -e ".[dev,rllib]"``; beam_env works on both). Each env runner
is a fresh Python process that never imported beam_env, so the env is named ``beam_env:beam_env/ID``
(the prefix makes ``gym.make`` import the package in the runner) or, with ``--env-creator``, made by
a registered creator that imports it. A bare ``beam_env/ID`` fails in every runner with
``NamespaceNotFound``.

The script reads top to bottom: start Ray, configure PPO (RLlib's new API stack), train, print each
iteration's mean episode return of the runners (the env's own reward: minus the squared tip
deflection per step over y_ref^2), stop. Nothing here is tuned: it shows the loop runs.
"""

from __future__ import annotations

import argparse
import time


def env_creator(env_config: dict):
    """What each env runner calls with ``--env-creator``: import beam_env there, then make the env."""
    import gymnasium as gym

    import beam_env  # noqa: F401 - registers the ids in this runner's process

    config = dict(env_config)
    return gym.make(config.pop("id"), **config)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--env", default="beam_env/SlidingMassBeam-v0", help="a beam_env id")
    p.add_argument("--runners", type=int, default=2, help="env runners (Ray actors sampling episodes)")
    p.add_argument("--iterations", type=int, default=3, help="PPO iterations")
    p.add_argument("--batch", type=int, default=800, help="env steps per iteration")
    p.add_argument("--env-creator", action="store_true", help="register a creator instead of beam_env:ID")
    p.add_argument("--address", default=None, help="a Ray cluster's address (default: a local Ray)")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)

    # 1. Ray: a local one on this machine's cores, or the cluster at --address
    import ray
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.tune.registry import register_env

    ray.init(address=args.address, include_dashboard=False, log_to_driver=False)

    # 2. PPO: the env by its beam_env: id (or a registered creator), N runners, small batches
    if args.env_creator:
        register_env("beam_env_creator", env_creator)
        env, env_config = "beam_env_creator", {"id": args.env}
    else:
        env, env_config = f"beam_env:{args.env.split(':')[-1]}", {}
    config = (
        PPOConfig()
        .environment(env, env_config=env_config)
        .env_runners(num_env_runners=args.runners, num_envs_per_env_runner=1, rollout_fragment_length="auto")
        .training(
            train_batch_size_per_learner=args.batch,
            minibatch_size=min(200, args.batch),
            num_epochs=2,
            lr=3e-4,
        )
        .debugging(seed=args.seed)
    )
    algo = config.build_algo()

    # 3. train: one line per iteration
    start = time.perf_counter()
    for i in range(1, args.iterations + 1):
        result = algo.train()
        runners = result["env_runners"]
        ret = runners.get("episode_return_mean", float("nan"))
        steps = runners.get("num_env_steps_sampled_lifetime", 0)
        wall = time.perf_counter() - start
        print(f"iteration {i}: {steps} env steps, mean episode return {ret:.1f} ({wall:.0f} s)")

    # 4. stop
    algo.stop()
    ray.shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
