"""The environments' former single module, kept so that old import paths still work.

The code now lives by job in :mod:`halfcar_mj.envs.config` (options),
:mod:`~halfcar_mj.envs.fleet` (cars and episodes), :mod:`~halfcar_mj.envs.reward`,
:mod:`~halfcar_mj.envs.render`, :mod:`~halfcar_mj.envs.single` and
:mod:`~halfcar_mj.envs.vector`.
"""

from __future__ import annotations

from halfcar_mj.envs.config import EVENTS, OBSERVATION_GROUPS, EnvConfig, make_config
from halfcar_mj.envs.single import ActiveSuspensionEnv
from halfcar_mj.envs.vector import ActiveSuspensionVectorEnv

__all__ = ["EVENTS", "OBSERVATION_GROUPS", "ActiveSuspensionEnv", "ActiveSuspensionVectorEnv",
           "EnvConfig", "make_config"]
