"""Controllers of every vehicle: passive, LQR, fuzzy, skyhook, groundhook, H-inf, MPC, ...

Build one by name with :func:`make`; every controller follows the protocol in
:mod:`halfcar_mj.controllers.base`.
"""

from __future__ import annotations

import inspect

from halfcar_mj import _names
from halfcar_mj._progress import status
from halfcar_mj.controllers.base import OBS_FIELDS, OBS_INDEX, OBS_SIZE, Controller
from halfcar_mj.controllers.groundhook import Groundhook, Hybrid
from halfcar_mj.controllers.lqr import LQR, bryson_weights
from halfcar_mj.controllers.passive import Passive
from halfcar_mj.controllers.policy import Policy
from halfcar_mj.controllers.semi_active import SemiActive, semi_active
from halfcar_mj.controllers.skyhook import Skyhook
from halfcar_mj.errors import ParameterError


def _fuzzy_cls():
    from halfcar_mj.controllers.fuzzy import FuzzyPDController

    return FuzzyPDController


#: Controller names known to :func:`make` (one list with the command line's, in
#: :mod:`halfcar_mj._names`, which imports nothing).
CONTROLLERS: tuple[str, ...] = _names.CONTROLLERS


def _registry(name: str):
    if name == "hinf":
        from halfcar_mj.controllers.hinf import HInf

        return HInf
    if name == "preview":
        from halfcar_mj.controllers.preview import PreviewLQR

        return PreviewLQR
    if name == "mpc":
        from halfcar_mj.controllers.mpc import MPC

        return MPC
    return {"passive": Passive, "lqr": LQR, "skyhook": Skyhook, "groundhook": Groundhook,
            "hybrid": Hybrid, "semi_active": SemiActive}.get(name) or _fuzzy_cls()


#: Designs that take more than 2 s, by vehicle: they show a status line on a
#: terminal (H-infinity on the full car: about 2.5 s, 0.1 s on the quarter car).
_SLOW_DESIGNS: dict[str, tuple[str, ...]] = {"full": ("hinf",), "roll": ("hinf",)}


def make(name: str, params=None, **options) -> Controller:
    """Build a controller by name.

    Parameters
    ----------
    name : str
        One of :data:`CONTROLLERS`.
    params : VehicleParams, optional
        The parameters the controller is designed for (nominal plant).
    **options
        Keyword options of the controller class.

    Raises
    ------
    ParameterError
        Unknown name (the message lists the valid ones) or unknown option.
    """
    if name not in CONTROLLERS:
        raise ParameterError(f"unknown controller {name!r}; expected one of {list(CONTROLLERS)}"
                             f"{_names.did_you_mean(name, CONTROLLERS)}")
    cls = _registry(name)
    valid = [p for p in inspect.signature(cls.__init__).parameters if p not in ("self", "params")]
    unknown = sorted(set(options) - set(valid))
    if unknown:
        raise ParameterError(
            f"unknown option {unknown[0]!r} for controller {name!r}; expected one of {valid}"
            f"{_names.did_you_mean(unknown[0], valid)}"
        )
    vehicle = getattr(params, "vehicle", "pitch")
    if name in _SLOW_DESIGNS.get(vehicle, ()):
        with status(f"designing {name} for the {vehicle} car"):
            return cls(params=params, **options)
    return cls(params=params, **options)


def __getattr__(attr: str):
    if attr in ("FuzzyPD", "FuzzyPDController"):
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
]
