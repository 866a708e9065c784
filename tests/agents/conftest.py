"""Small, fast environments for the agent tests (coarse x0 grids: the mode tables build in seconds)."""

from __future__ import annotations

import math

import gymnasium as gym
import pytest

import beam_env  # noqa: F401 - registers the environments
from beam_env.envs.scenarios import Scenario
from beam_env.physics import BeamParams

SUPPORT = "beam_env/MovableSupportBeam-v0"
MASS = "beam_env/SlidingMassBeam-v0"

N_GRID = 101
"""x0 grid of the test envs (cells of about 8.5 mm: the tables build in a few seconds)."""

STATIC = Scenario(
    name="test-static-load",
    description="the arm at rest at theta = 0 (gravity only), m_p = 2 kg",
    maneuver="point-to-point",
    horizon=1.0,
    start_angle_range=(0.0, 0.0),
    amplitude_range=(0.0, 0.0),
    duration_range=(0.5, 0.5),
    dwell_range=(0.0, 0.0),
    payloads=(2.0,),
    initial_shape="static-equilibrium",
    x0_init=0.5,
    actuator_speed=20.0,
)
"""A static load: the arm does not move, so the loads are g at every instant."""

SETTLING = dict(
    params=BeamParams.paper(damping_ratio=0.5),
    dt=0.5,
    n_substeps=5,
    n_grid=N_GRID,
)
"""With half-critical damping and a 0.5 s step the beam settles on the static deflection inside one
step, so F at the end of a step is the static F of the new x0 (the actuator at 20 m/s reaches any
x0 in the first substep)."""

MANEUVER = Scenario(
    name="test-maneuver",
    description="one quick rest-to-rest move, m_p = 2 kg (the random-maneuver knobs, shorter)",
    horizon=0.6,
    amplitude_range=(math.pi / 4, math.pi / 3),
    duration_range=(0.3, 0.4),
    dwell_range=(0.0, 0.1),
    payloads=(2.0,),
)


@pytest.fixture(scope="session")
def static_support_env():
    return gym.make(SUPPORT, scenario=STATIC, **SETTLING)


@pytest.fixture(scope="session")
def static_mass_env():
    return gym.make(MASS, scenario=STATIC, **SETTLING)


@pytest.fixture(scope="session", params=[SUPPORT, MASS])
def maneuver_env(request):
    return gym.make(request.param, scenario=MANEUVER, n_grid=N_GRID)
