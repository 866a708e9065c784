"""Many steppers on one grid as one, so that a batch of beams on different plants steps as one gather.

A vector env's beams carry different payloads, and on the -v1 tier different randomized plants (EI,
damping and payload levels: up to 225 of them, about 150 present among 256 beams). Stepping each
plant's beams on its own stepper costs some twenty small numpy calls per plant and substep; on
:class:`StackedStepper` the beams of every plant step in one call per substep. Row ``s * G + i`` of
its arrays is grid point i of slot s's stepper (G grid points), so a caller passes
``idx + row_offset[slot]`` wherever a :class:`~beam_env.physics.table.TabulatedStepper` method
takes ``idx``. The arrays are copies of the steppers' own and the methods are
:class:`~beam_env.physics.table.TabulatedStepper`'s, so each beam gets the numbers its own stepper
gives, bit for bit (``tests/physics/test_table.py``).

Slots of one *family* are plants with the same modes (a table and its
:meth:`~beam_env.physics.table.ModeTable.with_stiffness`: another EI or damping, the same
projections and block matrices), and the stack holds their move products once, in the family's
rows. Slots may start empty and be filled on first use (:meth:`StackedStepper.fill`): the arrays are
allocated zero, and the operating system commits a slot's memory only when the slot is written. A
stepper filled into its first stack then reads its step matrices from its slot (a view: the same
numbers), so that a plant's largest arrays are held once.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NoReturn

import numpy as np
from numpy.typing import NDArray

from .table import TabulatedStepper

__all__ = ["StackedStepper"]


@dataclass(frozen=True)
class _StackedRows:
    """The table rows a :class:`StackedStepper` reads, stacked: row ``s * G + i`` is grid point i of
    slot s."""

    omega: NDArray[np.float64]
    tip: NDArray[np.float64]
    residual: NDArray[np.float64]
    gamma: NDArray[np.float64]
    block_gamma: NDArray[np.float64]


def _fits(a: TabulatedStepper, b: TabulatedStepper) -> bool:
    return (
        a.table.x0.shape == b.table.x0.shape
        and np.array_equal(a.table.x0, b.table.x0)
        and a.table.n_modes == b.table.n_modes
        and a.h == b.h
        and a.options == b.options
        and a._kmax == b._kmax
        and a._m.shape == b._m.shape
        and a.max_speed == b.max_speed
    )


class StackedStepper(TabulatedStepper):
    """Several steppers on one grid as one: the beams of every slot step in one gather.

    Supports :meth:`move`, :meth:`advance`, :meth:`outputs`, :meth:`static_tip` and :meth:`energy`
    on the paths whose step is one tabulated matrix per grid point: not the centrifugal option,
    and the moving-mass option only with ``moving_mass_step="perturbation"`` (the others rebuild
    their step matrices per beam).

    Parameters
    ----------
    steppers : sequence of TabulatedStepper or None
        Two or more slots, each a stepper, or None for a slot :meth:`fill` fills later. Every
        stepper has the same grid, number of modes, h and options.
    families : sequence of int, optional
        The family of each slot (integers from 0): the slots of one family must have the same modes,
        whose move products and block matrices the stack then holds once. Default: each slot its
        own family.
    like : TabulatedStepper, optional
        The stepper whose grid, modes, h and options the slots have. Default: the first stepper
        given; needed if every slot starts empty.

    Attributes
    ----------
    steppers : list of TabulatedStepper or None
        The stepper of each slot (None: empty).
    row_offset : ndarray of int, shape (S,)
        First row of each slot.
    slot_damping : ndarray, shape (S,)
        Each slot's damping ratio (0 while empty).

    Raises
    ------
    ValueError
        If there are fewer than two slots, the steppers differ, ``families`` does not fit, or an
        option cannot be stacked.
    """

    def __init__(
        self,
        steppers: Sequence[TabulatedStepper | None],
        families: Sequence[int] | None = None,
        like: TabulatedStepper | None = None,
    ) -> None:  # noqa: D107
        steppers = list(steppers)
        n_slots = len(steppers)
        if n_slots < 2:
            raise ValueError(f"StackedStepper needs at least 2 steppers, got {n_slots}")
        first = like if like is not None else next((s for s in steppers if s is not None), None)
        if first is None:
            raise ValueError("StackedStepper needs a stepper in steppers or like, to know the shapes")
        if first.options.centrifugal or (first.options.moving_mass and not first._mm_force):
            raise ValueError(
                "StackedStepper does not support the centrifugal option, nor the moving-mass option "
                "unless moving_mass_step='perturbation'"
            )
        fam = np.arange(n_slots, dtype=np.int64) if families is None else np.asarray(families, dtype=np.int64)
        if fam.shape != (n_slots,) or (fam < 0).any():
            raise ValueError(f"families must be {n_slots} integers >= 0, one per slot, got {families!r}")
        n_fam = int(fam.max()) + 1
        g_pts, n = first.table.x0.size, first.table.n_modes
        self.h, self.options, self.nodes, self._kmax = first.h, first.options, first.nodes, first._kmax
        self._like = first
        self._g_pts = g_pts
        self.row_offset = np.arange(n_slots, dtype=np.int64) * g_pts
        self.families = fam
        self._family_shift = (fam - np.arange(n_slots)) * g_pts  # slot row + shift = family row
        self._shared = families is not None and not np.array_equal(fam, np.arange(n_slots))
        self.steppers: list[TabulatedStepper | None] = [None] * n_slots
        self.slot_damping = np.zeros(n_slots)
        rows = n_slots * g_pts
        self.table = _StackedRows(  # type: ignore[assignment]
            omega=np.zeros((rows, n)),
            tip=np.zeros((rows, n)),
            residual=np.zeros((rows, 2)),
            gamma=np.zeros((rows, n, 2)),
            block_gamma=np.zeros((rows, n)),
        )
        self._m = np.zeros((rows, *first._m.shape[1:]))
        self._static_tip = np.zeros((rows, 2))
        self._static_coriolis = np.zeros(rows)
        self._mm_force = first._mm_force
        self.max_speed = first.max_speed
        self._transport = None
        if first._transport is not None:  # the moving support's step (13 MB per slot of 1001 points)
            self._transport = np.zeros((rows, *first._transport.shape[1:]))
            self._inv_speed = first._inv_speed
        self._g = np.zeros((rows, *first._g.shape[1:])) if first._mm_force else None  # type: ignore[union-attr]
        # jumps[kmax + k, f * G + i]: family f's move from i to i + k (garbage where i + k leaves
        # the grid, which a move inside the grid never reads)
        self._jumps = np.zeros((first._jumps.shape[0], n_fam * g_pts, n, n))
        self._block_first = self._block_second = None
        if first._mm_force:
            self._block_first = np.zeros((n_fam * g_pts, n, n))
            self._block_second = np.zeros((n_fam * g_pts, n, n))
        self._family_source: list[TabulatedStepper | None] = [None] * n_fam
        for s, st in enumerate(steppers):
            if st is not None:
                self.fill(s, st)

    def fill(self, slot: int, stepper: TabulatedStepper) -> None:
        """Copy a stepper into an empty slot (a slot already filled is left as it is).

        Parameters
        ----------
        slot : int
            The slot.
        stepper : TabulatedStepper
            Its stepper: the stack's grid, modes, h and options, and the modes of the slot's family.

        Raises
        ------
        ValueError
            If the stepper does not fit the stack or the family.
        """
        if self.steppers[slot] is not None:
            return
        if not _fits(stepper, self._like):
            raise ValueError("StackedStepper needs steppers with one grid, n_modes, h and options")
        f = int(self.families[slot])
        source = self._family_source[f]
        if source is None:
            self._copy_family(f, stepper)
        elif not (stepper._jumps is source._jumps or np.array_equal(stepper._jumps, source._jumps)):
            raise ValueError(f"slot {slot}'s stepper has other modes than its family {f}'s")
        g = self._g_pts
        r = slice(slot * g, (slot + 1) * g)
        t, st = self.table, stepper.table
        t.omega[r], t.tip[r], t.residual[r] = st.omega, st.tip, st.residual
        t.gamma[r], t.block_gamma[r] = st.gamma, st.block_gamma
        self._m[r] = stepper._m
        self._static_tip[r], self._static_coriolis[r] = stepper._static_tip, stepper._static_coriolis
        if self._g is not None:
            self._g[r] = stepper._g
        if self._transport is not None:
            self._transport[r] = stepper._transport
        # a stepper that owns its step matrices reads them from the slot from now on (the same
        # numbers), so that the largest per-plant arrays are held once, not twice; one already
        # reading another stack's slot is left as it is (a copy here), so that no stack's memory is
        # kept alive by steppers that moved on
        if stepper._m.base is None:
            stepper._m = self._m[r]
            if self._g is not None and stepper._g.base is None:  # type: ignore[union-attr]
                stepper._g = self._g[r]
            if self._transport is not None and stepper._transport.base is None:  # type: ignore[union-attr]
                stepper._transport = self._transport[r]
        self.slot_damping[slot] = st.params.damping_ratio
        self.steppers[slot] = stepper

    def _copy_family(self, f: int, stepper: TabulatedStepper) -> None:
        g = self._g_pts
        r = slice(f * g, (f + 1) * g)
        self._jumps[:, r] = stepper._jumps
        if self._block_first is not None:
            self._block_first[r], self._block_second[r] = stepper._block_first, stepper._block_second  # type: ignore[index]
        self._family_source[f] = stepper

    def _shared_rows(self, rows: Any) -> Any:
        """The family rows of slot rows (where the move products and block matrices are)."""
        if not self._shared:
            return rows
        return rows + self._family_shift[rows // self._g_pts]

    def deflection_curve(self, *args: Any, **kwargs: Any) -> NoReturn:  # noqa: D102
        raise NotImplementedError("use the stepper of the beam's own plant (StackedStepper.steppers)")

    def initial_modal_state(self, *args: Any, **kwargs: Any) -> NoReturn:  # noqa: D102
        raise NotImplementedError("use the stepper of the beam's own plant (StackedStepper.steppers)")
