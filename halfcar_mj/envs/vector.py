"""The vector environment: ``num_envs`` cars on one mujoco.batch, with next-step autoreset."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from halfcar_mj._checks import integer
from halfcar_mj.envs.config import make_config
from halfcar_mj.envs.fleet import Fleet, spaces
from halfcar_mj.errors import ParameterError

__all__ = ["ActiveSuspensionVectorEnv"]


class ActiveSuspensionVectorEnv(VectorEnv):
    """``num_envs`` ActiveSuspensionEnv on one mujoco.batch, with next-step autoreset.

    Sub-environment ``i`` follows the trajectory of a single
    :class:`ActiveSuspensionEnv` seeded as ``reset(seed=seed + i)``. After an
    episode ends, the next :meth:`step` resets that sub-environment (its action is
    ignored, its reward is 0), as Gymnasium's own vector environments do.

    Parameters
    ----------
    num_envs : int
        Number of sub-environments (>= 1).
    threads : int, optional
        Threads of the mujoco.batch (default 1; results do not depend on it).
    **kwargs
        The options of :class:`ActiveSuspensionEnv` (not ``render_mode``).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int, *, threads: int = 1, **kwargs: Any):
        self.num_envs = integer("num_envs", num_envs, low=1)
        self.config = make_config(**kwargs)
        self._fleet = Fleet(self.config, self.num_envs, integer("threads", threads, low=1),
                            False)
        self.single_observation_space, self.single_action_space = spaces(self._fleet)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._generators: list[np.random.Generator] = []
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self.render_mode = None

    def reset(self, *, seed: int | Sequence[int] | None = None, options: dict | None = None):
        """Reset every sub-environment (seeds ``seed + i``, or one each).

        Parameters
        ----------
        seed : int or sequence of int, optional
        options : dict, optional
            Unused.

        Returns
        -------
        observations : numpy.ndarray, (num_envs, n)
        infos : dict of arrays
        """
        if seed is None:
            seeds: list = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ParameterError(f"seed must be an int or {self.num_envs} ints, got "
                                     f"{len(seeds)}")
        if seed is not None or not self._generators:
            self._generators = [np.random.default_rng(s) if s is None else
                                gym.utils.seeding.np_random(s)[0] for s in seeds]
        for i in range(self.num_envs):
            self._fleet.start(i, self._generators[i])
        self._fleet.commit(self._fleet.rows)
        self._autoreset[:] = False
        return self._fleet.observe(self._fleet.rows), self._infos(None, self._fleet.rows)

    def _infos(self, out: dict | None, sel: np.ndarray) -> dict:
        eps = [self._fleet.episode(i) for i in range(self.num_envs)]
        infos: dict[str, np.ndarray] = {
            "speed": np.array([eps[i].speed for i in range(self.num_envs)]),
            "road_class": np.array([eps[i].road_class for i in range(self.num_envs)],
                                   dtype=object),
            "event": np.array([eps[i].event for i in range(self.num_envs)], dtype=object),
        }
        ones = np.ones(self.num_envs, dtype=bool)
        for key in ("speed", "road_class", "event"):
            infos[f"_{key}"] = ones
        if out is not None:
            mask = np.zeros(self.num_envs, dtype=bool)
            mask[sel] = True
            for key in ("comfort", "travel", "tire_load", "force"):
                arr = np.zeros(self.num_envs)
                arr[sel] = out[key]
                infos[key], infos[f"_{key}"] = arr, mask
        return infos

    def step(self, actions):
        """Step every sub-environment one control period (autoreset on the next step).

        Parameters
        ----------
        actions : array_like, (num_envs, n_c)
            Forces in N.

        Returns
        -------
        observations, rewards, terminations, truncations, infos
        """
        if not self._generators:
            raise gym.error.ResetNeeded("call reset() before step()")
        actions = np.asarray(actions, dtype=float).reshape(self.num_envs, -1)
        fleet = self._fleet
        resetting = np.flatnonzero(self._autoreset)
        for i in resetting:
            fleet.start(int(i), self._generators[i])
        if resetting.size:
            fleet.commit(resetting)
        active = np.flatnonzero(~self._autoreset)
        rewards = np.zeros(self.num_envs)
        terminated = np.zeros(self.num_envs, dtype=bool)
        truncated = np.zeros(self.num_envs, dtype=bool)
        out = None
        if active.size:
            ids = None if active.size == self.num_envs else active
            out = fleet.advance(actions[active], ids)
            rewards[active] = out["reward"]
            terminated[active] = out["terminated"]
            truncated[active] = out["truncated"]
        self._autoreset = terminated | truncated
        return (fleet.observe(fleet.rows), rewards, terminated, truncated,
                self._infos(out, active))
