"""Env keywords as files keep them (YAML, JSON: a run's config, an agent's file) and as ``gym.make``
takes them (:func:`plain_env_kwargs`)."""

from __future__ import annotations

from typing import Any

__all__ = ["plain_env_kwargs"]


def plain_env_kwargs(kwargs: dict[str, Any]) -> dict[str, Any]:
    """Env keywords from YAML / JSON values as ``gym.make`` takes them.

    ``options`` and ``params`` mappings become :class:`~beam_env.physics.PhysicsOptions` and
    :meth:`BeamParams.paper(...) <beam_env.physics.BeamParams.paper>`, an ``x0_bounds`` list a tuple.
    """
    from beam_env.physics import BeamParams, PhysicsOptions

    out = dict(kwargs)
    if isinstance(out.get("options"), dict):
        out["options"] = PhysicsOptions(**out["options"])
    if isinstance(out.get("params"), dict):
        out["params"] = BeamParams.paper(**out["params"])
    if isinstance(out.get("x0_bounds"), list):
        out["x0_bounds"] = tuple(out["x0_bounds"])
    return out
