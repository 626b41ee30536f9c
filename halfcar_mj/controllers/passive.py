"""The passive baseline: the actuators exert no force."""

from __future__ import annotations

import numpy as np

from halfcar_mj.controllers.base import OBS_SIZE, LinearFeedback


class Passive(LinearFeedback):
    """u = 0: the car on its springs and dampers alone.

    A linear state feedback with a zero gain, so the loop's fast path serves it.

    Parameters
    ----------
    params : VehicleParams, optional
        Unused; accepted for a uniform factory signature.
    """

    name = "passive"

    def __init__(self, params=None) -> None:
        self._set_gain(np.zeros((2, OBS_SIZE)))
