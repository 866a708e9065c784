"""Probe: can PPO or SAC beat the best constant on the vibration tier? (validation seeds only)

What issue 11 asks of a learned agent on ``beam_env/SlidingMassVibration-v0``: beat ``best-fixed`` (the
best constant x0 of each episode, searched with the whole episode known) in per-seed relative gain.
This script trains one agent on the native vector env and, every ``--eval-every`` agent steps, scores
its deterministic policy on the validation seeds (default 20000-20019) as
``(R_agent - R_best_fixed) / |R_best_fixed|`` per seed. It writes the log to
``benchmarks/results/tier_agents/{tag}.json``. Nothing here is shipped; the record of what was
tried and what it gave is ``benchmarks/results/tier_agents/README.md``.

Training-only variants (each a flag; the env, its reward and the evaluation stay the env's):

* ``--modes``: ``observe_modes=True``, the modal state in the observation.
* ``--plan``: seven more observation entries, the arm's motion plan and the payload. For each of the
  episode's two moves: (t - t_start) / 0.3 s clipped to [-3, 3], duration / 0.3 s and amplitude /
  0.35 rad; then the payload in kg. The robot's controller knows its own motion plan and payload; the
  env does not observe them. At the end of an episode the terminal observation's plan entries are 0.
* ``--episode-scale``: each reward divided by ``|R_fixed| / n_steps``, with ``R_fixed`` the return of
  holding the starting x0 in the same episode. A shadow native vector env with the same seeds plays
  that policy one episode ahead. The training objective then weighs every episode alike, as the
  per-seed relative gain does, instead of letting the 100x larger episodes dominate.
* ``--relative D``: the action is a command relative to the achieved x0, ``x0 + a * D`` steps of
  full actuator travel, instead of an absolute position. Exploration noise then makes small moves
  around where the block is, not jumps across the beam.
* ``--sde K``: PPO with generalized state-dependent exploration, the noise resampled every K steps.
  This gives smooth exploration instead of per-step jitter, which excites the beam.

    python benchmarks/tier_agent_probe.py --tag F --modes --plan --episode-scale --steps 4000000
    python benchmarks/tier_agent_probe.py --tag H --algo sac --n-envs 8 --net 256,256 --modes --plan \\
        --episode-scale --no-norm-reward --steps 1000000 --eval-every 50000
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.vec_env import VecEnvWrapper, VecNormalize

import beam_env  # noqa: F401
from beam_agents.evaluation.args import parse_seeds
from beam_agents.evaluation.episodes import relative_gains, run_episode
from beam_agents.native_vec_env import NativeVecEnv
from beam_agents.registry import load_policy
from beam_env.envs.wrappers import ActionRepeat

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results" / "tier_agents"
X0 = 2  # the observation entry of the achieved x0, scaled as the action is
N_PLAN = 7


# ---------------------------------------------------------------------- training-only wrappers
def plan_features(episode, t: float) -> np.ndarray:
    """The arm's motion plan at time t (s) and the payload: 3 entries per move, then kg."""
    f: list[float] = []
    for m in sorted(episode.moves, key=lambda m: m.t_start):
        f += [float(np.clip((t - m.t_start) / 0.3, -3, 3)), m.duration / 0.3, (m.stop - m.start) / 0.35]
    f.append(episode.tip_mass)
    return np.array(f, np.float32)


class PlanObservation(VecEnvWrapper):
    """Appends :func:`plan_features` of each beam's episode (read from the native vector env)."""

    def __init__(self, venv, native: NativeVecEnv, n_steps: int, repeat: int, dt: float) -> None:
        n0 = venv.observation_space.shape[0]
        super().__init__(venv, observation_space=spaces.Box(-1e4, 1e4, (n0 + N_PLAN,), np.float32))
        self.native, self.n_steps, self.repeat, self.dt = native, n_steps, repeat, dt
        self.k = 0  # env steps into the episode (every beam's episode has n_steps steps: they stay in step)

    def _augment(self, obs: np.ndarray) -> np.ndarray:
        plan = np.stack([plan_features(ep, self.k * self.dt) for ep in self.native.batch.episodes])
        return np.concatenate([obs, plan], axis=1).astype(np.float32)

    def reset(self) -> np.ndarray:
        self.k = 0
        return self._augment(self.venv.reset())

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        self.k += self.repeat
        if self.k == self.n_steps:
            self.k = 0
            for info in infos:
                if "terminal_observation" in info:
                    info["terminal_observation"] = np.concatenate(
                        [info["terminal_observation"], np.zeros(N_PLAN, np.float32)]
                    )
        return self._augment(obs), rewards, dones, infos


class EpisodeScale(VecEnvWrapper):
    """Divides each reward by ``|R_fixed| / n_steps`` of its episode (a shadow env plays it ahead)."""

    def __init__(self, venv, shadow: NativeVecEnv, n_steps: int, repeat: int) -> None:
        super().__init__(venv)
        self.shadow, self.n_steps, self.repeat = shadow, n_steps, repeat
        self.k = 0

    def _play_ahead(self) -> None:
        """Play the shadow's next episode holding its starting x0; keep each beam's scale."""
        hold = self.shadow_obs[:, X0 : X0 + 1].copy()
        total = np.zeros(self.num_envs)
        obs = self.shadow_obs
        for _ in range(self.n_steps):
            obs, r, _, _ = self.shadow.step(hold)
            total += r
        self.shadow_obs = obs  # after the autoreset: the first observation of the next episode
        self.scale = np.maximum(np.abs(total) / self.n_steps * self.repeat, 1e-6)

    def reset(self) -> np.ndarray:
        obs = self.venv.reset()
        self.shadow_obs = self.shadow.reset()
        self._play_ahead()
        self.k = 0
        return obs

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        rewards = rewards / self.scale
        self.k += self.repeat
        if self.k == self.n_steps:
            assert dones.all(), "the beams' episodes must end together"
            self.k = 0
            self._play_ahead()
        return obs, rewards.astype(np.float32), dones, infos


class RelativeAction(VecEnvWrapper):
    """The action commands ``x0 + a * delta`` (scaled units), x0 the achieved position."""

    def __init__(self, venv, delta: float) -> None:
        super().__init__(venv)
        self.delta = delta
        self.last: np.ndarray | None = None

    def reset(self) -> np.ndarray:
        self.last = self.venv.reset()
        return self.last

    def step_async(self, actions: np.ndarray) -> None:
        cmd = np.clip(self.last[:, X0 : X0 + 1] + np.clip(actions, -1, 1) * self.delta, -1, 1)
        self.venv.step_async(cmd.astype(np.float32))

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        self.last = obs
        return obs, rewards, dones, infos


# ---------------------------------------------------------------------- the probe
def best_fixed_returns(env_id: str, seeds: list[int]) -> dict[str, float]:
    """best-fixed's return per validation seed (cached in the results folder)."""
    path = OUT / f"best_fixed_{env_id.split('/')[-1]}.json"
    cached = json.loads(path.read_text()) if path.exists() else {}
    missing = [s for s in seeds if str(s) not in cached]
    if missing:
        env, policy = gym.make(env_id), load_policy("best-fixed", env_id)
        for s in missing:
            cached[str(s)] = run_episode(env, policy, s)["return"]
        OUT.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(cached, indent=1))
    return {str(s): cached[str(s)] for s in seeds}


def score_policy(a: argparse.Namespace, command: str) -> None:
    """A registered policy's (or a saved agent's, on the env it was trained on) per-seed gains over
    best-fixed on the validation seeds."""
    seeds = parse_seeds(a.val)
    reference = best_fixed_returns(a.env, seeds)
    from beam_agents.evaluation.envs import agent_env

    policy = load_policy(a.policy, a.env, **json.loads(a.policy_kwargs))
    env = agent_env(a.env, a.policy, dict(getattr(policy, "env_kwargs", None) or {}), {})  # its own env
    path = OUT / f"{a.tag}.json"
    record = json.loads(path.read_text()) if path.exists() else {"command": command, "returns": {}}
    for s in seeds:
        if str(s) in record["returns"]:
            continue
        t0 = time.time()
        record["returns"][str(s)] = run_episode(env, policy, s)["return"]
        gain = (record["returns"][str(s)] - reference[str(s)]) / abs(reference[str(s)])
        print(f"seed {s}: {a.policy} {record['returns'][str(s)]:.4g}, best-fixed {reference[str(s)]:.4g}, "
              f"gain {100 * gain:+.1f} % ({time.time() - t0:.0f} s)", flush=True)  # fmt: skip
        path.write_text(json.dumps(record, indent=1))
    done = [s for s in map(str, seeds) if s in record["returns"]]
    record["gains"] = relative_gains([record["returns"][s] for s in done], [reference[s] for s in done])
    path.write_text(json.dumps(record, indent=1))
    g = record["gains"]
    print(f"{a.policy} vs best-fixed: {100 * g['mean']:+.1f} % [{100 * g['ci95'][0]:+.1f}, "
          f"{100 * g['ci95'][1]:+.1f}], {g['wins']}/{g['n']} seeds won")  # fmt: skip


DATA = ROOT / "runs" / "tier_agents"


def play(env, seed: int, act) -> tuple[float, dict]:
    """(return, last info) of the episode ``reset(seed=seed)`` with ``act(obs, t)`` choosing each action."""
    obs, info = env.reset(seed=seed)
    total, done = 0.0, False
    while not done:
        obs, r, terminated, truncated, info = env.step(act(obs, info["time"]))
        total, done = total + float(r), terminated or truncated
    return total, info


def student_observation(env, obs: np.ndarray, t: float, plan: bool) -> np.ndarray:
    return np.concatenate([obs, plan_features(env.unwrapped.episode, t)]) if plan else obs


class Student:
    """An MLP from the (normalized) observation to the action, fitted to a teacher's actions."""

    def __init__(self, x: np.ndarray, y: np.ndarray, epochs: int, seed: int) -> None:
        self.mu, self.sd = x.mean(0), x.std(0) + 1e-6
        torch.manual_seed(seed)
        self.net = torch.nn.Sequential(
            torch.nn.Linear(x.shape[1], 256), torch.nn.Tanh(), torch.nn.Linear(256, 256), torch.nn.Tanh(),
            torch.nn.Linear(256, 1),
        )  # fmt: skip
        opt = torch.optim.Adam(self.net.parameters(), lr=1e-3)
        xt, yt = torch.tensor((x - self.mu) / self.sd), torch.tensor(y)
        for _ in range(epochs):
            perm = torch.randperm(len(xt))
            for k in range(0, len(xt), 256):
                b = perm[k : k + 256]
                loss = ((self.net(xt[b]) - yt[b]) ** 2).mean()
                opt.zero_grad()
                loss.backward()
                opt.step()
        self.loss = float(loss.detach())

    def act(self, x: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            out = self.net(torch.tensor((x - self.mu) / self.sd, dtype=torch.float32)[None])
        return out.numpy()[0].clip(-1, 1).astype(np.float32)


def labelled_episode(
    env, seed: int, plan: bool, student: Student | None, teacher, teacher_env
) -> tuple[float, list, list]:
    """(return, student observations, teacher's actions) of one episode for the imitation's data.

    The student acts (round 0, ``student`` None: the teacher) and the teacher labels every state
    visited (DAgger). The teacher plans on ``teacher_env`` (may be ``env``), stepped with the same
    actions from the same seed: the same beam, without the observation settings that slow its
    look-ahead down."""
    obs, info = env.reset(seed=seed)
    tobs, _ = teacher_env.reset(seed=seed) if teacher_env is not env else (obs, info)
    teacher.reset(teacher_env)
    total, t, done, xs, ys = 0.0, 0.0, False, [], []
    while not done:
        x = student_observation(env, obs, t, plan)
        label, _ = teacher.predict(tobs, deterministic=True)
        xs.append(x)
        ys.append(np.asarray(label, np.float32).reshape(-1))
        action = student.act(x) if student is not None else label
        obs, r, terminated, truncated, info = env.step(action)
        if teacher_env is not env:
            tobs, tr, *_ = teacher_env.step(action)
            assert tr == r, "the teacher's env must follow the student's"
        else:
            tobs = obs
        total, t, done = total + float(r), info["time"], terminated or truncated
    return total, xs, ys


def imitate(a: argparse.Namespace, command: str) -> None:
    """Behaviour cloning (round 0) and DAgger rounds of a teacher policy into an MLP.

    With ``--data-part P``: record episodes of round ``--dagger-round`` into
    ``runs/tier_agents/{tag}_r{round}_part{P}.npz`` (round 0: the teacher plays; round k > 0: the
    student fitted on every earlier round plays and the teacher labels its states). Without it: fit
    on every recorded round and score the student on the validation seeds.
    """
    kw = {"observe_modes": True} if a.modes else {}
    env = gym.make(a.env, **kw)

    def fit(rounds: int) -> tuple[Student, list[Path]]:
        parts = sorted(p for r in range(rounds) for p in DATA.glob(f"{a.tag}_r{r}_part*.npz"))
        data = [np.load(p) for p in parts]
        x = np.concatenate([d["X"] for d in data]).astype(np.float32)
        y = np.concatenate([d["Y"] for d in data]).astype(np.float32)
        return Student(x, y, a.epochs_bc, a.seed), parts

    if a.data_part is not None:
        teacher = load_policy(a.imitate, a.env, **json.loads(a.policy_kwargs))
        teacher_env = gym.make(a.env) if kw else env
        student = fit(a.dagger_round)[0] if a.dagger_round > 0 else None
        first = 3_000_000 + 1000 * a.seed + 100_000 * a.dagger_round + a.data_part * a.episodes
        xs: list = []
        ys: list = []
        returns: list[float] = []
        DATA.mkdir(parents=True, exist_ok=True)
        for s in range(first, first + a.episodes):
            total, x, y = labelled_episode(env, s, a.plan, student, teacher, teacher_env)
            xs, ys = xs + x, ys + y
            returns.append(total)
            print(f"round {a.dagger_round} episode {s}: return {total:.4g}", flush=True)
            path = DATA / f"{a.tag}_r{a.dagger_round}_part{a.data_part}.npz"
            np.savez(path, X=np.array(xs), Y=np.array(ys), R=returns)
        return
    rounds = 1 + max(int(p.name.split("_r")[-1].split("_")[0]) for p in DATA.glob(f"{a.tag}_r*_part*.npz"))
    student, parts = fit(rounds)
    seeds = parse_seeds(a.val)
    reference = best_fixed_returns(a.env, seeds)
    returns = {
        str(s): play(env, s, lambda obs, t: student.act(student_observation(env, obs, t, a.plan)))[0]
        for s in seeds
    }
    g = relative_gains(list(returns.values()), [reference[str(s)] for s in seeds])
    record = {
        "command": command,
        "data": [p.name for p in parts],
        "rounds": rounds,
        "final_loss": student.loss,
        "returns": returns,
        "gains": g,
    }
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / f"{a.tag}_rounds{rounds}.json").write_text(json.dumps(record, indent=1))
    lo_ci, hi_ci = (100 * v for v in g["ci95"])
    print(f"student of {a.imitate} after {rounds} round(s) vs best-fixed: {100 * g['mean']:+.1f} % "
          f"[{lo_ci:+.1f}, {hi_ci:+.1f}], {g['wins']}/{g['n']} seeds won")  # fmt: skip


def score_constants(a: argparse.Namespace, command: str) -> None:
    """Gains over best-fixed of N constant actions in [-1, 1], each the same for every episode."""
    seeds = parse_seeds(a.val)
    reference = best_fixed_returns(a.env, seeds)
    env = gym.make(a.env)
    rows = {}
    for action in np.linspace(-1.0, 1.0, a.constants):
        returns = []
        for s in seeds:
            total, info = play(env, s, lambda obs, t: np.array([action], np.float32))  # noqa: B023
            returns.append(total)
        g = relative_gains(returns, [reference[str(s)] for s in seeds])
        rows[f"{action:+.2f}"] = {"x0_command": info["x0_command"], **g}
        lo_ci, hi_ci = (100 * x for x in g["ci95"])
        print(f"action {action:+.2f} (x0 {info['x0_command']:.3f} m): {100 * g['mean']:+.1f} % "
              f"[{lo_ci:+.1f}, {hi_ci:+.1f}], {g['wins']}/{g['n']} won")  # fmt: skip
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / f"{a.tag}.json").write_text(json.dumps({"command": command, "constants": rows}, indent=1))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--tag", required=True, help="name of the run: writes results/tier_agents/{tag}.json")
    p.add_argument(
        "--policy",
        default=None,
        help="instead of training, score this registered policy (e.g. oracle-mpc) on the validation seeds",
    )
    p.add_argument("--policy-kwargs", default="{}", help="--policy's keywords as JSON")
    p.add_argument(
        "--imitate",
        default=None,
        help="instead of PPO/SAC: behaviour cloning of this registered policy (a teacher, e.g. "
        "oracle-mpc) into an MLP on the observation (with --plan: and the motion plan)",
    )
    p.add_argument(
        "--data-part",
        type=int,
        default=None,
        help="--imitate: record part P of a round's training episodes into runs/tier_agents/ and stop "
        "(run parts in parallel, then without --data-part to fit on all rounds and score)",
    )
    p.add_argument("--episodes", type=int, default=30, help="--imitate: training episodes per part")
    p.add_argument("--dagger-round", type=int, default=0, help="--imitate --data-part: the round recorded")
    p.add_argument("--epochs-bc", type=int, default=40, help="--imitate: passes over the data")
    p.add_argument(
        "--constants",
        type=int,
        default=0,
        help="instead of training, score N constant commands, the same for every episode, on the "
        "validation seeds (what a constant without knowledge of the episode reaches)",
    )
    p.add_argument("--env", default="beam_env/SlidingMassVibration-v0")
    p.add_argument("--algo", choices=("ppo", "sac"), default="ppo")
    p.add_argument("--repeat", type=int, default=1, help="env steps per decision (ActionRepeat)")
    p.add_argument("--modes", action="store_true", help="observe_modes=True")
    p.add_argument("--plan", action="store_true", help="observe the arm's motion plan and the payload")
    p.add_argument("--episode-scale", action="store_true", help="rewards over |R_fixed| / n_steps")
    p.add_argument("--relative", type=float, default=0.0, help="relative commands of D steps' travel")
    p.add_argument("--sde", type=int, default=0, help="PPO gSDE, noise resampled every K steps")
    p.add_argument("--n-envs", type=int, default=32)
    p.add_argument("--steps", type=int, default=1_000_000, help="agent steps")
    p.add_argument("--n-steps", type=int, default=256)
    p.add_argument("--batch", type=int, default=2048)
    p.add_argument("--epochs", type=int, default=10)
    p.add_argument("--gamma", type=float, default=0.99)
    p.add_argument("--lr", type=float, default=3e-4)
    p.add_argument("--net", default="64,64")
    p.add_argument("--log-std", type=float, default=-0.5)
    p.add_argument("--no-norm-reward", action="store_true")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--eval-every", type=int, default=200_000)
    p.add_argument("--val", default="20000-20019", help="validation seeds LO-HI")
    a = p.parse_args()
    torch.set_num_threads(1)
    command = "python benchmarks/tier_agent_probe.py " + " ".join(sys.argv[1:])
    if a.policy:
        score_policy(a, command)
        return
    if a.constants:
        score_constants(a, command)
        return
    if a.imitate:
        imitate(a, command)
        return

    kw = {"observe_modes": True} if a.modes else {}
    native = NativeVecEnv(
        a.env, a.n_envs, seed=3_000_000 + 1000 * a.seed, env_kwargs=kw, repeat=a.repeat, fixed_seeds=True
    )
    cfg = native.get_attr("config")[0]
    venv = native
    if a.episode_scale:
        shadow = NativeVecEnv(
            a.env, a.n_envs, seed=3_000_000 + 1000 * a.seed, env_kwargs=kw, fixed_seeds=True
        )
        venv = EpisodeScale(venv, shadow, cfg.n_steps, a.repeat)
    if a.plan:
        venv = PlanObservation(venv, native, cfg.n_steps, a.repeat, cfg.dt)
    delta = a.relative * 2 * cfg.actuator_speed * cfg.dt * a.repeat / (cfg.x0_bounds[1] - cfg.x0_bounds[0])
    if a.relative:
        venv = RelativeAction(venv, delta)
    venv = VecNormalize(venv, norm_obs=True, norm_reward=not a.no_norm_reward, gamma=a.gamma)
    net = [int(x) for x in a.net.split(",")]
    if a.algo == "ppo":
        model = PPO(
            "MlpPolicy", venv, n_steps=a.n_steps, batch_size=a.batch, n_epochs=a.epochs, gamma=a.gamma,
            gae_lambda=0.95, learning_rate=a.lr, clip_range=0.2, seed=a.seed, use_sde=a.sde > 0,
            sde_sample_freq=a.sde if a.sde > 0 else -1,
            policy_kwargs=dict(net_arch=net, log_std_init=a.log_std, ortho_init=False),
        )  # fmt: skip
    else:
        model = SAC(
            "MlpPolicy", venv, gamma=a.gamma, learning_rate=a.lr, batch_size=256, buffer_size=300_000,
            learning_starts=2000, seed=a.seed, policy_kwargs=dict(net_arch=net),
        )  # fmt: skip

    seeds = parse_seeds(a.val)
    reference = best_fixed_returns(a.env, seeds)
    env = gym.make(a.env, **kw)
    if a.repeat > 1:
        env = ActionRepeat(env, a.repeat)

    def act(obs: np.ndarray, t: float) -> np.ndarray:
        o = student_observation(env, obs, t, a.plan)
        action, _ = model.predict(venv.normalize_obs(o[None].astype(np.float32)), deterministic=True)
        if a.relative:
            action = np.clip(obs[None, X0 : X0 + 1] + np.clip(action, -1, 1) * delta, -1, 1)
        return action[0].astype(np.float32)

    def validation_returns() -> dict[str, float]:
        return {str(s): play(env, s, act)[0] for s in seeds}

    log: list[dict] = []
    t0 = time.time()
    while model.num_timesteps < a.steps:
        model.learn(a.eval_every, reset_num_timesteps=False)
        returns = validation_returns()
        g = relative_gains(list(returns.values()), list(reference.values()))
        row = {"steps": model.num_timesteps, "wall_s": round(time.time() - t0), "gain_mean": g["mean"],
               "gain_ci95": g["ci95"], "wins": g["wins"], "n": g["n"], "returns": returns}  # fmt: skip
        log.append(row)
        print(json.dumps({k: v for k, v in row.items() if k != "returns"}), flush=True)
        OUT.mkdir(parents=True, exist_ok=True)
        (OUT / f"{a.tag}.json").write_text(
            json.dumps({"command": command, "args": vars(a), "log": log}, indent=1)
        )


if __name__ == "__main__":
    main()
