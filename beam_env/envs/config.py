"""The settings of an environment: :class:`BeamConfig`, the one list of its keywords, and their checks.

Also what the settings choose between and what the env reports: :data:`OBJECTIVES` (what the reward
scores) and :data:`OBS_NAMES` (the observation's entries).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces

from beam_env.physics import BeamParams, PhysicsOptions
from beam_env.physics.modes import x0_limits

from .observation import STATE_ENTRIES, TIME_LEFT, optional_entries
from .scenarios import DEFAULT_SCENARIO, Scenario, get_scenario, reference_deflection
from .uncertainty import check_randomize

__all__ = [
    "DEFAULT_STRAIN_GAUGES",
    "OBJECTIVES",
    "OBS_BOUND",
    "OBS_NAMES",
    "BeamConfig",
    "UnknownKeywordError",
    "X0_BOUNDS_FRACTION",
    "env_config",
    "sensor_names",
]

OBJECTIVES = ("tip", "beam", "vibration")
"""What the reward scores (the ``objective`` keyword); a step's reward is minus its value at the step's end:

* ``"tip"``: ``(y_tip / y_ref)^2``, the paper's tip objective (Eq 67 with Eq 68's integrand);
* ``"beam"``: ``(1 / l) int_0^l (y(x) / y_ref)^2 dx``, the whole-beam objective (Eq 69) as the mean
  square over the beam, so it is O(1) per step like the tip's (the trapezoid rule on the 41 render
  points, with the static correction);
* ``"vibration"``: ``(y_vib / y_ref)^2`` with ``y_vib = y_tip - y_qs``, the tip's deviation from its
  quasi-static equilibrium ``y_qs``: the static tip deflection of the same beam (the episode's
  payload, the support or block at the grid point the solver has it) under the loads at the step's
  end (``g cos(theta) + a_B^t``, ``x theta_ddot`` and, with the Coriolis option, the block's
  ``2 theta_dot x0_dot``). The predictable sag is left out; what is scored is the vibration about it.
"""

X0_BOUNDS_FRACTION = {"support": (0.1, 0.95), "mass": (0.05, 0.95)}
"""Each model's default ``x0_bounds`` as fractions of l (``x0_bounds_fraction=None``): the support
keeps off the clamp, where it pins nothing; the block's centre keeps its ends inside the beam."""

OBS_BOUND = 1.0e4
"""Finite bound of the observation entries that have no natural bound (they are clipped there)."""

OBS_NAMES = tuple(e.name for e in STATE_ENTRIES)
"""The state observation's entries (:data:`~.observation.STATE_ENTRIES`, where each one's source,
scale and bound are)."""
_BOUNDED = tuple(i for i, e in enumerate(STATE_ENTRIES) if e.bounded)  # entries with natural bounds
_TIME_LEFT = TIME_LEFT

DEFAULT_STRAIN_GAUGES = (0.05, 0.55)
"""Default strain gauge positions (``strain_gauges``), fractions of l: one near the root, one outboard."""


class UnknownKeywordError(TypeError, ValueError):
    """A keyword the env does not take. A ``TypeError``, as Python's own "got an unexpected keyword
    argument" is (libraries that probe for optional keywords catch that: TorchRL's ``GymEnv`` retries
    without ``frameskip``), and a ``ValueError``, as the project's other bad input is."""


def sensor_names(n_gauges: int) -> tuple[str, ...]:
    """The entries of the instrument observation (``sensors=True``), before the optional ones."""
    # the instruments replace the tip's deflection and velocity; the rest is the state observation's
    return ("tip_acceleration", *(f"strain_{j + 1}" for j in range(n_gauges)), *OBS_NAMES[2:])


def _number(name: str, value: Any, *, positive: bool = True, finite: bool = True) -> float:
    """A real-number keyword as a float: > 0 (``positive``) or >= 0, finite unless ``finite=False``.

    Raises
    ------
    ValueError
        Naming the keyword, if the value is not such a number.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    v = float(value)
    if (
        math.isnan(v)
        or (finite and not math.isfinite(v))
        or (positive and not v > 0)
        or (not positive and v < 0)
    ):
        raise ValueError(
            f"{name} must be a {'finite ' if finite else ''}number "
            f"{'> 0' if positive else '>= 0'}, got {value!r}"
        )
    return v


def _count(name: str, value: Any, minimum: int) -> int:
    """An integer keyword (an integral float is accepted) >= ``minimum``, as an int.

    Raises
    ------
    ValueError
        Naming the keyword, if the value is not such an integer.
    """
    ok = isinstance(value, (int, np.integer)) or (
        isinstance(value, (float, np.floating)) and float(value).is_integer()
    )
    if isinstance(value, (bool, np.bool_)) or not ok or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


@dataclass(frozen=True)
class BeamConfig:
    """The settings of an environment: the one list of its keywords (everything but the render mode).

    The single env, the vector env and the planners' clones all take these fields as keywords
    (``gym.make(env_id, **fields)``); the env classes' docstrings describe each one. Construction
    validates every field (``ValueError`` naming it) and resolves the defaults (``None``: the
    scenario's or the model's value), so a config holds what the engine uses, and a config made
    again from its own fields is equal to it.

    Attributes
    ----------
    kind : str
        ``"support"`` (model 1) or ``"mass"`` (model 2); set by the env class.
    scenario : Scenario
        The :class:`~beam_env.envs.scenarios.Scenario` (given by name or instance).
    params : BeamParams
        The beam (:class:`~beam_env.physics.BeamParams`; default the paper's, Eq 94).
    dt : float
        Control step, s.
    n_substeps : int
        Substeps per step of the actuator path.
    x0_bounds : tuple[float, float]
        (low, high) of the support or block, m (default: ``x0_bounds_fraction`` times l).
    actuator_speed, actuator_accel : float
        The actuator's limits, m/s and m/s^2 (default the scenario's).
    horizon : float
        Episode length, s (default the scenario's; a whole number of steps).
    effort_weight : float
        Weight of the actuator-effort penalty.
    observe_modes : bool
        Append the modal state to the observation.
    observe_vibration : bool
        Append the tip vibration ``(y_tip - y_qs) / y_ref`` to the observation.
    preview : int
        Append the arm's planned angular acceleration at this many coming times (and the payload).
    preview_stride : int
        Control steps between the preview's times.
    y_ref : float
        Reference deflection of the reward and the observation, m (default
        :func:`~beam_env.envs.scenarios.reference_deflection` of the largest payload).
    n_modes, n_grid : int
        Modes kept and x0 grid points of the mode table.
    options : PhysicsOptions
        :class:`~beam_env.physics.PhysicsOptions` (default the scenario's, less the block-only
        terms for the support model).
    objective : str
        What the reward scores, one of :data:`OBJECTIVES`.
    sensors : bool
        The observation is what the instruments measure (:mod:`.instruments`) instead of the state.
    sensor_noise : float
        Factor on every instrument's stated noise (0: exact readings, no quantization either).
    strain_gauges : tuple[float, ...]
        Strain gauge positions, m (default :data:`DEFAULT_STRAIN_GAUGES` times l).
    observation_delay, action_delay : int
        Latency in control steps: the measured entries are that many steps old; the command acts
        that many steps late (realworldrl_suite's definitions).
    history : int
        With ``sensors``: the instruments' readings of the ``history`` control steps before the
        observed one (accelerometer, gauges, encoder, drive speed) and the last ``history`` commands,
        appended to the observation (:meth:`history_names`): a digital controller's memory of its
        own inputs and outputs, so that a memoryless policy can filter and predict over the latency.
    randomize : Randomization or False
        Per-episode plant parameters (:mod:`.uncertainty`); False: the nominal plant.
    x0_bounds_fraction : tuple[float, float] or None
        The bounds as fractions of l, used when ``x0_bounds`` is None (``x0_bounds`` wins when both
        are given); None: the model's :data:`X0_BOUNDS_FRACTION`. The support's vibration tier
        registers (0.1, 0.5) (:mod:`beam_env.registration`).

    All fields hold their resolved values after construction (None replaced by the default).
    """

    kind: str
    scenario: str | Scenario = DEFAULT_SCENARIO
    params: BeamParams | None = None
    dt: float = 0.005
    n_substeps: int = 1
    x0_bounds: tuple[float, float] | None = None
    actuator_speed: float | None = None
    actuator_accel: float | None = None
    horizon: float | None = None
    effort_weight: float = 0.0
    observe_modes: bool = False
    observe_vibration: bool = False
    preview: int = 0
    preview_stride: int = 3
    y_ref: float | None = None
    n_modes: int = 8
    n_grid: int = 1001
    options: PhysicsOptions | None = None
    objective: str = "tip"
    sensors: bool = False
    sensor_noise: float = 1.0
    strain_gauges: tuple[float, ...] | None = None
    observation_delay: int = 0
    action_delay: int = 0
    history: int = 0
    randomize: Any = False
    x0_bounds_fraction: tuple[float, float] | None = None

    ENV_KEYWORDS: ClassVar[tuple[str, ...]]
    """The fields a user sets (the env's keywords): all but ``kind``, which comes from the env class
    (set from the fields below the class)."""

    def __post_init__(self) -> None:
        put = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731 - frozen
        kind = self.kind
        if kind not in ("support", "mass"):
            raise ValueError(f"kind must be 'support' or 'mass', got {kind!r}")
        sc = get_scenario(self.scenario)
        put("scenario", sc)
        params = BeamParams.paper() if self.params is None else self.params
        if not isinstance(params, BeamParams):
            raise ValueError(f"params must be a BeamParams, got {type(params).__name__}")
        put("params", params)
        dt = _number("dt", self.dt)
        put("dt", dt)
        put("n_substeps", _count("n_substeps", self.n_substeps, 1))
        length = params.length
        fraction = self.x0_bounds_fraction
        if fraction is None:
            fraction = X0_BOUNDS_FRACTION[kind]
        try:
            fraction = tuple(float(v) for v in fraction)
        except (TypeError, ValueError):
            fraction = ()
        if len(fraction) != 2 or not all(math.isfinite(v) for v in fraction):
            raise ValueError(
                "x0_bounds_fraction must be a pair (low, high) of fractions of l, "
                f"got {self.x0_bounds_fraction!r}"
            )
        put("x0_bounds_fraction", fraction)
        x0_bounds = self.x0_bounds
        if x0_bounds is None:
            x0_bounds = (fraction[0] * length, fraction[1] * length)
        try:
            lo, hi = (float(v) for v in x0_bounds)
        except (TypeError, ValueError):
            raise ValueError(f"x0_bounds must be a pair (low, high) in metres, got {x0_bounds!r}") from None
        lim_lo, lim_hi = x0_limits(params, kind)
        # strictly inside for both models: the block must also keep off the beam's ends (one member
        # structure over the whole grid, see ModeTable.build)
        inside = lim_lo < lo and hi < lim_hi
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi and inside):
            what = "the support" if kind == "support" else "the block's centre (its ends inside the beam)"
            raise ValueError(
                f"x0_bounds must satisfy {lim_lo!r} < low < high < {lim_hi!r} (m) for kind={kind!r} "
                f"({what}), got {x0_bounds!r}"
            )
        put("x0_bounds", (lo, hi))
        speed = self.actuator_speed
        put("actuator_speed", sc.actuator_speed if speed is None else _number("actuator_speed", speed))
        accel = self.actuator_accel
        put(
            "actuator_accel",
            sc.actuator_accel if accel is None else _number("actuator_accel", accel, finite=False),
        )
        horizon = sc.horizon if self.horizon is None else _number("horizon", self.horizon)
        n_steps = int(round(horizon / dt))
        if n_steps < 1 or abs(n_steps * dt - horizon) > 1e-9 * max(horizon, 1.0):
            raise ValueError(f"horizon={horizon!r} must be a whole number (>= 1) of steps dt={dt!r}")
        put("horizon", horizon)
        put("effort_weight", _number("effort_weight", self.effort_weight, positive=False))
        if not isinstance(self.observe_modes, (bool, np.bool_)):
            raise ValueError(f"observe_modes must be a bool, got {self.observe_modes!r}")
        put("observe_modes", bool(self.observe_modes))
        if not isinstance(self.observe_vibration, (bool, np.bool_)):
            raise ValueError(f"observe_vibration must be a bool, got {self.observe_vibration!r}")
        put("observe_vibration", bool(self.observe_vibration))
        put("preview", _count("preview", self.preview, 0))
        put("preview_stride", _count("preview_stride", self.preview_stride, 1))
        put("n_modes", _count("n_modes", self.n_modes, 1))
        put("n_grid", _count("n_grid", self.n_grid, 2))
        options = self.options
        if options is None:
            options = sc.options
            if kind == "support" and (options.coriolis or options.moving_mass):
                # a scenario's block-only terms do not apply to the support model: dropped
                options = dataclasses.replace(options, coriolis=False, moving_mass=False)
        if not isinstance(options, PhysicsOptions):
            raise ValueError(f"options must be a PhysicsOptions, got {options!r}")
        if kind == "support" and (options.coriolis or options.moving_mass):
            raise ValueError("options coriolis and moving_mass apply to the sliding-mass model only")
        if kind == "mass" and options.moving_support:
            raise ValueError("option moving_support applies to the movable-support model only")
        put("options", options)
        if not isinstance(self.objective, str) or self.objective not in OBJECTIVES:
            raise ValueError(f"objective must be one of {OBJECTIVES}, got {self.objective!r}")
        y_ref = self.y_ref
        if y_ref is None:
            y_ref = reference_deflection(params, sc.reference_payload_mass(params))
        put("y_ref", _number("y_ref", y_ref))
        if not isinstance(self.sensors, (bool, np.bool_)):
            raise ValueError(f"sensors must be a bool, got {self.sensors!r}")
        put("sensors", bool(self.sensors))
        put("sensor_noise", _number("sensor_noise", self.sensor_noise, positive=False))
        gauges = self.strain_gauges
        if gauges is None:
            gauges = tuple(f * length for f in DEFAULT_STRAIN_GAUGES)
        try:
            gauges = tuple(float(x) for x in gauges)
        except (TypeError, ValueError):
            raise ValueError(
                f"strain_gauges must be a sequence of positions in metres, got {gauges!r}"
            ) from None
        if not gauges or any(not (math.isfinite(x) and 0.0 < x < length) for x in gauges):
            raise ValueError(
                f"strain_gauges must be positions inside the beam, 0 < x < {length!r} m, "
                f"got {self.strain_gauges!r}"
            )
        put("strain_gauges", gauges)
        put("observation_delay", _count("observation_delay", self.observation_delay, 0))
        put("action_delay", _count("action_delay", self.action_delay, 0))
        put("history", _count("history", self.history, 0))
        if self.history and not self.sensors:
            raise ValueError(
                f"history={self.history!r} needs sensors=True (it stacks the instruments' readings)"
            )
        randomize = check_randomize(self.randomize)
        if randomize is not None and sc.pick_and_release:
            raise ValueError(
                "randomize does not support pick-and-release scenarios (payload changes within an episode); "
                f"scenario {sc.name!r} has pick_and_release=True"
            )
        put("randomize", randomize if randomize is not None else False)

    @classmethod
    def for_env(cls, env_class: type, **kwargs: Any) -> BeamConfig:
        """The config of an env class (its kind and defaults) from the user's keywords.

        Parameters
        ----------
        env_class : type
            A :class:`~beam_env.envs.base.BeamEnv` subclass (its ``kind``, ``default_scenario`` and
            ``default_objective`` are used).
        **kwargs
            The env's keywords (:attr:`ENV_KEYWORDS`); ``scenario`` and ``objective`` given as None
            take the class's defaults.

        Returns
        -------
        BeamConfig

        Raises
        ------
        UnknownKeywordError
            For an unknown keyword (a ValueError and a TypeError; the message lists the valid ones).
        ValueError
            For an invalid value (naming the field).
        """
        unknown = sorted(set(kwargs) - set(cls.ENV_KEYWORDS))
        if unknown:
            raise UnknownKeywordError(
                f"{env_class.__name__} got an unexpected keyword argument {unknown[0]!r} (unknown keyword(s) "
                f"{unknown}; valid: {list(cls.ENV_KEYWORDS)} and render_mode)"
            )
        if kwargs.get("scenario") is None:
            kwargs["scenario"] = env_class.default_scenario
        if kwargs.get("objective") is None:
            kwargs["objective"] = env_class.default_objective
        return cls(kind=env_class.kind, **kwargs)

    def keywords(self) -> dict[str, Any]:
        """The env keywords that make this config again (``type(env)(**config.keywords())``)."""
        return {name: getattr(self, name) for name in self.ENV_KEYWORDS}

    @property
    def n_steps(self) -> int:
        """Control steps per episode, ``horizon / dt``."""
        return int(round(self.horizon / self.dt))  # type: ignore[operator]

    @property
    def h(self) -> float:
        """Substep, s."""
        return self.dt / self.n_substeps

    @property
    def obs_size(self) -> int:
        """Length of the observation: the entries of :data:`OBS_NAMES`, then the optional ones.

        In this order: the modal state (``2 n_modes`` with ``observe_modes``), the tip vibration (1
        with ``observe_vibration``), the preview and the payload (``preview + 1`` if ``preview``),
        the readings and commands of the past (:meth:`history_names`, with ``history``).
        """
        return len(self.observation_names())

    def base_observation_names(self) -> tuple[str, ...]:
        """The observation's first entries: :data:`OBS_NAMES`, or with ``sensors`` the instruments'
        (:func:`sensor_names`)."""
        return sensor_names(len(self.strain_gauges)) if self.sensors else OBS_NAMES  # type: ignore[arg-type]

    def observation_names(self) -> tuple[str, ...]:
        """Every entry of the observation, in order."""
        return self.base_observation_names() + self.extra_observation_names() + self.history_names()

    def history_names(self) -> tuple[str, ...]:
        """The entries ``history`` appends: ``{reading}_lag{j}``, the reading j control steps before
        the observed one (for the accelerometer, the gauges, the encoder and the drive's speed), for
        j = 1..history, then ``command_lag{j}``, the command given j steps ago (the last action is
        ``command_lag1``), in the action's units."""
        if not self.history:
            return ()
        measured = sensor_names(len(self.strain_gauges))[: self.n_history_readings]  # type: ignore[arg-type]
        names = [f"{nm}_lag{j}" for j in range(1, self.history + 1) for nm in measured]
        return (*names, *(f"command_lag{j}" for j in range(1, self.history + 1)))

    @property
    def n_history_readings(self) -> int:
        """Readings per past step in :meth:`history_names`: the accelerometer, the gauges, the
        encoder and the drive's speed."""
        return 3 + len(self.strain_gauges)  # type: ignore[arg-type]

    def extra_observation_names(self) -> tuple[str, ...]:
        """The names of the optional observation entries, in their order (after :data:`OBS_NAMES`)."""
        return tuple(name for entry in optional_entries(self) for name in entry.names(self))

    def observation_space(self) -> spaces.Box:
        """The env's observation space (bounded entries in [-1, 1], the others in +-:data:`OBS_BOUND`)."""
        high = np.full(self.obs_size, OBS_BOUND, dtype=np.float32)
        if self.sensors:
            # the instruments (1 + gauges) replace the state's first two entries
            shift = len(self.strain_gauges) - 1  # type: ignore[arg-type]
            bounded, time_left = tuple(i + shift for i in _BOUNDED), _TIME_LEFT + shift
        else:
            bounded, time_left = _BOUNDED, _TIME_LEFT
        high[list(bounded)] = 1.0
        if self.history:  # the past encoder and speed readings and the commands are bounded too
            h, m = self.history, self.n_history_readings
            start = self.obs_size - h * (m + 1)
            for j in range(h):
                high[start + j * m + m - 2 : start + j * m + m] = 1.0
            high[start + h * m :] = 1.0
        low = -high
        low[time_left] = 0.0
        return spaces.Box(low, high, dtype=np.float32)

    def action_space(self) -> spaces.Box:
        """The env's action space: one entry in [-1, 1], mapped linearly onto ``x0_bounds``."""
        return spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)


BeamConfig.ENV_KEYWORDS = tuple(f.name for f in dataclasses.fields(BeamConfig) if f.name != "kind")


def env_config(env_id: str, **kwargs: Any) -> BeamConfig:
    """The config ``gym.make(env_id, **kwargs)`` would make, without building the env (no tables).

    Parameters
    ----------
    env_id : str
        A registered beam_env id (``beam_env/...``; the ``beam_env:`` prefix is accepted).
    **kwargs
        The env's keywords.

    Raises
    ------
    ValueError
        An id that is not a beam_env env, or bad keywords (naming them).
    """
    from gymnasium.envs.registration import load_env_creator, registry

    name = env_id.split(":", 1)[-1]
    spec = registry.get(name)
    entry = getattr(spec, "entry_point", None)
    if not isinstance(entry, str) or not entry.startswith("beam_env."):
        raise ValueError(f"env_id must be a registered beam_env id, got {env_id!r}")
    env_class = load_env_creator(entry)
    return BeamConfig.for_env(env_class, **{**spec.kwargs, **kwargs})
