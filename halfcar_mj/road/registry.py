"""Roads by kind name: :func:`make` and the options of each kind (:func:`road_options`).

The scenario's ``[road]`` table is ``kind`` plus the keyword options of that
kind's constructor, so ``make(**profile.info)`` rebuilds a profile.

Kind ``sum`` (:func:`road_sum`) adds the heights of several generated roads on
one grid, so that one road holds several events (a bump, then a cleat)::

    [road]
    kind = "sum"
    length = 100.0
    ds = 0.02
    parts = [
        { kind = "bump", amplitude = 0.1, bump_length = 3.0, start = 30.0 },
        { kind = "cleat", height = 0.05, cleat_length = 0.1, start = 50.0 },
    ]
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Any

import numpy as np

from halfcar_mj import _checks
from halfcar_mj.errors import ParameterError
from halfcar_mj.road._grid import DEFAULT_DS, DEFAULT_LENGTH, _grid
from halfcar_mj.road.files import read_crg, read_profile
from halfcar_mj.road.generators import (
    chirp,
    cleat,
    flat,
    pothole,
    profile_from,
    sine,
    speed_bump,
    step,
)
from halfcar_mj.road.iso import iso8608
from halfcar_mj.road.profile import RoadProfile

#: Options of every part of a :func:`road_sum` that the sum sets, once, for all.
_GRID_OPTIONS: tuple[str, ...] = ("length", "ds", "s0")


def road_sum(parts: list, length: float = DEFAULT_LENGTH, ds: float = DEFAULT_DS, *,
             s0: float = 0.0) -> RoadProfile:
    """The sum of the heights of several generated roads on one grid.

    Each part is built on the sum's grid (its ``length``, ``ds`` and ``s0``) and
    the heights are added sample by sample, track by track: where two parts
    overlap their heights add up. The sum has two tracks when any part has.

    Parameters
    ----------
    parts : list of dict
        One table per part: ``kind`` (one of :data:`SUM_PART_KINDS`) and that
        kind's options, without ``length``, ``ds`` or ``s0``; at least one.
    length : float, optional
        Grid length in m (default 100).
    ds : float, optional
        Grid spacing in m (default 0.02); every part must resolve its feature
        at this spacing.
    s0 : float, optional
        Travel distance of the first sample in m (default 0).

    Returns
    -------
    RoadProfile
        Named after its parts (``"bump+cleat"``); ``info["parts"]`` holds every
        part's options, so ``make(**profile.info)`` rebuilds it.

    Notes
    -----
    A scenario's ``[road]`` checks (the ``track_width`` it fills in for an
    ``iso8608`` road on the roll and full cars, the refusal of ``side =
    "right"`` on a one-track car) look at the top-level kind only: give an
    ``iso8608`` part its own ``track_width`` for two tracks, and remember that
    the quarter and pitch cars drive on the left track.

    Raises
    ------
    ParameterError
        For no parts, a part that is not a table, has no or a wrong ``kind``,
        sets a grid option, or has a bad option (the message names
        ``parts[i]``).
    """
    _, length, ds, s0 = _grid(length, ds, s0)
    if not isinstance(parts, list | tuple) or not parts:
        raise ParameterError(f"parts must be a list of at least one road table, got "
                             f"{_checks.show(parts)}")
    built, infos = [], []
    for i, part in enumerate(parts):
        where = f"parts[{i}]"
        part = dict(_checks.table(where, part))
        if "kind" not in part:
            raise ParameterError(f"{where} needs a 'kind' (one of {', '.join(SUM_PART_KINDS)})")
        kind = _checks.choice(f"{where}.kind", part.pop("kind"), SUM_PART_KINDS)
        fixed = [k for k in _GRID_OPTIONS if k in part]
        if fixed:
            raise ParameterError(f"{where}.{fixed[0]} must not be set, got {part[fixed[0]]!r}: "
                                 "the sum's grid (length, ds, s0) holds for every part")
        try:
            profile = make(kind, **part, length=length, ds=ds, s0=s0)
        except ParameterError as exc:
            raise ParameterError(f"{where} ({kind}): {exc}") from None
        built.append(profile)
        infos.append({k: v for k, v in profile.info.items() if k not in _GRID_OPTIONS})
    left = np.sum([p.z_left for p in built], axis=0)
    right = np.sum([p.track_z("right") for p in built], axis=0)
    two = any(p.is_two_track for p in built)
    name = "+".join(p.name for p in built)
    info = {"kind": "sum", "parts": infos, "length": length, "ds": ds, "s0": s0}
    return profile_from(name, left, ds, s0, info, z_right=right if two else None)


_BUILDERS: dict[str, Callable[..., RoadProfile]] = {
    "flat": flat,
    "bump": speed_bump,
    "step": step,
    "sine": sine,
    "chirp": chirp,
    "pothole": pothole,
    "cleat": cleat,
    "iso8608": iso8608,
    "sum": road_sum,
    "crg": read_crg,
    "profile": read_profile,
}

#: Kinds a :func:`road_sum` can add: the generated roads (not the files, nor a sum).
SUM_PART_KINDS: tuple[str, ...] = tuple(k for k in _BUILDERS
                                        if k not in ("crg", "profile", "sum"))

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
        :func:`pothole`, :func:`cleat`, :func:`iso8608`,
        :func:`~halfcar_mj.road.files.read_crg`,
        :func:`~halfcar_mj.road.files.read_profile`, :func:`road_sum`).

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
