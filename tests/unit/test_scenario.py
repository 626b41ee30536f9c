"""Scenario files: shipped ones load; malformed ones are refused naming file and key."""

import subprocess
import sys

import numpy as np
import pytest

from halfcar_mj import ScenarioError
from halfcar_mj.scenario import (
    MAX_RUN_VALUES,
    Scenario,
    load_scenario,
    parse_scenario,
    shipped_scenarios,
)

N_STATES = {"quarter": 4, "pitch": 8, "roll": 8, "full": 14}
N_CORNERS = {"quarter": 1, "pitch": 2, "roll": 2, "full": 4}
#: The one way to ask for a flat road (there is no silent default).
FLAT = {"kind": "flat"}
SHIPPED_VEHICLE = {"seed-roll": "roll", "quarter-bump": "quarter", "full-bump": "full",
                   "iso-c-full": "full"}


@pytest.mark.parametrize("name", sorted(shipped_scenarios()))
def test_every_shipped_scenario_loads_and_builds_its_road(name):
    vehicle = SHIPPED_VEHICLE.get(name, "pitch")
    sc = load_scenario(name)
    assert sc.vehicle_name == vehicle and sc.vehicle.vehicle == vehicle
    assert len(sc.x0) == N_STATES[vehicle]
    road = sc.road()
    rear = getattr(sc.vehicle, "cg_to_rear", 0.0)
    assert road.s0 <= sc.s_start - rear
    assert road.s_end >= sc.s_start + sc.speed * sc.duration
    W, R = sc.weights()
    n_c = N_CORNERS[vehicle]
    assert W.shape == (4 * n_c, 4 * n_c) and R.shape == (n_c, n_c)
    if vehicle in ("roll", "full"):
        assert road.is_two_track


def test_seed_scenario_values():
    sc = load_scenario("seed")
    assert sc.speed == 5.0 and sc.duration == 12.0
    assert sc.x0[:2] == (0.05, 0.05)
    assert sc.road_spec["kind"] == "bump" and sc.road_spec["amplitude"] == 0.1


def test_seed_nonlinear_scenario_values():
    sc = load_scenario("seed-nonlinear")
    seed = load_scenario("seed")
    assert (sc.speed, sc.s_start, sc.x0, sc.vehicle) == (seed.speed, seed.s_start, seed.x0,
                                                          seed.vehicle)
    assert (sc.x_max, sc.u_max) == (seed.x_max, seed.u_max)
    s = sc.model.suspension
    assert not sc.model.linear_suspension
    assert (s.bump_stop.clearance, s.rebound_stop.clearance) == (0.05, 0.08)
    rate = np.array([0.1, 0.2, 0.5, 1.0])
    # rebound stiffer than bump, and digressive: the slope past the 0.2 m/s knee is lower
    assert np.all(s.damper(rate) > -s.damper(-rate))
    for sign in (1.0, -1.0):
        f = np.abs(s.damper(sign * np.array([0.0, 0.2, 1.0])))
        assert (f[2] - f[1]) / 0.8 < (f[1] - f[0]) / 0.2
    # the seed's bump, then a 5 cm x 10 cm cleat, on one road
    parts = sc.road_spec["parts"]
    assert sc.road_spec["kind"] == "sum" and [p["kind"] for p in parts] == ["bump", "cleat"]
    assert {k: parts[0][k] for k in ("amplitude", "bump_length", "start")} == \
        {k: seed.road_spec[k] for k in ("amplitude", "bump_length", "start")}
    assert (parts[1]["height"], parts[1]["cleat_length"]) == (0.05, 0.10)
    road = sc.road()
    np.testing.assert_array_equal(road.z[road.s < 50.0], seed.road().z[road.s < 50.0])
    assert road.height(55.05) == pytest.approx(0.05)
    assert sc.model.tire == "contact"


@pytest.mark.parametrize(
    "text, needles",
    [
        ("speed = 5.0\nsped = 3\n", ["'sped'", "expected one of"]),
        ("speed = 'fast'\n", ["speed must be a finite number", "'fast'"]),
        ("duration = -1.0\n", ["duration must be >"]),
        ("x0 = [0.0, 0.0]\n", ["x0 must be 8 numbers for the pitch car", "got 2 entries"]),
        ("x0 = 0.0\n", ["x0 must be 8 numbers for the pitch car", "got 0.0"]),
        ("x0 = [0, 0, 0, 0, 0, 0, 0, true]\n", ["x0[7] must be a finite number", "True"]),
        ("name = 5\n", ["name must be a string", "got 5"]),
        ("speed = true\n", ["speed must be a finite number", "got True"]),
        ("duration = 1e6\n", ["duration = 1e+06 s", "above the limit", "use duration <="]),
        ("duration = 5000.0\n", ["the road covers s = 0..100 m", "lengthen [road] length"]),
        ("vehicle = 'truck'\n", ["vehicle must be one of quarter, pitch, roll, full",
                                 "'truck'"]),
        ("vehicle = 3\n", ["vehicle must be one of", "got 3"]),
        ("[vehicle]\ntype = 1\n", ["[vehicle] type must be one of", "got 1"]),
        ("[road]\nkind = 'bump'\nside = 'right'\n", ["side = 'right' leaves the pitch car",
                                                     "left track"]),
        ("[road]\nkind = 'bump'\nds = 1.0\n", ["[road] ds = 1 m under-samples the bump",
                                               "use ds <= 0.1875 m"]),
        ("[model]\nunilateral_tires = 'no'\n", ["unilateral_tires must be true or false",
                                               "'no'"]),
        ("[model]\nunilateral_tires = 'false'\n", ["unilateral_tires", "'false'"]),
        ("[model]\nunilateral_tires = 0\n", ["unilateral_tires", "got 0"]),
        ("[model]\nu_max = [1.0, 2.0, 3.0]\n", ["[model] u_max must be one number or a list "
                                               "of 2 numbers", "got 3 entries"]),
        ("[model]\nu_max = true\n", ["[model] u_max", "True"]),
        ("[model]\ntimestep = 0\n", ["[model] timestep must be > 0 s", "got 0"]),
        ("[model]\nintegrator = 4\n", ["[model] integrator must be a string"]),
        ("[model]\nintegrator = 'leapfrog'\n", ["[model] integrator must be one of"]),
        ("[cost]\nx_max = [1.0, 1.0, 1.0]\n", ["[cost] x_max must be a list of 4 or 8 numbers",
                                              "got 3 entries"]),
        ("[cost]\nu_max = [1.0, 2.0, 3.0]\n", ["[cost] u_max", "got 3 entries"]),
        ("[cost]\nu_max = -1.0\n", ["[cost] u_max must be > 0 N", "-1.0"]),
        ("[road]\namplitude = 0.1\n", ["[road] needs a 'kind'"]),
        ("[road]\nkind = 'bump'\nheight = 0.1\n", ["[road]", "'height'"]),
        ("[vehicle]\nsprung_mass = -1.0\n", ["[vehicle]", "sprung_mass"]),
        ("[vehicle]\nmass = 1.0\n", ["[vehicle]", "'mass'"]),
        ("[model]\nu_max = 0.0\n", ["[model]", "u_max"]),
        ("[model]\nlag = 0.1\n", ["[model]", "'lag'"]),
        ("[cost]\nx_max = [1.0]\n", ["[cost] x_max", "got 1 entries"]),
        ("[controllers.pid]\nkp = 1\n", ["[controllers.pid]", "unknown controller"]),
        ("[controllers.lqr]\nx_maxx = 1\n", ["[controllers.lqr]", "'x_maxx'"]),
        ("speed = [", ["not valid TOML"]),
    ],
)
def test_malformed_scenarios_name_file_and_key(tmp_path, text, needles):
    path = tmp_path / "bad.toml"
    if "[road]" not in text and "not valid TOML" not in needles:
        text += "\n[road]\nkind = 'flat'\n"  # a road is required; the fault is elsewhere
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


@pytest.mark.slow  # a subprocess (package import)
def test_cli_lists_scenarios():
    proc = subprocess.run([sys.executable, "-m", "halfcar_mj", "scenarios"], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0 and proc.stderr == ""
    names = [line.split()[0] for line in proc.stdout.splitlines()]
    assert names == list(shipped_scenarios())


def test_cost_bounds_expand_per_block_and_match_the_seed():
    seed = load_scenario("seed")
    assert seed.x_max == (0.05, 0.05, 0.01, 0.01, 0.1, 0.1, 1.0, 1.0)
    assert seed.u_max == (3000.0, 3000.0)
    blocks = parse_scenario({"road": FLAT,
                             "cost": {"x_max": [0.05, 0.01, 0.1, 1.0], "u_max": 3000.0}})
    assert blocks.x_max == seed.x_max and blocks.u_max == seed.u_max
    Q, R = blocks.weights()
    Qs, Rs = seed.weights()
    np.testing.assert_array_equal(Q, Qs)
    np.testing.assert_array_equal(R, Rs)
    np.testing.assert_allclose(np.diag(Q), 1.0 / np.array(seed.x_max) ** 2)
    # the defaults are the same bounds
    plain = parse_scenario({"road": FLAT})
    assert plain.x_max == seed.x_max and plain.vehicle_name == "pitch"
    assert plain.x0 == (0.0,) * 8


def test_numpy_scalars_accepted_in_a_mapping():
    sc = parse_scenario({"road": FLAT, "speed": np.float32(4.0), "duration": np.int64(3),
                         "x0": np.zeros(8), "model": {"u_max": np.float64(2000.0)},
                         "cost": {"u_max": [np.float32(1000.0), 2000]}})
    assert sc.speed == 4.0 and isinstance(sc.speed, float) and sc.duration == 3.0
    assert sc.model.forces(2) == (2000.0, 2000.0) and sc.u_max == (1000.0, 2000.0)


def test_huge_duration_is_refused_before_allocation():
    import tracemalloc

    tracemalloc.start()
    try:
        with pytest.raises(ScenarioError, match=r"above the limit 2\.5e\+08"):
            parse_scenario({"duration": 1e6}, source="big.toml")
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 5e6  # bytes
    # the limit is what it says: just below it passes the size check (then the road one)
    with pytest.raises(ScenarioError, match=r"the road covers"):
        parse_scenario({"road": FLAT, "duration": MAX_RUN_VALUES / 46 * 1e-3 * 0.999})


def test_scenario_keeps_public_attributes():
    sc = load_scenario("seed")
    for attr in ("vehicle", "model", "x0", "speed", "duration", "s_start", "control_dt",
                 "controller_options", "description", "name", "vehicle_name"):
        assert hasattr(sc, attr)
    d = sc.to_dict()
    # The pitch car's table has no "type" (its form from before the vehicle family:
    # stored sweep runs are keyed by a hash of this dict); the others name theirs.
    assert "type" not in d["vehicle"] and d["vehicle"]["sprung_mass"] == 1300.0
    assert load_scenario("seed-roll").to_dict()["vehicle"]["type"] == "roll"
    assert isinstance(Scenario(name="x").vehicle_name, str)


@pytest.mark.parametrize("vehicle", ["quarter", "pitch", "roll", "full"])
def test_vehicle_by_name_or_table(vehicle):
    from halfcar_mj.params import params_class

    by_name = parse_scenario({"vehicle": vehicle, "road": FLAT})
    by_table = parse_scenario({"vehicle": {"type": vehicle}, "road": FLAT})
    assert by_name.vehicle == by_table.vehicle == params_class(vehicle)()
    assert by_name.vehicle_name == vehicle and len(by_name.x0) == N_STATES[vehicle]
    n = N_STATES[vehicle]
    with pytest.raises(ScenarioError, match=rf"x0 must be {n} numbers for the {vehicle} car"):
        parse_scenario({"vehicle": vehicle, "road": FLAT, "x0": [0.0] * (n + 1)})
    n_c = N_CORNERS[vehicle]
    sc = parse_scenario({"vehicle": vehicle, "road": FLAT,
                         "cost": {"x_max": [0.05, 0.01, 0.1, 1.0]}})
    assert len(sc.x_max) == 4 * n_c and len(sc.u_max) == n_c
    assert sc.x_max[:n_c] == (0.05,) * n_c and sc.x_max[-n_c:] == (1.0,) * n_c


def test_field_of_another_vehicle_is_refused():
    with pytest.raises(ScenarioError, match=r"\[vehicle\].*'pitch_inertia'"):
        parse_scenario({"vehicle": {"type": "roll", "pitch_inertia": 2000.0}, "road": FLAT},
                       source="r.toml")
    sc = parse_scenario({"vehicle": {"type": "roll", "sprung_mass": 900.0}, "road": FLAT})
    assert sc.vehicle.sprung_mass == 900.0


def test_two_track_vehicle_gets_its_track_width_on_iso_roads():
    sc = parse_scenario({"vehicle": {"type": "roll", "track_width": 1.7},
                         "road": {"kind": "iso8608", "road_class": "C", "seed": 1,
                                  "length": 100.0}, "duration": 2.0})
    assert sc.road_spec["track_width"] == 1.7 and sc.road().is_two_track
    # a right-side bump reaches the roll car's right wheel
    right = parse_scenario({"vehicle": "roll", "road": {"kind": "bump", "side": "right"}})
    assert right.road().height(21.5, "right") == pytest.approx(0.1)
    # the quarter car drives on the left track
    with pytest.raises(ScenarioError, match="side = 'right' leaves the quarter car"):
        parse_scenario({"vehicle": "quarter", "road": {"kind": "bump", "side": "right"}})


@pytest.mark.parametrize("name", sorted(shipped_scenarios()))
def test_to_dict_parses_back_to_the_same_scenario(name):
    import json

    sc = load_scenario(name)
    data = json.loads(json.dumps(sc.to_dict()))  # as a sweep worker receives it
    data = {k: v for k, v in data.items() if v is not None and k != "source"}
    again = parse_scenario(data, source=sc.source)
    assert again == sc
