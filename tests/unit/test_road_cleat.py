"""The cleat road kind and the sum of roads (one road holding several events)."""

import json
import tomllib

import numpy as np
import pytest

from halfcar_mj import road
from halfcar_mj.errors import ParameterError
from halfcar_mj.scenario import parse_scenario


def test_cleat_is_a_block_with_one_cell_edges() -> None:
    c = road.cleat(height=0.05, cleat_length=0.1, start=10.0, length=20.0, ds=0.01)
    s = c.s
    top = (s > 10.0 + 0.005) & (s < 10.1 - 0.005)
    assert np.count_nonzero(top) == 9
    np.testing.assert_allclose(c.z[top], 0.05, rtol=1e-9)
    assert np.all(c.z[~top] == 0.0)
    assert c.name == "cleat" and c.info["kind"] == "cleat"
    # The linear interpolation is 0 at the block's ends and full height one cell in.
    assert c.height(10.0) == pytest.approx(0.0, abs=1e-12)
    assert c.height(10.01) == pytest.approx(0.05)
    assert c.height(10.005) == pytest.approx(0.025)
    assert c.height(10.1) == pytest.approx(0.0, abs=1e-12)


def test_cleat_edge_length_and_defaults() -> None:
    c = road.cleat(start=10.0, length=20.0, edge_length=0.03)
    assert c.info["ds"] == road.CLEAT_DS == 0.01
    assert c.height(10.015) == pytest.approx(0.025)
    assert c.height(10.05) == pytest.approx(0.05)
    # the area under it is height * (cleat_length - edge_length)
    area = float(np.sum(c.z) * c.ds)
    assert area == pytest.approx(0.05 * (0.1 - 0.03), rel=1e-9)


def test_cleat_round_trips_through_make_and_json() -> None:
    c = road.make("cleat", height=0.04, cleat_length=0.2, start=5.0, length=10.0)
    assert road.make(**json.loads(json.dumps(c.info))) == c
    assert road.road_options("cleat")[:4] == ("height", "cleat_length", "start", "edge_length")


@pytest.mark.parametrize(
    ("options", "pattern"),
    [
        ({"ds": 0.03}, r"ds = 0.03 m under-samples the cleat length .* use ds <= 0.02 m"),
        ({"edge_length": 0.06}, r"edge_length must be between ds = 0.01 m and cleat_length / 2"),
        ({"edge_length": 0.005}, r"edge_length must be between ds .* got 0.005"),
        ({"height": -0.01}, r"height"),
        ({"cleat_length": 0.0}, r"cleat_length"),
        ({"start": 99.95}, r"the cleat must lie inside the road"),
    ],
)
def test_cleat_bad_options_are_refused_naming_the_field(options, pattern) -> None:
    with pytest.raises(ParameterError, match=pattern):
        road.cleat(**options)


def test_cleat_at_the_coarsest_allowed_grid() -> None:
    c = road.cleat(cleat_length=0.1, start=10.0, length=20.0, ds=0.02)
    assert np.count_nonzero(c.z) == 4 and c.z.max() == pytest.approx(0.05)


def _bump_and_cleat(**extra):
    parts = [{"kind": "bump", "amplitude": 0.1, "bump_length": 3.0, "start": 30.0},
             {"kind": "cleat", "height": 0.05, "cleat_length": 0.1, "start": 50.0, **extra}]
    return road.make("sum", parts=parts, length=100.0, ds=0.02)


def test_sum_adds_the_parts_on_one_grid() -> None:
    total = _bump_and_cleat()
    bump = road.speed_bump(amplitude=0.1, bump_length=3.0, start=30.0, length=100.0, ds=0.02)
    cl = road.cleat(height=0.05, cleat_length=0.1, start=50.0, length=100.0, ds=0.02)
    np.testing.assert_array_equal(total.z, bump.z + cl.z)
    assert total.name == "bump+cleat" and not total.is_two_track
    assert total.z.max() == pytest.approx(0.1)
    assert total.height(50.04) == pytest.approx(0.05)
    assert road.make(**json.loads(json.dumps(total.info))) == total


def test_sum_is_two_track_when_a_part_is() -> None:
    total = road.road_sum([{"kind": "bump", "side": "left", "start": 10.0},
                           {"kind": "cleat", "start": 20.0}], length=30.0)
    assert total.is_two_track
    assert total.height(11.5, "right") == 0.0 and total.height(11.5, "left") > 0.09
    assert total.height(20.05, "right") == pytest.approx(0.05)


@pytest.mark.parametrize(
    ("parts", "pattern"),
    [
        ([], r"parts must be a list of at least one road table, got \[\]"),
        ([3], r"parts\[0\] must be a table"),
        ([{"height": 0.1}], r"parts\[0\] needs a 'kind'"),
        ([{"kind": "crg"}], r"parts\[0\].kind must be one of .*got 'crg'"),
        ([{"kind": "sum", "parts": []}], r"parts\[0\].kind must be one of"),
        ([{"kind": "cleat", "ds": 0.01}], r"parts\[0\].ds must not be set, got 0.01"),
        ([{"kind": "bump"}, {"kind": "cleat", "start": 200.0}],
         r"parts\[1\] \(cleat\): the cleat must lie inside the road"),
        ([{"kind": "cleat", "hieght": 0.1}], r"parts\[0\] \(cleat\): unknown option 'hieght'"),
    ],
)
def test_sum_bad_parts_are_refused_naming_the_part(parts, pattern) -> None:
    with pytest.raises(ParameterError, match=pattern):
        road.road_sum(parts)


def test_cleat_and_sum_from_a_scenario_table() -> None:
    text = """
speed = 5.0
duration = 2.0
[road]
kind = "sum"
length = 40.0
parts = [
    { kind = "bump", amplitude = 0.1, bump_length = 3.0, start = 10.0 },
    { kind = "cleat", start = 14.0 },
]
"""
    sc = parse_scenario(tomllib.loads(text), source="sum.toml")
    profile = sc.road()
    assert profile.info["kind"] == "sum" and profile.height(14.05) == pytest.approx(0.05)
    sc2 = parse_scenario({"speed": 5.0, "duration": 2.0,
                          "road": {"kind": "cleat", "start": 10.0, "length": 30.0}},
                         source="cleat.toml")
    assert sc2.road().info["kind"] == "cleat"


def test_a_quarter_car_runs_over_a_cleat_from_a_scenario() -> None:
    from halfcar_mj.simulate import simulate

    sc = parse_scenario({"vehicle": "quarter", "speed": 5.0, "duration": 0.5, "s_start": 9.0,
                         "x0": [0.0, 0.0, 0.0, 0.0],
                         "road": {"kind": "cleat", "start": 10.0, "length": 20.0}},
                        source="cleat.toml")
    r = simulate("passive", sc)
    # the wheel meets the cleat at t = (10 - 9) / 5 = 0.2 s and is on it for 20 ms
    assert r.road.max() == pytest.approx(0.05, rel=1e-6)
    on = r.t[r.road[:, 0] > 0.025]
    assert on.min() == pytest.approx(0.201, abs=0.002) and on.max() - on.min() < 0.02
    assert r.tire_load.max() > 1.2 * r.tire_load[0, 0]  # the hit loads the tire
