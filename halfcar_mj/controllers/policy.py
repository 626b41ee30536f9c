"""Adapter that lets a trained policy (any callable obs -> action) enter a comparison.

The callable receives the controller observation (a float64 copy, so it may
keep or modify it) and returns one action per actuator:

* ``units="normalised"`` (default, the convention of RL action spaces): the
  action is in [-1, 1] and the force is ``action * u_max`` N. An action outside
  [-1, 1] raises unless ``clip=True``, which clips it and counts the clipped
  calls in :meth:`Policy.settings`.
* ``units="N"``: the action is the force in N, passed through unchanged (the
  loop's actuator ``ctrlrange`` still limits it).

Every call checks the action's shape, (n_actuators,), and that it is finite
(a NaN force is a wrong run, never a normal result).
"""

from __future__ import annotations

import numpy as np

from halfcar_mj._checks import boolean, choice, show, vector
from halfcar_mj._names import VEHICLES
from halfcar_mj.errors import ParameterError, SimulationError
from halfcar_mj.vehicles import layout

#: Action conventions of :class:`Policy`.
POLICY_UNITS: tuple[str, ...] = ("normalised", "N")


def _n_actuators(params) -> int:
    """Actuators of a vehicle (the pitch car's 2 when ``params`` is None)."""
    return 2 if params is None else int(layout(params).n_corners)


class Policy:
    """A callable obs -> action in the controller protocol.

    Parameters
    ----------
    policy : callable
        ``policy(obs) -> action``; obs is the observation of
        :mod:`halfcar_mj.controllers.base` (numpy float64 array).
    params : vehicle parameters, optional
        Vehicle (sets the number of actuators; the pitch car's 2 when omitted).
    name : str
        Name used in results and reports (default ``"policy"``).
    units : {"normalised", "N"}
        How to read the action (see the module docstring).
    u_max : float or sequence of floats
        Force per unit action in N for ``units="normalised"`` (default 3000,
        the actuators' ctrlrange).
    clip : bool
        Clip a normalised action to [-1, 1] instead of raising.
    reset_fn : callable, optional
        Called with no argument by :meth:`reset` (e.g. to clear a recurrent
        policy's memory).

    Raises
    ------
    ParameterError
        If ``policy`` is not callable or an option is invalid.
    """

    #: Vehicles a policy can drive (every one: the sizes come from ``params``).
    vehicles: tuple[str, ...] = VEHICLES

    def __init__(self, policy, params=None, name: str = "policy", units: str = "normalised",
                 u_max=3000.0, clip: bool = False, reset_fn=None) -> None:
        if not callable(policy):
            raise ParameterError(f"policy must be a callable obs -> action, got {show(policy)}")
        if not isinstance(name, str) or not name:
            raise ParameterError(f"name must be a non-empty string, got {show(name)}")
        if reset_fn is not None and not callable(reset_fn):
            raise ParameterError(f"reset_fn must be callable or None, got {show(reset_fn)}")
        self.policy = policy
        self.name = name
        self.units = choice("units", units, POLICY_UNITS)
        self.n_u = _n_actuators(params)
        self.u_max = vector("u_max", u_max, self.n_u, "N", low=0.0, strict=True, broadcast=True)
        self.clip = boolean("clip", clip)
        self.reset_fn = reset_fn
        self.calls = 0
        self.clipped = 0

    def reset(self) -> None:
        """Reset the call counters and call ``reset_fn`` if given."""
        self.calls = 0
        self.clipped = 0
        if self.reset_fn is not None:
            self.reset_fn()

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """Force in N for one observation.

        Parameters
        ----------
        obs : numpy.ndarray
            The observation.

        Raises
        ------
        SimulationError
            If the action has the wrong shape, is not finite, or (normalised,
            ``clip=False``) lies outside [-1, 1].
        """
        a = np.asarray(self.policy(np.array(obs, dtype=float)), dtype=float)
        if a.shape != (self.n_u,):
            raise SimulationError(
                f"policy {self.name!r} returned an action of shape {a.shape}; "
                f"expected ({self.n_u},)")
        if not np.all(np.isfinite(a)):
            raise SimulationError(f"policy {self.name!r} returned a non-finite action {show(a)}")
        self.calls += 1
        if self.units == "N":
            return a
        if np.any(np.abs(a) > 1.0):
            if not self.clip:
                raise SimulationError(
                    f"policy {self.name!r} returned action {show(a)} outside [-1, 1] "
                    "(units='normalised'); pass clip=True to clip it")
            self.clipped += 1
            a = np.clip(a, -1.0, 1.0)
        return a * self.u_max

    def settings(self) -> dict:
        """Units, scale and call counters."""
        return {"name": self.name, "units": self.units, "u_max": self.u_max.tolist(),
                "clip": self.clip, "calls": self.calls, "clipped_calls": self.clipped}
