"""Sweep files: parse and check, count, expand lazily to run specs, run keys.

The file format is documented in :mod:`halfcar_mj.sweep`.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import math
import zlib
from collections.abc import Iterator
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from halfcar_mj import __version__, _checks, _io, _sections
from halfcar_mj._names import CONTROLLERS
from halfcar_mj.errors import ScenarioError
from halfcar_mj.params import params_class
from halfcar_mj.road import DEFAULT_DS, DEFAULT_LENGTH, MAX_SAMPLES
from halfcar_mj.scenario import load_scenario, shipped_scenarios
from halfcar_mj.sweep.axes import (
    ALIASES,
    MAX_RUNS,
    check_name,
    count,
    fail,
    grid_values,
    integer,
    mc_distribution,
    number,
)
from halfcar_mj.sweep.axes import sweepable as sweepable

#: Most physics steps of one run (duration / timestep): a run stores its trajectory.
MAX_STEPS_PER_RUN = 1_000_000


_TOP_KEYS = (
    "name", "description", "scenario", "controllers", "duration", "x0", "design",
    "batch_size", "grid", "monte_carlo", "road", "controller_options", "engine",
    "linear_tolerance",
)
_EXECUTION_KEYS = ("batch_size",)  # not part of the definition
_ROAD_KEYS = ("length", "ds", "n_min", "n_max", "start", "fade_in")
_ROAD_LENGTHS = ("length", "ds", "start", "fade_in")
_ROAD_LIMITS = {"length": {"low": 0.0, "strict": True}, "ds": {"low": 0.0, "strict": True},
                "n_min": {"low": 0.0, "strict": True}, "n_max": {"low": 0.0, "strict": True},
                "fade_in": {"low": 0.0}}
_ROAD_MARGIN = 10.0  # m beyond the front axle's last position
_ROAD_ROUND = 10.0  # m, the default road length is a multiple of this
#: Relative cost of one simulated second per controller (for batch sizing, estimates).
COST = {"fuzzy": 3.0}
STEP_SECONDS = 8.5e-6  # measured wall time of one 1 ms physics step, passive/LQR


@dataclass(frozen=True)
class Sweep:
    """A parsed sweep file (see :mod:`halfcar_mj.sweep` for the keys).

    Attributes
    ----------
    name : str
        Sweep name (defaults to the file's stem); stored with every run.
    scenario : halfcar_mj.scenario.Scenario
        The base scenario (with the sweep's ``x0`` applied, if given).
    controllers : tuple of str
        Names of the controllers to run on every case.
    description : str
        Free-text description.
    duration : float or None
        Simulated time of every run in s; None means the scenario's.
    design : str
        ``"nominal"`` (controllers designed on the scenario's car) or ``"perturbed"``
        (designed on the car they drive).
    batch_size : int or None
        Runs per Dask task; None means automatic (see :func:`batch_size`).
    grid : dict
        Swept name to its list of ``("abs" | "rel", value)`` entries (cartesian product).
    monte_carlo : dict
        Swept name to its distribution dict (one draw per sample).
    samples : int
        Monte-Carlo draws per grid point (0: no Monte-Carlo part).
    seed : int
        Seed of the Monte-Carlo draws (>= 0).
    road : dict
        ISO 8608 road options (``length``, ``ds`` in m; ``n_min``, ``n_max`` in
        cycles/m; ``start``, ``fade_in`` in m).
    controller_options : dict
        Controller name to the options overriding the scenario's.
    engine : str
        ``"mujoco"`` (default), ``"linear"`` or ``"auto"``
        (:mod:`halfcar_mj.engine.proof`); a defining key of every run when not
        ``"mujoco"``.
    linear_tolerance : float
        Largest max |delta| / peak for ``"auto"`` to use the linear engine (1e-9).
    source : str
        Where the sweep came from (file path or ``"<dict>"``), used in error messages.
    definition : str
        Canonical JSON of what defines the sweep's runs (the file's keys except
        ``batch_size``, the resolved base scenario and the package version); its
        SHA-256 is :attr:`definition_hash`.
    text : str
        The sweep file's text as read (the canonical JSON for a mapping), stored
        with the results.
    """

    name: str
    scenario: Any  # halfcar_mj.scenario.Scenario
    controllers: tuple[str, ...]
    description: str = ""
    duration: float | None = None
    design: str = "nominal"
    batch_size: int | None = None
    grid: dict = field(default_factory=dict)  # name -> list of ("abs"|"rel", value)
    monte_carlo: dict = field(default_factory=dict)  # name -> distribution dict
    samples: int = 0
    seed: int = 0
    road: dict = field(default_factory=dict)
    controller_options: dict = field(default_factory=dict)
    source: str = "<dict>"
    definition: str = ""
    text: str = ""
    engine: str = "mujoco"
    linear_tolerance: float = 1e-9

    @property
    def definition_hash(self) -> str:
        """SHA-256 (hex) of :attr:`definition`."""
        return hashlib.sha256(self.definition.encode()).hexdigest()

    @property
    def n_runs(self) -> int:
        """Runs the sweep expands to (before repeated grid values are merged)."""
        points = math.prod(len(v) for v in self.grid.values())
        return points * max(self.samples, 1) * len(self.controllers)

    @property
    def run_duration(self) -> float:
        """Simulated time of every run in s (the sweep's, else the scenario's)."""
        return float(self.duration if self.duration is not None else self.scenario.duration)

    def cpu_seconds(self) -> float:
        """Estimated CPU time of all the runs in s (from the measured cost of a step)."""
        steps = self.run_duration / float(self.scenario.model.timestep)
        per_case = sum(COST.get(c, 1.0) for c in self.controllers) / len(self.controllers)
        return self.n_runs * steps * STEP_SECONDS * per_case


def sweep_dir() -> Path:
    """Folder of the shipped sweep files."""
    return Path(str(resources.files("halfcar_mj"))) / "sweeps"


def shipped_sweeps() -> dict[str, Path]:
    """Shipped sweep names to their files."""
    return {p.stem: p for p in sorted(sweep_dir().glob("*.toml"))}


def load_sweep(path) -> Sweep:
    """Read and check a sweep file.

    Parameters
    ----------
    path : str or os.PathLike
        A sweep TOML file, or the name of a shipped sweep (see :func:`shipped_sweeps`).

    Returns
    -------
    Sweep
        The validated sweep, with the file's text in ``text``.
    """
    shipped = shipped_sweeps()
    if isinstance(path, str) and path in shipped and not Path(path).is_file():
        path = shipped[path]
    path = Path(path)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        reason = getattr(exc, "strerror", None) or str(exc)
        raise ScenarioError(f"{path}: cannot read ({reason}); expected a sweep file or the name "
                            f"of a shipped sweep ({', '.join(shipped) or 'none'})") from None
    data = _checks.parse_toml(text, str(path), "a sweep file", error=ScenarioError)
    sw = parse_sweep(data, source=str(path), base_dir=path.parent)
    return dataclasses.replace(sw, text=text)


def _load_base(src: str, value, base_dir: Path | None):

    if not isinstance(value, str) or not value:
        raise fail(src, "scenario", "a shipped scenario name or a TOML path", value)
    if value not in shipped_scenarios() and base_dir is not None:
        candidate = base_dir / value
        if candidate.is_file():
            value = str(candidate)
    try:
        return load_scenario(value)
    except ScenarioError as exc:
        raise ScenarioError(f"{src}: scenario: {exc}") from None



# ------------------------------------------------------------------ one parser per table


def _base(src: str, data: dict, base_dir: Path | None) -> Any:
    """The base scenario (``scenario``), with the sweep's ``x0`` applied if given."""
    sc = _load_base(src, data["scenario"], base_dir)
    if "x0" in data:
        n = len(sc.x0)
        x0 = _checks.vector(f"{src}: x0", data["x0"], n,
                            f"initial state of the {sc.vehicle_name} car", error=ScenarioError)
        sc = dataclasses.replace(sc, x0=tuple(float(v) for v in x0))
    return sc


def _controller_names(src: str, value: Any) -> tuple[str, ...]:
    """``controllers``: a non-empty list of distinct controller names."""
    if not (isinstance(value, list) and value and all(isinstance(c, str) for c in value)):
        raise fail(src, "controllers", "a non-empty list of controller names", value)
    for c in value:
        _checks.choice(f"{src}: controllers", c, CONTROLLERS, error=ScenarioError)
    if len(set(value)) != len(value):
        raise fail(src, "controllers", "a list without repeated names", value)
    return tuple(value)


def _run_options(src: str, data: dict) -> dict[str, Any]:
    """How every run is made: duration, design, batch_size, engine, linear_tolerance."""
    kw: dict[str, Any] = {}
    if "duration" in data:
        kw["duration"] = number(src, "duration", data["duration"], "s", low=0.0, strict=True)
    kw["design"] = _checks.choice(f"{src}: design", data.get("design", "nominal"),
                                  ("nominal", "perturbed"), error=ScenarioError)
    if "batch_size" in data:
        kw["batch_size"] = count(src, "batch_size", data["batch_size"])
    kw["engine"] = _checks.choice(f"{src}: engine", data.get("engine", "mujoco"),
                                  ("mujoco", "linear", "auto"), error=ScenarioError)
    if "linear_tolerance" in data:
        tol = number(src, "linear_tolerance", data["linear_tolerance"], low=0.0, strict=True)
        if tol >= 1.0 or kw["engine"] != "auto":
            raise fail(src, "linear_tolerance",
                        "a relative tolerance in (0, 1), with engine = \"auto\"",
                        data["linear_tolerance"])
        kw["linear_tolerance"] = tol
    return kw


def _grid(src: str, value: Any, vehicle: str) -> dict[str, list]:
    """The [grid] table: swept name to its values (cartesian product)."""
    grid: dict[str, list] = {}
    for gname, entry in _checks.table(f"{src}: [grid]", value, error=ScenarioError).items():
        grid[check_name(src, "grid", gname, vehicle)] = grid_values(src, gname, entry)
    return grid


def _monte_carlo(src: str, value: Any, vehicle: str, grid: dict) -> dict[str, Any]:
    """The [monte_carlo] table: ``samples``, ``seed`` and one distribution per name."""
    table = _checks.table(f"{src}: [monte_carlo]", value, error=ScenarioError)
    out: dict[str, Any] = {
        "samples": integer(src, "[monte_carlo] samples", table.get("samples"), low=1),
        "seed": integer(src, "[monte_carlo] seed", table.get("seed", 0)),
    }
    mc: dict[str, dict] = {}
    for mname, entry in table.items():
        if mname in ("samples", "seed"):
            continue
        name = check_name(src, "monte_carlo", mname, vehicle)
        if name in grid:
            raise ScenarioError(f"{src}: [monte_carlo] {mname} is also in [grid]; "
                                f"sweep a name in one table only")
        mc[name] = mc_distribution(src, mname, entry)
    out["monte_carlo"] = mc
    return out


def _check_axes(src: str, names: list[str]) -> None:
    """Refuse a field swept with its alias, and road seeds without road classes."""
    for alias, members in ALIASES.items():
        clash = [m for m in members if m in names]
        if alias in names and clash:
            raise ScenarioError(f"{src}: {clash[0]} and its alias {alias} are both swept; "
                                f"use one of them")
    if "road_seed" in names and "road_class" not in names:
        raise ScenarioError(f"{src}: road_seed is swept but road_class is not; add road_class "
                            f"to [grid] or [monte_carlo]")


def _iso_road(src: str, value: Any, names: list[str]) -> dict[str, float]:
    """The [road] table: options of the ISO 8608 roads (road_class must be swept)."""
    table = _checks.table(f"{src}: [road]", value, error=ScenarioError)
    _checks.keys(f"{src}: [road]", table, _ROAD_KEYS, error=ScenarioError)
    road = {k: number(src, f"[road] {k}", v, "m" if k in _ROAD_LENGTHS else "cycles/m",
                       **_ROAD_LIMITS.get(k, {}))
            for k, v in table.items()}
    if "road_class" not in names:
        raise ScenarioError(f"{src}: [road] applies to ISO 8608 roads; sweep road_class "
                            f"too (e.g. [grid] road_class = [\"C\"])")
    return road


def _controller_options(src: str, value: Any, controllers: tuple[str, ...],
                        sc: Any) -> dict[str, dict]:
    """The [controller_options.NAME] tables, checked merged over the scenario's options."""
    opts: dict[str, dict] = {}
    table = _checks.table(f"{src}: [controller_options]", value, error=ScenarioError)
    _checks.keys(f"{src}: [controller_options]", table, controllers,
                 what="key (one of the sweep's controllers)", error=ScenarioError)
    for cname, o in table.items():
        where = f"[controller_options.{cname}]"
        _checks.table(f"{src}: {where}", o, error=ScenarioError)
        merged = {**sc.controller_options.get(cname, {}), **o}
        _sections.check_controller(src, where, cname, sc.vehicle, merged)
        opts[cname] = dict(o)
    return opts


def _check_size(src: str, sw: Sweep) -> None:
    """Refuse a run of too many steps, or a sweep of too many runs (before expanding)."""
    timestep = float(sw.scenario.model.timestep)
    steps = sw.run_duration / timestep
    if steps > MAX_STEPS_PER_RUN:
        raise ScenarioError(f"{src}: duration {sw.run_duration:g} s is {steps:.3g} steps of "
                            f"{timestep:g} s per run; the limit is {MAX_STEPS_PER_RUN} steps")
    if sw.n_runs > MAX_RUNS:
        hours = sw.cpu_seconds() / 3600.0
        raise ScenarioError(f"{src}: the sweep expands to {sw.n_runs} runs (about {hours:.3g} "
                            f"CPU hours); the limit is {MAX_RUNS} runs per sweep file")


def parse_sweep(data: dict, source: str = "<dict>", base_dir: Path | None = None) -> Sweep:
    """Check a sweep mapping (a parsed TOML document) and build the :class:`Sweep`.

    One parser per table (the base scenario and ``x0``, ``controllers``, the
    run options, ``[grid]``, ``[monte_carlo]``, ``[road]``,
    ``[controller_options]``); the header and the controller checks are the
    ones scenario files share (:mod:`halfcar_mj._sections`). The number of
    runs is checked before anything is expanded: a sweep of more than
    :data:`MAX_RUNS` runs is refused with its count and estimated CPU time.

    Parameters
    ----------
    data : dict
        The sweep mapping (keys as in :mod:`halfcar_mj.sweep`).
    source : str
        Name of where ``data`` came from (e.g. the file path), used in error messages.
    base_dir : Path or None
        Folder a relative ``scenario`` path is looked up in first (the sweep file's
        folder); otherwise, or with None, the path is taken as given.

    Returns
    -------
    Sweep
        The validated sweep.

    Raises
    ------
    ScenarioError
        Naming ``source`` and the offending key, for any unknown key or bad value.
    """

    src = source
    if not isinstance(data, dict):
        raise ScenarioError(f"{src}: a sweep must be a table, got {type(data).__name__}")
    _checks.keys(f"{src}:", data, _TOP_KEYS, error=ScenarioError)
    for req in ("scenario", "controllers"):
        if req not in data:
            raise ScenarioError(f"{src}: missing required key {req!r}")
    kw: dict[str, Any] = {"source": src}
    kw["name"], kw["description"] = _sections.header(src, data, empty=False)
    sc = kw["scenario"] = _base(src, data, base_dir)
    kw["controllers"] = _controller_names(src, data["controllers"])
    kw.update(_run_options(src, data))
    kw["grid"] = _grid(src, data.get("grid", {}), sc.vehicle_name)
    if "monte_carlo" in data:
        kw.update(_monte_carlo(src, data["monte_carlo"], sc.vehicle_name, kw["grid"]))
    names = list(kw["grid"]) + list(kw.get("monte_carlo", {}))
    _check_axes(src, names)
    if "road" in data:
        kw["road"] = _iso_road(src, data["road"], names)
    kw["controller_options"] = _controller_options(
        src, data.get("controller_options", {}), kw["controllers"], sc)
    defining = {k: v for k, v in data.items() if k not in _EXECUTION_KEYS}
    for table in ("grid", "monte_carlo"):
        if table in defining:
            defining[table] = stored_names(defining[table], sc.vehicle_name)
    kw["definition"] = canonical({"sweep": defining,
                                  "scenario": _stored_scenario(scenario_dict(sc)),
                                  "version": __version__})
    kw["text"] = kw["definition"]
    sw = Sweep(**kw)
    _check_size(src, sw)
    return sw


# -------------------------------------------------------------------------- expansion


def canonical(obj) -> str:
    """Canonical JSON text of ``obj`` (sorted keys, no spaces, no NaN).

    Parameters
    ----------
    obj : Any
        A JSON-able value (TOML dates and times are written as their ISO text).
    """
    return _io.json_text(obj, canonical=True)


def run_key(spec: dict) -> str:
    """SHA-256 (hex) of the canonical JSON of what defines a run.

    The scenario (without its file path, with its model options: geometry
    included), plant and design parameters, controller and options, speed, road
    spec, duration, package version and, when not ``"mujoco"``, the engine (and
    the tolerance of ``"auto"``); the labels (sweep name, case index, swept
    values) are not part of it. Stored results files are keyed by it: changing
    it orphans every stored run.

    Parameters
    ----------
    spec : dict
        A run spec (see :func:`expand`).
    """

    defining = {k: spec[k] for k in ("scenario", "params", "design_params", "controller",
                                     "controller_options", "speed", "road", "duration")}
    defining["scenario"] = _stored_scenario(defining["scenario"])
    vehicle = defining["scenario"].get("vehicle", {}).get("type", "pitch")
    for part in ("params", "design_params"):
        defining[part] = stored_names(defining[part], vehicle)
    defining["version"] = spec.get("version", __version__)
    engine = spec.get("engine", "mujoco")
    if engine != "mujoco":  # mujoco runs keep the keys they had before engines existed
        defining["engine"] = engine
        if engine == "auto":
            defining["linear_tolerance"] = spec.get("linear_tolerance", 1e-9)
    return hashlib.sha256(canonical(defining).encode()).hexdigest()


def stored_names(fields: dict, vehicle: str) -> dict:
    """``fields`` with the field names that stored keys were hashed with (``body_mass``).

    The pitch, roll and full cars' ``sprung_mass`` was ``body_mass`` when the
    stored run keys and sweep definitions were first hashed; hashing the old name
    keeps every results file resumable. Only the hash input is translated.

    Parameters
    ----------
    fields : dict
        Field names (or swept names) to values.
    vehicle : str
        The vehicle the names belong to.
    """
    old = {new: o for o, new in params_class(vehicle).RENAMED.items()}
    if not any(k in old for k in fields):
        return fields
    return {old.get(k, k): v for k, v in fields.items()}


def _stored_scenario(scenario: dict) -> dict:
    """A scenario dict with its ``vehicle`` table in the stored names (:func:`stored_names`)."""
    table = scenario.get("vehicle")
    if not isinstance(table, dict):
        return scenario
    vehicle = table.get("type", "pitch")
    return {**scenario, "vehicle": stored_names(table, vehicle)}


def _members(name: str) -> tuple[str, ...]:
    return ALIASES.get(name, (name,))


def _mc_draw(dist: dict, seed: int, i: int, name: str):
    rng = np.random.default_rng([seed, i, zlib.crc32(name.encode())])
    kind = dist["kind"]
    if kind == "choice":
        v = dist["values"][int(rng.integers(len(dist["values"])))]
        return ("abs", v)
    if kind == "integers":
        return ("abs", int(rng.integers(dist["range"][0], dist["range"][1])))
    if kind == "range":
        lo, hi = dist["range"]
        return ("abs", float(rng.uniform(lo, hi)))
    r = dist["relative"]
    z = float(rng.standard_normal()) if dist["distribution"] == "normal" \
        else float(rng.uniform(-1.0, 1.0))
    return ("rel", r * z)


def _cases(sw: Sweep) -> Iterator[dict[str, tuple[str, Any]]]:
    grid_names = list(sw.grid)
    points = itertools.product(*(sw.grid[n] for n in grid_names)) if grid_names else [()]
    draws = range(sw.samples) if sw.samples else [None]
    # Each draw is seeded by its name as first written (body_mass), so draws never change.
    seeded = stored_names({n: n for n in sw.monte_carlo}, sw.scenario.vehicle_name)
    seed_name = {new: old for old, new in seeded.items()}
    for point in points:
        for i in draws:
            case = dict(zip(grid_names, point))
            if i is not None:
                for name in sorted(sw.monte_carlo):
                    case[name] = _mc_draw(sw.monte_carlo[name], sw.seed, i, seed_name[name])
            yield case


def _apply(mode: str, value, nominal):
    if mode == "rel":
        return float(nominal) * (1.0 + value)
    return value


def scenario_dict(sc) -> dict:
    """The scenario as the plain dict stored in every run spec (no file path).

    Parameters
    ----------
    sc : halfcar_mj.scenario.Scenario
        The base scenario.
    """
    d = sc.to_dict()
    d.pop("source", None)
    return d


def _resolved(sw: Sweep) -> Iterator[tuple]:
    """Per case: (params, swept, speed, road_class, road_seed), lazily."""
    sc = sw.scenario
    nominal = sc.vehicle.to_dict()
    for case in _cases(sw):
        params = dict(nominal)
        swept: dict[str, Any] = {}
        speed = float(sc.speed)
        road_class, road_seed = None, 0
        for name, (mode, value) in case.items():
            if name == "speed":
                speed = float(_apply(mode, value, sc.speed))
                swept["speed"] = speed
            elif name == "road_class":
                road_class = value
                swept["road_class"] = value
            elif name == "road_seed":
                road_seed = int(value)
                swept["road_seed"] = road_seed
            else:
                for f in _members(name):
                    params[f] = float(_apply(mode, value, nominal[f]))
                    swept[f] = params[f]
        yield params, swept, speed, road_class, road_seed


def _road_extent(sw: Sweep) -> tuple[float | None, float | None]:
    """Shared ISO road ``length`` and ``start`` (m), from a first pass over the cases.

    Refuses (before any road is built) roads of more than ``road.MAX_SAMPLES`` samples.
    """

    length, start = sw.road.get("length"), sw.road.get("start")
    if "road_class" not in sw.grid and "road_class" not in sw.monte_carlo:
        return length, start
    sc = sw.scenario
    duration = sw.run_duration
    if length is None or start is None:
        far, front = -math.inf, -math.inf
        for params, _swept, speed, _cls, _seed in _resolved(sw):
            l1 = max(params.get("cg_to_front", 0.0), 0.0)  # frontmost wheel ahead of the CG
            far = max(far, sc.s_start + l1 + abs(speed) * duration)
            front = max(front, l1)
        if length is None:
            length = _ROAD_ROUND * math.ceil((far + _ROAD_MARGIN) / _ROAD_ROUND) \
                if math.isfinite(far) else math.inf
        if start is None:  # where the front wheel starts (the farthest one)
            start = float(sc.s_start + front)
    ds = sw.road.get("ds", DEFAULT_DS)
    samples = (length if length is not None else DEFAULT_LENGTH) / ds
    if not samples <= MAX_SAMPLES:
        raise ScenarioError(f"{sw.source}: the ISO 8608 roads of the sweep would be "
                            f"{length:.4g} m long ({samples:.3g} samples of {ds:g} m, for "
                            f"the fastest run over {duration:g} s); the limit is "
                            f"{MAX_SAMPLES} samples")
    return length, start


def iter_specs(sw: Sweep) -> Iterator[dict]:
    """The run specs of a sweep, one at a time, in order (see :func:`expand`).

    Memory stays bounded by the keys seen so far (to drop repeated specs).

    Parameters
    ----------
    sw : Sweep
        The parsed sweep to expand.
    """

    sc = sw.scenario
    nominal = sc.vehicle.to_dict()
    scenario = scenario_dict(sc)
    scenario_hash = hashlib.sha256(canonical(scenario).encode()).hexdigest()[:16]
    road_length, road_start = _road_extent(sw)
    seen: set[str] = set()
    for i, (params, swept, speed, road_class, road_seed) in enumerate(_resolved(sw)):
        if road_class is None:
            road = dict(sc.road_spec)
        else:
            if road_length is None:  # pragma: no cover (_road_extent sets it for ISO roads)
                raise RuntimeError(f"{sw.source}: no ISO 8608 road length was worked out")
            road = {"kind": "iso8608", "road_class": road_class, "seed": road_seed,
                    "length": float(road_length), "start": road_start}
            road.update({k: v for k, v in sw.road.items() if k not in ("length", "start")})
            width = getattr(sc.vehicle, "track_width", None) or getattr(
                sc.vehicle, "front_track", None)
            if width is not None and "track_width" not in road:  # two tracks, coherent
                road["track_width"] = float(width)
        design = params if sw.design == "perturbed" else nominal
        for ctrl in sw.controllers:
            spec = {
                "scenario": scenario,
                "scenario_hash": scenario_hash,
                "params": params,
                "design_params": design,
                "controller": ctrl,
                "controller_options": {**sc.controller_options.get(ctrl, {}),
                                       **sw.controller_options.get(ctrl, {})},
                "speed": speed,
                "road": road,
                "duration": sw.run_duration,
                "version": __version__,
                "engine": sw.engine,
                "linear_tolerance": sw.linear_tolerance,
                "sweep": sw.name,
                "case": i,
                "swept": swept,
            }
            spec["key"] = run_key(spec)
            if spec["key"] not in seen:
                seen.add(spec["key"])
                yield spec


def expand(sw: Sweep) -> list[dict]:
    """The run specs of a sweep: one plain dict per case and controller, in order.

    Each spec has ``key`` (:func:`run_key`), the defining fields ``scenario``
    (dict), ``params``, ``design_params`` (VehicleParams fields; not validated
    here, a draw the model refuses fails at run time), ``controller``,
    ``controller_options``, ``speed``, ``road`` (``kind`` + options for
    :func:`halfcar_mj.road.make`), ``duration``, ``version``, and the labels
    ``sweep``, ``case`` and ``swept`` (the absolute value of every swept field).
    Specs with equal keys (repeated grid values) appear once. For a large sweep
    use :func:`iter_specs`, which yields the same specs one at a time.

    Parameters
    ----------
    sw : Sweep
        The parsed sweep to expand.
    """
    return list(iter_specs(sw))
