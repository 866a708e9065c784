"""The paper's own solution route: Laplace transform in time, piecewise solution in x, numerical inversion.

This module is an independent CHECK of the project's fast modal solver, not a hot path. It implements
the Laplace-domain solution of Eqs 24-48 (model 1, movable support) and Eqs 79-89 (model 2, sliding
block) for a FIXED x0, with the sign conventions of ``docs/conventions.md`` (the tip shear condition
has the sign of Eq 60 / Eq 99, not the printed sign of Eqs 21/42/46/76/89), and inverts it numerically
with :func:`mpmath.invertlaplace`.

Transformed problem
-------------------
With ``a(t) = g cos(theta) + a_B^t`` and ``alpha(t) = theta_ddot`` and their transforms ``A(s)`` and
``Th(s)``, the initial shape ``f1`` and velocity ``f2`` (polynomials of degree <= 3 in x, the paper's
``f'''' = 0``), the transform ``Y(x, s)`` of the deflection solves, on every segment of constant mass
per length ``mu``,

    EI Y'''' + mu s^2 Y = mu (s f1 + f2 - A - x Th)                      (Eq 24; Eq 79 with Eq 80's
                                                                          H(x, s) moved to the left)

whose particular solution ``Y_p = (s f1 + f2 - A - x Th) / s^2`` is the SAME on every segment: it does
not depend on ``mu`` (``Y_p'''' = 0`` because ``f1, f2`` are cubic at most). So ``Y = Y_p + Y_h`` with
``Y_h`` homogeneous on each segment, and the conditions are

* clamp: ``Y(0) = Y'(0) = 0``;
* model "support" (two segments ``[0, x0], [x0, l]``, 8 unknowns, Eqs 32-48): ``Y1(x0) = Y2(x0) = 0``,
  ``Y1' = Y2'`` and ``Y1'' = Y2''`` at x0;
* model "mass" (three segments ``[0, a], [a, b], [b, l]``, ``a, b = x0 -+ delta/2``, mass per length
  ``m, m + m_b, m``, 12 unknowns; a segment of zero length is dropped): continuity of
  ``Y, Y', Y'', Y'''`` at a and b;
* tip: ``Y''(l) = 0`` and ``EI Y'''(l) = m_p (s^2 Y(l) - s f1(l) - f2(l) + A + l Th)``.

Note that ``Y_p`` satisfies the tip inertia condition by itself (``m_p s^2 Y_p(l)`` cancels the
right-hand side), so only ``Y_p'''(l)`` is left in the tip shear row of ``Y_h``.

The homogeneous part uses, per segment of length ``L`` with ``lambda = -mu s^2 / EI`` and
``k = |lambda|^(1/4)``, a basis that is bounded by construction (the paper's raw ``e^{r_i x}`` basis
overflows for large ``|s|``):

* ``k L > 1``: ``e^{-p xi}, e^{-q xi}, e^{-p (L - xi)}, e^{-q (L - xi)}`` with ``xi = x - x_left`` and
  ``p, q`` the two fourth roots of ``lambda`` with ``Re >= 0`` (``q = +-j p``);
* ``k L <= 1``: the Cauchy (Krylov) functions ``K_j(xi) = sum_n lambda^n xi^(4n+j) / (4n+j)!`` (entire
  in ``lambda``, so a short block segment, or small ``|s|``, is not ill-conditioned).

Damping: the paper names internal damping only in words, and the project's modal solver uses a modal
damping ratio ``zeta`` on each mode, which has no simple PDE form in the Laplace domain. The solution
here is UNDAMPED by default (``BeamParams.damping_ratio`` is ignored). The optional ``kelvin_voigt=eta``
(seconds) adds stiffness-proportional (Kelvin-Voigt) damping ``EI eta y_t''''`` to the PDE, with the
matching boundary terms (moment ``EI (y'' + eta y_t'')`` and shear ``EI (y''' + eta y_t''')``), i.e.
``EI -> EI (1 + eta s)`` plus the initial-value terms ``EI eta f1''(l)``, ``EI eta f1'''(l)``. It keeps
the undamped modes and gives mode n the damping ratio ``zeta_n = eta omega_n / 2`` exactly.

Numerical inversion and its range of validity
---------------------------------------------
``method`` names a rule of :func:`mpmath.invertlaplace`: ``"dehoog"`` (de Hoog, Knight & Stokes; the
default), ``"talbot"`` (fixed Talbot) or ``"cohen"``. With ``precision="mp"`` the transform is evaluated
in mpmath at the working precision the rule asks for (1.36 to 1.74 times ``dps`` digits) and the small
complex linear system is solved by Gaussian elimination in mpmath. With ``precision="double"`` the
transform is evaluated in complex128 with numpy (all nodes of a time point in one batched solve) and the
rule runs at 20 digits (15 for "cohen"; ``dps`` is then ignored); the de Hoog acceleration itself is then
done in complex128 as well.

The undamped response is a sum of modes ``cos(omega_n t)``. Each rule reproduces a mode only while
``omega_n t`` is below a "reach" R that grows with the number of nodes, i.e. with ``dps``. Measured on
``s / (s^2 + omega^2)`` (error <= 1e-6 of the mode's amplitude, t = 1, scanning omega in steps of 0.5):

==========  ==============================  =====================================  ====================
rule        double precision F(s)           mpmath, dps = 15 / 20 / 30 / 45 / 60   nodes per time point
==========  ==============================  =====================================  ====================
dehoog      R = 33 (rule at 20 digits)      - / 37.5 / 57 / 90 / 121.5 (~2 dps)     2.7 dps + 1
talbot      R = 23 (rule at 20 digits)      16 / - / 38.5 / - / 83 (~1.45 dps)      2.4 dps
cohen       R = 34.5 (rule at 15 digits)    34.5 / - / 87.5 / - / 194.5 (~3.5 dps)  2.3 dps
==========  ==============================  =====================================  ====================

So with F(s) in double precision the inversion is reliable only up to ``omega_max t ~ 20..35``
(``omega_max`` = the highest frequency whose amplitude matters), and higher ``dps`` extends that
linearly. Past its reach "dehoog" and "talbot" simply DROP a mode (the error becomes the mode's
amplitude; no blow-up), while "cohen" first AMPLIFIES it (up to ~80 times its amplitude near twice its
reach). De Hoog is the default: it reaches ~1.4 times as far as Talbot for the same dps and about the
same number of transform evaluations, and it fails gracefully, unlike Cohen (mpmath's own documentation
also recommends it for oscillatory functions). :func:`inversion_reach` returns R (a conservative fit)
and :func:`max_reliable_time` ``R / omega_max``.

End to end, for the tip response of the paper's beam with ``m_b = 0`` (a cantilever with tip mass ratio
``m_p / (m l) = 2/3``, ``omega_1 = 168.8 rad/s``) to gravity switched on at t = 0, against an independent
80-mode series from the exact frequency equation (the mode amplitudes are 0.50, 1.1e-3, 4.0e-5, 4.8e-6,
9.9e-7 of the peak ``2 |y_static|``, at ``omega_n / omega_1`` = 1, 9.1, 28.2, 58.0, 98.6), the error
stays below the given fraction of the peak for ``omega_1 t`` up to (t sampled every 0.25 / omega_1):

====================  =========  =========  =========
precision / rule      1e-4       1e-5       1e-6
====================  =========  =========  =========
double / dehoog       6.25       2.5        0.75
double / talbot       3.0        0.25       0.25
double / cohen        2.5        1.0        0.5
mp dps=20 / dehoog    6.25       2.0        0.75
mp dps=30 / dehoog    8.75       3.25       1.25
mp dps=45 / dehoog    > 12       4.75       1.75
mp dps=60 / dehoog    > 12       6.75       2.25
mp dps=30 / talbot    5.0        1.5        0.75
mp dps=60 / talbot    9.5        3.0        1.25
mp dps=30 / cohen     2.5        1.25       0.5
====================  =========  =========  =========

THE RANGE THIS MODULE RELIES ON (and its tests check): every mode whose amplitude matters at the
wanted tolerance must satisfy ``omega_n t <= inversion_reach(method, dps, precision)``, i.e. ``t <=
max_reliable_time(omega_max, ...)``; for the tip response to a load distributed like the weight this
means the default (dehoog, mp, dps=30) to 1e-4 of the peak for ``omega_1 t <= 8`` (more than a period of
the fundamental mode) and precision "double" for ``omega_1 t <= 6``. Away from the tip the higher modes
weigh more (at midspan modes 2-4 have 1.1e-2, 2.4e-4, 1.0e-4 of the peak), and the horizon is shorter
(``omega_4 t <= R``). Longer horizons need larger ``dps`` (the cost per time point grows like ``dps^2``
or faster) or the modal solver.

Precision "double" has two more limits: (1) a noise floor of about 1e-7..1e-6 of the peak from the
round-off of F(s) (de Hoog's Q-D table amplifies a 1e-15 perturbation of F to that; measured by
perturbing F); (2) for ``|s|`` well below ``omega_1`` the particular solution (``~ 1/s^2``, or ``1/s^3``
for a step load) cancels against ``Y_h``, so :func:`transformed_deflection` loses about
``2 log10(omega_1 / |s|)`` digits (measured: 10.5 of 16 lost at ``s = 1e-3`` rad/s for the paper's
beam and a step load). The inversion
nodes have ``|s| >~ 10 / t``, so (2) matters only for final-value checks: do those in mpmath.

Timings (CPU time per time point, one core): model "mass" (12 unknowns) / "support" (8): precision
"double" 2 / 1.1 ms (dehoog), 5.5 / 5 ms (talbot); precision "mp", dps=30: 0.40 / 0.24 s (dehoog, 81
transform evaluations), 0.33 / 0.16 s (talbot, 70); dps=60: 1.2 / 0.7 s (dehoog).

Loads: ``accel_transform`` is ``A(s)``, the transform of ``a(t) = g cos(theta) + a_B^t``, and
``theta_ddot_transform`` is ``Th(s)``; both default to zero. :func:`constant_transform`,
:func:`cosine_transform` and :func:`paper_accel_transform` build the usual ones. A user callable must
accept an mpmath ``mpc`` (precision "mp") and, for speed in precision "double", a complex numpy array
(a callable that fails on arrays is called point by point). Note the erratum of Eqs 97-98: theta =
0.25 pi t (Eq 95) gives ``A(s) = g s / (s^2 + pi^2/16)``, not ``g s / (s^2 + pi^2)``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import mpmath
import numpy as np
from numpy.typing import ArrayLike

from ..params import BeamParams

__all__ = [
    "KINDS",
    "METHODS",
    "constant_transform",
    "cosine_transform",
    "frequency_determinant",
    "frequency_roots",
    "inversion_reach",
    "laplace_response",
    "laplace_tip_response",
    "max_reliable_time",
    "paper_accel_transform",
    "sine_transform",
    "transformed_deflection",
]

KINDS = ("support", "mass")
METHODS = ("dehoog", "talbot", "cohen")
_RULES = {"talbot": "_fixed_talbot", "dehoog": "_de_hoog", "cohen": "_cohen"}
# the rule's digits when the transform is evaluated in double precision (more amplifies its round-off)
_DOUBLE_RULE_DPS = {"dehoog": 20, "talbot": 20, "cohen": 15}
# Reach (omega t for 1e-6 of a mode's amplitude), measured on s / (s^2 + omega^2): mp -> slope * dps + offset
_REACH_MP = {"dehoog": (2.0, -3.0), "talbot": (1.45, -6.0), "cohen": (3.5, -18.0)}
_REACH_DOUBLE = {"dehoog": 33.0, "talbot": 23.0, "cohen": 34.0}


Transform = Callable[[object], object]


# --------------------------------------------------------------------------------------------- loads
def constant_transform(value: float) -> Transform:
    """Transform of a constant ``value`` switched on at t = 0: ``value / s``."""
    v = float(value)
    return lambda s: v / s


def cosine_transform(amplitude: float, omega: float) -> Transform:
    """Transform of ``amplitude * cos(omega t)``: ``amplitude * s / (s^2 + omega^2)``."""
    a, w2 = float(amplitude), float(omega) ** 2
    return lambda s: a * s / (s * s + w2)


def sine_transform(amplitude: float, omega: float) -> Transform:
    """Transform of ``amplitude * sin(omega t)``: ``amplitude * omega / (s^2 + omega^2)``."""
    a, w = float(amplitude), float(omega)
    return lambda s: a * w / (s * s + w * w)


def paper_accel_transform(params: BeamParams, omega: float = 0.25 * math.pi) -> Transform:
    """``A(s)`` of the paper's example (Eqs 95-98): ``a(t) = g cos(theta)``, ``theta = omega t``, a_B^t = 0.

    With Eq 95's ``theta = 0.25 pi t`` this is ``g s / (s^2 + pi^2/16)``; Eqs 97-98 print
    ``s / (s^2 + pi^2)`` (an erratum: that is the transform of ``cos(pi t)``). ``theta_ddot = 0``.

    Parameters
    ----------
    params : BeamParams
        Gives ``g``.
    omega : float, optional
        ``theta_dot``, rad/s.

    Returns
    -------
    callable
        ``A(s)``.
    """
    return cosine_transform(params.gravity, omega)


# ---------------------------------------------------------------------------------------- geometry
@dataclass(frozen=True)
class _Layout:
    lefts: tuple[float, ...]
    rights: tuple[float, ...]
    lengths: tuple[float, ...]
    mus: tuple[float, ...]
    support: bool  # model 1: a pin at the interface between segments 0 and 1
    ei: float
    tip_mass: float
    length: float


def _layout(params: BeamParams, kind: str, x0: float) -> _Layout:
    if not isinstance(params, BeamParams):
        raise TypeError(f"params must be a BeamParams, got {type(params).__name__}")
    x0 = float(x0)
    l = params.length
    if not math.isfinite(x0):
        raise ValueError(f"x0 must be finite, got {x0!r}")
    m = params.mass_per_length
    if kind == "support":
        if not 0.0 < x0 < l:
            raise ValueError(f"model 'support' needs 0 < x0 < length={l!r}, got x0={x0!r}")
        edges = [0.0, x0, l]
        mus = [m, m]
        support = True
    elif kind == "mass":
        half = 0.5 * params.block_length
        tol = 1e-12 * l
        if not half - tol <= x0 <= l - half + tol:
            raise ValueError(
                f"model 'mass' needs delta/2 <= x0 <= length - delta/2 = [{half!r}, {l - half!r}], got {x0!r}"
            )
        a = min(max(x0 - half, 0.0), l)
        b = min(max(x0 + half, 0.0), l)
        edges, mus = [0.0], []
        for right, mu in ((a, m), (b, m + params.block_mass_per_length), (l, m)):
            if right - edges[-1] > tol:  # a segment of zero length is dropped
                edges.append(right)
                mus.append(mu)
        edges[-1] = l
        support = False
    else:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    lengths = tuple(edges[i + 1] - edges[i] for i in range(len(mus)))
    return _Layout(
        tuple(edges[:-1]),
        tuple(edges[1:]),
        lengths,
        tuple(mus),
        support,
        params.flexural_rigidity,
        params.tip_mass,
        l,
    )


def _poly(coeffs: Sequence[float], name: str) -> tuple[float, float, float, float]:
    c = [float(v) for v in np.atleast_1d(np.asarray(coeffs, dtype=float))]
    if len(c) > 4:
        if any(v != 0.0 for v in c[4:]):
            raise ValueError(f"{name} must have degree <= 3 (the paper assumes f'''' = 0), got {coeffs!r}")
        c = c[:4]
    if not all(math.isfinite(v) for v in c):
        raise ValueError(f"{name} must be finite, got {coeffs!r}")
    return tuple(c + [0.0] * (4 - len(c)))  # type: ignore[return-value]


def _poly_derivs(c: tuple[float, float, float, float], x):
    """f, f', f'', f''' of the cubic ``c0 + c1 x + c2 x^2 + c3 x^3`` at x (float or mpf)."""
    c0, c1, c2, c3 = c
    return (c0 + x * (c1 + x * (c2 + x * c3)), c1 + x * (2 * c2 + 3 * x * c3), 2 * c2 + 6 * x * c3, 6 * c3)


# ------------------------------------------------------------------------------------------ bases
def _krylov(lam, xi, m: int, nterms: int):
    """``K_m(xi) = sum_{n >= 0, 4n + m >= 0} lam^n xi^(4n+m) / (4n+m)!`` for m in -3..3 (array or mpc).

    ``K_j^(d) = K_(j-d)``, and ``K_j^(i)(0) = delta_ij`` for 0 <= i, j <= 3.
    """
    w = lam * xi**4
    n = 0 if m >= 0 else 1
    e = 4 * n + m
    term = (lam**n) * xi**e / math.factorial(e)
    total = term
    for k in range(n + 1, n + nterms):
        e = 4 * k + m
        term = term * w / ((e - 3) * (e - 2) * (e - 1) * e)
        total = total + term
    return total


def _krylov_all_mp(lam, xi) -> dict:
    """``{m: K_m(xi)}`` for m = -3..3 in mpmath, summed until the terms fall below the working precision."""
    if not xi:
        return {m: mpmath.mpf(1 if m == 0 else 0) for m in range(-3, 4)}
    eps = mpmath.eps * 2**-8
    w = lam * xi**4
    out = {}
    for m in range(-3, 4):
        n = 0 if m >= 0 else 1
        e = 4 * n + m
        term = (lam**n) * xi**e / math.factorial(e)
        total = term
        while True:
            n += 1
            e = 4 * n + m
            term = term * w / ((e - 3) * (e - 2) * (e - 1) * e)
            total = total + term
            if abs(term.real) + abs(term.imag) <= eps * (abs(total.real) + abs(total.imag)):
                break
        out[m] = total
    return out


def _gauss_solve(aug: list[list]) -> list:
    """Gaussian elimination with partial pivoting (on |re| + |im|) of an augmented list-of-lists system.

    Much faster than ``mpmath.lu_solve`` for these small, sparse systems (it skips exact zeros).
    """
    n = len(aug)
    for k in range(n):
        best, piv = -1, k
        for r in range(k, n):
            v = aug[r][k]
            if v:
                mag = abs(v.real) + abs(v.imag)
                if mag > best:
                    best, piv = mag, r
        if best <= 0:
            raise ZeroDivisionError("singular system (s is a pole of Y)")
        aug[k], aug[piv] = aug[piv], aug[k]
        rowk = aug[k]
        inv = 1 / rowk[k]
        cols = [c for c in range(k + 1, n + 1) if rowk[c]]
        for r in range(k + 1, n):
            v = aug[r][k]
            if not v:
                continue
            f = v * inv
            rowr = aug[r]
            for c in cols:
                rowr[c] = rowr[c] - f * rowk[c]
    x = [0] * n
    for k in range(n - 1, -1, -1):
        acc = aug[k][n]
        for c in range(k + 1, n):
            if aug[k][c]:
                acc = acc - aug[k][c] * x[c]
        x[k] = acc / aug[k][k]
    return x


class _Np:
    """complex128 backend, batched over an array of s (one linear solve per s, all in one call)."""

    def __init__(self, layout: _Layout, s, eta: float):
        self.lay = layout
        self.s = s = np.asarray(s, dtype=complex)
        self.eis = layout.ei * (1 + eta * s) if eta else layout.ei
        self.lams = [-mu * s * s / self.eis for mu in layout.mus]
        kmax = np.max([np.abs(lam) for lam in self.lams], axis=0) ** 0.25
        self.kref = np.maximum(kmax, 1.0 / layout.length)
        self.small, self.pq, self.cache = [], [], {}
        for lam, L in zip(self.lams, layout.lengths, strict=True):
            small = np.abs(lam) ** 0.25 * L <= 1.0
            r0 = np.where(small, 1.0, lam) ** 0.25
            cand = np.stack([r0, 1j * r0, -r0, -1j * r0])
            p = np.take_along_axis(cand, np.argmax(cand.real, axis=0)[None], axis=0)[0]
            q = np.where((1j * p).real >= (-1j * p).real, 1j * p, -1j * p)
            self.small.append(small)
            self.pq.append((p, q))

    def basis(self, i: int, x: float, d: int):
        """d-th derivatives of the 4 basis functions of segment i at the (global) position x."""
        key = (i, x, d)
        if key in self.cache:
            return self.cache[key]
        xi = x - self.lay.lefts[i]
        L, lam, small = self.lay.lengths[i], self.lams[i], self.small[i]
        p, q = self.pq[i]
        with np.errstate(all="ignore"):
            out = [
                (-p) ** d * np.exp(-p * xi),
                (-q) ** d * np.exp(-q * xi),
                p**d * np.exp(-p * (L - xi)),
                q**d * np.exp(-q * (L - xi)),
            ]
        if np.any(small):
            lam_s = np.where(small, lam, 0.0)
            for j in range(4):
                out[j] = np.where(small, _krylov(lam_s, xi, j - d, 9) / L**j, out[j])
        self.cache[key] = out
        return out

    def solve(self, rows, rhs):
        n = self.s.shape
        a = np.zeros(n + (len(rows), len(rows)), dtype=complex)
        for r, row in enumerate(rows):
            for c, v in enumerate(row):
                if type(v) is not int:
                    a[..., r, c] = v
        b = np.zeros(n + (len(rows),), dtype=complex)
        for r, v in enumerate(rhs):
            b[..., r] = v
        return np.moveaxis(np.linalg.solve(a, b[..., None])[..., 0], -1, 0)


class _Mp:
    """mpmath backend for one s, at the current ``mp.dps``."""

    def __init__(self, layout: _Layout, s, eta: float):
        self.lay = layout
        self.s = s = mpmath.mpmathify(s)
        self.eis = layout.ei * (1 + eta * s) if eta else mpmath.mpf(layout.ei)
        self.lams = [-mu * s * s / self.eis for mu in layout.mus]
        self.kref = max(max(abs(lam) for lam in self.lams) ** 0.25, mpmath.mpf(1) / layout.length)
        self.small, self.pq, self.cache, self.exps = [], [], {}, {}
        for lam, L in zip(self.lams, layout.lengths, strict=True):
            small = abs(lam) ** 0.25 * L <= 1
            p = q = None
            if not small:
                r0 = mpmath.root(lam, 4)
                p = max((r0, 1j * r0, -r0, -1j * r0), key=lambda r: r.real)
                q = 1j * p if (1j * p).real >= (-1j * p).real else -1j * p
            self.small.append(small)
            self.pq.append((p, q))
        self.kry: dict = {}

    def basis(self, i: int, x: float, d: int):
        """d-th derivatives of the 4 basis functions of segment i at the (global) position x.

        The local coordinate and the segment length are formed in mpmath from the float positions, so
        they are exact: ``Y_p`` (evaluated at the global x) and the basis then describe the same point.
        This matters at small |s|, where ``Y_p`` and ``Y_h`` cancel by many orders of magnitude.
        """
        key = (i, x, d)
        if key in self.cache:
            return self.cache[key]
        left = mpmath.mpf(self.lay.lefts[i])
        L = mpmath.mpf(self.lay.rights[i]) - left
        xm = mpmath.mpf(x) - left
        if self.small[i]:
            kry = self.kry.get((i, x))
            if kry is None:
                kry = self.kry[(i, x)] = _krylov_all_mp(self.lams[i], xm)
            out = [kry[j - d] / L**j for j in range(4)]
        else:
            p, q = self.pq[i]
            ex = self.exps.get((i, x))
            if ex is None:
                ex = (
                    mpmath.exp(-p * xm),
                    mpmath.exp(-q * xm),
                    mpmath.exp(-p * (L - xm)),
                    mpmath.exp(-q * (L - xm)),
                )
                self.exps[(i, x)] = ex
            out = [(-p) ** d * ex[0], (-q) ** d * ex[1], p**d * ex[2], q**d * ex[3]]
        self.cache[key] = out
        return out

    def solve(self, rows, rhs):
        return _gauss_solve(
            [[mpmath.mpmathify(v) for v in r] + [mpmath.mpmathify(b)] for r, b in zip(rows, rhs, strict=True)]
        )


# ------------------------------------------------------------------------------------- the system
def _call(fun: Transform | None, s, backend: type):
    if fun is None:
        return 0
    if backend is _Mp:
        return mpmath.mpmathify(fun(s))
    try:
        val = np.asarray(fun(s), dtype=complex)
        return np.broadcast_to(val, np.shape(s))
    except (TypeError, ValueError):
        flat = np.ravel(s)
        out = np.array([complex(fun(complex(v))) for v in flat], dtype=complex)
        return out.reshape(np.shape(s))


def _solve(layout: _Layout, s, f1, f2, accel, theta_dd, eta: float, backend: type):
    """Solve for the homogeneous coefficients; returns (backend instance, coefficient vector, Y_p derivs)."""
    bk = backend(layout, s, eta)
    s = bk.s
    A = _call(accel, s, backend)
    th = _call(theta_dd, s, backend)
    s2 = s * s
    nseg = len(layout.lengths)
    nunk = 4 * nseg
    ei, eis, kref = layout.ei, bk.eis, bk.kref
    l = layout.length

    exact = mpmath.mpf if backend is _Mp else float  # positions and f1, f2 in the backend's arithmetic

    def yp(x: float, d: int):
        """d-th x-derivative of Y_p = (s f1 + f2 - A - x Th) / s^2 at x."""
        x = exact(x)
        a1 = _poly_derivs(f1, x)[d]
        a2 = _poly_derivs(f2, x)[d]
        num = s * a1 + a2
        if d == 0:
            num = num - A - x * th
        elif d == 1:
            num = num - th
        return num / s2

    rows, rhs = [], []

    def row(entries):
        r = [0] * nunk
        for seg, xi, d, fac in entries:
            vals = bk.basis(seg, xi, d)
            for j in range(4):
                r[4 * seg + j] = r[4 * seg + j] + fac * vals[j]
        return r

    scale = [1, 1 / kref, 1 / kref**2, 1 / kref**3]
    # clamp
    for d in (0, 1):
        rows.append(row([(0, 0.0, d, scale[d])]))
        rhs.append(-yp(0.0, d) * scale[d])
    # interfaces
    for i in range(nseg - 1):
        x = layout.rights[i]  # == layout.lefts[i + 1]
        if layout.support and i == 0:
            rows.append(row([(0, x, 0, 1)]))
            rhs.append(-yp(x, 0))
            rows.append(row([(1, x, 0, 1)]))
            rhs.append(-yp(x, 0))
            ders = (1, 2)
        else:
            ders = (0, 1, 2, 3)
        for d in ders:
            rows.append(row([(i, x, d, scale[d]), (i + 1, x, d, -scale[d])]))
            rhs.append(0)
    # tip: EIs Y_h'' = EI eta f1'' - EIs Y_p'';  EIs Y_h''' - m_p s^2 Y_h = EI eta f1''' - EIs Y_p'''
    last, xl = nseg - 1, layout.rights[-1]  # == l
    f1l = _poly_derivs(f1, exact(l))
    rows.append(row([(last, xl, 2, scale[2])]))
    rhs.append((ei * eta * f1l[2] / eis - yp(l, 2)) * scale[2])
    sh = 1 / (eis * kref**3)
    rows.append(row([(last, xl, 3, eis * sh), (last, xl, 0, -layout.tip_mass * s2 * sh)]))
    rhs.append((ei * eta * f1l[3] - eis * yp(l, 3)) * sh)
    return bk, bk.solve(rows, rhs), yp


def _evaluate(layout: _Layout, x: float, derivative: int, bk, sol, yp):
    # the segment holding x (at an interface either side is fine: the solution is continuous there,
    # except Y''' at the support, where the right-hand segment is used)
    i = 0
    for j, left in enumerate(layout.lefts):
        if x >= left:
            i = j
    vals = bk.basis(i, x, derivative)
    out = yp(x, derivative)
    for j in range(4):
        out = out + sol[4 * i + j] * vals[j]
    return out


def _check_common(x: float, derivative: int, eta: float, layout: _Layout, precision: str):
    if not 0.0 <= x <= layout.length:
        raise ValueError(f"x must lie in [0, length={layout.length!r}], got {x!r}")
    if derivative not in (0, 1, 2, 3):
        raise ValueError(f"derivative must be 0, 1, 2 or 3, got {derivative!r}")
    if not (math.isfinite(eta) and eta >= 0.0):
        raise ValueError(f"kelvin_voigt must be finite and >= 0, got {eta!r}")
    if precision not in ("mp", "double"):
        raise ValueError(f"precision must be 'mp' or 'double', got {precision!r}")


# -------------------------------------------------------------------------------------- public API
def transformed_deflection(
    params: BeamParams,
    kind: str,
    x0: float,
    x: float,
    s: complex | mpmath.mpc | ArrayLike,
    *,
    f1_coeffs: Sequence[float] = (0.0,),
    f2_coeffs: Sequence[float] = (0.0,),
    accel_transform: Transform | None = None,
    theta_ddot_transform: Transform | None = None,
    derivative: int = 0,
    kelvin_voigt: float = 0.0,
    precision: str = "mp",
    dps: int = 30,
) -> complex | mpmath.mpc | np.ndarray:
    """The transform ``Y(x, s)`` (or its x-derivative of order ``derivative``) for a fixed x0.

    Parameters
    ----------
    params : BeamParams
        The beam; ``damping_ratio`` is ignored (see the module docstring).
    kind : {"support", "mass"}
        ``"support"`` (model 1, pin at x0) or ``"mass"`` (model 2, block centred at x0).
    x0 : float
        Support / block position, m.
    x : float
        Where to evaluate, ``0 <= x <= length``.
    s : complex, mpmath number or array_like
        The Laplace variable, complex scalar (precision "mp": also an mpmath number) or, for
        precision "double", an array of them.
    f1_coeffs, f2_coeffs : sequence of float, optional
        Initial deflection and velocity, ascending polynomial coefficients ``(c0, c1, c2, c3)`` in x
        (SI), degree <= 3.
    accel_transform : callable or None, optional
        ``A(s)``, transform of ``g cos(theta) + a_B^t``; None for zero.
    theta_ddot_transform : callable or None, optional
        ``Th(s)``, transform of ``theta_ddot``; None for zero.
    derivative : {0, 1, 2, 3}, optional
        The x-derivative of Y returned.
    kelvin_voigt : float, optional
        Stiffness-proportional damping coefficient eta, s (0: undamped, the default).
    precision : {"mp", "double"}, optional
        ``"mp"`` (mpmath at ``dps`` digits) or ``"double"`` (numpy complex128).
    dps : int, optional
        Decimal digits for precision "mp".

    Returns
    -------
    mpc, ndarray or complex
        Precision "mp": ``mpc``, or an object array for array s; precision "double": a complex
        array of s's shape, or a complex.

    Raises
    ------
    TypeError
        If ``params`` is not a :class:`BeamParams`.
    ValueError
        If ``kind``, ``x0``, ``x``, the initial-condition coefficients, ``derivative``,
        ``kelvin_voigt`` or ``precision`` is out of its range.
    """
    layout = _layout(params, kind, x0)
    x = float(x)
    eta = float(kelvin_voigt)
    _check_common(x, derivative, eta, layout, precision)
    f1, f2 = _poly(f1_coeffs, "f1_coeffs"), _poly(f2_coeffs, "f2_coeffs")
    if precision == "double":
        sa = np.asarray(s, dtype=complex)
        bk, sol, yp = _solve(layout, sa, f1, f2, accel_transform, theta_ddot_transform, eta, _Np)
        out = np.asarray(_evaluate(layout, x, derivative, bk, sol, yp), dtype=complex)
        return complex(out) if out.ndim == 0 else out
    with mpmath.workdps(int(dps)):

        def one(sv):
            bk, sol, yp = _solve(layout, sv, f1, f2, accel_transform, theta_ddot_transform, eta, _Mp)
            return _evaluate(layout, x, derivative, bk, sol, yp)

        if np.ndim(s) == 0:
            return one(s)
        arr = np.asarray(s, dtype=object)
        out = np.empty(arr.shape, dtype=object)
        for idx in np.ndindex(arr.shape):
            out[idx] = one(arr[idx])
        return out


def laplace_response(
    params: BeamParams,
    kind: str,
    x0: float,
    x: float,
    t: ArrayLike,
    *,
    f1_coeffs: Sequence[float] = (0.0,),
    f2_coeffs: Sequence[float] = (0.0,),
    accel_transform: Transform | None = None,
    theta_ddot_transform: Transform | None = None,
    method: str = "dehoog",
    dps: int = 30,
    precision: str = "mp",
    degree: int | None = None,
    derivative: int = 0,
    kelvin_voigt: float = 0.0,
    time_integral: bool = False,
) -> np.ndarray:
    """``y(x, t)`` (or an x-derivative) by numerical inversion of :func:`transformed_deflection`.

    Parameters
    ----------
    params, kind, x0, x, f1_coeffs, f2_coeffs, accel_transform, theta_ddot_transform, derivative, kelvin_voigt
        As :func:`transformed_deflection`.
    t : float or array_like
        Time(s) >= 0, s. At t = 0 the initial value ``f1^(derivative)(x)`` is returned (0 when
        ``time_integral``).
    method : {"dehoog", "talbot", "cohen"}, optional
        ``"dehoog"`` (default), ``"talbot"`` or ``"cohen"`` (rules of :func:`mpmath.invertlaplace`;
        see the module docstring for the choice and the reach of each).
    dps : int, optional
        Decimal digits of the mpmath inversion (precision "mp" only). The reach grows with it: see
        :func:`inversion_reach` and :func:`max_reliable_time`.
    precision : {"mp", "double"}, optional
        ``"mp"``, or ``"double"`` (transform in complex128, rule at 20 digits, 15 for "cohen"; dps
        ignored).
    degree : int or None, optional
        Number of terms passed to the mpmath rule (overrides its dps-based choice).
    time_integral : bool, optional
        Return ``int_0^t y dt`` instead (inverts ``Y(x, s) / s``); divide by t for the time average
        over ``[0, t]``.

    Returns
    -------
    ndarray of float64
        The shape of t.

    Raises
    ------
    ValueError
        If ``method``, ``t``, ``dps`` or ``degree`` is out of its range, or an argument of
        :func:`transformed_deflection` is.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    layout = _layout(params, kind, x0)
    x = float(x)
    eta = float(kelvin_voigt)
    _check_common(x, derivative, eta, layout, precision)
    f1, f2 = _poly(f1_coeffs, "f1_coeffs"), _poly(f2_coeffs, "f2_coeffs")
    ts = np.asarray(t, dtype=float)
    if not np.all(np.isfinite(ts)) or np.any(ts < 0.0):
        raise ValueError("t must be finite and >= 0")
    if int(dps) < 15:
        raise ValueError(f"dps must be >= 15, got {dps!r}")
    kw: dict = {"method": method}
    if degree is not None:
        if int(degree) < 2:
            raise ValueError(f"degree must be >= 2, got {degree!r}")
        kw["degree"] = int(degree)
    if precision == "double":

        def fbatch(ps, as_mp=True):
            sa = np.array([complex(p) for p in ps], dtype=complex)
            bk, sol, yp = _solve(layout, sa, f1, f2, accel_transform, theta_ddot_transform, eta, _Np)
            vals = np.asarray(_evaluate(layout, x, derivative, bk, sol, yp))
            if time_integral:
                vals = vals / sa
            return [mpmath.mpc(complex(v)) for v in vals] if as_mp else vals

        work = _DOUBLE_RULE_DPS[method]
    else:

        def fbatch(ps):
            out = []
            for p in ps:
                bk, sol, yp = _solve(layout, p, f1, f2, accel_transform, theta_ddot_transform, eta, _Mp)
                v = _evaluate(layout, x, derivative, bk, sol, yp)
                out.append(v / p if time_integral else v)
            return out

        work = int(dps)

    initial = 0.0 if time_integral else _poly_derivs(f1, x)[derivative]
    out = np.empty(ts.shape, dtype=float)
    if precision == "double" and method == "dehoog":
        # mpmath's Q-D table costs ~50 ms per time point; the same algorithm in complex128 costs ~0.3 ms
        for idx in np.ndindex(ts.shape):
            tv = float(ts[idx])
            if tv == 0.0:
                out[idx] = initial
                continue
            ps, m_deg, gamma, big_t = _dehoog_nodes(tv, work, degree)
            out[idx] = _dehoog_double(fbatch(ps, as_mp=False), tv, m_deg, gamma, big_t)
        return out
    with mpmath.workdps(work):
        rule = getattr(mpmath.mp, _RULES[method])
        for idx in np.ndindex(ts.shape):
            tv = float(ts[idx])
            if tv == 0.0:
                out[idx] = initial
                continue
            rule.calc_laplace_parameter(tv, **kw)  # raises mp.dps to the rule's working precision
            fp = fbatch(list(rule.p))
            out[idx] = float(rule.calc_time_domain_solution(fp, tv))  # and restores it
    return out


def _dehoog_nodes(t: float, dps: int, degree: int | None):
    """The nodes of mpmath's de Hoog rule (same parameters) at t: (p_k, M, gamma, T)."""
    if degree is None:
        dps_goal = int(1.36 * dps)
        m_deg = max(10, dps_goal)
    else:
        m_deg = int(degree)
        dps_goal = int(1.38 * m_deg)
    alpha = 10.0**-dps_goal
    big_t = 2.0 * t  # scale * tmax
    gamma = alpha - math.log(10.0 * alpha) / (2.0 * big_t)
    ps = gamma + 1j * math.pi * np.arange(2 * m_deg + 1) / big_t
    return ps, m_deg, gamma, big_t


def _dehoog_double(fp, t: float, m_deg: int, gamma: float, big_t: float) -> float:
    """de Hoog, Knight & Stokes (1982) acceleration, as in mpmath, in complex128."""
    fp = np.asarray(fp, dtype=complex)
    n2 = 2 * m_deg
    e = np.zeros((n2 + 1, m_deg + 1), dtype=complex)
    q = np.zeros((n2, m_deg + 1), dtype=complex)
    q[0, 0] = fp[1] / (fp[0] / 2)
    q[1:n2, 0] = fp[2 : n2 + 1] / fp[1:n2]
    with np.errstate(all="ignore"):
        for r in range(1, m_deg + 1):  # rhombus rules of the Q-D table
            mr = 2 * (m_deg - r) + 1
            e[0:mr, r] = q[1 : mr + 1, r - 1] - q[0:mr, r - 1] + e[1 : mr + 1, r - 1]
            if r != m_deg:
                mr2 = 2 * (m_deg - r) + 1
                q[0:mr2, r] = q[1 : mr2 + 1, r - 1] * e[1 : mr2 + 1, r] / e[0:mr2, r]
        d = np.zeros(n2 + 1, dtype=complex)
        d[0] = fp[0] / 2
        for r in range(1, m_deg + 1):
            d[2 * r - 1] = -q[0, r - 1]
            d[2 * r] = -e[0, r]
        z = np.exp(1j * math.pi * t / big_t)
        a_prev, a_cur, b_prev, b_cur = 0j, d[0], 1 + 0j, 1 + 0j
        for i in range(1, n2):
            a_prev, a_cur = a_cur, a_cur + d[i] * a_prev * z
            b_prev, b_cur = b_cur, b_cur + d[i] * b_prev * z
        brem = (1 + (d[n2 - 1] - d[n2]) * z) / 2
        rem = brem * (np.sqrt(1 + d[n2] * z / brem) - 1)
        value = (a_cur + rem * a_prev) / (b_cur + rem * b_prev)
    return float(math.exp(gamma * t) / big_t * value.real)


def laplace_tip_response(
    params: BeamParams,
    kind: str,
    x0: float,
    t: ArrayLike,
    *,
    f1_coeffs: Sequence[float] = (0.0,),
    f2_coeffs: Sequence[float] = (0.0,),
    accel_transform: Transform | None = None,
    theta_ddot_transform: Transform | None = None,
    method: str = "dehoog",
    dps: int = 30,
    precision: str = "mp",
    degree: int | None = None,
    kelvin_voigt: float = 0.0,
    time_integral: bool = False,
) -> np.ndarray:
    """Tip deflection ``y(l, t)`` by numerical inversion; see :func:`laplace_response`.

    Parameters
    ----------
    params, kind, x0, t
        As :func:`laplace_response`.
    f1_coeffs, f2_coeffs, accel_transform, theta_ddot_transform
        As :func:`laplace_response`.
    method, dps, precision, degree, kelvin_voigt, time_integral
        As :func:`laplace_response`.

    Returns
    -------
    ndarray of float64
        The shape of t.
    """
    return laplace_response(
        params,
        kind,
        x0,
        params.length,
        t,
        f1_coeffs=f1_coeffs,
        f2_coeffs=f2_coeffs,
        accel_transform=accel_transform,
        theta_ddot_transform=theta_ddot_transform,
        method=method,
        dps=dps,
        precision=precision,
        degree=degree,
        kelvin_voigt=kelvin_voigt,
        time_integral=time_integral,
    )


def inversion_reach(method: str = "dehoog", dps: int = 30, precision: str = "mp") -> float:
    """Largest ``omega * t`` at which the rule reproduces an undamped mode ``cos(omega t)``.

    To 1e-6 of its amplitude (measured on ``s / (s^2 + omega^2)``, see the module docstring; a
    conservative fit). Modes with ``omega_n t`` above the reach are dropped by "dehoog" and "talbot"
    (the result lacks them; it does not blow up); "cohen" amplifies modes between 1 and about 3 times
    its reach (up to ~100 times their amplitude) before it drops them.

    Parameters
    ----------
    method, dps, precision
        As :func:`laplace_response`.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        If ``method`` or ``precision`` is unknown.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if precision == "double":
        return _REACH_DOUBLE[method]
    if precision != "mp":
        raise ValueError(f"precision must be 'mp' or 'double', got {precision!r}")
    slope, offset = _REACH_MP[method]
    return max(slope * int(dps) + offset, 0.0)


def max_reliable_time(
    omega_max: float, method: str = "dehoog", dps: int = 30, precision: str = "mp"
) -> float:
    """``inversion_reach(...) / omega_max``: the horizon of the inversion.

    The horizon up to which every mode up to ``omega_max`` is reproduced to 1e-6 of its amplitude.

    Parameters
    ----------
    omega_max : float
        The highest frequency whose amplitude matters at your tolerance, rad/s.
    method, dps, precision
        As :func:`inversion_reach`.

    Returns
    -------
    float
        Time, s.

    Raises
    ------
    ValueError
        If ``omega_max`` is not finite and > 0.
    """
    if not (math.isfinite(omega_max) and omega_max > 0):
        raise ValueError(f"omega_max must be finite and > 0, got {omega_max!r}")
    return inversion_reach(method, dps, precision) / omega_max


def frequency_determinant(params: BeamParams, kind: str, x0: float, omega: ArrayLike) -> float | np.ndarray:
    """Determinant of the homogeneous system at ``s = j omega`` (real; zero at the natural frequencies).

    At ``s = j omega`` (undamped), ``lambda = mu omega^2 / EI = beta^4 > 0``. The determinant is that of
    the system in the real basis ``e^{-beta xi}, e^{-beta (L - xi)}, cos(beta xi), sin(beta xi)`` on every
    segment (bounded, and a basis for every beta > 0), with the rows scaled by ``beta_ref^-d``. A segment
    with ``beta L <= 1`` (the block of model 2 at low omega, a short overhang) is assembled in the
    Krylov basis instead, which stays well conditioned, and the determinant is multiplied by the exact
    change-of-basis determinant ``(beta L)^6 det(N(e^{-beta L}))``. The result is a real, continuous
    function of omega > 0 that changes sign exactly at the (simple) natural frequencies; its magnitude
    has no physical meaning.

    Parameters
    ----------
    params, kind, x0
        As :func:`transformed_deflection`.
    omega : float or array_like
        rad/s, > 0; a scalar or an array.

    Returns
    -------
    float or ndarray
        A float, or a float array of omega's shape.

    Raises
    ------
    ValueError
        If an omega is not finite and > 0.
    """
    layout = _layout(params, kind, x0)
    w = np.asarray(omega, dtype=float)
    if not np.all(np.isfinite(w)) or np.any(w <= 0.0):
        raise ValueError("omega must be finite and > 0")
    nseg = len(layout.lengths)
    ei = layout.ei
    betas = [(mu * w * w / ei) ** 0.25 for mu in layout.mus]
    bref = np.maximum(np.max(betas, axis=0), 1.0 / layout.length)

    small = [b * L <= 1.0 for b, L in zip(betas, layout.lengths, strict=True)]

    def raw(b, L, xi, d):  # d-th derivatives of the exp / trig basis
        ph = b * xi + 0.5 * math.pi * d
        return [
            (-b) ** d * np.exp(-b * xi),
            b**d * np.exp(-b * (L - xi)),
            b**d * np.cos(ph),
            b**d * np.sin(ph),
        ]

    def basis(i, xi, d):
        b, L = betas[i], layout.lengths[i]
        out = raw(b, L, xi, d)
        if np.any(small[i]):
            lam = np.where(small[i], b**4, 0.0)
            for j in range(4):
                out[j] = np.where(small[i], _krylov(lam, xi, j - d, 9) / L**j, out[j])
        return [v / bref**d for v in out]

    n = 4 * nseg
    a = np.zeros(w.shape + (n, n))
    r = 0

    def put(entries):
        nonlocal r
        for seg, xi, d, fac in entries:
            for j, v in enumerate(basis(seg, xi, d)):
                a[..., r, 4 * seg + j] += fac * v
        r += 1

    put([(0, 0.0, 0, 1)])
    put([(0, 0.0, 1, 1)])
    for i in range(nseg - 1):
        xe = layout.lengths[i]
        if layout.support and i == 0:
            put([(0, xe, 0, 1)])
            put([(1, 0.0, 0, 1)])
            ders = (1, 2)
        else:
            ders = (0, 1, 2, 3)
        for d in ders:
            put([(i, xe, d, 1), (i + 1, 0.0, d, -1)])
    last, xl = nseg - 1, layout.lengths[-1]
    put([(last, xl, 2, 1)])
    # EI Y''' + m_p omega^2 Y = 0 (s^2 = -omega^2), scaled by 1 / (EI bref^3) (bref^3 is in basis d=3)
    put([(last, xl, 3, 1), (last, xl, 0, layout.tip_mass * w * w / (ei * bref**3))])
    det = np.linalg.det(a)
    for i, (b, L) in enumerate(zip(betas, layout.lengths, strict=True)):
        if np.any(small[i]):
            # exp/trig columns = (Krylov columns / L^j) @ B, B[j, k] = u_k^(j)(0) L^j = (bL)^j N[j, k]
            bl = np.where(small[i], b * L, 1.0)
            nmat = np.zeros(w.shape + (4, 4))
            for j in range(4):
                nmat[..., j, 0] = (-1.0) ** j
                nmat[..., j, 1] = np.exp(-bl)
                nmat[..., j, 2] = (1.0, 0.0, -1.0, 0.0)[j]
                nmat[..., j, 3] = (0.0, 1.0, 0.0, -1.0)[j]
            factor = bl**6 * np.linalg.det(nmat)
            det = np.where(small[i], det * factor, det)
    return float(det) if det.ndim == 0 else det


def frequency_roots(
    params: BeamParams, kind: str, x0: float, omega_max: float, *, samples: int = 2000
) -> np.ndarray:
    """Natural frequencies (rad/s) below ``omega_max``.

    Sign changes of :func:`frequency_determinant` on a grid uniform in ``sqrt(omega)`` (``samples``
    points), refined by Brent's method. Two frequencies closer than the grid spacing may be missed.

    Parameters
    ----------
    params, kind, x0
        As :func:`transformed_deflection`.
    omega_max : float
        Upper bound, rad/s.
    samples : int, optional
        Grid points.

    Returns
    -------
    ndarray
        The frequencies, rad/s, ascending.

    Raises
    ------
    ValueError
        If ``omega_max`` is not finite and > 0.
    """
    from scipy.optimize import brentq

    if not (math.isfinite(omega_max) and omega_max > 0):
        raise ValueError(f"omega_max must be finite and > 0, got {omega_max!r}")
    grid = np.linspace(math.sqrt(omega_max) * 1e-3, math.sqrt(omega_max), int(samples)) ** 2
    vals = frequency_determinant(params, kind, x0, grid)
    roots = []
    for k in np.nonzero(np.sign(vals[:-1]) * np.sign(vals[1:]) < 0)[0]:
        roots.append(
            brentq(
                lambda w: frequency_determinant(params, kind, x0, w),
                grid[k],
                grid[k + 1],
                xtol=1e-14 * grid[k + 1],
                rtol=1e-15,
                maxiter=200,
            )
        )
    return np.asarray(roots)
