"""Skyhook damping (Karnopp et al., 1974): the industry's comfort baseline."""

from __future__ import annotations

import math

import numpy as np

from halfcar_mj.controllers.base import OBS_INDEX, OBS_SIZE, LinearFeedback
from halfcar_mj.errors import ParameterError


class Skyhook(LinearFeedback):
    """Ideal active skyhook: u_i = -c_sky * dz_si/dt at each body corner.

    Parameters
    ----------
    params : VehicleParams, optional
        Unused; accepted for a uniform factory signature.
    c_sky : float
        Skyhook damping coefficient in N s/m, >= 0 (default 3000, about 0.6
        critical damping of a 650 kg body corner on a 20 kN/m spring).
    """

    name = "skyhook"

    def __init__(self, params=None, c_sky: float = 3000.0) -> None:
        if isinstance(c_sky, bool) or not isinstance(c_sky, (int, float)) or not (
            math.isfinite(c_sky) and c_sky >= 0
        ):
            raise ParameterError(f"c_sky must be a finite number >= 0 N s/m, got {c_sky!r}")
        self.c_sky = float(c_sky)
        gain = np.zeros((2, OBS_SIZE))
        gain[0, OBS_INDEX["x5"]] = self.c_sky
        gain[1, OBS_INDEX["x6"]] = self.c_sky
        self._set_gain(gain)

    def settings(self) -> dict:
        return {"c_sky": self.c_sky}
