"""The registered ids: each is one of the two env classes with keyword defaults.

The vibration tier and the -v1 loop are not classes of their own. They are
:class:`~beam_env.envs.movable_support.MovableSupportBeamEnv` and
:class:`~beam_env.envs.sliding_mass.SlidingMassBeamEnv` (and their vector envs) registered with the
keywords of :data:`ENV_KWARGS`, as Gymnasium registers its variants (``LunarLander-v3`` with
``continuous=True``, ``FrozenLake8x8-v1`` with ``map_name="8x8"``). ``gym.make(id).spec.kwargs``
shows them; a keyword given to ``gym.make`` or ``gym.make_vec`` overrides them. Every keyword is
described in the env classes' docstrings; here is what each id sets, and why.

## The vibration tier (``*Vibration-v0``; :data:`VIBRATION_KWARGS`)

* ``objective="vibration"``: ``reward = -(y_vib / y_ref)**2 - effort_weight * (...)`` with
  ``y_vib = y_tip - y_qs`` the tip's deviation from its quasi-static equilibrium ``y_qs``, the exact
  static tip deflection of the same beam (payload, support or block where the solver has it) under
  the loads at the step's end (gravity and the arm's motion, and the block's Coriolis load). The
  predictable sag, which calibration or feedforward removes, is not scored; the vibration about it,
  what limits a fast arm's settling, is (:data:`beam_env.envs.config.OBJECTIVES`).
  ``info["tip_static"]`` is ``y_qs`` and ``info["tip_vibration"]`` is ``y_vib`` (m).
* ``scenario="fast-indexing"``: two fast indexing moves per 1.5 s episode (5-20 deg in 0.15-0.3 s,
  quintic; up to 8.9 g at the tip), payloads 0-1 kg, from static equilibrium; for the block its
  Coriolis load and moving-mass terms on (the latter on the fast path), for the support the
  block-only Coriolis load dropped (:data:`beam_env.envs.scenarios.VIBRATION_SCENARIO`).

Here the best constant position changes from episode to episode and a long-horizon search over x0(t)
beats it; the study and its check on the continuous FEM are in
``benchmarks/results/vibration_tier.md``. The support's tier also sets
(:data:`SUPPORT_VIBRATION_KWARGS`):

* ``x0_bounds_fraction=(0.1, 0.5)``: a support that rides on the inner half of the arm. On the
  -v0 env's track to 0.95 l a support parked near the tip all but pins it, and the best constant
  leaves almost no vibration: nothing to control.
* ``n_substeps=8``: the support moves in 8 substeps of 0.625 ms per step. On this objective the
  quasistatic procedure's error for a moving pin (the paper's, Eqs 90-93: the state is projected
  onto the modes of the new position, which drops the constraint's velocity term
  ``y_t(x0) = -x0_dot y_x(x0)``) dominates with one substep: policies that move the support fast
  score 2-10 times less vibration in the env than on the continuous FEM. With 8 substeps every
  policy's mean return is within 0.3 % of the FEM's (40 seeds, ``benchmarks/results/vibration_tier.md``),
  at a sixth of the speed. ``n_substeps=1, options=PhysicsOptions(moving_support=True)`` carries the
  term instead (within 0.1 % of the FEM, 3.9x faster; ``benchmarks/results/support_transport.md``);
  the id keeps 8 substeps so that its published numbers stand.

## The -v1 loop (``*Vibration-v1``; the tier's keywords and :data:`V1_KWARGS`)

What hardware adds between the plant and the policy (every one is also a keyword of every id, off on
the -v0 ids; docs/v1_tier.md):

* **instruments** (``sensors=True``): the observation is what a tip accelerometer, two bending
  strain gauges, the linear axis's encoder and the arm's joint encoder read, with their noise and
  quantization, plus the robot controller's own motion plan (the observation table, the
  instruments and the sources of their figures: :mod:`beam_env.envs.instruments`); the modal state
  and the tip deflection are not observed (they stay in ``info``, and ``observe_modes`` /
  ``observe_vibration`` still append them if asked);
* **latency** (``observation_delay=1``, ``action_delay=0``): the measured entries are one control
  step (5 ms) old, sampling and computation within one period; a command can also act late;
* **a drive's limit** (``actuator_accel=100`` m/s^2; speed 1 m/s): a tubular linear motor moving the
  0.6 kg block or the support's carriage (:data:`beam_env.envs.instruments.DRIVE_ACCEL`), instead of
  -v0's unbounded acceleration;
* **an uncertain plant** (``randomize=True``): every episode draws EI (x0.9-x1.1), the damping ratio
  (x0.5-x2) and the payload mass (x0.8-x1.2) (:mod:`beam_env.envs.uncertainty`); the observation
  carries the nominal payload, ``info`` the true values (``tip_mass``; ``tip_mass_nominal``,
  ``flexural_rigidity``, ``damping_ratio``);
* a 0.4 s **preview** of the arm's plan every 10 ms (``preview=40``, ``preview_stride=2``).

The reward is the tier's, of the true plant, with y_ref of the nominal payloads (so -v0 and -v1
returns are on one scale). The start is the tier's (static equilibrium of the episode's true plant
at rest, x0 drawn in ``x0_bounds``); the delay line holds the reading at rest, the action queue the
start x0. The draw order from the env's generator: the scenario's episode, x0, the plant (EI,
damping, payload levels), the seed of the sensor noise. Truncated at the horizon (1.5 s, 300
steps), never terminated.

## Version history

* ``*Vibration-v1``: the vibration tier through instruments, latency, a drive's limit and an
  uncertain plant.
* ``*Vibration-v0``: unchanged (Gymnasium warns that a newer version exists). The classes
  ``MovableSupportVibrationEnv``, ``SlidingMassVibrationEnv``, their ``V1`` and vector versions
  (0.1.0) are deprecated aliases of the registered ids, removed in 0.3.0.

This module imports nothing of beam_env (``import beam_env`` registers the ids without building
anything).
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "ENTRY_POINTS",
    "ENV_IDS",
    "ENV_KWARGS",
    "SUPPORT_VIBRATION_KWARGS",
    "V1_ENV_IDS",
    "V1_KWARGS",
    "VIBRATION_ENV_IDS",
    "VIBRATION_KWARGS",
    "env_kwargs",
    "register_envs",
]

ENV_IDS = (
    "beam_env/MovableSupportBeam-v0",
    "beam_env/SlidingMassBeam-v0",
    "beam_env/MovableSupportVibration-v0",
    "beam_env/SlidingMassVibration-v0",
    "beam_env/MovableSupportVibration-v1",
    "beam_env/SlidingMassVibration-v1",
)
VIBRATION_ENV_IDS = ENV_IDS[2:4]
"""The vibration tier's -v0 ids (the state observed, no latency, the nominal plant)."""
V1_ENV_IDS = ENV_IDS[4:]
"""The -v1 tier: the vibration tier through the loop a real arm has (instruments, latency, a drive's
limits, an uncertain plant)."""

VIBRATION_KWARGS: dict[str, Any] = {"scenario": "fast-indexing", "objective": "vibration"}
"""The vibration tier's keywords (both models)."""

SUPPORT_VIBRATION_KWARGS: dict[str, Any] = {
    **VIBRATION_KWARGS,
    "x0_bounds_fraction": (0.1, 0.5),
    "n_substeps": 8,
}
"""The support's vibration tier: the tier's keywords, the inner half of the arm, 8 substeps."""

V1_KWARGS: dict[str, Any] = {
    "sensors": True,
    "observation_delay": 1,
    "actuator_accel": 100.0,  # beam_env.envs.instruments.DRIVE_ACCEL (a test holds them equal)
    "randomize": True,
    "preview": 40,
    "preview_stride": 2,
}
"""What the -v1 ids add to the -v0 tier: the instruments' observation, one step of latency
(sampling and computation within one 5 ms period), the drive's acceleration limit, the uncertain
plant, and a 0.4 s preview of the arm's plan every 10 ms."""

ENV_KWARGS: dict[str, dict[str, Any]] = {
    ENV_IDS[0]: {},
    ENV_IDS[1]: {},
    ENV_IDS[2]: SUPPORT_VIBRATION_KWARGS,
    ENV_IDS[3]: VIBRATION_KWARGS,
    ENV_IDS[4]: {**SUPPORT_VIBRATION_KWARGS, **V1_KWARGS},
    ENV_IDS[5]: {**VIBRATION_KWARGS, **V1_KWARGS},
}
"""Each id's keywords (its spec's ``kwargs``); the rest are the env class's defaults."""

_SUPPORT = (
    "beam_env.envs.movable_support:MovableSupportBeamEnv",
    "beam_env.envs.vector:MovableSupportBeamVectorEnv",
)
_MASS = ("beam_env.envs.sliding_mass:SlidingMassBeamEnv", "beam_env.envs.vector:SlidingMassBeamVectorEnv")
ENTRY_POINTS: dict[str, tuple[str, str]] = dict(zip(ENV_IDS, (_SUPPORT, _MASS) * 3, strict=True))
"""Each id's entry point and vector entry point (model 1 or model 2)."""


def env_kwargs(env_id: str) -> dict[str, Any]:
    """The keywords id ``env_id`` registers (a copy; the ``beam_env:`` prefix is accepted).

    Raises
    ------
    ValueError
        An id that is not one of :data:`ENV_IDS`.
    """
    name = env_id.split(":", 1)[-1] if isinstance(env_id, str) else None
    if name not in ENV_KWARGS:
        raise ValueError(f"env_id must be one of {list(ENV_IDS)}, got {env_id!r}")
    return dict(ENV_KWARGS[name])


def register_envs() -> None:
    """Register every id of :data:`ENV_IDS` with Gymnasium (ids already registered are kept).

    No ``max_episode_steps``: the env truncates itself at the scenario's horizon (which depends on the
    scenario and dt), so no TimeLimit wrapper is added.
    """
    from gymnasium.envs.registration import register, registry

    for env_id, (entry, vector_entry) in ENTRY_POINTS.items():
        if env_id not in registry:
            register(id=env_id, entry_point=entry, vector_entry_point=vector_entry, kwargs=env_kwargs(env_id))
