"""DAgger (Ross, Gordon and Bagnell 2011): the ES policy's MLP taught by ``oracle-lqr`` or ``oracle-rollout``.

The vibration tier's feedback references, ``oracle-lqr`` for the block (:mod:`beam_agents.references.lqr`) and
``oracle-rollout`` for the support (:mod:`beam_agents.references.rollout`), read the exact state and the arm's
coming motion; the student is the MLP of :mod:`beam_agents.learned.es_policy`, which sees only
the env's observation (with the observation options it was made for: the modal state a modal observer
estimates and the preview of the arm's planned motion). Round 0 lets the teacher act; in round 1 half
the episodes are the student's, later rounds all of them, and in every round the teacher labels each
state the beams visit with the speed it would ask for. The student is fitted by least squares to all
the labels so far (the aggregate of DAgger), warm-started from the last round.

The label is the teacher's speed before the actuator's limit, divided by the student's largest
speed ``relative (high - low) / (2 dt)`` and clipped to [-1, 1]: the MLP's ``tanh`` output is that
fraction (its command is ``x0 + relative tanh(out)``, so a command beyond one step of full-speed
travel moves the block at full speed, as the teacher's does). On -v1 the student's x0 is the
encoder's reading one step old: the label then adds the distance from that reading to the block,
so that the student's command is the teacher's.

Rollouts run in a native vector env of all the round's episodes (split over worker processes, if
any), the fit in torch on one thread. With the same seeds the result is the same, bit for bit.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

from beam_agents.base import action_units
from beam_agents.checks import nonnegative_number, positive_int, positive_number
from beam_agents.learned.es_policy import (
    GATE,
    OBS_CLIP,
    X0,
    MLPParams,
    config_layout,
    mlp_actions,
    obs_layout,
)

__all__ = ["DaggerSettings", "dagger", "labelled_rollouts"]

TEACHERS = ("oracle-lqr", "oracle-rollout")
PARKS = ("teacher", "best-constant")
PARK_CONSTANTS = 21
"""Constant commands (``linspace(-1, 1, 21)``) the ``best-constant`` park is the best of."""


@dataclass(frozen=True)
class DaggerSettings:
    """How the student is taught (the ``imitate_*`` keys of ``configs/es.yml``).

    Attributes
    ----------
    teacher : str
        The teacher, ``"oracle-lqr"`` (:class:`beam_agents.references.lqr.LQROracle` with its
        defaults; the block) or ``"oracle-rollout"`` (:class:`beam_agents.references.rollout.RolloutOracle`
        with its defaults; the support).
    rounds : int
        DAgger rounds after the teacher's own (round 0).
    episodes : int
        Episodes played (and labelled) per round.
    epochs : int
        Passes over the aggregate data after each round (the first fit: twice as many).
    learning_rate : float
        Adam's step size.
    batch_size : int
        Samples per gradient step.
    park : str
        Where ``oracle-lqr`` parks the block: ``"teacher"``, its own default (mid-beam), or
        ``"best-constant"``, each episode's best of :data:`PARK_CONSTANTS` constant commands (the
        teacher knows the episode; found by playing them). The -v1 drive cannot follow the -v0
        dither, and the LQR parked mid-beam only matches best-fixed there
        (``benchmarks/results/tier_agents_v1/README.md``).
    rho_change : float or None
        ``oracle-lqr``'s weight of the block's speed change
        (:class:`beam_agents.references.lqr.LQROracle`); None: its default for the env's drive.
    """

    teacher: str = "oracle-lqr"
    rounds: int = 5
    episodes: int = 256
    epochs: int = 15
    learning_rate: float = 1e-3
    batch_size: int = 1024
    park: str = "teacher"
    rho_change: float | None = None

    @classmethod
    def from_hyperparams(cls, hp: dict[str, Any]) -> DaggerSettings:
        """The settings of a config's ``imitate`` and ``imitate_<field>`` keys (a field's default
        where its key is absent).

        Raises
        ------
        ValueError
            A bad value, naming its key.
        """
        given = {f.name: hp[f"imitate_{f.name}"] for f in fields(cls) if f"imitate_{f.name}" in hp}
        return cls(teacher=hp["imitate"], **given)

    def __post_init__(self) -> None:
        if self.teacher not in TEACHERS:
            raise ValueError(f"imitate must be one of {TEACHERS} (or '' for none), got {self.teacher!r}")
        for name in ("rounds", "episodes", "epochs", "batch_size"):
            positive_int(f"imitate_{name}", getattr(self, name))
        if self.park not in PARKS:
            raise ValueError(f"imitate_park must be one of {PARKS}, got {self.park!r}")
        nonnegative_number("imitate_rho_change", self.rho_change, or_none=True)
        for key, value, default in (("park", self.park, "teacher"), ("rho_change", self.rho_change, None)):
            if value != default and self.teacher != "oracle-lqr":
                raise ValueError(
                    f"imitate_{key}={value!r} applies to the teacher oracle-lqr, got {self.teacher!r}"
                )
        positive_number("imitate_learning_rate", self.learning_rate)


def _student_actions(student: dict[str, Any]) -> Callable[[NDArray], NDArray[np.float64]]:
    """The student's actions as a function of the observations (its MLP built once)."""
    p = MLPParams.from_flat(
        np.asarray(student["theta"]), student["mean"], student["std"], student["hidden"], student["relative"],
        *student.get("layout", (X0, GATE)),
    )  # fmt: skip
    w1, b1, w2, b2 = p.w1[None], p.b1[None], p.w2[None], np.array([p.b2])
    return lambda obs: mlp_actions(
        w1, b1, w2, b2, obs[None], p.mean, p.std, p.relative, p.x0_index, p.gate_index
    )[0]


def _teacher(
    name: str, config: Any, n: int, park: NDArray | None = None, rho_change: float | None = None
) -> Any:
    """The batch controller of the teacher ``name`` for ``n`` beams (``start``, ``speeds``, ``commands``);
    ``park``, one command per beam, replaces ``oracle-lqr``'s own."""
    if name == "oracle-rollout":
        from beam_agents.references.rollout import RolloutBatch, RolloutOracle

        ref = RolloutOracle()
        return RolloutBatch(config, n, ref.horizon, ref.park)
    from beam_agents.references.lqr import LQRBatch, LQROracle, resolve_rho_change

    lqr = LQROracle(rho_change=rho_change)
    change = resolve_rho_change(lqr.rho_change, config)
    where: Any = lqr.park if park is None else np.asarray(park, dtype=np.float64)
    return LQRBatch(config, lqr.rho, lqr.horizon, where, lqr.gain, change)


def labelled_rollouts(
    env_id: str,
    env_kwargs: dict[str, Any],
    seeds: NDArray,
    relative: float,
    student: dict[str, Any] | None,
    student_share: float,
    teacher: str = "oracle-lqr",
    park: NDArray | None = None,
    rho_change: float | None = None,
) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    """One episode per seed in one native vector env, every state labelled by the teacher.

    Parameters
    ----------
    env_id, env_kwargs
        The env (the student's observation options).
    seeds
        One seed per beam.
    relative
        The student's largest command offset, action units (the label's scale).
    student : dict or None
        ``{"theta", "mean", "std", "hidden", "relative"}`` of the student (and ``"layout"``, its
        observation's x0 and theta_dot entries, default ``(2, 6)``), or None (the teacher acts).
    student_share
        The fraction of the beams (the first ones) the student drives; the teacher drives the rest.
    teacher
        One of :data:`TEACHERS`.
    park : ndarray, shape (beams,), optional
        ``oracle-lqr``'s parking command per beam (None: its own).
    rho_change : float, optional
        ``oracle-lqr``'s (None: its default for the drive).

    Returns
    -------
    observations : ndarray, shape (steps * beams, d)
    labels : ndarray, shape (steps * beams,)
        The teacher's speed over the student's largest, clipped to [-1, 1].
    """
    import gymnasium as gym

    seeds = [int(s) for s in np.asarray(seeds)]
    env = gym.make_vec(env_id, num_envs=len(seeds), **env_kwargs)
    inner = getattr(env, "unwrapped", env)
    cfg = inner.config
    ctl = _teacher(teacher, cfg, len(seeds), park, rho_change)
    obs, _ = env.reset(seed=seeds)
    ctl.start(inner.get_state()["batch"])
    top = relative * (cfg.x0_bounds[1] - cfg.x0_bounds[0]) / (2.0 * cfg.dt)  # m/s at label 1
    act = _student_actions(student) if student is not None else None
    driven = np.arange(len(seeds)) < round(student_share * len(seeds))
    # where the observed x0 is not the block's (the encoder's reading, one or more steps old), the
    # label is the teacher's command relative to the observed x0, as the student's command is
    measured_x0 = config_layout(cfg)[0] if (cfg.sensors or cfg.observation_delay) else None
    xs, ys = [], []
    for _ in range(cfg.n_steps):
        state = inner.get_state()["batch"]
        u = ctl.speeds(state)
        xs.append(obs.astype(np.float32))
        label = u / top
        if measured_x0 is not None:
            label = label + (action_units(state["x0"], cfg.x0_bounds) - obs[:, measured_x0]) / relative
        ys.append(np.clip(label, -1.0, 1.0).astype(np.float32))
        action = ctl.commands(state, u)
        if act is not None:
            action = np.where(driven, act(obs), action)
        obs, *_ = env.step(action[:, None].astype(np.float32))
    env.close()
    return np.concatenate(xs), np.concatenate(ys)


class _Student:
    """The MLP of :func:`beam_agents.learned.es_policy.mlp_actions` (its tanh output, before
    ``relative``) in torch."""

    def __init__(self, mean: NDArray, std: NDArray, hidden: int, seed: int, gate: int = GATE) -> None:
        import torch

        torch.manual_seed(seed)
        d = mean.size
        self.torch = torch
        self.l1 = torch.nn.Linear(2 * d, hidden).double()
        self.l2 = torch.nn.Linear(hidden, 1).double()
        self.mean = torch.tensor(mean, dtype=torch.float64)
        self.std = torch.tensor(std, dtype=torch.float64)
        self.gate = gate

    def parameters(self) -> list[Any]:
        return [*self.l1.parameters(), *self.l2.parameters()]

    def __call__(self, obs: Any) -> Any:
        t = self.torch
        z = t.clamp((obs - self.mean) / self.std, -OBS_CLIP, OBS_CLIP)
        z = t.cat([z, obs[:, self.gate : self.gate + 1] * z], dim=1)
        return t.tanh(self.l2(t.tanh(self.l1(z))))[:, 0]

    def flat(self) -> NDArray[np.float64]:
        """The weights in :meth:`beam_agents.learned.es_policy.MLPParams.flat`'s order."""
        w1 = self.l1.weight.detach().numpy().T
        b1 = self.l1.bias.detach().numpy()
        w2 = self.l2.weight.detach().numpy()[0]
        b2 = self.l2.bias.detach().numpy()
        return np.concatenate([w1.ravel(), b1, w2, b2]).astype(np.float64)

    def fit(self, x: NDArray, y: NDArray, epochs: int, lr: float, batch: int, seed: int) -> float:
        """Adam on the mean squared error; returns the last epoch's mean loss."""
        t = self.torch
        xt, yt = t.tensor(x, dtype=t.float64), t.tensor(y, dtype=t.float64)
        opt = t.optim.Adam(self.parameters(), lr=lr)
        gen = t.Generator().manual_seed(seed)
        total = 0.0
        for _ in range(epochs):
            perm = t.randperm(len(xt), generator=gen)
            total = 0.0
            for i in range(0, len(xt), batch):
                sel = perm[i : i + batch]
                loss = ((self(xt[sel]) - yt[sel]) ** 2).mean()
                opt.zero_grad()
                loss.backward()
                opt.step()
                total += loss.item() * len(sel)
        return total / len(xt)


def dagger(
    env_id: str,
    env_kwargs: dict[str, Any],
    settings: DaggerSettings,
    hidden: int,
    relative: float,
    seeds: list[int],
    seed: int = 0,
    pool: Executor | None = None,
    workers: int = 1,
    log: Callable[[str], None] = print,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], list[dict[str, Any]]]:
    """Teach the MLP; returns its observation statistics, flat weights and the rounds' record.

    Parameters
    ----------
    env_id, env_kwargs
        The student's env (plain keywords: objects, not config mappings).
    settings
        :class:`DaggerSettings`.
    hidden, relative
        The MLP's hidden units and largest command offset (the ES settings of the same names).
    seeds
        The episodes' seeds, used in order, ``settings.episodes`` per round (cycled if fewer).
    seed
        The fit's seed (torch's initial weights and batch order).
    pool, workers
        Worker processes the rollouts are split over (None: this process).
    log
        Where progress goes.

    Returns
    -------
    mean, std, theta, history
        Shapes (d,), (d,), the flat weights; one row per round (its samples and fit loss).
    """
    import torch

    torch.set_num_threads(1)
    t0 = time.perf_counter()
    n = settings.episodes
    seed_array = np.asarray(seeds)

    def round_seeds(r: int) -> NDArray:
        return seed_array[(np.arange(r * n, (r + 1) * n)) % seed_array.size]

    def parks(beams: NDArray) -> NDArray | None:
        """Each episode's best constant command, where the teacher parks there."""
        if settings.park == "teacher":
            return None
        from beam_agents.evaluation.batch import constant_returns

        commands = np.linspace(-1.0, 1.0, PARK_CONSTANTS)
        if pool is None or workers < 2:
            returns = constant_returns(env_id, env_kwargs, list(beams), PARK_CONSTANTS)
        else:
            split = [p for p in np.array_split(beams, workers) if len(p)]
            jobs = [pool.submit(constant_returns, env_id, env_kwargs, list(p), PARK_CONSTANTS) for p in split]
            returns = np.concatenate([f.result() for f in jobs])
        return commands[returns.argmax(axis=1)]

    def rollouts(r: int, student: dict[str, Any] | None, share: float) -> tuple[NDArray, NDArray]:
        beams, teacher = round_seeds(r), settings.teacher
        park = parks(beams)
        if pool is None or workers < 2:
            return labelled_rollouts(
                env_id, env_kwargs, beams, relative, student, share, teacher, park, settings.rho_change
            )  # fmt: skip
        parts = [i for i in np.array_split(np.arange(len(beams)), workers) if len(i)]
        futures = [
            pool.submit(
                labelled_rollouts, env_id, env_kwargs, beams[i], relative, student, share, teacher,
                None if park is None else park[i], settings.rho_change,
            )
            for i in parts
        ]  # fmt: skip
        results = [f.result() for f in futures]
        return np.concatenate([a for a, _ in results]), np.concatenate([b for _, b in results])

    x, y = rollouts(0, None, 0.0)
    mean = x.mean(axis=0).astype(np.float64)
    std = np.maximum(x.std(axis=0).astype(np.float64), 1e-6)
    layout = obs_layout(env_id, env_kwargs)
    net = _Student(mean, std, hidden, seed, layout[1])
    history: list[dict[str, Any]] = []
    for r in range(settings.rounds + 1):
        epochs = settings.epochs * (2 if r == 0 else 1)
        loss = net.fit(x, y, epochs, settings.learning_rate, settings.batch_size, seed + r)
        history.append({"round": r, "samples": int(len(y)), "loss": loss, "wall_s": time.perf_counter() - t0})
        log(f"imitation round {r}/{settings.rounds}: {len(y):,d} labelled states, fit loss {loss:.4f}, "
            f"{(time.perf_counter() - t0) / 60:.1f} min")  # fmt: skip
        if r == settings.rounds:
            break
        student = {"theta": net.flat(), "mean": mean, "std": std, "hidden": hidden, "relative": relative}
        student["layout"] = layout
        x1, y1 = rollouts(r + 1, student, 0.5 if r == 0 else 1.0)
        x, y = np.concatenate([x, x1]), np.concatenate([y, y1])
    return mean, std, net.flat(), history
