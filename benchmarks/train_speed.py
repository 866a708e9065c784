"""Training throughput: environment steps per second of PPO and SAC with the shipped configs.

    python benchmarks/train_speed.py              # writes benchmarks/results/train_speed.json
    python benchmarks/train_speed.py --quick      # fewer steps (a smoke test of the script)

Measures on this machine, with one torch thread (train.py's default) and the hyperparameters of
configs/ppo.yml and configs/sac.yml for each env:

1. the single env alone (random actions), steps/s;
2. PPO: ``learn`` over whole rollouts (n_steps x n_envs steps each) after one warm-up rollout, with
   DummyVecEnv over single envs (train.py's ``--dummy-vec-env`` path: ``ppo``), the native vector
   env (:class:`beam_agents.native_vec_env.NativeVecEnv`, what train.py trains on: ``ppo_native``) and
   SubprocVecEnv (for the record: why not);
3. SAC: ``learn`` after its warm-up (learning_starts), i.e. with a gradient step every train_freq
   (``sac``: DummyVecEnv, ``sac_native``);
4. both VecEnvs side by side with 16 and 64 envs, PPO and SAC (``vec_env_comparison``): PPO with
   n_steps scaled so that a rollout keeps the config's size (n_steps x n_envs of the config), SAC
   with the config's train_freq and gradient_steps (so one gradient step per n_envs transitions).
   ``rollout_*`` counts only the time SB3 spends collecting experience (from each rollout's start
   to its end, policy and VecNormalize included, updates excluded); ``learn_*`` the whole ``learn``;
   the two paths are measured in turn, twice each, for each setting (each path's fastest trial is
   reported, and every trial), so they share the machine's load;
5. the wall time of the shipped agents' training, read from their provenance files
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
import statistics
import sys
import tempfile
import time
from pathlib import Path

import gymnasium as gym
import torch

import beam_env  # noqa: F401 - registers the ids
from beam_agents.action_repeat import action_repeat_of
from beam_agents.learned.catalogue import PRETRAINED_DIR, SHIPPED, env_name
from beam_agents.training.hyperparams import (
    algo_kwargs,
    normalize_kwargs,
    read_hyperparams,
    wrap_action_repeat,
)
from beam_agents.training.run_config import DEFAULT_ENV
from beam_agents.training.warm_start import GATED_POLICY, start_policy

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results" / "train_speed.json"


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


VEC_ENVS = ("dummy", "native")
COMPARISON_N_ENVS = (16, 64)


def configured_env_ids() -> list[str]:
    """The env ids that configs/ppo.yml and configs/sac.yml both have (the trained envs)."""
    import yaml

    keys = [set(yaml.safe_load((ROOT / "configs" / f"{a}.yml").read_text())) for a in ("ppo", "sac")]
    return [e for e in beam_env.ENV_IDS if all(e in k for k in keys)]


def scaled_hyperparams(algo: str, env_id: str, n_envs: int | None) -> dict:
    """The config of ``algo`` for ``env_id``; with ``n_envs``, that many envs (PPO: n_steps scaled so
    that a rollout keeps the config's n_steps x n_envs steps)."""
    hp = read_hyperparams(ROOT / "configs" / f"{algo}.yml", env_id)
    if n_envs is not None:
        if algo == "ppo":
            hp["n_steps"] = max(1, int(hp["n_steps"]) * int(hp.get("n_envs", 1)) // n_envs)
        hp["n_envs"] = n_envs
    return hp


def make_model(algo: str, env_id: str, vec: str = "dummy", n_envs: int | None = None):
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv, VecNormalize

    from beam_agents.native_vec_env import NativeVecEnv

    hp = scaled_hyperparams(algo, env_id, n_envs)
    if vec == "native":
        venv = NativeVecEnv(
            env_id,
            n_envs=int(hp.get("n_envs", 1)),
            seed=0,
            env_kwargs=hp.get("env_kwargs") or {},
            repeat=action_repeat_of(hp),
        )
    else:
        venv = make_vec_env(
            env_id,
            n_envs=int(hp.get("n_envs", 1)),
            seed=0,
            env_kwargs=hp.get("env_kwargs") or {},
            vec_env_cls=SubprocVecEnv if vec == "subproc" else None,
            wrapper_class=lambda env: wrap_action_repeat(env, hp),
        )
    nkw = normalize_kwargs(hp)
    if nkw is not None:
        venv = VecNormalize(venv, **nkw)
    cls = {"ppo": PPO, "sac": SAC}[algo]
    kwargs, policy, start = algo_kwargs(hp), hp.get("policy", "MlpPolicy"), None
    if policy == GATED_POLICY:
        policy, start = gated_start(algo, env_id, hp, kwargs)
    model = cls(policy, venv, seed=0, device="cpu", verbose=0, **kwargs)
    if start is not None:
        from beam_agents.learned.sb3_gated import copy_es_weights

        copy_es_weights(model.policy, start.params)
    return model, hp


def gated_start(algo: str, env_id: str, hp: dict, kwargs: dict):
    """The gated policy class and its start as train.py builds them, started from the env's shipped
    ES agent (the same network as a taught start; the speed does not depend on the weights, and the
    DAgger teaching before the run is not what is measured here). Fills ``kwargs["policy_kwargs"]``."""
    from beam_agents.learned.sb3_gated import GatedMlpPolicy, GatedSACPolicy, gated_policy_kwargs

    given = dict(kwargs.get("policy_kwargs") or {})
    start_hp = {k: v for k, v in hp.items() if not k.startswith("imitate")}
    start_hp["init"] = str(PRETRAINED_DIR / f"es-{env_name(env_id)}.json")
    with tempfile.TemporaryDirectory() as run_path:
        start = start_policy(start_hp, given, env_id, hp.get("env_kwargs") or {}, 0, Path(run_path))
    extra = {k: v for k, v in given.items() if k not in ("hidden", "relative")}
    kwargs["policy_kwargs"] = gated_policy_kwargs(start.params, **extra)
    return {"ppo": GatedMlpPolicy, "sac": GatedSACPolicy}[algo], start


def _rollout_timer():
    """A callback that adds up the time SB3 spends collecting experience and the steps collected."""
    from stable_baselines3.common.callbacks import BaseCallback

    class RolloutTimer(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.seconds = 0.0
            self.steps = 0

        def _on_rollout_start(self) -> None:
            self._t0, self._n0 = time.perf_counter(), self.model.num_timesteps

        def _on_rollout_end(self) -> None:
            self.seconds += time.perf_counter() - self._t0
            self.steps += self.model.num_timesteps - self._n0

        def _on_step(self) -> bool:
            return True

    return RolloutTimer()


def _rates(steps: int, wall: float, timer, repeat: int) -> dict:
    return {
        "rollout_s": timer.seconds,
        "rollout_steps_per_s": timer.steps / timer.seconds if timer.seconds else None,
        "rollout_env_steps_per_s": timer.steps * repeat / timer.seconds if timer.seconds else None,
        "learn_steps_per_s": steps / wall,
        "learn_env_steps_per_s": steps * repeat / wall,
    }


def ppo_speed(env_id: str, rollouts: int, vec: str = "dummy", n_envs: int | None = None) -> dict:
    model, hp = make_model("ppo", env_id, vec, n_envs)
    per_rollout = int(hp["n_steps"]) * int(hp.get("n_envs", 1))
    model.learn(per_rollout)  # warm-up: first rollout and update
    timer = _rollout_timer()
    t0 = time.perf_counter()
    model.learn(rollouts * per_rollout, reset_num_timesteps=False, callback=timer)
    wall = time.perf_counter() - t0
    model.get_env().close()
    repeat = action_repeat_of(hp)
    return {
        "steps": rollouts * per_rollout,
        "wall_s": wall,
        "steps_per_s": rollouts * per_rollout / wall,
        "action_repeat": repeat,
        "env_steps_per_s": rollouts * per_rollout * repeat / wall,
        "n_envs": int(hp.get("n_envs", 1)),
        "vec_env": vec,
        "n_steps": int(hp["n_steps"]),
        **_rates(rollouts * per_rollout, wall, timer, repeat),
    }


def sac_speed(env_id: str, steps: int, vec: str = "dummy", n_envs: int | None = None) -> dict:
    model, hp = make_model("sac", env_id, vec, n_envs)
    n_envs = int(hp.get("n_envs", 1))
    model.learn(int(hp.get("learning_starts", 100)) + 10 * n_envs)  # warm-up: random steps, first updates
    timer = _rollout_timer()
    t0 = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False, callback=timer)
    wall = time.perf_counter() - t0
    done = int(model.num_timesteps)
    model.get_env().close()
    gradient_steps = int(hp.get("gradient_steps", 1))
    repeat = action_repeat_of(hp)
    return {
        "steps": steps,
        "wall_s": wall,
        "steps_per_s": steps / wall,
        "action_repeat": repeat,
        "env_steps_per_s": steps * repeat / wall,
        "n_envs": n_envs,
        "gradient_steps_per_s": steps / n_envs * gradient_steps / wall,
        "num_timesteps": done,
        "vec_env": vec,
        **_rates(steps, wall, timer, repeat),
    }


def load_average() -> list[float] | None:
    return list(os.getloadavg()) if hasattr(os, "getloadavg") else None


def vec_env_comparison(env_id: str, rollouts: int, sac_vector_steps: int, trials: int) -> dict:
    """PPO and SAC with 16 and 64 envs on DummyVecEnv and on the native vector env, side by side.

    Each setting is measured ``trials`` times per path, the paths alternating (dummy, native, dummy,
    ...), so that both meet the same load; ``dummy`` and ``native`` are each path's fastest trial
    (the least disturbed by other jobs on a shared machine), ``trials`` every trial's rates, and
    ``native_over_dummy`` the ratio of the fastest rates (``median_ratio``: of the medians).
    """
    out: dict = {}
    for algo in ("ppo", "sac"):
        for n_envs in COMPARISON_N_ENVS:
            entry: dict = {"load_average_at_start": load_average()}
            runs: dict[str, list[dict]] = {vec: [] for vec in VEC_ENVS}
            for _ in range(trials):
                for vec in VEC_ENVS:
                    if algo == "ppo":
                        runs[vec].append(ppo_speed(env_id, rollouts, vec, n_envs))
                    else:
                        runs[vec].append(sac_speed(env_id, sac_vector_steps * n_envs, vec, n_envs))
            ratio: dict = {}
            median: dict = {}
            for vec, results in runs.items():
                entry[vec] = max(results, key=lambda r: r["rollout_steps_per_s"])
                entry[vec]["trials"] = [
                    {k: r[k] for k in ("rollout_steps_per_s", "learn_steps_per_s", "wall_s")} for r in results
                ]
            for rate in ("rollout", "learn"):
                best = {v: max(r[f"{rate}_steps_per_s"] for r in runs[v]) for v in VEC_ENVS}
                med = {v: statistics.median(r[f"{rate}_steps_per_s"] for r in runs[v]) for v in VEC_ENVS}
                ratio[rate] = best["native"] / best["dummy"]
                median[rate] = med["native"] / med["dummy"]
            entry["native_over_dummy"] = ratio
            entry["native_over_dummy_median_ratio"] = median
            entry["trials"] = trials
            entry["load_average_at_end"] = load_average()
            out[f"{algo}/{n_envs}"] = entry
            d, n = entry["dummy"], entry["native"]
            print(
                f"  {algo.upper()} {n_envs:>2} envs: rollout {d['rollout_env_steps_per_s']:>9,.0f} -> "
                f"{n['rollout_env_steps_per_s']:>9,.0f} env steps/s (x{ratio['rollout']:.2f}, median "
                f"x{median['rollout']:.2f}), learn x{ratio['learn']:.2f} (median x{median['learn']:.2f})",
                flush=True,
            )
    return out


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
    cmp_rollouts, cmp_sac_vector_steps, cmp_trials = (1, 20, 1) if args.quick else (3, 250, 2)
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
    for env_id in configured_env_ids():
        r = {"env_alone_steps_per_s": env_speed(env_id, env_seconds)}
        r["ppo"] = ppo_speed(env_id, rollouts)
        r["ppo_native"] = ppo_speed(env_id, rollouts, "native")
        r["sac"] = sac_speed(env_id, sac_steps)
        r["sac_native"] = sac_speed(env_id, sac_steps, "native")
        results["envs"][env_id] = r
        ppo, sac = r["ppo"], r["sac"]
        print(
            f"{env_id}: env {r['env_alone_steps_per_s']:,.0f} steps/s, PPO {ppo['env_steps_per_s']:,.0f} env "
            f"steps/s (repeat {ppo['action_repeat']}; native {r['ppo_native']['env_steps_per_s']:,.0f}), "
            f"SAC {sac['env_steps_per_s']:,.0f} env steps/s (repeat {sac['action_repeat']}; native "
            f"{r['sac_native']['env_steps_per_s']:,.0f})",
            flush=True,
        )
    # why DummyVecEnv: the same PPO run with SubprocVecEnv (on the default env)
    results["ppo_subproc_vec_env"] = ppo_speed(DEFAULT_ENV, rollouts, vec="subproc")
    subproc = results["ppo_subproc_vec_env"]["env_steps_per_s"]
    print(f"PPO with SubprocVecEnv on {DEFAULT_ENV}: {subproc:,.0f} env steps/s")
    results["vec_env_comparison"] = {}
    for env_id in configured_env_ids():
        print(f"{env_id}: DummyVecEnv -> native vector env", flush=True)
        results["vec_env_comparison"][env_id] = vec_env_comparison(
            env_id, cmp_rollouts, cmp_sac_vector_steps, cmp_trials
        )
    results["machine"]["load_average_at_end"] = load_average()
    results["shipped_training"] = shipped_training()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=1) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
