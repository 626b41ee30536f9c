"""The controller protocol shared by every controller in the simulation loop.

A controller maps an observation to the two actuator forces. Expensive design
work (Riccati solutions, fuzzy rule bases, lookup structures) happens once in
the constructor; ``__call__`` is called at the control rate inside the loop and
must stay cheap.

Observation layout
------------------
The loop hands every controller one read-only ``numpy`` array of length
:data:`OBS_SIZE` (float64), indexed by the constants below:

=====  ==========  ====================================================  =====
index  name        meaning                                               unit
=====  ==========  ====================================================  =====
0      x1          front suspension deflection z_sf - z_uf               m
1      x2          rear suspension deflection z_sr - z_ur                m
2      x3          front tire deflection z_uf - z_rf                     m
3      x4          rear tire deflection z_ur - z_rr                      m
4      x5          front body-corner velocity dz_sf/dt                   m/s
5      x6          rear body-corner velocity dz_sr/dt                    m/s
6      x7          front wheel velocity dz_uf/dt                         m/s
7      x8          rear wheel velocity dz_ur/dt                          m/s
8      z_sf        front body-corner displacement from equilibrium       m
9      z_sr        rear body-corner displacement from equilibrium        m
=====  ==========  ====================================================  =====

Entries 0-7 are the seed paper's Table 1 state. All displacements are measured
from static equilibrium, positive up.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

#: Names of the observation entries, in order.
OBS_FIELDS: tuple[str, ...] = ("x1", "x2", "x3", "x4", "x5", "x6", "x7", "x8", "z_sf", "z_sr")
#: Length of the observation vector.
OBS_SIZE: int = len(OBS_FIELDS)
#: Index of each observation entry by name.
OBS_INDEX: dict[str, int] = {name: i for i, name in enumerate(OBS_FIELDS)}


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
        """Return the commanded forces ``[u_f, u_r]`` in N for one observation.

        Parameters
        ----------
        obs : numpy.ndarray, shape (OBS_SIZE,)
            The observation described in the module docstring.

        Returns
        -------
        numpy.ndarray, shape (2,)
            Front and rear actuator force in N; positive pushes the body up and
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
    obs_gain : numpy.ndarray, shape (2, OBS_SIZE)
        Gain in N per unit of each observation entry.
    """

    name = "linear"
    obs_gain: np.ndarray

    def _set_gain(self, gain: np.ndarray) -> None:
        gain = np.array(gain, dtype=float)
        if gain.shape != (2, OBS_SIZE):
            raise ValueError(f"obs_gain must have shape (2, {OBS_SIZE}), found {gain.shape}")
        gain.setflags(write=False)
        self.obs_gain = gain
        self._neg = -gain

    def reset(self) -> None:
        """Nothing to reset: the gain is static."""

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return self._neg @ obs

    def settings(self) -> dict:
        return {}
