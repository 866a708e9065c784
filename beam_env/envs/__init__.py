"""Gymnasium environments of both models of the paper, their vector versions, scenarios and wrappers."""

from .base import BeamEnv
from .movable_support import MovableSupportBeamEnv, MovableSupportVibrationEnv
from .scenarios import DEFAULT_SCENARIO, SCENARIOS, Episode, Scenario, get_scenario, register_scenario
from .sliding_mass import SlidingMassBeamEnv, SlidingMassVibrationEnv
from .vector import (
    BeamVectorEnv,
    MovableSupportBeamVectorEnv,
    MovableSupportVibrationVectorEnv,
    SlidingMassBeamVectorEnv,
    SlidingMassVibrationVectorEnv,
)
from .wrappers import ActionRepeat

__all__ = [
    "DEFAULT_SCENARIO",
    "ActionRepeat",
    "SCENARIOS",
    "BeamEnv",
    "BeamVectorEnv",
    "Episode",
    "MovableSupportBeamEnv",
    "MovableSupportBeamVectorEnv",
    "MovableSupportVibrationEnv",
    "MovableSupportVibrationVectorEnv",
    "Scenario",
    "SlidingMassBeamEnv",
    "SlidingMassBeamVectorEnv",
    "SlidingMassVibrationEnv",
    "SlidingMassVibrationVectorEnv",
    "get_scenario",
    "register_scenario",
]
