"""The engine of both environments: a batch of N beams stepped as arrays (:class:`BeamBatch`).

:class:`BeamBatch` owns everything that changes in an episode (modal state, grid index, actuator,
time, the episode draw and its precomputed loads) for N beams and steps them with
:class:`beam_env.physics.table.TabulatedStepper`. The single environment (:class:`~.base.BeamEnv`)
is a batch of one; the vector environments (:mod:`.vector`) are batches of N. Both make the same
stepper calls on arrays (N = 1 or N). The array path of :class:`BeamBatch` is the one definition
of a step; a batch of one hands its step, reward and observation to :class:`ScalarPath` (the end of
this module), which keeps the bookkeeping (actuator, grid index, outputs, reward, observation) on
Python floats with the same IEEE operations in the same order: faster, and the same numbers
(``tests/envs/test_scalar_path.py`` holds the two together), so "the vector env equals N single
envs" holds bit for bit (``tests/envs/test_determinism.py``).

One control step of length ``dt`` (see :class:`~.base.BeamEnv` for the reasons behind the defaults):

1. the action is mapped onto the commanded x0 (clipped into ``x0_bounds``);
2. the actuator moves toward it with at most ``actuator_speed`` (and ``actuator_accel``), giving its
   position at the ``n_substeps + 1`` substep boundaries;
3. in every substep of length ``h = dt / n_substeps`` the support or block is moved (the state is
   projected cell by cell, ``TabulatedStepper.move``) to the grid point nearest the actuator's
   position at the substep's midpoint, held there (the paper's quasistatic procedure, Eqs 90-93),
   and the state advanced exactly under the loads sampled at the substep's Lobatto nodes;
4. the outputs (tip deflection with the static correction, energy) are taken at the step's end.

The maneuver does not depend on the actions, so the loads at every node time are computed ahead,
a chunk of control steps at a time (the whole episode when it is at most ``CHUNK_STEPS`` long),
from the episode's arm motion.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from beam_env.physics import BeamParams, PhysicsOptions
from beam_env.physics.linkage import ArmState
from beam_env.physics.params import STANDARD_GRAVITY
from beam_env.physics.table import ModeTable, StackedStepper, TabulatedStepper, payload_projection

from .config import OBS_NAMES, BeamConfig
from .loop import LOOP_ARRAYS, ControlLoop
from .memo import bounded_cache
from .scenarios import Episode
from .uncertainty import Plant, Randomization

__all__ = ["CHUNK_STEPS", "BeamBatch", "build_table"]

CHUNK_STEPS = 500
"""The most control steps whose loads are computed at once (per beam); a chunk is
``min(episode steps, CHUNK_STEPS)`` long, so the default episodes (400 steps) need one."""
NO_EVENT = np.iinfo(np.int64).max  # BeamBatch.next_event of a beam whose payload stays


# ---------------------------------------------------------------------- cached physics
@bounded_cache
def build_table(
    params: BeamParams, kind: str, x0_bounds: tuple[float, float], n_modes: int, n_grid: int
) -> ModeTable:
    """The mode table of one model and payload.

    Cached in-process (bounded in bytes, :mod:`.memo`); :class:`~beam_env.physics.table.ModeTable`
    also caches on disk.

    Parameters
    ----------
    params : BeamParams
        The beam, with the payload in ``tip_mass``.
    kind : str
        ``"support"`` or ``"mass"``.
    x0_bounds : tuple of float
        The range of the grid, m.
    n_modes, n_grid : int
        Modes kept and grid points.

    Returns
    -------
    ModeTable
    """
    return ModeTable.build(params, kind, x0_range=x0_bounds, n_modes=n_modes, n_grid=n_grid)


@bounded_cache
def _stepper(
    params: BeamParams,
    kind: str,
    x0_bounds: tuple[float, float],
    n_modes: int,
    n_grid: int,
    h: float,
    options: PhysicsOptions,
) -> TabulatedStepper:
    return TabulatedStepper(build_table(params, kind, x0_bounds, n_modes, n_grid), h, options=options)


@bounded_cache
def _stacked(steppers: tuple[TabulatedStepper, ...]) -> StackedStepper:
    return StackedStepper(steppers)


@bounded_cache
def plant_table(
    params: BeamParams,
    kind: str,
    x0_bounds: tuple[float, float],
    n_modes: int,
    n_grid: int,
    ei_scale: float,
    damping_ratio: float,
) -> ModeTable:
    """The mode table of a randomized plant: ``params``' table (its payload, nominal EI) with EI times
    ``ei_scale`` and the damping ratio ``damping_ratio`` (:meth:`ModeTable.with_stiffness`, exact)."""
    base = build_table(params, kind, x0_bounds, n_modes, n_grid)
    true = params.replace(youngs_modulus=params.youngs_modulus * ei_scale, damping_ratio=damping_ratio)
    return base if true == params else base.with_stiffness(true)


@bounded_cache
def _plant_stepper(
    params: BeamParams,
    kind: str,
    x0_bounds: tuple[float, float],
    n_modes: int,
    n_grid: int,
    ei_scale: float,
    damping_ratio: float,
    h: float,
    options: PhysicsOptions,
) -> TabulatedStepper:
    table = plant_table(params, kind, x0_bounds, n_modes, n_grid, ei_scale, damping_ratio)
    # the plants of one payload have the same modes: they share the move products of its nominal stepper
    like = _stepper(params, kind, x0_bounds, n_modes, n_grid, h, options)
    return TabulatedStepper(table, h, options=options, like=like)


def _payload_static_state(
    stepper: TabulatedStepper, index: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Eq 99 made admissible at grid point ``index``, in the stepper's modes (cached on the stepper,
    so the cache is freed with it)."""
    cache = stepper.__dict__.setdefault("_payload_static_cache", {})
    if index not in cache:
        q, qdot = stepper.initial_modal_state(np.array([index]), "payload-static")
        q.setflags(write=False)
        qdot.setflags(write=False)
        cache[index] = (q[0], qdot[0])
    return cache[index]


# ---------------------------------------------------------------------- the batch
class BeamBatch:
    """N beams of one model stepped as arrays (the engine of the single and the vector envs).

    The beams may carry different payloads (one mode table and stepper per payload); they are
    stepped together on the steppers stacked (:class:`~beam_env.physics.table.StackedStepper`), or
    group by group with the centrifugal and moving-mass options. All per-beam quantities are arrays
    with leading axis N.

    The array path below is the one definition of a step. A batch of one also has a fast path on
    Python floats (:attr:`scalar`, :class:`ScalarPath`) that :meth:`step` hands over to and that
    replaces :meth:`reward` and :meth:`observation` where it has them (not for the ``"beam"``
    objective, nor with ``observe_modes``); it gives the same numbers, bit for bit.

    Parameters
    ----------
    config : BeamConfig
        The settings (model, beam, scenario, solver, reward).
    n : int
        The number of beams.
    fast : bool, optional
        Give a batch of one the fast path (False: the array path, for the tests that compare them).
    sense : bool, optional
        Take the instruments' readings every step (with a config that has sensors or latency). A
        planner's look-ahead, which reads the plant and not the observation, passes False: its
        commands' latency still applies, its observation is stale.
    """

    def __init__(self, config: BeamConfig, n: int, fast: bool = True, sense: bool = True) -> None:
        self.cfg = c = config
        self.n = n
        self.payloads = c.scenario.payload_set(c.params)
        self._payload_masses = np.array(self.payloads, dtype=np.float64)
        self._params = [c.params.replace(tip_mass=m) for m in self.payloads]
        self._keys = [(p, c.kind, c.x0_bounds, c.n_modes, c.n_grid) for p in self._params]
        self.tables = [build_table(*k) for k in self._keys]
        self.steppers = [_stepper(*k, c.h, c.options) for k in self._keys]
        self.nominal_steppers: tuple[TabulatedStepper, ...] = tuple(self.steppers)
        """The nominal plant's stepper of each payload (what a controller's model is)."""
        # mixed payloads step as one gather on the steppers stacked (not with the options whose
        # matrices are rebuilt per beam, nor for one beam, which has its own path)
        self._stack: StackedStepper | None = None
        self.randomization: Randomization | None = c.randomize or None
        """The per-episode plant parameters' ranges (``randomize``), None for the nominal plant."""
        self.group_nominal_payload = self._payload_masses  # the nominal payload of each group, kg
        self.group_payload = self._payload_masses  # the true payload of each group, kg
        if self.randomization is not None:
            self._plant_groups(self.randomization)
        elif n > 1 and len(self.steppers) > 1 and not (c.options.centrifugal or c.options.moving_mass):
            self._stack = _stacked(tuple(self.steppers))
        self.table = self.nominal_steppers[0].table  # every table shares the grid
        self.nodes = self.nominal_steppers[0].nodes
        self.n_nodes = self.nodes.size
        nm = c.n_modes
        self._need_theta_dot = c.options.centrifugal or c.options.coriolis
        self._need_x0_dot = c.options.coriolis or c.options.moving_mass
        self._need_x0_ddot = c.options.moving_mass
        self._coriolis = c.options.coriolis
        self._objective = c.objective
        self._lo, self._hi = c.x0_bounds
        self._range = self._hi - self._lo
        self._inv_range = 1.0 / self._range
        self._grid0 = float(self.table.x0[0])
        self._inv_spacing = 1.0 / self.table.spacing
        self._grid_last = self.table.x0.size - 1
        self._speed_only = math.isinf(c.actuator_accel)
        self._reach = c.actuator_speed * c.h
        self._inv_h = 1.0 / c.h
        self._v_ref = math.sqrt(STANDARD_GRAVITY * c.y_ref)
        g_over_l = STANDARD_GRAVITY / c.params.length
        self._theta_dot_ref = math.sqrt(g_over_l)
        self._theta_ddot_ref = g_over_l
        total_mass = c.params.mass_per_length * c.params.length + max(self.payloads)
        if c.kind == "mass":
            total_mass += c.params.block_mass
        self._q_ref = c.y_ref * math.sqrt(total_mass)
        state_config = dataclasses.replace(c, sensors=False, history=0)  # the state observation's
        state_space = state_config.observation_space()
        self._obs_low = np.asarray(state_space.low, dtype=np.float64)
        self._obs_size = len(OBS_NAMES) + len(c.extra_observation_names())  # the state observation
        # observation = raw * scale + offset (see the env docstrings for the table)
        scale = [
            1.0 / c.y_ref,
            1.0 / self._v_ref,
            2.0 / self._range,
            1.0 / c.actuator_speed,
            1.0,
            1.0,
            1.0 / self._theta_dot_ref,
            1.0 / self._theta_ddot_ref,
            -1.0 / c.n_steps,
        ]
        offset = [0.0, 0.0, -2.0 * self._lo / self._range - 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
        if c.observe_modes:
            scale += [1.0 / self._q_ref] * c.n_modes + [
                1.0 / (self._q_ref * math.sqrt(STANDARD_GRAVITY / c.y_ref))
            ] * c.n_modes
            offset += [0.0] * (2 * c.n_modes)
        if c.observe_vibration:
            scale.append(1.0 / c.y_ref)
            offset.append(0.0)
        if c.preview:
            scale += [1.0 / self._theta_ddot_ref] * c.preview + [
                1.0 / (c.params.mass_per_length * c.params.length)
            ]
            offset += [0.0] * (c.preview + 1)
        self._obs_scale = np.array(scale)
        self._obs_offset = np.array(offset)
        self._obs_high = np.asarray(state_space.high, dtype=np.float64)
        self._inv_y_ref = 1.0 / c.y_ref
        # ---- state (everything get_state copies)
        self.q = np.zeros((n, nm))
        self.qdot = np.zeros((n, nm))
        self.idx = np.zeros(n, dtype=np.int64)
        self.x0 = np.zeros(n)
        self.x0_dot = np.zeros(n)
        self.x0_command = np.zeros(n)
        self.steps = np.zeros(n, dtype=np.int64)
        self.group = np.zeros(n, dtype=np.int64)
        # pick and release (Scenario.pick_and_release): the step at which each beam's payload changes
        # next (NO_EVENT: never) and how many of its episode's events have happened
        self.next_event = np.full(n, NO_EVENT, dtype=np.int64)
        self.events_done = np.zeros(n, dtype=np.int64)
        self.episodes: list[Episode | None] = [None] * n
        self.chunk_steps = cs = min(c.n_steps, CHUNK_STEPS)
        ks = cs * c.n_substeps
        # a chunk's loads are evaluated at its ks p + 1 distinct node times (see _fill_chunk):
        # node j of substep k is time k p + j, the end of control step k the time (k + 1) ns p
        p = self.n_nodes - 1
        self._node_index = np.arange(ks)[:, None] * p + np.arange(p + 1)[None, :]
        self._step_end_index = np.arange(1, cs + 1) * (c.n_substeps * p)
        self.chunk = np.zeros(n, dtype=np.int64)  # which chunk the load arrays hold
        self.accel_nodes = np.zeros((n, ks, self.n_nodes))
        self.theta_ddot_nodes = np.zeros((n, ks, self.n_nodes))
        self.theta_dot_nodes = np.zeros((n, ks, self.n_nodes)) if self._need_theta_dot else None
        self.end_arm = np.zeros((n, cs, 4))  # theta, theta_dot, cos, sin at step ends
        # the arm's planned theta_ddot at the preview's times after each control step's end (preview)
        self.preview_table = np.zeros((n, c.n_steps + 1, c.preview)) if c.preview else None
        # outputs at the current time
        self.tip = np.zeros(n)
        self.tip_velocity = np.zeros(n)
        self.tip_static = np.zeros(n)  # y_qs: the quasi-static tip deflection (see OBJECTIVES)
        self.coriolis_load = np.zeros(n)  # the block's 2 theta_dot x0_dot at the step's end, m/s^2
        self.energy = np.zeros(n)
        self.projection_energy = np.zeros(n)
        self.accel = np.zeros(n)
        self.arm = np.zeros((n, 4))  # theta, theta_dot, cos(theta), sin(theta) now
        self.theta_ddot = np.zeros(n)
        self.effort = np.zeros(n)
        self._groups: list[tuple[int, NDArray[np.int64]]] = []
        self._all = np.arange(n)
        self._state_arrays = self._STATE_ARRAYS
        self.loop: ControlLoop | None = None
        """The sensors and latency of the -v1 loop (:mod:`.loop`), None if the config has none."""
        if c.sensors or c.observation_delay or c.action_delay:
            self.loop = ControlLoop(self, sense=sense)
            self._state_arrays = self._STATE_ARRAYS + LOOP_ARRAYS
        self.scalar: ScalarPath | None = ScalarPath(self) if n == 1 and fast else None
        """A batch of one's fast path (None for N > 1): :meth:`step`, :meth:`reward`,
        :meth:`observation` and the outputs on Python floats (:class:`ScalarPath`)."""
        if self.scalar is not None:  # its reward and observation, where it has them, in their place
            if c.objective != "beam":
                self.reward = self.scalar.reward  # type: ignore[method-assign]
            if not (c.observe_modes or c.observe_vibration or c.preview or self.loop is not None):
                self.observation = self.scalar.observation  # type: ignore[method-assign]

    _STATE_ARRAYS: ClassVar[tuple[str, ...]] = (
        "q",
        "qdot",
        "idx",
        "x0",
        "x0_dot",
        "x0_command",
        "steps",
        "group",
        "next_event",
        "events_done",
        "chunk",
        "accel_nodes",
        "theta_ddot_nodes",
        "theta_dot_nodes",
        "end_arm",
        "preview_table",
        "tip",
        "tip_velocity",
        "tip_static",
        "coriolis_load",
        "energy",
        "projection_energy",
        "accel",
        "arm",
        "theta_ddot",
        "effort",
    )

    # ------------------------------------------------------------------ randomized plants
    def _plant_groups(self, r: Randomization) -> None:
        """One group per (nominal payload, EI level, damping level, payload level), built on first use."""
        c = self.cfg
        self._plant_shape = shape = (len(self.payloads), *r.shape)
        total = math.prod(shape)
        p_i, e_i, d_i, m_i = np.unravel_index(np.arange(total), shape)
        self.group_nominal_payload = self._payload_masses[p_i]
        self.group_payload = self._payload_masses[p_i] * r.grid("payload")[m_i]
        self._group_ei = r.grid("ei")[e_i]
        self._group_damping = c.params.damping_ratio * r.grid("damping")[d_i]
        self._params = [None] * total  # type: ignore[list-item]
        self.tables = [None] * total  # type: ignore[list-item]
        self.steppers = [None] * total  # type: ignore[list-item]

    def group_of(self, ep: Episode) -> int:
        """The group (stepper index) of an episode's plant at its start, its stepper built if new."""
        if self.randomization is None:
            return ep.initial_index
        g = self._plant_index(ep)
        self.ensure_group(g)
        return g

    def _plant_index(self, ep: Episode) -> int:
        """The group of a randomized episode's plant at its start (nothing built)."""
        return int(np.ravel_multi_index((ep.initial_index, *ep.plant.levels), self._plant_shape))  # type: ignore[union-attr]

    def ensure_group(self, g: int) -> None:
        """Build group g's table and stepper if they are not yet (randomized plants are built on
        first use; a no-op for the nominal groups, which exist from the start)."""
        if self.steppers[g] is not None:
            return
        c = self.cfg
        base = c.params.replace(tip_mass=float(self.group_payload[g]))  # nominal EI and damping
        ei, zeta = float(self._group_ei[g]), float(self._group_damping[g])
        key = (base, c.kind, c.x0_bounds, c.n_modes, c.n_grid, ei, zeta)
        self.tables[g] = plant_table(*key)
        self.steppers[g] = _plant_stepper(*key, c.h, c.options)
        self._params[g] = self.tables[g].params

    # ------------------------------------------------------------------ loads
    def _fill_chunk(self, i: int, chunk: int) -> ArmState:
        """Loads of beam i at every node time of control steps [chunk K, (chunk + 1) K).

        Consecutive substeps share a node time (the last node of one is the first of the next), so
        the arm is evaluated once per distinct time. Returns its state there (arrays (K ns p + 1,),
        K ns substeps of p + 1 nodes; the first is the chunk's start).
        """
        c = self.cfg
        ks = self.chunk_steps * c.n_substeps
        p = self.n_nodes - 1
        m = np.arange(chunk * ks, (chunk + 1) * ks, dtype=np.float64)
        times = (m[:, None] + self.nodes[None, :]) * c.h
        distinct = np.append(times[:, :p].ravel(), times[-1, p])
        arm = self.episodes[i].arm  # type: ignore[union-attr]
        s = arm.state(distinct)
        nodes, ends = self._node_index, self._step_end_index
        theta_end = s.theta[ends]
        values = {
            "accel_nodes": (c.params.gravity * np.cos(s.theta) + s.a_B_t)[nodes],
            "theta_ddot_nodes": s.theta_ddot[nodes],
            "theta_dot_nodes": s.theta_dot[nodes] if self.theta_dot_nodes is not None else None,
            "end_arm": np.stack([theta_end, s.theta_dot[ends], np.cos(theta_end), np.sin(theta_end)], axis=1),
        }
        for name, value in values.items():
            if value is None:
                continue
            if self.n == 1:
                # copy on write: fresh read-only arrays (each value is new); saved states share the old
                fresh = value[None]
                fresh.setflags(write=False)
                setattr(self, name, fresh)
            else:
                getattr(self, name)[i] = value
        self.chunk[i] = chunk
        return s

    def _fill_preview(self, i: int) -> None:
        """Beam i's :attr:`preview_table`: its arm's theta_ddot at ``(k + j stride) dt``, j = 1..preview."""
        c = self.cfg
        k = np.arange(c.n_steps + 1, dtype=np.float64)[:, None]
        j = np.arange(1, c.preview + 1, dtype=np.float64)[None, :] * c.preview_stride
        table = self.episodes[i].arm.theta_ddot((k + j) * c.dt)  # type: ignore[union-attr]
        if self.n == 1:  # copy on write, as the chunk's loads (_fill_chunk)
            fresh = np.asarray(table, dtype=np.float64)[None]
            fresh.setflags(write=False)
            self.preview_table = fresh
        else:
            self.preview_table[i] = table  # type: ignore[index]

    def _regroup(self) -> None:
        if self.randomization is not None:  # many possible groups, few present
            self._groups = [(int(g), np.flatnonzero(self.group == g)) for g in np.unique(self.group)]
            return
        self._groups = [(g, np.flatnonzero(self.group == g)) for g in range(len(self.payloads))]
        self._groups = [(g, sel) for g, sel in self._groups if sel.size]

    # ------------------------------------------------------------------ reset
    def draw_x0(self, rng: np.random.Generator, episode: Episode) -> float:
        """The start of the support or block, m: the scenario's ``x0_init``, or drawn from ``rng``."""
        sc = self.cfg.scenario
        if sc.x0_init is not None:
            return float(np.clip(sc.x0_init * self.cfg.params.length, self._lo, self._hi))
        return float(rng.uniform(self._lo, self._hi))

    def check_x0(self, x0: Any) -> float:
        """Check a reset option x0.

        Parameters
        ----------
        x0 : Any
            The start of the support or block, m.

        Returns
        -------
        float
            ``x0`` as a float.

        Raises
        ------
        ValueError
            If ``x0`` is not a number inside ``x0_bounds``.
        """
        numeric = isinstance(x0, (int, float, np.integer, np.floating)) or (
            isinstance(x0, np.ndarray) and x0.ndim == 0 and x0.dtype.kind in "iuf"
        )
        if isinstance(x0, (bool, np.bool_)) or not numeric:
            raise ValueError(f"options['x0'] must be a number in metres, got {x0!r}")
        v = float(x0)
        if not (math.isfinite(v) and self._lo <= v <= self._hi):
            raise ValueError(
                f"options['x0'] must lie in x0_bounds=({self._lo!r}, {self._hi!r}) m (the beam is "
                f"[0, {self.cfg.params.length!r}] m), got {x0!r}"
            )
        return v

    def reset_beam(self, i: int, rng: np.random.Generator, x0: float | None) -> None:
        """Draw a new episode for a beam and set its initial state.

        Parameters
        ----------
        i : int
            The beam.
        rng : numpy.random.Generator
            The generator the episode (and x0, if None) is drawn from.
        x0 : float or None
            The start of the support or block, m (checked already, :meth:`check_x0`), or None to
            draw it (:meth:`draw_x0`).
        """
        c = self.cfg
        ep = c.scenario.draw(rng, c.params)
        if x0 is None:
            x0 = self.draw_x0(rng, ep)
        if self.randomization is not None:  # the true plant, drawn after the scenario and x0
            ep = dataclasses.replace(ep, plant=self.randomization.draw(rng))
        self.start_episode(i, ep, x0, rng)

    def start_episode(self, i: int, ep: Episode, x0: float, rng: np.random.Generator | None = None) -> None:
        """Start beam i on a given episode at x0 (m), at rest as the scenario says.

        What :meth:`reset_beam` does after its draws; a model of the plant (an observer's, a
        planner's) starts on the episode it is told this way.

        Parameters
        ----------
        i : int
            The beam.
        ep : Episode
            The episode (with a ``plant`` if this batch randomizes, else without).
        x0 : float
            The start of the support or block, m (checked already, :meth:`check_x0`).
        rng : numpy.random.Generator, optional
            Where the sensor noise's seed is drawn from (needed with noisy sensors).
        """
        c = self.cfg
        if (ep.plant is None) != (self.randomization is None):
            raise ValueError(
                "the episode's plant must be given exactly when the batch randomizes (randomize=)"
            )
        g = self.group_of(ep)
        self.episodes[i] = ep
        self.group[i] = g
        self.steps[i] = 0
        self.events_done[i] = 0
        self.next_event[i] = self._event_step(ep, 0)
        self.x0[i] = x0
        self.x0_dot[i] = 0.0
        self.x0_command[i] = x0
        self.projection_energy[i] = 0.0
        self.effort[i] = 0.0
        self.coriolis_load[i] = 0.0  # the block starts at rest
        idx = int(self.grid_index(np.array([x0]))[0])
        self.idx[i] = idx
        arm0 = self._fill_chunk(i, 0)  # its first node is t = 0
        if c.preview:
            self._fill_preview(i)
        table = self.tables[g]
        accel0 = float(self.accel_nodes[i, 0, 0])
        theta_ddot0 = float(self.theta_ddot_nodes[i, 0, 0])
        shape = c.scenario.initial_shape
        if shape == "payload-static":
            q, qdot = _payload_static_state(self.steppers[g], idx)
            self.q[i], self.qdot[i] = q, qdot
        elif shape == "static-equilibrium":
            gamma = table.gamma[idx]
            self.q[i] = -(gamma[:, 0] * accel0 + gamma[:, 1] * theta_ddot0) / table.omega[idx] ** 2
            self.qdot[i] = 0.0
        else:
            self.q[i] = 0.0
            self.qdot[i] = 0.0
        theta0 = arm0.theta[:1]
        self.arm[i] = (theta0[0], arm0.theta_dot[0], np.cos(theta0)[0], np.sin(theta0)[0])
        self.theta_ddot[i] = theta_ddot0
        self.accel[i] = accel0
        sel = np.array([i])
        self._outputs(self.steppers[g], sel, self.idx[sel], self.q[sel], self.qdot[sel])
        if self.loop is not None:
            self.loop.reset_beam(i, rng)

    def finish_reset(self) -> None:
        """Regroup the beams by payload after the resets of a step."""
        self._regroup()

    # ------------------------------------------------------------------ pick and release
    def _event_step(self, ep: Episode, k: int) -> int:
        """The control step at whose start event k of the episode happens (NO_EVENT if none)."""
        if k >= len(ep.payload_events):
            return NO_EVENT
        return int(round(ep.payload_events[k][0] / self.cfg.dt))

    def _payload_events(self, active: NDArray[np.bool_] | None) -> None:
        """Change the payload of every (active) beam whose next event is now (see Scenario.pick_and_release).

        The beam keeps its deflection and velocity: its modal state is projected onto the new
        payload's modes at its grid point (:func:`~beam_env.physics.table.payload_projection`), and
        its outputs at the current time are recomputed with the new payload.
        """
        due = self.steps == self.next_event
        if active is not None:
            due &= active
        if not due.any():
            return
        c = self.cfg
        self.q, self.qdot = self.q.copy(), self.qdot.copy()
        for i in np.flatnonzero(due):
            ep = self.episodes[i]
            k = int(self.events_done[i])
            g_old, g_new = int(self.group[i]), int(ep.payload_events[k][1])  # type: ignore[union-attr]
            x_grid = float(self.table.x0[self.idx[i]])
            p = payload_projection(self._params[g_new], self._params[g_old], c.kind, x_grid, c.n_modes)
            self.q[i], self.qdot[i] = p @ self.q[i], p @ self.qdot[i]
            self.group[i] = g_new
            self.events_done[i] = k + 1
            self.next_event[i] = self._event_step(ep, k + 1)  # type: ignore[arg-type]
            sel = np.array([i])
            self._outputs(self.steppers[g_new], sel, self.idx[sel], self.q[sel], self.qdot[sel])
        self._regroup()

    # ------------------------------------------------------------------ step
    def command(self, action: NDArray[np.float64]) -> NDArray[np.float64]:
        """Map actions onto x0 commands.

        Parameters
        ----------
        action : ndarray, shape (N,)
            Actions, clipped into [-1, 1] (computed in float64).

        Returns
        -------
        ndarray, shape (N,)
            The x0 commands, m: [-1, 1] mapped linearly onto ``x0_bounds``.
        """
        a = np.minimum(np.maximum(np.asarray(action, dtype=np.float64), -1.0), 1.0)
        return self._lo + 0.5 * (a + 1.0) * self._range

    def grid_index(self, x0: NDArray[np.float64]) -> NDArray[np.int64]:
        """Nearest grid point of positions inside ``x0_bounds`` (ties round up).

        Parameters
        ----------
        x0 : ndarray
            Positions, m.

        Returns
        -------
        ndarray of int64
            Indices into the mode table's grid, the shape of ``x0``.
        """
        # x0 stays inside x0_bounds, the table's range, so the index needs no clipping
        return ((x0 - self._grid0) * self._inv_spacing + 0.5).astype(np.int64)

    def _actuate(self, x: NDArray, v: NDArray, cmd: NDArray, h: float) -> tuple[NDArray, NDArray]:
        """One substep of the actuator toward the commands.

        With an acceleration limit, the speed toward the command is the largest from which the
        trapezoidal position update can still stop at the command with deceleration
        ``actuator_accel`` (``w^2 + a h w <= 2 a |e| - a h u``), limited to ``actuator_speed``; the
        velocity changes by at most ``a h`` per substep, and the actuator lands on the command
        without overshoot. Without one (``actuator_accel`` infinite) it moves at most
        ``actuator_speed * h`` toward the command.

        Parameters
        ----------
        x, v : ndarray, shape (N,)
            Position (m) and velocity (m/s) at the substep's start.
        cmd : ndarray, shape (N,)
            The x0 commands, m.
        h : float
            The substep, s.

        Returns
        -------
        x_new, v_new : ndarray, shape (N,)
            Position and velocity at the substep's end (kept inside ``x0_bounds``).
        """
        c = self.cfg
        e = cmd - x
        if self._speed_only:
            reach = self._reach
            x_new = np.where(np.abs(e) <= reach, cmd, x + np.minimum(np.maximum(e, -reach), reach))
            return x_new, (x_new - x) * self._inv_h
        amax, vmax = c.actuator_accel, c.actuator_speed
        ah = amax * h
        sgn = np.where(e != 0.0, np.sign(e), -np.sign(v))
        u = sgn * v
        disc = ah * ah + 8.0 * amax * np.abs(e) - 4.0 * ah * u
        w_des = np.where(disc > 0.0, np.minimum(vmax, 0.5 * (np.sqrt(np.maximum(disc, 0.0)) - ah)), 0.0)
        w = u + np.minimum(np.maximum(w_des - u, -ah), ah)
        v_new = sgn * w
        x_new = x + 0.5 * (v + v_new) * h
        snap = (np.abs(v) <= ah) & (np.abs(cmd - x_new) <= ah * h)
        x_new = np.where(snap, cmd, x_new)
        v_new = np.where(snap, 0.0, v_new)
        out = (x_new < self._lo) | (x_new > self._hi)
        if out.any():
            x_new = np.minimum(np.maximum(x_new, self._lo), self._hi)
            v_new = np.where(out, 0.0, v_new)
        return x_new, v_new

    def _actuator_path(self, command: NDArray[np.float64]) -> tuple[NDArray, NDArray, NDArray, Any, Any]:
        """The actuator over one control step: its position and velocity at the end, the grid index
        of its position at every substep's midpoint (ns, N), and its velocity and acceleration in
        every substep (ns, N) where the options need them (else None).

        """
        c = self.cfg
        ns, h, inv_h = c.n_substeps, c.h, self._inv_h
        x, v = self.x0, self.x0_dot
        xs_a, vs_a = [x], [v]
        for _ in range(ns):
            x, v = self._actuate(x, v, command, h)
            xs_a.append(x)
            vs_a.append(v)
        x_path = np.stack(xs_a)  # (ns + 1, N)
        targets = self.grid_index(0.5 * (x_path[:-1] + x_path[1:]))  # (ns, N)
        x0_dot_sub = (x_path[1:] - x_path[:-1]) * inv_h if self._need_x0_dot else None
        x0_ddot_sub = None
        if self._need_x0_ddot:
            v_path = np.stack(vs_a)
            x0_ddot_sub = (v_path[1:] - v_path[:-1]) * inv_h
        return x, v, targets, x0_dot_sub, x0_ddot_sub

    def step(self, command: NDArray[np.float64], active: NDArray[np.bool_] | None = None) -> None:
        """Advance the beams one control step toward the x0 commands.

        Parameters
        ----------
        command : ndarray, shape (N,)
            The x0 commands, m, inside ``x0_bounds`` (:meth:`command`).
        active : ndarray of bool, shape (N,), optional
            The beams to step (None: all); the others are left as they are.

        Raises
        ------
        RuntimeError
            If the state became non-finite (a bug).
        """
        ns, cs = self.cfg.n_substeps, self.chunk_steps
        if active is not None and active.all():
            active = None
        if active is not None and not active.any():
            return  # every beam is resetting this step (the vector env's autoreset)
        if self.scalar is not None and active is None:
            self.scalar.step(float(command[0]))
            return
        if self.loop is not None:
            command = self.loop.delay_command(command, active)
        self._payload_events(active)
        steps = self.steps
        s0 = int(steps[0])
        uniform = active is None and bool((steps == s0).all())  # all at one step
        if uniform:
            k = s0 % cs
            if k == 0 and s0 and (self.chunk != s0 // cs).any():
                for i in np.flatnonzero(self.chunk != s0 // cs):
                    self._fill_chunk(int(i), s0 // cs)
        else:
            offset = steps % cs
            stale = steps // cs != self.chunk
            if active is not None:
                stale &= active
            for i in np.flatnonzero(stale):
                self._fill_chunk(int(i), int(steps[i] // cs))
        # (stepper, beams, row offsets): one entry per payload group, or one for all on the stack
        groups: list[tuple[TabulatedStepper, NDArray[np.int64], NDArray[np.int64] | int]]
        if self._stack is not None:
            sel_all = self._all if active is None else np.flatnonzero(active)
            groups = [(self._stack, sel_all, self._stack.row_offset[self.group[sel_all]])]
        elif active is None:
            groups = [(self.steppers[g], sel, 0) for g, sel in self._groups]
        else:
            groups = [(self.steppers[g], sel[active[sel]], 0) for g, sel in self._groups]
            groups = [e for e in groups if e[1].size]
        self.x0_command = command if active is None else np.where(active, command, self.x0_command)
        x, v, targets, x0_dot_sub, x0_ddot_sub = self._actuator_path(command)
        whole = active is None and len(groups) == 1
        need_thd = self._need_theta_dot
        for st, sel, rows in groups:
            if whole:
                q, qdot, idx, tg = self.q, self.qdot, self.idx + rows, targets + rows
                xd = x0_dot_sub
                xdd = x0_ddot_sub
            else:
                q, qdot, idx, tg = self.q[sel], self.qdot[sel], self.idx[sel] + rows, targets[:, sel] + rows
                xd = None if x0_dot_sub is None else x0_dot_sub[:, sel]
                xdd = None if x0_ddot_sub is None else x0_ddot_sub[:, sel]
            proj = None
            for j in range(ns):
                tgt = tg[j]
                if (idx != tgt).any():
                    # before the first substep the energy is the one the last step reported
                    e0 = None if j else (self.energy if whole else self.energy[sel])
                    q, qdot, de = st.move(idx, tgt, q, qdot, e0)
                    proj = de if proj is None else proj + de
                    idx = tgt
                if uniform:
                    m = k * ns + j
                    if whole:
                        acc, thdd = self.accel_nodes[:, m], self.theta_ddot_nodes[:, m]
                        thd = self.theta_dot_nodes[:, m] if need_thd else None  # type: ignore[index]
                    else:
                        acc, thdd = self.accel_nodes[sel, m], self.theta_ddot_nodes[sel, m]
                        thd = self.theta_dot_nodes[sel, m] if need_thd else None  # type: ignore[index]
                else:
                    mm = offset[sel] * ns + j
                    acc, thdd = self.accel_nodes[sel, mm], self.theta_ddot_nodes[sel, mm]
                    thd = self.theta_dot_nodes[sel, mm] if need_thd else None  # type: ignore[index]
                q, qdot = st.advance(
                    idx,
                    q,
                    qdot,
                    acc,
                    thdd,
                    thd,
                    x0_dot=None if xd is None else xd[j],
                    x0_ddot=None if xdd is None else xdd[j],
                )
            # the loads at the step's end: the last node of the last substep
            accel_end, theta_ddot_end = acc[:, -1].copy(), thdd[:, -1].copy()
            if whole:
                self.q, self.qdot, self.idx = q, qdot, idx - rows
                self.projection_energy = np.zeros(self.n) if proj is None else proj
                self.accel, self.theta_ddot = accel_end, theta_ddot_end
                if self._coriolis:
                    self.coriolis_load = 2.0 * thd[:, -1] * xd[ns - 1]
                self._outputs(st, None, idx, q, qdot)
            else:
                self.q[sel], self.qdot[sel], self.idx[sel] = q, qdot, idx - rows
                self.projection_energy[sel] = 0.0 if proj is None else proj
                self.accel[sel], self.theta_ddot[sel] = accel_end, theta_ddot_end
                if self._coriolis:
                    self.coriolis_load[sel] = 2.0 * thd[:, -1] * xd[ns - 1]
                self._outputs(st, sel, idx, q, qdot)
        arm = self.end_arm[:, k].copy() if uniform else self.end_arm[np.arange(self.n), offset]
        d = (x - self.x0) * self._inv_range
        if active is None:
            self.arm = arm
            self.effort = d * d
            self.x0, self.x0_dot = x, v
            self.steps = steps + 1
        else:
            self.arm = np.where(active[:, None], arm, self.arm)
            self.effort = np.where(active, d * d, self.effort)
            self.x0 = np.where(active, x, self.x0)
            self.x0_dot = np.where(active, v, self.x0_dot)
            self.steps = steps + active
        if not np.isfinite(self.energy).all():
            raise RuntimeError("the beam state became non-finite; this is a bug (please report it)")
        if self.loop is not None:
            self.loop.after_step(active)

    def _outputs(
        self, st: TabulatedStepper, sel: NDArray[np.int64] | None, idx: NDArray, q: NDArray, qdot: NDArray
    ) -> None:
        """Tip deflection, tip velocity, quasi-static tip deflection and energy of beams sel (None: all)
        from their state on st (the loads of the step's end already set)."""
        cor = self.coriolis_load if self._coriolis else None
        if sel is None:  # every beam
            self.tip, self.tip_velocity, self.energy = st.outputs(idx, q, qdot, self.accel, self.theta_ddot)
            self.tip_static = st.static_tip(idx, self.accel, self.theta_ddot, cor)
            return
        self.tip[sel], self.tip_velocity[sel], self.energy[sel] = st.outputs(
            idx, q, qdot, self.accel[sel], self.theta_ddot[sel]
        )
        self.tip_static[sel] = st.static_tip(
            idx, self.accel[sel], self.theta_ddot[sel], None if cor is None else cor[sel]
        )

    # ------------------------------------------------------------------ outputs
    def reward(self) -> NDArray[np.float64]:
        """The reward of the step just taken.

        Returns
        -------
        ndarray, shape (N,)
            ``-F - effort_weight * (delta x0 / range)^2`` with F the objective
            (:data:`~beam_env.envs.config.OBJECTIVES`) at the step's end.
        """
        w = self.cfg.effort_weight
        r = -self.objective_value()
        if w:
            r = r - w * self.effort
        return r

    def objective_value(self) -> NDArray[np.float64]:
        """The objective F at the current time, without the effort term.

        Returns
        -------
        ndarray, shape (N,)
            F (:data:`~beam_env.envs.config.OBJECTIVES`).
        """
        if self._objective == "beam":
            return self.beam_integral() * (self._inv_y_ref * self._inv_y_ref / self.cfg.params.length)
        y = self.tip - self.tip_static if self._objective == "vibration" else self.tip
        t = y * self._inv_y_ref
        return t * t

    def beam_integral(self) -> NDArray[np.float64]:
        """Eq 69's integrand at the current time.

        Returns
        -------
        ndarray, shape (N,)
            ``int_0^l y(x)^2 dx``, m^3 (the trapezoid rule on the render points).
        """
        out = np.empty(self.n)
        x = self.table.render_x
        for g in np.unique(self.group):
            sel = np.flatnonzero(self.group == g)
            st = self.steppers[int(g)]
            y = st.deflection_curve(self.idx[sel], self.q[sel], self.accel[sel], self.theta_ddot[sel])
            out[sel] = np.trapezoid(y**2, x, axis=1)
        return out

    def observation(self) -> NDArray[np.float32]:
        """The observations at the current time.

        Returns
        -------
        ndarray of float32, shape (N, d)
            The scaled and clipped entries of :data:`~beam_env.envs.config.OBS_NAMES`, then the
            optional ones (:meth:`~beam_env.envs.config.BeamConfig.extra_observation_names`); the
            env docstrings have the table.
        """
        if self.loop is not None and self.loop.observes:
            return self.loop.observation()
        obs = self._raw_observation()
        obs *= self._obs_scale
        obs += self._obs_offset
        np.minimum(obs, self._obs_high, out=obs)
        np.maximum(obs, self._obs_low, out=obs)
        return obs.astype(np.float32)

    def _raw_observation(self, sel: NDArray[np.int64] | None = None) -> NDArray[np.float64]:
        """The state observation unscaled, of every beam or of beams ``sel``."""
        c = self.cfg
        rows = self._all if sel is None else sel
        pick = (lambda a: a) if sel is None else (lambda a: a[sel])  # noqa: E731
        arm, steps = pick(self.arm), pick(self.steps)
        obs = np.empty((rows.size, self._obs_size))
        obs[:, 0] = pick(self.tip)
        obs[:, 1] = pick(self.tip_velocity)
        obs[:, 2] = pick(self.x0)
        obs[:, 3] = pick(self.x0_dot)
        obs[:, 4:6] = arm[:, 2:4]
        obs[:, 6] = arm[:, 1]
        obs[:, 7] = pick(self.theta_ddot)
        obs[:, 8] = steps
        col = len(OBS_NAMES)
        if c.observe_modes:
            nm = c.n_modes
            obs[:, col : col + nm] = pick(self.q)
            obs[:, col + nm : col + 2 * nm] = pick(self.qdot)
            col += 2 * nm
        if c.observe_vibration:
            obs[:, col] = pick(self.tip) - pick(self.tip_static)
            col += 1
        if c.preview:
            obs[:, col : col + c.preview] = self.preview_table[rows, steps]  # type: ignore[index]
            obs[:, col + c.preview] = self.group_nominal_payload[pick(self.group)]
        return obs

    def times(self) -> NDArray[np.float64]:
        """The beams' times, s, shape (N,)."""
        return self.steps * self.cfg.dt

    def truncated(self) -> NDArray[np.bool_]:
        """Whether each beam's episode has reached its horizon, shape (N,)."""
        return self.steps >= self.cfg.n_steps

    def info_arrays(self) -> dict[str, NDArray]:
        """The info of every beam.

        Returns
        -------
        dict of str to ndarray
            The keys of :meth:`info`, arrays of shape (N,).
        """
        return {
            "time": self.times(),
            "tip_deflection": self.tip.copy(),
            "tip_velocity": self.tip_velocity.copy(),
            "tip_static": self.tip_static.copy(),
            "tip_vibration": self.tip - self.tip_static,
            "x0": self.x0.copy(),
            "x0_command": self.x0_command.copy(),
            "x0_dot": self.x0_dot.copy(),
            "theta": self.arm[:, 0].copy(),
            "theta_dot": self.arm[:, 1].copy(),
            "theta_ddot": self.theta_ddot.copy(),
            "energy": self.energy.copy(),
            "projection_energy": self.projection_energy.copy(),
            "tip_mass": self.group_payload[self.group],
            **self._plant_info_arrays(),
        }

    def _plant_info_arrays(self) -> dict[str, NDArray]:
        """The true plant's parameters (with ``randomize``; empty otherwise)."""
        if self.randomization is None:
            return {}
        return {
            "tip_mass_nominal": self.group_nominal_payload[self.group],
            "flexural_rigidity": self._group_ei[self.group] * self.cfg.params.flexural_rigidity,
            "damping_ratio": self._group_damping[self.group],
        }

    def info(self, i: int) -> dict[str, float]:
        """The info of one beam.

        Parameters
        ----------
        i : int
            The beam.

        Returns
        -------
        dict of str to float
            Time, tip deflection, velocity, quasi-static and vibration, x0, its command and rate,
            the arm's angle, rate and acceleration, energies and the payload.
        """
        arm = self.arm
        return {
            "time": self.steps.item(i) * self.cfg.dt,
            "tip_deflection": self.tip.item(i),
            "tip_velocity": self.tip_velocity.item(i),
            "tip_static": self.tip_static.item(i),
            "tip_vibration": self.tip.item(i) - self.tip_static.item(i),
            "x0": self.x0.item(i),
            "x0_command": self.x0_command.item(i),
            "x0_dot": self.x0_dot.item(i),
            "theta": arm.item(i, 0),
            "theta_dot": arm.item(i, 1),
            "theta_ddot": self.theta_ddot.item(i),
            "energy": self.energy.item(i),
            "projection_energy": self.projection_energy.item(i),
            "tip_mass": self.group_payload.item(self.group.item(i)),
            **{key: value.item(i) for key, value in self._plant_info_arrays().items()},
        }

    def deflection_curve(self, i: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The deflected shape of beam ``i`` at the current time.

        Returns
        -------
        x, y : ndarray
            The table's render points along the beam and the deflection there, m.
        """
        st = self.steppers[int(self.group[i])]
        sel = np.array([i])
        y = st.deflection_curve(self.idx[sel], self.q[sel], self.accel[sel], self.theta_ddot[sel])[0]
        return self.table.render_x, y

    # ------------------------------------------------------------------ state
    def get_state(self) -> dict[str, Any]:
        """The batch's state.

        Returns
        -------
        dict
            A copy of every per-beam array (a batch of one shares its read-only load arrays), the
            episodes and the config the state belongs to.
        """
        state: dict[str, Any] = {}
        for name in self._state_arrays:
            value = getattr(self, name)
            if isinstance(value, np.ndarray) and value.flags.writeable:
                value = value.copy()
            state[name] = value
        state["episodes"] = list(self.episodes)
        state["config"] = self.cfg
        return state

    def check_state(self, state: Any, where: str = "state") -> None:
        """Check that a state fits this batch (nothing is changed).

        Checks that every field is there with the shape, kind and range of this batch's, that the
        episodes are this env's draws, and that the state was taken from an env of this config
        (``state["config"]``: the same keywords, so the same grid, bounds and scenario).

        Parameters
        ----------
        state : Any
            A state from :meth:`get_state`.
        where : str, optional
            The state's name in the messages.

        Raises
        ------
        ValueError
            Naming the field of ``state`` that does not fit.
        """
        if not isinstance(state, dict):
            raise ValueError(f"{where} must be the dict get_state() returns, got {type(state).__name__}")
        missing = [k for k in (*self._state_arrays, "episodes", "config") if k not in state]
        if missing:
            raise ValueError(f"{where} lacks the fields {missing} (expected a state from get_state())")
        config = state["config"]
        if config is not self.cfg and config != self.cfg:
            if isinstance(config, BeamConfig):
                diff = [
                    f.name
                    for f in dataclasses.fields(BeamConfig)
                    if getattr(config, f.name) != getattr(self.cfg, f.name)
                ]
                why = f"made with other keywords (they differ in {diff})"
            else:
                why = f"expected a BeamConfig, got {type(config).__name__}"
            raise ValueError(f"{where}['config']: the state belongs to another env: {why}")
        c, n = self.cfg, self.n
        for name in self._state_arrays:
            value, current = state[name], getattr(self, name)
            field = f"{where}[{name!r}]"
            if current is None:
                if value is not None:
                    raise ValueError(f"{field} must be None for this env, got {type(value).__name__}")
                continue
            if not isinstance(value, np.ndarray) or value.shape != current.shape:
                got = value.shape if isinstance(value, np.ndarray) else type(value).__name__
                raise ValueError(f"{field} must be an array of shape {current.shape}, got {got}")
            if current.dtype.kind in "iu":  # the kind of the batch's own array
                if value.dtype.kind not in "iu":
                    raise ValueError(f"{field} must be an integer array, got dtype {value.dtype}")
            elif value.dtype.kind != "f" or (
                not math.isfinite(value.sum()) and not np.isfinite(value).all()  # one reduction if finite
            ):
                raise ValueError(f"{field} must be a finite float array, got dtype {value.dtype}")
        last_chunk = (c.n_steps - 1) // self.chunk_steps
        cell = self.table.spacing
        for name, lo, hi in (
            ("idx", 0, self._grid_last),
            ("steps", 0, c.n_steps),
            ("group", 0, len(self.steppers) - 1),
            ("chunk", 0, last_chunk),
            ("x0", self._lo - cell, self._hi + cell),
            ("x0_command", self._lo, self._hi),
        ):
            value = state[name]
            inside = lo <= value.item() <= hi if n == 1 else value.min() >= lo and value.max() <= hi
            if not inside:
                raise ValueError(f"{where}[{name!r}] must lie in [{lo!r}, {hi!r}], got {value!r}")
        episodes = state["episodes"]
        if not isinstance(episodes, (list, tuple)) or len(episodes) != n:
            raise ValueError(f"{where}['episodes'] must be a list of {n} episodes, got {episodes!r:.80}")
        checked: set[int] = set()  # a planner's copies share their episode: check each object once
        for i, ep in enumerate(episodes):
            if ep is None:
                if state["steps"][i] != 0:
                    raise ValueError(f"{where}['episodes'][{i}] is None but the beam has taken steps")
                continue
            if id(ep) not in checked:
                if not isinstance(ep, Episode):
                    raise ValueError(f"{where}['episodes'][{i}] must be an Episode, got {type(ep).__name__}")
                g = ep.payload_index
                if not (
                    isinstance(g, (int, np.integer))
                    and 0 <= g < len(self.payloads)
                    and self.payloads[g] == ep.tip_mass
                ):
                    raise ValueError(
                        f"{where}['episodes'][{i}] is not a draw of this env's scenario (payload "
                        f"{ep.tip_mass!r} kg at index {g!r}; this env's payloads are {list(self.payloads)})"
                    )
                if self.randomization is not None and not self._plant_fits(ep.plant):
                    raise ValueError(
                        f"{where}['episodes'][{i}].plant is not a draw of this env's randomize ranges"
                    )
                checked.add(id(ep))
            if self.randomization is not None and ep.payload_events == ():
                if int(state["group"][i]) != self._plant_index(ep):
                    raise ValueError(f"{where}['group'][{i}] does not match the plant of its episode")

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a state from :meth:`get_state`.

        Raises
        ------
        ValueError
            Naming the field that does not fit (:meth:`check_state`).
        """
        self.check_state(state)
        self._restore(state)

    def _restore(self, state: dict[str, Any]) -> None:
        """:meth:`set_state` of a state :meth:`check_state` has accepted."""
        for name in self._state_arrays:
            value = state[name]
            if isinstance(value, np.ndarray):
                setattr(self, name, value if not value.flags.writeable else value.copy())
            else:
                setattr(self, name, value)
        self.episodes = list(state["episodes"])
        if self.randomization is not None:
            for g in np.unique(self.group):
                self.ensure_group(int(g))
        self._regroup()

    def _plant_fits(self, plant: Any) -> bool:
        """Whether ``plant`` is one of this batch's randomized plants."""
        r = self.randomization
        if not isinstance(plant, Plant) or r is None:
            return False
        lv = plant.levels
        if len(lv) != 3 or any(
            not (isinstance(k, (int, np.integer)) and 0 <= k < n) for k, n in zip(lv, r.shape, strict=True)
        ):
            return False
        return (plant.ei_scale, plant.damping_scale, plant.payload_scale) == tuple(
            float(r.grid(name)[k]) for name, k in zip(("ei", "damping", "payload"), lv, strict=True)
        )


# ---------------------------------------------------------------------- a batch of one
class ScalarPath:
    """The fast path of a batch of one beam: its step, reward and observation on Python floats.

    The one place where the engine's arithmetic is written twice. Each method makes the same IEEE
    operations in the same order as the array path of :class:`BeamBatch` (the method named in its
    docstring), with Python floats where the array path has arrays of one element, and calls the
    stepper as the array path does (:meth:`~beam_env.physics.table.TabulatedStepper.advance_one`
    where the options allow it), so both give the same numbers, bit for bit, in fewer numpy calls.
    ``tests/envs/test_scalar_path.py`` holds it against the array path on random inputs; a change to
    the physics is made in :class:`BeamBatch` and, where it touches one of these methods, here.

    Parameters
    ----------
    batch : BeamBatch
        The batch of one whose state the methods read and write.
    """

    def __init__(self, batch: BeamBatch) -> None:
        c = batch.cfg
        self.b = batch
        self._advance_one = not (c.options.centrifugal or c.options.moving_mass)  # advance_one applies
        # the batch's constants the hot loop reads (set once in BeamBatch.__init__)
        self._speed_only, self._reach, self._inv_h = batch._speed_only, batch._reach, batch._inv_h
        self._lo, self._hi, self._range = batch._lo, batch._hi, batch._range
        self._grid0, self._inv_spacing = batch._grid0, batch._inv_spacing
        # the observation's scale, offset and bounds as Python lists
        self._obs_terms = tuple(
            a.tolist() for a in (batch._obs_scale, batch._obs_offset, batch._obs_low, batch._obs_high)
        )

    def command(self, action: float) -> float:
        """:meth:`BeamBatch.command` of one finite action: the x0 command, m."""
        a = min(max(action, -1.0), 1.0)
        return self._lo + 0.5 * (a + 1.0) * self._range

    def actuate(self, x: float, v: float, cmd: float) -> tuple[float, float]:
        """:meth:`BeamBatch._actuate` of one beam over one substep: position (m), velocity (m/s)."""
        e = cmd - x
        if self._speed_only:
            reach = self._reach
            x_new = cmd if abs(e) <= reach else x + min(max(e, -reach), reach)
            return x_new, (x_new - x) * self._inv_h
        c = self.b.cfg
        h = c.h
        amax, vmax = c.actuator_accel, c.actuator_speed
        ah = amax * h
        sgn = float((e > 0.0) - (e < 0.0)) if e != 0.0 else -float((v > 0.0) - (v < 0.0))
        u = sgn * v
        disc = ah * ah + 8.0 * amax * abs(e) - 4.0 * ah * u
        w_des = min(vmax, 0.5 * (math.sqrt(max(disc, 0.0)) - ah)) if disc > 0.0 else 0.0
        w = u + min(max(w_des - u, -ah), ah)
        v_new = sgn * w
        x_new = x + 0.5 * (v + v_new) * h
        if abs(v) <= ah and abs(cmd - x_new) <= ah * h:
            x_new, v_new = cmd, 0.0
        if x_new < self._lo or x_new > self._hi:
            x_new, v_new = min(max(x_new, self._lo), self._hi), 0.0
        return x_new, v_new

    def step(self, command: float) -> None:
        """:meth:`BeamBatch.step` of the beam toward the x0 command (m, inside ``x0_bounds``).

        The single env's hot path.
        """
        b = self.b
        c = b.cfg
        if b.loop is not None and (b.loop.action_delay or b.loop.history):
            command = float(b.loop.delay_command(np.array([command]), None)[0])
        ns, inv_h, nm, cs = c.n_substeps, self._inv_h, c.n_modes, b.chunk_steps
        grid0, inv_spacing, actuate = self._grid0, self._inv_spacing, self.actuate
        s0 = int(b.steps[0])
        if s0 == b.next_event.item(0):
            b._payload_events(None)
        k = s0 % cs
        if k == 0 and s0 and b.chunk[0] != s0 // cs:
            b._fill_chunk(0, s0 // cs)
        g = int(b.group[0])
        st = b.steppers[g]
        x_start = x = float(b.x0[0])
        v = float(b.x0_dot[0])
        q, qdot, idx = b.q, b.qdot, b.idx
        i_now = int(idx[0])
        proj = 0.0
        xd_last = 0.0
        for j in range(ns):
            x_new, v_new = actuate(x, v, command)
            target = int((0.5 * (x + x_new) - grid0) * inv_spacing + 0.5)
            if target != i_now:
                tgt = np.array([target])
                # before the first substep the energy is the one the last step reported
                q, qdot, de = st.move(idx, tgt, q, qdot, b.energy if j == 0 else None)
                proj = proj + float(de[0])
                idx, i_now = tgt, target
            m = k * ns + j
            acc, thdd = b.accel_nodes[:, m], b.theta_ddot_nodes[:, m]
            thd = b.theta_dot_nodes[:, m] if b._need_theta_dot else None  # type: ignore[index]
            xd_last = (x_new - x) * inv_h
            if self._advance_one:
                thd0 = None if thd is None else thd[0]
                z = st.advance_one(i_now, q[0], qdot[0], acc[0], thdd[0], thd0, xd_last)
                q, qdot = z[None, :nm], z[None, nm:]
            else:
                xd = np.array([(x_new - x) * inv_h]) if b._need_x0_dot else None
                xdd = np.array([(v_new - v) * inv_h]) if b._need_x0_ddot else None
                q, qdot = st.advance(idx, q, qdot, acc, thdd, thd, x0_dot=xd, x0_ddot=xdd)
            x, v = x_new, v_new
        b.q, b.qdot, b.idx = q, qdot, idx
        b.projection_energy[0] = proj
        b.accel[0] = acc[0, -1]
        b.theta_ddot[0] = thdd[0, -1]
        if b._coriolis:
            b.coriolis_load[0] = 2.0 * thd[0, -1] * xd_last  # type: ignore[index]
        self.outputs(st, idx, q, qdot)
        b.arm[0] = b.end_arm[0, k]
        d = (x - x_start) * b._inv_range
        b.effort[0] = d * d
        b.x0[0] = x
        b.x0_dot[0] = v
        b.x0_command[0] = command
        b.steps[0] = s0 + 1
        if not math.isfinite(b.energy[0]):
            raise RuntimeError("the beam state became non-finite; this is a bug (please report it)")
        if b.loop is not None:
            b.loop.after_step(None)

    def outputs(self, st: TabulatedStepper, idx: NDArray[np.int64], q: NDArray, qdot: NDArray) -> None:
        """:meth:`BeamBatch._outputs` of the beam (``sel=None``), the quasi-static tip on Python
        floats (the operations of :meth:`~beam_env.physics.table.TabulatedStepper.static_tip`)."""
        b = self.b
        b.tip, b.tip_velocity, b.energy = st.outputs(idx, q, qdot, b.accel, b.theta_ddot)
        i = int(idx[0])
        coef = st._static_tip
        y = coef.item(i, 0) * b.accel.item(0) + coef.item(i, 1) * b.theta_ddot.item(0)
        if b._coriolis:
            y = y + st._static_coriolis.item(i) * b.coriolis_load.item(0)
        b.tip_static = np.array([y])

    def reward(self) -> NDArray[np.float64]:
        """:meth:`BeamBatch.reward` for the objectives ``"tip"`` and ``"vibration"``, shape (1,)."""
        b = self.b
        w = b.cfg.effort_weight
        y = float(b.tip[0])
        if b._objective == "vibration":
            y = y - float(b.tip_static[0])
        t = y * b._inv_y_ref
        r = -(t * t)
        if w:
            r = r - w * float(b.effort[0])
        return np.array([r])

    def observation(self) -> NDArray[np.float32]:
        """:meth:`BeamBatch.observation` without the modal state, shape (1, 9)."""
        b = self.b
        arm = b.arm
        raw = (
            b.tip.item(0),
            b.tip_velocity.item(0),
            b.x0.item(0),
            b.x0_dot.item(0),
            arm.item(0, 2),
            arm.item(0, 3),
            arm.item(0, 1),
            b.theta_ddot.item(0),
            float(b.steps.item(0)),
        )
        terms = zip(raw, *self._obs_terms, strict=True)
        return np.array([[max(min(r * a + o, hi), lo) for r, a, o, lo, hi in terms]], dtype=np.float32)
