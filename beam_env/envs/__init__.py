"""Gymnasium environments of both models of the paper, their vector versions, scenarios and wrappers."""

from beam_env._deprecation import variant_classes

from .base import BeamEnv
from .episode_draw import Episode
from .movable_support import MovableSupportBeamEnv
from .scenarios import DEFAULT_SCENARIO, SCENARIOS, Scenario, get_scenario, register_scenario
from .sliding_mass import SlidingMassBeamEnv
from .state import BatchState
from .uncertainty import Plant, Randomization
from .vector import BeamVectorEnv, MovableSupportBeamVectorEnv, SlidingMassBeamVectorEnv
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
    "Plant",
    "Randomization",
    "Scenario",
    "SlidingMassBeamEnv",
    "SlidingMassBeamVectorEnv",
    "get_scenario",
    "register_scenario",
]

__getattr__, __dir__ = variant_classes(
    __name__,
    {
        f"{model}Vibration{v}{kind}": (
            f"beam_env.envs.{module if kind == 'Env' else 'vector'}:{model}Beam{kind}",
            f"beam_env/{model}Vibration-{version}",
        )
        for model, module in (("MovableSupport", "movable_support"), ("SlidingMass", "sliding_mass"))
        for v, version in (("", "v0"), ("V1", "v1"))
        for kind in ("Env", "VectorEnv")
    },
)  # the tier ids' classes of 0.1.0, deprecated: the ids are the two env classes with keywords
