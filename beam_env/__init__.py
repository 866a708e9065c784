"""beam_env: Gymnasium environments of a flexible beam on a four-bar-linkage arm.

Importing the package registers the environments (the physics lives in :mod:`beam_env.physics`,
which needs neither gymnasium nor anything registered here)::

    import gymnasium as gym
    env = gym.make("beam_env:beam_env/SlidingMassBeam-v0")      # the prefix imports beam_env
    vec = gym.make_vec("beam_env/MovableSupportBeam-v0", num_envs=256)  # native vector env

=================================  ======================================  ==============
id                                 model                                    class
=================================  ======================================  ==============
``beam_env/MovableSupportBeam-v0`` model 1: movable pin support (Eqs 14-21)  MovableSupportBeamEnv
``beam_env/SlidingMassBeam-v0``    model 2: sliding block (Eqs 71-89)        SlidingMassBeamEnv
``.../MovableSupportVibration-v0`` model 1, vibration tier                   MovableSupportVibrationEnv
``.../SlidingMassVibration-v0``    model 2, vibration tier                   SlidingMassVibrationEnv
``.../MovableSupportVibration-v1`` model 1, the tier through the -v1 loop    MovableSupportVibrationV1Env
``.../SlidingMassVibration-v1``    model 2, the tier through the -v1 loop    SlidingMassVibrationV1Env
=================================  ======================================  ==============

The vibration tier scores the tip's vibration about its quasi-static equilibrium (``objective=
"vibration"``) on fast indexing moves; the plain -v0 envs above score the whole tip deflection. The
-v1 ids observe through instruments with latency, move through a real drive and randomize the plant
(docs/v1_tier.md). The functional form of any id: :class:`beam_env.envs.functional.BeamFuncEnv`.
"""

from __future__ import annotations

__version__ = "0.1.0"

ENV_IDS = (
    "beam_env/MovableSupportBeam-v0",
    "beam_env/SlidingMassBeam-v0",
    "beam_env/MovableSupportVibration-v0",
    "beam_env/SlidingMassVibration-v0",
    "beam_env/MovableSupportVibration-v1",
    "beam_env/SlidingMassVibration-v1",
)
VIBRATION_ENV_IDS = ENV_IDS[2:4]
"""The vibration tier's -v0 ids (the state observed, no latency, the nominal plant)."""
V1_ENV_IDS = ENV_IDS[4:]
"""The -v1 tier: the vibration tier through the loop a real arm has (instruments, latency, a drive's
limits, an uncertain plant)."""


def _register() -> None:
    from gymnasium.envs.registration import register, registry

    entries = (
        (ENV_IDS[0], "movable_support:MovableSupportBeamEnv", "vector:MovableSupportBeamVectorEnv"),
        (ENV_IDS[1], "sliding_mass:SlidingMassBeamEnv", "vector:SlidingMassBeamVectorEnv"),
        (ENV_IDS[2], "movable_support:MovableSupportVibrationEnv", "vector:MovableSupportVibrationVectorEnv"),
        (ENV_IDS[3], "sliding_mass:SlidingMassVibrationEnv", "vector:SlidingMassVibrationVectorEnv"),
        (
            ENV_IDS[4],
            "movable_support:MovableSupportVibrationV1Env",
            "vector:MovableSupportVibrationV1VectorEnv",
        ),
        (ENV_IDS[5], "sliding_mass:SlidingMassVibrationV1Env", "vector:SlidingMassVibrationV1VectorEnv"),
    )
    for env_id, entry, vector_entry in entries:
        if env_id in registry:
            continue
        # No max_episode_steps: the env truncates itself at the scenario's horizon (which depends
        # on the scenario and dt), so no TimeLimit wrapper is added.
        register(
            id=env_id,
            entry_point=f"beam_env.envs.{entry}",
            vector_entry_point=f"beam_env.envs.{vector_entry}",
        )


_register()

__all__ = ["ENV_IDS", "V1_ENV_IDS", "VIBRATION_ENV_IDS", "__version__"]
