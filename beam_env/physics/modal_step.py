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
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from .blas_threads import one_blas_thread

__all__ = ["LOBATTO_DEGREE", "lobatto_nodes", "oscillator_step", "propagate", "coupled_step"]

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
