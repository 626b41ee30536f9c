"""Roads by kind name: :func:`make` and the options of each kind (:func:`road_options`).

The scenario's ``[road]`` table is ``kind`` plus the keyword options of that
kind's constructor, so ``make(**profile.info)`` rebuilds a profile.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Any

from halfcar_mj import _checks
from halfcar_mj.errors import ParameterError
from halfcar_mj.road.files import read_crg, read_profile
from halfcar_mj.road.generators import chirp, flat, pothole, sine, speed_bump, step
from halfcar_mj.road.iso import iso8608
from halfcar_mj.road.profile import RoadProfile

_BUILDERS: dict[str, Callable[..., RoadProfile]] = {
    "flat": flat,
    "bump": speed_bump,
    "step": step,
    "sine": sine,
    "chirp": chirp,
    "pothole": pothole,
    "iso8608": iso8608,
    "crg": read_crg,
    "profile": read_profile,
}

#: Names accepted by :func:`make`.
ROAD_KINDS: tuple[str, ...] = tuple(_BUILDERS)


def road_options(kind: str) -> tuple[str, ...]:
    """Names of the options :func:`make` accepts for ``kind``, in signature order."""
    _checks.choice("kind", kind, ROAD_KINDS)
    return tuple(inspect.signature(_BUILDERS[kind]).parameters)


def make(kind: str, **options: Any) -> RoadProfile:
    """Build a road by kind name.

    Parameters
    ----------
    kind : str
        One of :data:`ROAD_KINDS`.
    **options
        Keyword options of the kind's constructor (:func:`flat`,
        :func:`speed_bump`, :func:`step`, :func:`sine`, :func:`chirp`,
        :func:`pothole`, :func:`iso8608`, :func:`~halfcar_mj.road.files.read_crg`,
        :func:`~halfcar_mj.road.files.read_profile`).

    Returns
    -------
    RoadProfile

    Raises
    ------
    ParameterError
        For an unknown kind, an unknown or missing option, or a bad value.

    Examples
    --------
    >>> road = make("bump", amplitude=0.1, start=10.0)
    >>> make(**road.info) == road
    True
    """
    valid = road_options(kind)
    sig = inspect.signature(_BUILDERS[kind])
    for name in options:
        if name not in valid:
            raise ParameterError(
                f"unknown option {name!r} for road kind {kind!r}; valid options: "
                f"{', '.join(valid)}"
            )
    missing = [p.name for p in sig.parameters.values()
               if p.default is inspect.Parameter.empty and p.name not in options]
    if missing:
        raise ParameterError(f"road kind {kind!r} needs option {missing[0]!r}; valid options: "
                             f"{', '.join(valid)}")
    return _BUILDERS[kind](**options)
