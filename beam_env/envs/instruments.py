"""What the instruments on the arm measure (``sensors=True``): the -v1 observation's signals.

Each measured signal is a function of the beam's state and the loads at the end of a control step,
read by a stated class of instrument: its noise (Gaussian, white over the 100 Hz band a 200 Hz
sampled channel keeps after its anti-aliasing filter) and its quantization. :data:`INSTRUMENTS` is
the table the env docstrings quote; ``sensor_noise`` scales every noise figure (0: exact readings,
no quantization either).

Signals (arm frame; y positive along +y of the paper's Fig 2, as the deflection):

* ``tip_acceleration``: a tip accelerometer's specific force along y,
  ``a = y_tt(l) + accel + l theta_ddot`` with ``accel = g cos(theta) + a_B^t`` (Eq 16's load per unit
  mass): at rest at theta = 0 it reads +g. ``y_tt(l) = sum_k phi_k(l) q_k''`` from the modal
  equations at the step's end (``q'' = f - 2 zeta omega q' - omega^2 q`` with the loads and the
  block's Coriolis load); the static correction's own acceleration (a quasi-static term of the
  second derivative of the load) and the block's moving-mass coupling are left out.
* ``strain_j``: a bending strain gauge on the beam's +y surface at ``strain_gauges[j]``,
  ``eps = -c y''(x_j)`` with c the half depth of the section (:data:`GAUGE_HALF_DEPTH`), the
  curvature from :class:`~beam_env.physics.strain.StrainTable` (kept modes and static correction).
* ``x0``: the linear axis's encoder; ``x0_dot``: the speed as the drive reports it, the difference
  of two encoder readings one control step apart.
* ``theta`` (as ``cos_theta``, ``sin_theta``): the arm's joint encoder.

Not measured, and so neither noisy nor delayed: ``theta_dot``, ``theta_ddot``, the preview and the
payload come from the robot's own motion plan and task (what its controller commands); ``time_left``
is the controller's clock.

## The -v1 observation (``beam_env/SlidingMassVibration-v1``)

``Box(float32)`` of 51 entries (2 strain gauges, a 40-entry preview). Measured entries are read
at the end of a step and reach the policy ``observation_delay`` steps later; planned ones are now.

| index | observation | unit | noise (rms), resolution | scaled as | range |
|-------|-------------|------|-------------------------|-----------|-------|
| 0 | tip acceleration along y, arm frame (+g at rest) | m/s^2 | 3.1e-3; 0.015 (16 bit) | a / g | +-1e4 |
| 1, 2 | bending strain at 0.05 l, 0.55 l, +y surface | - | 0.5e-6 | eps / eps_ref | +-1e4 |
| 3 | x0, the block's position (linear encoder) | m | 1e-6 | 2 (x0 - low) / (high - low) - 1 | [-1, 1] |
| 4 | x0_dot as the drive reports it | m/s | 1e-6 / dt | x0_dot / actuator_speed | [-1, 1] |
| 5, 6 | cos(theta), sin(theta) (joint encoder) | - | 2 pi / 2^24 rad | - | [-1, 1] |
| 7 | theta_dot (the plan: not delayed) | rad/s | exact | / sqrt(g / l) | +-1e4 |
| 8 | theta_ddot (the plan: not delayed) | rad/s^2 | exact | / (g / l) | +-1e4 |
| 9 | time left (the controller's clock) | - | exact | 1 - t / horizon | [0, 1] |
| 10-49 | theta_ddot planned at t + 2 j dt, j = 1..40 | rad/s^2 | exact | / (g / l) | +-1e4 |
| 50 | the nominal payload (the task) | kg | exact | m_p / (m l) | +-1e4 |

The instruments and the sources of their figures (:data:`INSTRUMENTS`):

* tip accelerometer: a DC-coupled MEMS accelerometer of +-50 g, Analog Devices ADXL1002 class
  (data sheet: 25 ug/sqrt(Hz)), over the 100 Hz band a 200 Hz channel keeps, read by a 16-bit
  converter over +-50 g;
* strain gauges: 350 ohm foil gauges of gauge factor 2.0 in a bending half bridge on a 24-bit
  bridge amplifier (HBM QuantumX / AD7190 class; 0.1-0.5 uV/V rms at 100 Hz, the upper figure
  taken);
* linear encoder: magnetic absolute, RLS LMA10 class (data sheet: 0.244-7.8 um; 1 um taken); the
  drive's speed is the difference of two readings one step apart;
* joint encoder: 24-bit absolute, Yaskawa Sigma-7 class (manual: 16,777,216 counts per turn).

``eps_ref = 3 c y_ref / l^2`` (the root strain of a cantilever whose tip load deflects it by
y_ref), c = 23 mm the gauges' distance from the neutral axis
(:data:`GAUGE_HALF_DEPTH`). ``sensor_noise`` scales every noise figure
(0: exact readings, no quantization). Each episode's noise is drawn at reset from the env's
generator: same seed, same noise.

On ``beam_env/MovableSupportVibration-v1`` the table is the same; x0 is the pin support's position
(on the tier's bounds, 0.10 l to 0.50 l) and the gauges' positions are the same 0.05 l (inboard of
every support position) and 0.55 l (outboard of it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from beam_env.registration import V1_KWARGS

__all__ = ["DRIVE_ACCEL", "GAUGE_HALF_DEPTH", "INSTRUMENTS", "Instrument", "V1_SETTINGS", "noise_sigma"]

DRIVE_ACCEL = 100.0
"""The -v1 drive's acceleration limit, m/s^2: a tubular linear motor moving a 0.6 kg block or a
light carriage (LinMot P01-23 class: over 200 m/s^2 unloaded, the maker's family figure; 50-100 m/s^2
with such a load). Its speed stays the -v0 ids' 1 m/s (these motors reach 4 m/s)."""

V1_SETTINGS = V1_KWARGS
"""What the -v1 ids add to the -v0 tier's keywords (:data:`beam_env.registration.V1_KWARGS`)."""

GAUGE_HALF_DEPTH = 0.023
"""Distance of the strain gauges from the neutral axis, m: half the depth of a 46 x 2.2 mm square
steel tube, the hollow section that has the paper's I = 12.27 cm^4 and m = 3 kg/m (Eq 94; 7850 kg/m^3)."""

_BAND = 100.0  # Hz: the band a 200 Hz sampled channel keeps (its anti-aliasing filter at Nyquist)
_G = 9.80665


@dataclass(frozen=True)
class Instrument:
    """One class of instrument: what it reads, its noise and quantization, and where the figures are from.

    Attributes
    ----------
    signal : str
        The observation entry (or entries) it gives.
    device : str
        The class of device and an example.
    noise : float
        Standard deviation of its white noise over the channel's band, SI units of the signal.
    quantum : float
        Its resolution (the reading is rounded to a multiple), SI units; 0: none that matters.
    source : str
        Where the figures come from.
    """

    signal: str
    device: str
    noise: float
    quantum: float
    source: str


INSTRUMENTS: dict[str, Instrument] = {
    "tip_acceleration": Instrument(
        "tip_acceleration",
        "MEMS accelerometer, +-50 g, DC-coupled (Analog Devices ADXL1002 class), 16-bit ADC over +-50 g",
        25e-6 * _G * math.sqrt(_BAND * math.pi / 2.0),  # 25 ug/sqrt(Hz) over a one-pole 100 Hz band
        100.0 * _G / 2**16,
        "ADXL1002 data sheet: noise density 25 ug/sqrt(Hz), +-50 g range; 16-bit conversion",
    ),
    "strain": Instrument(
        "strain_j",
        "foil strain gauges (350 ohm, gauge factor 2.0), bending half bridge, 24-bit bridge amplifier",
        0.5e-6,
        0.0,
        "typical bridge amplifier noise 0.1-0.5 uV/V rms at 100 Hz (0.2-1 microstrain, HBM QuantumX / "
        "AD7190 class); the 24-bit conversion's step is far below it",
    ),
    "x0": Instrument(
        "x0, x0_dot",
        "magnetic absolute linear encoder, 1 um resolution (RLS LMA10 class)",
        0.0,
        1e-6,
        "RLS LMA10 data sheet: resolution 0.244-7.8 um (1 um chosen); x0_dot is the drive's "
        "difference of two readings one step apart, so its resolution is 1 um / dt",
    ),
    "theta": Instrument(
        "cos_theta, sin_theta",
        "24-bit absolute rotary encoder on the arm's joint (Yaskawa Sigma-7 class)",
        0.0,
        2.0 * math.pi / 2**24,
        "Yaskawa Sigma-7 manual: 24-bit encoder, 16,777,216 counts per revolution",
    ),
}
"""The instruments of the -v1 observation (the env docstrings' observation table quotes them)."""


def noise_sigma(name: str, factor: float) -> float:
    """An instrument's noise, SI units, times ``factor`` (``sensor_noise``)."""
    return INSTRUMENTS[name].noise * factor
