"""Model 1 of the paper: the beam with a movable pin support (Eqs 14-21)."""

from __future__ import annotations

from typing import ClassVar

from beam_env._deprecation import variant_classes

from .base import BeamEnv
from .observation import observation_table

__all__ = ["MovableSupportBeamEnv"]


class MovableSupportBeamEnv(BeamEnv):
    """The paper's model 1: a flexible beam on a linkage-driven arm with a movable pin support.

    ## Description

    A uniform Euler-Bernoulli beam of length l (data of Eq 94: l = 1 m, EI = 25.8 kN m^2,
    m = 3 kg/m) is clamped at the end B of a four-bar linkage's beam link, carries a payload m_p
    at its free end and rests on a pin support at x0 that the agent moves along it (Eqs 14-21).
    The arm swings (theta(t), a_B^t(t): Eqs 2-13); gravity and the arm's motion load the beam
    (Eq 16) and it vibrates. The goal is the paper's: keep the tip deflection small (Eq 67) by
    moving the support. The beam is solved exactly in its modes (8 kept, with a static correction;
    1% modal damping), on exact modes tabulated on a grid of x0 (``n_grid`` points over
    ``x0_bounds``; the support sits at the nearest grid point).

    ## Action space

    ``Box(-1, 1, (1,), float32)``: the commanded position of the support, mapped linearly onto
    ``env.unwrapped.x0_bounds = (low, high)`` in metres (-1 -> low, +1 -> high; default
    (0.10 l, 0.95 l)). Actions outside [-1, 1] are clipped; NaN or inf raise ``ValueError``; any shape other
    than (1,) raises ``ValueError``; ``step`` before ``reset`` or after the episode ended raises
    ``RuntimeError`` (through ``gym.make``, a step before the first reset raises Gymnasium's
    ``ResetNeeded``).

    The support does not jump to the command: an actuator moves it toward the command with at most
    ``actuator_speed`` (m/s; default 1 m/s, i.e. 5 mm per default step) and, if given,
    ``actuator_accel`` (m/s^2; default unlimited). The solver sees the path the actuator really
    takes: each step of ``dt`` is split into ``n_substeps`` substeps of ``h = dt / n_substeps``; in
    each the support is moved to the mode-table grid point nearest the actuator's position at the
    substep's midpoint (the state is projected cell by cell, energy change reported) and held there
    while the state is propagated exactly (the paper's quasistatic procedure, Eqs 90-93).

    ## Observation space

    ``Box(float32)`` of 9 entries, more with the options below (25 with ``observe_modes=True`` and
    8 modes). Every entry is scaled to O(1); entries without a natural bound are clipped to +-1e4
    (finite bounds keep both checkers quiet). Scales: ``y_ref`` (below), ``v_ref = sqrt(g y_ref)``,
    ``g / l`` with g = 9.81 m/s^2.

    {observation_table}

    M is the beam's mass plus the largest payload (plus the block for model 2). The modes are the
    exact mass-normalized modes of the grid point the support sits at (they change with x0).
    theta itself (unwrapped) is in ``info["theta"]``; the maneuver is open loop, so what the agent
    knows about it is the arm's current motion and the time left, and with ``preview`` its plan.

    ## Rewards

    ``reward = -(y_tip / y_ref)**2 - effort_weight * (delta_x0 / (high - low))**2`` at the end of
    every step, a Python float; ``delta_x0`` is the distance the support moved in the step and
    ``effort_weight`` is 0 by default. ``y_ref`` (``env.unwrapped.y_ref``) is the static tip
    deflection of the plain cantilever (no support, no block) under its own weight and the
    scenario's largest payload in 1 g: ``g (m l^4 / (8 EI) + m_p l^3 / (3 EI))``, 0.397 mm for
    m_p = 2 kg and 0.524 mm for 3 kg with the paper's beam. So a cantilever hanging still in 1 g
    earns -1 per step; the paper's tip objective (Eq 67, the integral of y(l)^2) is
    ``-y_ref**2 * dt * return``. That is ``objective="tip"``, the default; ``objective="beam"`` scores
    Eq 69 as the mean square over the beam, ``(1/l) int (y / y_ref)^2 dx``, and
    ``objective="vibration"`` the tip's deviation from its quasi-static equilibrium,
    ``((y_tip - y_qs) / y_ref)^2`` (:data:`beam_env.envs.config.OBJECTIVES`; the vibration tier's ids
    use it). ``effort_weight`` applies to every objective.

    ## Starting state

    Set by the scenario (``scenario=``, see :mod:`beam_env.envs.scenarios`): the paper scenarios
    (``"paper-fig5"``, ``"paper-fig6"``, ``"paper-fig7"``) start from Eq 99 made admissible (the
    static shape under the payload alone, with the support in place) at rest, with x0 = l/2; the
    default ``"random-maneuver"`` starts at rest in static equilibrium with x0 drawn uniformly in
    ``x0_bounds`` and a payload drawn from {1, 2, 3} kg. ``reset(options={"x0": metres})`` sets
    the starting x0 (``ValueError`` if it is not a number inside ``x0_bounds``). Everything random is
    drawn from ``self.np_random``: same seed, same actions, same trajectory.

    ## Episode end

    Truncated at the scenario's horizon (``n_steps = horizon / dt`` steps: 2 s = 400 steps for the
    random maneuver, 4 s for Figs 5-6, 10 s for Fig 7). Never terminated: the linear model has no
    failure state. ``gym.make`` adds no TimeLimit (the env truncates itself).

    ## Info

    Every step and at reset (Python floats; SI units): ``time`` (s, at the end of the step),
    ``tip_deflection`` (m), ``tip_velocity`` (m/s), ``x0`` (m, achieved), ``x0_command`` (m, after
    clipping), ``x0_dot`` (m/s), ``theta`` (rad), ``theta_dot`` (rad/s), ``theta_ddot`` (rad/s^2),
    ``energy`` (J, modal energy of the beam), ``projection_energy`` (J, the energy the projections
    onto the moved support's modes changed in this step), ``tip_mass`` (kg, the payload now),
    ``tip_static`` (m, ``y_qs``: the static tip deflection of the beam as it is, under the loads at
    the step's end) and ``tip_vibration`` (m, ``tip_deflection - tip_static``), under every objective.

    ## Arguments

    ``gym.make("beam_env/MovableSupportBeam-v0", **kwargs)`` with

    * ``scenario``: a registered name or a :class:`~beam_env.envs.scenarios.Scenario`
      (default ``"random-maneuver"``).
    * ``params``: :class:`~beam_env.physics.BeamParams` (default ``BeamParams.paper()``, the data of
      Eq 94 with 1% modal damping); the scenario's payload replaces ``tip_mass``.
    * ``render_mode``: ``"rgb_array"`` (600x600x3 uint8 frames) or ``"human"`` (a pygame window;
      without a display, SDL's dummy driver). ``metadata["render_fps"] = 1 / (4 dt)`` (50): one
      frame per step played at a quarter of real time, so the 25-240 Hz vibration stays visible.
    * ``dt`` (0.005 s): the control step. The paper's beam has its fundamental at 25-27 Hz with the
      block and at 30-240 Hz with the support (higher as it moves out), so 5 ms gives 6-8 steps per
      period of the slowest fundamental the agent can act on, while the actuator moves 5 mm per step.
    * ``n_substeps`` (1): substeps per step for the actuator path (see Action space). One substep
      places the support at its mid-step position. Measured against the exact solver on a
      near-continuous sweep (``benchmarks/env_speed.py``), with a new random command every step
      (the actuator always at full speed): 1.6-2.1% RMS error of the tip deflection (0.9-1.5% of
      y_ref at most) with 1 substep, 0.6-0.7% with 2 (at 0.6 of the speed); the mode table's
      quantization of x0 alone costs 0.3-0.7%. With ``options=PhysicsOptions(moving_support=True)``
      each substep carries the moving support exactly (its transport term, no projection), and one
      substep keeps the vibration tier within 0.1% of the continuous FEM
      (``benchmarks/results/support_transport.md``).
    * ``x0_bounds``: (low, high) in metres, default (0.10 l, 0.95 l); or ``x0_bounds_fraction``:
      the same as fractions of l (``x0_bounds`` wins when both are given).
    * ``actuator_speed``, ``actuator_accel``: m/s and m/s^2 (default: the scenario's, 1 m/s and
      unlimited).
    * ``horizon``: episode length in s (default: the scenario's; a whole number of steps).
    * ``effort_weight`` (0): weight of the actuator-effort penalty.
    * ``objective`` (``"tip"``): what the reward scores, ``"tip"``, ``"beam"`` or ``"vibration"``
      (see Rewards).
    * ``observe_modes`` (False): append the scaled modal state to the observation.
    * ``observe_vibration`` (False): append the tip vibration about the quasi-static equilibrium,
      ``info["tip_vibration"]`` (a real arm: the measured tip deflection less the calibrated
      static deflection under the known loads).
    * ``preview`` (0), ``preview_stride`` (3): append the arm's planned angular acceleration at
      ``preview`` coming times, ``preview_stride`` steps apart (what the robot's motion controller
      knows of its own trajectory; past the horizon the plan's rest), and the payload.
    * ``y_ref``: override the reference deflection (m).
    * ``n_modes`` (8), ``n_grid`` (1001): modes kept and x0 grid points of the mode table (built
      once per payload, cached on disk under ``$BEAM_ENV_CACHE`` or ``~/.cache/beam_env`` and
      in-process; the first build takes seconds).
    * ``options``: :class:`~beam_env.physics.PhysicsOptions`, terms the paper drops (default: the
      scenario's, all off); for this model ``centrifugal`` and ``moving_support``.
    * The -v1 loop's stages (off here; on by default on the ``*Vibration-v1`` ids): ``sensors``
      (False: observe what the instruments measure, the table and the instruments' figures in
      :mod:`beam_env.envs.instruments`), ``sensor_noise`` (1.0: factor on every instrument's stated
      noise; 0: exact readings), ``strain_gauges`` (positions in m; default 0.05 l and 0.55 l),
      ``observation_delay`` and ``action_delay`` (0: latency in control steps; the measured entries
      are that old, the command acts that late), ``history`` (0; with ``sensors``: the readings
      of that many steps before the observed one and the last that many commands appended, the
      memory a digital controller has of its inputs and outputs), ``randomize`` (False: the nominal
      plant; True, a
      :class:`~beam_env.envs.uncertainty.Randomization` or a mapping of its fields: EI, damping ratio
      and payload drawn per episode, :mod:`beam_env.envs.uncertainty`).

    Bad keywords raise ``ValueError`` naming the keyword (an unknown one
    :class:`~beam_env.envs.config.UnknownKeywordError`, also a ``TypeError``). ``env.unwrapped.dt``
    is the step; ``get_state()`` / ``set_state(state)`` save and restore everything needed to
    continue bit for bit (modal state, actuator, time, the episode draw and its loads, the rng
    state).

    ## Vectorized

    ``gym.make_vec("beam_env/MovableSupportBeam-v0", num_envs=N)`` gives the native vector env
    (:class:`~beam_env.envs.vector.MovableSupportBeamVectorEnv`), which steps the N beams as
    arrays and equals N single envs seeded ``s, s + 1, ...`` exactly; autoreset mode
    ``NEXT_STEP``. Stable-Baselines3 users vectorize the single env with ``make_vec_env`` (see
    :mod:`beam_env.envs.vector`).

    ## Variants

    The vibration tier and the -v1 loop are this class registered with keywords
    (:data:`beam_env.registration.ENV_KWARGS`; ``gym.make(id).spec.kwargs`` shows them, and a keyword
    given to ``gym.make`` overrides them; what each sets and why: :mod:`beam_env.registration`):

    * ``beam_env/MovableSupportVibration-v0``: ``objective="vibration"``,
      ``scenario="fast-indexing"``,
      ``x0_bounds_fraction=(0.1, 0.5)``, ``n_substeps=8``;
    * ``beam_env/MovableSupportVibration-v1``: those and the -v1 loop's ``sensors=True``,
      ``observation_delay=1``, ``actuator_accel=100``, ``randomize=True``, ``preview=40``,
      ``preview_stride=2``: the
      observation is what the instruments read (the table, the instruments and their figures:
      :mod:`beam_env.envs.instruments`), 5 ms late, through a real drive, on a plant drawn per
      episode (docs/v1_tier.md).

    ## Version history

    * v0: initial version; later, without changing its default behaviour or numbers: the
      ``objective`` keyword and the ``tip_static`` / ``tip_vibration`` info keys; the
      ``observe_vibration``, ``preview`` and ``preview_stride`` keywords (off by default); the
      -v1 loop's keywords (off by default); ``PhysicsOptions(moving_support=True)`` (off by
      default).
    """

    kind: ClassVar[str] = "support"


MovableSupportBeamEnv.__doc__ = (MovableSupportBeamEnv.__doc__ or "").replace(
    "{observation_table}", observation_table("support").lstrip()
)  # :data:`.observation.STATE_ENTRIES`


__getattr__, __dir__ = variant_classes(
    __name__,
    {
        "MovableSupportVibrationEnv": (
            f"{__name__}:MovableSupportBeamEnv",
            "beam_env/MovableSupportVibration-v0",
        ),
        "MovableSupportVibrationV1Env": (
            f"{__name__}:MovableSupportBeamEnv",
            "beam_env/MovableSupportVibration-v1",
        ),
    },
)  # the tier ids' classes of 0.1.0, deprecated: the ids are this class with keywords
