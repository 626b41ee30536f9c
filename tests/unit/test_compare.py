"""halfcar_mj.compare: when claims are judged, noise floors, record-only settling, the folder."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from halfcar_mj import _figure, _table, metrics
from halfcar_mj.compare import claims as C
from halfcar_mj.compare import compare, extra, plots, previous_files, run, write
from halfcar_mj.errors import HalfcarError, ParameterError
from halfcar_mj.scenario import load_scenario

PNGS = ("road.png", "bounce_pitch.png", "forces.png", "cost.png")

FLAT_TOML = """\
name = "flat-rest"
description = "at rest on a flat road: nothing excites the car"
speed = 5.0
duration = 1.0
x0 = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]

[road]
kind = "flat"
"""

# The seed's events in small: an initial error in a velocity only (no force at
# t = 0 from a displacement-and-velocity LQR is not guaranteed, but the initial
# forces are tiny), then a bump.
TINY_TOML = """\
name = "tiny"
speed = 5.0
duration = 3.0
x0 = [0.0, 0.0, 0.0, 0.0, 1e-12, 1e-12, 0.0, 0.0]

[road]
kind = "bump"
amplitude = 0.1
bump_length = 3.0
start = 10.0
length = 40.0
"""


@pytest.fixture
def flat(tmp_path) -> str:
    path = tmp_path / "flat.toml"
    path.write_text(FLAT_TOML)
    return str(path)


# ---------------------------------------------------------------- shared formatters


def test_table_escapes_bars_and_formats_numbers():
    lines = _table.table(["a", "b"], [["|u|", 1234567.0], [None, -0.0], [math.inf, 1e-20]])
    assert lines[0] == "| a | b |" and lines[1] == "|---|---|"
    assert lines[2] == "| \\|u\\| | 1.235e+06 |"
    assert lines[3] == "| - | 0 |"
    assert lines[4] == "| inf | 1e-20 |"
    with pytest.raises(ValueError, match="3 cells"):
        _table.table(["a", "b"], [[1, 2, 3]])


def test_log_limits_show_every_positive_value():
    lo, hi = _figure.log_limits([np.array([3e-13, 2.0, 0.0, np.nan]), np.array([40.0])])
    assert lo <= 3e-13 and hi >= 40.0 and lo == 1e-13 and hi == 100.0
    lo, _ = _figure.log_limits([np.array([1e-40, 1.0])])  # noise far below: capped
    assert lo == pytest.approx(10.0 ** (1 - 24))
    assert _figure.log_limits([np.zeros(3)]) is None


# ---------------------------------------------------------------- when claims apply


@pytest.mark.parametrize("name,applies", [("seed", True), ("iso-c", False),
                                          ("pothole", False), ("chirp", False)])
def test_claims_apply_only_to_scenarios_with_the_seed_events(name, applies):
    why = C.applicability(load_scenario(name))
    assert (why == "") is applies
    if not applies:
        assert "no initial error" in why and "no bump" in why and name in why


@pytest.mark.slow
@pytest.mark.parametrize("name", ["iso-c", "pothole"])
def test_no_claims_table_without_the_seed_events(name, tmp_path):
    # On 71cd6a2 iso-c judged C8 "holds" from 1.1e-20 N vs 1.3e-5 N, pothole
    # C8 from forces of ~1e-12 N.
    data = compare(name, controllers=("passive", "fuzzy", "lqr"), out=tmp_path)
    assert data.claims == () and data.claims_tuned == ()
    assert "no initial error" in data.claims_note
    md = (tmp_path / "report.md").read_text()
    assert "Not judged:" in md and "| C1 |" not in md and "holds" not in md
    doc = json.loads((tmp_path / "metrics.json").read_text())
    assert doc["claims"] == [] and doc["claims_note"] == data.claims_note


def test_claims_need_passive_fuzzy_and_lqr():
    data = compare("seed", controllers=("passive", "lqr"))
    assert data.claims == () and "passive, fuzzy and LQR" in data.claims_note


def _runs(lqr_u: float, fuzzy_u: float, J=(30.0, 10.0, 5.0)) -> dict:
    def one(j, u, z):
        return {"metrics": {"J": j, "rms_z_c": z, "rms_phi": 1e-3},
                "extra": {"peak_z_c_after": 0.05, "peak_phi_after": 0.01, "u_abs_t0": u,
                          "u_abs_max_initial": u, "t_event": 4.8,
                          "settling_time_z_c_after": math.inf}}
    return {"passive": one(J[0], 0.0, 0.02), "fuzzy": one(J[1], fuzzy_u, 0.01),
            "lqr": one(J[2], lqr_u, 0.008)}


def test_force_claims_below_the_noise_floor_are_not_judged():
    # The iso-c numbers of 71cd6a2: 1.1e-20 N against 1.3e-5 N gave "holds".
    rows = {c.id: c for c in C.seed_claims(_runs(1.1e-20, 1.3e-5), duration=12.0)}
    for cid in ("C8", "C9"):
        assert rows[cid].verdict == "n/a (below noise floor 0.001 N)"
        assert not rows[cid].evaluated
    assert rows["C1"].verdict == "holds" and rows["C6"].evaluated
    rows = {c.id: c for c in C.seed_claims(_runs(900.0, 1300.0), duration=12.0)}
    assert rows["C8"].verdict == "holds" and rows["C9"].verdict == "holds"  # 30.8 %


def test_cost_claims_below_the_noise_floor_are_not_judged():
    rows = C.seed_claims(_runs(900.0, 1300.0, J=(1e-29, 1e-30, 1e-31)), duration=12.0)
    for c in rows[:5]:
        assert c.verdict == "n/a (below noise floor 1e-12 cost units)", c.id


def test_settling_claim_needs_a_record_long_enough_to_judge():
    rows = C.seed_claims(_runs(900.0, 1300.0), duration=12.0)
    c10 = rows[-1]
    assert c10.id == "C10" and c10.verdict.startswith("n/a (record ends")
    assert "not settled in the record" in c10.ours
    long = C.seed_claims(_runs(900.0, 1300.0), duration=4.8 + 150.0)[-1]
    assert long.verdict == "does not hold"


def test_tiny_initial_error_with_a_bump_gives_noise_floor_verdicts(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(TINY_TOML)
    data = compare(str(path), controllers=("passive", "fuzzy", "lqr"))
    assert data.claims_note == ""
    rows = {c.id: c for c in data.claims}
    assert rows["C8"].verdict.startswith("n/a (below noise floor")
    assert rows["C1"].evaluated


# ---------------------------------------------------------------- settling from the record


def test_pothole_settling_comes_from_the_record_only():
    # 71cd6a2 reported 4.30 s for the passive car from a hidden 150 s run; the 5 s
    # record (pothole at 1.4 s) never shows it settled.
    data = compare("pothole", controllers=("passive",))
    r, ex = data.results["passive"], data.extra["passive"]
    assert ex["settling_time_z_c_after"] == math.inf
    assert "settling_extended_duration" not in ex
    assert r.t[-1] == pytest.approx(load_scenario("pothole").duration, abs=2 * r.dt)


def test_a_zero_crossing_at_the_end_of_the_record_is_not_settled():
    t = np.arange(0.0, 3.0, 1e-3)
    y = 0.01 * np.exp(-0.1 * t) * np.cos(2 * np.pi * t + np.pi / 2 - 2 * np.pi * t[-1])
    y[-1] = 0.0  # the last sample sits inside the band
    assert math.isfinite(metrics.settling_time(t, y, atol=1e-6))
    z = np.zeros((t.size, 2))
    res = SimpleNamespace(t=t, dt=1e-3, road=z, x=np.zeros((t.size, 8)), u=z, z_c=y, phi=y)
    ex = extra.extra_metrics(res, np.eye(8), np.eye(2))
    assert ex["settling_time_z_c_after"] == math.inf
    # a signal that decays for good keeps its record-only settling time
    res.z_c = res.phi = 0.01 * np.exp(-5.0 * t)
    ex = extra.extra_metrics(res, np.eye(8), np.eye(2))
    assert ex["settling_time_z_c_after"] == pytest.approx(math.log(50) / 5.0, rel=1e-3)


# ---------------------------------------------------------------- the result object


def test_compare_returns_a_frozen_comparison(flat):
    data = compare(flat, controllers=("passive", "lqr"))
    assert isinstance(data, run.Comparison)
    with pytest.raises(dataclasses.FrozenInstanceError):
        data.claims = ()
    assert set(data.results) == {"passive", "lqr"} and data.files == {}
    assert data.seconds > 0 and data.Q.shape == (8, 8)


@pytest.mark.parametrize("bad,match", [(("passive", "pid"), "controllers must be one of"),
                                       ((), "at least one"), (("lqr", "lqr"), "repeat"),
                                       ((3,), "controller names")])
def test_bad_controllers_are_refused(bad, match):
    with pytest.raises(ParameterError, match=match):
        compare("seed", controllers=bad)


def test_tuned_must_be_a_boolean():
    with pytest.raises(ParameterError, match="tuned must be true or false"):
        compare("seed", controllers=("passive",), tuned="no")


# ---------------------------------------------------------------- cost plot


def test_cost_plot_is_dimensionless_and_shows_every_curve():
    # 71cd6a2 labelled x'Qx + u'Ru "(1/s)" and cut the log axis at 1e-6; the
    # LQR's integrand falls below 1e-11 before the end of the seed run.
    data = compare("seed", controllers=("passive", "lqr"))
    fig = plots.cost_figure(data.results, data.Q, data.R)
    ax = fig.axes[0]
    assert "dimensionless" in ax.get_ylabel() and "1/s" not in ax.get_ylabel()
    low, high = ax.get_ylim()
    for line in ax.get_lines():
        y = np.asarray(line.get_ydata(), dtype=float)
        y = y[np.isfinite(y)]
        assert low <= y.min() and y.max() <= high
    g = metrics.cost_integrand(data.results["lqr"].x, data.results["lqr"].u, data.Q, data.R)
    assert g.min() < 1e-6 and low <= g.min()


# ---------------------------------------------------------------- the folder


def _fake_video(monkeypatch, content=b"not really an mp4"):
    def fake(results, path, video):  # as run.render_video: the video and its poster
        Path(path).write_bytes(content)
        Path(path).with_name("poster.png").write_bytes(b"poster")
        return Path(path)

    monkeypatch.setattr(run, "render_video", fake)


def _own_files(controllers, video: bool) -> set[str]:
    names = {"metrics.json", "report.md", *PNGS, *(f"{c}.csv" for c in controllers)}
    return names | {"compare.mp4", "poster.png"} if video else names


@pytest.mark.slow
def test_compare_without_video_keeps_an_earlier_video(tmp_path, monkeypatch, flat):
    # 71cd6a2 deleted the earlier compare.mp4 when --video was not given.
    _fake_video(monkeypatch, b"earlier video")
    out = tmp_path / "rep"
    compare(flat, controllers=("passive",), out=out, video=SimpleNamespace())
    assert (out / "compare.mp4").read_bytes() == b"earlier video"
    data = compare(flat, controllers=("passive",), out=out)
    assert (out / "compare.mp4").read_bytes() == b"earlier video"
    assert "compare.mp4" not in data.files
    assert "compare.mp4` in this folder is from an earlier compare" in \
        (out / "report.md").read_text()
    _fake_video(monkeypatch, b"new video")
    data = compare(flat, controllers=("passive",), out=out, video=SimpleNamespace())
    assert (out / "compare.mp4").read_bytes() == b"new video" and "compare.mp4" in data.files


@pytest.mark.slow
def test_rerun_into_one_folder_leaves_only_its_own_files(tmp_path, monkeypatch, flat):
    _fake_video(monkeypatch)
    out = tmp_path / "rep"
    out.mkdir()
    user = {"notes.txt": "mine\n", "mine.csv": "a,b\n", ".hidden.csv": "x\n"}
    for name, text in user.items():
        (out / name).write_text(text)
    (out / "sub").mkdir()
    compare(flat, controllers=("passive", "skyhook"), out=out, video=SimpleNamespace())
    first = json.loads((out / "metrics.json").read_text())
    assert set(first["files"]) == _own_files(("passive", "skyhook"), video=True)
    data = compare(flat, controllers=("passive",), out=out)
    own = _own_files(("passive",), video=False)
    # The earlier video stays (no --video this time), with its poster.
    assert {p.name for p in out.iterdir()} == own | set(user) | {"sub", "compare.mp4",
                                                                  "poster.png"}
    assert set(data.files) == own
    assert set(json.loads((out / "metrics.json").read_text())["files"]) == own
    for name, text in user.items():  # never written by the tool: untouched
        assert (out / name).read_text() == text
    assert "skyhook" not in (out / "report.md").read_text()
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".part")]


@pytest.mark.slow
def test_rerun_over_a_report_without_files_list(tmp_path, monkeypatch, flat):
    _fake_video(monkeypatch)
    out = tmp_path / "rep"
    compare(flat, controllers=("passive", "skyhook"), out=out, video=SimpleNamespace())
    doc = json.loads((out / "metrics.json").read_text())
    del doc["files"]
    (out / "metrics.json").write_text(json.dumps(doc))
    (out / "other.csv").write_text("not ours\n")
    assert previous_files(out) == _own_files(("passive", "skyhook"), video=True)
    compare(flat, controllers=("passive",), out=out)
    # The earlier video is kept (no --video this time), and its poster with it.
    assert {p.name for p in out.iterdir()} == \
        _own_files(("passive",), False) | {"other.csv", "compare.mp4", "poster.png"}


def test_previous_files_never_points_outside_the_folder(tmp_path):
    out = tmp_path / "rep"
    out.mkdir()
    (out / "metrics.json").write_text(json.dumps({
        "runs": {}, "seed": {},
        "files": ["../outside.csv", "/etc/passwd", "sub/x.csv", ".x.csv", "notes.txt",
                  "a.csv", 3, None, "compare.mp4"],
    }))
    assert previous_files(out) == {"a.csv", "compare.mp4"}
    (out / "metrics.json").write_text(json.dumps({"files": ["a.csv"]}))  # not ours
    assert previous_files(out) == set()
    (out / "metrics.json").write_text("{broken")
    assert previous_files(out) == set()
    assert previous_files(tmp_path / "none") == set()


def test_failure_while_staging_leaves_the_previous_report(tmp_path, monkeypatch, flat):
    out = tmp_path / "rep"
    out.mkdir()
    (out / "report.md").write_text("old report\n")

    def boom(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(write, "write_plots", boom)
    with pytest.raises(HalfcarError, match="No space left"):
        compare(flat, controllers=("passive",), out=out)
    assert sorted(p.name for p in out.iterdir()) == ["report.md"]
    assert (out / "report.md").read_text() == "old report\n"
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".part")]


def test_flat_road_report_has_no_claims_and_settles_at_zero(tmp_path, flat):
    data = compare(flat, controllers=("passive", "fuzzy", "lqr"), out=tmp_path / "o")
    assert data.claims == () and "no initial error" in data.claims_note
    for label in ("passive", "fuzzy", "lqr"):
        ex = data.extra[label]
        assert ex["settling_time_z_c_after"] == 0.0 and ex["settling_time_phi_after"] == 0.0
    md = (tmp_path / "o" / "report.md").read_text()
    assert "holds" not in md and "Not judged" in md
