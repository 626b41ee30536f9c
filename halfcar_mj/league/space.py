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
              deflection, body-corner velocity (0.05..20, log):
              :func:`bryson_x_max`
fuzzy         e_scale 0.005..0.5 m, de_scale 0.02..5 m/s,          all
              force_scale 100..3000 N (log)
skyhook       c_sky 100..20000 N s/m (log)                         all
groundhook    c_gnd 100..20000 N s/m (log)                         all
hybrid        c_sky, c_gnd 100..20000 N s/m (log), alpha 0..1      all
semi_active   inner skyhook c_sky 100..20000, c_max 500..20000     all
              N s/m (log)
hinf          beta 0.01..0.99 (linear), factors on the control     all
              weight Wact and on both measurement-noise weights
              (0.1..10, log): :func:`hinf_options`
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
#: HInf's defaults that the H-infinity factors scale (a test checks them against its signature).
_HINF: dict[str, float] = {"force_scale": 1000.0, "noise_travel": 0.01, "noise_acc": 0.5}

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
    "hinf": (Free("beta", 0.01, 0.99, 0.5, log=False), Free("force_weight", 0.1, 10.0, 1.0),
             Free("noise_weight", 0.1, 10.0, 1.0)),
    "preview": (*_SCALES, Free("lookahead", 0.0, 5.0, 0.0, log=False, unit="m")),
    "mpc": _SCALES,
    # Trained offline (scripts/train, its budget in the policy file): nothing is tuned here.
    "learned": (),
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


def coords(name: str, vals: dict) -> np.ndarray:
    """The unit coordinates of the free parameters' values (the inverse of :func:`values`).

    Parameters
    ----------
    name : str
        Controller name.
    vals : dict of str to float
        A value per free parameter, inside its bounds.
    """
    return np.array([f.coord(float(vals[f.name])) for f in SPACES[name]], dtype=float)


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
        x_max = bryson_x_max(v.pop("travel_factor"), v.pop("tire_factor"),
                             v.pop("body_velocity_factor"))
        if name == "mpc":
            return {"x_max": [b for b in x_max for _ in range(n_corners)],
                    "travel_limit": float(travel_limit)}
        return {"x_max": x_max, **v}
    if name == "semi_active":
        return {"inner": "skyhook", "inner_options": {"c_sky": v["c_sky"]}, "c_max": v["c_max"]}
    if name == "hinf":
        return hinf_options(v.pop("beta"), v.pop("force_weight"), v.pop("noise_weight"))
    return v


def bryson_x_max(travel_factor: float, tire_factor: float,
                 body_velocity_factor: float) -> list[float]:
    """The LQR parameterisation: Bryson bounds scaled by three factors.

    The state weight of LQR (and of preview and MPC) is Bryson's rule on the
    bounds ``x_max`` = (travel, tire deflection, body-corner velocity, wheel
    velocity); the league scales the first three of
    :data:`halfcar_mj.cost.DEFAULT_X_MAX` (the wheel-velocity bound is kept).

    Parameters
    ----------
    travel_factor, tire_factor, body_velocity_factor : float
        Factors (> 0, 1) on the default bounds of suspension travel (m), tire
        deflection (m) and body-corner velocity (m/s).

    Returns
    -------
    list of float
        The four bounds ``x_max`` (m, m, m/s, m/s), each corner's.
    """
    f = (travel_factor, tire_factor, body_velocity_factor, 1.0)
    return [float(b * k) for b, k in zip(DEFAULT_X_MAX, f, strict=True)]


def hinf_options(beta: float, force_weight: float, noise_weight: float) -> dict[str, float]:
    """The H-infinity parameterisation: beta plus factors on the control and noise weights.

    :class:`halfcar_mj.controllers.hinf.HInf` weighs comfort by
    ``(1 - beta)/ComfortTarget``, travel by ``beta/HandlingTarget``, the
    command by ``Wact`` and the measurement noise by ``noise_travel``,
    ``noise_acc`` against the road weight ``Wroad``. Scaling every
    performance weight (or every input weight) by one number only scales
    gamma, so the controller depends on beta (comfort against travel), on the
    control weight relative to the performance weights, and on the noise
    weights relative to the road weight: these three are the free parameters.
    The design has no tire-load channel (the MathWorks problem has none); the
    league's tire-load constraint bounds it instead.

    Parameters
    ----------
    beta : float
        Travel against comfort, 0 < beta < 1 (HInf's default 0.5).
    force_weight : float
        Factor (> 0) on the control weight Wact per N: ``force_scale`` =
        1000 N / ``force_weight`` (the command is weighed in units of
        ``force_scale`` N); 1 is HInf's default.
    noise_weight : float
        Factor (> 0) on both measurement-noise weights, 0.01 m (travel) and
        0.5 m/s^2 (acceleration); 1 is HInf's default.

    Returns
    -------
    dict
        Keyword options of :class:`~halfcar_mj.controllers.hinf.HInf`
        (``beta``, ``force_scale`` N, ``noise_travel`` m, ``noise_acc`` m/s^2).
    """
    return {"beta": float(beta), "force_scale": float(_HINF["force_scale"] / force_weight),
            "noise_travel": float(_HINF["noise_travel"] * noise_weight),
            "noise_acc": float(_HINF["noise_acc"] * noise_weight)}
