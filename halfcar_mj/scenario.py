"""Scenarios: vehicle, road, speed, duration, initial state, controller options and cost.

A scenario is a TOML file. The shipped ones live in ``halfcar_mj/scenarios``
(``halfcar scenarios`` lists them); a user passes a path for their own.
Every key is checked: an unknown key or a bad value gives a
:class:`~halfcar_mj.errors.ScenarioError` on one line naming the file, the key,
the value and what was expected.

Keys
----
=====================  ===========================================================
key                    meaning
=====================  ===========================================================
name, description      strings
vehicle                ``"quarter"``, ``"pitch"`` (default), ``"roll"`` or ``"full"``;
                       or a ``[vehicle]`` table (below)
speed                  m/s, >= 0, constant forward speed
duration               s, > 0 (refused if the run would store more than
                       :data:`MAX_RUN_VALUES` numbers, or drive off the road)
s_start                m, distance of the CG along the road at t = 0
control_dt             s, control period (integer multiple of the timestep), optional
x0                     the vehicle's initial state (error from equilibrium): 4
                       numbers (quarter), 8 (pitch: seed Table 1; roll), 14 (full)
[road]                 ``kind`` plus the options of :func:`halfcar_mj.road.make`;
                       required (a flat road only by ``kind = "flat"``); a
                       relative ``path`` (a road file) is taken from the
                       scenario file's folder and must name an existing file
[vehicle]              ``type = "quarter" | "pitch" | "roll" | "full"`` (default
                       ``"pitch"``) plus fields of that vehicle's parameter class
                       overriding its defaults
[model]                u_max (N, one number or one per actuator), actuator_lag (s),
                       unilateral_tires (a TOML boolean), timestep (s), integrator,
                       geometry (``"spatial"`` default, or ``"joint"``: exactly
                       linear suspensions, see ModelOptions)
[cost]                 x_max (m, m, m/s, m/s: 4 numbers, one per cost block,
                       applied to every corner, or one per cost-vector entry),
                       u_max (N, one number or one per actuator): W, R of the cost J
[controllers.NAME]     options of controller NAME (see halfcar_mj.controllers)
=====================  ===========================================================

TOML cannot hold both ``vehicle = "full"`` and a ``[vehicle]`` table, so the
vehicle is named either by the string (defaults) or by the table's ``type``
key (with field overrides).

Tracks: the quarter and pitch cars drive on the road's left track, so a
one-sided event under the right track (``side = "right"``) is refused for them.
For the roll and full cars an ISO 8608 road without ``track_width`` gets the
vehicle's track width (``track_width`` of the roll car, ``front_track`` of the
full car), so both tracks carry the left/right coherence of
:func:`halfcar_mj.road.iso8608_coherence`.

No silent road: a file without a ``[road]`` table (an empty file included) is
refused, and so is a file whose wheels never meet a change of their road height
within ``duration`` (``speed = 0`` before a bump, a bump beyond the end of the
run); the message gives the time the first wheel would need
(:func:`first_event`). A flat road is written ``kind = "flat"``.

:func:`with_vehicle` moves a scenario onto another vehicle; its initial error
is mapped by meaning (:func:`map_initial_state`: body bounce, pitch and roll and
the wheels' displacements through the two layouts) and the mapping is stated
in :attr:`Scenario.notes`.

The cost vector (the block order of the vehicle-family interface) is
``e = [travel, tire deflection, corner velocity, wheel velocity]``, each block
one entry per corner; for the quarter, pitch and roll cars it equals the state.
Bryson bounds default to 0.05 m, 0.01 m, 0.1 m/s and 1.0 m/s per block and
3000 N per actuator.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from halfcar_mj import _checks, _sections, cost, road, suspension
from halfcar_mj._names import CONTROLLERS, did_you_mean
from halfcar_mj.errors import ParameterError, ScenarioError
from halfcar_mj.model import GEOMETRIES, ModelOptions
from halfcar_mj.params import VEHICLES, VehicleParams, params_class
from halfcar_mj.tire import TIRES
from halfcar_mj.vehicles import layout

_TOP_KEYS = {
    "name", "description", "speed", "duration", "s_start", "control_dt", "x0",
    "road", "vehicle", "model", "cost", "controllers",
}

#: Default vehicle.
DEFAULT_VEHICLE: str = "pitch"
_ONE_TRACK: frozenset[str] = frozenset({"quarter", "pitch"})

#: Default Bryson bounds per cost block and per actuator force (the cost module's).
BRYSON_X_MAX: tuple[float, ...] = cost.DEFAULT_X_MAX
BRYSON_U_MAX: float = cost.DEFAULT_U_MAX
#: Largest number of values a run of the scenario may store, estimated as
#: ``ceil(duration / timestep) * (2 n_states + 11 n_corners + 8)`` (the columns
#: of :class:`halfcar_mj.simulate.SimResult`): 2.5e8 float64 values, 2 GB.
MAX_RUN_VALUES: int = 250_000_000


def _blocks(x_max: tuple[float, ...], n_corners: int) -> tuple[float, ...]:
    """Per-block bounds (4) expanded to the cost vector (4 n_c), block by block."""
    return tuple(float(v) for v in x_max for _ in range(n_corners))


@dataclass(frozen=True)
class Scenario:
    """A parsed scenario (see the module docstring for the keys and units).

    Attributes
    ----------
    name : str
        Scenario name (defaults to the file's stem).
    description : str
        Free-text description.
    speed : float
        Constant forward speed in m/s (>= 0).
    duration : float
        Simulated time in s (> 0).
    s_start : float
        Distance of the CG along the road at t = 0, in m.
    control_dt : float or None
        Control period in s (an integer multiple of the physics timestep);
        None means the controller runs every physics step.
    x0 : tuple of float
        Initial state of the vehicle (error from equilibrium; m, rad, m/s,
        rad/s): 4 entries (quarter), 8 (pitch: seed Table 1; roll), 14 (full).
    road_spec : dict
        Road ``kind`` plus the options of :func:`halfcar_mj.road.make`.
    vehicle : VehicleParams or another vehicle parameter class
        Vehicle parameters (the vehicle's defaults with the file's overrides).
    model : ModelOptions
        MuJoCo model options (force limits in N, actuator lag in s, tires, timestep in s).
    x_max : tuple of float
        Bryson bounds on the cost vector ``e`` (4 entries per corner: travel m,
        tire deflection m, corner velocity m/s, wheel velocity m/s, each block
        in corner order): W of J. For the pitch car these are the 8 Table 1 states.
    u_max : tuple of float
        Bryson bounds on each actuator force in N (actuator order): R of J.
    controller_options : dict
        Controller name to its keyword options (``[controllers.NAME]``).
    source : str
        Where the scenario came from (file path, ``"<dict>"`` or ``"<builtin>"``);
        used in error messages.
    vehicle_name : str
        ``"quarter"``, ``"pitch"``, ``"roll"`` or ``"full"``.
    notes : tuple of str
        What was changed on the way to this scenario that a report must state
        (e.g. how :func:`with_vehicle` mapped the initial error); empty for a
        scenario read from its file as written.
    """

    name: str
    description: str = ""
    speed: float = 5.0
    duration: float = 10.0
    s_start: float = 5.0
    control_dt: float | None = None
    x0: tuple[float, ...] = (0.0,) * 8
    road_spec: dict = field(default_factory=lambda: {"kind": "flat"})
    vehicle: Any = field(default_factory=VehicleParams)
    model: ModelOptions = field(default_factory=ModelOptions)
    x_max: tuple[float, ...] = _blocks(BRYSON_X_MAX, 2)
    u_max: tuple[float, ...] = (BRYSON_U_MAX, BRYSON_U_MAX)
    controller_options: dict = field(default_factory=dict)
    source: str = "<builtin>"
    vehicle_name: str = DEFAULT_VEHICLE
    notes: tuple[str, ...] = ()

    def road(self):
        """Build the road profile (:class:`halfcar_mj.road.RoadProfile`)."""

        spec = dict(self.road_spec)
        kind = spec.pop("kind")
        try:
            return road.make(kind, **spec)
        except ParameterError as exc:
            raise ScenarioError(f"{self.source}: [road] {exc}") from None

    def weights(self) -> tuple[np.ndarray, np.ndarray]:
        """W (on the cost vector; Q on the state for quarter/pitch/roll) and R of J.

        Bryson's rule, ``W = diag(1 / x_max**2)``, ``R = diag(1 / u_max**2)``,
        from [cost], by :func:`halfcar_mj.cost.bryson_weights`; for the pitch
        car the result is the seed's eq. (17) (8x8, 2x2).

        Returns
        -------
        W : numpy.ndarray, shape (4 n_c, 4 n_c)
            Weight of the cost vector (1 / its unit squared), diagonal.
        R : numpy.ndarray, shape (n_c, n_c)
            Weight of the actuator forces, 1/N^2, diagonal.
        """
        return cost.bryson_weights(layout(self.vehicle).n_corners, self.x_max, self.u_max)

    def to_dict(self) -> dict:
        """A JSON-serialisable description that :func:`parse_scenario` reads back.

        ``"vehicle"`` is the ``[vehicle]`` table: ``{"type": vehicle_name,
        **fields}``; ``"source"`` is informative (drop it, and a None
        ``control_dt``, before parsing).
        """
        # The pitch car's form is the one from before the vehicle family (no "type", u_max
        # per actuator): stored sweep runs are keyed by a hash of this dict.
        vehicle = self.vehicle.to_dict()
        if self.vehicle_name != "pitch":
            vehicle = {"type": self.vehicle_name, **vehicle}
        model = {k: getattr(self.model, k) for k in ModelOptions.__dataclass_fields__}
        if model["geometry"] == "spatial":  # the default: stored runs keep their hash
            del model["geometry"]
        if model["tire"] == "point":  # the default: stored runs keep their hash
            del model["tire"]
        if model["suspension"] is None:  # the default: stored runs keep their hash
            del model["suspension"]
        else:
            s = model["suspension"]
            model["suspension"] = ([dataclasses.asdict(x) for x in s] if isinstance(s, tuple)
                                   else dataclasses.asdict(s))
        return {
            "name": self.name, "description": self.description, "speed": self.speed,
            "duration": self.duration, "s_start": self.s_start, "control_dt": self.control_dt,
            "x0": list(self.x0), "road": dict(self.road_spec),
            "vehicle": vehicle,
            "model": model,
            "cost": {"x_max": list(self.x_max), "u_max": list(self.u_max)},
            "controllers": self.controller_options, "source": self.source,
        }


def scenario_dir() -> Path:
    """Folder of the shipped scenario files."""
    return Path(str(resources.files("halfcar_mj"))) / "scenarios"


def shipped_scenarios() -> dict[str, Path]:
    """Shipped scenario names to their files."""
    return {p.stem: p for p in sorted(scenario_dir().glob("*.toml"))}


def _number(src: str, key: str, value: Any, low: float | None = None, strict: bool = False,
            unit: str = "") -> float:
    return _checks.real(f"{src}: {key}", value, unit, low=low, strict=strict,
                        error=ScenarioError)


def _table(src: str, key: str, value: Any) -> dict:
    return _checks.table(f"{src}: [{key}]", value, error=ScenarioError)


def _list_of(src: str, key: str, value: Any, lengths: tuple[int, ...], what: str,
             unit: str, scalar: bool = False) -> tuple[float, ...]:
    """A list of positive numbers of one of ``lengths`` (or a number if ``scalar``)."""
    if scalar and _checks.is_number(value):
        return (_number(src, key, value, 0.0, strict=True, unit=unit),)
    if isinstance(value, np.ndarray) and value.ndim == 1:
        value = value.tolist()
    lens = " or ".join(str(n) for n in sorted(set(lengths)))
    one = "one number or " if scalar else ""
    if not isinstance(value, (list, tuple)) or len(value) not in lengths:
        got = f"{len(value)} entries" if isinstance(value, (list, tuple)) else _checks.show(value)
        raise ScenarioError(f"{src}: {key} must be {one}a list of {lens} numbers ({what}), "
                            f"got {got}")
    return tuple(_number(src, f"{key}[{i}]", v, 0.0, strict=True, unit=unit)
                 for i, v in enumerate(value))


def _layout(params: Any) -> tuple[int, int, tuple[float, ...]]:
    """(n_states, n_corners, corner x positions in m) of a vehicle."""
    lay = layout(params)
    return int(lay.n_states), int(lay.n_corners), tuple(float(x) for x in lay.corner_x)


# ------------------------------------------------------------------ one parser per table


def _top(src: str, data: dict) -> dict[str, Any]:
    """The top-level keys: name, description, speed, duration, s_start, control_dt."""
    _checks.keys(f"{src}:", data, _TOP_KEYS, error=ScenarioError)
    name, description = _sections.header(src, data)
    kw: dict[str, Any] = {"source": src, "name": name or "scenario", "description": description}
    limits: dict[str, tuple[float | None, bool, str]] = {
        "speed": (0.0, False, "m/s"), "duration": (0.0, True, "s"), "s_start": (None, False, "m"),
        "control_dt": (0.0, True, "s"),
    }
    for key, (low, strict, unit) in limits.items():
        if key in data:
            kw[key] = _number(src, key, data[key], low, strict=strict, unit=unit)
    return kw


def _vehicle(src: str, value: Any) -> tuple[str, Any]:
    """(vehicle name, parameters) from ``vehicle = NAME`` or a ``[vehicle]`` table."""
    if isinstance(value, str):
        name, fields = value, {}
    elif isinstance(value, dict):
        fields = dict(value)
        name = fields.pop("type", DEFAULT_VEHICLE)
        if not isinstance(name, str):
            raise ScenarioError(f"{src}: [vehicle] type must be one of {', '.join(VEHICLES)}, "
                                f"got {_checks.show(name)}")
    else:
        raise ScenarioError(f"{src}: vehicle must be one of {', '.join(VEHICLES)} or a "
                            f"[vehicle] table, got {_checks.show(value)}")
    _checks.choice(f"{src}: vehicle", name, VEHICLES, error=ScenarioError)
    where = f"{src}: [vehicle]"
    try:
        return name, params_class(name).from_dict(fields, where)
    except ParameterError as exc:
        raise ScenarioError(str(exc)) from None


def _model(src: str, table: dict, n_corners: int) -> ModelOptions:
    """The [model] table: MuJoCo model options, one force limit per actuator."""
    _checks.keys(f"{src}: [model]", table, ModelOptions.__dataclass_fields__,
                 error=ScenarioError)
    kw = dict(table)
    if "u_max" in kw:
        u = _list_of(src, "[model] u_max", kw["u_max"], (n_corners,),
                     "force limit per actuator", "N", scalar=True)
        kw["u_max"] = u[0] if len(u) == 1 else u
    if "unilateral_tires" in kw:
        kw["unilateral_tires"] = _checks.boolean(f"{src}: [model] unilateral_tires",
                                                 kw["unilateral_tires"], error=ScenarioError)
    if "actuator_lag" in kw:
        kw["actuator_lag"] = _number(src, "[model] actuator_lag", kw["actuator_lag"], 0.0,
                                     unit="s")
    if "timestep" in kw:
        kw["timestep"] = _number(src, "[model] timestep", kw["timestep"], 0.0, strict=True,
                                 unit="s")
    if "integrator" in kw:
        _checks.string(f"{src}: [model] integrator", kw["integrator"], error=ScenarioError)
    if "geometry" in kw:
        _checks.choice(f"{src}: [model] geometry", kw["geometry"], GEOMETRIES,
                       error=ScenarioError)
    if "tire" in kw:
        _checks.choice(f"{src}: [model] tire", kw["tire"], TIRES, error=ScenarioError)
    if kw.get("suspension") is not None:  # (to_dict writes None; TOML has no None)
        try:
            kw["suspension"] = suspension.from_table(kw["suspension"], n_corners,
                                                     "[model] suspension")
        except ParameterError as exc:
            raise ScenarioError(f"{src}: {exc}") from None
    try:
        opts = ModelOptions(**kw)
        # One limit per actuator, so that equal scenarios compare (and hash) equal.
        return dataclasses.replace(opts, u_max=opts.forces(n_corners))
    except (ParameterError, TypeError, ValueError) as exc:
        raise ScenarioError(f"{src}: [model] {_sections.first_line(exc)}") from None


def _x0(src: str, value: Any, n_states: int, vehicle: str) -> tuple[float, ...]:
    """``x0``: the vehicle's initial state, one number per state."""
    if isinstance(value, np.ndarray) and value.ndim == 1:
        value = value.tolist()
    if not isinstance(value, (list, tuple)) or len(value) != n_states:
        got = f"{len(value)} entries" if isinstance(value, (list, tuple)) else _checks.show(value)
        raise ScenarioError(f"{src}: x0 must be {n_states} numbers for the {vehicle} car "
                            f"(its state size), got {got}")
    return tuple(_number(src, f"x0[{i}]", v) for i, v in enumerate(value))


def _road(src: str, data: dict, vehicle: str, params: Any,
          base_dir: Path | None) -> dict[str, Any]:
    """The [road] table: required, with a ``kind``; a ``path`` resolved from ``base_dir``.

    A relative ``path`` (a road file) is taken from ``base_dir`` (the scenario
    file's folder), whatever the kind, and must name an existing file.
    """
    if not data:
        raise ScenarioError(f"{src}: the scenario is empty; it needs at least a [road] table "
                            "(write kind = \"flat\" for a flat road)")
    if "road" not in data:
        raise ScenarioError(f"{src}: [road] is missing; write kind = \"flat\" for a flat road")
    road = dict(_table(src, "road", data["road"]))
    if "kind" not in road:
        raise ScenarioError(f"{src}: [road] needs a 'kind' key (write kind = \"flat\" for a "
                            "flat road)")
    if "path" in road:
        road["path"] = str(_sections.file_path(src, "[road] path", road["path"], base_dir))
    return _road_spec(src, road, vehicle, params)


def _cost(src: str, value: Any, n_corners: int) -> dict[str, tuple[float, ...]]:
    """The [cost] table: Bryson bounds ``x_max`` (per block or entry) and ``u_max``."""
    table = _table(src, "cost", value)
    _checks.keys(f"{src}: [cost]", table, ("x_max", "u_max"), error=ScenarioError)
    x_max = BRYSON_X_MAX
    if "x_max" in table:
        x_max = _list_of(src, "[cost] x_max", table["x_max"], (4, 4 * n_corners),
                         "per cost block, or per cost-vector entry", "")
    u_max: tuple[float, ...] = (BRYSON_U_MAX,)
    if "u_max" in table:
        u_max = _list_of(src, "[cost] u_max", table["u_max"], (n_corners,), "per actuator",
                         "N", scalar=True)
    return {"x_max": _blocks(x_max, n_corners) if len(x_max) == 4 else x_max,
            "u_max": u_max * n_corners if len(u_max) == 1 else u_max}


def _controllers(src: str, value: Any) -> dict[str, dict]:
    """The [controllers.NAME] tables: known controller names, each a table of options."""
    ctrls = _table(src, "controllers", value)
    for cname, opts in ctrls.items():
        if cname not in CONTROLLERS:
            raise ScenarioError(
                f"{src}: [controllers.{cname}] unknown controller; expected one of "
                f"{', '.join(CONTROLLERS)}{did_you_mean(cname, CONTROLLERS)}")
        _table(src, f"controllers.{cname}", opts)
    return {k: dict(v) for k, v in ctrls.items()}


def _check_size(src: str, duration: float, timestep: float, n_states: int,
                n_corners: int) -> None:
    """Refuse a run whose stored result would exceed :data:`MAX_RUN_VALUES`."""
    steps = duration / timestep  # float: no overflow for any finite inputs
    row = 2 * n_states + 11 * n_corners + 8
    if not math.isfinite(steps) or math.ceil(steps) * row > MAX_RUN_VALUES:
        raise ScenarioError(
            f"{src}: duration = {duration:g} s at timestep {timestep:g} s is {steps:.3g} steps "
            f"x {row} stored values = {steps * row:.3g}, above the limit {MAX_RUN_VALUES:.3g}; "
            f"use duration <= {MAX_RUN_VALUES // row * timestep:g} s"
        )


def _road_spec(src: str, road: dict, name: str, params) -> dict:
    """The [road] table with the vehicle's track width filled in where needed."""
    road = dict(road)
    side = road.get("side", "both")
    if name in _ONE_TRACK and side == "right":
        raise ScenarioError(f"{src}: [road] side = 'right' leaves the {name} car's road flat "
                            "(one-track vehicles drive on the left track); use 'left' or "
                            "'both'")
    if road.get("kind") in ("iso8608", "crg") and name not in _ONE_TRACK \
            and "track_width" not in road:
        width = getattr(params, "track_width", None) or getattr(params, "front_track", None)
        if width is None:
            raise ScenarioError(f"{src}: [road] the {name} car needs track_width (m) for its "
                                f"two-track {road['kind']} road")
        road["track_width"] = float(width)
    return road


def _check_road_covers(src: str, sc: Scenario, profile, corner_x: tuple[float, ...]) -> None:
    lo = sc.s_start + min(corner_x)
    hi = sc.s_start + max(corner_x) + sc.speed * sc.duration
    if lo < profile.s0 - 1e-9 or hi > profile.s_end + 1e-9:
        raise ScenarioError(
            f"{src}: the road covers s = {profile.s0:g}..{profile.s_end:g} m but the wheels "
            f"travel s = {lo:g}..{hi:g} m in duration {sc.duration:g} s at speed "
            f"{sc.speed:g} m/s; lengthen [road] length or shorten duration"
        )


#: A change of the road height under a wheel larger than this marks a road event, m
#: (the threshold of :func:`halfcar_mj.compare.extra.event_time`).
EVENT_HEIGHT: float = 1e-6


@dataclass(frozen=True)
class RoadEvent:
    """Where and when the first wheel meets the first change of its road height.

    Attributes
    ----------
    corner : str
        Name of the corner whose wheel meets it first (``""`` for the quarter car).
    distance : float
        Distance from that wheel's position at t = 0 to the change, m
        (``inf`` when the road ahead of every wheel stays at its height).
    time : float
        ``distance / speed``, s (``inf`` at ``speed = 0`` or without a change ahead).
    """

    corner: str
    distance: float
    time: float


def first_event(sc: Scenario, profile=None) -> RoadEvent:
    """The first change of road height any wheel meets, driving at the scenario's speed.

    Each wheel starts at ``s_start + x_corner`` on its own track (the left one for
    the quarter and pitch cars). The event is the last grid sample before the
    height ahead first differs from the height under the wheel at t = 0 by more
    than :data:`EVENT_HEIGHT`, as :func:`halfcar_mj.compare.extra.event_time` reads
    it from a run.

    Parameters
    ----------
    sc : Scenario
        The scenario.
    profile : RoadProfile, optional
        ``sc.road()``, when already built.

    Returns
    -------
    RoadEvent
        The wheel, the distance in m and the time in s (``inf`` when never).
    """
    profile = sc.road() if profile is None else profile
    lay = layout(sc.vehicle)
    s_grid = profile.s
    best = RoadEvent("", math.inf, math.inf)
    for corner in lay.corners:
        s0 = sc.s_start + corner.x
        z = profile.track_z(corner.track)
        z0 = float(np.interp(s0, s_grid, z))
        ahead = np.flatnonzero((s_grid > s0) & (np.abs(z - z0) > EVENT_HEIGHT))
        if not ahead.size:
            continue
        distance = max(float(s_grid[max(int(ahead[0]) - 1, 0)]) - s0, 0.0)
        if distance < best.distance:
            if sc.speed > 0.0:
                t = distance / sc.speed
            else:
                t = 0.0 if distance == 0.0 else math.inf
            best = RoadEvent(corner.name, distance, t)
    return best


def _check_event_reached(src: str, sc: Scenario, profile) -> None:
    """Refuse a non-flat road whose first event no wheel meets within the run."""
    if sc.road_spec.get("kind") == "flat":
        return
    ev = first_event(sc, profile)
    if ev.time <= sc.duration:
        return
    kind = sc.road_spec.get("kind")
    wheel = f"the {ev.corner} wheel" if ev.corner else "the wheel"
    if not math.isfinite(ev.distance):
        raise ScenarioError(
            f"{src}: the [road] ({kind!r}) never changes height ahead of the wheels from "
            f"s_start = {sc.s_start:g} m on, so the run would see a flat road; move the event "
            "ahead of the wheels, or write kind = \"flat\" for a flat road")
    if sc.speed <= 0.0:
        raise ScenarioError(
            f"{src}: at speed = {sc.speed:g} m/s the car never reaches the first road event "
            f"({kind!r}, {ev.distance:g} m ahead of {wheel}); set speed > 0 (at 1 m/s it needs "
            f"{ev.distance:g} s), or write kind = \"flat\" for a flat road")
    raise ScenarioError(
        f"{src}: {wheel} meets the first road event ({kind!r}, {ev.distance:g} m ahead) at "
        f"t = {ev.time:.4g} s, after the run ends at duration = {sc.duration:g} s; use "
        f"duration > {ev.time:.4g} s, or move the event closer")


def parse_scenario(data: dict, source: str = "<dict>", *,
                   require_event: bool = False, base_dir: str | Path | None = None) -> Scenario:
    """Check a scenario mapping (a parsed TOML document) and build the Scenario.

    Each table has its own parser (top-level keys, ``[vehicle]``, ``[model]``,
    ``x0``, ``[road]``, ``[cost]``, ``[controllers.NAME]``); the header and the
    controller checks are the ones sweep files share (:mod:`halfcar_mj._sections`).

    Parameters
    ----------
    data : dict
        The scenario mapping (keys as in the module docstring).
    source : str
        Name of where ``data`` came from (e.g. the file path), used in error messages.
    require_event : bool
        Also refuse a road other than ``kind = "flat"`` whose first event no
        wheel meets within ``duration`` (:func:`first_event`). :func:`load_scenario`
        sets it for every file; programmatic callers (a sweep shortening the
        seed to its initial-error response) may leave it off, and the compare
        report then says that the run ends before the event.
    base_dir : str or Path, optional
        Folder a relative ``[road] path`` is taken from (:func:`load_scenario`
        passes the file's folder); None takes it from the working folder.

    Returns
    -------
    Scenario
        The validated scenario.

    Raises
    ------
    ScenarioError
        On an unknown key or a bad value, a missing ``[road]`` (an empty
        mapping included), a ``[road] path`` that names no file, an x0 or list
        of the wrong length for the vehicle, a run too large to store, a road
        shorter than the run, or (with ``require_event``) a road event no wheel
        meets within the run.
    """
    src = source
    if not isinstance(data, dict):
        raise ScenarioError(f"{src}: a scenario must be a table, got {type(data).__name__}")
    kw = _top(src, data)
    vname, params = _vehicle(src, data.get("vehicle", DEFAULT_VEHICLE))
    kw["vehicle_name"], kw["vehicle"] = vname, params
    n_states, n_corners, corner_x = _layout(params)
    model = _model(src, _table(src, "model", data.get("model", {})), n_corners)
    kw["model"] = model
    _check_size(src, kw.get("duration", Scenario.duration), float(model.timestep), n_states,
                n_corners)
    kw["x0"] = _x0(src, data["x0"], n_states, vname) if "x0" in data else (0.0,) * n_states
    kw["road_spec"] = _road(src, data, vname, params,
                            None if base_dir is None else Path(base_dir))
    kw.update(_cost(src, data.get("cost", {}), n_corners))
    if "controllers" in data:
        kw["controller_options"] = _controllers(src, data["controllers"])
    sc = Scenario(**kw)
    profile = sc.road()  # validate the road options now, with the file's name in the message
    _check_road_covers(src, sc, profile, corner_x)
    if require_event:
        _check_event_reached(src, sc, profile)
    for cname, opts in sc.controller_options.items():
        _sections.check_controller(src, f"[controllers.{cname}]", cname, sc.vehicle, opts)
    return sc


def load_scenario(scenario) -> Scenario:
    """A Scenario from a shipped name, a TOML path or a Scenario (returned as is).

    Parameters
    ----------
    scenario : str, os.PathLike or Scenario
        A shipped scenario name, the path of a TOML file, or a Scenario.

    Returns
    -------
    Scenario
        The loaded (or given) scenario.

    Raises
    ------
    ScenarioError
        If the name/path is unknown or unreadable, or the file is invalid
        (including a missing ``[road]`` and a road event that no wheel meets
        within the run: a file says what it runs, nothing is filled in silently).
    """
    if isinstance(scenario, Scenario):
        return scenario
    shipped = shipped_scenarios()
    if isinstance(scenario, str) and scenario in shipped:
        path = shipped[scenario]
    else:
        try:
            path = Path(scenario)
        except TypeError:
            raise ScenarioError(f"scenario must be a shipped name, a path or a Scenario, got "
                                f"{_checks.show(scenario)}") from None
        if not path.is_file():
            raise ScenarioError(
                f"scenario {str(scenario)!r} is neither a shipped scenario "
                f"({', '.join(shipped)}) nor a readable file"
            )
    data = _checks.read_toml(path, "a scenario file", error=ScenarioError)
    return parse_scenario(data, source=str(path), require_event=True, base_dir=path.parent)


def _signs(values: np.ndarray) -> np.ndarray:
    return np.sign(np.round(values, 9))


def map_initial_state(x0, source, target) -> tuple[tuple[float, ...], str]:
    """Carry an initial error from one vehicle to another by its meaning.

    The state is turned into joint coordinates through the source layout
    (``x[:nq] = P q``, ``x[nq:] = V q'`` on a road at zero height, see
    :meth:`halfcar_mj.vehicles.Layout.state_maps`): body bounce, pitch and roll
    and each wheel's displacement, with their rates. The target keeps the body
    dofs it has; each target wheel takes the mean of the source wheels on its
    side of the CG (the same sign of x where both vehicles have a wheelbase,
    of y where both have a track), all of them for the quarter car. The
    result is mapped back through the target layout. The seed's x0 (body 5 cm
    above equilibrium, level, at rest) becomes the same offset on every vehicle.

    Parameters
    ----------
    x0 : sequence of float
        Initial state of the source vehicle (its state size; m, rad, m/s, rad/s).
    source, target : vehicle parameter objects
        Parameters of the source and target vehicle (any of the four classes).

    Returns
    -------
    x0 : tuple of float
        The target's initial state (its state size).
    note : str
        One sentence saying what was mapped and what the target cannot hold
        (a body angle it lacks, wheel displacements that differ and were averaged).
    """
    src, dst = layout(source), layout(target)
    x = np.asarray(x0, dtype=float)
    if x.shape != (src.n_states,):
        raise ParameterError(f"x0 must be {src.n_states} numbers for the {src.vehicle} car, "
                             f"got {x.size}")
    P, V = src.state_maps()
    q, qd = np.linalg.solve(P, x[:src.nq]), np.linalg.solve(V, x[src.nq:])
    q, qd = (np.where(np.abs(v) < 1e-15, 0.0, v) + 0.0 for v in (q, qd))
    lost: list[str] = []
    units = {"z": "m", "pitch": "rad", "roll": "rad"}
    qb, qbd = np.zeros(dst.n_body), np.zeros(dst.n_body)
    for i, dof in enumerate(src.body_dofs):
        if dof in dst.body_dofs:
            j = dst.body_dofs.index(dof)
            qb[j], qbd[j] = q[i], qd[i]
        elif abs(q[i]) > 0.0 or abs(qd[i]) > 0.0:
            lost.append(f"{dof} {q[i]:.3g} {units[dof]} (rate {qd[i]:.3g}) dropped: the "
                        f"{dst.vehicle} car has no {dof}")
    zu_src, zud_src = q[src.n_body:], qd[src.n_body:]
    sx, sy = _signs(src.corner_x), _signs(src.corner_y)
    zu, zud = np.zeros(dst.n_corners), np.zeros(dst.n_corners)
    averaged = False
    for j, corner in enumerate(dst.corners):
        pick = np.ones(src.n_corners, dtype=bool)
        tx, ty = _signs(np.array([corner.x, corner.y]))
        if tx and sx.any():
            pick &= sx == tx
        if ty and sy.any():
            pick &= sy == ty
        if not pick.any():
            pick[:] = True
        zu[j], zud[j] = zu_src[pick].mean(), zud_src[pick].mean()
        spread = max(np.ptp(zu_src[pick]), np.ptp(zud_src[pick]))
        averaged |= bool(pick.sum() > 1 and spread > 0.0)
    if averaged:
        lost.append("wheels that differ were averaged per side")
    P2, V2 = dst.state_maps()
    y = np.concatenate([P2 @ np.concatenate([qb, zu]), V2 @ np.concatenate([qbd, zud])])
    y[np.abs(y) < 1e-15] = 0.0
    kept = ", ".join(f"{dof} {qb[j]:.3g} {units[dof]}" for j, dof in enumerate(dst.body_dofs))
    note = (f"x0 mapped from the {src.vehicle} car to the {dst.vehicle} car by meaning "
            f"(body {kept}; wheels {np.round(zu, 6).tolist()} m from equilibrium")
    note += "; " + "; ".join(lost) + ")" if lost else ")"
    return tuple(float(v) for v in y), note


def with_vehicle(scenario, vehicle: str) -> Scenario:
    """The scenario on another vehicle's default parameters.

    The scenario's road, speed, duration and options stay; an initial error of
    all zeros becomes the new vehicle's zero state, any other is mapped by its
    meaning (:func:`map_initial_state`) and the mapping is stated in the
    returned scenario's ``notes``. Controller options and cost bounds written
    for one vehicle may not fit another and are checked like a scenario file's.

    Parameters
    ----------
    scenario : str, path or Scenario
        The scenario.
    vehicle : str
        ``"quarter"``, ``"pitch"``, ``"roll"`` or ``"full"``.

    Returns
    -------
    Scenario
        The scenario on the vehicle's defaults (the same object when it already is).
    """
    sc = load_scenario(scenario)
    _checks.choice("vehicle", vehicle, VEHICLES, error=ScenarioError)
    if vehicle == sc.vehicle_name:
        return sc
    data = {k: v for k, v in sc.to_dict().items() if v is not None and k != "source"}
    data["vehicle"] = {"type": vehicle}
    notes = list(sc.notes)
    if not any(data["x0"]):
        data.pop("x0")
    else:

        data["x0"], note = map_initial_state(sc.x0, sc.vehicle, params_class(vehicle)())
        notes.append(note)
    # Bounds given per corner fit only their vehicle: keep per-block x_max (4 numbers)
    # and a force limit that is the same for every actuator.
    cost_table = data.get("cost", {})
    if len(cost_table.get("x_max", [])) != len(BRYSON_X_MAX):
        cost_table.pop("x_max", None)
    for table in (cost_table, data["model"]):
        u = table.get("u_max")
        if isinstance(u, (list, tuple)):
            if len(set(u)) == 1:
                table["u_max"] = u[0]
            else:
                table.pop("u_max")
    data["name"] = f"{sc.name} ({vehicle} car)"
    out = parse_scenario(data, source=f"{sc.source or sc.name} with vehicle {vehicle!r}")
    return dataclasses.replace(out, notes=tuple(notes))
