"""The controllers by name: their classes, options and the vehicles each supports.

Each controller class declares the vehicles it is designed for in one class
attribute, ``vehicles`` (a tuple of :data:`halfcar_mj.params.VEHICLES`
names); :func:`build` (behind :func:`halfcar_mj.controllers.make`), the league
(:mod:`halfcar_mj.league.space`) and through them the command line read it
there. Classes are found by module path and imported on first use, so that a
design library (python-control for ``hinf``, numba for ``fuzzy``) loads only
when its controller is asked for; this module imports no controller, so a
controller that builds another by name (:class:`~halfcar_mj.controllers.SemiActive`)
imports it without a cycle.
"""

from __future__ import annotations

import importlib
import inspect
from typing import Any

from halfcar_mj import _names
from halfcar_mj.errors import ParameterError

#: Controller names known to :func:`build` (one list with the command line's, in
#: :mod:`halfcar_mj._names`, which imports nothing).
CONTROLLERS: tuple[str, ...] = _names.CONTROLLERS

#: Module and class of each controller.
_CLASSES: dict[str, tuple[str, str]] = {
    "passive": ("passive", "Passive"),
    "lqr": ("lqr", "LQR"),
    "fuzzy": ("fuzzy", "FuzzyPDController"),
    "skyhook": ("skyhook", "Skyhook"),
    "groundhook": ("groundhook", "Groundhook"),
    "hybrid": ("groundhook", "Hybrid"),
    "semi_active": ("semi_active", "SemiActive"),
    "hinf": ("hinf", "HInf"),
    "preview": ("preview", "PreviewLQR"),
    "mpc": ("mpc", "MPC"),
}
if tuple(_CLASSES) != CONTROLLERS:  # pragma: no cover (a programming error, caught at import)
    raise ImportError(f"registry {tuple(_CLASSES)} and _names.CONTROLLERS {CONTROLLERS} differ")


def controller_class(name: str) -> type[Any]:
    """The class of a controller name (its module imported on first use).

    Parameters
    ----------
    name : str
        One of :data:`CONTROLLERS`.

    Raises
    ------
    ParameterError
        Unknown name (the message lists the valid ones).
    """
    if name not in _CLASSES:
        raise ParameterError(f"unknown controller {name!r}; expected one of {list(CONTROLLERS)}"
                             f"{_names.did_you_mean(name, CONTROLLERS)}")
    module, cls = _CLASSES[name]
    return getattr(importlib.import_module(f"halfcar_mj.controllers.{module}"), cls)


def supported_vehicles(name: str) -> tuple[str, ...]:
    """The vehicles a controller supports: its class's ``vehicles`` attribute.

    Parameters
    ----------
    name : str
        One of :data:`CONTROLLERS`.
    """
    return tuple(controller_class(name).vehicles)


def options_of(name: str) -> list[str]:
    """The keyword options of a controller (its constructor's, ``params`` excluded).

    Parameters
    ----------
    name : str
        One of :data:`CONTROLLERS`.
    """
    cls = controller_class(name)
    return [p for p in inspect.signature(cls.__init__).parameters if p not in ("self", "params")]


def check(name: str, vehicle: str, options: dict) -> type[Any]:
    """The class of ``name``, after checking that it runs on ``vehicle`` with ``options``.

    Parameters
    ----------
    name : str
        Controller name.
    vehicle : str
        Vehicle name (``params.vehicle``).
    options : dict
        Keyword options.

    Raises
    ------
    ParameterError
        Unknown name or option, or a vehicle the controller does not support.
    """
    cls = controller_class(name)
    valid = options_of(name)
    unknown = sorted(set(options) - set(valid))
    if unknown:
        raise ParameterError(
            f"unknown option {unknown[0]!r} for controller {name!r}; expected one of {valid}"
            f"{_names.did_you_mean(unknown[0], valid)}"
        )
    if vehicle not in cls.vehicles:
        raise ParameterError(f"controller {name!r} supports the {', '.join(cls.vehicles)} "
                             f"car(s), got the {vehicle} car")
    return cls


def build(name: str, params=None, **options):
    """Build a controller by name, checked by :func:`check` (no status line).

    Parameters
    ----------
    name : str
        One of :data:`CONTROLLERS`.
    params : vehicle parameters, optional
        The plant the controller is designed for (the pitch car when omitted).
    **options
        Keyword options of the controller class.
    """
    cls = check(name, getattr(params, "vehicle", "pitch"), options)
    return cls(params=params, **options)
