"""The controller protocol shared by every controller in the simulation loop.

A controller maps an observation to one force per actuator. Expensive design
work (Riccati solutions, fuzzy rule bases, lookup structures) happens once in
the constructor; ``__call__`` is called at the control rate inside the loop and
must stay cheap.

Observation layout
------------------
The loop hands every controller one read-only ``numpy`` array of length
``obs_layout(params).size`` (float64). For a vehicle with n states and n_c
corners (actuators), in the corners' order (:class:`~halfcar_mj.vehicles.Layout`):

=======================  ==================================================  =====
slice of ObsLayout       meaning                                             unit
=======================  ==================================================  =====
``x``         (n)        the vehicle's state (pitch car: the seed's Table 1)  m, m/s
``corner_z``  (n_c)      body-corner displacement from equilibrium z_s,i      m
``corner_v``  (n_c)      body-corner vertical velocity                         m/s
``travel``    (n_c)      suspension deflection z_s,i - z_u,i                  m
``travel_rate`` (n_c)    its rate                                              m/s
``wheel_v``   (n_c)      wheel vertical velocity                               m/s
``road_z``    (n_c)      road height under each wheel (a tire-deflection      m
                         sensor plus the wheel position)
=======================  ==================================================  =====

For the pitch car the first ten entries are the Table 1 state x1..x8 and
z_sf, z_sr (names in :data:`OBS_FIELDS`), as before the vehicle family. All
displacements are measured from static equilibrium, positive up.

Optional hooks
--------------
``obs_gain`` (n_c, size): a static linear law u = -obs_gain @ obs; the loop
folds it into one matrix-vector product per step. ``prepare(ctx)``: called
once before ``reset()`` with a :class:`RunContext` (the run's timing and the
road under every wheel), for controllers that look ahead (preview).

Every built-in controller class also declares ``vehicles``, the tuple of
vehicle names it is designed for; :func:`halfcar_mj.controllers.make` and the
league read it (:mod:`halfcar_mj.controllers.registry`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from halfcar_mj.errors import ParameterError
from halfcar_mj.params import params_or_default
from halfcar_mj.vehicles import layout

#: Names of the pitch car's first observation entries, in order.
OBS_FIELDS: tuple[str, ...] = ("x1", "x2", "x3", "x4", "x5", "x6", "x7", "x8", "z_sf", "z_sr")
#: Index of each of those entries by name.
OBS_INDEX: dict[str, int] = {name: i for i, name in enumerate(OBS_FIELDS)}
#: Blocks after the state, in order; each has one entry per corner.
OBS_BLOCKS: tuple[str, ...] = ("corner_z", "corner_v", "travel", "travel_rate", "wheel_v",
                               "road_z")


@dataclass(frozen=True)
class ObsLayout:
    """Where each quantity sits in a vehicle's observation vector.

    Attributes
    ----------
    n_states, n_corners : int
    size : int
        Length of the observation.
    x, corner_z, corner_v, travel, travel_rate, wheel_v, road_z : slice
        See the module docstring.
    """

    n_states: int
    n_corners: int

    def _block(self, name: str) -> slice:
        start = self.n_states + OBS_BLOCKS.index(name) * self.n_corners
        return slice(start, start + self.n_corners)

    @property
    def size(self) -> int:
        return self.n_states + len(OBS_BLOCKS) * self.n_corners

    @property
    def x(self) -> slice:
        return slice(0, self.n_states)

    @property
    def corner_z(self) -> slice:
        return self._block("corner_z")

    @property
    def corner_v(self) -> slice:
        return self._block("corner_v")

    @property
    def travel(self) -> slice:
        return self._block("travel")

    @property
    def travel_rate(self) -> slice:
        return self._block("travel_rate")

    @property
    def wheel_v(self) -> slice:
        return self._block("wheel_v")

    @property
    def road_z(self) -> slice:
        return self._block("road_z")


#: Observation length of the pitch car (each vehicle's is ``obs_layout(params).size``).
OBS_SIZE: int = ObsLayout(8, 2).size


def obs_layout(params=None) -> ObsLayout:
    """The observation layout of a vehicle.

    Parameters
    ----------
    params : vehicle parameters, optional
        The seed's pitch car when omitted.
    """
    lay = layout(params_or_default(params))
    return ObsLayout(lay.n_states, lay.n_corners)


def observation_matrices(params=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """obs = Oq q + Ov q' - Or z_r: the observation from joints and road heights.

    Parameters
    ----------
    params : vehicle parameters, optional

    Returns
    -------
    Oq, Ov : numpy.ndarray, shape (size, nq)
    Or : numpy.ndarray, shape (size, n_c)
    """
    lay = layout(params_or_default(params))
    ol = obs_layout(lay.params)
    nq, nb = lay.nq, lay.n_body
    P, V = lay.state_maps()
    Oq = np.zeros((ol.size, nq))
    Ov = np.zeros((ol.size, nq))
    Or = np.zeros((ol.size, lay.n_corners))
    Oq[:nq] = P
    Or[:nq] = lay.road_map()
    Ov[nq:2 * nq] = V
    Oq[ol.corner_z, :nb] = lay.G
    Ov[ol.corner_v, :nb] = lay.G
    Oq[ol.travel] = lay.S
    Ov[ol.travel_rate] = lay.S
    Ov[ol.wheel_v] = lay.W
    Or[ol.road_z] = -np.eye(lay.n_corners)
    return Oq, Ov, Or


def state_to_obs(params=None) -> np.ndarray:
    """O_x (size x n): the observation of a state x with the road at zero, obs = O_x x.

    A static law on the observation, u = -G obs, is u = -(G O_x) x on the state
    (plus road terms, which vanish on a flat road).

    Parameters
    ----------
    params : vehicle parameters, optional
    """
    lay = layout(params_or_default(params))
    Oq, Ov, _ = observation_matrices(lay.params)
    P, V = lay.state_maps()
    return np.hstack([Oq @ np.linalg.inv(P), Ov @ np.linalg.inv(V)])


@dataclass(frozen=True)
class RunContext:
    """What a run looks like, for controllers that look ahead (``prepare(ctx)``).

    Attributes
    ----------
    dt, control_dt : float
        Physics and control periods, s; the k-th controller call is at physics
        step k * control_dt / dt.
    speed : float
        m/s.
    s_start : float
        Distance of the CG along the road at t = 0, m.
    road_profile : object
        The road (``height(s, track)``), or None.
    corner_x : numpy.ndarray
        Corner positions ahead of the CG, m.
    corner_track : tuple of str
        Track under each corner (``"left"``/``"right"``).
    road_z, road_v : numpy.ndarray, shape (N, n_c)
        Road height (m) and velocity (m/s) under each wheel at every physics step.
    """

    dt: float
    control_dt: float
    speed: float
    s_start: float
    road_profile: object
    corner_x: np.ndarray
    corner_track: tuple[str, ...]
    road_z: np.ndarray
    road_v: np.ndarray


@runtime_checkable
class Controller(Protocol):
    """What the simulation loop needs from a controller.

    Attributes
    ----------
    name : str
        Short name used in results and reports (``"lqr"``, ``"fuzzy"``, ...).
    """

    name: str

    def reset(self) -> None:
        """Forget any internal state before a new run."""

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """Return the commanded forces in N for one observation.

        Parameters
        ----------
        obs : numpy.ndarray, shape (ObsLayout.size,)
            The observation described in the module docstring.

        Returns
        -------
        numpy.ndarray, shape (n_c,)
            One actuator force per corner in N; positive pushes the body up and
            the wheel down. The loop clamps it to the actuators' ctrlrange.
        """

    def settings(self) -> dict:
        """Return the controller's options as a JSON-serialisable dict."""


class LinearFeedback:
    """Static linear feedback on the observation, u = -obs_gain @ obs.

    Subclasses set :attr:`obs_gain` once in their constructor (via
    :meth:`_set_gain`). The simulation loop recognises the attribute and folds
    the gain into one matrix-vector product per step; ``__call__`` gives the
    same force for any other caller.

    Attributes
    ----------
    obs_gain : numpy.ndarray, shape (n_c, ObsLayout.size)
        Gain in N per unit of each observation entry.
    """

    name = "linear"
    obs_gain: np.ndarray

    def _set_gain(self, gain: np.ndarray, params=None) -> None:
        ol = obs_layout(params)
        gain = np.array(gain, dtype=float)
        if gain.shape != (ol.n_corners, ol.size):
            raise ParameterError(
                f"obs_gain must have shape {(ol.n_corners, ol.size)}, found {gain.shape}")
        gain.setflags(write=False)
        self.obs_gain = gain
        self._neg = -gain

    def reset(self) -> None:
        """Nothing to reset: the gain is static."""

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return self._neg @ obs

    def settings(self) -> dict:
        return {}
