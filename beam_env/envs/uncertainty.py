"""Model uncertainty: the per-episode plant parameters a controller cannot know exactly (``randomize=``).

A real arm's flexural rigidity is known from the section's drawing and the steel's modulus to a few
per cent, its damping (bolted joints, cable drag) to a factor of two, and the part it picks to the
tolerance of the part; the controller is told the nominal values. :class:`Randomization` holds the
ranges; every episode draws, from the env's generator (so from the episode's seed), a factor for
each, on a grid of levels:

=================  =============================  ======  ==================================================
parameter          default range                  levels  why
=================  =============================  ======  ==================================================
EI                 x0.9 to x1.1 (+-10 %)          5       E of structural steel 200-210 GPa and a section's
                                                          tube wall to +-5 %
damping ratio      x0.5 to x2 (geometric)         5       structural damping of welded/bolted steel spans a
                                                          factor of 2-4 (0.5-2 %)
payload mass       x0.8 to x1.2 (+-20 %)          3       the part's mass (and a gripper's share) as a
                                                          pick-and-place cell's nominal value misses it
block mass         not drawn                      -       the block is part of the machine: weighed once
=================  =============================  ======  ==================================================

Why levels and not a continuum: the solver is exact on tabulated modes, and every distinct plant is
a stepper (a few MB, built once per process and kept) and, for the payload, a mode table (seconds,
then cached on disk). EI and the damping ratio need no new modes (:meth:`~beam_env.physics.table.
ModeTable.with_stiffness`, exact), the payload does; so it has fewer levels. EI and payload levels
are evenly spaced, the damping's geometrically (its range is a ratio).

The true values of an episode are in its :class:`~beam_env.envs.episode_draw.Episode`
(``episode.plant``) and in ``info`` (``flexural_rigidity``, ``damping_ratio``, ``tip_mass``, with
``tip_mass_nominal`` the value the controller is told); the observation carries only nominal values.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from beam_env.physics import BeamParams

__all__ = ["DEFAULT_RANDOMIZATION", "Plant", "Randomization", "check_randomize"]


@dataclass(frozen=True)
class Plant:
    """The true parameters of one episode, as factors on the nominal ones (and their level indices).

    Attributes
    ----------
    ei_scale, damping_scale, payload_scale : float
        Factors on the nominal EI, damping ratio and payload mass.
    levels : tuple[int, int, int]
        Their indices in :class:`Randomization`'s level grids (EI, damping, payload).
    """

    ei_scale: float = 1.0
    damping_scale: float = 1.0
    payload_scale: float = 1.0
    levels: tuple[int, int, int] = (0, 0, 0)

    def params(self, nominal: BeamParams, payload: float) -> BeamParams:
        """The true beam: ``nominal`` with EI, damping ratio and the payload ``payload`` (kg) scaled."""
        return nominal.replace(
            youngs_modulus=nominal.youngs_modulus * self.ei_scale,
            damping_ratio=nominal.damping_ratio * self.damping_scale,
            tip_mass=payload * self.payload_scale,
        )


def _pair(name: str, value: Any) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(
            f"randomize[{name!r}] must be a pair (low, high) of factors, got {value!r}"
        ) from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 < lo <= hi):
        raise ValueError(f"randomize[{name!r}] must satisfy 0 < low <= high (factors), got {value!r}")
    return lo, hi


def _levels(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"randomize[{name!r}] must be an integer >= 1, got {value!r}")
    return int(value)


@dataclass(frozen=True)
class Randomization:
    """The ranges of the per-episode plant parameters (see the module docstring).

    Parameters
    ----------
    ei, damping, payload : tuple[float, float]
        (low, high) factors on the nominal EI, damping ratio and payload mass; low == high fixes it.
    ei_levels, damping_levels, payload_levels : int
        Grid points of each range (1: the range's geometric mean for the damping, midpoint else).

    Raises
    ------
    ValueError
        Naming the field, for a range with low > high, a factor <= 0 or a level count < 1.
    """

    ei: tuple[float, float] = (0.9, 1.1)
    damping: tuple[float, float] = (0.5, 2.0)
    payload: tuple[float, float] = (0.8, 1.2)
    ei_levels: int = 5
    damping_levels: int = 5
    payload_levels: int = 3

    def __post_init__(self) -> None:
        for name in ("ei", "damping", "payload"):
            object.__setattr__(self, name, _pair(name, getattr(self, name)))
            levels = f"{name}_levels"
            object.__setattr__(self, levels, _levels(levels, getattr(self, levels)))

    @classmethod
    def from_value(cls, value: Any) -> Randomization | None:
        """``randomize=``'s value as a Randomization (None for False).

        Accepts False/None (off), True (the defaults), a Randomization, or a mapping of its fields.

        Raises
        ------
        ValueError
            Naming ``randomize`` or the field.
        """
        if value is None or value is False:
            return None
        if value is True:
            return DEFAULT_RANDOMIZATION
        if isinstance(value, Randomization):
            return value
        if isinstance(value, Mapping):
            fields = set(cls.__dataclass_fields__)
            unknown = sorted(set(value) - fields)
            if unknown:
                raise ValueError(f"randomize: unknown field(s) {unknown}; known: {sorted(fields)}")
            return cls(**dict(value))
        raise ValueError(
            f"randomize must be False, True, a Randomization or a mapping of its fields, got {value!r}"
        )

    def grid(self, name: str) -> NDArray[np.float64]:
        """The levels of ``name`` (``"ei"``, ``"damping"``, ``"payload"``), factors."""
        lo, hi = getattr(self, name)
        n = getattr(self, f"{name}_levels")
        if name == "damping":
            return np.geomspace(lo, hi, n) if n > 1 else np.array([math.sqrt(lo * hi)])
        return np.linspace(lo, hi, n) if n > 1 else np.array([0.5 * (lo + hi)])

    @property
    def shape(self) -> tuple[int, int, int]:
        """The level counts (EI, damping, payload)."""
        return (self.ei_levels, self.damping_levels, self.payload_levels)

    def draw(self, rng: np.random.Generator) -> Plant:
        """One episode's plant: each level uniform, drawn in the order EI, damping, payload."""
        i, j, k = (int(rng.integers(n)) for n in self.shape)
        return Plant(
            float(self.grid("ei")[i]),
            float(self.grid("damping")[j]),
            float(self.grid("payload")[k]),
            (i, j, k),
        )

    def keywords(self) -> dict[str, Any]:
        """The fields as a plain mapping (what ``randomize=`` takes)."""
        return {name: getattr(self, name) for name in self.__dataclass_fields__}


DEFAULT_RANDOMIZATION = Randomization()
"""``randomize=True``: EI +-10 % (5 levels), damping x0.5-x2 (5), payload +-20 % (3)."""


def check_randomize(value: Any) -> Randomization | None:
    """The ``randomize`` keyword checked (see :meth:`Randomization.from_value`)."""
    return Randomization.from_value(value)
