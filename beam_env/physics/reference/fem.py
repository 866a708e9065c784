"""Independent finite-element reference of both beam models (numpy and scipy only).

This module is a *check* on the exact modal solver: it shares no code with it, only
:class:`~beam_env.physics.params.BeamParams` and the sign conventions of ``docs/conventions.md``.

Discretization
--------------
Hermite cubic Euler-Bernoulli elements (two degrees of freedom per node: deflection ``w`` and
slope ``w'``), clamped at ``x = 0`` (Eqs 17-18, 73-74), the payload ``m_p`` a point mass at ``x = l``
(the tip shear of Eq 21, Eq 76 with ``m_p`` as in the erratum). All element integrals (beam mass,
stiffness, the block, the loads) are evaluated with 6-point Gauss quadrature on every element or
part of an element they cover, which is exact for the polynomial integrands.

* ``kind="support"`` (model 1, Eqs 14-21): the pin ``y(x0) = 0`` (Eq 19) is the linear constraint
  ``n(x0)^T d = 0``, ``n`` holding the shape functions at ``x0``; ``x0`` need not be a node
  (``conforming=False``). Eigenproblems are solved on the constraint null space, static and
  transient problems with a Lagrange multiplier (bordered systems).
* ``kind="mass"`` (model 2, Eqs 71-78): the block ``m_b`` over ``[x0 - delta/2, x0 + delta/2]`` is
  added consistent mass (and added load, Eq 72), integrated exactly over the possibly partial
  elements it covers. ``conforming=True`` puts nodes at the block edges.

Weak form (conventions.md): ``M d'' + C d' + K d = a(t) b_a + theta_ddot(t) b_alpha`` with
``M = int mu N^T N + m_p N(l)^T N(l)``, ``K = int EI N''^T N''``, ``b_a = -int mu N^T - m_p N(l)^T``,
``b_alpha = -int mu x N^T - m_p l N(l)^T``, so positive ``a`` gives a negative deflection.
``C`` is the modal damping matrix ``M Phi diag(2 zeta omega_j) Phi^T M`` (every mode has the damping
ratio ``params.damping_ratio``).

Time integration
----------------
* :meth:`BeamFEM.simulate_fixed` (``x0`` fixed): exact propagation of every FEM mode with the loads
  interpolated by a polynomial of degree ``degree`` (Chebyshev nodes) on sub-steps of at most
  ``max_step``; the convolution of the polynomial with the modal impulse response is integrated in
  closed form (phi-functions). The only error is the load interpolation, ``O(max_step^(degree+1))``.
* :meth:`BeamFEM.simulate_moving`: Newmark average acceleration (trapezoidal rule; optionally
  generalized-alpha with ``rho_inf < 1``), second order in ``dt``, unconditionally stable, all
  matrices at the end of each step. For the moving support the position constraint
  ``n(x0(t_{k+1}))^T d_{k+1} = 0`` is imposed in each step through the bordered system
  ``[K_eff n; n^T 0]``; then the velocity is mass-projected onto the velocity constraint
  ``n^T v + x0_dot n'^T d = 0`` and the acceleration made consistent (index-1 system). The
  projection removes the alternating velocity error of the trapezoidal rule on index-3 constraints.
  The moving block changes ``M(x0(t))`` every step.

Pitfalls: the roundoff floor of the frequencies is ~1e-12 (the stiffness enters as ``K = B^T B``
through an SVD); a conforming block mesh with few elements contains one tiny element (the block,
1 cm) that worsens conditioning; an initial shape violating the pin is made admissible by a
projection (:meth:`BeamFEM.project`), whose ``"mass"`` variant excites every FEM mode.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from ..params import BeamParams

__all__ = [
    "BeamFEM",
    "FixedSimulation",
    "MovingSimulation",
    "build_mesh",
    "hermite_shape_functions",
]

KINDS = ("support", "mass")
_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(6)
ScalarFn = Callable[[float], float]


# ----------------------------------------------------------------------------- helpers
def hermite_shape_functions(xi: np.ndarray, h: np.ndarray | float, deriv: int = 0) -> np.ndarray:
    """Hermite cubic shape functions of an element of length ``h`` and their x-derivatives.

    Parameters
    ----------
    xi : ndarray
        Local coordinates ``(x - x_e) / h`` in ``[0, 1]``.
    h : float or ndarray
        Element lengths (broadcast against ``xi``).
    deriv : {0, 1, 2, 3}
        Order of the derivative with respect to ``x``.

    Returns
    -------
    ndarray, shape ``xi.shape + (4,)``
        Values for the element degrees of freedom ``(w_i, w'_i, w_{i+1}, w'_{i+1})``.
    """
    xi = np.asarray(xi, dtype=float)
    h = np.broadcast_to(np.asarray(h, dtype=float), xi.shape)
    one = np.ones_like(xi)
    if deriv == 0:
        cols = (
            1 - 3 * xi**2 + 2 * xi**3,
            h * (xi - 2 * xi**2 + xi**3),
            3 * xi**2 - 2 * xi**3,
            h * (-(xi**2) + xi**3),
        )
    elif deriv == 1:
        cols = (
            (-6 * xi + 6 * xi**2) / h,
            1 - 4 * xi + 3 * xi**2,
            (6 * xi - 6 * xi**2) / h,
            -2 * xi + 3 * xi**2,
        )
    elif deriv == 2:
        cols = ((-6 + 12 * xi) / h**2, (-4 + 6 * xi) / h, (6 - 12 * xi) / h**2, (-2 + 6 * xi) / h)
    elif deriv == 3:
        cols = (12 * one / h**3, 6 * one / h**2, -12 * one / h**3, 6 * one / h**2)
    else:
        raise ValueError(f"deriv must be 0, 1, 2 or 3, got {deriv!r}")
    return np.stack(cols, axis=-1)


def build_mesh(
    length: float, n_elements: int, breakpoints: tuple[float, ...] | list[float] = ()
) -> np.ndarray:
    """Nodes of a near-uniform mesh of ``[0, length]`` with a node at every breakpoint.

    The breakpoints split the beam into segments; the elements are shared among the segments in
    proportion to their lengths (largest remainder, at least one each) and are uniform inside a
    segment. Breakpoints closer than ``1e-9 * length`` to each other or to an end are merged.

    Parameters
    ----------
    length : float
        Beam length ``l`` (m).
    n_elements : int
        Total number of elements (at least the number of segments).
    breakpoints : sequence of float
        Points in ``[0, length]`` that must be nodes (e.g. ``x0`` or the block edges).

    Returns
    -------
    ndarray, shape (n_elements + 1,)
        Increasing node coordinates, ``nodes[0] = 0`` and ``nodes[-1] = length``.
    """
    n_elements = int(n_elements)
    tol = 1e-9 * length
    pts = [0.0]
    for b in sorted(float(b) for b in breakpoints):
        if not -tol <= b <= length + tol:
            raise ValueError(f"breakpoint {b!r} outside [0, {length!r}]")
        if b - pts[-1] > tol and length - b > tol:
            pts.append(b)
    pts.append(float(length))
    seg = np.diff(pts)
    if n_elements < len(seg):
        raise ValueError(f"n_elements={n_elements} is fewer than the {len(seg)} mesh segments")
    share = seg / length * n_elements
    counts = np.maximum(1, np.floor(share).astype(int))
    while counts.sum() < n_elements:
        counts[np.argmax(share - counts)] += 1
    while counts.sum() > n_elements:
        i = np.argmax(np.where(counts > 1, counts - share, -np.inf))
        counts[i] -= 1
    nodes = [np.linspace(pts[i], pts[i + 1], counts[i] + 1)[:-1] for i in range(len(seg))]
    return np.concatenate([*nodes, [float(length)]])


def _phi_functions(z: np.ndarray, kmax: int) -> np.ndarray:
    """``phi_k(z) = sum_m z^m / (m + k)!`` for ``k = 0..kmax`` (exponential-integrator functions).

    Taylor series for ``|z| < 3``, the stable forward recursion ``phi_{k+1} = (phi_k - 1/k!) / z``
    otherwise. Returns an array of shape ``(kmax + 1,) + z.shape``.
    """
    z = np.asarray(z, dtype=complex)
    out = np.empty((kmax + 1,) + z.shape, dtype=complex)
    small = np.abs(z) < 3.0
    zs = z[small]
    for k in range(kmax + 1):
        term = np.full(zs.shape, 1.0 / math.factorial(k), dtype=complex)
        acc = term.copy()
        for m in range(1, 40):
            term = term * zs / (m + k)
            acc += term
        out[k][small] = acc
    zb = z[~small]
    cur = np.exp(zb)
    out[0][~small] = cur
    for k in range(kmax):
        cur = (cur - 1.0 / math.factorial(k)) / zb
        out[k + 1][~small] = cur
    return out


def _call(fn: Callable | None, t: np.ndarray) -> np.ndarray:
    """Evaluate a scalar function of time (or position) on an array, vectorized when possible."""
    t = np.asarray(t, dtype=float)
    if fn is None:
        return np.zeros(t.shape)
    try:
        val = np.asarray(fn(t), dtype=float)
        if val.shape == t.shape:
            return val
        if val.ndim == 0:
            return np.full(t.shape, float(val))
    except (TypeError, ValueError):
        pass
    return np.array([float(fn(float(ti))) for ti in t.ravel()]).reshape(t.shape)


@dataclass
class FixedSimulation:
    """Result of :meth:`BeamFEM.simulate_fixed`.

    Attributes
    ----------
    t : ndarray (n_t,)
        Times (s), ``t_eval``.
    tip : ndarray (n_t,)
        Tip deflection ``y(l, t)`` (m).
    kinetic, strain : ndarray (n_t,)
        ``0.5 v^T M v`` and ``0.5 d^T K d`` (J).
    d, v : ndarray (n_t, n_dof) or None
        Nodal displacements and velocities (free dofs), if ``return_state``.
    """

    t: np.ndarray
    tip: np.ndarray
    kinetic: np.ndarray
    strain: np.ndarray
    d: np.ndarray | None = None
    v: np.ndarray | None = None


@dataclass
class MovingSimulation:
    """Result of :meth:`BeamFEM.simulate_moving`.

    Attributes
    ----------
    t : ndarray (n_t,)
        Times (s), ``t_eval``.
    tip : ndarray (n_t,)
        Tip deflection ``y(l, t)`` (m).
    kinetic, strain : ndarray (n_t,)
        ``0.5 v^T M(x0) v`` and ``0.5 d^T K d`` (J).
    x0 : ndarray (n_t,)
        Support / block position (m).
    constraint_residual : ndarray (n_t,)
        ``y(x0(t), t)`` of the FEM solution (m); zero for the block model.
    d, v : ndarray (n_t, n_dof) or None
        Nodal displacements and velocities (free dofs), if ``return_state``.
    """

    t: np.ndarray
    tip: np.ndarray
    kinetic: np.ndarray
    strain: np.ndarray
    x0: np.ndarray
    constraint_residual: np.ndarray
    d: np.ndarray | None = None
    v: np.ndarray | None = None


# ----------------------------------------------------------------------------- the model
class BeamFEM:
    """Finite-element model of the beam with a pin support (model 1) or a sliding block (model 2).

    Parameters
    ----------
    params : BeamParams
        Beam, payload and block data (SI).
    kind : {"support", "mass"}
        ``"support"``: pin ``y(x0) = 0`` with ``0 < x0 <= l`` (``x0 = l`` pins the tip node, the
        clamped-pinned beam). ``"mass"``: block centred at ``x0`` with
        ``delta/2 <= x0 <= l - delta/2``; ``block_mass_per_length = 0`` gives the cantilever.
    x0 : float
        Support / block position (m) for the fixed-position methods; ``simulate_moving`` only uses
        the mesh.
    n_elements : int
        Number of elements.
    conforming : bool
        ``True``: mesh with a node at ``x0`` (support) or at both block edges (mass), see
        :func:`build_mesh`. ``False``: uniform mesh, the pin / block edges may fall inside elements.
    nodes : array_like, optional
        Explicit node coordinates (overrides ``n_elements`` and ``conforming``).

    Notes
    -----
    Degrees of freedom: ``(w_1, w'_1, ..., w_N, w'_N)`` of nodes 1..N (node 0 is clamped); the tip
    deflection is dof ``2N - 2``.
    """

    def __init__(
        self,
        params: BeamParams,
        kind: str,
        *,
        x0: float,
        n_elements: int = 40,
        conforming: bool = True,
        nodes: np.ndarray | None = None,
    ) -> None:
        if kind not in KINDS:
            raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
        self.params = params
        self.kind = kind
        self.x0 = float(x0)
        self._check_x0(self.x0)
        l = params.length
        if nodes is None:
            if not conforming:
                breaks: tuple[float, ...] = ()
            elif kind == "support":
                breaks = (self.x0,)
            else:
                half = 0.5 * params.block_length
                breaks = (self.x0 - half, self.x0 + half)
            nodes = build_mesh(l, n_elements, breaks)
        nodes = np.asarray(nodes, dtype=float)
        if nodes.ndim != 1 or nodes.size < 2 or np.any(np.diff(nodes) <= 0):
            raise ValueError("nodes must be a strictly increasing 1-D array")
        if abs(nodes[0]) > 1e-12 * l or abs(nodes[-1] - l) > 1e-12 * l:
            raise ValueError("nodes must start at 0 and end at params.length")
        self.nodes = nodes
        self._nodes_list = nodes.tolist()
        self._h_list = np.diff(nodes).tolist()
        self.n_elements = nodes.size - 1
        self.n_dof = 2 * self.n_elements
        self.tip_dof = self.n_dof - 2
        self._h = np.diff(nodes)
        # beam-only matrices and load vectors (mu = m), payload included
        m, EI, mp = params.mass_per_length, params.flexural_rigidity, params.tip_mass
        e, xq, wq = self._quad_points(0.0, l)
        self._M0 = self._matrix(e, xq, wq * m, 0, 0)
        self._M0[self.tip_dof, self.tip_dof] += mp
        self.stiffness_matrix = self._matrix(e, xq, wq * EI, 2, 2)
        g2x, g2w = np.polynomial.legendre.leggauss(2)
        el = np.repeat(np.arange(self.n_elements), 2)
        xc = (nodes[:-1, None] + 0.5 * self._h[:, None] * (1.0 + g2x[None, :])).ravel()
        wc = (0.5 * self._h[:, None] * g2w[None, :]).ravel()
        curv = np.zeros((el.size, self.n_dof + 2))
        np.put_along_axis(curv, self._dofs(el), np.sqrt(EI * wc)[:, None] * self._shape(el, xc, 2), axis=1)
        self._curvature = curv[:, 2:]  # K = B^T B
        self._ba0 = -self._vector(e, xq, wq * m)
        self._bt0 = -self._vector(e, xq, wq * m * xq)
        self._ba0[self.tip_dof] -= mp
        self._bt0[self.tip_dof] -= mp * l
        self._eig_cache: dict[tuple, tuple[np.ndarray, np.ndarray] | np.ndarray] = {}

    # ------------------------------------------------------------------ geometry
    def _check_x0(self, x0: float) -> None:
        p = self.params
        tol = 1e-12 * p.length
        if self.kind == "support":
            if not 0.0 < x0 <= p.length + tol:
                raise ValueError(f"support position x0 must be in (0, l], got {x0!r}")
        else:
            half = 0.5 * p.block_length
            if not half - tol <= x0 <= p.length - half + tol:
                raise ValueError(f"block centre x0 must be in [delta/2, l - delta/2], got {x0!r}")

    def _element_of(self, x: np.ndarray) -> np.ndarray:
        return np.clip(np.searchsorted(self.nodes, x, side="right") - 1, 0, self.n_elements - 1)

    def _quad_points(self, a: float, b: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Gauss points covering ``[a, b]``, split at the nodes: (element, x, weight)."""
        nd = self.nodes
        a, b = max(a, 0.0), min(b, nd[-1])
        inner = nd[(nd > a) & (nd < b)]
        edges = np.concatenate([[a], inner, [b]])
        lo, hi = edges[:-1], edges[1:]
        keep = hi > lo
        lo, hi = lo[keep], hi[keep]
        elem = self._element_of(0.5 * (lo + hi))
        half = 0.5 * (hi - lo)[:, None]
        x = (0.5 * (hi + lo))[:, None] + half * _GAUSS_X[None, :]
        w = half * _GAUSS_W[None, :]
        return np.repeat(elem, _GAUSS_X.size), x.ravel(), w.ravel()

    def _shape(self, e: np.ndarray, x: np.ndarray, deriv: int) -> np.ndarray:
        h = self._h[e]
        return hermite_shape_functions((x - self.nodes[e]) / h, h, deriv)

    def _dofs(self, e: np.ndarray) -> np.ndarray:
        return 2 * np.asarray(e)[..., None] + np.arange(4)  # full numbering, clamp dofs 0, 1

    def _matrix(self, e: np.ndarray, x: np.ndarray, w: np.ndarray, di: int, dj: int) -> np.ndarray:
        """``sum_q w_q N^(di)(x_q)^T N^(dj)(x_q)`` on the free dofs (rows: N^(di))."""
        full = np.zeros((self.n_dof + 2, self.n_dof + 2))
        if e.size:
            ni, nj = self._shape(e, x, di), self._shape(e, x, dj)
            blocks = w[:, None, None] * ni[:, :, None] * nj[:, None, :]
            dofs = self._dofs(e)
            np.add.at(full, (dofs[:, :, None], dofs[:, None, :]), blocks)
        return full[2:, 2:]

    def _vector(self, e: np.ndarray, x: np.ndarray, w: np.ndarray, deriv: int = 0) -> np.ndarray:
        full = np.zeros(self.n_dof + 2)
        if e.size:
            np.add.at(full, self._dofs(e), w[:, None] * self._shape(e, x, deriv))
        return full[2:]

    def shape_vector(self, x: float, deriv: int = 0, side: int = 1) -> np.ndarray:
        """Row ``N^(deriv)(x)`` on the free dofs, so that ``y^(deriv)(x) = shape_vector(x) @ d``.

        Parameters
        ----------
        x : float
            Point on the beam (m).
        deriv : {0, 1, 2, 3}, optional
            Order of the derivative with respect to ``x``.
        side : int, optional
            Picks the element at a node (``+1``: the one to the right), which matters for
            ``deriv >= 2`` only.

        Returns
        -------
        ndarray, shape (n_dof,)
        """
        x = float(x)
        e = bisect.bisect_right(self._nodes_list, x) if side >= 0 else bisect.bisect_left(self._nodes_list, x)
        e = min(max(e - 1, 0), self.n_elements - 1)
        h = self._h_list[e]
        xi = (x - self._nodes_list[e]) / h
        if deriv == 0:
            vals = (
                1 - 3 * xi**2 + 2 * xi**3,
                h * (xi - 2 * xi**2 + xi**3),
                3 * xi**2 - 2 * xi**3,
                h * (xi**3 - xi**2),
            )
        elif deriv == 1:
            vals = (
                (6 * xi**2 - 6 * xi) / h,
                1 - 4 * xi + 3 * xi**2,
                (6 * xi - 6 * xi**2) / h,
                3 * xi**2 - 2 * xi,
            )
        elif deriv == 2:
            vals = ((12 * xi - 6) / h**2, (6 * xi - 4) / h, (6 - 12 * xi) / h**2, (6 * xi - 2) / h)
        else:
            vals = tuple(hermite_shape_functions(np.array(xi), h, deriv))
        full = np.zeros(self.n_dof + 2)
        full[2 * e : 2 * e + 4] = vals
        return full[2:]

    def evaluate(self, d: np.ndarray, x: np.ndarray, deriv: int = 0) -> np.ndarray:
        """The FEM field ``y^(deriv)(x)`` for nodal vector(s) ``d``.

        Parameters
        ----------
        d : ndarray, shape (..., n_dof)
            Nodal vector(s).
        x : ndarray
            Points on the beam (m).
        deriv : {0, 1, 2, 3}, optional
            Order of the derivative with respect to ``x``.

        Returns
        -------
        ndarray, shape ``d.shape[:-1] + x.shape``
        """
        x = np.asarray(x, dtype=float)
        d = np.asarray(d, dtype=float)
        e = self._element_of(x.ravel())
        n = self._shape(e, x.ravel(), deriv)  # (P, 4)
        full = np.concatenate([np.zeros(d.shape[:-1] + (2,)), d], axis=-1)
        vals = np.einsum("...pk,pk->...p", full[..., self._dofs(e)], n)
        return vals.reshape(d.shape[:-1] + x.shape)

    # ------------------------------------------------------------------ system matrices
    def _block(self, x0: float, with_convective: bool = False) -> dict[str, np.ndarray]:
        """Block contributions at centre ``x0``: mass, loads and (optionally) the convective matrices."""
        p = self.params
        mb, half = p.block_mass_per_length, 0.5 * p.block_length
        e, xq, wq = self._quad_points(x0 - half, x0 + half)
        out = {
            "M": self._matrix(e, xq, wq * mb, 0, 0),
            "ba": -self._vector(e, xq, wq * mb),
            "bt": -self._vector(e, xq, wq * mb * xq),
        }
        if with_convective:
            out["G"] = self._matrix(e, xq, wq * mb, 0, 1)  # int m_b N^T N'
            out["H"] = self._matrix(e, xq, wq * mb, 0, 2)  # int m_b N^T N''
        return out

    def system(self, x0: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Mass matrix, stiffness matrix and the two load vectors at position ``x0``.

        Returns
        -------
        M, K, b_a, b_alpha : ndarray
            The load is ``a(t) * b_a + theta_ddot(t) * b_alpha`` (conventions.md).
        """
        x0 = self.x0 if x0 is None else float(x0)
        if self.kind == "support":
            return self._M0, self.stiffness_matrix, self._ba0, self._bt0
        blk = self._block(x0)
        return self._M0 + blk["M"], self.stiffness_matrix, self._ba0 + blk["ba"], self._bt0 + blk["bt"]

    @property
    def mass_matrix(self) -> np.ndarray:
        """Consistent mass matrix at ``self.x0`` (beam + block + payload)."""
        return self.system()[0]

    def constraint_vector(self, x0: float | None = None) -> np.ndarray:
        """``n(x0)`` with ``y(x0) = n^T d`` (kind ``"support"``)."""
        return self.shape_vector(self.x0 if x0 is None else x0)

    def _modes(self, x0: float) -> tuple[np.ndarray, np.ndarray]:
        """All FEM modes at ``x0``: (omega ascending, Phi mass-normalized, columns), cached."""
        key = (x0,)
        if key in self._eig_cache:
            return self._eig_cache[key]
        M = self.system(x0)[0]
        B = self._curvature
        if self.kind == "support":
            Z = self._null_space(self.shape_vector(x0))
            M, B = Z.T @ M @ Z, B @ Z
        # K = B^T B (B: sqrt(EI w_q) N''(x_q), exact 2-point Gauss). The singular values of
        # B L^-T (M = L L^T) are the omegas: the low ones keep a relative accuracy ~ eps (l/h)^2,
        # where eigh(K, M) on the assembled K loses ~ eps (l/h)^4 (fourth-difference cancellation).
        # (explicit inverse of the triangular factor: small trsm calls are slow in threaded BLAS)
        linv_t = np.linalg.inv(np.linalg.cholesky(M)).T
        _, sv, vt = np.linalg.svd(B @ linv_t, full_matrices=False)
        omega = sv[::-1].copy()
        phi = linv_t @ vt[::-1].T
        if self.kind == "support":
            phi = Z @ phi
        # sign: tip deflection positive, or the largest nodal deflection where the tip is pinned
        w = phi[0::2]
        ref = phi[self.tip_dof]
        big = w[np.argmax(np.abs(w), axis=0), np.arange(w.shape[1])]
        use = np.where(np.abs(ref) > 1e-8 * np.abs(big), ref, big)
        phi = phi * np.where(use < 0, -1.0, 1.0)
        if len(self._eig_cache) > 16:
            self._eig_cache.clear()
        self._eig_cache[key] = (omega, phi)
        return omega, phi

    @staticmethod
    def _null_space(n: np.ndarray) -> np.ndarray:
        """Orthonormal basis of ``{d : n^T d = 0}`` from one Householder reflection."""
        u = n / np.linalg.norm(n)
        p = int(np.argmax(np.abs(u)))
        v = u.copy()
        v[p] += math.copysign(1.0, u[p])
        H = np.eye(n.size) - 2.0 * np.outer(v, v) / (v @ v)
        return np.delete(H, p, axis=1)

    def _damping_matrix(self, x0: float) -> np.ndarray | None:
        """Modal damping matrix ``M Phi diag(2 zeta omega) Phi^T M`` at ``x0`` (cached)."""
        zeta = self.params.damping_ratio
        if zeta == 0.0:
            return None
        key = ("C", x0)
        if key not in self._eig_cache:
            omega, phi = self._modes(x0)
            mphi = self.system(x0)[0] @ phi
            self._eig_cache[key] = (mphi * (2.0 * zeta * omega)) @ mphi.T
        return self._eig_cache[key]

    # ------------------------------------------------------------------ modal quantities
    def natural_frequencies(self, n: int | None = None) -> np.ndarray:
        """The ``n`` lowest natural frequencies (rad/s, ascending) at ``self.x0``.

        Generalized symmetric eigenproblem ``K phi = omega^2 M phi`` (on the null space of the pin
        constraint for ``kind="support"``).

        Parameters
        ----------
        n : int or None, optional
            Number of frequencies; all if ``None``.

        Returns
        -------
        ndarray
        """
        omega = self._modes(self.x0)[0]
        return omega.copy() if n is None else omega[:n].copy()

    def mode_shapes(self, n: int, x: np.ndarray) -> np.ndarray:
        """The ``n`` lowest mode shapes evaluated at ``x``.

        Mass-normalized: ``int mu phi^2 dx + m_p phi(l)^2 = 1``. Sign: ``phi(l) > 0``, or where the
        tip is pinned, the largest nodal deflection positive.

        Parameters
        ----------
        n : int
            Number of modes.
        x : ndarray
            Points on the beam (m).

        Returns
        -------
        ndarray, shape (n, len(x))
        """
        phi = self._modes(self.x0)[1][:, :n]
        return self.evaluate(phi.T, np.asarray(x, dtype=float))

    # ------------------------------------------------------------------ statics
    def static_deflection(self, x: np.ndarray, accel: float, theta_ddot: float = 0.0) -> np.ndarray:
        """Static deflection ``y(x)`` under the body load of conventions.md at ``self.x0``.

        Solves ``K d = accel * b_a + theta_ddot * b_alpha`` (with the pin as a Lagrange multiplier for
        ``kind="support"``). Positive ``accel`` gives a negative deflection.

        Parameters
        ----------
        x : ndarray
            Points on the beam (m).
        accel : float
            ``g cos(theta) + a_B^t`` (m/s^2).
        theta_ddot : float, optional
            Angular acceleration of the arm (rad/s^2).

        Returns
        -------
        ndarray
            ``y(x)`` (m).
        """
        return self.evaluate(self.static_vector(accel, theta_ddot), np.asarray(x, dtype=float))

    def static_vector(self, accel: float, theta_ddot: float = 0.0) -> np.ndarray:
        """Nodal vector of :meth:`static_deflection`.

        Parameters
        ----------
        accel, theta_ddot : float
            As :meth:`static_deflection`.

        Returns
        -------
        ndarray, shape (n_dof,)
        """
        _, K, ba, bt = self.system()
        f = accel * ba + theta_ddot * bt
        if self.kind == "mass":
            return sla.solve(K, f, assume_a="pos")
        n = self.constraint_vector()
        s = np.max(np.abs(np.diag(K)))
        A = np.block([[K, s * n[:, None]], [s * n[None, :], np.zeros((1, 1))]])
        return sla.solve(A, np.concatenate([f, [0.0]]))[:-1]

    # ------------------------------------------------------------------ initial conditions
    def project(
        self,
        fn: Callable[[np.ndarray], np.ndarray] | None,
        x0: float | None = None,
        *,
        method: str = "mass",
        constraint_value: float = 0.0,
    ) -> np.ndarray:
        """Nodal vector of an initial shape ``fn(x)`` on the FEM space.

        First the mass (L2, mu-weighted, payload included) projection on the clamped FEM space,
        ``argmin (y_h - f, y_h - f)_mu`` with ``(u, v)_mu = int mu u v dx + m_p u(l) v(l)``. For
        ``kind="support"`` the pin ``n(x0)^T d = constraint_value`` is then imposed by the smallest
        correction in the norm chosen by ``method``:

        * ``"mass"``: the correction ``-M^-1 n c``. The whole map is the mass-orthogonal projection on
          the constrained space, i.e. the expansion of ``f`` in all constrained FEM modes with the
          mass inner product, so the modal coefficients of the low modes are exactly those of the
          exact solver's modal expansion. For an inadmissible ``f`` (``f(x0) != 0``, Eq 99 with a pin)
          the correction is a spike of the mesh width that excites every FEM mode about equally.
        * ``"energy"``: the correction ``-K^-1 n c``, the least strain energy correction: the static
          deflection under a point force at ``x0``. Smooth, mesh-independent; preferable for
          :meth:`simulate_moving` (whose time integrator does not resolve the highest FEM modes).

        Both reproduce an admissible FEM field exactly. Without a pin ``method`` is irrelevant.

        Parameters
        ----------
        fn : callable or None
            The initial shape ``fn(x)`` (m); None for zero.
        x0 : float or None, optional
            Support / block position (m); None: ``self.x0``.
        method : {"mass", "energy"}, optional
            The norm of the pin's correction (above).
        constraint_value : float, optional
            The value ``c`` the pin imposes, ``n(x0)^T d = c``.

        Returns
        -------
        ndarray, shape (n_dof,)

        Raises
        ------
        ValueError
            If ``method`` is neither ``"mass"`` nor ``"energy"``.
        """
        if method not in ("mass", "energy"):
            raise ValueError(f"method must be 'mass' or 'energy', got {method!r}")
        x0 = self.x0 if x0 is None else float(x0)
        M = self.system(x0)[0]
        if fn is None:
            d = np.zeros(self.n_dof)
        else:
            p = self.params
            e, xq, wq = self._quad_points(0.0, p.length)
            b = self._vector(e, xq, wq * p.mass_per_length * _call(fn, xq))
            b[self.tip_dof] += p.tip_mass * float(_call(fn, np.array([p.length]))[0])
            if self.kind == "mass":
                half = 0.5 * p.block_length
                e, xq, wq = self._quad_points(x0 - half, x0 + half)
                b += self._vector(e, xq, wq * p.block_mass_per_length * _call(fn, xq))
            d = sla.cho_solve(sla.cho_factor(M), b)
        if self.kind == "support":
            n = self.shape_vector(x0)
            A = M if method == "mass" else self.stiffness_matrix
            a_inv_n = sla.cho_solve(sla.cho_factor(A), n)
            d = d - a_inv_n * ((n @ d - constraint_value) / (n @ a_inv_n))
        return d

    # ------------------------------------------------------------------ fixed x0: exact per mode
    def simulate_fixed(
        self,
        t_eval: np.ndarray,
        accel_fn: ScalarFn | None = None,
        theta_ddot_fn: ScalarFn | None = None,
        y0_fn: Callable[[np.ndarray], np.ndarray] | None = None,
        v0_fn: Callable[[np.ndarray], np.ndarray] | None = None,
        *,
        max_step: float = 2e-3,
        degree: int = 5,
        projection: str = "mass",
        return_state: bool = False,
    ) -> FixedSimulation:
        """Response at fixed ``x0``, exact in time per FEM mode (all modes, modal damping).

        Each mode obeys ``q'' + 2 zeta omega q' + omega^2 q = phi^T (a b_a + theta_ddot b_alpha)``.
        The loads are interpolated on sub-steps ``h <= max_step`` (every interval of ``t_eval`` is
        split evenly) by a polynomial of degree ``degree`` through Chebyshev nodes, and the modal
        state is propagated exactly: with ``lambda = -zeta omega + i omega_d`` and
        ``w = q' - conj(lambda) q``, ``w' = lambda w + p(t)``, so
        ``w(t + h) = e^(lambda h) w(t) + sum_i c_i h i! phi_{i+1}(lambda h)`` for
        ``p = sum_i c_i (s/h)^i``. The only error is that of the load interpolation,
        ``O(h^(degree+1))``; measured: changing ``degree`` 5 -> 7 and ``max_step`` 2e-3 -> 2.5e-4 changes
        the tip by < 1e-12 relative for smooth loads (round-off level). No centrifugal term here (it
        makes the modal stiffness time-varying): use :meth:`simulate_moving` with a constant ``x0``.

        Parameters
        ----------
        t_eval : array_like
            Increasing output times; the initial state is at ``t_eval[0]``.
        accel_fn, theta_ddot_fn : callable ``t -> float``, optional
            ``a(t) = g cos(theta) + a_B^t`` and ``theta_ddot(t)``; ``None`` means zero.
        y0_fn, v0_fn : callable ``x -> float``, optional
            Initial deflection and velocity, projected on the FEM space with :meth:`project`.
        max_step : float
            Largest sub-step for the load interpolation (s).
        degree : int
            Degree of the load interpolation polynomial on each sub-step.
        projection : {"mass", "energy"}
            How an initial shape violating the pin is made admissible, see :meth:`project`.
        return_state : bool
            Also return the nodal displacements and velocities.
        """
        t_eval = np.asarray(t_eval, dtype=float)
        if t_eval.ndim != 1 or t_eval.size < 1 or np.any(np.diff(t_eval) <= 0):
            raise ValueError("t_eval must be a non-empty strictly increasing 1-D array")
        zeta = self.params.damping_ratio
        omega, phi = self._modes(self.x0)
        M, _, ba, bt = self.system()
        beta_a, beta_t = phi.T @ ba, phi.T @ bt
        q = phi.T @ (M @ self.project(y0_fn, method=projection))
        qd = phi.T @ (M @ self.project(v0_fn, method=projection))
        wd = omega * math.sqrt(1.0 - zeta**2)
        lam = -zeta * omega + 1j * wd
        w = qd - np.conj(lam) * q

        nodes_c = 0.5 * (1.0 - np.cos((2 * np.arange(degree + 1) + 1) * np.pi / (2 * degree + 2)))
        vinv = np.linalg.inv(np.vander(nodes_c, degree + 1, increasing=True))
        fact = np.array([math.factorial(i) for i in range(degree + 1)], dtype=float)

        n_t = t_eval.size
        spans = np.diff(t_eval)
        n_sub = np.maximum(1, np.ceil(spans / max_step - 1e-9).astype(int))
        hs = spans / n_sub
        first = np.concatenate([[0], np.cumsum(n_sub)])  # sub-steps of interval i: first[i]:first[i+1]
        starts = np.repeat(t_eval[:-1], n_sub) + np.repeat(hs, n_sub) * (
            np.arange(first[-1]) - np.repeat(first[:-1], n_sub)
        )
        ts = starts[:, None] + np.repeat(hs, n_sub)[:, None] * nodes_c[None, :]
        ca = _call(accel_fn, ts) @ vinv.T  # monomial coefficients in s/h, one row per sub-step
        ct = _call(theta_ddot_fn, ts) @ vinv.T

        qs = np.empty((n_t, omega.size))
        qds = np.empty((n_t, omega.size))
        qs[0], qds[0] = q, qd
        cache: dict[float, tuple[np.ndarray, np.ndarray]] = {}
        for i in range(n_t - 1):
            h = float(hs[i])
            if h not in cache:
                if len(cache) > 64:
                    cache.clear()
                ph = _phi_functions(lam * h, degree + 1)[1:]  # phi_1..phi_{degree+1}, (degree+1, modes)
                cache[h] = (np.exp(lam * h), h * fact[:, None] * ph)
            e, gam = cache[h]
            sl = slice(first[i], first[i + 1])
            ga, gt = ca[sl] @ gam, ct[sl] @ gam  # (sub-steps, modes)
            for k in range(n_sub[i]):
                w = e * w + beta_a * ga[k] + beta_t * gt[k]
            qs[i + 1] = w.imag / wd
            qds[i + 1] = w.real - zeta * omega * qs[i + 1]
        tip = qs @ phi[self.tip_dof]
        kinetic = 0.5 * np.sum(qds**2, axis=1)
        strain = 0.5 * np.sum((omega * qs) ** 2, axis=1)
        res = FixedSimulation(t=t_eval, tip=tip, kinetic=kinetic, strain=strain)
        if return_state:
            res.d, res.v = qs @ phi.T, qds @ phi.T
        return res

    # ------------------------------------------------------------------ moving x0: Newmark
    def simulate_moving(
        self,
        t_eval: np.ndarray,
        x0_fn: ScalarFn,
        x0_dot_fn: ScalarFn | None = None,
        x0_ddot_fn: ScalarFn | None = None,
        accel_fn: ScalarFn | None = None,
        theta_ddot_fn: ScalarFn | None = None,
        theta_dot_fn: ScalarFn | None = None,
        y0_fn: Callable[[np.ndarray], np.ndarray] | None = None,
        v0_fn: Callable[[np.ndarray], np.ndarray] | None = None,
        *,
        dt: float = 1e-4,
        centrifugal: bool = False,
        coriolis: bool = False,
        moving_mass: bool = False,
        projection: str = "mass",
        rho_inf: float = 1.0,
        return_state: bool = False,
    ) -> MovingSimulation:
        """Response with a continuously moving support (``"support"``) or block (``"mass"``).

        Newmark average acceleration (trapezoidal rule), second order in ``dt``, steps of at most
        ``dt`` that hit every ``t_eval``. All matrices are evaluated at the end of each step:
        ``M(x0) a + C v + K_t d (+ n lambda) = f`` with ``M(x0)`` the mass at the current block
        position, ``C`` the modal damping matrix of the current configuration (recomputed, with an
        eigen-decomposition, whenever ``x0`` changes and ``damping_ratio > 0``) and
        ``K_t = K - theta_dot^2 M`` with ``centrifugal``.

        Support: ``n(x0(t_{k+1}))^T d_{k+1} = 0`` holds at every step (bordered solve); then ``v`` is
        mass-projected onto ``n^T v + x0_dot n'^T d = 0`` and ``a`` made consistent with the
        acceleration constraint. Block options (conventions.md): ``coriolis`` adds the load
        ``-2 m_b theta_dot x0_dot`` on the block; ``moving_mass`` uses the material derivative on
        the block, adding ``2 x0_dot G`` to the damping and ``x0_ddot G + x0_dot^2 H`` to the
        stiffness with ``G = int_block m_b N^T N'``, ``H = int_block m_b N^T N''``.

        Parameters
        ----------
        t_eval : array_like
            Increasing output times; the initial state is at ``t_eval[0]``.
        x0_fn, x0_dot_fn, x0_ddot_fn : callable ``t -> float``
            Position, speed and acceleration of the support / block (speed and acceleration enter
            the velocity projection, the consistent acceleration, the Coriolis load and
            ``moving_mass``). ``None``: central differences of ``x0_fn`` (steps 1e-6 s / 1e-4 s).
            They are taken as given, so a prescribed speed with a constant ``x0_fn`` is allowed
            (it switches on the speed-dependent terms at a fixed position).
        accel_fn, theta_ddot_fn, theta_dot_fn : callable ``t -> float``, optional
            ``a(t)``, ``theta_ddot(t)`` and (for ``centrifugal`` / ``coriolis``) ``theta_dot(t)``.
        y0_fn, v0_fn : callable ``x -> float``, optional
            Initial shapes, projected with :meth:`project` at ``x0(t0)`` (for the support, ``v0``
            then mass-projected onto the velocity constraint).
        dt : float
            Largest time step (s); every interval of ``t_eval`` is split evenly.
        centrifugal, coriolis, moving_mass : bool
            Optional physics (conventions.md), all off by default.
        projection : {"mass", "energy"}
            How an initial shape violating the pin is made admissible, see :meth:`project`. The
            default matches :meth:`simulate_fixed`; ``"energy"`` avoids exciting the FEM modes that a
            finite ``dt`` cannot resolve.
        rho_inf : float
            Spectral radius at infinite frequency of the generalized-alpha method (Chung-Hulbert,
            in the Arnold-Bruls form with the equilibrium at ``t_{k+1}``); 1 (default) is the
            trapezoidal rule, ``< 1`` damps the unresolved high modes. Second order for all values.
        return_state : bool
            Also return nodal displacements and velocities.

        Notes
        -----
        Accuracy (measured, 10-20 elements, ``damping_ratio = 0.01``): the error is ``~ (omega_1 dt)^2``
        with ratios 3.7-4.1 per halving of ``dt``; ``dt = 2.5e-5`` s gives ~1e-4 of the tip amplitude
        over 0.1 s. Without damping the FEM modes above ``1/dt`` (excited by a moving point force or
        an inadmissible initial shape) are not resolved and keep an error floor until
        ``dt * omega_max < 1``. With ``damping_ratio > 0`` and a moving ``x0`` every step needs an
        eigen-decomposition for the damping matrix (~0.2 ms at 10 elements, ~2 ms at 40).
        """
        support = self.kind == "support"
        if support and (coriolis or moving_mass):
            raise ValueError("coriolis and moving_mass apply to kind='mass' only")
        if (centrifugal or coriolis) and theta_dot_fn is None:
            raise ValueError("centrifugal and coriolis need theta_dot_fn")
        t_eval = np.asarray(t_eval, dtype=float)
        if t_eval.ndim != 1 or t_eval.size < 1 or np.any(np.diff(t_eval) <= 0):
            raise ValueError("t_eval must be a non-empty strictly increasing 1-D array")
        zero = lambda t: 0.0  # noqa: E731
        x0f = x0_fn
        if x0_dot_fn is None:  # central differences: error ~1e-10 m/s for smooth x0(t)

            def x0df(t: float, e: float = 1e-6) -> float:
                return (float(x0f(t + e)) - float(x0f(t - e))) / (2 * e)
        else:
            x0df = x0_dot_fn
        if x0_ddot_fn is None:

            def x0ddf(t: float, e: float = 1e-4) -> float:
                return (float(x0f(t + e)) - 2 * float(x0f(t)) + float(x0f(t - e))) / e**2
        else:
            x0ddf = x0_ddot_fn
        accf, tddf, tdf = accel_fn or zero, theta_ddot_fn or zero, theta_dot_fn or zero
        K = self.stiffness_matrix
        minv = np.linalg.inv(self._M0) if support else None  # constant for the support model

        def at(t: float) -> dict:
            x0 = float(x0f(t))
            self._check_x0(x0)
            st = {"t": t, "x0": x0, "x0d": float(x0df(t)), "x0dd": float(x0ddf(t))}
            if support:
                M, ba, bt = self._M0, self._ba0, self._bt0
                st["n"] = self.shape_vector(x0)
                st["n1"] = self.shape_vector(x0, 1)
                st["n2"] = self.shape_vector(x0, 2, side=1 if st["x0d"] >= 0 else -1)
            else:
                blk = self._block(x0, with_convective=moving_mass)
                M, ba, bt = self._M0 + blk["M"], self._ba0 + blk["ba"], self._bt0 + blk["bt"]
            thd = float(tdf(t))
            f = float(accf(t)) * ba + float(tddf(t)) * bt
            Kt = K - thd**2 * M if centrifugal else K
            C = self._damping_matrix(x0)
            if not support:
                if coriolis:
                    f = f + (2.0 * thd * st["x0d"]) * blk["ba"]  # blk["ba"] = -int_block m_b N^T
                if moving_mass:
                    G, Hm = blk["G"], blk["H"]
                    C = (0.0 if C is None else C) + 2.0 * st["x0d"] * G
                    Kt = Kt + st["x0dd"] * G + st["x0d"] ** 2 * Hm
            st.update(M=M, f=f, K=Kt, C=C)
            return st

        def accel(st: dict, d: np.ndarray, v: np.ndarray) -> np.ndarray:
            r = st["f"] - st["K"] @ d - (0.0 if st["C"] is None else st["C"] @ v)
            if not support:
                return np.linalg.solve(st["M"], r)
            n = st["n"]
            mr, mn = minv @ r, minv @ n
            c = -(2.0 * st["x0d"] * (st["n1"] @ v) + (st["x0d"] ** 2 * st["n2"] + st["x0dd"] * st["n1"]) @ d)
            return mr - mn * ((n @ mr - c) / (n @ mn))

        def project_v(st: dict, d: np.ndarray, v: np.ndarray) -> np.ndarray:
            n = st["n"]
            mn = minv @ n
            g = n @ v + st["x0d"] * (st["n1"] @ d)
            return v - mn * (g / (n @ mn))

        # generalized-alpha parameters (Chung-Hulbert); rho_inf = 1: trapezoidal rule
        if not 0.0 <= rho_inf <= 1.0:
            raise ValueError(f"rho_inf must be in [0, 1], got {rho_inf!r}")
        am, af = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0), rho_inf / (rho_inf + 1.0)
        gam, bet = 0.5 - am + af, 0.25 * (1.0 - am + af) ** 2

        # initial state: d, v projected, true acceleration acc, auxiliary acceleration aux
        st = at(float(t_eval[0]))
        d = self.project(y0_fn, st["x0"], method=projection)
        v = self.project(v0_fn, st["x0"], method=projection)
        if support:
            v = project_v(st, d, v)
        acc = accel(st, d, v)
        aux = acc.copy()

        n_t = t_eval.size
        out_d = np.empty((n_t, self.n_dof))
        out_v = np.empty((n_t, self.n_dof))
        kin = np.empty(n_t)
        x0s = np.empty(n_t)
        res = np.zeros(n_t)

        def record(j: int, st: dict) -> None:
            out_d[j], out_v[j] = d, v
            kin[j] = 0.5 * v @ st["M"] @ v
            x0s[j] = st["x0"]
            if support:
                res[j] = st["n"] @ d

        record(0, st)
        inv_cache: dict = {}
        for j in range(n_t - 1):
            span = t_eval[j + 1] - t_eval[j]
            m = max(1, math.ceil(span / dt - 1e-9))
            h = span / m
            for k in range(m):
                t1 = t_eval[j] + (k + 1) * h if k < m - 1 else float(t_eval[j + 1])
                st1 = at(t1)
                M1, C1, K1 = st1["M"], st1["C"], st1["K"]
                cm, cc = (1.0 - am) / ((1.0 - af) * h**2 * bet), gam / (h * bet)
                dhat = d + h * v + h**2 * (0.5 - bet) * aux
                vhat = v + h * (1.0 - gam) * aux
                keff = cm * M1 + K1
                rhs = st1["f"] + M1 @ (cm * dhat - (am * aux - af * acc) / (1.0 - af))
                if C1 is not None:
                    keff = keff + cc * C1
                    rhs = rhs - C1 @ (vhat - cc * dhat)
                # K_eff is constant for a fixed step unless x0 (block, damping), theta_dot
                # (centrifugal) or x0_dot (moving mass) change it: keep its inverse then
                key = (h, st1["x0"] if (C1 is not None or not support) else None)
                kinv = inv_cache.get(key) if K1 is K else None
                if kinv is None and K1 is K:
                    if len(inv_cache) > 8:
                        inv_cache.clear()
                    kinv = inv_cache[key] = np.linalg.inv(keff)
                b = np.column_stack([rhs, st1["n"]]) if support else rhs
                sol = kinv @ b if kinv is not None else np.linalg.solve(keff, b)
                if support:
                    n, u, wv = st1["n"], sol[:, 0], sol[:, 1]
                    d1 = u - wv * ((n @ u) / (n @ wv))
                else:
                    d1 = sol
                v1 = vhat + cc * (d1 - dhat)
                if support:
                    v1 = project_v(st1, d1, v1)
                    acc1 = accel(st1, d1, v1)
                    aux = ((1.0 - af) * acc1 + af * acc - am * aux) / (1.0 - am)
                else:
                    aux1 = (d1 - dhat) / (h**2 * bet)
                    acc1 = ((1.0 - am) * aux1 + am * aux - af * acc) / (1.0 - af)
                    aux = aux1
                d, v, acc, st = d1, v1, acc1, st1
            record(j + 1, st)

        strain = 0.5 * np.einsum("ti,ij,tj->t", out_d, K, out_d)
        result = MovingSimulation(
            t=t_eval,
            tip=out_d[:, self.tip_dof].copy(),
            kinetic=kin,
            strain=strain,
            x0=x0s,
            constraint_residual=res,
        )
        if return_state:
            result.d, result.v = out_d, out_v
        return result
