"""Sweep axes: the names a sweep may vary and the checks of their [grid] and [monte_carlo] values.

Part of the sweep file parser (:func:`halfcar_mj.sweep.spec.parse_sweep`); the
file format is documented in :mod:`halfcar_mj.sweep`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from halfcar_mj import _checks
from halfcar_mj.errors import ScenarioError
from halfcar_mj.params import current_names, params_class

__all__ = ["ALIASES", "MAX_RUNS", "sweepable"]

#: Axle-pair aliases: one sweep entry sets both fields.
ALIASES: dict[str, tuple[str, str]] = {
    "unsprung_mass": ("front_unsprung_mass", "rear_unsprung_mass"),
    "spring_stiffness": ("front_spring_stiffness", "rear_spring_stiffness"),
    "damping": ("front_damping", "rear_damping"),
    "tire_stiffness": ("front_tire_stiffness", "rear_tire_stiffness"),
    "tire_damping": ("front_tire_damping", "rear_tire_damping"),
}
#: Most runs one sweep file may expand to (checked before anything is expanded).
MAX_RUNS = 1_000_000
_ROAD_NAMES = ("road_class", "road_seed")


def sweepable(vehicle: str = "pitch") -> tuple[str, ...]:
    """Names a sweep of a vehicle may vary: its parameter fields, the front/rear aliases
    (pitch and full cars), speed, road_class and road_seed.

    Parameters
    ----------
    vehicle : str
        The base scenario's vehicle.
    """
    fields = tuple(params_class(vehicle).UNITS)
    aliases = tuple(a for a, (f, r) in ALIASES.items() if f in fields and r in fields)
    return (*fields, *aliases, "speed", *_ROAD_NAMES)


_CLASSES = "ABCDEFGH"
# Each helper below takes ``src`` (the file, for the message) and ``key`` (the key).


def number(src: str, key: str, value: Any, unit: str = "", **kw: Any) -> float:
    """``value`` of ``key`` in ``src`` as a finite float in ``unit`` (bounds as in ``kw``)."""
    return _checks.real(f"{src}: {key}", value, unit, error=ScenarioError, **kw)


def integer(src: str, key: str, value: Any, low: int = 0) -> int:
    """``value`` of ``key`` in ``src`` as an integer >= ``low``."""
    return _checks.integer(f"{src}: {key}", value, low=low, error=ScenarioError)


def _numbers(src: str, key: str, value) -> list[float]:
    """A non-empty list of finite numbers."""
    if isinstance(value, list) and not value:
        raise ScenarioError(f"{src}: {key} must be a non-empty list of numbers, got []")
    return [float(v) for v in _checks.vector(f"{src}: {key}", value, error=ScenarioError)]


def count(src: str, key: str, value: Any) -> int:
    """``value`` of ``key`` in ``src``, a count (``points``): an integer in 1 .. MAX_RUNS."""
    return _checks.integer(f"{src}: {key}", value, low=1, high=MAX_RUNS, error=ScenarioError)


def _seed_range(src: str, key: str, r) -> tuple[int, int]:
    """``[lo, hi]`` of road seeds: integers with 0 <= lo < hi."""
    if not (isinstance(r, list) and len(r) == 2):
        raise ScenarioError(f"{src}: {key} must be two integers [lo, hi] with 0 <= lo < hi, "
                            f"got {_checks.show(r)}")
    lo = integer(src, f"{key}[0]", r[0])
    hi = integer(src, f"{key}[1]", r[1], low=lo + 1)
    return lo, hi


def _classes(src: str, key: str, value) -> list[str]:
    ok = isinstance(value, list) and value and all(
        isinstance(v, str) and len(v) == 1 and v.upper() in _CLASSES for v in value)
    if not ok:
        raise ScenarioError(f'{src}: {key} must be a non-empty list of ISO 8608 classes '
                            f'"A".."H", got {_checks.show(value)}')
    return [v.upper() for v in value]


def _seeds(src: str, key: str, value) -> list[int]:
    if not (isinstance(value, list) and value):
        raise ScenarioError(f"{src}: {key} must be a non-empty list of integers >= 0, got "
                            f"{_checks.show(value)}")
    return [integer(src, f"{key}[{i}]", v) for i, v in enumerate(value)]


def fail(src: str, key: str, what: str, value: Any) -> ScenarioError:
    """The error ``"SRC: KEY must be WHAT, got VALUE"`` (returned, for ``raise``).

    Parameters
    ----------
    src, key : str
        The file and the key.
    what : str
        What was expected.
    value : Any
        The value given.
    """
    return ScenarioError(f"{src}: {key} must be {what}, got {_checks.show(value)}")


def grid_values(src: str, name: str, value: Any) -> list[tuple[str, Any]]:
    """The values of ``[grid] name`` in ``src``: ``("abs" | "rel", value)`` pairs.

    ``value`` is a list, ``{relative = ...}``, ``{range = ..., points = ...}``, or
    for ``road_seed`` ``{range = [lo, hi]}``.
    """
    key = f"[grid] {name}"
    if name == "road_class":
        return [("abs", v) for v in _classes(src, key, value)]
    if name == "road_seed":
        if isinstance(value, dict):
            _checks.keys(f"{src}: {key}:", value, ("range",), error=ScenarioError)
            lo, hi = _seed_range(src, f"{key} range", value.get("range"))
            if hi - lo > MAX_RUNS:
                raise fail(src, f"{key} range", f"at most {MAX_RUNS} seeds wide", [lo, hi])
            return [("abs", v) for v in range(lo, hi)]
        if not isinstance(value, list):
            raise fail(src, key, "a non-empty list of integers >= 0 or {range = [lo, hi]}",
                        value)
        return [("abs", v) for v in _seeds(src, key, value)]
    if isinstance(value, list):
        return [("abs", v) for v in _numbers(src, key, value)]
    if not isinstance(value, dict):
        raise fail(src, key, "a list of values or a table {relative = ...} / {range = ...}",
                    value)
    _checks.keys(f"{src}: {key}:", value, ("relative", "range", "points"), error=ScenarioError)
    if ("relative" in value) == ("range" in value):
        raise ScenarioError(f"{src}: {key} needs exactly one of 'relative' or 'range'")
    points = value.get("points")
    if "range" in value:
        r = value["range"]
        if not (isinstance(r, list) and len(r) == 2):
            raise fail(src, f"{key} range", "two numbers [lo, hi]", r)
        start, stop = _numbers(src, f"{key} range", r)
        n = count(src, f"{key} points", points)
        return [("abs", float(v)) for v in np.linspace(start, stop, n)]
    rel = value["relative"]
    if isinstance(rel, list):
        if points is not None:
            raise ScenarioError(f"{src}: {key}: 'points' goes with a single relative number")
        return [("rel", v) for v in _numbers(src, f"{key} relative", rel)]
    r = number(src, f"{key} relative", rel, low=0.0)
    n = count(src, f"{key} points", points)
    return [("rel", float(v)) for v in np.linspace(-r, r, n)]


def mc_distribution(src: str, name: str, value: Any) -> dict:
    """The distribution of ``[monte_carlo] name`` in ``src`` (``value``: its table)."""
    key = f"[monte_carlo] {name}"
    if not isinstance(value, dict):
        raise fail(src, key, "a table {relative = r} / {range = [lo, hi]} / {choice = [...]}",
                    value)
    _checks.keys(f"{src}: {key}:", value, ("relative", "range", "choice", "distribution"),
                 error=ScenarioError)
    kinds = [k for k in ("relative", "range", "choice") if k in value]
    if len(kinds) != 1:
        raise ScenarioError(f"{src}: {key} needs exactly one of 'relative', 'range', 'choice'")
    kind = kinds[0]
    dist = value.get("distribution", "uniform")
    if dist not in ("uniform", "normal"):
        raise fail(src, f"{key} distribution", '"uniform" or "normal"', dist)
    if dist == "normal" and kind != "relative":
        raise ScenarioError(f"{src}: {key}: distribution = \"normal\" goes with 'relative'")
    v = value[kind]
    if name == "road_class":
        if kind != "choice":
            raise fail(src, key, '{choice = [...]} of ISO 8608 classes "A".."H"', value)
        return {"kind": "choice", "values": _classes(src, f"{key} choice", v)}
    if name == "road_seed":
        if kind == "relative":
            raise ScenarioError(f"{src}: {key}: road_seed takes 'range' or 'choice'")
        if kind == "range":
            return {"kind": "integers", "range": list(_seed_range(src, f"{key} range", v))}
        return {"kind": "choice", "values": _seeds(src, f"{key} choice", v)}
    if kind == "relative":
        return {"kind": "relative", "relative": number(src, f"{key} relative", v, low=0.0),
                "distribution": dist}
    if kind == "range":
        if not (isinstance(v, list) and len(v) == 2):
            raise fail(src, f"{key} range", "two numbers [lo, hi] with lo <= hi", v)
        lo, hi = _numbers(src, f"{key} range", v)
        if lo > hi:
            raise fail(src, f"{key} range", "two numbers [lo, hi] with lo <= hi", v)
        return {"kind": "range", "range": [lo, hi]}
    return {"kind": "choice", "values": _numbers(src, f"{key} choice", v)}


def check_name(src: str, table: str, name: str, vehicle: str = "pitch") -> str:
    """The swept ``name`` of the ``table`` ([grid] or [monte_carlo]) in ``src``, refused
    unless ``vehicle``'s sweep may vary it.

    An old field name (``body_mass``) is read as the new one with a DeprecationWarning.
    """
    name = next(iter(current_names(params_class(vehicle), {name: None}, f"{src}: [{table}]")))
    names = sweepable(vehicle)
    if name not in names:
        fields = tuple(params_class(vehicle).UNITS)
        aliases = [n for n in names if n in ALIASES]
        raise ScenarioError(
            f"{src}: [{table}] unknown key {name!r}; expected a {params_class(vehicle).__name__}"
            f" field ({', '.join(fields)})"
            + (f", an alias ({', '.join(aliases)})" if aliases else "")
            + ", speed, road_class or road_seed"
        )
    return name
