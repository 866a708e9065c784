"""Training throughput: environment steps per second of PPO and SAC with the shipped configs.

    python benchmarks/train_speed.py              # writes benchmarks/results/train_speed.json
    python benchmarks/train_speed.py --quick      # fewer steps (a smoke test of the script)

Measures on this machine, with one torch thread (train.py's default) and the hyperparameters of
configs/ppo.yml and configs/sac.yml for each env:

1. the single env alone (random actions), steps/s;
2. PPO: ``learn`` over whole rollouts (n_steps x n_envs steps each) after one warm-up rollout, with
   DummyVecEnv (what train.py uses) and SubprocVecEnv (for the record: why not);
3. SAC: ``learn`` after its warm-up (learning_starts), i.e. with a gradient step every train_freq;
4. the wall time of the shipped agents' training, read from their provenance files
   (agents/pretrained/{algo}-{EnvName}.json, written when they were trained).

A config whose ``env_wrapper`` is ActionRepeat makes each agent step ``repeat`` env steps (the
agent decides every ``repeat`` dt): both rates are reported, ``steps_per_s`` (agent steps, SB3's
timesteps) and ``env_steps_per_s`` (env steps = agent steps x repeat, what the budget is in).

Evaluation and checkpoints are not included in 2-3 (train.py adds them: about 1 s per evaluation
of 10 episodes). The machine is shared: the load average at the start is recorded with the numbers.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import gymnasium as gym
import torch

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import beam_env  # noqa: E402, F401 - registers the ids
from agents.sb3_policy import PRETRAINED_DIR, SHIPPED, env_name  # noqa: E402

OUT = ROOT / "benchmarks" / "results" / "train_speed.json"


def _train_module():
    import importlib.util

    spec = importlib.util.spec_from_file_location("train_script", ROOT / "train.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


train = _train_module()


def env_speed(env_id: str, seconds: float) -> float:
    env = gym.make(env_id)
    env.reset(seed=0)
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        n += 1
        if terminated or truncated:
            env.reset()
    return n / (time.perf_counter() - t0)


def make_model(algo: str, env_id: str, vec: str = "dummy"):
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv, VecNormalize

    hp = train.read_hyperparams(ROOT / "configs" / f"{algo}.yml", env_id)
    venv = make_vec_env(
        env_id,
        n_envs=int(hp.get("n_envs", 1)),
        seed=0,
        env_kwargs=hp.get("env_kwargs") or {},
        vec_env_cls=SubprocVecEnv if vec == "subproc" else None,
        wrapper_class=lambda env: train.wrap_decisions(env, hp),
    )
    nkw = train.normalize_kwargs(hp)
    if nkw is not None:
        venv = VecNormalize(venv, **nkw)
    cls = {"ppo": PPO, "sac": SAC}[algo]
    return cls(
        hp.get("policy", "MlpPolicy"), venv, seed=0, device="cpu", verbose=0, **train.algo_kwargs(hp)
    ), hp


def ppo_speed(env_id: str, rollouts: int, vec: str = "dummy") -> dict:
    model, hp = make_model("ppo", env_id, vec)
    per_rollout = int(hp["n_steps"]) * int(hp.get("n_envs", 1))
    model.learn(per_rollout)  # warm-up: first rollout and update
    t0 = time.perf_counter()
    model.learn(rollouts * per_rollout, reset_num_timesteps=False)
    wall = time.perf_counter() - t0
    model.get_env().close()
    repeat = train.decision_repeat(hp)
    return {
        "steps": rollouts * per_rollout,
        "wall_s": wall,
        "steps_per_s": rollouts * per_rollout / wall,
        "action_repeat": repeat,
        "env_steps_per_s": rollouts * per_rollout * repeat / wall,
        "n_envs": int(hp.get("n_envs", 1)),
        "vec_env": vec,
    }


def sac_speed(env_id: str, steps: int) -> dict:
    model, hp = make_model("sac", env_id)
    n_envs = int(hp.get("n_envs", 1))
    model.learn(int(hp.get("learning_starts", 100)) + 10 * n_envs)  # warm-up: random steps, first updates
    t0 = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    wall = time.perf_counter() - t0
    done = int(model.num_timesteps)
    model.get_env().close()
    gradient_steps = int(hp.get("gradient_steps", 1))
    repeat = train.decision_repeat(hp)
    return {
        "steps": steps,
        "wall_s": wall,
        "steps_per_s": steps / wall,
        "action_repeat": repeat,
        "env_steps_per_s": steps * repeat / wall,
        "n_envs": n_envs,
        "gradient_steps_per_s": steps / n_envs * gradient_steps / wall,
        "num_timesteps": done,
    }


def shipped_training() -> dict:
    out = {}
    for name, info in SHIPPED.items():
        for env_id in beam_env.ENV_IDS:
            meta = PRETRAINED_DIR / f"{info['algo']}-{env_name(env_id)}.json"
            if meta.is_file():
                data = json.loads(meta.read_text())
                out[f"{name}/{env_id}"] = {
                    k: data.get(k)
                    for k in (
                        "command",
                        "num_timesteps",
                        "env_steps",
                        "wall_s",
                        "steps_per_s",
                        "env_steps_per_s",
                        "machine",
                        "date",
                    )  # fmt: skip
                }
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--quick", action="store_true", help="fewer steps (checks the script, not the machine)"
    )
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args()
    torch.set_num_threads(1)
    rollouts, sac_steps, env_seconds = (1, 200, 0.5) if args.quick else (4, 2000, 5.0)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    results: dict = {
        "command": "python benchmarks/train_speed.py" + (" --quick" if args.quick else ""),
        "machine": {
            "cpus": os.cpu_count(),
            "platform": platform.platform(),
            "python": platform.python_version(),
            "torch": str(torch.__version__),
            "torch_threads": torch.get_num_threads(),
            "load_average_1min_at_start": load,
        },
        "envs": {},
    }
    for env_id in beam_env.ENV_IDS:
        r = {"env_alone_steps_per_s": env_speed(env_id, env_seconds)}
        r["ppo"] = ppo_speed(env_id, rollouts)
        r["sac"] = sac_speed(env_id, sac_steps)
        results["envs"][env_id] = r
        ppo, sac = r["ppo"], r["sac"]
        print(
            f"{env_id}: env {r['env_alone_steps_per_s']:,.0f} steps/s, PPO {ppo['env_steps_per_s']:,.0f} env "
            f"steps/s (repeat {ppo['action_repeat']}), SAC {sac['env_steps_per_s']:,.0f} env steps/s "
            f"(repeat {sac['action_repeat']})",
            flush=True,
        )
    # why DummyVecEnv: the same PPO run with SubprocVecEnv (on the default env)
    results["ppo_subproc_vec_env"] = ppo_speed(train.DEFAULT_ENV, rollouts, vec="subproc")
    subproc = results["ppo_subproc_vec_env"]["env_steps_per_s"]
    print(f"PPO with SubprocVecEnv on {train.DEFAULT_ENV}: {subproc:,.0f} env steps/s")
    results["shipped_training"] = shipped_training()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=1) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
