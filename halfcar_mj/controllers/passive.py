"""The passive baseline: the actuators exert no force."""

from __future__ import annotations

import numpy as np

from halfcar_mj.controllers.base import OBS_SIZE


class Passive:
    """u = 0: the car on its springs and dampers alone.

    It is also a linear state feedback with a zero gain, so the loop's fast
    path serves it.

    Parameters
    ----------
    params : VehicleParams, optional
        Unused; accepted for a uniform factory signature.
    """

    name = "passive"

    def __init__(self, params=None) -> None:
        self._u = np.zeros(2)
        #: Feedback gain on the observation (2, OBS_SIZE): u = -gain @ obs.
        self.obs_gain = np.zeros((2, OBS_SIZE))

    def reset(self) -> None:
        """Nothing to reset."""

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return self._u

    def settings(self) -> dict:
        return {}
