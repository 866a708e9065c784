"""Policies for the beam_env environments, and the registry of their command-line names.

Baselines: the paper's stepwise optimizer (``baseline``, :mod:`.stepwise`), ``fixed`` and
``best-fixed`` (:mod:`.fixed`). References that know the episode: ``oracle`` and ``oracle-mpc``
(:mod:`.oracle`), ``oracle-lqr`` (:mod:`.lqr`), ``oracle-rollout`` (:mod:`.rollout`). Learned agents:
``es`` (:mod:`.es_policy`), ``ppo`` and ``sac`` (:mod:`.sb3_policy`, :mod:`.sb3_gated`). The -v1
observer: :mod:`.observer`. ``python evaluate.py --list`` prints them all.

    from agents import load_policy
    policy = load_policy("baseline")
    obs, info = env.reset(seed=0)
    policy.reset(env)
    action, _ = policy.predict(obs, deterministic=True)
"""

from .base import Lookahead, Policy, clone_env
from .fixed import BestFixedPolicy, FixedPolicy
from .oracle import CEMOracle, RecedingHorizonOracle
from .registry import POLICIES, load_policy, policy_names, register_path_loader, register_policy
from .stepwise import StepwiseOptimizer

__all__ = [
    "POLICIES",
    "BestFixedPolicy",
    "CEMOracle",
    "FixedPolicy",
    "Lookahead",
    "Policy",
    "RecedingHorizonOracle",
    "StepwiseOptimizer",
    "clone_env",
    "load_policy",
    "policy_names",
    "register_path_loader",
    "register_policy",
]
