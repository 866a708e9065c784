"""Evolution strategies (OpenAI-ES) for the deterministic MLP policy of :mod:`beam_agents.learned.es_policy`.

Why ES here. On the vibration tier the score is the per-seed relative gain over ``best-fixed``, the
best constant of each episode, and what beats that constant is a fast, precisely timed dither of
the block (what ``oracle-mpc`` does). Gaussian exploration of PPO and SAC adds its own jitter to
every step, which excites the beam more than any policy change can gain; every PPO and SAC variant
settled at a constant (``benchmarks/results/tier_agents/README.md``). ES perturbs the weights
instead and scores each perturbed policy, deterministic, on whole episodes with the score itself:
the mean relative gain over each training episode's best constant.

One generation: ``population / 2`` antithetic pairs of Gaussian perturbations of the weights
(``sigma``), every member and the unperturbed centre played on the same ``episodes`` training
episodes (drawn from a fixed pool of ``pool`` seeds), all in one native vector env of
``(population + 1) * episodes`` beams; the members' mean gains are ranked (centred ranks in
[-0.5, 0.5]) and the centre moves along the ranked estimate of the gradient with Adam
(``learning_rate``). The reference of each training episode, its best constant, is the best of
``constants`` commands spread over [-1, 1]. Every ``eval_every`` generations the centre is scored on
the evaluation seeds against their best constants (41 commands); the best centre is the result.

Everything is deterministic for a given seed (NumPy's PCG64, saved in the state for a resume).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from beam_agents.checks import positive_int, positive_number
from beam_agents.evaluation.batch import constant_returns, episode_returns_batch
from beam_agents.learned.es_policy import (
    GATE,
    X0,
    ESPolicy,
    MLPParams,
    mlp_actions,
    obs_layout,
    split_weights,
)
from beam_agents.workers import make_executor

__all__ = [
    "ESSettings",
    "ESTrainer",
    "observation_statistics",
]

EVAL_CONSTANTS = 41
"""Constant commands searched for the best-fixed reference of each evaluation episode."""


RUN_KEYS = ("env_kwargs", "n_timesteps", "n_envs")
"""The keys of an ES config entry that are the run's, not :class:`ESSettings` fields."""


@dataclass(frozen=True)
class ESSettings:
    """The hyperparameters of an ES run (the ``configs/es.yml`` keys of the same names).

    Attributes
    ----------
    population : int
        Perturbed policies per generation (even: antithetic pairs).
    episodes : int
        Training episodes per generation, the same for every member.
    sigma : float
        Standard deviation of the weight perturbations.
    learning_rate : float
        Adam's step size.
    hidden : int
        Hidden tanh units of the MLP.
    relative : float
        The largest command offset from the achieved x0, in action units
        (:mod:`beam_agents.learned.es_policy`).
    pool : int
        Training episodes (seeds) the generations draw from.
    constants : int
        Constant commands searched for each training episode's best-fixed reference.
    eval_every : int
        Generations between evaluations of the centre on the evaluation seeds.
    workers : int
        Pieces the generation's beams are split over, each run by a worker process (1: this process)
        or, with an executor given to the trainer, a Ray task (:mod:`beam_agents.workers`). The
        numbers do not depend on where the pieces run, nor (but for a DAgger start) on how many.
    fitness : str
        How the members are ranked: ``"episode-ranks"`` (each member's mean over the episodes of its
        rank among the members on that episode: every episode weighs alike, and one episode with a
        huge gain or loss cannot decide the ranking) or ``"mean-gain"`` (the members' mean gains).
    init : str
        An ES policy file (:func:`beam_agents.learned.es_policy.load_es_policy`; a path relative to the
        working directory) to start the search from: its weights and observation statistics become the first
        centre. It must have been made for the same env, env keywords, ``hidden`` and ``relative``.
        ``""`` (the default) starts from random weights.
    imitate : str
        A teacher to start from instead: ``"oracle-lqr"`` (:mod:`beam_agents.references.lqr`, the block) or
        ``"oracle-rollout"`` (:mod:`beam_agents.references.rollout`, the support) teaches the MLP by DAgger
        (:mod:`beam_agents.training.imitation`) before the first generation; ``""`` (the default): none.
    imitate_rounds, imitate_episodes, imitate_epochs, imitate_learning_rate, imitate_batch_size,
    imitate_park, imitate_rho_change
        :class:`beam_agents.training.imitation.DaggerSettings` (its fields without the prefix).
    """

    population: int = 48
    episodes: int = 24
    sigma: float = 0.05
    learning_rate: float = 0.02
    hidden: int = 32
    relative: float = 0.3
    pool: int = 512
    constants: int = 21
    eval_every: int = 10
    workers: int = 1
    fitness: str = "episode-ranks"
    init: str = ""
    imitate: str = ""
    imitate_rounds: int = 5
    imitate_episodes: int = 256
    imitate_epochs: int = 15
    imitate_learning_rate: float = 1e-3
    imitate_batch_size: int = 1024
    imitate_park: str = "teacher"
    imitate_rho_change: float | None = None

    def __post_init__(self) -> None:
        for name in ("population", "episodes", "hidden", "pool", "constants", "eval_every", "workers"):
            positive_int(name, getattr(self, name))
        if self.population % 2:
            raise ValueError(f"population must be even (antithetic pairs), got {self.population}")
        if self.episodes > self.pool:
            raise ValueError(f"episodes ({self.episodes}) must be at most pool ({self.pool})")
        for name in ("sigma", "learning_rate", "relative"):
            positive_number(name, getattr(self, name))
        if self.fitness not in ("episode-ranks", "mean-gain"):
            raise ValueError(f"fitness must be 'episode-ranks' or 'mean-gain', got {self.fitness!r}")
        if self.relative > 2:
            raise ValueError(f"relative must be at most 2 (the whole action range), got {self.relative}")
        if not isinstance(self.init, str):
            raise ValueError(f"init must be a path to an ES policy file or '', got {self.init!r}")
        if not isinstance(self.imitate, str):
            raise ValueError(f"imitate must be a teacher's name or '', got {self.imitate!r}")
        if self.imitate and self.init:
            raise ValueError("init and imitate both give the first centre: set one of them")
        self.dagger_settings()  # checks the imitate_* keys

    def dagger_settings(self) -> Any:
        """The :class:`~beam_agents.training.imitation.DaggerSettings` of ``imitate`` (None without one).

        Raises
        ------
        ValueError
            A bad ``imitate_*`` value (with ``imitate`` set), naming the key.
        """
        if not self.imitate:
            return None
        from beam_agents.training.imitation import DaggerSettings

        return DaggerSettings(
            teacher=self.imitate, rounds=self.imitate_rounds, episodes=self.imitate_episodes,
            epochs=self.imitate_epochs, learning_rate=self.imitate_learning_rate,
            batch_size=self.imitate_batch_size, park=self.imitate_park, rho_change=self.imitate_rho_change,
        )  # fmt: skip

    @classmethod
    def from_hyperparams(cls, hp: dict[str, Any]) -> ESSettings:
        """The settings from a config entry (its run keys, ``env_kwargs``, ``n_timesteps`` and
        ``n_envs``, left to the run).

        Raises
        ------
        ValueError
            A bad value, naming the key, or a key that is neither a setting nor a run key (a typo
            is an error, not a default silently used).
        """
        names = {f for f in cls.__dataclass_fields__}
        unknown = sorted(set(hp) - names - set(RUN_KEYS))
        if unknown:
            raise ValueError(
                f"unknown es hyperparameter(s) {unknown}; the settings are {sorted(names)} and the run keys "
                f"{list(RUN_KEYS)}"
            )
        return cls(**{k: v for k, v in hp.items() if k in names})

    def env_steps_per_generation(self, n_steps: int) -> int:
        """Env steps (beam steps) one generation plays: ``(population + 1) episodes n_steps``."""
        return (self.population + 1) * self.episodes * n_steps


def observation_statistics(
    env_id: str, env_kwargs: dict[str, Any], seeds: list[int], relative: float, rng: np.random.Generator,
    x0_index: int = X0,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:  # fmt: skip
    """Mean and standard deviation of the observations under random relative commands (relative to
    the observation's entry ``x0_index``, the achieved x0).

    Returns
    -------
    (mean, std)
        Shape (d,) each; ``std`` is at least 1e-6 (constant entries).
    """
    rows: list[NDArray] = []

    def act(obs: NDArray[np.float32]) -> NDArray:
        rows.append(np.asarray(obs, np.float64))
        return np.clip(obs[:, x0_index] + relative * rng.uniform(-1, 1, len(obs)), -1, 1)

    episode_returns_batch(env_id, env_kwargs, seeds, act)
    x = np.concatenate(rows)
    return x.mean(0), np.maximum(x.std(0), 1e-6)


def _population_returns(
    env_id: str, env_kwargs: dict[str, Any], thetas: NDArray, seeds: list[int], mean: NDArray, std: NDArray,
    hidden: int, relative: float, layout: tuple[int, int] = (X0, GATE),
) -> NDArray[np.float64]:  # fmt: skip
    """Returns of each member (rows of ``thetas``) on every seed, shape (members, seeds); ``layout``
    the observation's x0 and theta_dot entries (:func:`beam_agents.learned.es_policy.obs_layout`)."""
    p, e = len(thetas), len(seeds)
    d = mean.size
    w1, b1, w2, b2 = split_weights(thetas, d, hidden)

    def act(obs: NDArray[np.float32]) -> NDArray:
        return mlp_actions(
            w1, b1, w2, b2, np.asarray(obs, np.float64).reshape(p, e, d), mean, std, relative, *layout
        ).ravel()

    return episode_returns_batch(env_id, env_kwargs, list(np.tile(seeds, p)), act).reshape(p, e)


def _gains(returns: NDArray, reference: NDArray) -> NDArray[np.float64]:
    return (returns - reference) / np.abs(reference)


# ---------------------------------------------------------------------- the trainer
class ESTrainer:
    """OpenAI-ES on :class:`~beam_agents.learned.es_policy.ESPolicy` (see the module docstring).

    Parameters
    ----------
    env_id, env_kwargs
        The env (its native vector env is used); ``env_kwargs`` as in a config file (JSON values:
        ``options`` and ``params`` mappings are made PhysicsOptions and BeamParams), and so the
        policy records them.
    settings : ESSettings
    train_seeds : list of int
        The training pool (``settings.pool`` seeds).
    eval_seeds : list of int
        The evaluation seeds (model selection).
    seed : int
        The run seed: initial weights, perturbations and episode draws.
    state : dict, optional
        A state from :meth:`state_dict` to continue from.
    log : callable, optional
        Called with one line per evaluation.
    imitation_seeds : list of int, optional
        The DAgger episodes' seeds (default: the training seeds).
    executor : concurrent.futures.Executor, optional
        Where the pieces run (:func:`beam_agents.workers.make_executor`, e.g. a
        :class:`~beam_agents.workers.RayExecutor`); default: ``workers`` local processes. The caller
        shuts it down. The search's numbers depend on neither; a DAgger start's depend on ``workers``
        (how its rollouts are split), not on the executor.
    """

    def __init__(
        self, env_id: str, env_kwargs: dict[str, Any], settings: ESSettings, train_seeds: list[int],
        eval_seeds: list[int], seed: int = 0, state: dict[str, Any] | None = None,
        log: Callable[[str], None] = print, imitation_seeds: list[int] | None = None,
        executor: Executor | None = None,
    ) -> None:  # fmt: skip
        if len(train_seeds) != settings.pool:
            raise ValueError(f"train_seeds must hold pool={settings.pool} seeds, got {len(train_seeds)}")
        from beam_agents.files.env_kwargs import plain_env_kwargs

        self.env_id, self.env_kwargs, self.s = env_id, dict(env_kwargs), settings
        self._make_kwargs = plain_env_kwargs(self.env_kwargs)  # options / params mappings as objects
        self.layout = obs_layout(env_id, self.env_kwargs)
        """The observation's entries of the achieved x0 and of theta_dot."""
        self.train_seeds, self.eval_seeds = [int(x) for x in train_seeds], [int(x) for x in eval_seeds]
        self.log = log
        self._pool: Executor | None = executor
        self._own_pool = executor is None
        self.imitation: list[dict[str, Any]] = []
        """The DAgger rounds' record (``imitate``), empty without one."""
        if state is not None:
            self._load(state)
            return
        self.rng = np.random.default_rng(seed)
        t0 = time.perf_counter()
        initial = self._initial_policy(settings.init) if settings.init else None  # checked first: fails fast
        self.train_reference = self._map_constants(self.train_seeds, settings.constants)
        self.eval_reference = self._map_constants(self.eval_seeds, EVAL_CONSTANTS)
        if initial is not None:  # the centre and statistics of a policy made before
            self.mean, self.std, self.theta = initial
        elif settings.imitate:  # the centre taught by the teacher
            from beam_agents.training.imitation import dagger

            self.mean, self.std, self.theta, self.imitation = dagger(
                env_id, self._make_kwargs, settings.dagger_settings(), settings.hidden, settings.relative,
                list(imitation_seeds or self.train_seeds), seed=seed, pool=self._executor(),
                workers=settings.workers, log=log,
            )  # fmt: skip
        else:
            stats_seeds = self.train_seeds[: min(64, settings.pool)]
            self.mean, self.std = observation_statistics(
                env_id, self._make_kwargs, stats_seeds, settings.relative, self.rng, self.layout[0]
            )
            d, h = self.mean.size, settings.hidden
            self.theta = np.zeros(MLPParams.n_weights(d, h))
            self.theta[: 2 * d * h] = self.rng.normal(
                0.0, 1.0 / math.sqrt(2 * d), 2 * d * h
            )  # W1; output 0: hold
        self.adam_m = np.zeros_like(self.theta)
        self.adam_v = np.zeros_like(self.theta)
        self.generation = 0
        self.best: dict[str, Any] = {"score": -math.inf, "generation": -1, "theta": self.theta.tolist()}
        self.history: list[dict[str, Any]] = []
        self.wall_s = time.perf_counter() - t0
        start = "random, with the observation statistics"
        if settings.imitate or settings.init:
            start = f"taught by {settings.imitate}" if settings.imitate else f"from {settings.init}"
        self.log(f"best-fixed references of {settings.pool} training and {len(self.eval_seeds)} evaluation "
                 f"episodes and the first centre ({start}): {self.wall_s:.0f} s")  # fmt: skip

    def _initial_policy(self, path: str) -> tuple[NDArray, NDArray, NDArray]:
        """The observation statistics and flat weights of the ES policy file ``path`` (ESSettings.init).

        Raises
        ------
        ValueError
            It cannot be read (naming the file and why) or was made for another env, other env
            keywords, another ``hidden`` or ``relative``.
        """
        from beam_agents.files.safe_loading import ModelFileError
        from beam_agents.learned.es_policy import load_start_policy

        try:
            policy = load_start_policy(path, self.env_id, self.env_kwargs, self.s.hidden, self.s.relative)
        except ModelFileError as exc:  # unreadable; a file made for another run is a ValueError as it is
            raise ValueError(f"init: {exc}") from None
        p = policy.params
        return p.mean.copy(), p.std.copy(), p.flat().copy()

    # -------------------------------------------------------------- references, in parallel if asked
    def _executor(self) -> Executor | None:
        """The given executor (a Ray one: :mod:`beam_agents.workers`), else a pool of ``workers``
        processes, else None (this process)."""
        if self._pool is None:
            self._pool = make_executor(self.s.workers)
        return self._pool

    def close(self) -> None:
        """Stop the worker processes (an executor given to the trainer is its owner's to stop)."""
        if self._pool is not None and self._own_pool:
            self._pool.shutdown()
            self._pool = None

    def _split_over_workers(self, fn: Callable[..., NDArray], items: NDArray, *rest: Any) -> NDArray:
        """``fn(env_id, env_kwargs, items, *rest)``, with ``items`` split over the workers (if any) and
        the results concatenated in order."""
        pool = self._executor()
        if pool is None:
            return fn(self.env_id, self._make_kwargs, items, *rest)
        parts = [p for p in np.array_split(np.asarray(items), max(1, self.s.workers)) if len(p)]
        futures = [pool.submit(fn, self.env_id, self._make_kwargs, p, *rest) for p in parts]
        return np.concatenate([f.result() for f in futures])

    def _map_constants(self, seeds: list[int], n: int) -> NDArray[np.float64]:
        """Each seed's best return over ``n`` constant commands (its best-fixed reference)."""
        return self._split_over_workers(constant_returns, np.asarray(seeds), n).max(axis=1)

    def _returns(self, thetas: NDArray, seeds: list[int]) -> NDArray[np.float64]:
        """Returns of each member (rows of ``thetas``) on every seed, shape (members, seeds)."""
        return self._split_over_workers(
            _population_returns,
            thetas,
            seeds,
            self.mean,
            self.std,
            self.s.hidden,
            self.s.relative,
            self.layout,
        )

    # -------------------------------------------------------------- learning
    def step(self) -> dict[str, float]:
        """One generation; returns the centre's and the population's mean training gains."""
        s, n = self.s, self.theta.size
        idx = self.rng.choice(s.pool, s.episodes, replace=False)
        seeds = [self.train_seeds[i] for i in idx]
        half = s.population // 2
        eps = self.rng.standard_normal((half, n))
        thetas = np.concatenate([self.theta + s.sigma * eps, self.theta - s.sigma * eps, self.theta[None]])
        gains = _gains(self._returns(thetas, seeds), self.train_reference[idx])
        fitness = gains.mean(axis=1)
        members = fitness[:-1]
        if s.fitness == "episode-ranks":
            members = np.argsort(np.argsort(gains[:-1], axis=0), axis=0).mean(axis=1)
        ranks = np.argsort(np.argsort(members)) / (len(members) - 1) - 0.5
        grad = (ranks[:half] - ranks[half:]) @ eps / (half * s.sigma)
        self.generation += 1
        b1, b2 = 0.9, 0.999
        self.adam_m = b1 * self.adam_m + (1 - b1) * grad
        self.adam_v = b2 * self.adam_v + (1 - b2) * grad**2
        m_hat = self.adam_m / (1 - b1**self.generation)
        v_hat = self.adam_v / (1 - b2**self.generation)
        self.theta = self.theta + s.learning_rate * m_hat / (np.sqrt(v_hat) + 1e-8)
        return {"centre": float(fitness[-1]), "population": float(fitness[:-1].mean())}

    def evaluate(self, theta: NDArray | None = None) -> dict[str, Any]:
        """The centre's (or ``theta``'s) per-seed gains over best-fixed on the evaluation seeds."""
        theta = self.theta if theta is None else np.asarray(theta)
        returns = self._returns(theta[None], self.eval_seeds)[0]
        g = _gains(returns, self.eval_reference)
        return {"mean_gain": float(g.mean()), "wins": int((g > 0).sum()), "n": int(g.size),
                "mean_return": float(returns.mean())}  # fmt: skip

    def train(self, generations: int, on_evaluation: Callable[[ESTrainer], None] | None = None) -> None:
        """Run up to ``generations`` generations in all (counting those of a resumed state).

        The centre is evaluated every ``eval_every`` generations and after the last, and before the
        first when it was not random (``init``, ``imitate``): so the best centre may be the start.
        ``on_evaluation(self)`` is called after each (to save a checkpoint).
        """
        t0 = time.perf_counter() - self.wall_s
        if self.generation == 0 and not self.history and (self.s.init or self.s.imitate):
            self._record(generations, None, t0, on_evaluation)  # no training step: no train gain
        while self.generation < generations:
            train = self.step()
            if self.generation % self.s.eval_every == 0 or self.generation == generations:
                self._record(generations, train["centre"], t0, on_evaluation)
        self.wall_s = time.perf_counter() - t0

    def _record(
        self, generations: int, train_centre: float | None, t0: float,
        on_evaluation: Callable[[ESTrainer], None] | None,
    ) -> None:  # fmt: skip
        """Evaluate the centre, keep it if it is the best so far, log, call ``on_evaluation``."""
        ev = self.evaluate()
        self.wall_s = time.perf_counter() - t0
        row = {
            "generation": self.generation,
            "train_centre_gain": train_centre,
            "eval_mean_gain": ev["mean_gain"],
            "eval_wins": ev["wins"],
            "wall_s": self.wall_s,
        }
        self.history.append(row)
        if ev["mean_gain"] > self.best["score"]:
            theta = self.theta.tolist()
            self.best = {"score": ev["mean_gain"], "generation": self.generation, "theta": theta}
        self.log(
            f"generation {self.generation:4d}/{generations}: evaluation gain over best-fixed "
            f"{100 * ev['mean_gain']:+6.1f} % ({ev['wins']}/{ev['n']} seeds won), best "
            f"{100 * self.best['score']:+6.1f} % (generation {self.best['generation']}), "
            f"{self.wall_s / 60:.1f} min"
        )
        if on_evaluation is not None:
            on_evaluation(self)

    # -------------------------------------------------------------- the result and the state
    def policy(
        self, best: bool = True, name: str = "es", provenance: dict[str, Any] | None = None
    ) -> ESPolicy:
        """The best evaluated centre (or the current one) as an
        :class:`~beam_agents.learned.es_policy.ESPolicy`."""
        theta = np.asarray(self.best["theta"] if best and self.best["generation"] >= 0 else self.theta)
        params = MLPParams.from_flat(theta, self.mean, self.std, self.s.hidden, self.s.relative, *self.layout)
        return ESPolicy(params, self.env_id, self.env_kwargs, name=name, provenance=provenance)

    def state_dict(self) -> dict[str, Any]:
        """Everything needed to continue bit for bit (JSON-serializable)."""
        return {
            "settings": asdict(self.s),
            "generation": self.generation,
            "theta": self.theta.tolist(),
            "adam_m": self.adam_m.tolist(),
            "adam_v": self.adam_v.tolist(),
            "rng": self.rng.bit_generator.state,
            "mean": self.mean.tolist(),
            "std": self.std.tolist(),
            "train_reference": self.train_reference.tolist(),
            "eval_reference": self.eval_reference.tolist(),
            "best": self.best,
            "history": self.history,
            "wall_s": self.wall_s,
            "imitation": self.imitation,
        }

    def _load(self, state: dict[str, Any]) -> None:
        try:
            if ESSettings(**state["settings"]) != self.s:
                raise ValueError("the state was made with other settings")
            self.generation = int(state["generation"])
            self.theta = np.asarray(state["theta"], dtype=np.float64)
            self.adam_m = np.asarray(state["adam_m"], dtype=np.float64)
            self.adam_v = np.asarray(state["adam_v"], dtype=np.float64)
            self.rng = np.random.default_rng()
            self.rng.bit_generator.state = state["rng"]
            self.mean = np.asarray(state["mean"], dtype=np.float64)
            self.std = np.asarray(state["std"], dtype=np.float64)
            self.train_reference = np.asarray(state["train_reference"], dtype=np.float64)
            self.eval_reference = np.asarray(state["eval_reference"], dtype=np.float64)
            self.best = dict(state["best"])
            self.history = list(state["history"])
            self.wall_s = float(state["wall_s"])
            self.imitation = list(state.get("imitation", []))
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"not a state of this ES run: {exc}") from None
        n = MLPParams.n_weights(self.mean.size, self.s.hidden)
        shapes_ok = (self.theta.shape == self.adam_m.shape == self.adam_v.shape == (n,)
                     and self.train_reference.shape == (self.s.pool,)
                     and self.eval_reference.shape == (len(self.eval_seeds),))  # fmt: skip
        if not shapes_ok:
            raise ValueError("not a state of this ES run: its arrays do not fit the settings and seeds")
