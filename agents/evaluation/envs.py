"""The env each policy is evaluated on: keywords from the command line, and the agents' own envs.

A learned agent is evaluated on the env it was trained for (the env keywords of its run's
``config.yml`` or provenance JSON); command-line keywords that would change that env are an error.
When every agent was trained on the same env, all policies run on it, so that paired differences
compare like with like.
"""

from __future__ import annotations

import dataclasses
import json
from typing import Any

import gymnasium as gym

from beam_agents.files.env_kwargs import plain_env_kwargs

__all__ = ["PolicyEnvs", "agent_env", "env_kwargs", "policy_envs"]


def _json_object(text: str | None, flag: str) -> dict[str, Any]:
    if not text:
        return {}
    try:
        value = json.loads(text)
    except json.JSONDecodeError as e:
        raise ValueError(f"{flag} is not valid JSON: {e}") from None
    if not isinstance(value, dict):
        raise ValueError(f"{flag} must be a JSON object, got {text!r}")
    return value


def env_kwargs(
    env_json: str | None, scenario: str | None, scenario_json: str | None, env_id: str | None = None
) -> dict[str, Any]:
    """The keywords of ``gym.make`` from the command line.

    Parameters
    ----------
    env_json
        ``--env-kwargs``: a JSON object of keywords (``options`` and ``params`` are PhysicsOptions
        and BeamParams.paper() fields).
    scenario
        ``--scenario``: a registered scenario's name.
    scenario_json
        ``--scenario-kwargs``: a JSON object of fields of ``scenario`` (or of the env's default
        scenario) to replace.
    env_id
        The env (its default scenario, for ``scenario_json`` without ``scenario``).

    Raises
    ------
    ValueError
        Invalid JSON, not an object, or a scenario given in ``env_json``.
    TypeError
        A scenario field that does not exist.
    """
    from beam_env.envs.scenarios import DEFAULT_SCENARIO, get_scenario
    from beam_env.physics import PhysicsOptions

    kwargs = _json_object(env_json, "--env-kwargs")
    if "scenario" in kwargs:
        raise ValueError("give the scenario with --scenario (and --scenario-kwargs), not in --env-kwargs")
    kwargs = plain_env_kwargs(kwargs)
    changes = _json_object(scenario_json, "--scenario-kwargs")
    if changes:
        if scenario is None and env_id is not None:
            from gymnasium.envs.registration import load_env_creator

            spec = gym.spec(env_id)
            cls = load_env_creator(spec.entry_point)
            scenario = spec.kwargs.get("scenario") or getattr(cls, "default_scenario", DEFAULT_SCENARIO)
        base = get_scenario(scenario or DEFAULT_SCENARIO)
        for key, value in changes.items():
            if key == "options" and isinstance(value, dict):
                changes[key] = PhysicsOptions(**value)
            elif isinstance(value, list):
                changes[key] = tuple(value)
        kwargs["scenario"] = dataclasses.replace(base, name=f"{base.name}+", **changes)
    elif scenario is not None:
        kwargs["scenario"] = scenario
    return kwargs


def _differences(a: Any, b: Any, prefix: str = "") -> list[str]:
    """The fields in which two dataclasses of one type differ, ``name (a trained, b asked)``; a field
    that is itself a dataclass (``options``, ``params``) is listed by its own fields."""
    out = []
    for f in dataclasses.fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if x == y:
            continue
        if dataclasses.is_dataclass(x) and type(x) is type(y):
            out.extend(_differences(x, y, f"{prefix}{f.name}."))
        else:
            out.append(f"{prefix}{f.name} ({x!r:.60} trained, {y!r:.60} asked)")
    return out


def agent_env(env_id: str, name: str, trained: dict[str, Any], asked: dict[str, Any]) -> gym.Env:
    """The env an agent was trained for, ``gym.make(env_id, **trained)``, checked against ``asked``.

    Parameters
    ----------
    env_id
        The env id.
    name
        The agent's name, for messages.
    trained
        The env keywords of its training run.
    asked
        The keywords the command line asks for (:func:`env_kwargs`).

    Raises
    ------
    ValueError
        The trained env cannot be made, or ``asked`` would change it (naming the settings that differ).
    """
    try:
        env = gym.make(env_id, **plain_env_kwargs(trained))
    except (TypeError, ValueError) as e:
        raise ValueError(f"policy {name!r}: cannot make the env it was trained on ({trained}): {e}") from None
    if not asked:
        return env
    try:
        wanted = gym.make(env_id, **{**plain_env_kwargs(trained), **asked})
    except (TypeError, ValueError) as e:
        env.close()
        raise ValueError(f"cannot make {env_id}: {e}") from None
    a, b = getattr(env.unwrapped, "config", None), getattr(wanted.unwrapped, "config", None)
    wanted.close()
    if a != b:
        env.close()
        if dataclasses.is_dataclass(a) and type(a) is type(b):
            diff = _differences(a, b)
        else:
            diff = ["its keywords"]
        raise ValueError(
            f"policy {name!r} was trained on {env_id} with {trained or 'its default keywords'}; "
            f"--env-kwargs / --scenario / --scenario-kwargs would change that env in {'; '.join(diff)}: "
            f"leave them out (each agent is evaluated on the env it was trained for) or give the trained "
            f"values"
        )
    return env


@dataclasses.dataclass
class PolicyEnvs:
    """Where each policy runs (:func:`policy_envs`).

    Attributes
    ----------
    env
        The env of the policies that are not agents (the agents' shared env when there is one).
    agent_envs
        Each agent's own env, by policy name.
    trained
        Each agent's trained env keywords, by policy name.
    run_kwargs
        The env keywords each policy runs with, as recorded in the JSON, by policy name.
    mixed
        The agents were trained on different env settings (each runs on its own env).
    """

    env: gym.Env
    agent_envs: dict[str, gym.Env]
    trained: dict[str, dict[str, Any]]
    run_kwargs: dict[str, dict[str, Any]]
    mixed: bool

    def of(self, name: str) -> gym.Env:
        """The env policy ``name`` runs on."""
        return self.agent_envs.get(name, self.env)

    def close(self) -> None:
        """Close every env (each once)."""
        for e in {id(e): e for e in [self.env, *self.agent_envs.values()]}.values():
            e.close()


def policy_envs(
    env_id: str, policies: dict[str, Any], env: gym.Env, asked: dict[str, Any], asked_json: dict[str, Any]
) -> PolicyEnvs:
    """The env of each policy: the agents' own (those with ``env_kwargs``), the others ``env``.

    Parameters
    ----------
    env_id
        The env id.
    policies
        The policies by name.
    env
        ``gym.make(env_id, **asked)`` (closed and replaced when every agent shares a non-default env).
    asked
        The command line's keywords (:func:`env_kwargs`).
    asked_json
        The same as given (JSON values, with ``scenario`` and ``scenario_kwargs``), for the record.

    Raises
    ------
    ValueError
        ``asked`` would change an agent's env (:func:`agent_env`).
    """
    trained = {
        n: dict(p.env_kwargs) for n, p in policies.items() if isinstance(getattr(p, "env_kwargs", None), dict)
    }
    envs = {n: agent_env(env_id, n, t, asked) for n, t in trained.items()}
    others = dict(asked_json)
    configs = [getattr(e.unwrapped, "config", None) for e in envs.values()]
    shared = bool(trained) and all(c == configs[0] for c in configs)
    if shared and next(iter(trained.values())):  # everyone runs on the agents' env: like with like
        env.close()
        env = envs[next(iter(envs))]
        others = {**next(iter(trained.values())), **others}
    run_kwargs = {n: ({**trained[n], **asked_json} if n in trained else others) for n in policies}
    return PolicyEnvs(env, envs, trained, run_kwargs, mixed=bool(trained) and not shared)
