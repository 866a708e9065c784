"""Policies for the beam_env environments, and the registry of their command-line names.

The rooms (each a subpackage; imports run one way, ``tests/agents/test_layout.py``):

* ``baselines/``: the paper's stepwise optimizer (``baseline``, :mod:`.baselines.stepwise`),
  ``fixed`` and ``best-fixed`` (:mod:`.baselines.fixed`);
* ``references/``: policies that know the episode: ``oracle`` and ``oracle-mpc``
  (:mod:`.references.oracle`), ``oracle-lqr`` (:mod:`.references.lqr`), ``oracle-rollout``
  (:mod:`.references.rollout`); and the -v1 block's model-based controllers built on the LQR, which
  know the robot's plan and the plant's tolerances but not the episode's state or true plant:
  ``lqr-observer`` (:mod:`.references.lqr_observer`) and ``lqr-identify``
  (:mod:`.references.lqr_identify`);
* ``learned/``: the ES agents' MLP (:mod:`.learned.es_policy`, ``es``), SB3 loading
  (:mod:`.learned.sb3_policy`, ``ppo`` and ``sac``; the shipped ones: :mod:`.learned.catalogue`) and
  that MLP as SB3 policies (:mod:`.learned.sb3_gated`);
* ``files/``: the one atomic writer (:mod:`.files.atomic`), safe loading (:mod:`.files.safe_loading`:
  no pickle runs unless trusted; :mod:`.files.vecnormalize`), a run's files (:mod:`.files.run_directory`);
* ``evaluation/``: running episodes and their statistics, the scripts' arguments, envs and report;
* ``training/``: train.py's parts (run config, envs, callbacks, model, comparison, ES, DAgger).

Beside them: :mod:`.base` (the Policy interface), :mod:`.registry` (the names), :mod:`.observer`
(the -v1 Kalman filter, a policy component), :mod:`.native_vec_env` (an SB3 VecEnv over the native
vector env), :mod:`.action_repeat`, :mod:`.checks`. ``python evaluate.py --list`` prints every policy.

The folder is ``agents/``; the package imports as ``beam_agents`` (``agents`` is another PyPI
project's name). In a checkout, ``import agents`` and the old flat names still work, with a
``DeprecationWarning`` (:mod:`._moved`).

    from beam_agents import load_policy
    policy = load_policy("baseline")
    obs, info = env.reset(seed=0)
    policy.reset(env)
    action, _ = policy.predict(obs, deterministic=True)
"""

if __name__ == "agents":  # the checkout's folder imported by its name: it is beam_agents (no 2nd copy)
    from beam_agents._moved import alias_checkout

    alias_checkout()

from beam_agents.base import Lookahead, Policy, clone_env
from beam_agents.baselines.fixed import BestFixedPolicy, FixedPolicy
from beam_agents.baselines.stepwise import StepwiseOptimizer
from beam_agents.references.oracle import CEMOracle, MPCOracle
from beam_agents.registry import POLICIES, load_policy, policy_names, register_path_loader, register_policy
from beam_env._deprecation import moved_names

# the oracle's class name before it matched its command-line name (oracle-mpc); goes in 0.3.0
__getattr__, _ = moved_names(__name__, {"RecedingHorizonOracle": "beam_agents.references.oracle:MPCOracle"})

__all__ = [
    "POLICIES",
    "BestFixedPolicy",
    "CEMOracle",
    "FixedPolicy",
    "Lookahead",
    "Policy",
    "MPCOracle",
    "StepwiseOptimizer",
    "clone_env",
    "load_policy",
    "policy_names",
    "register_path_loader",
    "register_policy",
]
