"""The passive baseline: the actuators exert no force."""

from __future__ import annotations

import numpy as np

from halfcar_mj._names import VEHICLES
from halfcar_mj.controllers.base import LinearFeedback, obs_layout


class Passive(LinearFeedback):
    """u = 0: the car on its springs and dampers alone (any vehicle).

    A linear state feedback with a zero gain, so the loop's fast path serves it.

    Parameters
    ----------
    params : vehicle parameters, optional
        The vehicle (its number of actuators); the seed's pitch car when omitted.
    """

    name = "passive"
    #: Vehicles the controller is designed for (every one: sizes from the Layout).
    vehicles: tuple[str, ...] = VEHICLES

    def __init__(self, params=None) -> None:
        ol = obs_layout(params)
        self._set_gain(np.zeros((ol.n_corners, ol.size)), params)
