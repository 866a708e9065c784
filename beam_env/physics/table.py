"""Exact modes tabulated on a fine x0 grid: the fast path the environments step with.

Computing exact modes for a new x0 costs milliseconds (:mod:`.modes`); an environment that moves
the support every step needs microseconds. :class:`ModeTable` computes the exact modes once at
every point of a uniform grid of x0 and everything a step needs from them: frequencies, tip values,
load participations, the static-correction coefficients at the tip, and the projection matrices
between neighbouring grid points. The stepper then treats the support or block as sitting at the
nearest grid point (quantization; no interpolation, so every step is the exact solution for a beam
with the support at a grid point) and, when it moves by k cells, applies the k projections between
neighbours in turn: the state follows the support through every intermediate position, which is
what a physically continuous sweep converges to. The grid spacing (default l / 1000 over the range)
bounds the position error by half a cell; ``benchmarks/physics_speed.py`` measures what it costs in
tip deflection against the exact solver.

Built tables are cached on disk (:func:`cache_dir`, one ``table-{kind}-{digest}.npz`` per model and
grid, a few MB each). Each file records the key it was built for and a sha256 of its arrays; a file
that is damaged (empty, truncated, bit-flipped), foreign (another key) or stale (another format) is
reported in a warning naming it and rebuilt. Files are written to a temporary file, fsynced and
renamed into place (a failed write leaves nothing behind), and the cache is bounded: after each write
the least recently used tables are deleted until the folder holds at most ``$BEAM_ENV_CACHE_MAX_MB``
(default :data:`DEFAULT_CACHE_MAX_MB`) of tables. :func:`clear_cache` (or deleting the folder)
empties it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import warnings
from collections.abc import Callable
from dataclasses import asdict, dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from beam_env._deprecation import moved_names

from . import modal_step
from .modes import compute_modes, mass_inner_product, static_deflection_parts, validate_x0, x0_limits
from .params import BeamParams, PhysicsOptions

__all__ = [
    "DEFAULT_CACHE_MAX_MB",
    "ModeTable",
    "TableCacheWarning",
    "TabulatedStepper",
    "TABLE_VERSION",
    "cache_dir",
    "clear_cache",
    "megabytes_from_env",
    "payload_projection",
]

TABLE_VERSION = 2
"""Format of the cached files (2: each file records its key and the sha256 of its arrays)."""
RENDER_POINTS = 41
DEFAULT_CACHE_MAX_MB = 1024.0
"""Default bound of the disk cache, MB (``$BEAM_ENV_CACHE_MAX_MB`` overrides it)."""


_CACHE_FILES = ("table-*.npz", "block-*.npz", "strain-*.npz")
"""The files of the disk cache: mode tables, block matrices, strain tables (:mod:`.strain`)."""
_CACHE_PATTERNS = (*_CACHE_FILES, *(f".{p.split('*')[0]}*.tmp*" for p in _CACHE_FILES))


class TableCacheWarning(UserWarning):
    """A cached table file that could not be used (it is rebuilt) or written."""


def cache_dir() -> Path:
    """Where built tables are cached: ``$BEAM_ENV_CACHE`` or ``~/.cache/beam_env``."""
    root = os.environ.get("BEAM_ENV_CACHE")
    if root:
        return Path(root)
    return Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "beam_env"


def megabytes_from_env(name: str, default_mb: float) -> float:
    """A bound in bytes from the environment variable ``name`` (megabytes; unset or empty: the default).

    Parameters
    ----------
    name : str
        The environment variable.
    default_mb : float
        The default, MB.

    Returns
    -------
    float
        The bound, bytes.

    Raises
    ------
    ValueError
        Naming the variable, if it is not a number >= 0.
    """
    text = os.environ.get(name)
    if text is None or text == "":
        return default_mb * 1e6
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not value >= 0:
        raise ValueError(f"{name} must be a number of megabytes >= 0, got {text!r}")
    return value * 1e6


def cache_max_bytes() -> float:
    """The disk cache's bound in bytes, from ``$BEAM_ENV_CACHE_MAX_MB``.

    Raises
    ------
    ValueError
        Naming the variable, if it is bad.
    """
    return megabytes_from_env("BEAM_ENV_CACHE_MAX_MB", DEFAULT_CACHE_MAX_MB)


def clear_cache() -> int:
    """Delete every cached table (and leftover temporary file) in :func:`cache_dir`.

    Returns
    -------
    int
        The count.
    """
    n = 0
    folder = cache_dir()
    paths = [p for pattern in _CACHE_PATTERNS for p in folder.glob(pattern)]
    for path in paths:
        path.unlink(missing_ok=True)
        n += 1
    return n


def _checksum(arrays: dict[str, NDArray]) -> str:
    """sha256 over the arrays' names, dtypes, shapes and bytes, in a fixed order."""
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}:{a.dtype.str}:{a.shape};".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _prune(folder: Path, keep: Path) -> None:
    """Delete the least recently used tables until the folder holds at most cache_max_bytes()."""
    try:
        limit = cache_max_bytes()
        files = []
        for f in (p for pattern in _CACHE_FILES for p in folder.glob(pattern)):
            try:
                st = f.stat()
            except OSError:
                continue
            files.append((st.st_mtime, st.st_size, f))
        total = sum(size for _, size, _ in files)
        for _, size, f in sorted(files):
            if total <= limit:
                break
            if f == keep:
                continue
            f.unlink(missing_ok=True)
            total -= size
    except OSError:
        pass  # pruning is best effort


def _write_atomically(path: Path, arrays: dict[str, NDArray]) -> None:
    """np.savez into a temporary file beside ``path``, fsync, rename; the temporary file is removed
    whatever fails."""
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as handle:
            np.savez(handle, **arrays)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _read_arrays(path: Path, key: str, names: tuple[str, ...]) -> tuple[dict[str, NDArray] | None, str]:
    """The arrays ``names`` of a cached file, or (None, what is wrong with it)."""
    try:
        with np.load(path, allow_pickle=False) as data:
            files = set(data.files)
            if "__key__" not in files or "__checksum__" not in files:
                return None, "stale file (it records no key and checksum: an older format)"
            if str(data["__key__"]) != key:
                return None, "foreign file (it was built for another model, grid or format)"
            missing = [n for n in names if n not in files]
            if missing:
                return None, f"damaged file (no arrays {missing})"
            arrays = {name: data[name] for name in names}
            checksum = str(data["__checksum__"])
    except Exception as exc:  # noqa: BLE001 - a damaged zip raises EOFError, BadZipFile, zlib.error, ...
        return None, f"damaged file ({type(exc).__name__}: {exc})"
    if _checksum(arrays) != checksum:
        return None, "damaged file (its arrays do not match the checksum it records)"
    return arrays, ""


def cached_arrays(
    prefix: str,
    key_parts: list[Any],
    names: tuple[str, ...],
    compute: Callable[[], dict[str, NDArray]],
    what: str,
    use_cache: bool = True,
) -> dict[str, NDArray]:
    """Arrays cached on disk beside the mode tables: read them, or compute and write them.

    The file is ``{prefix}-{digest}.npz`` in :func:`cache_dir`, recording its key and the sha256 of
    its arrays, as the tables' files do: a damaged, foreign or stale file is reported in a
    :class:`TableCacheWarning` and rebuilt; the write is atomic, a failed one only warns, and the
    folder is pruned to its bound after it.

    Parameters
    ----------
    prefix : str
        The file name's start (one of the patterns of the cache: ``block-...``, ``strain-...``).
    key_parts : list
        What the arrays depend on (JSON-serializable); :data:`TABLE_VERSION` is added.
    names : tuple of str
        The arrays' names.
    compute : callable
        Returns the arrays (a dict with ``names``) when the file cannot be used.
    what : str
        The arrays' name in the warnings.
    use_cache : bool, optional
        Read and write the file (False: just compute).

    Returns
    -------
    dict of str to ndarray
    """
    if not use_cache:
        return compute()
    key = json.dumps([prefix, TABLE_VERSION, *key_parts], sort_keys=True)
    path = cache_dir() / f"{prefix}-{hashlib.sha256(key.encode()).hexdigest()[:20]}.npz"
    if path.exists():
        arrays, problem = _read_arrays(path, key, names)
        if arrays is not None:
            return arrays
        warnings.warn(
            f"{path}: {problem}; the cached {what} are rebuilt (and the file replaced)",
            TableCacheWarning,
            stacklevel=3,
        )
    arrays = compute()
    out = dict(arrays)
    out["__key__"] = np.array(key)
    out["__checksum__"] = np.array(_checksum(arrays))
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        _write_atomically(path, out)
    except OSError as exc:  # a read-only or full cache is not an error
        warnings.warn(
            f"{path}: cannot write the cache ({exc}); continuing without it", TableCacheWarning, stacklevel=3
        )
    else:
        _prune(path.parent, keep=path)
    return arrays


@dataclass(frozen=True)
class ModeTable:
    """Exact modal data of one model on a uniform x0 grid.

    G grid points, n modes, R render points.

    Attributes
    ----------
    params, kind, n_modes : BeamParams, str, int
        The model.
    x0 : ndarray, shape (G,)
        Grid, m.
    omega : ndarray, shape (G, n)
        Natural frequencies, rad/s.
    tip : ndarray, shape (G, n)
        Mode values at x = l.
    gamma : ndarray, shape (G, n, 2)
        Participations of accel and theta_ddot (``ModeSet.participation``).
    residual : ndarray, shape (G, 2)
        Static-correction coefficients of the tip deflection per unit accel / theta_ddot.
    block_gamma : ndarray, shape (G, n)
        Block participation (model 2; zeros for model 1).
    p_up, p_down : ndarray, shape (G-1, n, n)
        Projection from grid point i onto i+1; p_down: from i+1 onto i.
    render_x : ndarray, shape (R,)
        Points for drawing the beam.
    render_shapes : ndarray, shape (G, R, n)
        The mode shapes at render_x.
    render_static : ndarray, shape (G, R, 2)
        Static-correction shapes at render_x per unit accel / theta_ddot.
    """

    params: BeamParams
    kind: str
    n_modes: int
    x0: NDArray[np.float64]
    omega: NDArray[np.float64]
    tip: NDArray[np.float64]
    gamma: NDArray[np.float64]
    residual: NDArray[np.float64]
    block_gamma: NDArray[np.float64]
    p_up: NDArray[np.float64]
    p_down: NDArray[np.float64]
    render_x: NDArray[np.float64]
    render_shapes: NDArray[np.float64]
    render_static: NDArray[np.float64]

    _ARRAYS = (
        "x0",
        "omega",
        "tip",
        "gamma",
        "residual",
        "block_gamma",
        "p_up",
        "p_down",
        "render_x",
        "render_shapes",
        "render_static",
    )

    @property
    def spacing(self) -> float:
        """Grid spacing, m."""
        return float(self.x0[1] - self.x0[0])

    def index(self, x0: float | NDArray[np.float64]) -> NDArray[np.int64] | int:
        """Nearest grid index of x0 (clipped to the grid).

        Parameters
        ----------
        x0 : float or ndarray
            Support or block positions, m.

        Returns
        -------
        int or ndarray of int
            An int for a scalar ``x0``.
        """
        i = np.rint((np.asarray(x0, dtype=float) - self.x0[0]) / self.spacing).astype(np.int64)
        i = np.clip(i, 0, self.x0.size - 1)
        return int(i) if i.ndim == 0 else i

    def block_matrices(self, use_cache: bool = True) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Block coupling matrices of the moving-mass option (computed on demand).

        They depend on the mode shapes and masses only, so a table made by :meth:`with_stiffness`
        shares its source's. Computed once per process (kept on the table) and cached on disk
        beside the tables (``block-{kind}-{digest}.npz``, with its key and checksum, as the tables;
        a damaged file is rebuilt with a :class:`TableCacheWarning`).

        Parameters
        ----------
        use_cache : bool, optional
            Read and write the disk cache.

        Returns
        -------
        G, H : ndarray, shape (G, n, n)
            :meth:`~beam_env.physics.modes.ModeSet.block_matrices` at every grid point.
        """
        source = self.__dict__.get("_shape_source", self)
        held = source.__dict__.get("_block_matrices")
        if held is not None:
            return held

        def compute() -> dict[str, NDArray]:
            modes = compute_modes(source.params, source.kind, source.x0, source.n_modes)[0]
            first, second = modes.block_matrices()
            return {"first": first, "second": second}

        arrays = cached_arrays(
            f"block-{source.kind}",
            [
                asdict(source.params),
                float(source.x0[0]),
                float(source.x0[-1]),
                int(source.x0.size),
                source.n_modes,
            ],
            ("first", "second"),
            compute,
            "block matrices",
            use_cache,
        )
        held = (arrays["first"], arrays["second"])
        object.__setattr__(source, "_block_matrices", held)
        return held

    def transport_matrix(self) -> NDArray[np.float64]:
        """The modes' transport matrix ``G_kj = <phi_k, d phi_j / d x0>`` (mass inner product) at every
        grid point, 1/m (the moving-support option, :func:`~beam_env.physics.modal_step.transport_step`).

        From the projections between neighbouring grid points: ``p_up[i] = I - dx G(x_{i + 1/2}) +
        O(dx^2)`` with an O(dx^2) part that is symmetric, so ``G(x_{i + 1/2}) = -(p_up - p_up^T) /
        (2 dx)`` to O(dx^2); a grid point takes the mean of its two cells (an end its one cell). G
        depends on the mode shapes and masses only: a :meth:`with_stiffness` table shares its
        source's. Computed once per table (kept on it).

        Returns
        -------
        ndarray, shape (G, n, n)
            Skew-symmetric at every grid point.
        """
        source = self.__dict__.get("_shape_source", self)
        held = source.__dict__.get("_transport_matrix")
        if held is not None:
            return held
        cells = -(source.p_up - np.swapaxes(source.p_up, 1, 2)) / (2.0 * source.spacing)
        g = np.empty((source.x0.size, source.n_modes, source.n_modes))
        g[1:-1] = 0.5 * (cells[1:] + cells[:-1])
        g[0], g[-1] = cells[0], cells[-1]
        g.setflags(write=False)
        object.__setattr__(source, "_transport_matrix", g)
        return g

    def with_stiffness(self, params: BeamParams) -> ModeTable:
        """The exact table of this beam with another flexural rigidity and damping ratio.

        Scaling EI by ``s`` leaves the eigenproblem's every term but the stiffness as it is (the
        supports, the block and the payload enter through masses and kinematic constraints), so the
        mass-normalized modes, participations and projections are the same, the frequencies are
        ``sqrt(s)`` times these, and every static deflection (the static correction) is ``1 / s``
        times. The damping ratio enters only the step matrices. No mode is recomputed, so this costs
        microseconds; ``tests/physics/test_stiffness_scaling.py`` holds it to :meth:`build`.

        Parameters
        ----------
        params : BeamParams
            This table's parameters with other ``youngs_modulus`` (or ``area_moment``) and
            ``damping_ratio``; every other field must be equal.

        Returns
        -------
        ModeTable
            Its arrays shared with this table where they are equal.

        Raises
        ------
        ValueError
            If ``params`` differs from this table's in anything else.
        """
        if not isinstance(params, BeamParams):
            raise ValueError(f"params must be a BeamParams, got {type(params).__name__}")
        free = ("youngs_modulus", "area_moment", "damping_ratio")
        other = [f for f in asdict(params) if f not in free and getattr(params, f) != getattr(self.params, f)]
        if other:
            raise ValueError(
                f"with_stiffness changes only EI and the damping ratio; params differ in {other}"
            )
        source = self.__dict__.get("_shape_source", self)
        s = params.flexural_rigidity / source.params.flexural_rigidity
        table = dataclasses.replace(
            source,
            params=params,
            omega=source.omega * np.sqrt(s),
            residual=source.residual / s,
            render_static=source.render_static / s,
        )
        object.__setattr__(table, "_shape_source", source)
        return table

    def step_matrices(self, h: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Exact step matrices for a step h (see :mod:`.modal_step`).

        Parameters
        ----------
        h : float
            Step, s.

        Returns
        -------
        phi : ndarray, shape (G, n, 2, 2)
        g : ndarray, shape (G, n, 2, p + 1)
        """
        return modal_step.oscillator_step(self.omega, self.params.damping_ratio, h)

    # ------------------------------------------------------------------ construction
    @classmethod
    def build(
        cls,
        params: BeamParams,
        kind: str,
        x0_range: tuple[float, float],
        n_modes: int = 8,
        n_grid: int = 1001,
        use_cache: bool = True,
    ) -> ModeTable:
        """Compute (or load from the disk cache) the table for x0 in ``x0_range`` (m, inclusive).

        Parameters
        ----------
        params : BeamParams
            The physical parameters.
        kind : {"support", "mass"}
            The model.
        x0_range : (float, float)
            The grid's ends, m (inclusive).
        n_modes : int, optional
            Number of modes.
        n_grid : int, optional
            Number of grid points.
        use_cache : bool, optional
            Read and write the disk cache (:func:`cache_dir`).

        Returns
        -------
        ModeTable

        Raises
        ------
        ValueError
            If the range is not inside the model's x0 limits, or n_grid < 2.
        """
        lo, hi = (float(v) for v in x0_range)
        validate_x0(params, kind, np.array([lo, hi]), name="x0_range")
        if not hi > lo:
            raise ValueError(f"x0_range must have low < high, got {x0_range!r}")
        if int(n_grid) != n_grid or n_grid < 2:
            raise ValueError(f"n_grid must be an integer >= 2, got {n_grid!r}")
        key = json.dumps(
            [
                TABLE_VERSION,
                asdict(params),
                kind,
                lo,
                hi,
                int(n_modes),
                int(n_grid),
                modal_step.LOBATTO_DEGREE,
            ],
            sort_keys=True,
        )
        digest = hashlib.sha256(key.encode()).hexdigest()[:20]
        path = cache_dir() / f"table-{kind}-{digest}.npz"
        if use_cache and path.exists():
            arrays, problem = cls._read(path, key)
            if arrays is not None:
                try:
                    os.utime(path)  # recently used: the last to be pruned
                except OSError:
                    pass
                return cls(params, kind, int(n_modes), **arrays)
            warnings.warn(
                f"{path}: {problem}; the cached mode table is rebuilt (and the file replaced)",
                TableCacheWarning,
                stacklevel=2,
            )
        table = cls._compute(params, kind, lo, hi, int(n_modes), int(n_grid))
        if use_cache:
            arrays = {name: getattr(table, name) for name in cls._ARRAYS}
            arrays["__key__"] = np.array(key)
            arrays["__checksum__"] = np.array(_checksum({n: arrays[n] for n in cls._ARRAYS}))
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
                _write_atomically(path, arrays)
            except OSError as exc:  # a read-only or full cache is not an error
                warnings.warn(
                    f"{path}: cannot write the mode table cache ({exc}); continuing without it",
                    TableCacheWarning,
                    stacklevel=2,
                )
            else:
                _prune(path.parent, keep=path)
        return table

    @classmethod
    def _read(cls, path: Path, key: str) -> tuple[dict[str, NDArray] | None, str]:
        """The arrays of a cached file, or (None, what is wrong with it)."""
        return _read_arrays(path, key, cls._ARRAYS)

    @classmethod
    def _compute(cls, params: BeamParams, kind: str, lo: float, hi: float, n: int, n_grid: int) -> ModeTable:
        grid = np.linspace(lo, hi, n_grid)
        sets = compute_modes(params, kind, grid, n)
        # compute_modes groups by member structure; blocks at the beam's very ends form own groups
        order = np.concatenate([ms.x0 for ms in sets])
        if not np.array_equal(np.sort(order), order) or len(sets) != 1:
            raise ValueError(
                "x0_range must keep the block off the beam's ends (strictly inside "
                f"{x0_limits(params, kind)}) so one member structure covers the grid"
            )
        ms = sets[0]
        omega = ms.omega
        tip = ms.tip()
        gamma = ms.participation()
        render_x = np.linspace(0.0, params.length, RENDER_POINTS)
        unit_tip = np.empty((n_grid, 2))
        render_static = np.empty((n_grid, RENDER_POINTS, 2))
        for i, x0 in enumerate(grid):
            parts = static_deflection_parts(params, kind, float(x0), render_x)  # (2, R)
            render_static[i] = parts.T
            unit_tip[i] = parts[:, -1]
        render_shapes = ms.shape(render_x)  # (G, R, n)
        # static correction: exact static minus what the kept modes carry statically
        residual = unit_tip + np.einsum("gn,gnc->gc", tip, gamma / omega[:, :, None] ** 2)
        render_static = render_static + np.einsum(
            "grn,gnc->grc", render_shapes, gamma / omega[:, :, None] ** 2
        )
        lower, upper = _slice(ms, slice(0, n_grid - 1)), _slice(ms, slice(1, n_grid))
        p_up = mass_inner_product(upper, lower)
        p_down = mass_inner_product(lower, upper)
        return cls(
            params,
            kind,
            n,
            grid,
            omega,
            tip,
            gamma,
            residual,
            ms.block_participation(),
            p_up,
            p_down,
            render_x,
            render_shapes,
            render_static,
        )


@lru_cache(maxsize=4096)
def payload_projection(
    new: BeamParams, old: BeamParams, kind: str, x0: float, n_modes: int
) -> NDArray[np.float64]:
    """Modal coordinates of ``old``'s modes at x0 in ``new``'s modes (a change of payload).

    ``P[k, j] = <phi_k^new, phi_j^old>`` in the mass inner product of ``new`` (payload included;
    :func:`~beam_env.physics.modes.mass_inner_product`, exact): ``q_new = P q_old`` is the
    M_new-orthogonal projection of the deflection (and, applied to qdot, of the velocity), so the
    beam keeps its shape and velocity as well as ``n`` modes can hold them when the payload mass
    changes at once (a pick or a release). Cached per (new, old, kind, x0, n): exact modes at one x0
    cost milliseconds.

    Parameters
    ----------
    new, old : BeamParams
        The two parameter sets; they may differ in ``tip_mass`` only.
    kind : {"support", "mass"}
        The model.
    x0 : float
        Support or block position, m.
    n_modes : int
        Number of modes n.

    Returns
    -------
    ndarray, shape (n, n)
        P (read-only).

    Raises
    ------
    ValueError
        If ``new`` and ``old`` differ in more than ``tip_mass``.
    """
    if dataclasses.replace(new, tip_mass=old.tip_mass) != old:
        raise ValueError("payload_projection: new and old may differ in tip_mass only")
    a = compute_modes(new, kind, np.array([x0]), n_modes)[0]
    b = compute_modes(old, kind, np.array([x0]), n_modes)[0]
    p = mass_inner_product(a, b)[0]
    p.setflags(write=False)
    return p


def _modal_energy(
    omega: NDArray[np.float64], q: NDArray[np.float64], qdot: NDArray[np.float64]
) -> NDArray[np.float64]:
    """(N,) ``sum (qdot^2 + omega^2 q^2) / 2``: the one expression every energy output uses."""
    return 0.5 * (qdot**2 + (omega * q) ** 2).sum(axis=1)


def _same_projections(a: ModeTable, b: ModeTable) -> bool:
    """Whether two tables have the same projections between neighbouring grid points (bit for bit):
    the move products depend on nothing else. (A table and its :meth:`ModeTable.with_stiffness`
    share them; so do two builds of one table, which the in-process cache may make after an eviction.)"""
    return a.p_up is b.p_up or (
        a.p_up.shape == b.p_up.shape and np.array_equal(a.p_up, b.p_up) and np.array_equal(a.p_down, b.p_down)
    )


def _slice(ms, sl: slice):
    from .modes import MemberChain, ModeSet

    c = ms.chain
    chain = MemberChain(c.lengths[sl], c.masses, c.starts[sl], c.pinned_node, c.flexural_rigidity, c.tip_mass)
    return ModeSet(ms.params, ms.kind, ms.x0[sl], ms.omega[sl], ms.coeffs[sl], chain)


class TabulatedStepper:
    """Exact stepping of N beams at once on a :class:`ModeTable`, with a fixed substep h.

    Every method takes the grid index of each beam's support or block (``idx``, shape (N,)) and
    modal states ``q``, ``qdot`` of shape (N, n); the same code serves one env (N = 1) and the
    vector envs, so both give identical numbers.

    Parameters
    ----------
    table : ModeTable
        The tabulated modes.
    h : float
        Substep, s (> 0). Loads are sampled at ``t + h * nodes`` inside each substep.
    options : PhysicsOptions, optional
        Optional physics (:class:`~beam_env.physics.params.PhysicsOptions`). The centrifugal and
        moving-mass options recompute the step matrices every substep (slower).
    like : TabulatedStepper, optional
        A stepper of a table with the same projections (the same modes: a table and its
        :meth:`ModeTable.with_stiffness`): its move products, which depend on the projections only,
        are shared instead of computed again (the same numbers; 9 MB less for each randomized plant
        of a payload).
    max_speed : float, optional
        The largest support speed, m/s: needed by the moving-support option, whose step is tabulated
        as a polynomial in the speed up to it (:func:`~beam_env.physics.modal_step.transport_step`;
        13 MB per table of 1001 points and 8 modes).

    Raises
    ------
    ValueError
        If ``h`` is not a finite number > 0, the Coriolis or moving-mass option is asked of model 1,
        the moving-support option of model 2, with the centrifugal option, without ``max_speed`` or
        with a support that turns the modes too far in a substep (``max |G| max_speed h > 0.8``), or
        ``like``'s table has other modes.
    """

    MAX_JUMP = 8
    """Moves of up to this many grid cells are applied as one precomputed product."""

    def __init__(
        self,
        table: ModeTable,
        h: float,
        options: PhysicsOptions | None = None,
        like: TabulatedStepper | None = None,
        max_speed: float | None = None,
    ) -> None:
        if like is not None and not _same_projections(like.table, table):
            raise ValueError("like must be a stepper of a table with the same modes (the same projections)")
        if not (np.isfinite(h) and h > 0):
            raise ValueError(f"h must be a finite number > 0, got {h!r}")
        self.table = table
        self.h = float(h)
        self.options = options or PhysicsOptions()
        if table.kind == "support" and (self.options.coriolis or self.options.moving_mass):
            raise ValueError("options coriolis and moving_mass apply to kind='mass' only")
        if self.options.moving_support:
            if table.kind != "support":
                raise ValueError("option moving_support applies to kind='support' only")
            if self.options.centrifugal:
                raise ValueError("option moving_support does not combine with the centrifugal option")
            if max_speed is None or not (np.isfinite(max_speed) and max_speed > 0):
                raise ValueError(
                    f"option moving_support needs max_speed, a finite speed > 0 in m/s, got {max_speed!r}"
                )
        self.nodes = modal_step.lobatto_nodes()
        phi, g = table.step_matrices(self.h)
        # the moving-mass terms as a force on the fast path (PhysicsOptions.moving_mass_step)
        self._mm_force = self.options.moving_mass and self.options.moving_mass_step == "perturbation"
        self._g = g if self._mm_force else None
        # One substep as one matrix product per beam: z' = M w with z = [q, qdot] and
        # w = [q, qdot, accel(nodes), theta_ddot(nodes)] (and theta_dot(nodes) x0_dot with the
        # Coriolis option), M = [A | B | 2 B_c]: A the free propagation, B the forces -gamma @ loads
        # folded into the load integrals, B_c the same for the block's load 2 theta_dot x0_dot.
        n, g_pts = table.n_modes, table.x0.size
        a = np.zeros((g_pts, 2 * n, 2 * n))
        k = np.arange(n)
        for r in range(2):
            for c in range(2):
                a[:, r * n + k, c * n + k] = phi[:, :, r, c]
        # B[(r, k), (c, j)] = -g[k, r, j] gamma[k, c]
        b = -np.einsum("gkrj,gkc->grkcj", g, table.gamma).reshape(g_pts, 2 * n, -1)
        blocks = [a, b]
        if self.options.coriolis:  # 2 B_c: the factor 2 is exact in floating point
            blocks.append(-2.0 * np.einsum("gkrj,gk->grkj", g, table.block_gamma).reshape(g_pts, 2 * n, -1))
        self._m = np.ascontiguousarray(np.concatenate(blocks, axis=2))
        if like is not None:  # the same projections: the same products
            self._kmax, self._jumps = like._kmax, like._jumps
        else:
            self._kmax, self._jumps = self._jump_products(table)
        # the moving support's step, M(v) = M(0) + sum_m (v / max_speed)^m C_m: the C_m stacked as
        # rows (m, 2n) of one matrix per grid point, M(0) the closed-form step self._m
        self._transport: NDArray[np.float64] | None = None
        self.max_speed = None if max_speed is None else float(max_speed)
        if self.options.moving_support:
            coupling = table.transport_matrix()
            _, coefs = modal_step.transport_step(
                table.omega,
                table.params.damping_ratio,
                coupling,
                table.gamma,
                table.spacing,
                self.h,
                self.max_speed,  # type: ignore[arg-type]
                degree=self._transport_degree(coupling),
            )
            self._transport = coefs.reshape(g_pts, -1, coefs.shape[-1])
            self._inv_speed = 1.0 / self.max_speed  # type: ignore[operator]
        self._block_first = self._block_second = None
        if self.options.moving_mass:
            self._block_first, self._block_second = table.block_matrices()
        # quasi-static tip deflection per unit load: the exact static tip per unit accel and
        # theta_ddot (what the static correction adds back to the kept modes' static part), and the
        # kept modes' static tip per unit block load 2 theta_dot x0_dot (the Coriolis load, which
        # the solver carries by the kept modes only)
        w2 = table.omega**2
        self._static_tip = table.residual - np.einsum("gn,gnc->gc", table.tip, table.gamma / w2[:, :, None])
        self._static_coriolis = -(table.tip * table.block_gamma / w2).sum(axis=1)

    def _transport_degree(self, coupling: NDArray[np.float64]) -> int:
        """The moving-support step's degree in the speed, from ``kappa = max |G| max_speed h`` (the
        largest rotation of the modes in a substep; 0.14 on the support tier at 1 m/s and 5 ms, where
        degree 4 fits to 7e-4 of the speed's share and 6 to 1e-5)."""
        kappa = float(np.linalg.norm(coupling, 2, axis=(1, 2)).max()) * self.max_speed * self.h  # type: ignore[operator]
        for limit, degree in ((0.2, modal_step.TRANSPORT_DEGREE), (0.4, 6), (0.8, 8)):
            if kappa <= limit:
                return degree
        raise ValueError(
            f"option moving_support: the support moves too far in a substep for its step's polynomial "
            f"(max |G| x max_speed x h = {kappa:.2f} > 0.8); use more n_substeps"
        )

    def _jump_products(self, table: ModeTable) -> tuple[int, NDArray[np.float64]]:
        """(kmax, jumps): the products of up to ``MAX_JUMP`` neighbouring projections."""
        n, g_pts = table.n_modes, table.x0.size
        # jump[k][i]: the product of the k neighbouring projections from grid point i to i + k
        # (up) and from i + k to i (down), so a move of up to MAX_JUMP cells is one product
        jump_up = [np.zeros((0, n, n)), table.p_up]
        jump_down = [np.zeros((0, n, n)), table.p_down]
        for k in range(2, min(self.MAX_JUMP, g_pts - 1) + 1):
            jump_up.append(table.p_up[k - 1 :] @ jump_up[k - 1][: g_pts - k])
            jump_down.append(jump_down[k - 1][: g_pts - k] @ table.p_down[k - 1 :])
        # all of them in one array, jumps[MAX_JUMP + k, i] = from i to i + k (identity for k = 0,
        # zeros where i + k is off the grid), so a batched move is one gather and one product
        kmax = len(jump_up) - 1
        jumps = np.zeros((2 * kmax + 1, g_pts, n, n))
        jumps[kmax] = np.eye(n)
        for k in range(1, kmax + 1):
            jumps[kmax + k, : g_pts - k] = jump_up[k]
            jumps[kmax - k, k:] = jump_down[k]
        return kmax, jumps

    def _shared_rows(self, rows: Any) -> Any:
        """The rows of the arrays the plants of one set of modes share (the move products, the block
        matrices) for rows of the others: the rows themselves, except on a stack
        (:class:`~beam_env.physics.stacked.StackedStepper`)."""
        return rows

    # ------------------------------------------------------------------ state changes
    def move(
        self,
        idx: NDArray[np.int64],
        target: NDArray[np.int64],
        q: NDArray[np.float64],
        qdot: NDArray[np.float64],
        energy: NDArray[np.float64] | None = None,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Project each state from grid point idx to target through every cell in between.

        The projections between neighbouring cells are applied in order (up to ``MAX_JUMP`` of them
        as one precomputed product).

        Parameters
        ----------
        idx, target : ndarray of int, shape (N,)
            Grid points before and after the move.
        q, qdot : ndarray, shape (N, n)
            Modal states.
        energy : ndarray, shape (N,), optional
            The states' :meth:`energy` before the move if the caller has it (it is computed
            otherwise).

        Returns
        -------
        q, qdot : ndarray, shape (N, n)
            The projected states.
        energy_change : ndarray, shape (N,)
            The energy change, J.
        """
        if len(idx) == 1:  # one beam: the same products, with plain integers for the bookkeeping
            i, j = int(idx[0]), int(target[0])
            if i == j:
                return q, qdot, np.zeros(1)
            e0 = self.energy(idx, q, qdot) if energy is None else energy
            z = np.stack([q, qdot], axis=2)[0]
            kmax = self._kmax
            r = int(self._shared_rows(i))  # the row of the move products
            while i != j:
                k = max(-kmax, min(kmax, j - i))
                z = self._jumps[kmax + k, r] @ z
                i += k
                r += k
            q1, v1 = z[None, :, 0], z[None, :, 1]
            return q1, v1, self.energy(target, q1, v1) - e0
        idx = np.asarray(idx, dtype=np.int64)
        target = np.asarray(target, dtype=np.int64)
        if np.array_equal(idx, target):
            return q, qdot, np.zeros(idx.shape[0])
        e0 = self.energy(idx, q, qdot) if energy is None else energy
        z = np.stack([q, qdot], axis=2)  # (N, n, 2)
        cur = idx.copy()
        rows = self._shared_rows(cur)  # the rows of the move products (cur itself, but on a stack)
        shared = rows is not cur
        kmax = self._kmax
        while True:
            step = np.clip(target - cur, -kmax, kmax)
            if not step.any():
                break
            moving = step != 0
            if moving.all():
                z = self._jumps[kmax + step, rows] @ z
            else:
                z[moving] = self._jumps[kmax + step[moving], rows[moving]] @ z[moving]
            cur = cur + step
            rows = rows + step if shared else cur
        q, qdot = z[:, :, 0], z[:, :, 1]
        return q, qdot, self.energy(target, q, qdot) - e0

    def advance(
        self,
        idx: NDArray[np.int64],
        q: NDArray[np.float64],
        qdot: NDArray[np.float64],
        accel_nodes: NDArray[np.float64],
        theta_ddot_nodes: NDArray[np.float64],
        theta_dot_nodes: NDArray[np.float64] | None = None,
        x0_dot: NDArray[np.float64] | None = None,
        x0_ddot: NDArray[np.float64] | None = None,
        x0_offset: NDArray[np.float64] | None = None,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Advance every beam by one substep h with its support or block at grid point idx.

        Parameters
        ----------
        idx : ndarray of int, shape (N,)
            Grid points.
        q, qdot : ndarray, shape (N, n)
            Modal states.
        accel_nodes, theta_ddot_nodes : ndarray, shape (N, p + 1)
            Loads at ``t + h * nodes``.
        theta_dot_nodes : ndarray, shape (N, p + 1), optional
            Needed by the centrifugal and Coriolis options.
        x0_dot, x0_ddot : ndarray, shape (N,), optional
            Actuator velocity and acceleration (Coriolis and moving-mass options); with the
            moving-support option, x0_dot is the substep's mean speed.
        x0_offset : ndarray, shape (N,), optional
            The moving-support option: the support's position at the substep's middle, in grid cells
            from idx (in [-1/2, 1/2]); a moving support's step is interpolated linearly between idx
            and its neighbour there (default 0: at idx).

        Returns
        -------
        q, qdot : ndarray, shape (N, n)
            The states after the substep.

        Raises
        ------
        ValueError
            If an option's inputs are missing, or the centrifugal term destabilizes a beam.
        """
        t = self.table
        opts = self.options
        if opts.coriolis and (theta_dot_nodes is None or x0_dot is None):
            raise ValueError("the coriolis option needs theta_dot_nodes and x0_dot")
        if not (opts.centrifugal or opts.moving_mass) or (self._mm_force and not opts.centrifugal):
            n = q.shape[1]
            if q.shape[0] == 1 and not self._mm_force:
                moving = opts.coriolis or self._transport is not None
                xd = float(np.asarray(x0_dot).reshape(-1)[0]) if moving and x0_dot is not None else 0.0
                z = self.advance_one(
                    int(idx[0]),
                    q[0],
                    qdot[0],
                    accel_nodes[0],
                    theta_ddot_nodes[0],
                    None if theta_dot_nodes is None else theta_dot_nodes[0],
                    xd,
                    0.0 if x0_offset is None else float(np.asarray(x0_offset).reshape(-1)[0]),
                )
                return z[None, :n], z[None, n:]
            parts = [q, qdot, accel_nodes, theta_ddot_nodes]
            if opts.coriolis:
                parts.append(theta_dot_nodes * np.asarray(x0_dot)[:, None])  # type: ignore[operator]
            w = np.concatenate(parts, axis=1)[:, :, None]
            z = (self._m[idx] @ w)[:, :, 0]
            if self._transport is not None and x0_dot is not None:
                self._add_transport(z, idx, w, np.asarray(x0_dot, dtype=np.float64), x0_offset)
            if self._mm_force:
                self._add_mm_force(z, idx, q, qdot, x0_dot, x0_ddot)
            return z[:, :n], z[:, n:]
        gamma = t.gamma[idx]  # (N, n, 2)
        force = -(
            gamma[:, :, 0, None] * accel_nodes[:, None, :]
            + gamma[:, :, 1, None] * theta_ddot_nodes[:, None, :]
        )
        if opts.coriolis:
            force = (
                force
                - t.block_gamma[idx][:, :, None]
                * (2.0 * theta_dot_nodes * np.asarray(x0_dot)[:, None])[:, None, :]
            )
        # slow path: per-beam matrices
        if opts.centrifugal and theta_dot_nodes is None:
            raise ValueError("the centrifugal option needs theta_dot_nodes")
        zeta = t.params.damping_ratio
        q_out, v_out = np.empty_like(q), np.empty_like(qdot)
        mid = len(self.nodes) // 2
        for b in range(q.shape[0]):
            omega = t.omega[idx[b]]
            omega2 = omega**2
            if opts.centrifugal:
                omega2 = omega2 - theta_dot_nodes[b, mid] ** 2
                if np.any(omega2 <= 0):
                    raise ValueError(
                        "theta_dot exceeds the fundamental frequency: the centrifugal term destabilizes"
                    )
            xd = 0.0 if x0_dot is None else float(x0_dot[b])
            xdd = 0.0 if x0_ddot is None else float(x0_ddot[b])
            if opts.moving_mass and (xd != 0.0 or xdd != 0.0):
                gm, hm = self._block_first[idx[b]], self._block_second[idx[b]]
                stiffness = np.diag(omega2) + xdd * gm + xd**2 * hm
                damping = np.diag(2.0 * zeta * omega) + 2.0 * xd * gm
                q_out[b], v_out[b] = modal_step.coupled_step(
                    q[b], qdot[b], stiffness, damping, self.h, force[b]
                )
            else:
                w = np.sqrt(omega2)
                phi, g = modal_step.oscillator_step(w, zeta * omega / w, self.h)
                q_out[b], v_out[b] = modal_step.propagate(q[b], qdot[b], phi, g, force[b])
        return q_out, v_out

    def _speed_share(self, x0_dot: Any) -> Any:
        """``x0_dot / max_speed`` (a float or an array), checked to be at most 1 in size."""
        s = x0_dot * self._inv_speed
        if not (abs(s) <= 1.0 + 1e-9 if isinstance(s, float) else (np.abs(s) <= 1.0 + 1e-9).all()):
            raise ValueError(
                f"x0_dot exceeds the moving-support step's max_speed {self.max_speed} m/s: "
                f"got {float(np.abs(x0_dot).max())!r}"
            )
        return s

    def _transport_rows(
        self,
        rows: NDArray[np.int64],
        w: NDArray[np.float64],
        s: NDArray[np.float64],
        held: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """The step (M, 2n) at grid rows ``rows`` of supports moving at ``s`` max_speed: the held step
        ``self._m`` (``held``, if the caller has it) plus ``sum_m s^m C_m`` (Horner), applied to ``w``
        (M, W, 1)."""
        if held is None:
            held = (self._m[rows] @ w)[:, :, 0]
        y = (self._transport[rows] @ w)[:, :, 0].reshape(rows.size, -1, held.shape[1])  # type: ignore[index]
        acc = y[:, -1]
        for m in range(y.shape[1] - 2, -1, -1):
            acc = y[:, m] + s[:, None] * acc
        return held + s[:, None] * acc

    def _add_transport(
        self,
        z: NDArray[np.float64],
        idx: NDArray[np.int64],
        w: NDArray[np.float64],
        xd: NDArray[np.float64],
        offset: NDArray[np.float64] | None,
    ) -> None:
        """Replace the held step ``z`` (N, 2n) of the beams whose support moves by the moving support's
        step, in place (``w``: (N, W, 1)): at idx, or interpolated linearly toward the neighbour on
        the offset's side."""
        moving = np.flatnonzero(xd != 0.0)
        if moving.size == 0:
            return
        s = self._speed_share(xd[moving])
        rows, wm = idx[moving], w[moving]
        step = self._transport_rows(rows, wm, s, z[moving])  # z holds their held step
        if offset is not None:
            a = np.asarray(offset, dtype=np.float64)[moving]
            side = np.flatnonzero(a != 0.0)
            if side.size:
                other = self._transport_rows(rows[side] + np.where(a[side] > 0.0, 1, -1), wm[side], s[side])
                fa = np.abs(a[side])[:, None]
                step[side] = step[side] + fa * (other - step[side])
        z[moving] = step

    def _mm_modal_force(
        self, gm: NDArray, hm: NDArray, xd: NDArray, xdd: NDArray, q: NDArray, qdot: NDArray
    ) -> NDArray[np.float64]:
        """(S, n) ``-(x0_ddot G + x0_dot^2 H) q - 2 x0_dot G q_dot``: the moving-mass terms as a force."""
        k = xdd[:, None, None] * gm + (xd * xd)[:, None, None] * hm
        return -((k @ q[:, :, None])[:, :, 0] + 2.0 * xd[:, None] * (gm @ qdot[:, :, None])[:, :, 0])

    def _add_mm_force(
        self,
        z: NDArray[np.float64],
        idx: NDArray[np.int64],
        q: NDArray[np.float64],
        qdot: NDArray[np.float64],
        x0_dot: NDArray[np.float64] | None,
        x0_ddot: NDArray[np.float64] | None,
    ) -> None:
        """Add the moving-mass force's response to the loads' step ``z`` (N, 2n), in place
        (``moving_mass_step="perturbation"``).

        Heun's method: the force of the moving beams at the substep's start and at the end
        predicted with it held, interpolated linearly in time at the Lobatto nodes and integrated
        exactly by the modal step's load weights.
        """
        n = q.shape[1]
        xd = np.zeros(q.shape[0]) if x0_dot is None else np.asarray(x0_dot, dtype=np.float64)
        xdd = np.zeros(q.shape[0]) if x0_ddot is None else np.asarray(x0_ddot, dtype=np.float64)
        moving = np.flatnonzero((xd != 0.0) | (xdd != 0.0))
        if moving.size == 0:
            return
        i = idx[moving]
        f = self._shared_rows(i)
        gm, hm, g = self._block_first[f], self._block_second[f], self._g[i]  # type: ignore[index]
        xd_m, xdd_m = xd[moving], xdd[moving]
        s = self.nodes  # (p + 1,) in [0, 1]
        f0 = self._mm_modal_force(gm, hm, xd_m, xdd_m, q[moving], qdot[moving])

        def response(f_start: NDArray, f_end: NDArray) -> NDArray:
            nodes = f_start[:, :, None] * (1.0 - s) + f_end[:, :, None] * s  # (S, n, p + 1)
            return np.einsum("bkrj,bkj->brk", g, nodes).reshape(moving.size, 2 * n)

        pred = z[moving] + response(f0, f0)
        f1 = self._mm_modal_force(gm, hm, xd_m, xdd_m, pred[:, :n], pred[:, n:])
        z[moving] = z[moving] + response(f0, f1)

    def advance_one(
        self,
        i: int,
        q: NDArray[np.float64],
        qdot: NDArray[np.float64],
        accel_nodes: NDArray[np.float64],
        theta_ddot_nodes: NDArray[np.float64],
        theta_dot_nodes: NDArray[np.float64] | None = None,
        x0_dot: float = 0.0,
        x0_offset: float = 0.0,
    ) -> NDArray[np.float64]:
        """:meth:`advance` of one beam at grid point i (no centrifugal or moving-mass option).

        Parameters
        ----------
        i : int
            Grid point.
        q, qdot : ndarray, shape (n,)
            Modal state.
        accel_nodes, theta_ddot_nodes, theta_dot_nodes : ndarray, shape (p + 1,)
            The loads.
        x0_dot : float, optional
            Actuator velocity, m/s (the Coriolis and moving-support options; the substep's mean).
        x0_offset : float, optional
            The moving-support option's offset of the substep's midpoint from i (see :meth:`advance`).

        Returns
        -------
        ndarray, shape (2n,)
            ``[q, qdot]`` after the substep, the same numbers :meth:`advance` gives.
        """
        if self.options.coriolis:
            if theta_dot_nodes is None:
                raise ValueError("the coriolis option needs theta_dot_nodes")
            w = np.concatenate((q, qdot, accel_nodes, theta_ddot_nodes, theta_dot_nodes * x0_dot))
        else:
            w = np.concatenate((q, qdot, accel_nodes, theta_ddot_nodes))
        if self._transport is None or x0_dot == 0.0:
            return self._m[i] @ w
        # the operations of _add_transport on one beam
        s = self._speed_share(x0_dot)
        z = self._transport_one(i, w, s)
        if x0_offset != 0.0:
            other = self._transport_one(i + (1 if x0_offset > 0.0 else -1), w, s)
            z = z + abs(x0_offset) * (other - z)
        return z

    def _transport_one(self, i: int, w: NDArray[np.float64], s: float) -> NDArray[np.float64]:
        """:meth:`_transport_rows` of one beam."""
        held = self._m[i] @ w
        y = (self._transport[i] @ w).reshape(-1, held.shape[0])  # type: ignore[index]
        acc = y[-1]
        for m in range(y.shape[0] - 2, -1, -1):
            acc = y[m] + s * acc
        return held + s * acc

    # ------------------------------------------------------------------ outputs
    def tip_deflection(
        self,
        idx: NDArray[np.int64],
        q: NDArray[np.float64],
        accel: NDArray[np.float64],
        theta_ddot: NDArray[np.float64],
    ) -> NDArray[np.float64]:
        """Tip deflection y(l), m, with the static (mode-acceleration) correction.

        Parameters
        ----------
        idx : ndarray of int, shape (N,)
            Grid points.
        q : ndarray, shape (N, n)
            Modal displacements.
        accel, theta_ddot : ndarray, shape (N,)
            The loads.

        Returns
        -------
        ndarray, shape (N,)
        """
        res = self.table.residual[idx]
        return (self.table.tip[idx] * q).sum(axis=1) + res[:, 0] * accel + res[:, 1] * theta_ddot

    @property
    def static_tip_coefficients(self) -> NDArray[np.float64]:
        """The quasi-static tip deflection per unit load at each grid point, shape (n_grid, 2):
        ``y_qs = c[:, 0] accel + c[:, 1] theta_ddot`` (:meth:`static_tip`)."""
        return self._static_tip

    @property
    def static_coriolis_coefficients(self) -> NDArray[np.float64]:
        """The quasi-static tip deflection per unit Coriolis load (m/s^2) at each grid point, shape
        (n_grid,) (:meth:`static_tip`)."""
        return self._static_coriolis

    def static_tip(
        self,
        idx: NDArray[np.int64],
        accel: NDArray[np.float64],
        theta_ddot: NDArray[np.float64],
        coriolis_load: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """Quasi-static tip deflection y_qs, m: the beam at rest in equilibrium under the loads.

        ``tip_deflection - static_tip`` is the vibration about the equilibrium.

        Parameters
        ----------
        idx : ndarray of int, shape (N,)
            Grid points.
        accel, theta_ddot : ndarray, shape (N,)
            ``accel`` (``g cos(theta) + a_B^t``) and ``theta_ddot`` enter through the exact static
            tip deflection of the model at grid point idx
            (:func:`~beam_env.physics.modes.static_deflection`, recovered from the table as the
            static correction plus the kept modes' static part).
        coriolis_load : ndarray, shape (N,), optional
            The block's ``2 theta_dot x0_dot``, m/s^2, model 2: enters through the kept modes'
            static response, which is how the solver carries that load (it has no static
            correction).

        Returns
        -------
        ndarray, shape (N,)
        """
        if idx.shape[0] == 1:  # one beam: slicing is cheaper than gathering (the same numbers)
            idx = slice(int(idx[0]), int(idx[0]) + 1)  # type: ignore[assignment]
        s = self._static_tip[idx]
        y = s[:, 0] * accel + s[:, 1] * theta_ddot
        if coriolis_load is not None:
            y = y + self._static_coriolis[idx] * coriolis_load
        return y

    def tip_velocity(self, idx: NDArray[np.int64], qdot: NDArray[np.float64]) -> NDArray[np.float64]:
        """Tip velocity of the kept modes, m/s (the static correction's rate is left out).

        Parameters
        ----------
        idx : ndarray of int, shape (N,)
            Grid points.
        qdot : ndarray, shape (N, n)
            Modal velocities.

        Returns
        -------
        ndarray, shape (N,)
        """
        return (self.table.tip[idx] * qdot).sum(axis=1)

    def outputs(
        self,
        idx: NDArray[np.int64],
        q: NDArray[np.float64],
        qdot: NDArray[np.float64],
        accel: NDArray[np.float64],
        theta_ddot: NDArray[np.float64],
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Tip deflection, tip velocity and energy, with shared table reads.

        The same expressions as :meth:`tip_deflection`, :meth:`tip_velocity` and :meth:`energy`,
        bit for bit; one beam reads its table rows by slicing, which is cheaper than gathering.

        Parameters
        ----------
        idx : ndarray of int, shape (N,)
            Grid points.
        q, qdot : ndarray, shape (N, n)
            Modal states.
        accel, theta_ddot : ndarray, shape (N,)
            The loads.

        Returns
        -------
        tip, tip_velocity, energy : ndarray, shape (N,)
        """
        t = self.table
        if idx.shape[0] == 1:
            sl = slice(int(idx[0]), int(idx[0]) + 1)
            tip, res, omega = t.tip[sl], t.residual[sl], t.omega[sl]
        else:
            tip, res, omega = t.tip[idx], t.residual[idx], t.omega[idx]
        y = (tip * q).sum(axis=1) + res[:, 0] * accel + res[:, 1] * theta_ddot
        v = (tip * qdot).sum(axis=1)
        return y, v, _modal_energy(omega, q, qdot)

    def energy(
        self, idx: NDArray[np.int64], q: NDArray[np.float64], qdot: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Modal energy ``sum (qdot^2 + omega^2 q^2) / 2``, J.

        Parameters
        ----------
        idx : ndarray of int, shape (N,)
            Grid points.
        q, qdot : ndarray, shape (N, n)
            Modal states.

        Returns
        -------
        ndarray, shape (N,)
        """
        if len(idx) == 1:
            return _modal_energy(self.table.omega[int(idx[0]) : int(idx[0]) + 1], q, qdot)
        return _modal_energy(self.table.omega[idx], q, qdot)

    def deflection_curve(
        self,
        idx: NDArray[np.int64],
        q: NDArray[np.float64],
        accel: NDArray[np.float64],
        theta_ddot: NDArray[np.float64],
    ) -> NDArray[np.float64]:
        """Deflection at ``table.render_x``, m, with the static correction.

        Parameters
        ----------
        idx : ndarray of int, shape (N,)
            Grid points.
        q : ndarray, shape (N, n)
            Modal displacements.
        accel, theta_ddot : ndarray, shape (N,)
            The loads.

        Returns
        -------
        ndarray, shape (N, R)
        """
        t = self.table
        rs = t.render_static[idx]
        return (
            np.einsum("brn,bn->br", t.render_shapes[idx], q)
            + rs[:, :, 0] * np.asarray(accel)[:, None]
            + rs[:, :, 1] * np.asarray(theta_ddot)[:, None]
        )

    def initial_modal_state(
        self,
        idx: NDArray[np.int64],
        shape_fn: Callable[[NDArray[np.float64]], NDArray[np.float64]] | str | None = None,
        velocity_fn: Callable[[NDArray[np.float64]], NDArray[np.float64]] | None = None,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Modal coordinates of an initial shape f1(x) and velocity f2(x) (mass projection).

        Parameters
        ----------
        idx : ndarray of int, shape (N,)
            Grid points.
        shape_fn : callable or str, optional
            f1(x); ``shape_fn="payload-static"`` is Eq 99 made admissible (see
            ``BeamModel.initial_state``); None: rest.
        velocity_fn : callable, optional
            f2(x); None: rest.

        Returns
        -------
        q, qdot : ndarray, shape (N, n)
        """
        from .model import BeamModel

        model = BeamModel(self.table.params, self.table.kind, self.table.n_modes)
        idx = np.atleast_1d(np.asarray(idx, dtype=np.int64))
        states = [
            model.initial_state(
                float(self.table.x0[i]), shape="rest" if shape_fn is None else shape_fn, velocity=velocity_fn
            )
            for i in idx
        ]
        return np.stack([s.q for s in states]), np.stack([s.qdot for s in states])


# StackedStepper moved to .stacked (its own module); the old path warns
__getattr__, _moved_dir = moved_names(__name__, {"StackedStepper": "beam_env.physics.stacked"})


def __dir__() -> list[str]:  # noqa: D103
    return sorted(set(globals()) | set(_moved_dir()))
