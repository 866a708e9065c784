"""Scenarios: what the arm does in an episode, what it carries, and how the beam starts.

A :class:`Scenario` is a frozen dataclass of documented knobs. The environments take one through
their ``scenario=`` keyword, either by name (looked up in :data:`SCENARIOS`) or as an instance, so
variants are made with :func:`dataclasses.replace` and published with :func:`register_scenario`::

    from dataclasses import replace
    from beam_env.envs.scenarios import get_scenario, register_scenario
    fast = replace(get_scenario("random-maneuver"), name="random-fast", duration_range=(0.2, 0.4))
    register_scenario(fast)
    env = gym.make("beam_env/SlidingMassBeam-v0", scenario="random-fast")

At every reset the scenario draws an :class:`Episode` (payload, arm motion, starting x0) from the
environment's ``np_random``; the draw is a pure function of the generator state, and the single and
vector environments make it with the same code, so equal seeds give equal episodes.

The defaults are settled: ``SlidingMassBeam-v0`` runs ``"pick-and-place"`` (chosen by the headroom
study, ``benchmarks/results/headroom.md``), the vibration tier (``*Vibration-v0``) runs
``"fast-indexing"`` (:data:`VIBRATION_SCENARIO`), and ``MovableSupportBeam-v0`` (like any env class
that names none) runs :data:`DEFAULT_SCENARIO`, ``"random-maneuver"``. The paper's scenarios and the
random move (the built-ins derived from them, ``pick-and-place`` to ``pick-and-release``, are
documented where they are registered, below):

==================  ===========================================================================
name                what it is
==================  ===========================================================================
``paper-fig5``      the paper's example (Eq 94): m_p = 2 kg, theta1 = 0.25 pi (t + 4), i.e.
                    theta = 0.25 pi t (Eq 95) through the parallelogram linkage, a_B^t = 0 (Eq 96);
                    starts from Eq 99 made admissible, at rest; horizon 4 s: theta sweeps
                    0 -> pi, so the gravity load along the beam's y axis goes from +g to -g (the
                    paper does not state the time span of its figures)
``paper-fig6``      as fig 5 with m_p = 3 kg
``paper-fig7``      as fig 5 with theta1 = 0.1 pi (t + 10), i.e. theta = 0.1 pi t; horizon 10 s
                    (the same half turn at 0.4 of the rate)
``random-maneuver`` one rest-to-rest quintic move of the linkage's input (the crank angle
                    theta1 of the paper's parallelogram, so theta = theta1 - pi, a_B^t = 0): start
                    angle uniform in [-pi, pi], amplitude in [pi/6, pi/2] in a random direction,
                    duration in [0.4, 1.0] s after a rest of [0, 0.4] s (both rounded to 5 ms);
                    peak theta_ddot up to 57 rad/s^2 (5.8 g at the tip); payload drawn from
                    {1, 2, 3} kg; starts at rest in static equilibrium with x0 uniform in the
                    bounds; horizon 2 s (at least 0.6 s of free vibration after the move)
==================  ===========================================================================

The paper does not state where the support or block sits in its example; the paper scenarios start
it at x0 = l / 2 (``x0_init=0.5``). ``reset(options={"x0": ...})`` overrides the start.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from beam_env.physics import BeamParams, PhysicsOptions
from beam_env.physics.linkage import (
    PAPER_L1,
    PAPER_L2,
    PAPER_THETA3,
    PROFILES,
    ArmMotion,
    ConstantMotion,
    FourBarLinkage,
    PointToPointMotion,
)
from beam_env.physics.params import STANDARD_GRAVITY

from .episode_draw import Episode, MoveSequence

__all__ = [
    "DEFAULT_SCENARIO",
    "INITIAL_SHAPES",
    "VIBRATION_SCENARIO",
    "MANEUVERS",
    "SCENARIOS",
    "Episode",
    "MoveSequence",
    "Scenario",
    "get_scenario",
    "reference_deflection",
    "register_scenario",
]

MANEUVERS = ("paper", "point-to-point")
INITIAL_SHAPES = ("payload-static", "static-equilibrium", "rest")


def _range(name: str, value: Any, *, positive: bool = False, allow_equal: bool = True) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"Scenario.{name} must be a pair (low, high), got {value!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi < lo or (not allow_equal and hi == lo):
        raise ValueError(f"Scenario.{name} must be finite with low <= high, got {value!r}")
    if positive and lo <= 0:
        raise ValueError(f"Scenario.{name} must be > 0, got {value!r}")
    return lo, hi


@dataclass(frozen=True)
class Scenario:
    """The knobs of a scenario (SI units, angles in rad). Validated on construction.

    Attributes
    ----------
    name : str
        The name it is registered under.
    description : str
        One line for listings.
    maneuver : str
        ``"paper"`` (``theta1 = theta1_rate (t + theta1_phase)`` through the paper's
        parallelogram, Eqs 94-96) or ``"point-to-point"`` (random rest-to-rest moves of theta1).
    horizon : float
        Episode length, s; the episode is truncated there.
    theta1_rate, theta1_phase : float
        The paper maneuver, rad/s and s.
    start_angle_range : tuple[float, float]
        Point-to-point: range of the arm angle theta at t = 0, rad (uniform).
    amplitude_range : tuple[float, float]
        Range of |theta_stop - theta_start| per move, rad (uniform); the direction is + or -
        with probability 1/2.
    duration_range : tuple[float, float]
        Range of each move's duration, s (uniform).
    dwell_range : tuple[float, float]
        Range of the rest before each move, s (uniform).
    n_moves : int
        Moves per episode, one after the other (each after its own dwell).
    profiles : tuple[str, ...]
        The profiles a move draws from (uniform), names of
        :data:`beam_env.physics.linkage.PROFILES`.
    time_quantum : float | None
        Dwells and durations are rounded to multiples of it (s; None: not rounded), so that
        moves start and stop on control-step boundaries when dt divides it (the default dt = 5
        ms does). A move's ends are the loads' only kinks (the jerk jumps there); inside a
        substep the solver samples the loads with a polynomial, which is exact on smooth loads
        but not across a kink.
    payloads : tuple[float, ...] | None
        The discrete set of payload masses m_p a reset draws from (uniform), kg; they replace
        ``params.tip_mass``. ``None`` keeps ``params.tip_mass``. Every payload needs its own
        mode table (built once, cached on disk and in-process), so keep the set small.
    initial_shape : str
        ``"payload-static"`` (Eq 99 made admissible: the static shape under the payload's weight
        alone, with the support or block in place, at rest), ``"static-equilibrium"`` (at rest
        under the full load at t = 0: no vibration before the maneuver starts) or ``"rest"``
        (undeformed, at rest).
    x0_init : float | None
        Start of the support or block as a fraction of the beam length (clipped into the env's
        ``x0_bounds``), or ``None`` to draw it uniformly in ``x0_bounds``.
    actuator_speed : float
        The actuator's maximum speed, m/s (> 0).
    actuator_accel : float
        Its maximum acceleration, m/s^2 (> 0; ``math.inf``: no limit).
    options : PhysicsOptions
        Optional physics the paper drops (:class:`beam_env.physics.PhysicsOptions`).
    reference_payload : float | None
        The payload y_ref is computed with (``None``: the largest of ``payloads``, or
        ``params.tip_mass``); see :func:`reference_deflection`.
    pick_and_release : bool
        A pick-and-place cycle as load steps (needs ``n_moves = 2`` and 0 among ``payloads``):
        the arm starts empty (payload 0), picks the part (the drawn payload, one of the non-zero
        ``payloads``) at the end of the first move and releases it at the end of the second. At
        each event the payload mass changes at once and the beam keeps its displacement and
        velocity (the state is projected onto the new payload's modes in its mass inner product,
        see ``BeamBatch``); the new payload's weight and inertia load the beam from then on, a
        load step that excites vibration.
    """

    name: str
    description: str = ""
    maneuver: str = "point-to-point"
    horizon: float = 2.0
    theta1_rate: float = 0.25 * math.pi
    theta1_phase: float = 4.0
    start_angle_range: tuple[float, float] = (-math.pi, math.pi)
    amplitude_range: tuple[float, float] = (math.pi / 6, math.pi / 2)
    duration_range: tuple[float, float] = (0.4, 1.0)
    dwell_range: tuple[float, float] = (0.0, 0.4)
    n_moves: int = 1
    profiles: tuple[str, ...] = ("quintic",)
    time_quantum: float | None = 0.005
    payloads: tuple[float, ...] | None = (1.0, 2.0, 3.0)
    initial_shape: str = "static-equilibrium"
    x0_init: float | None = None
    actuator_speed: float = 1.0
    actuator_accel: float = math.inf
    options: PhysicsOptions = field(default_factory=PhysicsOptions)
    reference_payload: float | None = None
    pick_and_release: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"Scenario.name must be a non-empty string, got {self.name!r}")
        if self.maneuver not in MANEUVERS:
            raise ValueError(f"Scenario.maneuver must be one of {MANEUVERS}, got {self.maneuver!r}")
        if self.initial_shape not in INITIAL_SHAPES:
            raise ValueError(
                f"Scenario.initial_shape must be one of {INITIAL_SHAPES}, got {self.initial_shape!r}"
            )
        for name in ("horizon", "actuator_speed", "actuator_accel"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0 or math.isnan(v):
                raise ValueError(f"Scenario.{name} must be a number > 0, got {v!r}")
            object.__setattr__(self, name, float(v))
        if not math.isfinite(self.horizon) or not math.isfinite(self.actuator_speed):
            raise ValueError("Scenario.horizon and actuator_speed must be finite")
        for name in ("theta1_rate", "theta1_phase"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"Scenario.{name} must be a finite number, got {v!r}")
        object.__setattr__(self, "start_angle_range", _range("start_angle_range", self.start_angle_range))
        object.__setattr__(self, "amplitude_range", _range("amplitude_range", self.amplitude_range))
        object.__setattr__(
            self, "duration_range", _range("duration_range", self.duration_range, positive=True)
        )
        object.__setattr__(self, "dwell_range", _range("dwell_range", self.dwell_range))
        if self.dwell_range[0] < 0 or self.amplitude_range[0] < 0:
            raise ValueError("Scenario.dwell_range and amplitude_range must be >= 0")
        if isinstance(self.n_moves, bool) or int(self.n_moves) != self.n_moves or self.n_moves < 1:
            raise ValueError(f"Scenario.n_moves must be an integer >= 1, got {self.n_moves!r}")
        object.__setattr__(self, "n_moves", int(self.n_moves))
        profiles = tuple(self.profiles)
        if not profiles or any(p not in PROFILES for p in profiles):
            raise ValueError(
                f"Scenario.profiles must be a non-empty tuple of {PROFILES}, got {self.profiles!r}"
            )
        object.__setattr__(self, "profiles", profiles)
        if self.payloads is not None:
            payloads = tuple(float(m) for m in self.payloads)
            if not payloads or any(not (math.isfinite(m) and m >= 0) for m in payloads):
                raise ValueError(
                    f"Scenario.payloads must be a non-empty tuple of masses >= 0, got {self.payloads!r}"
                )
            object.__setattr__(self, "payloads", payloads)
        if self.time_quantum is not None:
            q = self.time_quantum
            if isinstance(q, bool) or not isinstance(q, (int, float)) or not (math.isfinite(q) and q > 0):
                raise ValueError(f"Scenario.time_quantum must be None or a number > 0, got {q!r}")
            object.__setattr__(self, "time_quantum", float(q))
            if self.duration_range[1] < q:
                raise ValueError("Scenario.duration_range must reach at least one time_quantum")
        if self.x0_init is not None:
            v = float(self.x0_init)
            if not (0.0 < v < 1.0):
                raise ValueError(
                    f"Scenario.x0_init must be a fraction of the length in (0, 1), got {self.x0_init!r}"
                )
            object.__setattr__(self, "x0_init", v)
        if not isinstance(self.options, PhysicsOptions):
            raise ValueError(f"Scenario.options must be a PhysicsOptions, got {self.options!r}")
        if not isinstance(self.pick_and_release, (bool, np.bool_)):
            raise ValueError(f"Scenario.pick_and_release must be a bool, got {self.pick_and_release!r}")
        if self.pick_and_release and (
            self.maneuver != "point-to-point"
            or self.n_moves != 2
            or self.payloads is None
            or 0.0 not in self.payloads
            or all(m == 0.0 for m in self.payloads)
        ):
            raise ValueError(
                "Scenario.pick_and_release needs maneuver='point-to-point', n_moves=2 and payloads "
                f"holding 0 and a non-zero mass, got {self.maneuver!r}, {self.n_moves!r}, {self.payloads!r}"
            )
        if self.reference_payload is not None and not (
            math.isfinite(self.reference_payload) and self.reference_payload >= 0
        ):
            raise ValueError(f"Scenario.reference_payload must be >= 0, got {self.reference_payload!r}")

    # ------------------------------------------------------------------ derived
    def payload_set(self, params: BeamParams) -> tuple[float, ...]:
        """The payload masses this scenario draws from.

        Parameters
        ----------
        params : BeamParams
            The beam; its ``tip_mass`` is the only payload when ``payloads`` is None.

        Returns
        -------
        tuple of float
            The payload masses, kg.
        """
        return (params.tip_mass,) if self.payloads is None else self.payloads

    def reference_payload_mass(self, params: BeamParams) -> float:
        """The payload y_ref is computed with.

        Parameters
        ----------
        params : BeamParams
            The beam (see :meth:`payload_set`).

        Returns
        -------
        float
            ``reference_payload``, or else the largest payload, kg.
        """
        if self.reference_payload is not None:
            return float(self.reference_payload)
        return max(self.payload_set(params))

    # ------------------------------------------------------------------ the draw
    def draw(self, rng: np.random.Generator, params: BeamParams) -> Episode:
        """Draw an episode (the draw order is fixed: payload, then the moves).

        The starting x0 is not drawn here (it depends on the env's bounds; the engine draws it
        after this, :meth:`beam_env.envs.engine.BeamBatch.draw_x0`).

        Parameters
        ----------
        rng : numpy.random.Generator
            The env's generator; the draw is a pure function of its state.
        params : BeamParams
            The beam (its ``tip_mass`` is the payload when ``payloads`` is None).

        Returns
        -------
        Episode
            The payload, the arm motion and, with ``pick_and_release``, the payload events.
        """
        payloads = self.payload_set(params)
        if self.pick_and_release:  # the part: one of the non-zero payloads
            parts = [i for i, m in enumerate(payloads) if m != 0.0]
            payload_index = parts[int(rng.integers(len(parts)))] if len(parts) > 1 else parts[0]
        else:
            payload_index = int(rng.integers(len(payloads))) if len(payloads) > 1 else 0
        if self.maneuver == "paper":
            arm = ArmMotion.paper(self.theta1_rate, self.theta1_phase)
            return Episode(payload_index, payloads[payload_index], arm, ())
        theta0 = float(rng.uniform(*self.start_angle_range))
        moves: list[PointToPointMotion] = []
        t, theta = 0.0, theta0
        for _ in range(self.n_moves):
            dwell = float(rng.uniform(*self.dwell_range))
            duration = float(rng.uniform(*self.duration_range))
            if self.time_quantum is not None:
                q = self.time_quantum
                dwell = q * round(dwell / q)
                duration = q * max(1, round(duration / q))
            amplitude = float(rng.uniform(*self.amplitude_range))
            direction = 1.0 if rng.random() < 0.5 else -1.0
            profile = (
                self.profiles[int(rng.integers(len(self.profiles)))]
                if len(self.profiles) > 1
                else self.profiles[0]
            )
            stop = theta + direction * amplitude
            # the linkage's input is the crank: theta = theta1 - pi on the parallelogram branch (Eq 95)
            moves.append(PointToPointMotion(theta + math.pi, stop + math.pi, duration, t + dwell, profile))
            t, theta = t + dwell + duration, stop
        arm = ArmMotion.four_bar(
            FourBarLinkage(PAPER_L1, PAPER_L2, PAPER_L2, PAPER_L1),
            MoveSequence(tuple(moves)),
            ConstantMotion(PAPER_THETA3),
            branch=1,
        )
        if self.pick_and_release:
            empty = payloads.index(0.0)
            events = ((moves[0].t_stop, payload_index), (moves[1].t_stop, empty))
            return Episode(payload_index, payloads[payload_index], arm, tuple(moves), empty, events)
        return Episode(payload_index, payloads[payload_index], arm, tuple(moves))


def reference_deflection(params: BeamParams, tip_mass: float) -> float:
    """The reference deflection y_ref of the reward and the observation.

    The static tip deflection of the plain cantilever (no support, no block) under its own weight
    and the payload, in standard gravity: ``g (m l^4 / (8 EI) + m_p l^3 / (3 EI))``, g = 9.81 m/s^2
    whatever ``params.gravity`` is. For the paper's beam with m_p = 2 kg it is 0.397 mm; with 3 kg
    0.524 mm.

    Parameters
    ----------
    params : BeamParams
        The beam (its ``tip_mass`` is ignored).
    tip_mass : float
        The payload m_p, kg.

    Returns
    -------
    float
        y_ref, m.
    """
    ei, length = params.flexural_rigidity, params.length
    return STANDARD_GRAVITY * (
        params.mass_per_length * length**4 / (8 * ei) + tip_mass * length**3 / (3 * ei)
    )


# ---------------------------------------------------------------------- registry
SCENARIOS: dict[str, Scenario] = {}
DEFAULT_SCENARIO = "random-maneuver"


def register_scenario(scenario: Scenario, *, overwrite: bool = False) -> Scenario:
    """Add a scenario to :data:`SCENARIOS` under its name.

    Parameters
    ----------
    scenario : Scenario
        The scenario to publish.
    overwrite : bool, optional
        Replace a different scenario registered under the same name.

    Returns
    -------
    Scenario
        ``scenario`` itself.

    Raises
    ------
    ValueError
        If ``scenario`` is not a Scenario, or the name is taken by another scenario (and not
        ``overwrite``).
    """
    if not isinstance(scenario, Scenario):
        raise ValueError(f"register_scenario needs a Scenario, got {type(scenario).__name__}")
    if scenario.name in SCENARIOS and not overwrite and SCENARIOS[scenario.name] != scenario:
        raise ValueError(f"a scenario named {scenario.name!r} is registered already")
    SCENARIOS[scenario.name] = scenario
    return scenario


def get_scenario(scenario: str | Scenario) -> Scenario:
    """The scenario of a name.

    Parameters
    ----------
    scenario : str or Scenario
        A registered name, or a Scenario (returned as it is).

    Returns
    -------
    Scenario

    Raises
    ------
    ValueError
        If the name is not registered (the message lists the registered names).
    """
    if isinstance(scenario, Scenario):
        return scenario
    if not isinstance(scenario, str) or scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r}; registered: {sorted(SCENARIOS)}")
    return SCENARIOS[scenario]


_PAPER = Scenario(
    name="paper-fig5",
    description="the paper's Fig 5: Eq 94 data, m_p = 2 kg, theta = 0.25 pi t, from Eq 99 at rest",
    maneuver="paper",
    horizon=4.0,
    theta1_rate=0.25 * math.pi,
    theta1_phase=4.0,
    payloads=(2.0,),
    initial_shape="payload-static",
    x0_init=0.5,
)
register_scenario(_PAPER)
register_scenario(
    dataclasses.replace(
        _PAPER,
        name="paper-fig6",
        description="the paper's Fig 6: as Fig 5 with m_p = 3 kg",
        payloads=(3.0,),
    )
)
register_scenario(
    dataclasses.replace(
        _PAPER,
        name="paper-fig7",
        description="the paper's Fig 7: as Fig 5 with theta1 = 0.1 pi (t + 10), i.e. theta = 0.1 pi t",
        theta1_rate=0.1 * math.pi,
        theta1_phase=10.0,
        horizon=10.0,
    )
)
register_scenario(
    Scenario(
        name="random-maneuver",
        description="random rest-to-rest move of the crank (amplitude, direction, duration, start), "
        "payload from {1, 2, 3} kg, from static equilibrium",
    )
)
register_scenario(
    dataclasses.replace(
        SCENARIOS["random-maneuver"],
        name="pick-and-place",
        description="random-maneuver with the block's Coriolis load 2 m_b theta_dot x0_dot on, payloads "
        "0-1 kg (empty or carrying a part), two moves per episode",
        payloads=(0.0, 0.5, 1.0),
        n_moves=2,
        options=PhysicsOptions(coriolis=True),
    )
)
"""The default of SlidingMassBeam-v0, chosen by the headroom study (benchmarks/results/headroom.md):
the long-horizon oracle beats the paper's stepwise optimizer by more than 5 % in mean return."""

VIBRATION_SCENARIO = "fast-indexing"
"""The default scenario of the vibration tier (``*Vibration-v0``)."""

_FAST = register_scenario(
    dataclasses.replace(
        SCENARIOS["pick-and-place"],
        name="fast-indexing",
        description="two short fast indexing moves (5-20 deg in 0.15-0.3 s, quintic), payloads 0-1 kg, "
        "from static equilibrium, 1.5 s",
        horizon=1.5,
        amplitude_range=(math.radians(5.0), math.radians(20.0)),
        duration_range=(0.15, 0.3),
        dwell_range=(0.0, 0.25),
        n_moves=2,
        options=PhysicsOptions(coriolis=True, moving_mass=True, moving_mass_step="perturbation"),
    )
)
"""The vibration tier's default: fast indexing moves as a pick-and-place cell makes them. The peak
angular acceleration of a quintic move is ``10 / sqrt(3) A / T^2``: 20 deg in 0.15 s gives 90 rad/s^2,
8.9 g at the tip (l = 1 m; the parallelogram gives a_B^t = 0), within the ~10 g industrial arms reach;
the mildest (5 deg in 0.3 s) 5.6 rad/s^2, 0.6 g. The block's Coriolis load and moving-mass terms are
on (the latter on the fast path, ``moving_mass_step="perturbation"``): on this objective they change
the returns of policies that move the block by up to 6 %, and the continuous FEM has them
(``benchmarks/results/vibration_tier.md``); the support model drops these block-only terms. The moves
take at most 1.1 s, so at least 0.4 s of the 1.5 s episode is settling."""

register_scenario(
    dataclasses.replace(
        _FAST,
        name="fast-indexing-trapezoidal",
        description="fast-indexing with the trapezoidal-velocity and S-curve profiles of motion "
        "controllers (durations on a 60 ms grid, so every switch of the profiles falls on a step)",
        profiles=("trapezoidal", "s-curve"),
        duration_range=(0.18, 0.3),
        time_quantum=0.06,
    )
)
"""Fast indexing with the profiles motion controllers use (``linkage.PROFILES``): trapezoidal velocity
(peak acceleration 4.5 A / T^2: 20 deg in 0.18 s, 48 rad/s^2, 4.9 g at the tip) and the jerk-limited
S-curve (6 A / T^2: 65 rad/s^2, 6.6 g). Durations 0.18, 0.24 or 0.3 s (multiples of 12 dt, so the
S-curve's and the trapezoid's switching times are step boundaries); the trapezoid's acceleration
jumps there, which the solver's per-step load polynomial smooths over one step (the FEM replay of the
vibration study measures what that costs)."""

register_scenario(
    dataclasses.replace(
        _FAST,
        name="pick-and-release",
        description="fast-indexing as a pick-and-place cycle: empty to the part, pick it (0.5 or 1 kg) "
        "at the end of the first move, carry it, release it at the end of the second",
        pick_and_release=True,
    )
)
"""Fast indexing with the payload as load steps: the arm starts empty, the part (0.5 or 1 kg) is
picked at the end of the first move and released at the end of the second (``pick_and_release``)."""
