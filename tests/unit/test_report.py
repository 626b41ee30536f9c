"""halfcar compare: the report folder, J against the CSV, the seed claims, the CLI."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from halfcar_mj import report
from halfcar_mj.report import compare

PNGS = ("road.png", "bounce_pitch.png", "forces.png", "cost.png")
RUNS = ("passive", "fuzzy", "lqr", "skyhook")


def _cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "halfcar_mj", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=300)


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory) -> tuple[subprocess.CompletedProcess, Path]:
    out = tmp_path_factory.mktemp("compare") / "seed"
    return _cli("compare", "--scenario", "seed", "--out", str(out)), out


@pytest.fixture(scope="module")
def doc(cli_run) -> dict:
    proc, out = cli_run
    assert proc.returncode == 0, proc.stderr
    return json.loads((out / "metrics.json").read_text())


def test_cli_exits_0_with_empty_stderr(cli_run):
    proc, out = cli_run
    assert proc.returncode == 0
    assert proc.stderr == ""
    assert "report.md" in proc.stdout


def test_every_report_file_exists(cli_run):
    _, out = cli_run
    names = {"metrics.json", "report.md", *PNGS, *(f"{r}.csv" for r in RUNS)}
    present = {p.name for p in out.iterdir()}
    assert names <= present
    assert not [p for p in out.iterdir() if p.name.startswith(".compare-")], "staging left"


@pytest.mark.parametrize("name", PNGS)
def test_png_has_content(cli_run, name):
    import matplotlib.image as mpimg

    path = cli_run[1] / name
    assert path.stat().st_size > 5000
    img = mpimg.imread(path)
    assert img.ndim == 3 and img.shape[0] > 200 and img.shape[1] > 400
    flat = img[..., :3].reshape(-1, 3)
    assert np.ptp(flat, axis=0).max() > 0.5  # not a single colour
    assert len(np.unique(np.round(flat[::37], 2), axis=0)) > 10


def test_report_links_every_plot(cli_run):
    text = (cli_run[1] / "report.md").read_text()
    for name in PNGS:
        assert f"]({name})" in text


@pytest.mark.parametrize("run", RUNS)
def test_json_J_equals_integral_of_csv(cli_run, doc, run):
    out = cli_run[1]
    with open(out / f"{run}.csv") as fh:
        header = fh.readline().strip().split(",")
    assert header == list(report.CSV_COLUMNS)
    data = np.loadtxt(out / f"{run}.csv", delimiter=",", skiprows=1)
    col = {name: data[:, i] for i, name in enumerate(header)}
    x = np.column_stack([col[f"x{i}"] for i in range(1, 9)])
    u = np.column_stack([col["u_f"], col["u_r"]])
    q = np.asarray(doc["cost"]["Q_diag"])
    r = np.asarray(doc["cost"]["R_diag"])
    integrand = (x**2) @ q + (u**2) @ r
    t = col["t"]
    J_csv = float(np.sum(0.5 * (integrand[1:] + integrand[:-1]) * np.diff(t)))
    J_json = doc["runs"][run]["metrics"]["J"]
    assert J_csv == pytest.approx(J_json, rel=1e-6)
    # the scenario's Q, R are diag(1/x_max^2), diag(1/u_max^2)
    np.testing.assert_allclose(q, 1.0 / np.asarray(doc["scenario"]["cost"]["x_max"]) ** 2)
    np.testing.assert_allclose(r, 1.0 / np.asarray(doc["scenario"]["cost"]["u_max"]) ** 2)


def test_json_holds_settings_scenario_params(doc):
    assert doc["scenario"]["name"] == "seed"
    assert doc["params"]["body_mass"] == 1300.0
    assert set(doc["runs"]) == set(RUNS)
    assert "K" in doc["runs"]["lqr"]["settings"]
    assert doc["runs"]["fuzzy"]["settings"]["force_scale"] > 0
    from halfcar_mj.metrics import METRIC_UNITS

    for run in RUNS:
        assert set(doc["runs"][run]["metrics"]) == set(METRIC_UNITS)


def _expected_verdicts(doc: dict) -> dict[str, bool]:
    """The claims' verdicts recomputed here from the per-run numbers of metrics.json."""
    runs = doc["runs"]
    seed = doc["seed"]
    tol = seed["ratio_tol"]

    def val(run, key):
        m = runs[run]["metrics"]
        return m[key] if key in m else runs[run]["extra"][key]

    J = {k: runs[k]["metrics"]["J"] for k in ("passive", "fuzzy", "lqr")}
    paper = seed["J"]
    out = {
        "C1": J["lqr"] < J["fuzzy"] < J["passive"],
        "C2": abs((J["fuzzy"] / J["passive"]) / (paper["fuzzy"] / paper["passive"]) - 1) <= tol,
        "C3": abs((J["lqr"] / J["passive"]) / (paper["lqr"] / paper["passive"]) - 1) <= tol,
        "C4": abs((J["lqr"] / J["fuzzy"]) / (paper["lqr"] / paper["fuzzy"]) - 1) <= tol,
        "C5": all(abs(J[k] / 2 / paper[k] - 1) <= tol for k in paper),
    }
    lo, hi = seed["reduction_band"]
    for cid, measures in (("C6", seed["motion_measures"]), ("C8", seed["force_measures"])):
        red = [1 - val("lqr", m) / val("fuzzy", m) for m in measures]
        out[cid] = all(r > 0 for r in red)
        out[f"C{int(cid[1:]) + 1}"] = lo <= max(red) <= hi
    ts = runs["passive"]["extra"]["settling_time_z_c_after"]
    slo, shi = seed["settling_band"]
    out["C10"] = ts is not None and slo <= ts <= shi
    return out


def _table_verdicts(md: str) -> dict[str, str]:
    rows = {}
    for line in md.splitlines():
        m = re.match(r"^\| (C\d+) \|", line)
        if m:
            verdicts = re.findall(r"\*\*(holds|does not hold)\*\*", line)
            assert verdicts, line
            rows[m.group(1)] = verdicts[0]
    return rows


def test_claims_table_matches_the_numbers(cli_run, doc):
    md = (cli_run[1] / "report.md").read_text()
    table = _table_verdicts(md)
    expected = _expected_verdicts(doc)
    assert set(table) == set(expected) == {f"C{i}" for i in range(1, 11)}
    for cid, ok in expected.items():
        want = "holds" if ok else "does not hold"
        assert table[cid] == want, cid
    assert {c["id"]: c["verdict"] for c in doc["claims"]} == table


def test_report_states_the_open_assumptions(cli_run):
    md = (cli_run[1] / "report.md").read_text()
    for phrase in ("speed bump", "initial error", "cost weights Q, R", "cost convention",
                   "what e is", "scaling gains", "membership functions", "control rate",
                   "integrator / timestep", "tire damping", "7020", "damping ratio"):
        assert phrase in md, phrase


def test_passive_modes_explain_settling(doc):
    modes = doc["modes_passive"]
    kinds = [m["kind"] for m in modes]
    assert {"bounce", "pitch"} <= set(kinds)
    bounce = next(m for m in modes if m["kind"] == "bounce")
    assert 0.5 < bounce["freq_hz"] < 1.2 and 0.1 < bounce["damping_ratio"] < 0.3
    ts = doc["runs"]["passive"]["extra"]["settling_time_z_c_after"]
    slowest = modes[0]["settling_2pct_s"]
    assert ts == pytest.approx(slowest, rel=0.5)


def test_lqr_cost_of_initial_error_is_x0_S_x0(doc):
    # Before the bump the LQR run sees only the initial error: J -> x0' S x0 (dm_control's
    # lqr_test idea); the run has nearly decayed by the bump.
    ex = doc["runs"]["lqr"]["extra"]
    assert ex["J_before_event"] == pytest.approx(doc["lqr_x0_cost"], rel=0.01)


def test_python_api_returns_results_and_metrics():
    data = compare("seed", controllers=("passive", "lqr"))
    assert set(data["results"]) == {"passive", "lqr"}
    assert data["metrics"]["lqr"]["J"] < data["metrics"]["passive"]["J"]
    assert data["claims"] == []  # needs passive, fuzzy and LQR
    assert data["files"] == {}


def test_tuned_adds_a_fuzzy_tuned_run(tmp_path):
    data = compare("seed", controllers=("passive", "fuzzy", "lqr"), out=tmp_path, tuned=True,
                   tune_maxiter=2)
    assert report.TUNED_LABEL in data["results"]
    assert data["metrics"][report.TUNED_LABEL]["J"] <= data["metrics"]["fuzzy"]["J"]
    assert data["metrics"][report.TUNED_LABEL]["J"] == pytest.approx(
        data["tuning"]["tuned"]["J"], rel=1e-9)
    assert len(data["claims_tuned"]) == len(data["claims"])
    md = (tmp_path / "report.md").read_text()
    assert "fuzzy-tuned" in md and "verdict, fuzzy-tuned" in md
    assert (tmp_path / "fuzzy-tuned.csv").is_file()


def test_failure_leaves_no_half_written_report(tmp_path, monkeypatch):
    out = tmp_path / "rep"
    out.mkdir()
    (out / "report.md").write_text("old report\n")

    def boom(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(report, "_plots", boom)
    from halfcar_mj.errors import HalfcarError

    with pytest.raises(HalfcarError, match="No space left"):
        compare("seed", controllers=("passive",), out=out)
    assert sorted(p.name for p in out.iterdir()) == ["report.md"]
    assert (out / "report.md").read_text() == "old report\n"


def test_unknown_controller_is_rejected():
    from halfcar_mj.errors import ParameterError

    with pytest.raises(ParameterError, match="unknown controller 'pid'"):
        compare("seed", controllers=("passive", "pid"))


def test_bad_toml_exits_2_with_one_line(tmp_path):
    bad = tmp_path / "broken.toml"
    bad.write_text("speed = [1, 2\n")
    proc = _cli("compare", "--scenario", str(bad), "--out", str(tmp_path / "o"))
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "broken.toml" in lines[0]
    assert not (tmp_path / "o").exists()


def test_unknown_key_exits_2_naming_file_and_key(tmp_path):
    bad = tmp_path / "typo.toml"
    bad.write_text('name = "typo"\nsped = 5.0\n')
    proc = _cli("compare", "--scenario", str(bad), "--out", str(tmp_path / "o"))
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1
    assert "typo.toml" in lines[0] and "sped" in lines[0]


@pytest.mark.parametrize("name", ["iso-c", "pothole", "chirp"])
def test_shipped_extra_scenarios_run(name):
    data = compare(name, controllers=("passive", "lqr"))
    for m in data["metrics"].values():
        assert math.isfinite(m["J"]) and m["J"] > 0
    assert data["metrics"]["lqr"]["J"] < data["metrics"]["passive"]["J"]


# ---------------------------------------------------------------- rerun into one folder


FLAT_TOML = """\
name = "flat-rest"
description = "at rest on a flat road: nothing excites the car"
speed = 5.0
duration = 1.0
x0 = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]

[road]
kind = "flat"
"""


@pytest.fixture
def flat(tmp_path) -> str:
    """A short, cheap scenario file (the car at rest on a flat road)."""
    path = tmp_path / "flat.toml"
    path.write_text(FLAT_TOML)
    return str(path)


def _fake_video(monkeypatch):
    import halfcar_mj.render as render

    def fake(results, path, args):
        Path(path).write_bytes(b"not really an mp4")

    monkeypatch.setattr(render, "compare_video", fake)


def _own_files(controllers, video: bool) -> set[str]:
    names = {"metrics.json", "report.md", *PNGS, *(f"{c}.csv" for c in controllers)}
    return names | {"compare.mp4"} if video else names


def test_rerun_into_one_folder_leaves_only_its_own_files(tmp_path, monkeypatch, flat):
    _fake_video(monkeypatch)
    out = tmp_path / "rep"
    out.mkdir()
    user = {"notes.txt": "mine\n", "mine.csv": "a,b\n", ".hidden.csv": "x\n"}
    for name, text in user.items():
        (out / name).write_text(text)
    (out / "sub").mkdir()
    compare(flat, controllers=("passive", "skyhook"), out=out,
            video_args=SimpleNamespace())
    first = json.loads((out / "metrics.json").read_text())
    assert set(first["files"]) == _own_files(("passive", "skyhook"), video=True)
    assert (out / "compare.mp4").is_file() and (out / "skyhook.csv").is_file()

    data = compare(flat, controllers=("passive",), out=out)
    own = _own_files(("passive",), video=False)
    assert {p.name for p in out.iterdir()} == own | set(user) | {"sub"}
    assert set(data["files"]) == own
    assert set(json.loads((out / "metrics.json").read_text())["files"]) == own
    for name, text in user.items():  # never written by the tool: untouched
        assert (out / name).read_text() == text
    assert "skyhook" not in (out / "report.md").read_text()


def test_rerun_over_a_report_without_files_list(tmp_path, monkeypatch, flat):
    # A report written before metrics.json listed its files: its runs' CSVs, the plots
    # and the video its report.md links are the previous run's.
    _fake_video(monkeypatch)
    out = tmp_path / "rep"
    compare(flat, controllers=("passive", "skyhook"), out=out, video_args=SimpleNamespace())
    doc = json.loads((out / "metrics.json").read_text())
    del doc["files"]
    (out / "metrics.json").write_text(json.dumps(doc))
    (out / "other.csv").write_text("not ours\n")
    assert report.previous_files(out) == _own_files(("passive", "skyhook"), video=True)
    compare(flat, controllers=("passive",), out=out)
    assert {p.name for p in out.iterdir()} == _own_files(("passive",), False) | {"other.csv"}


def test_previous_files_never_points_outside_the_folder(tmp_path):
    out = tmp_path / "rep"
    out.mkdir()
    (tmp_path / "outside.csv").write_text("keep\n")
    (out / "metrics.json").write_text(json.dumps({
        "runs": {}, "seed": {},
        "files": ["../outside.csv", "/etc/passwd", "sub/x.csv", ".x.csv", "notes.txt",
                  "a.csv", 3, None, "compare.mp4"],
    }))
    assert report.previous_files(out) == {"a.csv", "compare.mp4"}
    (out / "metrics.json").write_text(json.dumps({"files": ["a.csv"]}))  # not ours
    assert report.previous_files(out) == set()
    (out / "metrics.json").write_text("{broken")
    assert report.previous_files(out) == set()
    assert report.previous_files(tmp_path / "none") == set()


# ---------------------------------------------------------------- no excitation


def test_flat_road_at_rest_claims_are_not_evaluated(tmp_path, flat):
    data = compare(flat, controllers=("passive", "fuzzy", "lqr"), out=tmp_path / "o")
    assert data["metrics"]["passive"]["J"] <= report.NEGLIGIBLE_J  # rounding noise only
    for label in ("passive", "fuzzy", "lqr"):
        m, ex = data["metrics"][label], data["extra"][label]
        assert m["settling_time_z_c"] == 0.0 and m["settling_time_phi"] == 0.0
        assert ex["settling_time_z_c_after"] == 0.0 and ex["settling_time_phi_after"] == 0.0
    ids = [c["id"] for c in data["claims"]]
    assert ids == [f"C{i}" for i in range(1, 11)]
    assert {c["verdict"] for c in data["claims"]} == {"n/a"}
    assert all("no excitation" in c["ours"] for c in data["claims"])
    md = (tmp_path / "o" / "report.md").read_text()
    assert "holds" not in md and md.count("**n/a**") >= 10
    doc = json.loads((tmp_path / "o" / "metrics.json").read_text())
    assert {c["verdict"] for c in doc["claims"]} == {"n/a"}


def test_seed_claims_missing_run_is_not_evaluated():
    data = compare("seed", controllers=("passive", "lqr"))
    runs = {k: {"metrics": data["metrics"][k], "extra": data["extra"][k]} for k in data["metrics"]}
    rows = report.seed_claims(runs)
    assert len(rows) == 10 and {r["verdict"] for r in rows} == {"n/a"}
    assert "'fuzzy' missing" in rows[0]["ours"]
    # the texts of a not-evaluated claim are those of an evaluated one
    seed = {c["id"]: c for c in compare("seed", controllers=("passive", "fuzzy", "lqr"))["claims"]}
    for r in rows:
        assert (r["claim"], r["paper"], r["rule"]) == (
            seed[r["id"]]["claim"], seed[r["id"]]["paper"], seed[r["id"]]["rule"])
        assert seed[r["id"]]["verdict"] in ("holds", "does not hold")
