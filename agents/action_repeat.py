"""The action repeat of a trained agent: env steps each of its decisions holds its action.

An agent is trained through :class:`beam_env.envs.wrappers.ActionRepeat` when its zoo hyperparameters
say so (``env_wrapper: [{beam_env.envs.wrappers.ActionRepeat: {repeat: K}}]``, as in
``configs/*.yml``); train.py trains it so and :class:`beam_agents.learned.sb3_policy.SB3Policy` replays it
on the plain env by holding each action for K steps. Nothing here imports a wrapper by its path: the path
is matched as text.
"""

from __future__ import annotations

from typing import Any

__all__ = ["ACTION_REPEAT_PATHS", "action_repeat_of", "check_action_repeat", "env_wrapper_specs"]

ACTION_REPEAT_PATHS = ("beam_env.envs.wrappers.ActionRepeat", "beam_env.envs.ActionRepeat")
"""The class paths an ``env_wrapper`` entry may name (matched as text: nothing is imported)."""


def env_wrapper_specs(hyperparams: dict[str, Any]) -> list[tuple[str, dict[str, Any]]]:
    """The zoo-style ``env_wrapper`` entry of ``hyperparams`` as ``(class path, kwargs)`` pairs, in order.

    Accepted forms (rl-baselines3-zoo's): a dotted class path, a one-key mapping
    ``{class path: kwargs}``, or a list of those. Absent or None: ``[]``.

    Parameters
    ----------
    hyperparams
        The zoo hyperparameters of one env.

    Raises
    ------
    ValueError
        Any other form (the message shows the entry and what was expected).
    """
    spec = hyperparams.get("env_wrapper")
    if spec is None:
        return []
    out = []
    for item in spec if isinstance(spec, list) else [spec]:
        if isinstance(item, str):
            out.append((item, {}))
            continue
        if isinstance(item, dict) and len(item) == 1:
            ((path, kwargs),) = item.items()
            if isinstance(path, str) and (kwargs is None or isinstance(kwargs, dict)):
                out.append((path, dict(kwargs or {})))
                continue
        raise ValueError(
            f"env_wrapper: expected a class path such as 'beam_env.envs.wrappers.ActionRepeat', a mapping "
            f"{{class path: {{keyword: value}}}} or a list of those, got {item!r}"
        )
    return out


def action_repeat_of(hyperparams: dict[str, Any]) -> int:
    """How many env steps each decision of an agent trained with ``hyperparams`` holds its action.

    Parameters
    ----------
    hyperparams
        The zoo hyperparameters of one env.

    Returns
    -------
    int
        1 without an ``env_wrapper``; the product of the ``repeat`` of its
        :class:`~beam_env.envs.wrappers.ActionRepeat` entries otherwise.

    Raises
    ------
    ValueError
        An entry that is not ActionRepeat (an agent trained through another wrapper could not be
        evaluated on the plain env the other policies see), or bad keywords.
    """
    from beam_env.envs.wrappers import ActionRepeat

    repeat = 1
    for path, kwargs in env_wrapper_specs(hyperparams):
        if path not in ACTION_REPEAT_PATHS:
            raise ValueError(
                f"env_wrapper: {path!r} is not supported; the only wrapper an agent may be trained through "
                f"is beam_env.envs.wrappers.ActionRepeat (its policy replays it on the plain env)"
            )
        if set(kwargs) - {"repeat"}:
            raise ValueError(f"env_wrapper: ActionRepeat takes only 'repeat', got {sorted(kwargs)}")
        try:
            repeat *= ActionRepeat.check_repeat(kwargs.get("repeat", ActionRepeat.DEFAULT_REPEAT))
        except ValueError as exc:
            raise ValueError(f"env_wrapper: ActionRepeat: {exc}") from exc
    return repeat


def check_action_repeat(value: Any) -> int:
    """``value`` as an action repeat (an integer >= 1).

    Raises
    ------
    ValueError
        ``value`` is not an integer >= 1 (the message names ``action_repeat``).
    """
    from beam_env.envs.wrappers import ActionRepeat

    try:
        return ActionRepeat.check_repeat(value)
    except ValueError:
        raise ValueError(
            f"action_repeat must be an integer >= 1 (env steps per decision), got {value!r}"
        ) from None
