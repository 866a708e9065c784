"""``oracle-lqr``: a gain-scheduled LQR on the exact modal model that steers the block's Coriolis load.

The vibration tier's planner ``oracle-mpc`` wins by dithering the block while the arm turns: the
block's Coriolis load ``2 m_b theta_dot x0_dot`` is a transverse force on the beam that the actuator
switches every step (``benchmarks/results/tier_agents/README.md``). For a block held near one place,
that force is the only input the controller has, and the beam is linear in it. So the problem is a
linear-quadratic one with a time-varying input matrix, solved here every control step:

* the model: the env's own exact substep for the block at its current grid point (Eqs 90-93;
  :meth:`beam_env.physics.table.TabulatedStepper.advance_one`),
  ``z_{j+1} = A z_j + d_j + b_j u_j`` with ``z = [q, qdot]`` the modal state, ``d_j`` the arm's loads
  in step j (its acceleration and angular acceleration at the substep's nodes), ``b_j`` the Coriolis
  column times ``theta_dot`` at the nodes and ``u_j`` the block's speed x0_dot (m/s). The grid move a
  dither makes and the moving-mass terms are left out of the model (not of the env);
* the cost: ``sum_j (y_vib(z_{j+1}) / y_ref)^2 + rho u_j^2`` over the next ``horizon`` steps, with
  ``y_vib`` the tip's deviation from its quasi-static equilibrium, which the tier scores
  (:data:`beam_env.envs.config.OBJECTIVES`);
* the solution: the backward Riccati recursion with its affine term (the arm's loads are known), the
  first step's ``u`` applied (receding horizon), plus a proportional pull ``gain (park - x0)`` toward
  a parking position, clipped to the actuator's speed.

It knows the episode: the arm's motion over the horizon (what ``preview`` observes, at every
substep node) and the exact modal state (what ``observe_modes`` observes). Like ``oracle-mpc`` it is
a reference for what feedback can do, not an agent that acts on observations; unlike it, one step
costs an 80-step Riccati pass instead of hundreds of simulated rollouts (3 ms on one core).

Only model 2 with the Coriolis option and one substep per control step (the tier's
``SlidingMassVibration-v0`` and ``-v1``) has the input it steers. On -v1 the drive's acceleration
is bounded: with ``rho_change`` (:func:`lqr_speeds_smooth`) the block's speed is a state of the LQ
problem and its change the input, so the speeds it asks for are ones the drive can follow.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from beam_agents.base import Policy, action_units
from beam_agents.checks import nonnegative_number, positive_int, positive_number
from beam_env._deprecation import moved_names

__all__ = [
    "RHO_CHANGE", "LQROracle", "LQRBatch", "episode_loads", "lqr_speeds", "lqr_speeds_smooth",
    "resolve_rho_change",
]  # fmt: skip

RHO_CHANGE = 0.01
"""``rho_change`` where the drive's acceleration is bounded (picked on the -v1 validation seeds,
``benchmarks/tier_v1_teachers.py``)."""


def resolve_rho_change(rho_change: float | None, config: Any) -> float:
    """``rho_change`` as given, or for None its default for ``config``'s drive (0 without an
    acceleration limit, else :data:`RHO_CHANGE`)."""
    if rho_change is not None:
        return float(rho_change)
    return 0.0 if math.isinf(config.actuator_accel) else RHO_CHANGE


def episode_loads(
    batch: Any, episode: Any, group: int, n_steps: int
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The arm's loads at the substep nodes of every control step of one episode.

    Parameters
    ----------
    batch : beam_env.envs.base.BeamBatch
        A batch of the env's config (its steppers give the nodes, its config gravity and dt).
    episode : beam_env.envs.episode_draw.Episode
        The episode's draw (its ``arm``).
    group : int
        The episode's payload group (whose stepper is used).
    n_steps : int
        Control steps.

    Returns
    -------
    accel, theta_ddot, theta_dot : ndarray, shape (n_steps, p + 1)
        The transverse base acceleration with gravity (m/s^2), the angular acceleration (rad/s^2)
        and rate (rad/s) at ``(k + node) dt``, as the env's own step samples them.
    """
    nodes = batch.steppers[group].nodes
    times = (np.arange(n_steps)[:, None] + nodes[None, :]) * batch.cfg.dt
    s = episode.arm.state(times.ravel())
    accel = batch.cfg.params.gravity * np.cos(s.theta) + s.a_B_t
    return accel.reshape(times.shape), s.theta_ddot.reshape(times.shape), s.theta_dot.reshape(times.shape)


def _lq_model(
    m: NDArray[np.float64], tip: NDArray[np.float64], gamma: NDArray[np.float64], omega: NDArray[np.float64],
    n2: int, pn: int, y_ref: float,
) -> tuple[NDArray[np.float64], ...]:  # fmt: skip
    """The LQ problem's model of :func:`lqr_speeds` and :func:`lqr_speeds_smooth`: the substep
    matrix's blocks A, B (the arm's loads) and B_c (the Coriolis column), the output row c over
    ``[q, qdot]`` and the quasi-static output per unit load, ``y_vib = c z + e_coef . loads``."""
    a = m[:, :, :n2]
    b_load = m[:, :, n2 : n2 + 2 * pn]
    b_cor = m[:, :, n2 + 2 * pn :]
    c = np.zeros((m.shape[0], n2))
    c[:, : n2 // 2] = tip / y_ref  # y_vib = tip . (q - q_qs): the kept modes' part
    e_coef = np.einsum("nk,nkc->nc", tip, gamma / (omega**2)[:, :, None]) / y_ref  # tip . q_qs per load
    return a, b_load, b_cor, c, e_coef


def _lq_step(
    b_load: NDArray[np.float64], b_cor: NDArray[np.float64], e_coef: NDArray[np.float64],
    accel: NDArray[np.float64], theta_ddot: NDArray[np.float64], theta_dot: NDArray[np.float64], j: int,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:  # fmt: skip
    """Step j's load term d (the arm's loads through B), Coriolis input column b and output offset e."""
    d = (b_load @ np.concatenate([accel[:, j], theta_ddot[:, j]], axis=1)[:, :, None])[:, :, 0]
    b = (b_cor @ theta_dot[:, j][:, :, None])[:, :, 0]
    e = e_coef[:, 0] * accel[:, j, -1] + e_coef[:, 1] * theta_ddot[:, j, -1]
    return d, b, e


def lqr_speeds(
    m: NDArray[np.float64],
    tip: NDArray[np.float64],
    gamma: NDArray[np.float64],
    omega: NDArray[np.float64],
    z: NDArray[np.float64],
    accel: NDArray[np.float64],
    theta_ddot: NDArray[np.float64],
    theta_dot: NDArray[np.float64],
    rho: float,
    y_ref: float,
) -> NDArray[np.float64]:
    """The first-step block speeds of the finite-horizon LQ problems of N beams (see the module).

    Parameters
    ----------
    m : ndarray, shape (N, 2n, 2n + 3 (p + 1))
        Each beam's substep matrix ``[A | B | 2 B_c]`` at its grid point (the stepper's ``_m``).
    tip, gamma, omega : ndarray, shapes (N, n), (N, n, 2), (N, n)
        The modes' tip values, load participations and frequencies there.
    z : ndarray, shape (N, 2n)
        The modal states ``[q, qdot]`` now.
    accel, theta_ddot, theta_dot : ndarray, shape (N, H, p + 1)
        The loads of the next H steps (:func:`episode_loads`).
    rho : float
        Weight of ``u^2`` (u in m/s) against ``(y_vib / y_ref)^2``.
    y_ref : float
        The tier's deflection scale, m.

    Returns
    -------
    ndarray, shape (N,)
        The unconstrained optimal speed of the first step, m/s.
    """
    n2 = z.shape[1]
    a, b_load, b_cor, c, e_coef = _lq_model(m, tip, gamma, omega, n2, accel.shape[2], y_ref)
    at = np.swapaxes(a, 1, 2)
    cc = c[:, :, None] * c[:, None, :]
    p_mat = np.zeros((z.shape[0], n2, n2))
    p_vec = np.zeros_like(z)
    for j in range(accel.shape[1] - 1, -1, -1):
        d, b, e = _lq_step(b_load, b_cor, e_coef, accel, theta_ddot, theta_dot, j)
        p1 = p_mat + cc  # the value of z_{j+1} with its own stage cost
        v1 = p_vec + c * e[:, None]
        g = (p1 @ b[:, :, None])[:, :, 0]
        s = rho + (b * g).sum(axis=1)
        bv = (b * v1).sum(axis=1)
        if j == 0:
            y = (a @ z[:, :, None])[:, :, 0] + d
            return -((g * y).sum(axis=1) + bv) / s
        q_mat = p1 - g[:, :, None] * (g / s[:, None])[:, None, :]
        v = v1 - g * (bv / s)[:, None]
        p_mat = at @ (q_mat @ a)
        p_vec = (at @ ((q_mat @ d[:, :, None])[:, :, 0] + v)[:, :, None])[:, :, 0]
    raise ValueError("the horizon must hold at least one step")


def lqr_speeds_smooth(
    m: NDArray[np.float64],
    tip: NDArray[np.float64],
    gamma: NDArray[np.float64],
    omega: NDArray[np.float64],
    z: NDArray[np.float64],
    u_prev: NDArray[np.float64],
    accel: NDArray[np.float64],
    theta_ddot: NDArray[np.float64],
    theta_dot: NDArray[np.float64],
    rho: float,
    rho_change: float,
    y_ref: float,
) -> NDArray[np.float64]:
    """:func:`lqr_speeds` for a drive of bounded acceleration: the speed is a state, its change the input.

    The state is ``w = [q, qdot, u_prev]`` (the block's speed of the step before) and the input the
    speed's change ``delta``: ``u_j = u_{j-1} + delta_j``, ``z_{j+1} = A z_j + d_j + b_j u_j``. The
    cost adds ``rho_change delta_j^2`` (m/s per step) to :func:`lqr_speeds`'s, so the optimal speeds
    change smoothly, as a drive of finite acceleration can follow. The backward recursion is the
    LQ problem's with the cross term of ``rho (u_{j-1} + delta_j)^2``.

    Parameters
    ----------
    m, tip, gamma, omega, z, accel, theta_ddot, theta_dot, rho, y_ref
        As :func:`lqr_speeds`'s.
    u_prev : ndarray, shape (N,)
        The blocks' speeds now, m/s.
    rho_change : float
        Weight of the squared speed change per step, (m/s)^-2, > 0.

    Returns
    -------
    ndarray, shape (N,)
        The unconstrained optimal speed of the first step, m/s.
    """
    nb, n2 = z.shape
    w_dim = n2 + 1
    a, b_load, b_cor, c_z, e_coef = _lq_model(m, tip, gamma, omega, n2, accel.shape[2], y_ref)
    c = np.zeros((nb, w_dim))
    c[:, :n2] = c_z  # the speed does not enter the output
    cc = c[:, :, None] * c[:, None, :]
    p_mat = np.zeros((nb, w_dim, w_dim))
    p_vec = np.zeros((nb, w_dim))
    a_bar = np.zeros((nb, w_dim, w_dim))
    a_bar[:, :n2, :n2] = a
    a_bar[:, n2, n2] = 1.0
    b_bar = np.zeros((nb, w_dim))
    b_bar[:, n2] = 1.0
    d_bar = np.zeros((nb, w_dim))
    sel = np.zeros(w_dim)
    sel[n2] = 1.0
    w = np.concatenate([z, u_prev[:, None]], axis=1)
    for j in range(accel.shape[1] - 1, -1, -1):
        d_bar[:, :n2], b, e = _lq_step(b_load, b_cor, e_coef, accel, theta_ddot, theta_dot, j)
        a_bar[:, :n2, n2] = b
        b_bar[:, :n2] = b
        p1 = p_mat + cc
        v1 = p_vec + c * e[:, None]
        g = (p1 @ b_bar[:, :, None])[:, :, 0]
        s = (b_bar * g).sum(axis=1) + rho + rho_change
        k = (np.swapaxes(a_bar, 1, 2) @ g[:, :, None])[:, :, 0] + rho * sel
        kappa = (g * d_bar).sum(axis=1) + (b_bar * v1).sum(axis=1)
        if j == 0:
            delta = -((k * w).sum(axis=1) + kappa) / s
            return u_prev + delta
        at = np.swapaxes(a_bar, 1, 2)
        p_mat = (
            at @ p1 @ a_bar
            + rho * sel[None, :, None] * sel[None, None, :]
            - k[:, :, None] * (k / s[:, None])[:, None, :]
        )
        p_vec = (at @ ((p1 @ d_bar[:, :, None])[:, :, 0] + v1)[:, :, None])[:, :, 0] - k * (kappa / s)[
            :, None
        ]
    raise ValueError("the horizon must hold at least one step")


def _check_config(cfg: Any) -> None:
    if cfg.kind != "mass" or not cfg.options.coriolis:
        raise ValueError(
            "oracle-lqr steers the block's Coriolis load: it needs model 2 with options.coriolis "
            f"(beam_env/SlidingMassVibration-v0), got kind={cfg.kind!r}, coriolis={cfg.options.coriolis}"
        )
    if cfg.n_substeps != 1:
        raise ValueError(f"oracle-lqr models one substep per control step, got n_substeps={cfg.n_substeps}")


class LQRBatch:
    """The controller of :class:`LQROracle` for N beams stepped in lockstep (a native vector env's).

    It reads the beams' states as ``get_state()["batch"]`` gives them (of a single env or of a vector
    env made with ``gym.make_vec``): the modal states, grid points, payload groups, steps and episodes.

    Parameters
    ----------
    config : beam_env.envs.config.BeamConfig
        The env's config (model 2 with the Coriolis option, one substep per step).
    rho, horizon, park, gain
        As :class:`LQROracle`'s; ``park`` may also be an array, one parking command per beam (a
        teacher that knows each episode's best constant: ``imitate_park`` of DAgger).
    rho_change : float, optional
        As :class:`LQROracle`'s, resolved (0: the speed is the input, :func:`lqr_speeds`).

    Raises
    ------
    ValueError
        A config without the input it steers.
    """

    def __init__(
        self, config: Any, rho: float, horizon: int, park: float, gain: float, rho_change: float = 0.0
    ) -> None:
        _check_config(config)
        from beam_env.envs.engine import BeamBatch

        self.cfg = config
        self.rho, self.horizon, self.park, self.gain = rho, horizon, park, gain
        self.rho_change = float(rho_change)
        self._model = BeamBatch(config, 1)  # its steppers and tables, one per payload
        lo, hi = config.x0_bounds
        self.step_travel = 2.0 * config.actuator_speed * config.dt / (hi - lo)
        """Full-speed travel in one control step, action units."""
        self._loads: tuple[NDArray[np.float64], ...] = ()

    def position(self, state: dict[str, Any]) -> NDArray[np.float64]:
        """The blocks' achieved positions in action units, shape (N,)."""
        return action_units(state["x0"], self.cfg.x0_bounds)

    def start(self, state: dict[str, Any]) -> None:
        """Read new episodes (all beams just reset): their arm loads and the blocks' starts."""
        n = self.cfg.n_steps
        beams = list(zip(state["episodes"], state["group"], strict=True))
        for _, g in beams:  # a randomized episode's true plant (the oracle knows it)
            self._model.ensure_group(int(g))
        loads = [episode_loads(self._model, ep, int(g), n) for ep, g in beams]
        self._loads = tuple(np.stack([x[j] for x in loads]) for j in range(3))
        self._start = self.position(state)

    def speeds(self, state: dict[str, Any]) -> NDArray[np.float64]:
        """The speeds the controller asks for (m/s, shape (N,)): the LQ problem's first speed plus the
        pull toward ``park``, before the actuator's limit."""
        if not self._loads:
            raise ValueError("oracle-lqr needs the episode: call start(state) after reset")
        k = int(state["steps"][0])
        if not (np.asarray(state["steps"]) == k).all():
            raise ValueError("oracle-lqr steps its beams in lockstep: every beam must be at the same step")
        groups, idx = np.asarray(state["group"]), np.asarray(state["idx"])
        n_steps = self.cfg.n_steps
        x = self.position(state)
        reach = self.step_travel * (k + 1)
        target = self._start + np.clip(self.park - self._start, -reach, reach)
        pull = self.gain * (target - x) / self.step_travel * self.cfg.actuator_speed
        if k >= n_steps:
            return pull
        stop = min(n_steps, k + self.horizon)
        tables, steppers = self._model.tables, self._model.steppers
        at = list(zip(groups, idx, strict=True))
        m = np.stack([steppers[g]._m[i] for g, i in at])
        tip = np.stack([tables[g].tip[i] for g, i in at])
        gamma = np.stack([tables[g].gamma[i] for g, i in at])
        omega = np.stack([tables[g].omega[i] for g, i in at])
        z = np.concatenate([state["q"], state["qdot"]], axis=1)
        acc, thdd, thd = (x_[:, k:stop] for x_ in self._loads)
        if self.rho_change > 0.0:
            u_prev = np.asarray(state["x0_dot"], dtype=np.float64)
            return pull + lqr_speeds_smooth(
                m, tip, gamma, omega, z, u_prev, acc, thdd, thd, self.rho, self.rho_change, self.cfg.y_ref
            )  # fmt: skip
        return lqr_speeds(m, tip, gamma, omega, z, acc, thdd, thd, self.rho, self.cfg.y_ref) + pull

    def commands(
        self, state: dict[str, Any], speeds: NDArray[np.float64] | None = None
    ) -> NDArray[np.float64]:
        """The actions (shape (N,)): :meth:`speeds` (or ``speeds``, computed for this state) within the
        actuator's speed, as commands."""
        speed = self.cfg.actuator_speed
        u = np.clip(self.speeds(state) if speeds is None else speeds, -speed, speed)
        return np.clip(self.position(state) + u / speed * self.step_travel, -1.0, 1.0)


class LQROracle(Policy):
    """``oracle-lqr``: the block's speed from a receding-horizon LQR on the exact modal model.

    Parameters
    ----------
    rho : float
        Weight of the squared block speed (m/s) against the squared scaled vibration (> 0).
    horizon : int
        Control steps the LQ problem looks ahead (>= 1).
    park : float
        Where the block is pulled to, in action units ([-1, 1]); the default 0 is mid-beam
        (x0 = 0.5 m).
    gain : float
        The pull toward ``park``, as the fraction of the distance closed per step (>= 0). The block
        first travels to ``park`` at most at full speed along a straight path.
    rho_change : float or None
        Weight of the squared change of the block's speed per step ((m/s)^-2; :func:`lqr_speeds_smooth`),
        for a drive of bounded acceleration; 0: the speed is the input (:func:`lqr_speeds`). None (the
        default): 0 where the env's drive has no acceleration limit (-v0), else
        :data:`RHO_CHANGE` (-v1's 100 m/s^2 drive).

    The defaults were picked on the tier's validation seeds 20000-20019 from a small grid
    (``python benchmarks/tier_lqr.py``; ``benchmarks/results/tier_agents/README.md``).

    Raises
    ------
    ValueError
        A parameter out of range; at :meth:`reset`, an env without the block's Coriolis load.
    """

    name = "oracle-lqr"
    needs_env = True

    def __init__(
        self, rho: float = 0.01, horizon: int = 80, park: float = 0.0, gain: float = 0.3,
        rho_change: float | None = None,
    ) -> None:  # fmt: skip
        positive_number("rho", rho)
        self.rho_change = nonnegative_number("rho_change", rho_change, or_none=True)
        positive_int("horizon", horizon)
        if isinstance(park, bool) or not (isinstance(park, (int, float)) and -1.0 <= park <= 1.0):
            raise ValueError(f"park must be a number in [-1, 1] (action units), got {park!r}")
        nonnegative_number("gain", gain)
        self.rho, self.horizon, self.park, self.gain = float(rho), int(horizon), float(park), float(gain)
        self._env: Any = None
        self._ctl: LQRBatch | None = None

    def reset(self, env: gym.Env | None = None) -> None:
        """Read the new episode: its arm motion (the loads of every step) and the block's start."""
        inner = self._require_env(env)
        if self._ctl is None or self._ctl.cfg is not inner.config:
            change = resolve_rho_change(self.rho_change, inner.config)
            self._ctl = LQRBatch(inner.config, self.rho, self.horizon, self.park, self.gain, change)
        self._env = inner
        self._ctl.start(inner.get_state()["batch"])

    def predict(
        self,
        observation: NDArray[np.float32],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        """The command for the env's current state (the observation is not needed)."""
        if self._env is None or self._ctl is None:
            raise ValueError("oracle-lqr needs the env: call reset(env) after env.reset()")
        action = self._ctl.commands(self._env.get_state()["batch"])
        return action.astype(np.float32), state

    def __repr__(self) -> str:
        return (
            f"LQROracle(rho={self.rho}, horizon={self.horizon}, park={self.park}, gain={self.gain}, "
            f"rho_change={self.rho_change})"
        )


# the class's name before it matched its command-line name (oracle-lqr); goes in 0.3.0
__getattr__, _ = moved_names(__name__, {"CoriolisLQR": f"{__name__}:LQROracle"})
