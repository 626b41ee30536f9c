"""Fuzz: scenario TOML with random types and values, through the parser and the CLI.

Every scenario either loads (and then runs to finite results) or is refused with
a one-line :class:`~halfcar_mj.errors.ScenarioError`; on the command line, exit
0 with finite metrics or exit 2 with one stderr line, never a traceback or a
hang. Most examples exercise the parse path in-process (cheap); a few are real
``halfcar compare --controllers passive`` runs with short durations.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from halfcar_mj import road
from halfcar_mj.errors import ScenarioError
from halfcar_mj.scenario import VEHICLES, Scenario, load_scenario, parse_scenario

# ---------------------------------------------------------------- TOML values

_SCALARS = st.one_of(
    st.integers(-10**6, 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-100.0, 100.0),
    st.booleans(),
    st.sampled_from(["no", "false", "true", "", "fast", "C", "cosine", "left", "1e3"]),
)
_ANY = st.recursive(_SCALARS, lambda inner: st.lists(inner, max_size=5)
                    | st.dictionaries(st.sampled_from(["a", "kind", "x"]), inner, max_size=2),
                    max_leaves=6)


def _near(valid):
    """Mostly a valid-looking value, sometimes anything."""
    return st.one_of(valid, valid, valid, _ANY)


def _road_table():
    @st.composite
    def build(draw):
        kind = draw(st.sampled_from([*road.ROAD_KINDS, "ramp"]))
        table = {"kind": kind}
        options = road.road_options(kind) if kind in road.ROAD_KINDS else ("length",)
        values = {"road_class": st.sampled_from(list("ABCDEFGHZ")), "seed": st.integers(-1, 99),
                  "length": st.floats(1.0, 300.0), "ds": st.sampled_from([0.01, 0.02, 0.05, 1.0]),
                  "side": st.sampled_from(["both", "left", "right", "up"]),
                  "shape": st.sampled_from([*road.BUMP_SHAPES, "square"])}
        for name in draw(st.lists(st.sampled_from(options), max_size=4, unique=True)):
            table[name] = draw(_near(values.get(name, st.floats(-1.0, 50.0))))
        return table
    return build()


_VEHICLE = st.one_of(
    st.sampled_from([*VEHICLES, "truck"]),
    st.fixed_dictionaries({"type": st.sampled_from([*VEHICLES, "bus"])},
                          optional={"sprung_mass": _near(st.floats(100.0, 3000.0)),
                                    "track_width": _near(st.floats(0.5, 2.0)),
                                    "pitch_inertia": _near(st.floats(100.0, 3000.0))}),
    _ANY,
)
_MODEL = st.fixed_dictionaries({}, optional={
    "u_max": _near(st.one_of(st.floats(1.0, 5000.0),
                             st.lists(st.floats(1.0, 5000.0), min_size=1, max_size=5))),
    "unilateral_tires": _near(st.booleans()),
    "actuator_lag": _near(st.floats(0.0, 0.05)),
    "timestep": _near(st.sampled_from([0.001, 0.002, 1e-9])),
    "integrator": _near(st.sampled_from(["Euler", "RK4", "leapfrog"])),
})
_COST = st.fixed_dictionaries({}, optional={
    "x_max": _near(st.lists(st.floats(0.001, 2.0), min_size=1, max_size=17)),
    "u_max": _near(st.one_of(st.floats(1.0, 5000.0),
                             st.lists(st.floats(1.0, 5000.0), min_size=1, max_size=5))),
})
_BASE = st.fixed_dictionaries({}, optional={
    "name": _near(st.text("abc-", min_size=1, max_size=8)),
    "description": _near(st.text("abc ", max_size=20)),
    "vehicle": _VEHICLE,
    "speed": _near(st.floats(0.0, 30.0)),
    "duration": _near(st.floats(0.01, 1.0)),
    "s_start": _near(st.floats(0.0, 20.0)),
    "control_dt": _near(st.sampled_from([0.001, 0.002, 0.0015])),
    "x0": _near(st.lists(st.floats(-0.05, 0.05), min_size=0, max_size=15)),
    "road": _near(_road_table()),
    "model": _near(_MODEL),
    "cost": _near(_COST),
    "controllers": _near(st.dictionaries(st.sampled_from(["passive", "lqr", "pid"]),
                                         st.dictionaries(st.sampled_from(["x_max", "gain"]),
                                                         _ANY, max_size=1), max_size=1)),
})


def _with_typo(pair):
    data, dice = pair
    if dice == 5:  # now and then an unknown key, at the top or in [model]
        data = dict(data, sped=1.0)
    elif dice == 6 and isinstance(data.get("model"), dict):
        data = dict(data, model=dict(data["model"], lag=0.1))
    return data


#: Random scenario mappings: mostly near-valid values, sometimes anything.
SCENARIOS = st.tuples(_BASE, st.integers(0, 11)).map(_with_typo)


# ---------------------------------------------------------------- TOML writer

def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def to_toml(data: dict) -> str:
    """Every key inline (``key = value``, tables as inline tables): valid TOML."""
    return "".join(f"{json.dumps(k)} = {_toml_value(v)}\n" for k, v in data.items())


# ---------------------------------------------------------------- parse path

def _check_outcome(call) -> Scenario | None:
    try:
        sc = call()
    except ScenarioError as exc:
        msg = str(exc)
        assert msg and "\n" not in msg, msg
        return None
    assert isinstance(sc, Scenario)
    assert all(math.isfinite(v) for v in (sc.speed, sc.duration, sc.s_start, *sc.x0))
    W, R = sc.weights()
    assert W.shape[0] == len(sc.x_max) and R.shape[0] == len(sc.u_max)
    return sc


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(SCENARIOS)
def test_parse_gives_a_scenario_or_one_line_error(data) -> None:
    _check_outcome(lambda: parse_scenario(data, source="fuzz.toml"))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(SCENARIOS)
def test_toml_file_gives_a_scenario_or_one_line_error(tmp_path_factory, data) -> None:
    path = tmp_path_factory.mktemp("fuzz") / "s.toml"
    path.write_text(to_toml(data))
    _check_outcome(lambda: load_scenario(str(path)))


# ---------------------------------------------------------------- CLI runs

def _halfcar(*args: str, timeout: float = 120.0) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    return subprocess.run([sys.executable, "-m", "halfcar_mj", *args], capture_output=True,
                          text=True, timeout=timeout, env=env)


def _metric_values(doc: dict):
    """Every number of every run's metrics in a compare ``metrics.json``."""
    for run in doc.get("runs", {}).values():
        for value in run.get("metrics", {}).values():
            if isinstance(value, (int, float)) or value is None:
                yield value


def _assert_cli(proc: subprocess.CompletedProcess, out: Path) -> None:
    assert "Traceback" not in proc.stderr, proc.stderr
    if proc.returncode == 0:
        # stdout: a header "run  J", then one line per run with a finite J
        rows = [line.split() for line in proc.stdout.splitlines()[1:]]
        j_values = [float(r[1]) for r in rows if len(r) == 2 and r[0] == "passive"]
        assert j_values and all(math.isfinite(j) for j in j_values), proc.stdout
        values = list(_metric_values(json.loads((out / "metrics.json").read_text())))
        assert values and not any(v is None or math.isnan(v) for v in values)
    else:
        assert proc.returncode == 2, proc.stderr
        assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
        assert not (out / "report.md").exists()


@pytest.mark.slow
@settings(max_examples=5, deadline=None, phases=[Phase.generate],
          suppress_health_check=[HealthCheck.too_slow])
@given(SCENARIOS)
def test_cli_compare_on_random_scenarios(tmp_path_factory, data) -> None:
    # a few real runs (no shrinking: each is a subprocess of a few seconds)
    tmp = tmp_path_factory.mktemp("cli")
    data = dict(data)
    if not (isinstance(data.get("duration"), float) and 0 < data["duration"] <= 1.0):
        data["duration"] = 0.5  # keep real runs short; the parse tests cover the rest
    path = tmp / "s.toml"
    path.write_text(to_toml(data))
    out = tmp / "out"
    proc = _halfcar("compare", "--scenario", str(path), "--controllers", "passive",
                    "--out", str(out))
    _assert_cli(proc, out)
