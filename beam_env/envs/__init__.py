"""Gymnasium environments of both models of the paper, their vector versions, scenarios and wrappers."""

from .base import BeamEnv
from .movable_support import MovableSupportBeamEnv, MovableSupportVibrationEnv, MovableSupportVibrationV1Env
from .scenarios import DEFAULT_SCENARIO, SCENARIOS, Episode, Scenario, get_scenario, register_scenario
from .sliding_mass import SlidingMassBeamEnv, SlidingMassVibrationEnv, SlidingMassVibrationV1Env
from .state import BatchState
from .uncertainty import Plant, Randomization
from .vector import (
    BeamVectorEnv,
    MovableSupportBeamVectorEnv,
    MovableSupportVibrationV1VectorEnv,
    MovableSupportVibrationVectorEnv,
    SlidingMassBeamVectorEnv,
    SlidingMassVibrationV1VectorEnv,
    SlidingMassVibrationVectorEnv,
)
from .wrappers import ActionRepeat

__all__ = [
    "DEFAULT_SCENARIO",
    "ActionRepeat",
    "SCENARIOS",
    "BatchState",
    "BeamEnv",
    "BeamVectorEnv",
    "Episode",
    "MovableSupportBeamEnv",
    "MovableSupportBeamVectorEnv",
    "MovableSupportVibrationEnv",
    "MovableSupportVibrationV1Env",
    "MovableSupportVibrationV1VectorEnv",
    "MovableSupportVibrationVectorEnv",
    "Plant",
    "Randomization",
    "Scenario",
    "SlidingMassBeamEnv",
    "SlidingMassBeamVectorEnv",
    "SlidingMassVibrationEnv",
    "SlidingMassVibrationV1Env",
    "SlidingMassVibrationV1VectorEnv",
    "SlidingMassVibrationVectorEnv",
    "get_scenario",
    "register_scenario",
]
