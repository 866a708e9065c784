"""Physical parameters of the beam, the payload and the sliding block (SI units), and the options.

The paper's data set (Eq 94) is given in cm, kg and N/cm^2; :meth:`BeamParams.paper`
returns it converted to SI. Every other module works in SI units only. :class:`PhysicsOptions`
switches on the terms the paper drops; it lives here, with the parameters, so that the fast path
(:mod:`.table`) and the exact solver (:mod:`.model`) both take it from this module.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

__all__ = ["BeamParams", "PhysicsOptions", "STANDARD_GRAVITY"]

STANDARD_GRAVITY = 9.81  # m/s^2, the value used by the paper's example


@dataclass(frozen=True)
class BeamParams:
    """Euler-Bernoulli beam with a tip payload and (model 2) a sliding block.

    All fields are SI. The paper's symbols are given in brackets.

    Attributes
    ----------
    length : float
        Beam length [l], m (> 0).
    youngs_modulus : float
        Young's modulus [E], Pa (> 0).
    area_moment : float
        Second moment of area [I], m^4 (> 0).
    mass_per_length : float
        Beam mass per unit length [m], kg/m (> 0).
    tip_mass : float
        Payload carried at the free end [m_p], kg (>= 0).
    block_mass_per_length : float
        Mass per unit length of the sliding block of model 2 [m_b], kg/m (>= 0).
    block_length : float
        Length of the sliding block [delta], m (0 < delta < length).
    gravity : float
        Gravitational acceleration [g], m/s^2 (>= 0).
    damping_ratio : float
        Modal (internal, material) damping ratio applied to every mode, (0 <= zeta < 1).

    Raises
    ------
    ValueError
        Naming the field, if a value is not finite or out of its range.
    """

    length: float = 1.0
    youngs_modulus: float = 2.1e11
    area_moment: float = 1.22656e-7
    mass_per_length: float = 3.0
    tip_mass: float = 2.0
    block_mass_per_length: float = 60.0
    block_length: float = 0.01
    gravity: float = STANDARD_GRAVITY
    damping_ratio: float = 0.01

    def __post_init__(self) -> None:
        positive = ("length", "youngs_modulus", "area_moment", "mass_per_length", "block_length")
        nonnegative = ("tip_mass", "block_mass_per_length", "gravity", "damping_ratio")
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ValueError(f"BeamParams.{f.name} must be a real number, got {value!r}")
            if not math.isfinite(value):
                raise ValueError(f"BeamParams.{f.name} must be finite, got {value!r}")
            object.__setattr__(self, f.name, float(value))
        for name in positive:
            if getattr(self, name) <= 0.0:
                raise ValueError(f"BeamParams.{name} must be > 0, got {getattr(self, name)!r}")
        for name in nonnegative:
            if getattr(self, name) < 0.0:
                raise ValueError(f"BeamParams.{name} must be >= 0, got {getattr(self, name)!r}")
        if self.damping_ratio >= 1.0:
            raise ValueError(
                f"BeamParams.damping_ratio must be < 1 (underdamped modes), got {self.damping_ratio!r}"
            )
        if self.block_length >= self.length:
            raise ValueError(
                f"BeamParams.block_length must be < length={self.length!r}, got {self.block_length!r}"
            )

    # ------------------------------------------------------------------ presets
    @classmethod
    def paper(cls, **overrides: float) -> BeamParams:
        """The numerical example of the paper (Eq 94), converted to SI units.

        l = 100 cm, E = 2.1e7 N/cm^2, I = 12.2656 cm^4, m = 0.03 kg/cm, m_b = 0.6 kg/cm,
        delta = 1.0 cm, m_p = 2.0 kg (Fig 5; Fig 6 uses ``tip_mass=3.0``).

        Parameters
        ----------
        **overrides : float
            Keyword arguments override single fields.

        Returns
        -------
        BeamParams

        Raises
        ------
        ValueError
            If an override names no field, or a value is out of its range.
        """
        cm = 1e-2
        values = dict(
            length=100.0 * cm,
            youngs_modulus=2.1e7 / cm**2,
            area_moment=12.2656 * cm**4,
            mass_per_length=0.03 / cm,
            tip_mass=2.0,
            block_mass_per_length=0.6 / cm,
            block_length=1.0 * cm,
            gravity=STANDARD_GRAVITY,
            damping_ratio=0.01,
        )
        unknown = set(overrides) - set(values)
        if unknown:
            raise ValueError(f"BeamParams.paper() got unknown field(s) {sorted(unknown)}")
        values.update(overrides)
        return cls(**values)

    def replace(self, **changes: float) -> BeamParams:
        """A copy with some fields changed (validated again).

        Parameters
        ----------
        **changes : float
            The fields to change.

        Returns
        -------
        BeamParams
        """
        return dataclasses.replace(self, **changes)

    # ------------------------------------------------------------ derived values
    @property
    def flexural_rigidity(self) -> float:
        """EI, N m^2."""
        return self.youngs_modulus * self.area_moment

    @property
    def frequency_scale(self) -> float:
        """sqrt(EI / (m l^4)), rad/s: omega = (beta l)^2 times this."""
        return math.sqrt(self.flexural_rigidity / (self.mass_per_length * self.length**4))

    @property
    def block_mass(self) -> float:
        """m_b * delta, kg."""
        return self.block_mass_per_length * self.block_length


@dataclass(frozen=True)
class PhysicsOptions:
    """Terms the paper drops; each is off by default, as in the paper's solution.

    Attributes
    ----------
    centrifugal : bool
        The ``mu y theta_dot^2`` term of Eq 16 (and on the payload). In mass-normalized modes it
        lowers every omega_k^2 by theta_dot^2; theta_dot is taken at the step's middle.
    coriolis : bool
        Model 2: the block's Coriolis load ``-m_b 2 theta_dot x0_dot`` on the block.
    moving_mass : bool
        Model 2: the block's transverse acceleration is the material derivative
        ``y_tt + 2 x0_dot y_xt + x0_ddot y_x + x0_dot^2 y_xx`` (couples the modes).
    moving_mass_step : {"exact", "perturbation"}
        How the environments' tabulated stepper advances the moving-mass terms: ``"exact"`` (a
        matrix exponential of the coupled modes per beam and substep: exact, slow) or
        ``"perturbation"`` (the terms as a modal force ``-(x0_ddot G + x0_dot^2 H) q -
        2 x0_dot G q_dot``, linear in time over the substep between its values at the start and at a
        predicted end, on the fast path: second order in the substep, a few times faster).
        :class:`~beam_env.physics.model.BeamModel` always steps exactly.
    moving_support : bool
        Model 1: the moving support's transport. The modes follow the support, so a moving support
        carries the material's velocity ``y_t(x0) = -x0_dot y_x(x0)`` at the pin and couples the
        modes through ``G = <phi, d phi / d x0>`` (:func:`~beam_env.physics.modal_step.transport_step`).
        The environments' stepper then steps each substep exactly for the support's mean speed in it,
        with no projection, instead of the paper's quasi-static procedure (Eqs 90-93: held, then
        projected), which drops that term and needs short substeps where the support moves fast.

    Raises
    ------
    ValueError
        If ``moving_mass_step`` is neither ``"exact"`` nor ``"perturbation"``.
    """

    centrifugal: bool = False
    coriolis: bool = False
    moving_mass: bool = False
    moving_mass_step: str = "exact"
    moving_support: bool = False

    def __post_init__(self) -> None:
        if self.moving_mass_step not in ("exact", "perturbation"):
            raise ValueError(
                "PhysicsOptions.moving_mass_step must be 'exact' or 'perturbation', "
                f"got {self.moving_mass_step!r}"
            )
