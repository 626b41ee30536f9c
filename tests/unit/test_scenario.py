"""Scenario files: shipped ones load; malformed ones are refused naming file and key."""

import subprocess
import sys

import pytest

from halfcar_mj import ScenarioError
from halfcar_mj.scenario import load_scenario, shipped_scenarios


def test_every_shipped_scenario_loads_and_builds_its_road():
    names = shipped_scenarios()
    assert "seed" in names
    for name in names:
        sc = load_scenario(name)
        road = sc.road()
        assert road.s0 <= sc.s_start - sc.vehicle.cg_to_rear
        Q, R = sc.weights()
        assert Q.shape == (8, 8) and R.shape == (2, 2)


def test_seed_scenario_values():
    sc = load_scenario("seed")
    assert sc.speed == 5.0 and sc.duration == 12.0
    assert sc.x0[:2] == (0.05, 0.05)
    assert sc.road_spec["kind"] == "bump" and sc.road_spec["amplitude"] == 0.1


@pytest.mark.parametrize(
    "text, needles",
    [
        ("speed = 5.0\nsped = 3\n", ["'sped'", "expected one of"]),
        ("speed = 'fast'\n", ["speed must be a finite number", "'fast'"]),
        ("duration = -1.0\n", ["duration must be >"]),
        ("x0 = [0.0, 0.0]\n", ["x0 must be a list of 8 numbers"]),
        ("[road]\namplitude = 0.1\n", ["[road] needs a 'kind'"]),
        ("[road]\nkind = 'bump'\nheight = 0.1\n", ["[road]", "'height'"]),
        ("[vehicle]\nbody_mass = -1.0\n", ["[vehicle]", "body_mass"]),
        ("[vehicle]\nmass = 1.0\n", ["[vehicle]", "'mass'"]),
        ("[model]\nu_max = 0.0\n", ["[model]", "u_max"]),
        ("[model]\nlag = 0.1\n", ["[model]", "'lag'"]),
        ("[cost]\nx_max = [1.0]\n", ["[cost] x_max"]),
        ("[controllers.pid]\nkp = 1\n", ["[controllers.pid]", "unknown controller"]),
        ("[controllers.lqr]\nx_maxx = 1\n", ["[controllers.lqr]", "'x_maxx'"]),
        ("speed = [", ["not valid TOML"]),
    ],
)
def test_malformed_scenarios_name_file_and_key(tmp_path, text, needles):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as exc:
        load_scenario(str(path))
    msg = str(exc.value)
    assert str(path) in msg and "\n" not in msg
    for needle in needles:
        assert needle in msg


def test_unknown_scenario_name_lists_the_shipped_ones():
    with pytest.raises(ScenarioError, match="neither a shipped scenario"):
        load_scenario("no-such-scenario")


def test_cli_lists_scenarios():
    proc = subprocess.run([sys.executable, "-m", "halfcar_mj", "scenarios"], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0 and proc.stderr == ""
    assert proc.stdout.startswith("seed") or "\nseed " in proc.stdout or "seed " in proc.stdout
