"""No silent defaults: a scenario must name its road, and its wheels must meet the road's event.

Issue 18, item 3: on 079d28b a 0-byte file, a file without ``[road]`` and
``speed = 0`` before a bump all ran with rc 0 and reports about nothing.
"""

import math
import subprocess
import sys

import numpy as np
import pytest

from halfcar_mj import ScenarioError
from halfcar_mj.params import params_class
from halfcar_mj.scenario import (
    first_event,
    load_scenario,
    map_initial_state,
    parse_scenario,
    shipped_scenarios,
    with_vehicle,
)

BUMP_30M = "speed = {speed}\nduration = 12.0\n[road]\nkind = 'bump'\nstart = 36.0\nlength = 100.0\n"


def _refused(tmp_path, text: str) -> str:
    path = tmp_path / "s.toml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as exc:
        load_scenario(str(path))
    msg = str(exc.value)
    assert "\n" not in msg and str(path) in msg
    return msg


def test_an_empty_file_is_refused(tmp_path):
    msg = _refused(tmp_path, "")
    assert "empty" in msg and 'kind = "flat"' in msg


def test_a_scenario_without_a_road_is_refused(tmp_path):
    msg = _refused(tmp_path, "speed = 5.0\nduration = 2.0\n")
    assert "[road] is missing" in msg and 'kind = "flat"' in msg


def test_a_flat_road_only_by_its_kind(tmp_path):
    path = tmp_path / "flat.toml"
    path.write_text("duration = 2.0\nx0 = [0.05, 0.05, 0, 0, 0, 0, 0, 0]\n[road]\nkind = 'flat'\n")
    sc = load_scenario(str(path))
    assert sc.road_spec == {"kind": "flat"}
    assert math.isinf(first_event(sc).distance)  # flat: no event, and none asked for


def test_a_car_at_rest_before_a_bump_is_refused(tmp_path):
    # CG at 5 m, front wheel at 6 m, bump at 36 m: 30 m ahead.
    msg = _refused(tmp_path, BUMP_30M.format(speed=0.0))
    assert "speed = 0 m/s" in msg and "30 m ahead" in msg and "set speed > 0" in msg


def test_a_bump_beyond_the_run_is_refused_with_the_time_it_needs(tmp_path):
    msg = _refused(tmp_path, BUMP_30M.format(speed=2.0).replace("12.0", "10.0"))
    # 30 m at 2 m/s is 15 s; the run lasts 10 s
    assert "t = 15 s" in msg and "duration = 10 s" in msg and "use duration > 15 s" in msg
    ok = tmp_path / "ok.toml"
    ok.write_text(BUMP_30M.format(speed=2.0).replace("12.0", "15.5"))
    assert first_event(load_scenario(str(ok))).time == pytest.approx(15.0, abs=0.02)


def test_a_road_that_never_changes_ahead_is_refused(tmp_path):
    # The bump lies behind the car: nothing ahead of the wheels changes height.
    msg = _refused(tmp_path, "s_start = 30.0\nduration = 2.0\n[road]\nkind = 'bump'\n"
                             "start = 2.0\nlength = 100.0\n")
    assert "never changes height ahead of the wheels" in msg


@pytest.mark.parametrize("name", sorted(shipped_scenarios()))
def test_every_shipped_scenario_meets_its_event_within_the_run(name):
    sc = load_scenario(name)
    ev = first_event(sc)
    assert 0.0 <= ev.time < sc.duration


def test_first_event_matches_the_files_comments():
    # seed.toml: "the front wheel meets it at t = (30 - 6)/5 = 4.8 s"; pothole: 1.4 s
    assert first_event(load_scenario("seed")).time == pytest.approx(4.8, abs=0.005)
    assert first_event(load_scenario("seed")).corner == "front"
    assert first_event(load_scenario("pothole")).time == pytest.approx(1.4, abs=0.005)
    assert first_event(load_scenario("seed-roll")).corner == "left"


@pytest.mark.slow  # a subprocess (package import)
def test_the_refusal_is_one_line_on_the_cli(tmp_path):
    path = tmp_path / "empty.toml"
    path.write_text("")
    proc = subprocess.run([sys.executable, "-m", "halfcar_mj", "compare", "--scenario",
                           str(path), "--out", str(tmp_path / "out")],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and "empty" in proc.stderr
    assert not (tmp_path / "out").exists()


# ------------------------------------------------------- initial state on another vehicle

SEED_X0 = (0.05, 0.05, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)  # body 5 cm up, level, at rest


@pytest.mark.parametrize("vehicle, expected", [
    ("quarter", [0.05, 0.0, 0.0, 0.0]),
    ("pitch", list(SEED_X0)),
    ("roll", list(SEED_X0)),
    ("full", [0.05] + [0.0] * 13),
])
def test_the_seed_body_offset_maps_by_meaning(vehicle, expected):
    x, note = map_initial_state(SEED_X0, params_class("pitch")(), params_class(vehicle)())
    np.testing.assert_allclose(x, expected, atol=1e-15)
    assert "body z 0.05 m" in note


def test_a_pitch_angle_the_target_lacks_is_named_as_dropped():
    from halfcar_mj.vehicles import layout

    pitch = params_class("pitch")()
    P, _ = layout(pitch).state_maps()
    q = np.array([0.02, 0.01, 0.0, 0.0])  # 2 cm bounce, 10 mrad pitch, wheels at rest
    x0 = np.concatenate([P @ q, np.zeros(4)])
    x, note = map_initial_state(x0, pitch, params_class("quarter")())
    np.testing.assert_allclose(x, [0.02, 0.0, 0.0, 0.0], atol=1e-15)
    assert "pitch 0.01 rad" in note and "dropped" in note
    # the full car has a pitch: it keeps it, and the corners follow it
    full = params_class("full")()
    y, note_full = map_initial_state(x0, pitch, full)
    assert y[:3] == pytest.approx((0.02, 0.01, 0.0)) and "dropped" not in note_full


def test_wheel_displacements_are_carried_per_side():
    full = params_class("full")()
    x0 = np.zeros(14)
    x0[3:7] = (0.01, 0.01, -0.02, -0.02)  # front wheels up, rear down
    x, note = map_initial_state(x0, full, params_class("pitch")())
    # pitch state x3, x4 are the tire deflections z_u - z_r (road at 0)
    assert x[2] == pytest.approx(0.01) and x[3] == pytest.approx(-0.02)
    assert "averaged" not in note
    back, _ = map_initial_state(x, params_class("pitch")(), full)
    np.testing.assert_allclose(back, x0, atol=1e-15)


def test_with_vehicle_states_the_mapping_in_notes():
    sc = with_vehicle("seed", "quarter")
    assert sc.x0 == (0.05, 0.0, 0.0, 0.0) and sc.vehicle_name == "quarter"
    assert len(sc.notes) == 1 and "from the pitch car to the quarter car" in sc.notes[0]
    assert load_scenario("seed").notes == ()


def test_map_initial_state_checks_the_length():
    from halfcar_mj.errors import ParameterError

    with pytest.raises(ParameterError, match="x0 must be 8 numbers for the pitch car, got 4"):
        map_initial_state([0.0] * 4, params_class("pitch")(), params_class("full")())


def test_parse_scenario_needs_a_road_in_a_mapping_too():
    with pytest.raises(ScenarioError, match=r"<dict>: the scenario is empty"):
        parse_scenario({})
    with pytest.raises(ScenarioError, match=r"\[road\] is missing"):
        parse_scenario({"speed": 3.0})
