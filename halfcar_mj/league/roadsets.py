"""Named, seeded road sets of the league: ISO 8608 classes x speeds x seeds, plus events.

A road set is a tuple of :class:`RoadCase` (one simulation each per
controller). Every case is rebuilt from its ``road`` dict with
:func:`halfcar_mj.road.make`, so a case is fully defined by plain data and the
same name gives the same roads on every machine.

=============  ===============================================================
name           cases
=============  ===============================================================
``iso-train``  classes B, C, D x speeds 10, 20 m/s x seeds 0, 1 (8 s); a
               bump and a pothole at 10 m/s; for the roll and full cars also a
               one-sided bump (left track)
``iso-test``   classes B, C, D x speeds 15, 25 m/s x seeds 100..104 (8 s); a
               bump and a pothole at 15 m/s; one-sided bump (roll, full)
``smoke-train`` class C x 20 m/s x seeds 0, 1 and a bump (3 s): for tests
``smoke-test`` class C x 15 m/s x seeds 100, 101, 102 and a bump (3 s)
``paper-train`` classes A, B, C, D x speeds 15, 25 m/s x seeds 0, 1 (5 s); a
               bump and a pothole at 15 m/s; one-sided bump (roll, full)
``paper-test`` classes A, B, C, D x speeds 10, 20, 30 m/s x seeds
               1000..1029 (30 per class and speed, 5 s); a bump and a
               pothole at 20 m/s; one-sided bump (roll, full)
=============  ===============================================================

The paper sets (:data:`halfcar_mj.league.run.PRESETS` ``"paper"``) run 5 s
per road: at the slowest test speed that is 50 m of road, five periods of the
slowest body mode (about 1 Hz) and fifty of wheel hop (about 10 Hz); the
seed-to-seed spread that a short road adds is what the 30 held-out seeds per
(class, speed) measure, and it enters every interval.

Test sets hold out the training sets' seeds and speeds (:func:`held_out`).
Every road starts flat under the wheels: the random part fades in over 5 m
from 1 m ahead of the front wheel, and an event begins where the front wheel
is 0.5 s after the start. Two-track ISO roads (roll, full car) get the
vehicle's track width.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from halfcar_mj import _checks
from halfcar_mj.errors import ParameterError
from halfcar_mj.vehicles import layout

#: Distance of the CG along the road at t = 0, m (every case).
S_START: float = 5.0
_FADE_IN = 5.0  # m
_EVENT_DELAY = 0.5  # s after the start, the front wheel reaches the event
_MARGIN = 10.0  # m of road beyond the front wheel's last position
_ROUND = 10.0  # m, road lengths are multiples of this

#: The definitions: name -> (classes, speeds m/s, seeds, event speed m/s, duration s, events).
DEFINITIONS: dict[str, dict] = {
    "iso-train": {"classes": ("B", "C", "D"), "speeds": (10.0, 20.0), "seeds": (0, 1),
                  "event_speed": 10.0, "duration": 8.0, "events": ("bump", "pothole")},
    "iso-test": {"classes": ("B", "C", "D"), "speeds": (15.0, 25.0),
                 "seeds": (100, 101, 102, 103, 104), "event_speed": 15.0, "duration": 8.0,
                 "events": ("bump", "pothole")},
    "smoke-train": {"classes": ("C",), "speeds": (20.0,), "seeds": (0, 1), "event_speed": 10.0,
                    "duration": 3.0, "events": ("bump",)},
    "smoke-test": {"classes": ("C",), "speeds": (15.0,), "seeds": (100, 101, 102),
                   "event_speed": 15.0, "duration": 3.0, "events": ("bump",)},
    "paper-train": {"classes": ("A", "B", "C", "D"), "speeds": (15.0, 25.0), "seeds": (0, 1),
                    "event_speed": 15.0, "duration": 5.0, "events": ("bump", "pothole")},
    "paper-test": {"classes": ("A", "B", "C", "D"), "speeds": (10.0, 20.0, 30.0),
                   "seeds": tuple(range(1000, 1030)), "event_speed": 20.0, "duration": 5.0,
                   "events": ("bump", "pothole")},
}
#: Road-set names.
ROADSETS: tuple[str, ...] = tuple(DEFINITIONS)


@dataclass(frozen=True)
class RoadCase:
    """One road of a set, driven at one speed for one duration.

    Attributes
    ----------
    name : str
        Unique label within the set (``"C-s1-v20"``, ``"bump-v10"``).
    kind : str
        ``"iso8608"``, ``"bump"``, ``"pothole"`` or ``"bump-left"``.
    road : dict
        Options of :func:`halfcar_mj.road.make` (with ``kind``).
    speed : float
        Forward speed, m/s.
    duration : float
        Simulated time, s.
    seed : int or None
        ISO 8608 seed (None for an event).
    group : str
        The case without its seed (``"C@20"``): the cells a seed's mean is taken over.
    """

    name: str
    kind: str
    road: dict
    speed: float
    duration: float
    seed: int | None
    group: str


@dataclass(frozen=True)
class RoadSet:
    """A named tuple of road cases.

    Attributes
    ----------
    name : str
        Road-set name (one of :data:`ROADSETS`).
    cases : tuple of RoadCase
        The cases, ISO roads first.
    """

    name: str
    cases: tuple[RoadCase, ...]

    @property
    def seeds(self) -> tuple[int, ...]:
        """ISO 8608 seeds of the set, sorted."""
        return tuple(sorted({c.seed for c in self.cases if c.seed is not None}))

    @property
    def speeds(self) -> tuple[float, ...]:
        """ISO-road speeds of the set, m/s, sorted."""
        return tuple(sorted({c.speed for c in self.cases if c.seed is not None}))


def _track_width(params) -> float | None:
    return getattr(params, "track_width", None) or getattr(params, "front_track", None)


def roadset(name: str, params, duration: float | None = None) -> RoadSet:
    """Build a named road set for a vehicle.

    Parameters
    ----------
    name : str
        One of :data:`ROADSETS`.
    params : vehicle parameters
        The vehicle (its corner positions place the roads; its track width, for
        the roll and full cars, makes the ISO roads two-track and adds the
        one-sided bump).
    duration : float or None
        Simulated time of every case in s (> 0), overriding the set's.

    Returns
    -------
    RoadSet
    """
    _checks.choice("road set", name, ROADSETS)
    d = DEFINITIONS[name]
    dur = d["duration"] if duration is None else _checks.number(
        "duration", duration, "s", low=0.0, strict=True)
    if dur > 600.0:
        raise ParameterError(f"duration must be <= 600 s for a league road, got {dur:g}")
    lay = layout(params)
    front = S_START + float(max(lay.corner_x))
    width = _track_width(params) if lay.vehicle in ("roll", "full") else None
    v_max = max((*d["speeds"], d["event_speed"]))
    length = math.ceil((front + v_max * dur + _MARGIN) / _ROUND) * _ROUND
    cases = []
    for cls in d["classes"]:
        for v in d["speeds"]:
            for seed in d["seeds"]:
                road = {"kind": "iso8608", "road_class": cls, "seed": int(seed),
                        "length": length, "start": front + 1.0, "fade_in": _FADE_IN}
                if width is not None:
                    road["track_width"] = float(width)
                cases.append(RoadCase(f"{cls}-s{seed}-v{v:g}", "iso8608", road, float(v), dur,
                                      int(seed), f"{cls}@{v:g}"))
    v = float(d["event_speed"])
    at = front + v * _EVENT_DELAY
    events = list(d["events"])
    if width is not None:
        events.append("bump-left")
    for ev in events:
        if ev == "pothole":
            road = {"kind": "pothole", "depth": 0.05, "pothole_length": 0.6, "start": at,
                    "length": length}
        else:
            road = {"kind": "bump", "amplitude": 0.05, "bump_length": 3.0, "start": at,
                    "length": length}
            if ev == "bump-left":
                road["side"] = "left"
        cases.append(RoadCase(f"{ev}-v{v:g}", ev, road, v, dur, None, f"{ev}@{v:g}"))
    return RoadSet(name, tuple(cases))


def held_out(train: RoadSet, test: RoadSet) -> dict[str, bool]:
    """Whether the test set's ISO seeds and speeds are all absent from the training set.

    Parameters
    ----------
    train, test : RoadSet
        The training and test sets.

    Returns
    -------
    dict
        ``{"seeds": bool, "speeds": bool}``.

    Raises
    ------
    ParameterError
        When the sets share an ISO seed: the test would score roads the tuning saw.
    """
    shared = sorted(set(train.seeds) & set(test.seeds))
    if shared:
        raise ParameterError(f"test road set {test.name!r} shares ISO seeds {shared} with "
                             f"training set {train.name!r}; held-out seeds are required")
    return {"seeds": True, "speeds": not (set(train.speeds) & set(test.speeds))}
