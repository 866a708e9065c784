"""Policies for the beam_env environments: the paper's stepwise optimizer (the baseline), fixed
positions, a long-horizon oracle, and the registry of their command-line names.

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
