"""Exact propagation of modal coordinates over one time step (Eqs 90-93, in modal form).

With x0 held fixed inside a step (the paper's quasistatic procedure), every mode obeys

    q_k'' + 2 zeta omega_k q_k' + omega_k^2 q_k = f_k(t),

with ``f_k = -(gamma_k0 accel(t) + gamma_k1 theta_ddot(t))`` (see ``ModeSet.participation``). Inside
the step the force is the degree-``p`` polynomial through its values at the Chebyshev-Lobatto nodes
``t + h s_j``, ``s_j = (1 - cos(pi j / p)) / 2``; the step is then exact: closed-form homogeneous
solution plus a polynomial particular solution. Loads that are polynomials of degree <= p in a step
are integrated without error; smooth loads with an interpolation error of order
``(h / T_load)^(p+1) / (p+1)!`` (about 1e-11 relative for h = 5 ms, T_load = 50 ms, p = 4).

The coupled variant (:func:`coupled_step`) handles the optional moving-mass terms of model 2, which
couple the modes: ``z' = A z + b(t)`` with a polynomial ``b``, propagated with a matrix exponential.
:func:`transport_step` tabulates the step of model 1 with a moving support, whose modes follow the
support (``q' = u - x0_dot G q``, ``u' = -x0_dot G u - omega^2 q - 2 zeta omega u + f``), as a
polynomial in the support's speed.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from .blas_threads import one_blas_thread

__all__ = [
    "LOBATTO_DEGREE", "TRANSPORT_DEGREE", "TRANSPORT_SUBSTEPS",
    "lobatto_nodes", "oscillator_step", "propagate", "coupled_step", "transport_step",
]  # fmt: skip

LOBATTO_DEGREE = 4


def lobatto_nodes(p: int = LOBATTO_DEGREE) -> NDArray[np.float64]:
    """Chebyshev-Lobatto nodes on [0, 1] (p + 1 of them, both ends included).

    Parameters
    ----------
    p : int
        Degree of the force polynomial: the nodes number ``p + 1``.

    Returns
    -------
    ndarray, shape (p + 1,)
        ``s_j = (1 - cos(pi j / p)) / 2``, increasing from 0 to 1.
    """
    return 0.5 * (1.0 - np.cos(np.pi * np.arange(p + 1) / p))


def _homogeneous(omega: NDArray, zeta: NDArray, h: float) -> NDArray:
    """Transition matrix (..., 2, 2) of the damped oscillator over h (closed form)."""
    omega = np.asarray(omega, dtype=float)
    wd = omega * np.sqrt(1.0 - zeta**2)
    c, s = np.cos(wd * h), np.sin(wd * h)
    r = np.hypot(c, s)  # keep the rotation exactly orthogonal to rounding
    c, s = c / r, s / r
    e = np.exp(-zeta * omega * h)
    zr = zeta * omega / wd
    phi = np.empty(omega.shape + (2, 2))
    phi[..., 0, 0] = e * (c + zr * s)
    phi[..., 0, 1] = e * s / wd
    phi[..., 1, 0] = -e * omega**2 / wd * s
    phi[..., 1, 1] = e * (c - zr * s)
    return phi


def oscillator_step(
    omega: NDArray[np.float64], zeta: float | NDArray[np.float64], h: float, p: int = LOBATTO_DEGREE
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Exact step matrices of ``q'' + 2 zeta omega q' + omega^2 q = f(t)`` over a step h.

    Parameters
    ----------
    omega : ndarray, any shape S
        Natural frequencies, rad/s (> 0).
    zeta : float or ndarray
        Damping ratio, 0 <= zeta < 1.
    h : float
        Step, s (> 0).
    p : int, optional
        Degree of the force polynomial inside the step.

    Returns
    -------
    phi : ndarray, shape S + (2, 2)
    g : ndarray, shape S + (2, p + 1)
        Such that ``[q, v](t + h) = phi @ [q, v](t) + g @ f(t + h s_j)`` with
        s_j = :func:`lobatto_nodes`.

    Raises
    ------
    ValueError
        If ``h <= 0``, ``zeta`` is outside ``[0, 1)`` or an ``omega`` is not > 0.
    """
    if not h > 0:
        raise ValueError(f"h must be > 0, got {h!r}")
    zeta_arr = np.asarray(zeta, dtype=float)
    if not np.all((zeta_arr >= 0.0) & (zeta_arr < 1.0)):
        raise ValueError(f"zeta must satisfy 0 <= zeta < 1, got {zeta!r}")
    omega = np.asarray(omega, dtype=float)
    zeta = np.broadcast_to(zeta_arr, omega.shape)
    if np.any(omega <= 0):
        raise ValueError("omega must be > 0")
    phi = _homogeneous(omega, zeta, h)
    # particular solutions for the monomials s^m (s = tau / h), by back-substitution
    resp = np.empty(omega.shape + (2, p + 1))
    w2 = omega**2
    for m in range(p + 1):
        a = [np.zeros_like(omega) for _ in range(m + 3)]
        for i in range(m, -1, -1):
            rhs = (
                (1.0 if i == m else 0.0)
                - (2 * zeta * omega / h) * (i + 1) * a[i + 1]
                - (i + 2) * (i + 1) * a[i + 2] / h**2
            )
            a[i] = rhs / w2
        q1 = sum(a[i] for i in range(m + 1))
        v1 = sum(i * a[i] for i in range(1, m + 1)) / h
        q0, v0 = a[0], a[1] / h
        resp[..., 0, m] = q1 - (phi[..., 0, 0] * q0 + phi[..., 0, 1] * v0)
        resp[..., 1, m] = v1 - (phi[..., 1, 0] * q0 + phi[..., 1, 1] * v0)
    vander = lobatto_nodes(p)[:, None] ** np.arange(p + 1)[None, :]  # f(s_j) = V c
    g = resp @ np.linalg.inv(vander)
    # For omega h < 1 the back-substitution cancels; use the matrix exponential of the system
    # augmented with the force's Taylor chain (Van Loan), which is accurate there.
    small = omega * h < 1.0
    if np.any(small):
        g[small] = _van_loan_g(omega[small], zeta[small], h, p)
    return phi, g


def _van_loan_g(
    omega: NDArray[np.float64], zeta: NDArray[np.float64], h: float, p: int
) -> NDArray[np.float64]:
    """The force matrices g of k oscillators (shape (k, 2, p + 1)) from the exponentials of their
    systems augmented with the force's Taylor chain, all in one batched ``expm`` (SciPy's batched
    call gives each matrix's exponential bit for bit as its own call does, without k calls' overhead
    and BLAS threads' contention on 5 x 5 matrices)."""
    n = p + 3
    a = np.zeros((omega.size, n, n))
    a[:, 0, 1] = 1.0
    a[:, 1, 0] = -omega * omega
    a[:, 1, 1] = -2.0 * zeta * omega
    a[:, 1, 2] = 1.0
    for j in range(p):
        a[:, 2 + j, 3 + j] = 1.0
    with one_blas_thread():  # threads only spin on 7 x 7 matrices
        e = scipy.linalg.expm(a * h)
    # s^m = (m! / h^m) tau^m / m!: Taylor coefficients of the monomials in s = tau / h
    taylor = np.diag([math.factorial(m) / h**m for m in range(p + 1)])
    vander = lobatto_nodes(p)[:, None] ** np.arange(p + 1)[None, :]
    inv = np.linalg.inv(vander)
    return np.stack([ek[:2, 2:] @ taylor @ inv for ek in e])  # one product per matrix, as before


def propagate(
    q: NDArray[np.float64],
    v: NDArray[np.float64],
    phi: NDArray[np.float64],
    g: NDArray[np.float64],
    force: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """One step of decoupled modes.

    Parameters
    ----------
    q, v : ndarray, shape (..., n)
        Modal displacements and velocities at the start of the step.
    phi, g : ndarray
        The step matrices of :func:`oscillator_step`.
    force : ndarray, shape (..., n, p + 1)
        The modal force at the nodes.

    Returns
    -------
    q, v : ndarray, shape (..., n)
        The state at the end of the step.
    """
    q1 = phi[..., 0, 0] * q + phi[..., 0, 1] * v + np.sum(g[..., 0, :] * force, axis=-1)
    v1 = phi[..., 1, 0] * q + phi[..., 1, 1] * v + np.sum(g[..., 1, :] * force, axis=-1)
    return q1, v1


def coupled_step(
    q: NDArray[np.float64],
    v: NDArray[np.float64],
    stiffness: NDArray[np.float64],
    damping: NDArray[np.float64],
    h: float,
    force: NDArray[np.float64],
    p: int = LOBATTO_DEGREE,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Exact step of ``q'' + C q' + K q = f(t)`` with full (n, n) matrices C and K (K invertible).

    The force polynomial gets a polynomial particular solution, the homogeneous part a matrix
    exponential.

    Parameters
    ----------
    q, v : ndarray, shape (n,)
        Modal displacements and velocities at the start of the step.
    stiffness, damping : ndarray, shape (n, n)
        K and C.
    h : float
        Step, s.
    force : ndarray, shape (n, p + 1)
        The force at the Lobatto nodes of the step.
    p : int, optional
        Degree of the force polynomial.

    Returns
    -------
    q, v : ndarray, shape (n,)
        The state at the end of the step.
    """
    n = q.shape[0]
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -stiffness
    a[n:, n:] = -damping
    vander = lobatto_nodes(p)[:, None] ** np.arange(p + 1)[None, :]
    coef = np.linalg.solve(vander, force.T)  # (p + 1, n): force = sum_m coef[m] s^m
    lu = scipy.linalg.lu_factor(a)
    b = [np.zeros(2 * n) for _ in range(p + 2)]
    for i in range(p, -1, -1):
        c = np.concatenate([np.zeros(n), coef[i]])
        b[i] = scipy.linalg.lu_solve(lu, (i + 1) / h * b[i + 1] - c)
    z0 = np.concatenate([q, v])
    z1 = scipy.linalg.expm(a * h) @ (z0 - b[0]) + sum(b[: p + 1])
    return z1[:n], z1[n:]


TRANSPORT_DEGREE = 4
"""Degree in the support's speed of :func:`transport_step`'s polynomial."""

TRANSPORT_SUBSTEPS = 8
"""Pieces of the step :func:`transport_step` composes, each with its coefficients frozen."""


def _local_fits(values: NDArray[np.float64], half_width: int, degree: int = 4) -> NDArray[np.float64]:
    """Least-squares polynomials of ``values`` (G, ...) around every grid point, in the offset from it.

    Row g's polynomial takes g's value at offset 0 and fits the others of the ``2 half_width + 1``
    grid points around g (the window shifted inward at the ends) by least squares; returns its
    coefficients, shape (G, degree + 1, ...), constant first, the offset in grid cells. Smooth in the
    offset, so that a step's matrix, whose pieces sit at offsets proportional to the speed, is smooth
    in the speed (linear interpolation would put kinks in it), and exact for a held support.
    """
    g_pts = values.shape[0]
    width = 2 * half_width + 1
    if g_pts < width:
        raise ValueError(f"the grid needs at least {width} points for the moving-support step, got {g_pts}")
    start = np.clip(np.arange(g_pts) - half_width, 0, g_pts - width)
    out = np.empty((g_pts, degree + 1) + values.shape[1:])
    flat = values.reshape(g_pts, -1)
    for shift in np.unique(start - np.arange(g_pts)):  # one fit per window position relative to g
        rows = np.flatnonzero(start - np.arange(g_pts) == shift)
        offsets = shift + np.arange(width, dtype=float)
        others = offsets != 0.0
        # (degree, width - 1): the least-squares fit of the other points' differences from g's value
        fit = np.linalg.pinv(offsets[others, None] ** np.arange(1, degree + 1)[None, :])
        window = flat[rows[:, None] + shift + np.arange(width)[None, :]]  # (R, width, F)
        centre = flat[rows]
        coef = np.einsum("pw,rwf->rpf", fit, window[:, others] - centre[:, None])
        out[rows] = np.concatenate([centre[:, None], coef], axis=1).reshape(
            (rows.size, degree + 1) + values.shape[1:]
        )
    return out


def _evaluate(fits: NDArray[np.float64], offset: float) -> NDArray[np.float64]:
    """The polynomials of :func:`_local_fits` at one offset (grid cells), shape (G, ...)."""
    acc = fits[:, -1]
    for p in range(fits.shape[1] - 2, -1, -1):
        acc = fits[:, p] + offset * acc
    return acc


def transport_step(
    omega: NDArray[np.float64],
    zeta: float,
    coupling: NDArray[np.float64],
    gamma: NDArray[np.float64],
    spacing: float,
    h: float,
    max_speed: float,
    degree: int = TRANSPORT_DEGREE,
    n_sub: int = TRANSPORT_SUBSTEPS,
    p: int = LOBATTO_DEGREE,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The step of model 1's modes while the support moves, per grid point, as a polynomial in its speed.

    With the modes following the support (``y = sum_k q_k phi_k(x; x0(t))``, mass-normalized), the
    velocity field's modal coordinates are ``u = q' + x0_dot G q`` with ``G_kj = <phi_k, d phi_j /
    d x0>`` (skew), and Lagrange's equations of the truncated modes are (the modes' own inertia outside
    their span dropped, as the paper's projection drops it)

        q' = u - x0_dot G q,    u' = -x0_dot G u - omega^2 q - 2 zeta omega u + f(t),

    with ``f = -gamma @ [accel, theta_ddot]`` and G, omega, gamma taken where the support is. The
    quasi-static procedure (Eqs 90-93) is a split form of this system: the modes held, then the
    state projected (``P ~ I - dx0 G`` on both q and u) at once.

    Row g is the step of a support that crosses grid point g at the step's middle with constant
    speed ``v``: ``z(t + h) = M_g(v) [q, u, accel(nodes), theta_ddot(nodes)]``. It is the product of
    ``n_sub`` pieces, each exact for its coefficients frozen at its middle (local polynomials of the
    grid's values in the offset from g, so that the step is smooth in v; the support passes 5 mm in a
    5 ms step at 1 m/s, over which G changes by a fifth), under the loads' polynomial (the system
    augmented with the loads' Taylor chains, so the loads run on through the pieces), and is
    tabulated as ``M_g(v) = M_g(0) + sum_m (v / max_speed)^m C_m`` from its values at ``degree``
    Chebyshev speeds in ``[-max_speed, max_speed]``.

    Parameters
    ----------
    omega : ndarray, shape (G, n)
        Natural frequencies at each grid point, rad/s.
    zeta : float
        Damping ratio.
    coupling : ndarray, shape (G, n, n)
        G at each grid point, 1/m.
    gamma : ndarray, shape (G, n, 2)
        Participations of accel and theta_ddot.
    spacing : float
        The grid's spacing, m (> 0).
    h : float
        Step, s (> 0).
    max_speed : float
        The largest support speed the polynomial serves, m/s (> 0).
    degree : int, optional
        Degree of the polynomial in the speed (even, >= 2: its Chebyshev speeds then leave out 0).
    n_sub : int, optional
        Pieces of the step (>= 1).
    p : int, optional
        Degree of the loads' polynomial inside the step.

    Returns
    -------
    base : ndarray, shape (G, 2n, 2n + 2(p + 1))
        M_g(0), by the same matrix exponential (the caller may keep its closed-form step instead).
    coefs : ndarray, shape (G, degree, 2n, 2n + 2(p + 1))
        C_1 .. C_degree.

    Raises
    ------
    ValueError
        If ``spacing``, ``h`` or ``max_speed`` is not a finite number > 0, ``degree`` is not an even
        integer >= 2 or ``n_sub`` not an integer >= 1.
    """
    for name, value in (("spacing", spacing), ("h", h), ("max_speed", max_speed)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    if int(degree) != degree or degree < 2 or degree % 2:
        raise ValueError(f"degree must be an even integer >= 2, got {degree!r}")
    if int(n_sub) != n_sub or n_sub < 1:
        raise ValueError(f"n_sub must be an integer >= 1, got {n_sub!r}")
    omega = np.asarray(omega, dtype=float)
    g_pts, n = omega.shape
    m = p + 1
    width = 2 * n + 2 * m
    eye = np.eye(n)
    # node values -> Taylor chain: f(h s_j) = sum_k c_k s^k (c = inv f), chain_k = c_k k! / h^k
    vander = lobatto_nodes(p)[:, None] ** np.arange(m)[None, :]
    to_chain = np.diag([math.factorial(k) / h**k for k in range(m)]) @ np.linalg.inv(vander)
    # everything in the energy coordinates of grid point g, [omega_g q, u], where the system's
    # matrix has the norm omega h (not omega^2 h)
    scale = np.concatenate([omega, np.ones_like(omega)], axis=1)

    # the coefficients along the path: local polynomials in the offset from each grid point, over a
    # window a little wider than the path at max_speed
    half = max(4, math.ceil(0.5 * max_speed * h / spacing) + 2)
    fit_omega, fit_coupling = _local_fits(omega, half), _local_fits(coupling, half)
    fit_gamma = _local_fits(np.asarray(gamma, dtype=float), half)

    def piece(v: float, offset: float) -> NDArray[np.float64]:
        """The augmented exponentials (G, W, W) of the piece with its middle ``offset`` cells from g."""
        w_ = _evaluate(fit_omega, offset)
        c_ = _evaluate(fit_coupling, offset)
        gam = _evaluate(fit_gamma, offset)
        r = w_ / omega  # this piece's omega in grid point g's energy coordinates
        a = np.zeros((g_pts, width, width))
        a[:, :n, n : 2 * n] = omega[:, :, None] * eye  # (omega_g q)' = omega_g u
        a[:, n : 2 * n, :n] = -(w_ * r)[:, :, None] * eye  # u' = -w^2 q = -(w^2 / omega_g) (omega_g q)
        a[:, n : 2 * n, n : 2 * n] = -2.0 * zeta * w_[:, :, None] * eye
        a[:, n : 2 * n, 2 * n] = -gam[:, :, 0]
        a[:, n : 2 * n, 2 * n + m] = -gam[:, :, 1]
        for j in range(p):
            a[:, 2 * n + j, 2 * n + j + 1] = 1.0
            a[:, 2 * n + m + j, 2 * n + m + j + 1] = 1.0
        a[:, :n, :n] = -v * omega[:, :, None] * c_ / omega[:, None, :]
        a[:, n : 2 * n, n : 2 * n] -= v * c_
        with one_blas_thread():
            return scipy.linalg.expm(a * (h / n_sub))

    def step(v: float) -> NDArray[np.float64]:
        e = None
        for k in range(n_sub):
            ek = piece(v, v * h * ((k + 0.5) / n_sub - 0.5) / spacing)
            e = ek if e is None else ek @ e
        out = np.empty((g_pts, 2 * n, width))
        out[:, :, : 2 * n] = e[:, : 2 * n, : 2 * n] / scale[:, :, None] * scale[:, None, :]  # type: ignore[index]
        out[:, :, 2 * n : 2 * n + m] = e[:, : 2 * n, 2 * n : 2 * n + m] @ to_chain / scale[:, :, None]  # type: ignore[index]
        out[:, :, 2 * n + m :] = e[:, : 2 * n, 2 * n + m :] @ to_chain / scale[:, :, None]  # type: ignore[index]
        return out

    base = step(0.0)
    speeds = np.cos(np.pi * (np.arange(degree) + 0.5) / degree)  # Chebyshev, in units of max_speed
    diffs = np.stack([step(float(s) * max_speed) - base for s in speeds])  # (degree, G, 2n, width)
    inv = np.linalg.inv(speeds[:, None] ** np.arange(1, degree + 1)[None, :])
    coefs = np.einsum("mi,igrc->gmrc", inv, diffs)
    return base, np.ascontiguousarray(coefs)
