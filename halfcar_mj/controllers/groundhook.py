r"""Groundhook and hybrid (skyhook + groundhook) damping.

Sign convention
---------------
The actuator force u_i acts across suspension i: +u_i pushes the body corner
up and the wheel down (the wheel feels -u_i). Groundhook (Valasek et al.,
1997) is a damper between the wheel and the ground, so the force *on the
wheel* is -c_gnd dz_ui/dt; with the wheel feeling -u_i this is

.. math::
    u_i = +c_{gnd}\, \dot z_{ui},

a force that pushes the wheel down when it moves up. Skyhook (Karnopp et al.,
1974) is a damper between the body and the sky, u_i = -c_sky dz_si/dt. The
hybrid law blends both with 0 <= alpha <= 1:

.. math::
    u_i = \alpha\,(-c_{sky}\, \dot z_{si}) + (1 - \alpha)\, c_{gnd}\, \dot z_{ui}.

alpha = 1 is skyhook, alpha = 0 groundhook. Both laws are static linear maps
of the observation, so they are :class:`~halfcar_mj.controllers.base.LinearFeedback`
and the loop serves them with one matrix-vector product.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from halfcar_mj._checks import number
from halfcar_mj._names import VEHICLES
from halfcar_mj.controllers.base import LinearFeedback, obs_layout


@dataclass(frozen=True)
class CornerSignals:
    """Linear maps from the controller observation to per-corner signals.

    Each map is an (n_corners, size) matrix M with signal = M @ obs.

    Attributes
    ----------
    size : int
        Length of the observation vector.
    n_states : int
        Number of analytic states (the first entries of the observation).
    corner_v : numpy.ndarray
        Body-corner vertical velocity at each actuated corner (m/s).
    wheel_v : numpy.ndarray
        Wheel vertical velocity at each corner (m/s).
    travel : numpy.ndarray
        Suspension deflection z_s - z_u at each corner (m).
    travel_rate : numpy.ndarray
        Suspension deflection rate d(z_s - z_u)/dt at each corner (m/s).
    """

    size: int
    n_states: int
    corner_v: np.ndarray
    wheel_v: np.ndarray
    travel: np.ndarray
    travel_rate: np.ndarray

    @property
    def n_corners(self) -> int:
        """Number of actuated corners (= actuators)."""
        return self.travel.shape[0]


def corner_signals(params=None) -> CornerSignals:
    """Per-corner observation maps for a vehicle (from its ``obs_layout``).

    Parameters
    ----------
    params : vehicle parameters, optional
        The vehicle (the seed's pitch car when omitted).
    """
    lay = obs_layout(params)
    idx = np.arange(lay.size)

    def sel(sl) -> np.ndarray:
        cols = idx[sl]
        m = np.zeros((len(cols), lay.size))
        m[np.arange(len(cols)), cols] = 1.0
        return m

    return CornerSignals(lay.size, lay.n_states, sel(lay.corner_v), sel(lay.wheel_v),
                         sel(lay.travel), sel(lay.travel_rate))


class Hybrid(LinearFeedback):
    """Hybrid damping: u_i = alpha (-c_sky dz_si/dt) + (1 - alpha) c_gnd dz_ui/dt.

    Parameters
    ----------
    params : vehicle parameters, optional
        Vehicle whose observation layout is used (the pitch car when omitted).
    c_sky : float
        Skyhook coefficient in N s/m, >= 0 (default 3000, as :class:`Skyhook`).
    c_gnd : float
        Groundhook coefficient in N s/m, >= 0 (default 1500, about 0.16 of the
        wheel-hop critical damping 2 sqrt(k_t m_u) of a 150 kg wheel on a
        150 kN/m tire).
    alpha : float
        Blend, 0 (pure groundhook) .. 1 (pure skyhook); default 0.5.

    Attributes
    ----------
    obs_gain : numpy.ndarray, shape (n_corners, obs size)
        u = -obs_gain @ obs.
    """

    name = "hybrid"
    #: Vehicles the controller is designed for (every one: sizes from the Layout).
    vehicles: tuple[str, ...] = VEHICLES

    def __init__(self, params=None, c_sky: float = 3000.0, c_gnd: float = 1500.0,
                 alpha: float = 0.5) -> None:
        self.c_sky = number("c_sky", c_sky, "N s/m", low=0.0)
        self.c_gnd = number("c_gnd", c_gnd, "N s/m", low=0.0)
        self.alpha = number("alpha", alpha, low=0.0, high=1.0)
        sig = corner_signals(params)
        law = (-self.alpha * self.c_sky * sig.corner_v
               + (1.0 - self.alpha) * self.c_gnd * sig.wheel_v)
        self._set_gain(-law, params)

    def settings(self) -> dict:
        return {"c_sky": self.c_sky, "c_gnd": self.c_gnd, "alpha": self.alpha}


class Groundhook(Hybrid):
    """Groundhook damping: u_i = +c_gnd dz_ui/dt (the wheel feels -c_gnd dz_ui/dt).

    Parameters
    ----------
    params : vehicle parameters, optional
        Vehicle whose observation layout is used (the pitch car when omitted).
    c_gnd : float
        Groundhook coefficient in N s/m, >= 0 (default 1500).
    """

    name = "groundhook"
    #: Vehicles the controller is designed for (every one: sizes from the Layout).
    vehicles: tuple[str, ...] = VEHICLES

    def __init__(self, params=None, c_gnd: float = 1500.0) -> None:
        super().__init__(params, c_sky=0.0, c_gnd=c_gnd, alpha=0.0)

    def settings(self) -> dict:
        return {"c_gnd": self.c_gnd}
