"""Controllers of every vehicle: passive, LQR, fuzzy, skyhook, groundhook, H-inf, MPC, ...

Build one by name with :func:`make`; every controller follows the protocol in
:mod:`halfcar_mj.controllers.base`.
"""

from __future__ import annotations

from halfcar_mj._progress import status
from halfcar_mj.controllers import registry
from halfcar_mj.controllers.base import OBS_FIELDS, OBS_INDEX, OBS_SIZE, Controller
from halfcar_mj.controllers.groundhook import Groundhook, Hybrid
from halfcar_mj.controllers.lqr import LQR, bryson_weights
from halfcar_mj.controllers.passive import Passive
from halfcar_mj.controllers.policy import Policy
from halfcar_mj.controllers.registry import CONTROLLERS, supported_vehicles
from halfcar_mj.controllers.semi_active import SemiActive, semi_active
from halfcar_mj.controllers.skyhook import Skyhook

#: Designs that take more than 2 s, by vehicle: they show a status line on a
#: terminal (H-infinity on the full car: about 2.5 s, 0.1 s on the quarter car).
_SLOW_DESIGNS: dict[str, tuple[str, ...]] = {"full": ("hinf",), "roll": ("hinf",)}


def make(name: str, params=None, **options) -> Controller:
    """Build a controller by name.

    Parameters
    ----------
    name : str
        One of :data:`CONTROLLERS`.
    params : vehicle parameters, optional
        The parameters the controller is designed for (nominal plant).
    **options
        Keyword options of the controller class.

    Raises
    ------
    ParameterError
        Unknown name (the message lists the valid ones), unknown option, or a
        vehicle the controller does not support (its class's ``vehicles``,
        :func:`supported_vehicles`).
    """
    vehicle = getattr(params, "vehicle", "pitch")
    cls = registry.check(name, vehicle, options)
    if name in _SLOW_DESIGNS.get(vehicle, ()):
        with status(f"designing {name} for the {vehicle} car"):
            return cls(params=params, **options)
    return cls(params=params, **options)


def __getattr__(attr: str):
    if attr in ("FuzzyPD", "FuzzyPDController"):
        # lazy: the fuzzy package compiles (or loads) numba kernels, kept out of the import
        from halfcar_mj.controllers import fuzzy

        return getattr(fuzzy, attr)
    raise AttributeError(attr)


__all__ = [
    "CONTROLLERS",
    "LQR",
    "OBS_FIELDS",
    "OBS_INDEX",
    "OBS_SIZE",
    "Controller",
    "Groundhook",
    "Hybrid",
    "Passive",
    "Policy",
    "SemiActive",
    "Skyhook",
    "bryson_weights",
    "make",
    "semi_active",
    "supported_vehicles",
]
