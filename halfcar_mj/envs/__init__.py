"""Gymnasium environments (needs ``gymnasium``: ``pip install halfcar-mj[gym]``).

Importing this package registers ``halfcar_mj/ActiveSuspension-v0``::

    import gymnasium as gym
    import halfcar_mj.envs  # noqa: F401  (registers the id)

    env = gym.make("halfcar_mj/ActiveSuspension-v0", road_classes=("B",))
    envs = gym.make_vec("halfcar_mj/ActiveSuspension-v0", num_envs=256,
                        vectorization_mode="vector_entry_point")
"""

from __future__ import annotations

import gymnasium

from halfcar_mj.envs.config import EVENTS, OBSERVATION_GROUPS
from halfcar_mj.envs.single import ActiveSuspensionEnv
from halfcar_mj.envs.vector import ActiveSuspensionVectorEnv

#: The id under which the environment is registered with Gymnasium.
ENV_ID = "halfcar_mj/ActiveSuspension-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(
        id=ENV_ID,
        entry_point="halfcar_mj.envs.single:ActiveSuspensionEnv",
        vector_entry_point="halfcar_mj.envs.vector:ActiveSuspensionVectorEnv",
    )

__all__ = ["ENV_ID", "EVENTS", "OBSERVATION_GROUPS", "ActiveSuspensionEnv",
           "ActiveSuspensionVectorEnv"]
