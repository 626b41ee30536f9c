"""Skyhook damping (Karnopp et al., 1974): the industry's comfort baseline."""

from __future__ import annotations

import numpy as np

from halfcar_mj import _checks
from halfcar_mj._names import VEHICLES
from halfcar_mj.controllers.base import LinearFeedback, obs_layout


class Skyhook(LinearFeedback):
    """Ideal active skyhook: u_i = -c_sky * dz_si/dt at each body corner (any vehicle).

    Parameters
    ----------
    params : vehicle parameters, optional
        The vehicle (its corners); the seed's pitch car when omitted.
    c_sky : float
        Skyhook damping coefficient in N s/m, >= 0 (default 3000, about 0.6
        critical damping of a 650 kg body corner on a 20 kN/m spring).
    """

    name = "skyhook"
    #: Vehicles the controller is designed for (every one: sizes from the Layout).
    vehicles: tuple[str, ...] = VEHICLES

    def __init__(self, params=None, c_sky: float = 3000.0) -> None:
        self.c_sky = _checks.number("c_sky", c_sky, "N s/m", low=0.0)
        ol = obs_layout(params)
        gain = np.zeros((ol.n_corners, ol.size))
        gain[np.arange(ol.n_corners), np.arange(ol.size)[ol.corner_v]] = self.c_sky
        self._set_gain(gain, params)

    def settings(self) -> dict:
        return {"c_sky": self.c_sky}
