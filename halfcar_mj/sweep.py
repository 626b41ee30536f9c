"""Parameter and Monte-Carlo sweeps on Dask, results in SQLite.

A sweep file (TOML) names a base scenario, the values to vary and the
controllers to run. It expands to a list of *run specs* (plain dicts, one per
controller and case); each is identified by a SHA-256 key of everything that
defines it, run on a ``dask.distributed`` cluster (a local one by default) in
batches and stored, one committed row per run as it arrives, in a SQLite file.
Running the same sweep again skips the runs already stored, so a sweep that was
interrupted (even by SIGKILL) resumes where it stopped, with no run lost or
duplicated.

Example
-------
.. code-block:: toml

    name = "robustness"
    description = "LQR/skyhook designed on nominal, run on perturbed cars"
    scenario = "seed"              # shipped name, or a TOML path (relative to this file)
    controllers = ["passive", "lqr", "skyhook"]
    duration = 10.0                # s, overrides the scenario's
    x0 = [0, 0, 0, 0, 0, 0, 0, 0]  # start at equilibrium (the seed starts 5 cm off)
    design = "nominal"             # controllers designed on the scenario's car (default),
                                   # or "perturbed": on the car they drive

    [grid]                         # cartesian product of these lists
    speed = [10.0, 20.0]           # m/s
    road_class = ["C"]             # ISO 8608 A..H -> iso8608(class, road_seed, ...)
    road_seed = { range = [0, 3] } # 0, 1, 2

    [monte_carlo]                  # `samples` seeded draws for each grid point
    samples = 100
    seed = 2024
    body_mass = { relative = 0.20 }         # uniform on nominal x [0.8, 1.2]
    spring_stiffness = { relative = 0.15 }  # front and rear, one common factor
    front_tire_stiffness = { relative = 0.15, distribution = "normal" }  # sigma 15 %

    [controller_options.lqr]       # options for halfcar_mj.controllers.make
    u_max = 2500.0

Keys
----
=======================  ==================================================================
key                      meaning
=======================  ==================================================================
scenario                 required: shipped scenario name or TOML path
controllers              required: list of controller names
name, description        strings (name defaults to the file's stem)
duration                 s, > 0: simulated time of every run (default: the scenario's)
x0                       8 numbers: initial Table 1 state of every run (default: the
                         scenario's; ``[0, 0, 0, 0, 0, 0, 0, 0]`` starts at equilibrium)
design                   ``"nominal"`` (default) or ``"perturbed"``: the parameters the
                         controllers are designed on (``design_params`` of simulate)
batch_size               runs per Dask task (default: about 1.5 s of work per task,
                         at most len/(4 workers)); execution only, not part of a run
[grid]                   ``NAME = VALUES``: the cartesian product of every entry
[monte_carlo]            ``samples`` (int >= 1), ``seed`` (int >= 0, default 0) and
                         ``NAME = DISTRIBUTION`` entries; each grid point gets
                         ``samples`` draws (all draws when there is no grid)
[road]                   options of the ISO 8608 roads: ``length``, ``ds``, ``n_min``,
                         ``n_max``, ``start``, ``fade_in`` (see road.iso8608); ``start``
                         defaults to the front wheel's starting position (below)
[controller_options.C]   options of controller C (override the scenario's)
=======================  ==================================================================

``NAME`` is a :class:`~halfcar_mj.params.VehicleParams` field, an axle-pair alias
(``unsprung_mass``, ``spring_stiffness``, ``damping``, ``tire_stiffness``,
``tire_damping``: the front and rear fields get the same value or factor),
``speed`` (m/s), ``road_class`` (``"A"`` .. ``"H"``) or ``road_seed`` (int >= 0).
A name may appear in [grid] or in [monte_carlo], not both.

Grid ``VALUES``: a list of absolute values; ``{relative = [r1, r2, ...]}`` (the
nominal value times ``1 + r``); ``{relative = r, points = n}`` (``n`` factors
evenly spaced on ``[1 - r, 1 + r]``); ``{range = [lo, hi], points = n}``
(``n`` values evenly spaced on ``[lo, hi]``); for ``road_seed``
``{range = [lo, hi]}`` is the integers ``lo .. hi - 1``.

Monte-Carlo ``DISTRIBUTION``: ``{relative = r}`` (nominal times a factor
uniform on ``[1 - r, 1 + r]``, or ``1 + r z`` with z standard normal when
``distribution = "normal"``); ``{range = [lo, hi]}`` (uniform on ``[lo, hi]``;
for ``road_seed`` an integer in ``lo .. hi - 1``); ``{choice = [v1, v2, ...]}``
(one of the values, equally likely). Draw ``i`` of entry ``NAME`` comes from
``numpy.random.default_rng([seed, i, crc32(NAME)])``, the same for every grid
point, so raising ``samples`` (or adding a grid value) keeps the existing cases
and their stored runs, and only adds new ones. Adding, removing or changing an
entry (in [grid] or [monte_carlo]) changes the parameters of every case, and so
every run key: the other entries' draws stay the same, but all the runs are
new. So do changes that move a derived value shared by the runs: with
``road_class`` swept, the default road ``length`` (from the fastest run) and
``start`` (from the largest ``cg_to_front``).

The nominal values are the base scenario's (its ``[vehicle]`` and ``speed``).
With ``road_class`` swept, a run's road is
``iso8608(road_class, road_seed, length=L, ...)`` with ``road_seed`` 0 unless
swept and ``L`` long enough for the longest run of the sweep
(``s_start + cg_to_front + speed * duration + 10 m``, rounded up to 10 m, or
``[road] length``), so every run with the same class and seed drives the same
road whatever its speed; without it, the scenario's own road. The random part of
an ISO road (and its ``fade_in``) starts where the front wheel starts,
``start = s_start + cg_to_front`` (the largest ``cg_to_front`` of the sweep, so
the runs still share their roads; 6 m for the seed scenario), unless
``[road] start`` is set: every run starts on a flat, level road (no road
height or velocity at t = 0) and drives onto the fade-in. A drawn value that
the model refuses (a negative mass, a zero stiffness) is not an error of the
file: its runs are stored as failed with the message, and the sweep goes on.

Storage
-------
Table ``runs(key TEXT PRIMARY KEY, status TEXT, controller TEXT, spec JSON,
metrics JSON, error TEXT, seconds REAL, finished_at TEXT, sweep TEXT, case_id
INTEGER, worker TEXT, cpu_seconds REAL)``; ``status`` is ``"ok"`` (``metrics`` holds
:func:`halfcar_mj.metrics.summary`) or ``"failed"`` (``error`` holds the one-line
message). The journal is in WAL mode and each arriving batch of rows is
committed at once with ``INSERT OR IGNORE``.

API
---
:func:`load_sweep` / :func:`parse_sweep` -> :class:`Sweep`; :func:`expand` ->
run specs; :func:`run_key`; :func:`run_spec` (one run, what a worker does);
:func:`run_sweep` (on a cluster, into a SQLite file); :func:`read_runs`,
:func:`report`, :func:`export_csv`; :func:`bench`; the CLI entry points
:func:`cli_sweep` and :func:`cli_sweep_report`.
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import hashlib
import itertools
import json
import logging
import math
import os
import signal
import socket
import sqlite3
import sys
import threading
import time
import tomllib
import zlib
from collections import OrderedDict
from dataclasses import dataclass, field
from datetime import UTC, datetime
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from halfcar_mj.errors import HalfcarError, ParameterError, ScenarioError
from halfcar_mj.params import UNITS, VehicleParams

#: Axle-pair aliases: one sweep entry sets both fields.
ALIASES: dict[str, tuple[str, str]] = {
    "unsprung_mass": ("front_unsprung_mass", "rear_unsprung_mass"),
    "spring_stiffness": ("front_spring_stiffness", "rear_spring_stiffness"),
    "damping": ("front_damping", "rear_damping"),
    "tire_stiffness": ("front_tire_stiffness", "rear_tire_stiffness"),
    "tire_damping": ("front_tire_damping", "rear_tire_damping"),
}
_ROAD_NAMES = ("road_class", "road_seed")
_SWEEPABLE = (*UNITS, *ALIASES, "speed", *_ROAD_NAMES)
_TOP_KEYS = (
    "name", "description", "scenario", "controllers", "duration", "x0", "design",
    "batch_size", "grid", "monte_carlo", "road", "controller_options",
)
_ROAD_KEYS = ("length", "ds", "n_min", "n_max", "start", "fade_in")
_ROAD_MARGIN = 10.0  # m beyond the front axle's last position
_ROAD_ROUND = 10.0  # m, the default road length is a multiple of this

#: Metrics the report shows, in this order.
MAIN_METRICS: tuple[str, ...] = (
    "J", "iso2631_awk", "peak_travel_front", "peak_travel_rear",
    "rms_dtl_front", "rms_dtl_rear", "peak_u_front", "peak_u_rear",
)
_UNITS = {"J": "", "iso2631_awk": "m/s^2", "peak_travel_front": "m", "peak_travel_rear": "m",
          "rms_dtl_front": "", "rms_dtl_rear": "", "peak_u_front": "N", "peak_u_rear": "N"}
#: Relative cost of one simulated second per controller (for batch sizing).
_COST = {"fuzzy": 3.0}
_STEP_SECONDS = 8.5e-6  # measured wall time of one 1 ms physics step, passive/LQR
_TASK_SECONDS = 1.5  # target work per Dask task


# =============================================================================== parsing


@dataclass(frozen=True)
class Sweep:
    """A parsed sweep file (see the module docstring for the keys).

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
    source : str
        Where the sweep came from (file path or ``"<dict>"``), used in error messages.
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


def sweep_dir() -> Path:
    """Folder of the shipped sweep files."""
    return Path(str(resources.files("halfcar_mj"))) / "sweeps"


def shipped_sweeps() -> dict[str, Path]:
    """Shipped sweep names to their files."""
    return {p.stem: p for p in sorted(sweep_dir().glob("*.toml"))}


def load_sweep(path) -> Sweep:
    """Read and check a sweep file (a path, or the name of a shipped sweep)."""
    shipped = shipped_sweeps()
    if isinstance(path, str) and path in shipped and not Path(path).is_file():
        path = shipped[path]
    path = Path(path)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        reason = getattr(exc, "strerror", None) or str(exc)
        raise ScenarioError(f"{path}: cannot read sweep file ({reason}); shipped sweeps: "
                            f"{', '.join(shipped) or 'none'}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML: {exc}") from None
    return parse_sweep(data, source=str(path), base_dir=path.parent)


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _fail(src: str, key: str, what: str, value) -> ScenarioError:
    return ScenarioError(f"{src}: {key} must be {what}, got {value!r}")


def _check_keys(src: str, where: str, table: dict, valid) -> None:
    bad = [k for k in table if k not in valid]
    if bad:
        raise ScenarioError(f"{src}: {where}unknown key {bad[0]!r}; expected one of "
                            f"{sorted(valid)}")


def _load_base(src: str, value, base_dir: Path | None):
    from halfcar_mj.scenario import load_scenario, shipped_scenarios

    if not isinstance(value, str) or not value:
        raise _fail(src, "scenario", "a shipped scenario name or a TOML path", value)
    if value not in shipped_scenarios() and base_dir is not None:
        candidate = base_dir / value
        if candidate.is_file():
            value = str(candidate)
    try:
        return load_scenario(value)
    except ScenarioError as exc:
        raise ScenarioError(f"{src}: scenario: {exc}") from None


def _grid_values(src: str, name: str, value) -> list[tuple[str, Any]]:
    key = f"[grid] {name}"
    if name == "road_class":
        ok = isinstance(value, list) and value and all(
            isinstance(v, str) and v.upper() in "ABCDEFGH" and len(v) == 1 for v in value)
        if not ok:
            raise _fail(src, key, 'a non-empty list of ISO 8608 classes "A".."H"', value)
        return [("abs", v.upper()) for v in value]
    if name == "road_seed":
        if isinstance(value, dict):
            _check_keys(src, f"{key}: ", value, ("range",))
            r = value.get("range")
            if not (isinstance(r, list) and len(r) == 2 and all(_is_int(v) for v in r)
                    and 0 <= r[0] < r[1]):
                raise _fail(src, f"{key} range", "two integers [lo, hi] with 0 <= lo < hi", r)
            return [("abs", v) for v in range(r[0], r[1])]
        if not (isinstance(value, list) and value and all(_is_int(v) and v >= 0 for v in value)):
            raise _fail(src, key, "a non-empty list of integers >= 0 or {range = [lo, hi]}",
                        value)
        return [("abs", v) for v in value]
    if isinstance(value, list):
        if not value or not all(_is_number(v) for v in value):
            raise _fail(src, key, "a non-empty list of numbers", value)
        return [("abs", float(v)) for v in value]
    if not isinstance(value, dict):
        raise _fail(src, key, "a list of values or a table {relative = ...} / {range = ...}",
                    value)
    _check_keys(src, f"{key}: ", value, ("relative", "range", "points"))
    if ("relative" in value) == ("range" in value):
        raise ScenarioError(f"{src}: {key} needs exactly one of 'relative' or 'range'")
    points = value.get("points")
    if "range" in value:
        r = value["range"]
        if not (isinstance(r, list) and len(r) == 2 and all(_is_number(v) for v in r)):
            raise _fail(src, f"{key} range", "two numbers [lo, hi]", r)
        if not (_is_int(points) and points >= 1):
            raise _fail(src, f"{key} points", "an integer >= 1", points)
        return [("abs", float(v)) for v in np.linspace(r[0], r[1], points)]
    rel = value["relative"]
    if isinstance(rel, list):
        if points is not None:
            raise ScenarioError(f"{src}: {key}: 'points' goes with a single relative number")
        if not rel or not all(_is_number(v) for v in rel):
            raise _fail(src, f"{key} relative", "a non-empty list of numbers", rel)
        return [("rel", float(v)) for v in rel]
    if not (_is_number(rel) and rel >= 0):
        raise _fail(src, f"{key} relative", "a number >= 0 or a list of numbers", rel)
    if not (_is_int(points) and points >= 1):
        raise _fail(src, f"{key} points", "an integer >= 1", points)
    return [("rel", float(v)) for v in np.linspace(-rel, rel, points)]


def _mc_distribution(src: str, name: str, value) -> dict:
    key = f"[monte_carlo] {name}"
    if not isinstance(value, dict):
        raise _fail(src, key, "a table {relative = r} / {range = [lo, hi]} / {choice = [...]}",
                    value)
    _check_keys(src, f"{key}: ", value, ("relative", "range", "choice", "distribution"))
    kinds = [k for k in ("relative", "range", "choice") if k in value]
    if len(kinds) != 1:
        raise ScenarioError(f"{src}: {key} needs exactly one of 'relative', 'range', 'choice'")
    kind = kinds[0]
    dist = value.get("distribution", "uniform")
    if dist not in ("uniform", "normal"):
        raise _fail(src, f"{key} distribution", '"uniform" or "normal"', dist)
    if dist == "normal" and kind != "relative":
        raise ScenarioError(f"{src}: {key}: distribution = \"normal\" goes with 'relative'")
    v = value[kind]
    if name == "road_class":
        ok = kind == "choice" and isinstance(v, list) and v and all(
            isinstance(c, str) and len(c) == 1 and c.upper() in "ABCDEFGH" for c in v)
        if not ok:
            raise _fail(src, key, '{choice = [...]} of ISO 8608 classes "A".."H"', value)
        return {"kind": "choice", "values": [c.upper() for c in v]}
    if name == "road_seed":
        if kind == "relative":
            raise ScenarioError(f"{src}: {key}: road_seed takes 'range' or 'choice'")
        if kind == "range":
            if not (isinstance(v, list) and len(v) == 2 and all(_is_int(x) for x in v)
                    and 0 <= v[0] < v[1]):
                raise _fail(src, f"{key} range", "two integers [lo, hi] with 0 <= lo < hi", v)
            return {"kind": "integers", "range": list(v)}
        if not (isinstance(v, list) and v and all(_is_int(x) and x >= 0 for x in v)):
            raise _fail(src, f"{key} choice", "a non-empty list of integers >= 0", v)
        return {"kind": "choice", "values": list(v)}
    if kind == "relative":
        if not (_is_number(v) and v >= 0):
            raise _fail(src, f"{key} relative", "a number >= 0", v)
        return {"kind": "relative", "relative": float(v), "distribution": dist}
    if kind == "range":
        if not (isinstance(v, list) and len(v) == 2 and all(_is_number(x) for x in v)
                and v[0] <= v[1]):
            raise _fail(src, f"{key} range", "two numbers [lo, hi] with lo <= hi", v)
        return {"kind": "range", "range": [float(x) for x in v]}
    if not (isinstance(v, list) and v and all(_is_number(x) for x in v)):
        raise _fail(src, f"{key} choice", "a non-empty list of numbers", v)
    return {"kind": "choice", "values": [float(x) for x in v]}


def _check_name(src: str, table: str, name: str) -> None:
    if name not in _SWEEPABLE:
        raise ScenarioError(
            f"{src}: [{table}] unknown key {name!r}; expected a VehicleParams field "
            f"({', '.join(UNITS)}), an alias ({', '.join(ALIASES)}), speed, road_class "
            f"or road_seed"
        )


def parse_sweep(data: dict, source: str = "<dict>", base_dir: Path | None = None) -> Sweep:
    """Check a sweep mapping (a parsed TOML document) and build the :class:`Sweep`.

    Parameters
    ----------
    data : dict
        The sweep mapping (keys as in the module docstring).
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
    from halfcar_mj.controllers import CONTROLLERS, make

    src = source
    if not isinstance(data, dict):
        raise ScenarioError(f"{src}: a sweep must be a table, got {type(data).__name__}")
    _check_keys(src, "", data, _TOP_KEYS)
    for req in ("scenario", "controllers"):
        if req not in data:
            raise ScenarioError(f"{src}: missing required key {req!r}")
    kw: dict[str, Any] = {"source": src}
    name = data.get("name", Path(src).stem)
    if not isinstance(name, str) or not name:
        raise _fail(src, "name", "a non-empty string", name)
    kw["name"] = name
    desc = data.get("description", "")
    if not isinstance(desc, str):
        raise _fail(src, "description", "a string", desc)
    kw["description"] = desc
    sc = _load_base(src, data["scenario"], base_dir)
    if "x0" in data:
        x0 = data["x0"]
        if not (isinstance(x0, list) and len(x0) == 8 and all(_is_number(v) for v in x0)):
            raise _fail(src, "x0", "a list of 8 numbers (Table 1 state)", x0)
        sc = dataclasses.replace(sc, x0=tuple(float(v) for v in x0))
    kw["scenario"] = sc
    ctrls = data["controllers"]
    if not (isinstance(ctrls, list) and ctrls and all(isinstance(c, str) for c in ctrls)):
        raise _fail(src, "controllers", "a non-empty list of controller names", ctrls)
    for c in ctrls:
        if c not in CONTROLLERS:
            raise _fail(src, "controllers", f"names from {list(CONTROLLERS)}", c)
    if len(set(ctrls)) != len(ctrls):
        raise _fail(src, "controllers", "a list without repeated names", ctrls)
    kw["controllers"] = tuple(ctrls)
    if "duration" in data:
        d = data["duration"]
        if not (_is_number(d) and d > 0):
            raise _fail(src, "duration", "a number > 0 (s)", d)
        kw["duration"] = float(d)
    design = data.get("design", "nominal")
    if design not in ("nominal", "perturbed"):
        raise _fail(src, "design", '"nominal" or "perturbed"', design)
    kw["design"] = design
    if "batch_size" in data:
        b = data["batch_size"]
        if not (_is_int(b) and b >= 1):
            raise _fail(src, "batch_size", "an integer >= 1", b)
        kw["batch_size"] = b

    grid: dict[str, list] = {}
    if "grid" in data:
        table = data["grid"]
        if not isinstance(table, dict):
            raise _fail(src, "[grid]", "a table", table)
        for gname, value in table.items():
            _check_name(src, "grid", gname)
            grid[gname] = _grid_values(src, gname, value)
    mc: dict[str, dict] = {}
    if "monte_carlo" in data:
        table = data["monte_carlo"]
        if not isinstance(table, dict):
            raise _fail(src, "[monte_carlo]", "a table", table)
        samples = table.get("samples")
        if not (_is_int(samples) and samples >= 1):
            raise _fail(src, "[monte_carlo] samples", "an integer >= 1", samples)
        seed = table.get("seed", 0)
        if not (_is_int(seed) and seed >= 0):
            raise _fail(src, "[monte_carlo] seed", "an integer >= 0", seed)
        kw["samples"], kw["seed"] = samples, seed
        for mname, value in table.items():
            if mname in ("samples", "seed"):
                continue
            _check_name(src, "monte_carlo", mname)
            if mname in grid:
                raise ScenarioError(f"{src}: [monte_carlo] {mname} is also in [grid]; "
                                    f"sweep a name in one table only")
            mc[mname] = _mc_distribution(src, mname, value)
    names = list(grid) + list(mc)
    for alias, members in ALIASES.items():
        clash = [m for m in members if m in names]
        if alias in names and clash:
            raise ScenarioError(f"{src}: {clash[0]} and its alias {alias} are both swept; "
                                f"use one of them")
    if "road_seed" in names and "road_class" not in names:
        raise ScenarioError(f"{src}: road_seed is swept but road_class is not; add road_class "
                            f"to [grid] or [monte_carlo]")
    kw["grid"], kw["monte_carlo"] = grid, mc

    if "road" in data:
        table = data["road"]
        if not isinstance(table, dict):
            raise _fail(src, "[road]", "a table", table)
        _check_keys(src, "[road] ", table, _ROAD_KEYS)
        for k, v in table.items():
            if k == "n_max" and v is None:
                continue
            if not _is_number(v):
                raise _fail(src, f"[road] {k}", "a number", v)
        if "road_class" not in names:
            raise ScenarioError(f"{src}: [road] applies to ISO 8608 roads; sweep road_class "
                                f"too (e.g. [grid] road_class = [\"C\"])")
        kw["road"] = {k: float(v) for k, v in table.items()}

    opts: dict[str, dict] = {}
    if "controller_options" in data:
        table = data["controller_options"]
        if not isinstance(table, dict):
            raise _fail(src, "[controller_options]", "a table", table)
        for cname, o in table.items():
            if cname not in kw["controllers"]:
                raise ScenarioError(f"{src}: [controller_options] unknown key {cname!r}; "
                                    f"expected one of the controllers {list(kw['controllers'])}")
            if not isinstance(o, dict):
                raise _fail(src, f"[controller_options.{cname}]", "a table", o)
            merged = {**sc.controller_options.get(cname, {}), **o}
            try:
                make(cname, sc.vehicle, **merged)
            except (ParameterError, TypeError) as exc:
                raise ScenarioError(f"{src}: [controller_options.{cname}] {exc}") from None
            opts[cname] = dict(o)
    kw["controller_options"] = opts
    return Sweep(**kw)


# ============================================================================== expansion


def _canonical(obj) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def run_key(spec: dict) -> str:
    """SHA-256 (hex) of the canonical JSON of what defines a run.

    The scenario (without its file path), plant and design parameters,
    controller and options, speed, road spec, duration and package version; the
    labels (sweep name, case index, swept values) are not part of it.
    """
    from halfcar_mj import __version__

    defining = {k: spec[k] for k in ("scenario", "params", "design_params", "controller",
                                     "controller_options", "speed", "road", "duration")}
    defining["version"] = spec.get("version", __version__)
    return hashlib.sha256(_canonical(defining).encode()).hexdigest()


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


def _cases(sw: Sweep) -> list[dict[str, tuple[str, Any]]]:
    grid_names = list(sw.grid)
    points = list(itertools.product(*(sw.grid[n] for n in grid_names))) if grid_names else [()]
    draws = range(sw.samples) if sw.samples else [None]
    cases = []
    for point in points:
        for i in draws:
            case = dict(zip(grid_names, point))
            if i is not None:
                for name in sorted(sw.monte_carlo):
                    case[name] = _mc_draw(sw.monte_carlo[name], sw.seed, i, name)
            cases.append(case)
    return cases


def _apply(mode: str, value, nominal):
    if mode == "rel":
        return float(nominal) * (1.0 + value)
    return value


def _scenario_dict(sc) -> dict:
    d = sc.to_dict()
    d.pop("source", None)
    return d


def expand(sw: Sweep) -> list[dict]:
    """The run specs of a sweep: one plain dict per case and controller, in order.

    Each spec has ``key`` (:func:`run_key`), the defining fields ``scenario``
    (dict), ``params``, ``design_params`` (VehicleParams fields; not validated
    here, a draw the model refuses fails at run time), ``controller``,
    ``controller_options``, ``speed``, ``road`` (``kind`` + options for
    :func:`halfcar_mj.road.make`), ``duration``, ``version``, and the labels
    ``sweep``, ``case`` and ``swept`` (the absolute value of every swept field).
    Specs with equal keys (repeated grid values) appear once.

    Parameters
    ----------
    sw : Sweep
        The parsed sweep to expand.
    """
    from halfcar_mj import __version__

    sc = sw.scenario
    nominal = sc.vehicle.to_dict()
    duration = float(sw.duration if sw.duration is not None else sc.duration)
    scenario = _scenario_dict(sc)
    scenario_hash = hashlib.sha256(_canonical(scenario).encode()).hexdigest()[:16]
    resolved = []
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
        resolved.append((case, params, swept, speed, road_class, road_seed))

    road_length = sw.road.get("length")
    road_start = sw.road.get("start")
    if any(r[4] is not None for r in resolved):
        if road_length is None:
            need = max(sc.s_start + max(r[1]["cg_to_front"], 0.0) + abs(r[3]) * duration
                       for r in resolved) + _ROAD_MARGIN
            road_length = _ROAD_ROUND * math.ceil(need / _ROAD_ROUND)
        if road_start is None:  # where the front wheel starts (the farthest one)
            road_start = float(sc.s_start + max(max(r[1]["cg_to_front"], 0.0)
                                                for r in resolved))
    specs, seen = [], set()
    for i, (_case, params, swept, speed, road_class, road_seed) in enumerate(resolved):
        if road_class is None:
            road = dict(sc.road_spec)
        else:
            road = {"kind": "iso8608", "road_class": road_class, "seed": road_seed,
                    "length": float(road_length), "start": road_start}
            road.update({k: v for k, v in sw.road.items() if k not in ("length", "start")})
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
                "duration": duration,
                "version": __version__,
                "sweep": sw.name,
                "case": i,
                "swept": swept,
            }
            spec["key"] = run_key(spec)
            if spec["key"] not in seen:
                seen.add(spec["key"])
                specs.append(spec)
    return specs


# ================================================================================ workers

_SCENARIOS: OrderedDict = OrderedDict()
_ROADS: OrderedDict = OrderedDict()
# Controllers designed on the same parameters are reused (simulate resets them):
# with design = "nominal" a worker solves each controller's design once.
_CONTROLLERS: OrderedDict = OrderedDict()


def _cached(cache: OrderedDict, key: str, build, size: int = 8):
    if key in cache:
        cache.move_to_end(key)
        return cache[key]
    value = build()
    cache[key] = value
    while len(cache) > size:
        cache.popitem(last=False)
    return value


def _scenario_from_dict(d: dict):
    from halfcar_mj.scenario import parse_scenario

    data = {k: v for k, v in d.items() if v is not None and k != "source"}
    return parse_scenario(data, source=f"<sweep scenario {d.get('name', '')}>")


def _road_from_spec(spec: dict):
    from halfcar_mj import road

    opts = dict(spec)
    return road.make(opts.pop("kind"), **opts)


def run_spec(spec: dict) -> dict[str, float]:
    """Run one spec (simulate + metrics.summary) and return its metrics.

    The scenario, the road and the controller are cached per process (a few
    of each), so a worker parses a scenario once, builds a road once for all
    the controllers of a case and designs a controller once per set of design
    parameters; the result is the same as ``simulate(name, ...)`` with the
    spec's fields.
    """
    from halfcar_mj.metrics import summary
    from halfcar_mj.simulate import simulate

    sd = spec["scenario"]
    sc_key = spec.get("scenario_hash") or _canonical(sd)
    sc, weights = _cached(_SCENARIOS, sc_key, lambda: _scenario_entry(sd))
    road = _cached(_ROADS, _canonical(spec["road"]), lambda: _road_from_spec(spec["road"]))
    params = VehicleParams(**spec["params"])
    ctrl = _cached(_CONTROLLERS, _canonical([spec["controller"], spec["controller_options"],
                                            spec["design_params"]]),
                   lambda: _make_controller(spec))
    result = simulate(ctrl, sc, params=params, duration=spec["duration"], road=road,
                      speed=spec["speed"])
    return summary(result, *weights)


def _make_controller(spec: dict):
    from halfcar_mj.controllers import make

    return make(spec["controller"], VehicleParams(**spec["design_params"]),
                **spec["controller_options"])


def _scenario_entry(sd: dict):
    sc = _scenario_from_dict(sd)
    return sc, sc.weights()


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__


def _worker_name() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


def run_batch(specs: list[dict]) -> list[dict]:
    """Run specs one after the other; return one row per spec (the worker task).

    A run that raises is returned with ``status = "failed"`` and its one-line
    error; the others still run.
    """
    rows = []
    worker = _worker_name()
    for spec in specs:
        t0, c0 = time.perf_counter(), time.process_time()
        metrics, error = None, None
        try:
            metrics = run_spec(spec)
            status = "ok"
        except Exception as exc:  # noqa: BLE001 - every failure is data here
            status, error = "failed", _one_line(exc)
        rows.append({
            "key": spec["key"], "status": status, "controller": spec["controller"],
            "spec": spec, "metrics": metrics, "error": error,
            "seconds": time.perf_counter() - t0, "cpu_seconds": time.process_time() - c0,
            "finished_at": datetime.now(UTC).isoformat(timespec="milliseconds"),
            "sweep": spec.get("sweep"), "case_id": spec.get("case"), "worker": worker,
        })
    return rows


def _warm() -> str:
    """Import the simulation stack on a worker; return the package version."""
    import halfcar_mj
    import halfcar_mj.metrics  # noqa: F401
    import halfcar_mj.simulate  # noqa: F401

    return halfcar_mj.__version__


# ================================================================================ storage

_SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
    key TEXT PRIMARY KEY,
    status TEXT NOT NULL,
    controller TEXT,
    spec JSON,
    metrics JSON,
    error TEXT,
    seconds REAL,
    finished_at TEXT,
    sweep TEXT,
    case_id INTEGER,
    worker TEXT,
    cpu_seconds REAL
)
"""
_COLUMNS = ("key", "status", "controller", "spec", "metrics", "error", "seconds",
            "finished_at", "sweep", "case_id", "worker", "cpu_seconds")
_ADDED = {"sweep": "TEXT", "case_id": "INTEGER", "worker": "TEXT", "cpu_seconds": "REAL"}


def connect(path, create: bool = True) -> sqlite3.Connection:
    """Open (and with ``create``, initialise) a sweep results file in WAL mode.

    Parameters
    ----------
    path : str or os.PathLike
        The SQLite results file.
    create : bool
        If True, create the file (and its folder) and the ``runs`` table when
        missing; if False the file must already be a sweep results file.

    Returns
    -------
    sqlite3.Connection
        The open connection (the caller closes it).
    """
    path = Path(path)
    if not create and not path.is_file():
        raise HalfcarError(f"{path}: no such sweep results file")
    try:
        if create:
            path.parent.mkdir(parents=True, exist_ok=True)
        con = sqlite3.connect(str(path), timeout=60.0)
        con.execute("PRAGMA journal_mode=WAL")
        con.execute("PRAGMA synchronous=NORMAL")
        if create:
            con.execute(_SCHEMA)
            con.commit()
        else:
            found = con.execute("SELECT name FROM sqlite_master WHERE type='table' AND "
                                "name='runs'").fetchone()
            if not found:
                con.close()
                raise HalfcarError(f"{path}: not a sweep results file (no 'runs' table)")
        have = {row[1] for row in con.execute("PRAGMA table_info(runs)")}
        for col in _COLUMNS:  # a file written before a column was added
            if col not in have:
                con.execute(f"ALTER TABLE runs ADD COLUMN {col} {_ADDED[col]}")
        con.commit()
    except (sqlite3.Error, OSError) as exc:
        raise HalfcarError(f"{path}: cannot open as SQLite ({exc})") from None
    return con


def _dump(obj) -> str | None:
    return None if obj is None else json.dumps(obj, separators=(",", ":"))


def _store(con: sqlite3.Connection, rows: list[dict]) -> int:
    """INSERT OR IGNORE the rows and commit; return how many were new."""
    before = con.total_changes
    con.executemany(
        f"INSERT OR IGNORE INTO runs ({', '.join(_COLUMNS)}) VALUES "
        f"({', '.join('?' * len(_COLUMNS))})",
        [(r["key"], r["status"], r["controller"], _dump(r["spec"]), _dump(r["metrics"]),
          r["error"], r["seconds"], r["finished_at"], r.get("sweep"), r.get("case_id"),
          r.get("worker"), r.get("cpu_seconds")) for r in rows],
    )
    con.commit()
    return con.total_changes - before


def stored_keys(con: sqlite3.Connection) -> set[str]:
    """Keys of the runs already in a results file.

    Parameters
    ----------
    con : sqlite3.Connection
        An open results file (see :func:`connect`).
    """
    return {k for (k,) in con.execute("SELECT key FROM runs")}


def read_runs(path) -> list[dict]:
    """Every stored run as a dict (``spec`` and ``metrics`` decoded), in insertion order.

    Parameters
    ----------
    path : str or os.PathLike
        An existing SQLite results file.
    """
    con = connect(path, create=False)
    try:
        cur = con.execute(f"SELECT {', '.join(_COLUMNS)} FROM runs ORDER BY rowid")
        rows = []
        for values in cur:
            row = dict(zip(_COLUMNS, values))
            row["spec"] = json.loads(row["spec"]) if row["spec"] else {}
            row["metrics"] = json.loads(row["metrics"]) if row["metrics"] else None
            rows.append(row)
    finally:
        con.close()
    return rows


# ============================================================================== execution


def batch_size(specs: list[dict], workers: int, requested: int | None = None) -> int:
    """Runs per Dask task: about 1.5 s of work, but at least 4 tasks per worker.

    Parameters
    ----------
    specs : list of dict
        The run specs (from :func:`expand`) to be batched.
    workers : int
        Number of Dask workers.
    requested : int or None
        An explicit batch size (e.g. the sweep's ``batch_size``); returned as is
        when given.
    """
    if requested:
        return int(requested)
    if not specs:
        return 1
    per_run = sum(
        s["duration"] / s["scenario"]["model"]["timestep"] * _STEP_SECONDS
        * _COST.get(s["controller"], 1.0) for s in specs) / len(specs)
    by_time = max(1, int(_TASK_SECONDS / max(per_run, 1e-6)))
    by_spread = max(1, math.ceil(len(specs) / (4 * max(1, workers))))
    return max(1, min(by_time, by_spread))


def _progress(total: int, quiet: bool, desc: str):
    import shutil

    from tqdm import tqdm

    # A pseudo-terminal may report a 0 x 0 size; tqdm then hides the bar.
    cols, rows = shutil.get_terminal_size((100, 20))
    return tqdm(total=total, desc=desc, unit="run", ncols=cols, nrows=rows,
                disable=quiet or not sys.stdout.isatty(), file=sys.stdout)


@contextlib.contextmanager
def _sigint_ignored():
    """Ignore SIGINT in this process meanwhile (in the main thread; else a no-op).

    Processes started meanwhile inherit the ignored disposition across exec, and
    Python then leaves it ignored, so they are not interrupted by a Ctrl-C sent
    to the terminal's whole process group.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old if old is not None else signal.default_int_handler)


def dask_setup(worker=None) -> None:
    """Dask preload hook of the local workers: ignore SIGINT (Ctrl-C).

    The client process handles Ctrl-C and closes the cluster; a worker (also a
    worker the nanny restarts) must not die of it with a traceback on stderr.
    """
    with contextlib.suppress(ValueError):  # not the main thread: nothing to do
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def _local_cluster(workers: int):
    """A LocalCluster of ``workers`` single-threaded processes that ignore Ctrl-C."""
    from distributed import Client, LocalCluster

    with _sigint_ignored():  # the worker processes are spawned now and inherit it
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None,
                               silence_logs=logging.CRITICAL, preload=[__name__],
                               # no dashboard; its HTTP server on a free port, not 8787
                               # (no "Port 8787 is already in use" warning on stderr)
                               scheduler_kwargs={"dashboard_address": "127.0.0.1:0"})
    try:
        return cluster, Client(cluster)
    except BaseException:
        cluster.close()
        raise


def _remote_client(address: str, timeout: float = 30.0):
    from distributed import Client

    try:
        client = Client(address, timeout=f"{timeout}s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise HalfcarError(f"cannot connect to the Dask scheduler at {address}: "
                           f"{_one_line(exc)}") from None
    try:
        client.wait_for_workers(1, timeout=timeout)
    except (TimeoutError, OSError):
        client.close()
        raise HalfcarError(f"no Dask worker joined the scheduler at {address} within "
                           f"{timeout:g} s; start some with: dask worker {address}") from None
    return client


def _check_workers(client) -> None:
    from halfcar_mj import __version__

    versions = client.run(_warm)
    bad = {w: v for w, v in versions.items() if v != __version__}
    if bad:
        w, v = next(iter(bad.items()))
        raise HalfcarError(f"Dask worker {w} runs halfcar_mj {v}, this client {__version__}; "
                           f"install the same version on every worker")


def run_sweep(sweep, db, *, workers: int | None = None, scheduler: str | None = None,
              client=None, quiet: bool = True, batch: int | None = None) -> dict:
    """Run the runs of a sweep that ``db`` does not hold yet and store them.

    Parameters
    ----------
    sweep : Sweep, path or list of run specs
    db : path of the SQLite results file (created if missing)
    workers : local worker processes (default: the CPU count), when neither
        ``scheduler`` nor ``client`` is given
    scheduler : address ``tcp://HOST:PORT`` of a running Dask scheduler
    client : an existing ``distributed.Client`` (left open)
    quiet : no progress bar
    batch : runs per task (default: :func:`batch_size`)

    Returns
    -------
    dict
        ``total`` (runs in the sweep), ``skipped`` (already stored), ``ok``,
        ``failed``, ``lost`` (batches that did not come back, e.g. a worker
        died; rerun the sweep), ``seconds`` (wall time from the first
        submission), ``workers``.
    """
    from distributed import as_completed

    if isinstance(sweep, (str, Path)):
        sweep = load_sweep(sweep)
    if isinstance(sweep, Sweep):
        batch = batch or sweep.batch_size
        desc = sweep.name
        specs = expand(sweep)
    else:
        specs, desc = list(sweep), "sweep"
    con = connect(db)
    cluster = owned = None
    try:
        done = stored_keys(con)
        todo = [s for s in specs if s["key"] not in done]
        stats = {"total": len(specs), "skipped": len(specs) - len(todo), "ok": 0, "failed": 0,
                 "lost": 0, "seconds": 0.0, "workers": 0}
        if not todo:
            return stats
        if client is None:
            if scheduler:
                client = owned = _remote_client(scheduler)
            else:
                n = workers if workers is not None else (os.cpu_count() or 2)
                if n < 1:
                    raise HalfcarError(f"--workers must be >= 1, got {n}")
                cluster, client = _local_cluster(n)
                owned = client
        _check_workers(client)
        n_workers = max(1, len(client.scheduler_info().get("workers", {})))
        stats["workers"] = n_workers
        size = batch_size(todo, n_workers, batch)
        batches = [todo[i:i + size] for i in range(0, len(todo), size)]
        t0 = time.perf_counter()
        futures = [client.submit(run_batch, b, pure=False) for b in batches]
        with _progress(len(todo), quiet, desc) as bar:
            for fut in as_completed(futures):
                try:
                    rows = fut.result()
                except Exception as exc:  # noqa: BLE001 - a worker died: report, go on
                    stats["lost"] += 1
                    bar.write(f"a batch was lost ({_one_line(exc)}); rerun the sweep to "
                              f"retry its runs")
                    continue
                finally:
                    fut.release()
                _store(con, rows)
                for r in rows:
                    stats[r["status"]] += 1
                bar.update(len(rows))
                bar.set_postfix(failed=stats["failed"], refresh=False)
        stats["seconds"] = time.perf_counter() - t0
        return stats
    finally:
        con.close()
        _close(owned, cluster)


def _close(client, cluster) -> None:
    """Close a client and a local cluster quietly (also after a Ctrl-C).

    Logs of ``distributed`` (closed comms, cancelled futures) are silenced
    meanwhile and a second Ctrl-C does not break off the shutdown.
    """
    if client is None and cluster is None:
        return
    log = logging.getLogger("distributed")
    level = log.level
    log.setLevel(logging.CRITICAL + 1)
    try:
        with _sigint_ignored():
            if client is not None:
                with contextlib.suppress(Exception):
                    client.close()
            if cluster is not None:
                with contextlib.suppress(Exception):
                    cluster.close()
    finally:
        log.setLevel(level)


def cli_sweep(args) -> int:
    """``halfcar sweep SWEEP.toml --out DB [--workers N | --scheduler ADDR] [--quiet]``."""
    sw = load_sweep(args.sweep_file)
    workers = getattr(args, "workers", None)
    if workers is not None and workers < 1:
        raise HalfcarError(f"--workers must be >= 1, got {workers}")
    stats = run_sweep(sw, args.out, workers=workers, scheduler=getattr(args, "scheduler", None),
                      quiet=getattr(args, "quiet", False))
    new = stats["ok"] + stats["failed"]
    if not new and not stats["lost"]:
        print(f"sweep {sw.name}: all {stats['total']} runs already stored in {args.out}")
        return 0
    rate = f", {new / stats['seconds']:.1f} runs/s" if stats["seconds"] > 0 and new else ""
    print(f"sweep {sw.name}: {stats['total']} runs, {stats['skipped']} already stored, "
          f"{new} new ({stats['ok']} ok, {stats['failed']} failed) in "
          f"{stats['seconds']:.1f} s{rate} on {stats['workers']} workers -> {args.out}")
    if stats["lost"]:
        print(f"sweep {sw.name}: {stats['lost']} batches lost; run the same command again to "
              f"finish", file=sys.stderr)
        return 1
    return 0


# ================================================================================ report


def _percentiles(values: list[float]) -> dict[str, float]:
    a = np.asarray(values, dtype=float)
    p5, p50, p95 = np.percentile(a, [5, 50, 95])
    return {"n": int(a.size), "p5": float(p5), "p50": float(p50), "p95": float(p95),
            "mean": float(a.mean())}


@contextlib.contextmanager
def _replacing(path: Path):
    """Yield a temporary name next to ``path``; rename it to ``path`` when the body is done.

    A body that fails leaves no partial file (and an older ``path`` untouched).
    """
    tmp = path.with_name(f".{path.name}.{os.getpid()}.part")
    try:
        yield tmp
        os.replace(tmp, path)
    except OSError as exc:
        raise HalfcarError(f"cannot write {path}: {exc.strerror or exc}") from None
    finally:
        with contextlib.suppress(OSError):
            tmp.unlink(missing_ok=True)


def report(db, out, csv_path=None) -> dict:
    """Write ``out/report.md``, ``out/percentiles.csv`` and box plots of a results file.

    Per controller and main metric (:data:`MAIN_METRICS`): p5, p50, p95 and
    mean over the successful runs (non-finite values left out). Each file is
    written under a temporary name in its folder and renamed when complete. The
    plots use matplotlib's object-oriented API (no pyplot, the global backend is
    left alone). Returns ``{"files": [...], "percentiles": {controller: {metric:
    {...}}}, "runs": n, "failed": {controller: n}}``.

    Parameters
    ----------
    db : str or os.PathLike
        The SQLite results file to report on.
    out : str or os.PathLike
        Output folder (created if missing).
    csv_path : str, os.PathLike or None
        If given, also export every run to this CSV file (see :func:`export_csv`).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    runs = read_runs(db)
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise HalfcarError(f"cannot create {out}: {exc.strerror}") from None
    controllers: list[str] = []
    for r in runs:
        if r["controller"] not in controllers:
            controllers.append(r["controller"])
    counts = {c: {"ok": 0, "failed": 0} for c in controllers}
    values: dict[str, dict[str, list[float]]] = {c: {m: [] for m in MAIN_METRICS}
                                                 for c in controllers}
    for r in runs:
        counts[r["controller"]][r["status"]] = counts[r["controller"]].get(r["status"], 0) + 1
        if r["status"] == "ok" and r["metrics"]:
            for m in MAIN_METRICS:
                v = r["metrics"].get(m)
                if v is not None and math.isfinite(v):
                    values[r["controller"]][m].append(float(v))
    table = {c: {m: _percentiles(v) for m, v in values[c].items() if v} for c in controllers}

    files = []
    pct = out / "percentiles.csv"
    with _replacing(pct) as tmp, tmp.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["controller", "metric", "n", "p5", "p50", "p95", "mean"])
        for c in controllers:
            for m, s in table[c].items():
                w.writerow([c, m, s["n"], repr(s["p5"]), repr(s["p50"]), repr(s["p95"]),
                            repr(s["mean"])])
    files.append(pct)

    png = out / "boxplots.png"
    if controllers and any(table[c] for c in controllers):
        ncol = 4
        nrow = math.ceil(len(MAIN_METRICS) / ncol)
        fig = Figure(figsize=(4 * ncol, 3.4 * nrow))
        FigureCanvasAgg(fig)
        axes = fig.subplots(nrow, ncol, squeeze=False)
        for ax, m in zip(axes.flat, MAIN_METRICS):
            data = [values[c][m] for c in controllers]
            present = [(c, d) for c, d in zip(controllers, data) if d]
            if present:
                ax.boxplot([d for _, d in present], tick_labels=[c for c, _ in present],
                           showmeans=True)
            ax.set_title(f"{m} ({_UNITS[m]})" if _UNITS.get(m) else m)
            ax.grid(True, axis="y", alpha=0.3)
        for ax in list(axes.flat)[len(MAIN_METRICS):]:
            ax.set_visible(False)
        sweeps = sorted({r["sweep"] or "" for r in runs})
        fig.suptitle(f"sweep {', '.join(sweeps)}: {len(runs)} runs")
        fig.tight_layout()
        with _replacing(png) as tmp:
            fig.savefig(tmp, dpi=100, format="png")
        files.append(png)

    md = out / "report.md"
    swept_keys: list[str] = []
    ranges: dict[str, list] = {}
    for r in runs:
        for k, v in (r["spec"].get("swept") or {}).items():
            if k not in swept_keys:
                swept_keys.append(k)
            ranges.setdefault(k, []).append(v)
    lines = [f"# Sweep report: {Path(db).name}", "",
             f"{len(runs)} runs: " + ", ".join(
                 f"{c} {n['ok']} ok / {n['failed']} failed" for c, n in counts.items()), ""]
    if swept_keys:
        lines += ["## Swept values", "", "| name | min | max | distinct |", "|---|---|---|---|"]
        for k in swept_keys:
            vs = ranges[k]
            lo, hi = (min(vs), max(vs)) if all(isinstance(v, (int, float)) for v in vs) \
                else (sorted(map(str, vs))[0], sorted(map(str, vs))[-1])
            lines.append(f"| {k} | {_fmt(lo)} | {_fmt(hi)} | {len(set(vs))} |")
        lines.append("")
    lines += ["## Percentiles of the main metrics (successful runs)", "",
              "| controller | metric | n | p5 | p50 | p95 | mean |",
              "|---|---|---|---|---|---|---|"]
    for c in controllers:
        for m, s in table[c].items():
            lines.append(f"| {c} | {m} | {s['n']} | {_fmt(s['p5'])} | {_fmt(s['p50'])} | "
                         f"{_fmt(s['p95'])} | {_fmt(s['mean'])} |")
    if png in files:
        lines += ["", f"![box plots]({png.name})"]
    errors: dict[str, int] = {}
    for r in runs:
        if r["status"] != "ok":
            errors[r["error"] or "?"] = errors.get(r["error"] or "?", 0) + 1
    if errors:
        lines += ["", "## Failures", "", "| runs | error |", "|---|---|"]
        for msg, n in sorted(errors.items(), key=lambda kv: -kv[1]):
            lines.append(f"| {n} | {msg.replace('|', '/')} |")
    with _replacing(md) as tmp:
        tmp.write_text("\n".join(lines) + "\n")
    files.insert(0, md)
    if csv_path:
        files.append(export_csv(runs, csv_path))
    return {"files": files, "percentiles": table, "runs": len(runs),
            "failed": {c: n["failed"] for c, n in counts.items()}}


def _fmt(v) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def export_csv(runs, path) -> Path:
    """One row per run: key, status, controller, swept values, metrics, error, seconds.

    ``runs`` is a results file path or the list of :func:`read_runs`. The file
    is written under a temporary name in its folder and renamed when complete.
    """
    if not isinstance(runs, list):
        runs = read_runs(runs)
    swept: list[str] = []
    metrics: list[str] = []
    for r in runs:
        for k in r["spec"].get("swept") or {}:
            if k not in swept:
                swept.append(k)
        for k in r["metrics"] or {}:
            if k not in metrics:
                metrics.append(k)
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise HalfcarError(f"cannot create {path.parent}: {exc.strerror}") from None
    with _replacing(path) as tmp, tmp.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["key", "status", "controller", "sweep", "case", *swept, *metrics,
                    "error", "seconds"])
        for r in runs:
            sv = r["spec"].get("swept") or {}
            mv = r["metrics"] or {}
            w.writerow([r["key"], r["status"], r["controller"], r["sweep"], r["case_id"],
                        *(sv.get(k, "") for k in swept),
                        *(repr(mv[k]) if k in mv else "" for k in metrics),
                        r["error"] or "", r["seconds"]])
    return path


def cli_sweep_report(args) -> int:
    """``halfcar sweep report DB --out DIR [--csv FILE]``."""
    res = report(args.db, args.out, getattr(args, "csv", None))
    print(f"{res['runs']} runs -> " + ", ".join(str(f) for f in res["files"]))
    return 0


# ================================================================================= bench


def bench(n_runs: int = 200, duration: float = 10.0, workers=(1, 2),
          controllers=("passive", "lqr"), out=None) -> dict:
    """Throughput of :func:`run_sweep` on local clusters of 1 and 2 workers.

    Runs ``n_runs`` Monte-Carlo runs (ISO 8608 class C roads at 20 m/s, body
    mass +-20 %, spring and tire stiffness +-15 %, over ``controllers``) of
    ``duration`` s on each cluster size, timed from the first submission to the
    last stored row (the cluster's start-up is timed apart).

    Worker processes are spawned, so a script calling this must do so under
    ``if __name__ == "__main__":``.

    Parameters
    ----------
    n_runs : int
        Number of runs per cluster size (split evenly over ``controllers``).
    duration : float
        Simulated time of each run in s.
    workers : tuple of int
        The cluster sizes (worker counts) to time.
    controllers : tuple of str
        Names of the controllers to run.
    out : str, os.PathLike or None
        Folder for the temporary results files; None means the system's temp folder.

    Returns
    -------
    dict
        ``n_runs``, ``duration``, ``runs_per_s`` and ``startup_s`` per worker
        count, ``speedup`` (runs/s at the largest over the smallest worker
        count), ``projected_1e4_runs_s`` (10^4 runs of 10 s simulated time at the
        largest worker count, start-up included), ``busy`` (fraction of the
        workers' time spent in runs), ``cpu_per_run_s`` and
        ``projected_1e4_runs_cpu_s`` (the projection from CPU time: what an
        otherwise idle machine gives), ``load_average`` (of the machine after
        the bench; other processes competing for the cores lower the rates).
    """
    import tempfile

    per_ctrl = max(1, math.ceil(n_runs / len(controllers)))
    data = {
        "name": "bench", "scenario": "seed", "controllers": list(controllers),
        "duration": float(duration),
        "grid": {"speed": [20.0], "road_class": ["C"]},
        "monte_carlo": {"samples": per_ctrl, "seed": 1,
                        "body_mass": {"relative": 0.2},
                        "spring_stiffness": {"relative": 0.15},
                        "tire_stiffness": {"relative": 0.15}},
    }
    sw = parse_sweep(data, source="<bench>")
    specs = expand(sw)
    result: dict[str, Any] = {"n_runs": len(specs), "duration": float(duration),
                              "runs_per_s": {}, "startup_s": {}, "seconds": {},
                              "busy": {}, "cpu_per_run_s": {}}
    with tempfile.TemporaryDirectory(dir=out) as tmp:
        for w in workers:
            t0 = time.perf_counter()
            cluster, client = _local_cluster(w)
            try:
                _check_workers(client)
                result["startup_s"][w] = time.perf_counter() - t0
                stats = run_sweep(specs, Path(tmp) / f"bench-{w}.sqlite", client=client)
            finally:
                client.close()
                cluster.close()
            if stats["failed"] or stats["lost"]:
                raise HalfcarError(f"bench: {stats['failed']} runs failed, {stats['lost']} "
                                   f"batches lost on {w} workers")
            rows = read_runs(Path(tmp) / f"bench-{w}.sqlite")
            result["seconds"][w] = stats["seconds"]
            result["runs_per_s"][w] = len(specs) / stats["seconds"]
            # Fraction of the workers' time spent inside runs (the rest: scheduling,
            # transfers, storing) and the CPU time of one run (independent of load).
            result["busy"][w] = sum(r["seconds"] for r in rows) / (w * stats["seconds"])
            result["cpu_per_run_s"][w] = sum(r["cpu_seconds"] for r in rows) / len(rows)
    lo, hi = min(workers), max(workers)
    result["speedup"] = result["runs_per_s"][hi] / result["runs_per_s"][lo]
    scale = 1e4 * (10.0 / duration)
    result["projected_1e4_runs_s"] = scale / result["runs_per_s"][hi] + result["startup_s"][hi]
    # The same on an otherwise idle machine: CPU time per run spread over the workers.
    result["projected_1e4_runs_cpu_s"] = (scale * result["cpu_per_run_s"][hi] / hi
                                          + result["startup_s"][hi])
    result["load_average"] = os.getloadavg()
    return result
