"""Scenarios: road, speed, duration, initial state, controller options and cost weights.

A scenario is a TOML file. The shipped ones live in ``halfcar_mj/scenarios``
(``halfcar scenarios`` lists them); a user passes a path for their own.
Every key is checked: an unknown key or a bad value gives a
:class:`~halfcar_mj.errors.ScenarioError` naming the file, the key and what was
expected.

Keys
----
=====================  ===========================================================
key                    meaning
=====================  ===========================================================
name, description      strings
speed                  m/s, >= 0, constant forward speed
duration               s, > 0
s_start                m, distance of the CG along the road at t = 0
control_dt             s, control period (integer multiple of the timestep), optional
x0                     8 numbers, initial Table 1 state (error from equilibrium)
[road]                 ``kind`` plus the options of :func:`halfcar_mj.road.make`
[vehicle]              VehicleParams fields overriding Table 2
[model]                u_max (N, one or two numbers), actuator_lag (s),
                       unilateral_tires (bool), timestep (s)
[cost]                 x_max (8 numbers), u_max (2 numbers): Q, R of the cost J
[controllers.NAME]     options of controller NAME (see halfcar_mj.controllers)
=====================  ===========================================================
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from halfcar_mj.controllers import CONTROLLERS
from halfcar_mj.controllers.lqr import DEFAULT_U_MAX, DEFAULT_X_MAX, bryson_weights
from halfcar_mj.errors import ParameterError, ScenarioError
from halfcar_mj.model import ModelOptions
from halfcar_mj.params import VehicleParams

_TOP_KEYS = {
    "name", "description", "speed", "duration", "s_start", "control_dt", "x0",
    "road", "vehicle", "model", "cost", "controllers",
}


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
        Initial Table 1 state (8 numbers, error from equilibrium; m and m/s).
    road_spec : dict
        Road ``kind`` plus the options of :func:`halfcar_mj.road.make`.
    vehicle : VehicleParams
        Vehicle parameters (Table 2, with the file's overrides).
    model : ModelOptions
        MuJoCo model options (force limits in N, actuator lag in s, tires, timestep in s).
    x_max : tuple of float
        Bryson bounds on the 8 Table 1 states (m, m, m, m, m/s, m/s, m/s, m/s): Q of J.
    u_max : tuple of float
        Bryson bounds on the (front, rear) actuator forces in N: R of J.
    controller_options : dict
        Controller name to its keyword options (``[controllers.NAME]``).
    source : str
        Where the scenario came from (file path, ``"<dict>"`` or ``"<builtin>"``);
        used in error messages.
    """

    name: str
    description: str = ""
    speed: float = 5.0
    duration: float = 10.0
    s_start: float = 5.0
    control_dt: float | None = None
    x0: tuple[float, ...] = (0.0,) * 8
    road_spec: dict = field(default_factory=lambda: {"kind": "flat"})
    vehicle: VehicleParams = field(default_factory=VehicleParams)
    model: ModelOptions = field(default_factory=ModelOptions)
    x_max: tuple[float, ...] = DEFAULT_X_MAX
    u_max: tuple[float, float] = DEFAULT_U_MAX
    controller_options: dict = field(default_factory=dict)
    source: str = "<builtin>"

    def road(self):
        """Build the road profile (:class:`halfcar_mj.road.RoadProfile`)."""
        from halfcar_mj import road

        spec = dict(self.road_spec)
        kind = spec.pop("kind")
        try:
            return road.make(kind, **spec)
        except ParameterError as exc:
            raise ScenarioError(f"{self.source}: [road] {exc}") from None

    def weights(self) -> tuple[np.ndarray, np.ndarray]:
        """Q (8x8), R (2x2) of the cost J, from [cost] x_max and u_max."""
        return bryson_weights(self.x_max, self.u_max)

    def to_dict(self) -> dict:
        """A JSON-serialisable description."""
        return {
            "name": self.name, "description": self.description, "speed": self.speed,
            "duration": self.duration, "s_start": self.s_start, "control_dt": self.control_dt,
            "x0": list(self.x0), "road": dict(self.road_spec), "vehicle": self.vehicle.to_dict(),
            "model": {k: getattr(self.model, k) for k in ModelOptions.__dataclass_fields__},
            "cost": {"x_max": list(self.x_max), "u_max": list(self.u_max)},
            "controllers": self.controller_options, "source": self.source,
        }


def scenario_dir() -> Path:
    """Folder of the shipped scenario files."""
    return Path(str(resources.files("halfcar_mj"))) / "scenarios"


def shipped_scenarios() -> dict[str, Path]:
    """Shipped scenario names to their files."""
    return {p.stem: p for p in sorted(scenario_dir().glob("*.toml"))}


def _number(src: str, key: str, value, low: float | None = None, strict: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
        raise ScenarioError(f"{src}: {key} must be a finite number, got {value!r}")
    if low is not None and (value <= low if strict else value < low):
        rule = ">" if strict else ">="
        raise ScenarioError(f"{src}: {key} must be {rule} {low}, got {value!r}")
    return float(value)


def _numbers(src: str, key: str, value, n: int, low: float | None = None) -> tuple[float, ...]:
    if not isinstance(value, list) or len(value) != n:
        raise ScenarioError(f"{src}: {key} must be a list of {n} numbers, got {value!r}")
    return tuple(_number(src, f"{key}[{i}]", v, low, strict=low is not None)
                 for i, v in enumerate(value))


def _table(src: str, key: str, value) -> dict:
    if not isinstance(value, dict):
        raise ScenarioError(f"{src}: [{key}] must be a table, got {type(value).__name__}")
    return value


def parse_scenario(data: dict, source: str = "<dict>") -> Scenario:
    """Check a scenario mapping (a parsed TOML document) and build the Scenario.

    Parameters
    ----------
    data : dict
        The scenario mapping (keys as in the module docstring).
    source : str
        Name of where ``data`` came from (e.g. the file path), used in error messages.

    Returns
    -------
    Scenario
        The validated scenario.

    Raises
    ------
    ScenarioError
        On an unknown key or a bad value.
    """
    src = source
    unknown = sorted(set(data) - _TOP_KEYS)
    if unknown:
        raise ScenarioError(
            f"{src}: unknown key {unknown[0]!r}; expected one of {sorted(_TOP_KEYS)}"
        )
    kw: dict = {"source": src, "name": str(data.get("name", Path(src).stem))}
    if "description" in data:
        kw["description"] = str(data["description"])
    if "speed" in data:
        kw["speed"] = _number(src, "speed", data["speed"], 0.0)
    if "duration" in data:
        kw["duration"] = _number(src, "duration", data["duration"], 0.0, strict=True)
    if "s_start" in data:
        kw["s_start"] = _number(src, "s_start", data["s_start"])
    if "control_dt" in data:
        kw["control_dt"] = _number(src, "control_dt", data["control_dt"], 0.0, strict=True)
    if "x0" in data:
        kw["x0"] = _numbers(src, "x0", data["x0"], 8)
    if "road" in data:
        road = dict(_table(src, "road", data["road"]))
        if "kind" not in road:
            raise ScenarioError(f"{src}: [road] needs a 'kind' key")
        kw["road_spec"] = road
    if "vehicle" in data:
        try:
            kw["vehicle"] = VehicleParams.from_dict(_table(src, "vehicle", data["vehicle"]),
                                                    source=f"{src}: [vehicle]")
        except ParameterError as exc:
            raise ScenarioError(str(exc)) from None
    if "model" in data:
        model = _table(src, "model", data["model"])
        valid = sorted(ModelOptions.__dataclass_fields__)
        bad = sorted(set(model) - set(valid))
        if bad:
            raise ScenarioError(f"{src}: [model] unknown key {bad[0]!r}; expected one of {valid}")
        try:
            kw["model"] = ModelOptions(**model)
        except (ParameterError, TypeError) as exc:
            raise ScenarioError(f"{src}: [model] {exc}") from None
    if "cost" in data:
        cost = _table(src, "cost", data["cost"])
        bad = sorted(set(cost) - {"x_max", "u_max"})
        if bad:
            raise ScenarioError(f"{src}: [cost] unknown key {bad[0]!r}; expected x_max, u_max")
        if "x_max" in cost:
            kw["x_max"] = _numbers(src, "[cost] x_max", cost["x_max"], 8, 0.0)
        if "u_max" in cost:
            kw["u_max"] = _numbers(src, "[cost] u_max", cost["u_max"], 2, 0.0)
    if "controllers" in data:
        ctrls = _table(src, "controllers", data["controllers"])
        for name, opts in ctrls.items():
            if name not in CONTROLLERS:
                raise ScenarioError(
                    f"{src}: [controllers.{name}] unknown controller; expected one of "
                    f"{list(CONTROLLERS)}"
                )
            _table(src, f"controllers.{name}", opts)
        kw["controller_options"] = {k: dict(v) for k, v in ctrls.items()}
    sc = Scenario(**kw)
    sc.road()  # validate the road options now, with the file's name in the message
    for name, opts in sc.controller_options.items():
        from halfcar_mj.controllers import make

        try:
            make(name, sc.vehicle, **opts)
        except (ParameterError, TypeError) as exc:
            raise ScenarioError(f"{src}: [controllers.{name}] {exc}") from None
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
        If the name/path is unknown or unreadable, or the file is invalid.
    """
    if isinstance(scenario, Scenario):
        return scenario
    shipped = shipped_scenarios()
    if isinstance(scenario, str) and scenario in shipped:
        path = shipped[scenario]
    else:
        path = Path(scenario)
        if not path.is_file():
            raise ScenarioError(
                f"scenario {str(scenario)!r} is neither a shipped scenario "
                f"({', '.join(shipped)}) nor a readable file"
            )
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML: {exc}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{path}: cannot read ({exc})") from None
    return parse_scenario(data, source=str(path))
