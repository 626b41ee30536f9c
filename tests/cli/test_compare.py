"""``halfcar compare`` as a user runs it: the report folder, J against the CSV, the claims."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from halfcar_mj.compare import CSV_COLUMNS
from tests.cli._run import assert_usage_error, halfcar, part_files

PNGS = ("road.png", "bounce_pitch.png", "forces.png", "cost.png")
RUNS = ("passive", "fuzzy", "lqr", "skyhook")

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("compare") / "seed"
    return halfcar("compare", "--scenario", "seed", "--out", out), out


@pytest.fixture(scope="module")
def doc(cli_run) -> dict:
    proc, out = cli_run
    assert proc.returncode == 0, proc.stderr
    return json.loads((out / "metrics.json").read_text())


def test_cli_exits_0_with_empty_stderr(cli_run):
    proc, out = cli_run
    assert proc.returncode == 0 and proc.stderr == ""
    assert "report.md" in proc.stdout and "C10" in proc.stdout


def test_every_report_file_exists(cli_run):
    _, out = cli_run
    names = {"metrics.json", "report.md", *PNGS, *(f"{r}.csv" for r in RUNS)}
    assert names == {p.name for p in out.iterdir()}
    assert not part_files(out, out.parent), "staging left"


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
    assert header == list(CSV_COLUMNS)
    data = np.loadtxt(out / f"{run}.csv", delimiter=",", skiprows=1)
    col = {name: data[:, i] for i, name in enumerate(header)}
    x = np.column_stack([col[f"x{i}"] for i in range(1, 9)])
    u = np.column_stack([col["u_f"], col["u_r"]])
    q = np.asarray(doc["cost"]["Q_diag"])
    r = np.asarray(doc["cost"]["R_diag"])
    integrand = (x**2) @ q + (u**2) @ r
    t = col["t"]
    J_csv = float(np.sum(0.5 * (integrand[1:] + integrand[:-1]) * np.diff(t)))
    assert J_csv == pytest.approx(doc["runs"][run]["metrics"]["J"], rel=1e-6)
    np.testing.assert_allclose(q, 1.0 / np.asarray(doc["scenario"]["cost"]["x_max"]) ** 2)
    np.testing.assert_allclose(r, 1.0 / np.asarray(doc["scenario"]["cost"]["u_max"]) ** 2)


def test_json_holds_settings_scenario_params(doc):
    from halfcar_mj.metrics import METRIC_UNITS

    assert doc["scenario"]["name"] == "seed" and doc["params"]["sprung_mass"] == 1300.0
    assert set(doc["runs"]) == set(RUNS)
    assert "K" in doc["runs"]["lqr"]["settings"]
    assert doc["runs"]["fuzzy"]["settings"]["force_scale"] > 0
    for run in RUNS:
        assert set(doc["runs"][run]["metrics"]) == set(METRIC_UNITS)


def _expected_verdicts(doc: dict) -> dict[str, bool]:
    """The claims' verdicts recomputed here from the per-run numbers of metrics.json."""
    runs, seed = doc["runs"], doc["seed"]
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
        for m in measures:  # the seed run is far above every noise floor
            unit = seed["measure_units"][m]
            assert min(val("lqr", m), val("fuzzy", m)) > seed["noise_floor"][unit]
        red = [1 - val("lqr", m) / val("fuzzy", m) for m in measures]
        out[cid] = all(r > 0 for r in red)
        out[f"C{int(cid[1:]) + 1}"] = lo <= max(red) <= hi
    ts = runs["passive"]["extra"]["settling_time_z_c_after"]
    slo, shi = seed["settling_band"]
    assert ts is not None  # settles inside the 12 s record
    out["C10"] = slo <= ts <= shi
    return out


def _table_verdicts(md: str) -> dict[str, str]:
    rows = {}
    for line in md.splitlines():
        m = re.match(r"^\| (C\d+) \|", line)
        if m:
            verdicts = re.findall(r"\*\*(holds|does not hold|n/a[^*]*)\*\*", line)
            assert verdicts, line
            rows[m.group(1)] = verdicts[0]
    return rows


def test_claims_table_matches_the_numbers(cli_run, doc):
    md = (cli_run[1] / "report.md").read_text()
    table = _table_verdicts(md)
    expected = _expected_verdicts(doc)
    assert set(table) == set(expected) == {f"C{i}" for i in range(1, 11)}
    for cid, ok in expected.items():
        assert table[cid] == ("holds" if ok else "does not hold"), cid
    assert {c["id"]: c["verdict"] for c in doc["claims"]} == table
    assert doc["claims_note"] == ""


def test_c6_is_does_not_hold_with_mixed_measures(doc):
    # The README's word for C6 is the report's: "does not hold" (pitch lower, bounce higher).
    c6 = next(c for c in doc["claims"] if c["id"] == "C6")
    assert c6["verdict"] == "does not hold"
    values = c6["values"]
    assert values["rms_phi"] > 0 > values["rms_z_c"]


def test_report_states_the_open_assumptions(cli_run):
    md = (cli_run[1] / "report.md").read_text()
    for phrase in ("speed bump", "initial error", "cost weights Q, R", "cost convention",
                   "what e is", "scaling gains", "membership functions", "control rate",
                   "integrator / timestep", "tire damping", "7020", "damping ratio"):
        assert phrase in md, phrase


def test_iso_road_prints_why_no_claims(tmp_path):
    out = tmp_path / "iso"
    proc = halfcar("compare", "--scenario", "iso-c", "--controllers", "passive,fuzzy,lqr",
                   "--out", out)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    assert "claims not judged: scenario 'iso-c' has no initial error" in proc.stdout
    assert not re.search(r"^C\d+ ", proc.stdout, re.M)
    assert "| C8 |" not in (out / "report.md").read_text()


def test_bad_toml_exits_2_with_one_line(tmp_path):
    bad = tmp_path / "broken.toml"
    bad.write_text("speed = [1, 2\n")
    proc = halfcar("compare", "--scenario", bad, "--out", tmp_path / "o")
    assert_usage_error(proc, "broken.toml")
    assert not (tmp_path / "o").exists()


def test_unknown_key_exits_2_naming_file_and_key(tmp_path):
    bad = tmp_path / "typo.toml"
    bad.write_text('name = "typo"\nsped = 5.0\n')
    proc = halfcar("compare", "--scenario", bad, "--out", tmp_path / "o")
    assert_usage_error(proc, "typo.toml", "sped")
    assert not (tmp_path / "o").exists()


def test_unknown_controller_exits_2(tmp_path):
    proc = halfcar("compare", "--controllers", "passive,pid", "--out", tmp_path / "o")
    assert_usage_error(proc, "controllers must be one of", "'pid'")
    assert not Path(tmp_path / "o").exists()


FLAT_TOML = 'name = "flat-rest"\nspeed = 5.0\nduration = 1.0\n[road]\nkind = "flat"\n'


def test_compare_without_video_keeps_the_earlier_video(tmp_path):
    # On 71cd6a2 the second command deleted compare.mp4.
    sc = tmp_path / "flat.toml"
    sc.write_text(FLAT_TOML)
    out = tmp_path / "rep"
    proc = halfcar("compare", "--scenario", sc, "--controllers", "passive", "--out", out,
                   "--video", "--seconds", "0.2", "--width", "160", "--height", "120",
                   "--quiet")
    assert proc.returncode == 0, proc.stderr
    video = (out / "compare.mp4").read_bytes()
    assert len(video) > 1000
    proc = halfcar("compare", "--scenario", sc, "--controllers", "passive", "--out", out)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    assert (out / "compare.mp4").read_bytes() == video
    assert "compare.mp4" not in json.loads((out / "metrics.json").read_text())["files"]
    assert not part_files(out, tmp_path)
