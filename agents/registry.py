"""The names policies go by on the command line, and how to make one from its name.

    from beam_agents.registry import load_policy, policy_names
    policy = load_policy("baseline", "beam_env/SlidingMassBeam-v0")

=====================  =====================================================================
name                   policy
=====================  =====================================================================
``fixed``              support or block held at its starting position (the paper's "without
                       minimization")
``best-fixed``         the single constant x0 best over the episode (searched on the simulator)
``baseline``           the paper's stepwise optimizer on the env's objective (per step; Eq 68 on
                       the tip envs), robust search
``stepwise``           the same policy as ``baseline``, under the name of its class
                       (``StepwiseOptimizer``) and file (``agents/baselines/stepwise.py``);
                       ``baseline`` stays the name results are reported under
``baseline-gradient``  the same with the paper's finite-difference gradient search
``baseline-beam``      the same with the whole-beam objective (Eq 69)
``oracle``             CEM over x0(t) on the exact simulator, knowing the episode (an upper
                       reference, not a controller)
``oracle-lqr``         receding-horizon LQR on the exact modal model, steering the block's
                       Coriolis load (model 2), knowing the episode: a feedback reference
``lqr-observer``       the same LQR on a Kalman filter of the -v1 instruments and the nominal model
                       (the robot's plan, no episode state): a delay-aware baseline (model 2, -v1)
``lqr-identify``       the plant identified from the -v1 instruments (every candidate within the
                       tolerances run beside the arm), a park planned on it, the LQR on it
``oracle-mpc``         receding-horizon CEM over fast actuator motions (30 steps ahead), knowing
                       the episode: a probe of what fast block motions can add
``oracle-rollout``     one step of policy improvement over "park at the high bound and hold" (three
                       first moves, 40 steps simulated), knowing the episode: the support's
                       feedback reference and DAgger teacher
``es``                 the shipped evolution-strategies agent of the env
                       (``agents/pretrained/es-{EnvName}.json``; :mod:`beam_agents.learned.es_policy`)
=====================  =====================================================================

Extending it: register a factory under a new name, or a loader for paths to saved models::

    from beam_agents.registry import register_policy, register_path_loader
    register_policy("ppo", lambda env_id, **kw: MyPPOPolicy(env_id, **kw), "PPO, shipped model")
    register_path_loader(lambda path, env_id: SB3Policy.load(path) if path.endswith(".zip") else None)

A factory is called as ``factory(env_id, **kwargs)`` and returns a :class:`~beam_agents.base.Policy`.
A path loader is called as ``loader(path, env_id)`` for a name that is an existing file or directory
and returns a Policy, or None when the path is not its kind.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from beam_agents.base import Policy
from beam_agents.baselines.fixed import BestFixedPolicy, FixedPolicy
from beam_agents.baselines.stepwise import StepwiseOptimizer
from beam_agents.learned.catalogue import NOT_SHIPPED, SHIPPED
from beam_agents.learned.sb3_policy import load_sb3_policy, path_loader
from beam_agents.references.lqr import LQROracle
from beam_agents.references.lqr_identify import IdentifyLQR
from beam_agents.references.lqr_observer import ObserverLQR
from beam_agents.references.oracle import VIBRATION_BUDGET, CEMOracle, MPCOracle
from beam_agents.references.rollout import RolloutOracle
from beam_env import V1_ENV_IDS, VIBRATION_ENV_IDS

__all__ = [
    "NOT_SHIPPED_ES",
    "POLICIES",
    "PolicyEntry",
    "load_policy",
    "policy_names",
    "register_path_loader",
    "register_policy",
    "shipped_agents",
]

Factory = Callable[..., Policy]
PathLoader = Callable[[str, "str | None"], "Policy | None"]


@dataclass(frozen=True)
class PolicyEntry:
    """A registered policy: its name, factory ``factory(env_id, **kwargs)`` and one-line description.

    Attributes
    ----------
    name : str
        The command-line name.
    factory : callable
        Called as ``factory(env_id, **kwargs)``; returns a :class:`~beam_agents.base.Policy`.
    description : str
        One line, for the list of policies.
    """

    name: str
    factory: Factory
    description: str


POLICIES: dict[str, PolicyEntry] = {}
_PATH_LOADERS: list[PathLoader] = []


def register_policy(name: str, factory: Factory, description: str = "", *, overwrite: bool = False) -> None:
    """Register a policy factory under a command-line name.

    Parameters
    ----------
    name : str
        The command-line name (non-empty, no commas).
    factory : callable
        Called as ``factory(env_id, **kwargs)``; returns a :class:`~beam_agents.base.Policy`.
    description : str, optional
        One line, for the list of policies.
    overwrite : bool, optional
        Replace a policy registered under the name already.

    Raises
    ------
    ValueError
        The name is taken (unless ``overwrite``) or is not a non-empty string without commas.
    """
    if not isinstance(name, str) or not name or "," in name:
        raise ValueError(f"a policy name must be a non-empty string without commas, got {name!r}")
    if name in POLICIES and not overwrite:
        raise ValueError(f"a policy named {name!r} is registered already")
    POLICIES[name] = PolicyEntry(name, factory, description)


def register_path_loader(loader: PathLoader) -> None:
    """Register a loader for names that are existing paths (files or directories).

    Loaders are tried newest first, so a loader registered later takes precedence (a user's own
    loader over the built-in Stable-Baselines3 one).

    Parameters
    ----------
    loader : callable
        Called as ``loader(path, env_id)``; returns a :class:`~beam_agents.base.Policy`, or None when
        the path is not its kind.
    """
    _PATH_LOADERS.append(loader)


def policy_names() -> list[str]:
    """The registered names, in registration order."""
    return list(POLICIES)


def shipped_agents(env_id: str) -> list[str]:
    """The names of the learned agents shipped for ``env_id`` (``ppo``, ``sac``, ``es``; files in
    ``agents/pretrained/``), in that order."""
    from beam_agents.learned.catalogue import shipped_files
    from beam_agents.training.es_run import shipped_es_file

    names = [n for n in SHIPPED if shipped_files(n, env_id)[0].is_file()]
    return names + ["es"] * shipped_es_file(env_id).is_file()


def load_policy(name: str, env_id: str | None = None, **kwargs: Any) -> Policy:
    """The policy of a registered name (or a model file a registered loader accepts).

    Parameters
    ----------
    name : str
        A name of :func:`policy_names` or a path to a saved model.
    env_id : str or None, optional
        The environment it will act in (factories that need it, e.g. to pick a shipped model).
    **kwargs
        Passed to the factory (or to the path loader, e.g. ``trust_pickle=True``).

    Returns
    -------
    Policy
        The policy (a registered name's is named ``name``).

    Raises
    ------
    ValueError
        For an unknown name, listing the valid ones (or a path no registered loader accepts).
    """
    if name in POLICIES:
        policy = POLICIES[name].factory(env_id, **kwargs)
        policy.name = name
        return policy
    if Path(name).exists():  # a model file, or a run directory holding one
        for loader in reversed(_PATH_LOADERS):
            policy = loader(name, env_id, **kwargs) if kwargs else loader(name, env_id)
            if policy is not None:
                return policy
        raise ValueError(f"no registered loader accepts the path {name!r}")
    hint = " or a path to a saved model" if _PATH_LOADERS else ""
    raise ValueError(f"unknown policy {name!r}; valid policies: {', '.join(POLICIES)}{hint}")


register_policy("fixed", lambda env_id, **kw: FixedPolicy(**kw), "held at the starting position")
register_policy("best-fixed", lambda env_id, **kw: BestFixedPolicy(**kw), "best constant x0 (searched)")
register_policy(
    "baseline",
    lambda env_id, **kw: StepwiseOptimizer(**kw),
    "the paper's stepwise optimizer (the env's objective, robust)",
)
register_policy(
    "stepwise",
    lambda env_id, **kw: StepwiseOptimizer(**{"name": "stepwise", **kw}),
    "the same as baseline, under its class's and file's name",
)
register_policy(
    "baseline-gradient",
    lambda env_id, **kw: StepwiseOptimizer(method="gradient", **kw),
    "stepwise optimizer, the paper's finite-difference gradient search",
)
register_policy(
    "baseline-beam",
    lambda env_id, **kw: StepwiseOptimizer(objective="beam", **kw),
    "stepwise optimizer, whole-beam objective (Eq 69)",
)


def _oracle(env_id: str | None, **kwargs: Any) -> CEMOracle:
    """The oracle, with the tier's larger search on the tier's ids, -v0 and -v1 (VIBRATION_BUDGET)."""
    base = dict(VIBRATION_BUDGET) if env_id in (*VIBRATION_ENV_IDS, *V1_ENV_IDS) else {}
    return CEMOracle(**{**base, **kwargs})


register_policy("oracle", _oracle, "CEM over x0(t) knowing the episode")
register_policy(
    "oracle-lqr",
    lambda env_id, **kw: LQROracle(**kw),
    "receding-horizon LQR on the exact modal model steering the block's Coriolis load, knowing the episode",
)
register_policy(
    "lqr-observer",
    lambda env_id, **kw: ObserverLQR(**kw),
    "oracle-lqr's LQR on a Kalman filter of the -v1 instruments and the nominal model (delay-aware)",
)
register_policy(
    "lqr-identify",
    lambda env_id, **kw: IdentifyLQR(**kw),
    "candidate plants scored against the -v1 instruments, a park planned on the best, oracle-lqr's LQR on it",
)
register_policy(
    "oracle-mpc",
    lambda env_id, **kw: MPCOracle(**kw),
    "receding-horizon CEM over fast actuator motions, knowing the episode",
)
register_policy(
    "oracle-rollout",
    lambda env_id, **kw: RolloutOracle(**kw),
    "the best of three first moves, each followed by parking at the high bound (40 steps simulated), "
    "knowing the episode",
)

# the shipped Stable-Baselines3 agents (agents/pretrained/) and paths to model zips or run directories
for _name in SHIPPED:
    register_policy(
        _name,
        lambda env_id, _n=_name, **kw: load_sb3_policy(_n, env_id, **kw),
        f"the shipped {_name.upper()} agent of the env (agents/pretrained/)",
    )
register_path_loader(path_loader)


NOT_SHIPPED_ES: dict[str, str] = {env_id: NOT_SHIPPED[("ppo", env_id)] for env_id in V1_ENV_IDS}
"""Env ids deliberately left without a shipped ES agent, and why (the -v1 ids)."""


def _shipped_es(env_id: str | None, **kwargs: Any) -> Policy:
    """The shipped ES agent of ``env_id`` (``agents/pretrained/es-{EnvName}.json``)."""
    from beam_agents.learned.es_policy import load_es_policy
    from beam_agents.training.es_run import shipped_es_file

    if kwargs:
        raise ValueError(f"the shipped es agent takes no options, got {sorted(kwargs)}")
    if env_id is None:
        raise ValueError("the shipped es agent needs the env id")
    path = shipped_es_file(env_id)
    if not path.is_file():
        why = NOT_SHIPPED_ES.get(env_id, "none trained for it")
        raise ValueError(
            f"no shipped es agent for {env_id} ({path.name} is not in agents/pretrained/): {why}; train one "
            f"with `python train.py --algo es --env {env_id}`"
        )
    policy = load_es_policy(path, name="es")
    if policy.env_id != env_id:
        raise ValueError(f"{path}: made for {policy.env_id}, not {env_id}")
    return policy


def _es_path_loader(path: str, env_id: str | None, **kwargs: Any) -> Policy | None:
    """An ES policy file (``*.json`` of :data:`~beam_agents.learned.es_policy.ES_FORMAT`) or an ES run
    directory."""
    from beam_agents.files.run_directory import RunDirectory
    from beam_agents.learned.es_policy import ES_FORMAT, load_es_policy

    p = Path(path)
    if p.is_dir():
        p = RunDirectory(p).es_best_model
        if not p.is_file():
            return None
    elif p.suffix != ".json" or ES_FORMAT not in p.read_text(errors="replace")[:200]:
        return None
    policy = load_es_policy(p, name=str(path))
    if env_id is not None and policy.env_id != env_id:
        raise ValueError(f"{p}: an ES policy made for {policy.env_id}, not {env_id}")
    return policy


register_policy("es", _shipped_es, "the shipped ES agent of the env (agents/pretrained/es-*.json)")
register_path_loader(_es_path_loader)
