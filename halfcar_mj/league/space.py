"""Free parameters of each controller in the league, and the vehicles each supports.

Each controller's search space is a tuple of :class:`Free` parameters with
bounds (log-scaled or linear); :func:`options` maps a point of the unit cube
to the options of :func:`halfcar_mj.controllers.make`. The start point of every
search is the controller's own default.

============  ===================================================  ==========
controller    free parameters (bounds)                             vehicles
============  ===================================================  ==========
passive       none                                                 all
lqr           factors on the Bryson bounds of travel, tire         all
              deflection, body-corner velocity (0.05..20, log)
fuzzy         e_scale 0.005..0.5 m, de_scale 0.02..5 m/s,          all
              force_scale 100..3000 N (log)
skyhook       c_sky 100..20000 N s/m (log)                         all
groundhook    c_gnd 100..20000 N s/m (log)                         all
hybrid        c_sky, c_gnd 100..20000 N s/m (log), alpha 0..1      all
semi_active   inner skyhook c_sky 100..20000, c_max 500..20000     all
              N s/m (log)
hinf          beta 0.01..0.99                                      all
preview       the LQR factors, lookahead 0..5 m                    all
mpc           the LQR factors (weights); travel_limit = the        all
              league's; control_dt 0.01 s
============  ===================================================  ==========

The vehicles column is each controller class's ``vehicles`` attribute
(:func:`halfcar_mj.controllers.supported_vehicles`), the one list that
``controllers.make`` checks too; :data:`VEHICLES` reads it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from halfcar_mj.controllers.registry import supported_vehicles
from halfcar_mj.cost import DEFAULT_X_MAX
from halfcar_mj.errors import ParameterError


@dataclass(frozen=True)
class Free:
    """One tuned parameter.

    Attributes
    ----------
    name : str
        Parameter name (an option of the controller, or a factor).
    low, high : float
        Bounds (low < high; > 0 when ``log``).
    start : float
        The controller's default value, inside the bounds.
    log : bool
        Search in log(value).
    unit : str
        Unit of the value.
    """

    name: str
    low: float
    high: float
    start: float
    log: bool = True
    unit: str = ""

    def value(self, z: float) -> float:
        """The value at unit coordinate ``z`` in [0, 1].

        Parameters
        ----------
        z : float
            Coordinate in [0, 1].
        """
        if self.log:
            return float(math.exp(math.log(self.low) + z * (math.log(self.high) -
                                                             math.log(self.low))))
        return float(self.low + z * (self.high - self.low))

    def coord(self, value: float) -> float:
        """The unit coordinate of ``value``.

        Parameters
        ----------
        value : float
            A value inside the bounds.
        """
        if self.log:
            return (math.log(value) - math.log(self.low)) / (math.log(self.high) -
                                                              math.log(self.low))
        return (value - self.low) / (self.high - self.low)


_SCALES = (Free("travel_factor", 0.05, 20.0, 1.0), Free("tire_factor", 0.05, 20.0, 1.0),
           Free("body_velocity_factor", 0.05, 20.0, 1.0))
_C = (100.0, 20000.0)

#: Search space of each controller.
SPACES: dict[str, tuple[Free, ...]] = {
    "passive": (),
    "lqr": _SCALES,
    "fuzzy": (Free("e_scale", 0.005, 0.5, 0.05, unit="m"),
              Free("de_scale", 0.02, 5.0, 0.5, unit="m/s"),
              Free("force_scale", 100.0, 3000.0, 3000.0, unit="N")),
    "skyhook": (Free("c_sky", *_C, 3000.0, unit="N s/m"),),
    "groundhook": (Free("c_gnd", *_C, 1500.0, unit="N s/m"),),
    "hybrid": (Free("c_sky", *_C, 3000.0, unit="N s/m"), Free("c_gnd", *_C, 1500.0,
                                                             unit="N s/m"),
               Free("alpha", 0.0, 1.0, 0.5, log=False)),
    "semi_active": (Free("c_sky", *_C, 3000.0, unit="N s/m"),
                    Free("c_max", 500.0, 20000.0, 6000.0, unit="N s/m")),
    "hinf": (Free("beta", 0.01, 0.99, 0.5, log=False),),
    "preview": (*_SCALES, Free("lookahead", 0.0, 5.0, 0.0, log=False, unit="m")),
    "mpc": _SCALES,
}
#: Vehicles each controller supports: its class's ``vehicles`` attribute.
VEHICLES: dict[str, tuple[str, ...]] = {name: supported_vehicles(name) for name in SPACES}
#: Control period of each controller in the league, s (None: every physics step).
CONTROL_DT: dict[str, float | None] = {name: (0.01 if name == "mpc" else None)
                                       for name in SPACES}
#: Controllers of the league, in report order.
LEAGUE_CONTROLLERS: tuple[str, ...] = tuple(SPACES)


def check_supported(name: str, vehicle: str) -> None:
    """Refuse a controller the league cannot run on a vehicle.

    Parameters
    ----------
    name : str
        Controller name.
    vehicle : str
        Vehicle name.
    """
    if name not in SPACES:
        raise ParameterError(f"--controllers: unknown controller {name!r}; expected some of "
                             f"{', '.join(SPACES)}")
    ok = supported_vehicles(name)  # the class attribute (a test may restrict it)
    if vehicle not in ok:
        raise ParameterError(f"--controllers: {name} supports only the {', '.join(ok)} car in "
                             f"the league, got --vehicle {vehicle}")


def start(name: str) -> np.ndarray:
    """Unit coordinates of a controller's default point.

    Parameters
    ----------
    name : str
        Controller name.
    """
    return np.array([f.coord(f.start) for f in SPACES[name]], dtype=float)


def values(name: str, z) -> dict[str, float]:
    """The free parameters' values at unit point ``z``.

    Parameters
    ----------
    name : str
        Controller name.
    z : array_like
        Unit coordinates, one per free parameter.
    """
    return {f.name: f.value(float(zi)) for f, zi in zip(SPACES[name], z, strict=True)}


def options(name: str, vals: dict, n_corners: int, travel_limit: float) -> dict:
    """Options of :func:`halfcar_mj.controllers.make` for the free parameters' values.

    Parameters
    ----------
    name : str
        Controller name.
    vals : dict
        Free parameter values (from :func:`values`).
    n_corners : int
        Corners of the vehicle.
    travel_limit : float
        The league's travel limit, m (MPC's constraint).
    """
    v = dict(vals)
    if name in ("lqr", "preview", "mpc"):
        f = (v.pop("travel_factor"), v.pop("tire_factor"), v.pop("body_velocity_factor"), 1.0)
        x_max = [float(b * k) for b, k in zip(DEFAULT_X_MAX, f, strict=True)]
        if name == "mpc":
            return {"x_max": [b for b in x_max for _ in range(n_corners)],
                    "travel_limit": float(travel_limit)}
        return {"x_max": x_max, **v}
    if name == "semi_active":
        return {"inner": "skyhook", "inner_options": {"c_sky": v["c_sky"]}, "c_max": v["c_max"]}
    return v
