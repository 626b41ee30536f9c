"""Sweeps and leagues on a chosen engine: defining keys, refusals, stored provenance."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from halfcar_mj.engine import cache
from halfcar_mj.errors import ParameterError, ScenarioError
from halfcar_mj.sweep import parse_sweep
from halfcar_mj.sweep.spec import expand, run_key
from halfcar_mj.sweep.worker import run_batch

JOINT_ISO = """name = "iso-joint"
speed = 20.0
duration = 10.0
s_start = 5.0
[road]
kind = "iso8608"
road_class = "C"
seed = 1
start = 8.0
fade_in = 10.0
length = 240.0
ds = 0.02
[model]
geometry = "joint"
"""


def _sweep(tmp_path: Path, **extra):
    path = tmp_path / "iso-joint.toml"
    path.write_text(JOINT_ISO)
    data = {"name": "engine", "scenario": str(path), "controllers": ["passive", "lqr"],
            "duration": 1.0, "grid": {"road_class": ["C"], "road_seed": [0, 1, 2]}, **extra}
    return parse_sweep(data, source="<test>")


def test_engine_is_a_defining_key_and_mujoco_keys_stay(tmp_path):
    base = expand(_sweep(tmp_path))
    auto = expand(_sweep(tmp_path, engine="auto"))
    linear = expand(_sweep(tmp_path, engine="linear"))
    assert all(s["engine"] == "mujoco" for s in base)
    assert {s["key"] for s in base}.isdisjoint(s["key"] for s in auto)
    assert {s["key"] for s in auto}.isdisjoint(s["key"] for s in linear)
    # A mujoco run's key is the key it had before engines existed (no engine field).
    old = {k: v for k, v in base[0].items() if k not in ("engine", "linear_tolerance", "key")}
    assert run_key(old) == base[0]["key"]
    looser = expand(_sweep(tmp_path, engine="auto", linear_tolerance=1e-6))
    assert {s["key"] for s in looser}.isdisjoint(s["key"] for s in auto)


def test_geometry_is_a_defining_key(tmp_path):
    joint = expand(_sweep(tmp_path))
    (tmp_path / "iso-spatial.toml").write_text(JOINT_ISO.replace('geometry = "joint"', ""))
    spatial = expand(parse_sweep({"name": "engine", "scenario": str(tmp_path / "iso-spatial.toml"),
                                  "controllers": ["passive", "lqr"], "duration": 1.0,
                                  "grid": {"road_class": ["C"], "road_seed": [0, 1, 2]}},
                                 source="<test>"))
    assert {s["key"] for s in joint}.isdisjoint(s["key"] for s in spatial)


@pytest.mark.parametrize(("extra", "needle"), [
    ({"engine": "fast"}, "engine"),
    ({"engine": "mujoco", "linear_tolerance": 1e-6}, "linear_tolerance"),
    ({"engine": "auto", "linear_tolerance": 2.0}, "linear_tolerance"),
])
def test_bad_engine_keys_are_one_line_errors(tmp_path, extra, needle):
    with pytest.raises(ScenarioError, match=needle) as info:
        _sweep(tmp_path, **extra)
    assert "\n" not in str(info.value)


def test_auto_sweep_rows_say_which_engine_ran(tmp_path):
    cache.clear()
    rows = run_batch(expand(_sweep(tmp_path, engine="auto")))
    assert [r["status"] for r in rows] == ["ok"] * 6
    engines = [r["engine"] for r in rows]
    assert engines.count("mujoco") == 2  # the first run of each controller proves it
    assert engines.count("linear") == 4
    assert all(r["engine_deviation"] <= 1e-9 for r in rows)
    mujoco_rows = run_batch(expand(_sweep(tmp_path)))
    for a, b in zip(rows, mujoco_rows):
        for name, value in b["metrics"].items():
            if isinstance(value, float) and math.isfinite(value) and value:
                assert abs(a["metrics"][name] - value) <= 1e-8 * abs(value), name
            else:
                assert a["metrics"][name] == value, name


def test_league_options_engine_and_geometry():
    from halfcar_mj.league.run import LeagueOptions

    with pytest.raises(ParameterError, match="engine"):
        LeagueOptions(engine="fast")
    with pytest.raises(ParameterError, match="geometry"):
        LeagueOptions(geometry="curved")
    assert LeagueOptions(engine="auto", geometry="joint").engine == "auto"
