"""beam_env: Gymnasium environments of a flexible beam on a four-bar-linkage arm.

Importing the package registers the environments (the physics lives in :mod:`beam_env.physics`,
which needs neither gymnasium nor anything registered here)::

    import gymnasium as gym
    env = gym.make("beam_env:beam_env/SlidingMassBeam-v0")      # the prefix imports beam_env
    vec = gym.make_vec("beam_env/MovableSupportBeam-v0", num_envs=256)  # native vector env

=================================  ======================================  =====================
id                                 model                                    class (and keywords)
=================================  ======================================  =====================
``beam_env/MovableSupportBeam-v0`` model 1: movable pin support (Eqs 14-21)  MovableSupportBeamEnv
``beam_env/SlidingMassBeam-v0``    model 2: sliding block (Eqs 71-89)        SlidingMassBeamEnv
``.../MovableSupportVibration-v0`` model 1, vibration tier                   the same, the tier's
``.../SlidingMassVibration-v0``    model 2, vibration tier                   the same, the tier's
``.../MovableSupportVibration-v1`` model 1, the tier through the -v1 loop    the same, the loop's
``.../SlidingMassVibration-v1``    model 2, the tier through the -v1 loop    the same, the loop's
=================================  ======================================  =====================

The vibration tier scores the tip's vibration about its quasi-static equilibrium (``objective=
"vibration"``) on fast indexing moves; the plain -v0 envs above score the whole tip deflection. The
-v1 ids observe through instruments with latency, move through a real drive and randomize the plant
(docs/v1_tier.md). The tier ids are the two env classes registered with keywords
(:mod:`beam_env.registration`). The functional form of any id: :class:`beam_env.envs.functional.BeamFuncEnv`.
"""

from __future__ import annotations

__version__ = "0.1.0"

from .registration import ENV_IDS, V1_ENV_IDS, VIBRATION_ENV_IDS, register_envs

register_envs()

__all__ = ["ENV_IDS", "V1_ENV_IDS", "VIBRATION_ENV_IDS", "__version__"]
