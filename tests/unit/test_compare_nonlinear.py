"""compare on a nonlinear plant: the linear twin, the change table, the report and the JSON."""

from __future__ import annotations

import dataclasses
import json
import math
import tomllib

import numpy as np
import pytest

import halfcar_mj  # noqa: F401  (chooses the GL backend before mujoco is imported)
from halfcar_mj import render
from halfcar_mj.compare import compare
from halfcar_mj.compare.plant import (
    MODEL_BASED,
    PLANT_FIGURE,
    change,
    linear_plant,
    nonlinear_features,
)
from halfcar_mj.errors import ParameterError
from halfcar_mj.render import VideoOptions
from halfcar_mj.render.compositor import CHART_SHARE
from halfcar_mj.scenario import load_scenario, parse_scenario
from halfcar_mj.simulate import simulate
from halfcar_mj.suspension import Stop, Suspension
from tests.cli._run import read_video

#: A quarter car over a 5 cm bump with an asymmetric damper and stops that the bump drives.
QUARTER = {
    "name": "quarter-stops", "speed": 10.0, "duration": 1.5, "s_start": 5.0,
    "vehicle": {"type": "quarter"},
    "road": {"kind": "bump", "amplitude": 0.05, "bump_length": 2.5, "start": 10.0,
             "length": 40.0},
    "model": {"suspension": {
        "damper": {"rebound": [[0.2, 300.0], [1.0, 700.0]], "bump": [[0.2, 100.0], [1.0, 250.0]]},
        "bump_stop": {"clearance": 0.01, "stiffness": 2e5, "damping": 300.0},
        "rebound_stop": {"clearance": 0.01, "stiffness": 2e5}}},
    "cost": {"x_max": [0.05, 0.01, 0.1, 1.0], "u_max": 3000.0},
}


@pytest.fixture(scope="module")
def quarter():
    return parse_scenario(QUARTER, source="quarter-stops")


#: A short, small video (as the render tests keep theirs).
VIDEO = VideoOptions(width=160, height=120, fps=5, seconds=0.6, quiet=True)


@pytest.fixture(scope="module")
def report(tmp_path_factory, quarter):
    """compare on the nonlinear scenario, with its report folder and video."""
    out = tmp_path_factory.mktemp("report")
    return compare(quarter, ["passive", "lqr"], out=out, video=VIDEO), out


@pytest.fixture(scope="module")
def both(report, quarter):
    """(compare on the nonlinear scenario, plain compare on its linear plant)."""
    return report[0], compare(linear_plant(quarter), ["passive", "lqr"])


def test_linear_column_equals_a_plain_compare_of_the_linear_scenario(both):
    nl, plain = both
    assert nl.nonlinear and not plain.nonlinear and plain.plant_change == {}
    assert nl.linear_metrics == plain.metrics
    assert nl.linear_extra.keys() == plain.extra.keys()
    for label in plain.metrics:
        np.testing.assert_array_equal(nl.linear_results[label].x, plain.results[label].x)
        for key, value in plain.metrics[label].items():
            cell = nl.plant_change[label][key]
            assert cell["linear"] == value or (math.isnan(value) and math.isnan(cell["linear"]))
            assert cell["nonlinear"] == nl.metrics[label][key] or math.isnan(cell["nonlinear"])


def test_the_stops_change_the_numbers(both):
    nl, _ = both
    for label in ("passive", "lqr"):
        travel = nl.plant_change[label]["peak_travel"]
        # the linear car passes the 1 cm clearance; the stops hold it back
        assert travel["linear"] > 0.012
        assert travel["nonlinear"] < travel["linear"]
        assert travel["change"] == pytest.approx(travel["nonlinear"] - travel["linear"])
        assert travel["relative"] == pytest.approx(travel["change"] / travel["linear"])
        assert nl.plant_change[label]["J"]["change"] != 0.0
    assert nl.metrics["passive"] != nl.linear_metrics["passive"]


def test_change_relative_only_where_the_linear_value_is_not_about_zero():
    assert change(2.0, 3.0, "m") == {"linear": 2.0, "nonlinear": 3.0, "change": 1.0,
                                     "relative": 0.5}
    assert change(-2.0, -3.0)["relative"] == -0.5  # relative to |linear|
    zero = change(0.0, 0.25, "N")
    assert zero["relative"] is None and zero["change"] == 0.25
    assert change(1e-7, 2e-7, "m")["relative"] is None  # below the 1e-6 m noise floor
    assert change(1e-9, 5.0, "s")["relative"] is None  # 1e-6 of the nonlinear value
    unsettled = change(math.inf, 1.0, "s")
    assert unsettled["change"] is None and unsettled["relative"] is None


@dataclasses.dataclass(frozen=True)
class _TireModel:
    """A model options stand-in with the contact tire's ``tire`` field."""

    suspension: object = None
    tire: str = "contact"

    @property
    def linear_suspension(self) -> bool:
        return self.suspension is None


def test_nonlinear_features_and_linear_plant(quarter):
    assert nonlinear_features(quarter.model) == (
        "suspension elements: damper, bump_stop, rebound_stop",)
    lin = linear_plant(quarter)
    assert lin.model.suspension is None and lin.model.linear_suspension
    assert nonlinear_features(lin.model) == ()
    assert dataclasses.replace(lin, model=quarter.model) == quarter  # nothing else changed
    # the contact tire counts as nonlinear, and the linear plant has the point tire
    tire = dataclasses.replace(quarter, model=_TireModel())
    assert nonlinear_features(tire.model) == ("tire = 'contact'",)
    assert linear_plant(tire).model.tire == "point"
    stops = _TireModel(suspension=Suspension(bump_stop=Stop(0.01, 1e5)), tire="point")
    assert nonlinear_features(stops) == ("suspension elements: bump_stop",)


def test_a_linear_scenario_has_no_plant_change(tmp_path):
    data = compare("quarter-bump", ["passive"], out=tmp_path)
    assert data.nonlinear == () and data.linear_results == {}
    doc = json.loads((tmp_path / "metrics.json").read_text())
    assert doc["plant_change"] is None
    assert not (tmp_path / PLANT_FIGURE).exists()
    assert "Linear and nonlinear plant" not in (tmp_path / "report.md").read_text()


def test_report_json_and_files_of_a_nonlinear_scenario(report):
    data, tmp_path = report
    report = (tmp_path / "report.md").read_text()
    assert "## Linear and nonlinear plant" in report
    assert "LQR, H∞, MPC and preview are designed on the linearisation at equilibrium" in report
    assert f"![linear and nonlinear plant]({PLANT_FIGURE})" in report
    cell = data.plant_change["lqr"]["peak_travel"]
    assert f"{cell['linear']:.4g} → {cell['nonlinear']:.4g} ({100 * cell['relative']:+.1f} %)" \
        in report
    assert (tmp_path / PLANT_FIGURE).stat().st_size > 10_000
    for label in ("passive", "lqr"):
        lin = np.loadtxt(tmp_path / f"{label}-linear.csv", delimiter=",", skiprows=1)
        np.testing.assert_allclose(lin[:, 1], data.linear_results[label].x[:, 0], rtol=1e-9,
                                   atol=1e-12)
    doc = json.loads((tmp_path / "metrics.json").read_text())
    pc = doc["plant_change"]
    assert pc["nonlinear"] == list(data.nonlinear) and pc["model_based"] == list(MODEL_BASED)
    assert pc["runs"]["lqr"]["peak_travel"]["change"] == pytest.approx(cell["change"])
    assert pc["linear_runs"]["passive"]["metrics"]["J"] == pytest.approx(
        data.linear_metrics["passive"]["J"])
    assert set(doc["files"]) >= {PLANT_FIGURE, "passive-linear.csv", "lqr-linear.csv"}
    assert "nonlinear plant" in report  # the assumptions row


def test_the_video_is_an_mp4_with_the_linear_runs_in_its_charts(report):
    data, out = report
    meta, video = read_video(out / "compare.mp4")
    assert "h264" in meta["codec"] and video.shape == (3, 120, 160, 3)
    runs = [data.results["passive"]]
    ref = [data.linear_results["passive"]]
    size = {"width": 320, "height": 240, "fps": 5, "seconds": 0.6, "quiet": True}
    plain = render.compare_frames(runs, **size)
    both = render.compare_frames(runs, reference=ref, **size)
    diff = np.abs(both.astype(int) - plain.astype(int)).sum(axis=(0, 3))
    rows = np.flatnonzero(diff.sum(axis=1))
    assert rows.size > 0  # the faint linear traces and the title
    chart_top = 240 - int(240 * CHART_SHARE["below"]) // 2 * 2  # the chart panel, below
    assert rows.min() >= chart_top  # only the charts changed, not the 3D view
    with pytest.raises(ParameterError, match=r"reference must give one run per result \(1\), "
                                             r"got 2"):
        render.compare_frames(runs, reference=ref * 2, **size)


@pytest.mark.slow  # 7 controllers x 2 s of the pitch car in the Python loop, with designs
def test_every_controller_runs_on_seed_nonlinear():
    sc = load_scenario("seed-nonlinear")
    for name in ("passive", "fuzzy", "lqr", "skyhook", "hinf", "mpc", "preview",
                 "groundhook", "hybrid", "semi_active"):
        r = simulate(name, sc, duration=1.0)
        assert np.all(np.isfinite(r.x)), name
        assert r.travel.max() > 0.0, name


QUARTER_TOML = """
name = "quarter-stops"
speed = 10.0
duration = 1.5
s_start = 5.0
[vehicle]
type = "quarter"
[road]
kind = "bump"
amplitude = 0.05
bump_length = 2.5
start = 10.0
length = 40.0
[model.suspension]
damper = { rebound = [[0.2, 300.0], [1.0, 700.0]], bump = [[0.2, 100.0], [1.0, 250.0]] }
bump_stop = { clearance = 0.01, stiffness = 2e5, damping = 300.0 }
rebound_stop = { clearance = 0.01, stiffness = 2e5 }
[cost]
x_max = [0.05, 0.01, 0.1, 1.0]
u_max = 3000.0
"""


def test_the_cli_prints_j_on_both_plants(tmp_path, capsys, report):
    from halfcar_mj.cli import main

    path = tmp_path / "quarter-stops.toml"
    path.write_text(QUARTER_TOML)
    assert parse_scenario(tomllib.loads(QUARTER_TOML), source=str(path)) == \
        dataclasses.replace(report[0].scenario, source=str(path))
    assert main(["compare", "--scenario", str(path), "--controllers", "passive", "--out",
                 str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    assert "nonlinear plant (suspension elements: damper, bump_stop, rebound_stop)" in out
    c = report[0].plant_change["passive"]["J"]
    line = next(x for x in out.splitlines() if x.startswith("passive "))
    assert line.split() == ["passive", f"{c['nonlinear']:.5g}", f"{c['linear']:.5g}",
                            f"{100 * c['relative']:+.1f}", "%"]


def test_the_seed_claims_say_why_they_are_not_judged_on_seed_nonlinear():
    from halfcar_mj.compare.claims import applicability

    why = applicability(load_scenario("seed-nonlinear"))
    assert why == ("scenario 'seed-nonlinear' has more road events than the bump (road kind "
                   "'sum'); the seed's claims concern an initial error followed by a bump")
    assert applicability(load_scenario("seed")) == ""
