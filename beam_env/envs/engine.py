"""The engine of both environments: a batch of N beams stepped as arrays (:class:`BeamBatch`).

:class:`BeamBatch` owns everything that changes in an episode (modal state, grid index, actuator,
time, the episode draw and its precomputed loads) for N beams, a :class:`~.state.BatchState` when
taken out (:meth:`BeamBatch.get_state`), and steps them with
:class:`beam_env.physics.table.TabulatedStepper`. The single environment (:class:`~.base.BeamEnv`)
is a batch of one; the vector environments (:mod:`.vector`) are batches of N; the functional form
(:mod:`.functional`) steps a state value. The array path of :class:`BeamBatch` is the one
definition of a step; a batch of one hands its step, reward and observation to
:class:`~.scalar_path.ScalarPath`, which keeps the bookkeeping on Python floats with the same IEEE
operations in the same order: faster, and the same numbers (``tests/envs/test_scalar_path.py``
holds the two together), so "the vector env equals N single envs" holds bit for bit
(``tests/envs/test_determinism.py``).

Its parts, each in a module of its own: the plants' cached tables and steppers (:mod:`.plants`),
the arm's loads (:mod:`.loads`), the drive and the grid (:mod:`.actuator`), the observation's
entries and scaling (:mod:`.observation`), the reward and the info (:mod:`.outputs`), the state
value and its check (:mod:`.state`), and the -v1 loop's sensors and latency (:mod:`.loop`).

One control step of length ``dt`` (see :class:`~.base.BeamEnv` for the reasons behind the defaults):

1. the action is mapped onto the commanded x0 (clipped into ``x0_bounds``);
2. the actuator moves toward it with at most ``actuator_speed`` (and ``actuator_accel``), giving its
   position at the ``n_substeps + 1`` substep boundaries;
3. in every substep of length ``h = dt / n_substeps`` the support or block is moved (the state is
   projected cell by cell, ``TabulatedStepper.move``) to the grid point nearest the actuator's
   position at the substep's midpoint, held there (the paper's quasistatic procedure, Eqs 90-93),
   and the state advanced exactly under the loads sampled at the substep's Lobatto nodes; with the
   moving-support option (``PhysicsOptions(moving_support=True)``) instead, the state is not
   projected: the substep is the step of the modes that follow the support, at its mean speed there
   (:func:`beam_env.physics.modal_step.transport_step`), and ends in the modes of the support's
   position at the step's end (``projection_energy`` stays 0);
4. the outputs (tip deflection with the static correction, energy) are taken at the step's end.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
from numpy.typing import NDArray

from beam_env.physics.stacked import StackedStepper
from beam_env.physics.table import TabulatedStepper

from . import episodes, loads, outputs
from .actuator import Actuator, Grid
from .config import BeamConfig
from .episode_draw import Episode
from .episodes import NO_EVENT
from .loads import CHUNK_STEPS
from .loop import ControlLoop
from .observation import STATE_ENTRIES, ObservationScaling, References, raw_observation
from .plants import PlantGroups, build_table, plant_stack, stacked, stepper
from .scalar_path import ScalarPath
from .state import ENGINE_ARRAYS, LOOP_ARRAYS, BatchState, check_state
from .uncertainty import Randomization

__all__ = ["BeamBatch"]


class BeamBatch(PlantGroups):
    """N beams of one model stepped as arrays (the engine of the single and the vector envs).

    The beams may carry different payloads and, with ``randomize``, different plants (one mode table
    and stepper per payload or plant: a *group*); they are stepped together on the steppers stacked
    (:class:`~beam_env.physics.stacked.StackedStepper`), or group by group with the centrifugal
    option or the moving mass's exact step. All per-beam quantities are arrays
    with leading axis N (the fields of :class:`~.state.BatchState`).

    The array path below is the one definition of a step. A batch of one also has a fast path on
    Python floats (:attr:`scalar`, :class:`~.scalar_path.ScalarPath`) that :meth:`step`,
    :meth:`reward` and :meth:`observation` hand over to where it has them (not for the ``"beam"``
    objective, nor with the optional observation entries or the -v1 loop); it gives the same
    numbers, bit for bit.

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
        self.group_params = [c.params.replace(tip_mass=m) for m in self.payloads]
        """The physics of each group's plant (its payload in ``tip_mass``, its EI and damping)."""
        self._keys = [(p, c.kind, c.x0_bounds, c.n_modes, c.n_grid) for p in self.group_params]
        self.tables = [build_table(*k) for k in self._keys]
        lo, hi = c.x0_bounds
        self.actuator = Actuator(lo, hi, c.actuator_speed, c.actuator_accel, c.h)
        self.transport_speed = self.actuator.mean_speed_bound if c.options.moving_support else None
        """The speed the moving-support option's step is tabulated up to (m/s), None without it."""
        self.steppers = [stepper(*k, c.h, c.options, self.transport_speed) for k in self._keys]
        self.nominal_steppers: tuple[TabulatedStepper, ...] = tuple(self.steppers)
        """The nominal plant's stepper of each payload (what a controller's model is)."""
        # mixed payloads step as one gather on the steppers stacked (not with the options whose
        # matrices are rebuilt per beam, nor for one beam, which has its own path)
        self.stack: StackedStepper | None = None
        """The steppers stacked, which the array path steps every beam on at once (None: group by
        group); with ``randomize`` its slots are the plant groups, filled as they appear."""
        self.randomization: Randomization | None = c.randomize or None
        """The per-episode plant parameters' ranges (``randomize``), None for the nominal plant."""
        self.group_nominal_payload = self._payload_masses  # the nominal payload of each group, kg
        self.group_payload = self._payload_masses  # the true payload of each group, kg
        self.group_ei: NDArray[np.float64] | None = None  # with randomize: each group's EI scale
        self.group_damping: NDArray[np.float64] | None = None  # and its damping ratio
        stackable = (
            n > 1
            and not c.options.centrifugal
            and not (c.options.moving_mass and c.options.moving_mass_step != "perturbation")
        )
        if self.randomization is not None:
            self._plant_groups(self.randomization)
            if stackable:  # slots for every plant, filled as the plants appear (ensure_group)
                key = (tuple(self._keys), c.h, c.options, self.transport_speed, self.randomization)
                self.stack = plant_stack(key, self._plant_family, self.nominal_steppers[0])
        elif stackable and len(self.steppers) > 1:
            self.stack = stacked(tuple(self.steppers))
        self.table = self.nominal_steppers[0].table  # every table shares the grid
        self.nodes = self.nominal_steppers[0].nodes
        self.n_nodes = self.nodes.size
        # what the options need of the loads and the actuator
        self.need_theta_dot = c.options.centrifugal or c.options.coriolis
        self.need_x0_dot = c.options.coriolis or c.options.moving_mass or c.options.moving_support
        self.transport = c.options.moving_support  # the moving support's step: no projections
        self.need_x0_ddot = c.options.moving_mass
        self.coriolis = c.options.coriolis
        self.objective = c.objective
        self.grid = Grid(float(self.table.x0[0]), 1.0 / self.table.spacing, self.table.x0.size - 1)
        self.refs = References.of(c, self.payloads)
        self.scaling = ObservationScaling.build(c, self.refs)
        """The state observation's scale, offset and bounds (:mod:`.observation`)."""
        self.state_observation_size = len(STATE_ENTRIES) + len(c.extra_observation_names())
        self.inv_range = 1.0 / self.refs.range  # the effort's scale
        self.inv_y_ref = 1.0 / c.y_ref
        # ---- state (the fields of BatchState)
        nm = c.n_modes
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
        # a chunk's loads are evaluated at its ks p + 1 distinct node times (loads.fill_chunk):
        # node j of substep k is time k p + j, the end of control step k the time (k + 1) ns p
        p = self.n_nodes - 1
        self.node_index = np.arange(ks)[:, None] * p + np.arange(p + 1)[None, :]
        self.step_end_index = np.arange(1, cs + 1) * (c.n_substeps * p)
        self.chunk = np.zeros(n, dtype=np.int64)  # which chunk the load arrays hold
        self.accel_nodes = np.zeros((n, ks, self.n_nodes))
        self.theta_ddot_nodes = np.zeros((n, ks, self.n_nodes))
        self.theta_dot_nodes = np.zeros((n, ks, self.n_nodes)) if self.need_theta_dot else None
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
        self.all_beams = np.arange(n)
        self.state_array_names: tuple[str, ...] = ENGINE_ARRAYS
        """The names of the per-beam arrays :meth:`get_state` copies."""
        self.sensed = self.command_queue = self.sensor_noise_table = None  # the loop's, if there is one
        self.encoder_prev = self.command_history = None
        self.loop: ControlLoop | None = None
        """The sensors and latency of the -v1 loop (:mod:`.loop`), None if the config has none."""
        if c.sensors or c.observation_delay or c.action_delay:
            self.loop = ControlLoop(self, sense=sense)
            self.state_array_names = ENGINE_ARRAYS + LOOP_ARRAYS
        self.scalar: ScalarPath | None = ScalarPath(self) if n == 1 and fast else None
        """A batch of one's fast path (None for N > 1): :meth:`step`, :meth:`reward`,
        :meth:`observation` and the outputs on Python floats (:class:`~.scalar_path.ScalarPath`)."""
        self._scalar_reward = self.scalar is not None and c.objective != "beam"
        self._scalar_observation = self.scalar is not None and not (
            c.observe_modes or c.observe_vibration or c.preview or self.loop is not None
        )

    # ------------------------------------------------------------------ episodes (:mod:`.episodes`)
    def draw_x0(self, rng: np.random.Generator, episode: Episode) -> float:
        """The start of the support or block, m: the scenario's ``x0_init``, or drawn from ``rng``."""
        return episodes.draw_x0(self, rng, episode)

    def check_x0(self, x0: Any) -> float:
        """Check a reset option x0 (m): it as a float; ``ValueError`` if it is not a number inside
        ``x0_bounds`` (:func:`~.episodes.check_x0`)."""
        return episodes.check_x0(self, x0)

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
        """Start beam i on a given episode at x0 (m), at rest as the scenario says
        (:func:`~.episodes.start_episode`): what :meth:`reset_beam` does after its draws; a model of
        the plant (an observer's, a planner's) starts on the episode it is told this way. ``rng``
        is where the sensor noise's seed is drawn from (needed with noisy sensors)."""
        episodes.start_episode(self, i, ep, x0, rng)

    def finish_reset(self) -> None:
        """Regroup the beams by payload after the resets of a step."""
        self._regroup()

    def payload_events(self, active: NDArray[np.bool_] | None) -> None:
        """Change the payload of every (active) beam whose next event is now (pick and release;
        :func:`~.episodes.payload_events`). Part of :meth:`step`."""
        episodes.payload_events(self, active)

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
        return self.refs.low + 0.5 * (a + 1.0) * self.refs.range

    def grid_index(self, x0: NDArray[np.float64]) -> NDArray[np.int64]:
        """Nearest grid point of positions inside ``x0_bounds`` (ties round up), the shape of ``x0``
        (:meth:`~.actuator.Grid.index`)."""
        return self.grid.index(x0)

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
        self.payload_events(active)
        steps = self.steps
        s0 = int(steps[0])
        uniform = active is None and bool((steps == s0).all())  # all at one step
        if uniform:
            k = s0 % cs
            if k == 0 and s0 and (self.chunk != s0 // cs).any():
                for i in np.flatnonzero(self.chunk != s0 // cs):
                    loads.fill_chunk(self, int(i), s0 // cs)
        else:
            offset = steps % cs
            stale = steps // cs != self.chunk
            if active is not None:
                stale &= active
            for i in np.flatnonzero(stale):
                loads.fill_chunk(self, int(i), int(steps[i] // cs))
        # (stepper, beams, row offsets): one entry per payload group, or one for all on the stack
        groups: list[tuple[TabulatedStepper, NDArray[np.int64], NDArray[np.int64] | int]]
        if self.stack is not None:
            sel_all = self.all_beams if active is None else np.flatnonzero(active)
            groups = [(self.stack, sel_all, self.stack.row_offset[self.group[sel_all]])]
        elif active is None:
            groups = [(self.steppers[g], sel, 0) for g, sel in self._groups]
        else:
            groups = [(self.steppers[g], sel[active[sel]], 0) for g, sel in self._groups]
            groups = [e for e in groups if e[1].size]
        self.x0_command = command if active is None else np.where(active, command, self.x0_command)
        x, v, targets, x0_dot_sub, x0_ddot_sub, offsets = self.actuator.path(
            self.x0, self.x0_dot, command, ns, self.grid, self.need_x0_dot, self.need_x0_ddot, self.transport
        )
        whole = active is None and len(groups) == 1
        need_thd = self.need_theta_dot
        for st, sel, rows in groups:
            if whole:
                q, qdot, idx, tg = self.q, self.qdot, self.idx + rows, targets + rows
                xd = x0_dot_sub
                xdd = x0_ddot_sub
                off = offsets
            else:
                q, qdot, idx, tg = self.q[sel], self.qdot[sel], self.idx[sel] + rows, targets[:, sel] + rows
                xd = None if x0_dot_sub is None else x0_dot_sub[:, sel]
                xdd = None if x0_ddot_sub is None else x0_ddot_sub[:, sel]
                off = None if offsets is None else offsets[:, sel]
            proj = None
            for j in range(ns):
                tgt = tg[j]
                if self.transport:  # the step at the substep's midpoint carries the move
                    idx = tgt
                elif (idx != tgt).any():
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
                    x0_offset=None if off is None else off[j],
                )
            if self.transport:  # the modes follow the support: the state is in those at its end
                idx = self.grid.index(x if whole else x[sel]) + rows
            # the loads at the step's end: the last node of the last substep
            accel_end, theta_ddot_end = acc[:, -1].copy(), thdd[:, -1].copy()
            if whole:
                self.q, self.qdot, self.idx = q, qdot, idx - rows
                self.projection_energy = np.zeros(self.n) if proj is None else proj
                self.accel, self.theta_ddot = accel_end, theta_ddot_end
                if self.coriolis:
                    self.coriolis_load = 2.0 * thd[:, -1] * xd[ns - 1]
                self.step_outputs(st, None, idx, q, qdot)
            else:
                self.q[sel], self.qdot[sel], self.idx[sel] = q, qdot, idx - rows
                self.projection_energy[sel] = 0.0 if proj is None else proj
                self.accel[sel], self.theta_ddot[sel] = accel_end, theta_ddot_end
                if self.coriolis:
                    self.coriolis_load[sel] = 2.0 * thd[:, -1] * xd[ns - 1]
                self.step_outputs(st, sel, idx, q, qdot)
        arm = self.end_arm[:, k].copy() if uniform else self.end_arm[np.arange(self.n), offset]
        d = (x - self.x0) * self.inv_range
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

    def step_outputs(
        self, st: TabulatedStepper, sel: NDArray[np.int64] | None, idx: NDArray, q: NDArray, qdot: NDArray
    ) -> None:
        """Set the tip deflection, tip velocity, quasi-static tip deflection and energy of beams sel
        (None: all) from their state on st (the loads of the step's end already set). Part of :meth:`step`."""
        cor = self.coriolis_load if self.coriolis else None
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

    # ------------------------------------------------------------------ outputs (:mod:`.outputs`)
    def reward(self) -> NDArray[np.float64]:
        """The reward of the step just taken, shape (N,) (:func:`~.outputs.reward`)."""
        if self._scalar_reward:
            return self.scalar.reward()  # type: ignore[union-attr]
        return outputs.reward(self)

    def objective_value(self) -> NDArray[np.float64]:
        """The objective F at the current time, without the effort term, shape (N,)
        (:func:`~.outputs.objective_value`)."""
        return outputs.objective_value(self)

    def beam_integral(self) -> NDArray[np.float64]:
        """Eq 69's integrand ``int_0^l y(x)^2 dx`` at the current time, m^3, shape (N,)."""
        return outputs.beam_integral(self)

    def observation(self) -> NDArray[np.float32]:
        """The observations at the current time.

        Returns
        -------
        ndarray of float32, shape (N, d)
            The scaled and clipped entries of :data:`~.observation.STATE_ENTRIES`, then the
            optional ones (:meth:`~beam_env.envs.config.BeamConfig.extra_observation_names`); with
            sensors or latency the loop's (:mod:`.loop`). The env docstrings have the table.
        """
        if self._scalar_observation:
            return self.scalar.observation()  # type: ignore[union-attr]
        if self.loop is not None and self.loop.observes:
            return self.loop.observation()
        return self.scaling.apply(raw_observation(self))

    def times(self) -> NDArray[np.float64]:
        """The beams' times, s, shape (N,)."""
        return self.steps * self.cfg.dt

    def truncated(self) -> NDArray[np.bool_]:
        """Whether each beam's episode has reached its horizon, shape (N,)."""
        return self.steps >= self.cfg.n_steps

    def info_arrays(self) -> dict[str, NDArray]:
        """The info of every beam: the keys of :meth:`info`, arrays of shape (N,)."""
        return outputs.info_arrays(self)

    def info(self, i: int) -> dict[str, float]:
        """The info of beam ``i`` (:func:`~.outputs.info`)."""
        return outputs.info(self, i)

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

    # ------------------------------------------------------------------ state (:mod:`.state`)
    def get_state(self, rows: Any = None) -> BatchState:
        """The batch's state: a copy of every per-beam array (a batch of one shares its read-only
        load arrays), the episodes and the config the state belongs to.

        Parameters
        ----------
        rows : array_like of int, optional
            Only these beams, in this order (what a batch of ``len(rows)`` takes with
            :meth:`set_state`); only their rows are copied. Default: every beam.
        """
        arrays: dict[str, Any] = {}
        if rows is not None:
            rows = np.asarray(rows, dtype=np.int64)
        for name in self.state_array_names:
            value = getattr(self, name)
            if isinstance(value, np.ndarray):
                if rows is not None:
                    value = value[rows]  # a copy of those rows
                elif value.flags.writeable:
                    value = value.copy()
            arrays[name] = value
        episodes = tuple(self.episodes) if rows is None else tuple(self.episodes[int(i)] for i in rows)
        return BatchState(**arrays, episodes=episodes, config=self.cfg)

    def check_state(self, state: Any, where: str = "state") -> None:
        """Check that a state fits this batch, nothing changed (:func:`~.state.check_state`).

        Raises
        ------
        ValueError
            Naming the field of ``state`` that does not fit.
        """
        check_state(self, state, where)

    def set_state(self, state: Any) -> None:
        """Restore a state from :meth:`get_state` (or a mapping of its fields).

        Raises
        ------
        ValueError
            Naming the field that does not fit (:meth:`check_state`); nothing is changed then.
        """
        self.check_state(state)
        self.restore(state)

    def restore(self, state: Any) -> None:
        """:meth:`set_state` of a state :meth:`check_state` has accepted (no check)."""
        for name in self.state_array_names:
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
