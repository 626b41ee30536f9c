"""Tests of halfcar_mj.sweep: file format, expansion, keys, Dask execution, SQLite, report."""

from __future__ import annotations

import csv
import math
import os
import sqlite3
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from halfcar_mj import sweep
from halfcar_mj.errors import HalfcarError, ScenarioError
from halfcar_mj.metrics import summary
from halfcar_mj.params import VehicleParams
from halfcar_mj.road import iso8608
from halfcar_mj.scenario import load_scenario
from halfcar_mj.simulate import simulate
from tests.cli._run import SMALL_SWEEP, TINY_SWEEP
from tests.cli._run import count_runs as _count
from tests.cli._run import write_file as _write

SMALL = SMALL_SWEEP


@pytest.fixture(scope="module")
def client():
    """A real local cluster (2 worker processes) shared by the tests that run sweeps.

    The sweep's own cluster set-up: its dashboard server takes a free port, so a busy
    8787 (another process's) gives no warning.
    """
    from halfcar_mj.sweep.cluster import close_quietly, local_cluster

    cluster, c = local_cluster(2)
    try:
        yield c
    finally:
        close_quietly(c, cluster)


# ------------------------------------------------------------------ format and expansion


def test_shipped_sweeps_parse_and_expand() -> None:
    names = sweep.shipped_sweeps()
    assert {"robustness", "roads"} <= set(names)
    rob = sweep.expand(sweep.load_sweep("robustness"))
    ctrls = sweep.load_sweep("robustness").controllers
    assert len(rob) == 200 * len(ctrls)
    masses = [s["params"]["sprung_mass"] for s in rob]
    assert 1300 * 0.8 <= min(masses) < max(masses) <= 1300 * 1.2
    k = [s["params"]["front_spring_stiffness"] / 20000.0 for s in rob]
    assert 0.85 <= min(k) and max(k) <= 1.15
    assert all(s["params"]["front_spring_stiffness"] == s["params"]["rear_spring_stiffness"]
               for s in rob)  # the alias sets both axles
    assert all(s["design_params"] == VehicleParams().to_dict() for s in rob)
    roads = sweep.expand(sweep.load_sweep("roads"))
    assert len(roads) == 4 * 5 * 5 * len(sweep.load_sweep("roads").controllers)
    assert len({s["key"] for s in roads}) == len(roads)


def test_expansion_is_deterministic_and_extends(tmp_path: Path) -> None:
    specs = sweep.expand(sweep.load_sweep(_write(tmp_path, SMALL)))
    assert len(specs) == 6
    again = sweep.expand(sweep.load_sweep(_write(tmp_path, SMALL)))
    assert [s["key"] for s in specs] == [s["key"] for s in again]
    assert all(sweep.run_key(s) == s["key"] for s in specs)
    # The three controllers of a case share the plant and the road.
    assert specs[0]["params"] == specs[1]["params"] == specs[2]["params"]
    assert specs[0]["road"] == specs[2]["road"] and specs[0]["road"] != specs[3]["road"]
    # More samples keep the earlier draws (and so the stored runs).
    more = sweep.expand(sweep.load_sweep(_write(tmp_path, SMALL.replace("samples = 2",
                                                                        "samples = 5"))))
    assert {s["key"] for s in specs} <= {s["key"] for s in more}
    # The road covers the run: s_start + l1 + speed * duration, plus a margin.
    sc = load_scenario("seed")
    assert specs[0]["road"]["length"] >= sc.s_start + 1.0 + 15.0 * 2.0 + 5.0


def test_iso_road_starts_where_the_front_wheel_starts(tmp_path: Path) -> None:
    from halfcar_mj.road import make

    sc = load_scenario("seed")
    specs = sweep.expand(sweep.load_sweep(_write(tmp_path, SMALL)))
    front = sc.s_start + sc.vehicle.cg_to_front
    assert front == 6.0
    assert all(s["road"]["start"] == front for s in specs)
    road = make(**{"kind": specs[0]["road"]["kind"],
                   **{k: v for k, v in specs[0]["road"].items() if k != "kind"}})
    # Flat and level up to the front wheel's start: no road velocity at t = 0.
    s_flat = np.linspace(0.0, front, 50)
    assert np.all(road.height(s_flat) == 0.0) and np.all(road.slope(s_flat[:-1]) == 0.0)
    assert abs(road.slope(np.array([front]))[0]) < 1e-4  # the first grid cell of the fade-in
    assert np.any(road.height(np.linspace(front + 1.0, front + 10.0, 50)) != 0.0)
    # A swept cg_to_front: the farthest front wheel, one road per class and seed.
    text = SMALL.replace("speed = [15.0]", "speed = [15.0]\ncg_to_front = [1.0, 1.4]")
    specs = sweep.expand(sweep.load_sweep(_write(tmp_path, text)))
    assert {s["road"]["start"] for s in specs} == {sc.s_start + 1.4}
    # [road] start wins.
    text = SMALL + "[road]\nstart = 2.5\n"
    assert {s["road"]["start"] for s in sweep.expand(sweep.load_sweep(_write(tmp_path, text)))
            } == {2.5}


def test_grid_forms_and_perturbed_design(tmp_path: Path) -> None:
    text = """
scenario = "seed"
controllers = ["lqr"]
design = "perturbed"
x0 = [0.01, 0, 0, 0, 0, 0, 0, 0]
[grid]
sprung_mass = { relative = 0.1, points = 3 }
tire_stiffness = [100000.0, 200000.0]
speed = { range = [5.0, 10.0], points = 2 }
"""
    specs = sweep.expand(sweep.load_sweep(_write(tmp_path, text)))
    assert len(specs) == 3 * 2 * 2
    assert sorted({s["params"]["sprung_mass"] for s in specs}) == pytest.approx([1170, 1300, 1430])
    assert {s["speed"] for s in specs} == {5.0, 10.0}
    assert all(s["design_params"] == s["params"] for s in specs)
    assert all(s["road"] == dict(load_scenario("seed").road_spec) for s in specs)
    assert {s["swept"]["rear_tire_stiffness"] for s in specs} == {100000.0, 200000.0}
    assert all(s["scenario"]["x0"] == [0.01] + [0.0] * 7 for s in specs)


@pytest.mark.parametrize(("text", "needle"), [
    ("controlers = ['lqr']", "'controlers'"),
    ("duration = 'long'", "duration"),
    ("[grid]\nbody_mas = [1000.0]", "'body_mas'"),
    ("[grid]\nsprung_mass = 'x'", "sprung_mass"),
    ("[monte_carlo]\nsprung_mass = { relative = 0.2 }", "samples"),
    ("[monte_carlo]\nsamples = 3\nsprung_mass = { relativ = 0.2 }", "'relativ'"),
    ("[grid]\nroad_class = ['Z']", "road_class"),
    ("[grid]\nroad_seed = [1]", "road_seed"),
    ("design = 'robust'", "design"),
    ("x0 = [0.0, 1.0]", "x0"),
    ("[controller_options.lqr]\nbogus = 1", "bogus"),
])
def test_malformed_sweep_names_file_and_key(tmp_path: Path, text: str, needle: str) -> None:
    base = 'scenario = "seed"\n'
    if "controlers" not in text:
        base += 'controllers = ["passive", "lqr"]\n'
    path = _write(tmp_path, base + text + "\n", "bad.toml")
    with pytest.raises(ScenarioError) as info:
        sweep.load_sweep(path)
    msg = str(info.value)
    assert "bad.toml" in msg and needle in msg and "\n" not in msg


# --------------------------------------------------------------------------- execution


@pytest.mark.slow
def test_local_cluster_sweep_matches_direct_simulation(tmp_path: Path) -> None:
    db = tmp_path / "r.sqlite"
    stats = sweep.run_sweep(sweep.load_sweep(_write(tmp_path, SMALL)), db, workers=2)
    assert stats["ok"] == 6 and stats["failed"] == 0 and stats["workers"] == 2
    assert _count(db) == (6, 6)
    con = sqlite3.connect(str(db))
    assert con.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    con.close()
    rows = sweep.read_runs(db)
    assert {r["controller"] for r in rows} == {"passive", "lqr", "skyhook"}
    row = next(r for r in rows if r["controller"] == "lqr")
    spec = row["spec"]
    sc = load_scenario("seed")
    road = iso8608("C", spec["road"]["seed"], length=spec["road"]["length"],
                   start=spec["road"]["start"])
    plant = VehicleParams(**spec["params"])
    assert plant != sc.vehicle
    res = simulate("lqr", "seed", params=plant, design_params=sc.vehicle, road=road,
                   speed=15.0, duration=2.0)
    direct = summary(res, *sc.weights())
    assert row["metrics"].keys() == direct.keys()
    for k, v in direct.items():
        assert row["metrics"][k] == pytest.approx(v, rel=1e-12, abs=1e-300), k


@pytest.mark.slow
def test_failed_draws_are_stored_and_resume_skips(tmp_path: Path, client) -> None:
    text = """
scenario = "seed"
controllers = ["passive", "lqr"]
duration = 1.0
[grid]
front_tire_stiffness = [0.0, 150000.0]
sprung_mass = { relative = [-1.5, 0.0] }
"""
    sw = sweep.load_sweep(_write(tmp_path, text))
    db = tmp_path / "r.sqlite"
    stats = sweep.run_sweep(sw, db, client=client)
    assert (stats["ok"], stats["failed"]) == (2, 6)
    rows = sweep.read_runs(db)
    failed = [r for r in rows if r["status"] == "failed"]
    assert len(failed) == 6 and all(r["metrics"] is None for r in failed)
    assert all(r["error"].startswith("ParameterError: ") and "\n" not in r["error"]
               for r in failed)
    assert any("front_tire_stiffness must be > 0" in r["error"] for r in failed)
    assert any("sprung_mass must be > 0" in r["error"] for r in failed)
    ok = [r for r in rows if r["status"] == "ok"]
    assert all(math.isfinite(r["metrics"]["J"]) for r in ok)
    again = sweep.run_sweep(sw, db, client=client)
    assert again["skipped"] == 8 and again["ok"] == again["failed"] == 0
    assert _count(db) == (8, 8)

    # The report: percentiles per controller, box plots, and the per-run CSV.
    out = tmp_path / "report"
    res = sweep.report(db, out, tmp_path / "runs.csv")
    assert (out / "report.md").is_file() and (out / "boxplots.png").is_file()
    with (out / "percentiles.csv").open() as fh:
        table = list(csv.DictReader(fh))
    assert {r["controller"] for r in table} == {"passive", "lqr"}
    j = next(r for r in table if r["controller"] == "lqr" and r["metric"] == "J")
    assert j["n"] == "1" and float(j["p5"]) == float(j["p95"]) == pytest.approx(
        next(r["metrics"]["J"] for r in ok if r["controller"] == "lqr"))
    assert res["failed"] == {"passive": 3, "lqr": 3}
    md = (out / "report.md").read_text()
    assert "| lqr | J |" in md and "front_tire_stiffness must be > 0" in md
    with (tmp_path / "runs.csv").open() as fh:
        runs = list(csv.DictReader(fh))
    assert len(runs) == 8 and {"key", "status", "controller", "front_tire_stiffness",
                               "sprung_mass", "J", "error"} <= set(runs[0])


@pytest.mark.slow
def test_too_fast_for_the_road_is_a_failed_run(tmp_path: Path, client) -> None:
    text = """
scenario = "seed"
controllers = ["passive"]
duration = 2.0
[grid]
speed = [5.0, 60.0]   # the seed's 100 m road: 6 + 120 m is off its end
"""
    db = tmp_path / "r.sqlite"
    stats = sweep.run_sweep(sweep.load_sweep(_write(tmp_path, text)), db, client=client)
    assert (stats["ok"], stats["failed"], stats["lost"]) == (1, 1, 0)
    rows = {r["spec"]["speed"]: r for r in sweep.read_runs(db)}
    assert rows[5.0]["status"] == "ok" and rows[5.0]["error"] is None
    bad = rows[60.0]
    assert bad["status"] == "failed" and bad["metrics"] is None
    assert bad["error"].startswith("ParameterError: ") and "the road covers" in bad["error"]
    assert "\n" not in bad["error"]


def _small_db(tmp_path: Path) -> Path:
    """A results file of 4 short runs (2 controllers, one failed draw), run in-process."""
    text = """
scenario = "seed"
controllers = ["passive", "lqr"]
duration = 0.3
[grid]
sprung_mass = { relative = [-1.5, 0.0] }
"""
    specs = sweep.expand(sweep.load_sweep(_write(tmp_path, text, "small.toml")))
    db = tmp_path / "small.sqlite"
    con = sweep.connect(db)
    try:
        sweep.store_rows(con, sweep.run_batch(specs))
    finally:
        con.close()
    return db


def test_report_writes_whole_files_and_leaves_pyplot_alone(tmp_path: Path,
                                                           monkeypatch) -> None:
    import matplotlib
    from matplotlib.figure import Figure

    def no_use(*args, **kwargs):
        raise AssertionError("report() must not change the matplotlib backend")

    monkeypatch.setattr(matplotlib, "use", no_use)
    had_pyplot = "matplotlib.pyplot" in sys.modules
    db = _small_db(tmp_path)
    out = tmp_path / "rep"
    res = sweep.report(db, out, tmp_path / "runs.csv")
    assert had_pyplot or "matplotlib.pyplot" not in sys.modules
    names = ["report.md", "percentiles.csv", "boxplots.png"]
    assert {p.name for p in out.iterdir()} == set(names)
    assert (out / "boxplots.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [Path(f).name for f in res["files"]] == ["report.md", "percentiles.csv",
                                                    "boxplots.png", "runs.csv"]
    before = {n: (out / n).read_bytes() for n in names}
    before_csv = (tmp_path / "runs.csv").read_bytes()

    # A failure while writing leaves the complete older files and no partial one.
    def broken_savefig(self, fname, *args, **kwargs):
        Path(fname).write_bytes(b"partial")
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(Figure, "savefig", broken_savefig)
    with pytest.raises(RuntimeError, match="disk on fire"):
        sweep.report(db, out)
    assert {p.name for p in out.iterdir()} == set(names)
    assert {n: (out / n).read_bytes() for n in names} == before

    real_writer = csv.writer

    def broken_writer(fh, *args, **kwargs):
        w = real_writer(fh, *args, **kwargs)

        class Half:
            n = 0

            def writerow(self, row):
                self.n += 1
                if self.n > 2:
                    raise RuntimeError("disk on fire")
                return w.writerow(row)

        return Half()

    monkeypatch.setattr(csv, "writer", broken_writer)
    with pytest.raises(RuntimeError, match="disk on fire"):
        sweep.export_csv(db, tmp_path / "runs.csv")
    assert (tmp_path / "runs.csv").read_bytes() == before_csv
    with pytest.raises(RuntimeError, match="disk on fire"):
        sweep.export_csv(db, tmp_path / "new" / "runs.csv")
    assert list((tmp_path / "new").iterdir()) == []
    assert not [p for p in tmp_path.rglob("*.part")]


def test_report_cli_refuses_missing_db(tmp_path: Path) -> None:
    with pytest.raises(HalfcarError, match="no such sweep results file"):
        sweep.report(tmp_path / "none.sqlite", tmp_path / "out")


def test_batch_size_spreads_and_bounds_work() -> None:
    specs = sweep.expand(sweep.load_sweep("robustness"))
    size = sweep.batch_size(specs, 2)
    assert 1 <= size <= math.ceil(len(specs) / 8)
    assert sweep.batch_size(specs[:6], 2) == 1
    assert sweep.batch_size(specs, 2, requested=7) == 7
    assert np.isfinite(size)


# ------------------------------------------------------------------- stored keys, limits

#: Run keys of the shipped sweeps as main (c8fc536, version 0.1.0) computed them. A
#: results file written then must still resume: these keys must not change.
PINNED = {
    "robustness": ("16f30b3c3abd35a5396ff65f6967185c425dca7563e543a42e4ad888696469d6",
                   "23ab11a0478a2283425e0bf1e3b72b73ae6777f7c487c1fb6a476f27084188ba"),
    "roads": ("56833b21a7d314f6fd2548d731950325fb22abdfe5656e00ed35b3085305768e",
              "55c6e9a6afaf24f2196f452bf917c892264d06958f85cc4b313404f27cade00f"),
}


@pytest.mark.parametrize("name", sorted(PINNED))
def test_run_keys_are_unchanged(name: str) -> None:
    specs = sweep.expand(sweep.load_sweep(name))
    for spec in specs[:3]:
        spec = {**spec, "version": "0.1.0"}
        assert sweep.run_key(spec) == sweep.run_key({**spec, "sweep": "x", "case": 9})
    first = {**specs[0], "version": "0.1.0"}
    last = {**specs[-1], "version": "0.1.0"}
    assert (sweep.run_key(first), sweep.run_key(last)) == PINNED[name]
    assert len(specs) == sweep.load_sweep(name).n_runs


# The results-file schema of main c8fc536 (before sweep definitions were stored).
_LEGACY_SCHEMA = """
CREATE TABLE runs (key TEXT PRIMARY KEY, status TEXT NOT NULL, controller TEXT, spec JSON,
    metrics JSON, error TEXT, seconds REAL, finished_at TEXT, sweep TEXT, case_id INTEGER,
    worker TEXT, cpu_seconds REAL)
"""

TINY = TINY_SWEEP


def test_a_file_written_before_definitions_resumes(tmp_path: Path) -> None:
    import json

    path = _write(tmp_path, TINY)
    sw = sweep.load_sweep(path)
    rows = sweep.run_batch(sweep.expand(sw))
    db = tmp_path / "old.sqlite"
    con = sqlite3.connect(str(db))
    con.execute(_LEGACY_SCHEMA)
    con.executemany("INSERT INTO runs VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)", [
        (r["key"], r["status"], r["controller"], json.dumps(r["spec"]), json.dumps(r["metrics"]),
         r["error"], r["seconds"], r["finished_at"], r["sweep"], r["case_id"], r["worker"],
         r["cpu_seconds"]) for r in rows])
    con.commit()
    con.close()
    # Everything is stored: no cluster is needed, nothing is run again.
    stats = sweep.run_sweep(sw, db, workers=1)
    assert (stats["total"], stats["skipped"], stats["ok"], stats["failed"]) == (6, 6, 0, 0)
    assert stats["new_definition"] and stats["workers"] == 0
    (recorded,) = sweep.read_sweeps(db)
    assert recorded["hash"] == sw.definition_hash and recorded["text"] == path.read_text()
    assert recorded["keys"] == {r["key"] for r in rows}
    res = sweep.report(db, tmp_path / "rep")
    assert [s["runs"] for s in res["sections"]] == [6]
    # Now that it is recorded, another definition is refused.
    other = sweep.load_sweep(_write(tmp_path, TINY.replace("0.3", "0.2"), "other.toml"))
    with pytest.raises(HalfcarError, match="--add"):
        sweep.run_sweep(other, db, workers=1)


def test_store_counts_only_inserted_rows(tmp_path: Path) -> None:
    sw = sweep.load_sweep(_write(tmp_path, TINY))
    rows = sweep.run_batch(sweep.expand(sw)[:2])
    con = sweep.connect(tmp_path / "r.sqlite")
    try:
        assert len(sweep.store_rows(con, rows)) == 2
        assert sweep.store_rows(con, rows) == []
    finally:
        con.close()


def test_report_keeps_sweeps_apart(tmp_path: Path) -> None:
    db = tmp_path / "r.sqlite"
    sweeps = [sweep.load_sweep(_write(tmp_path, TINY, "a.toml")),
              sweep.load_sweep(_write(tmp_path, TINY.replace("relative = [-0.1, 0.0, 0.1]",
                                                             "relative = [0.0, 0.3]"), "b.toml"))]
    assert sweeps[0].definition_hash != sweeps[1].definition_hash
    con = sweep.connect(db)
    try:
        for i, sw in enumerate(sweeps):
            assert sweep.record_sweep(con, sw, add=i > 0)
            sweep.store_rows(con, sweep.run_batch(sweep.expand(sw)), sw.definition_hash)
    finally:
        con.close()
    # The nominal case is in both sweeps: stored once, linked to both.
    assert _count(db) == (8, 8)  # 6 + 4 - the 2 nominal runs
    res = sweep.report(db, tmp_path / "rep")
    assert [(s["name"], s["runs"]) for s in res["sections"]] == [("a", 6), ("b", 4)]
    assert [s["percentiles"]["lqr"]["J"]["n"] for s in res["sections"]] == [3, 2]
    names = sorted(Path(f).name for f in res["files"])
    assert names == ["boxplots-1.png", "boxplots-2.png", "percentiles.csv", "report.md"]
    with (tmp_path / "rep" / "percentiles.csv").open() as fh:
        table = list(csv.DictReader(fh))
    assert {r["definition"] for r in table} == {s.definition_hash for s in sweeps}


@pytest.mark.parametrize(("text", "needle"), [
    ("[monte_carlo]\nsamples = 600000\nsprung_mass = { relative = 0.2 }",
     "expands to 1200000 runs"),
    ("[grid]\nsprung_mass = { relative = 0.2, points = 2000000 }", "points must be an integer"),
    ("[grid]\nroad_class = ['C']\nroad_seed = { range = [0, 2000000] }", "seeds wide"),
])
def test_size_is_checked_before_expanding(tmp_path: Path, text: str, needle: str) -> None:
    path = _write(tmp_path, 'scenario = "seed"\ncontrollers = ["passive", "lqr"]\n' + text)
    with pytest.raises(ScenarioError, match=needle) as info:
        sweep.load_sweep(path)
    assert "\n" not in str(info.value) and "1000000" in str(info.value)


def test_expansion_is_lazy(tmp_path: Path) -> None:
    import itertools

    text = ('scenario = "seed"\ncontrollers = ["passive"]\n[monte_carlo]\n'
            'samples = 500000\nsprung_mass = { relative = 0.2 }\n')
    sw = sweep.load_sweep(_write(tmp_path, text))
    assert sw.n_runs == 500000
    t0 = time.perf_counter()
    head = list(itertools.islice(sweep.iter_specs(sw), 5))
    assert time.perf_counter() - t0 < 5.0  # not 500000 specs
    assert [s["case"] for s in head] == [0, 1, 2, 3, 4]


def test_workers_cap() -> None:
    cores = os.cpu_count() or 1
    n, warning = sweep.cap_workers(100 * cores)
    assert n == sweep.WORKERS_PER_CORE * cores and str(100 * cores) in warning
    with pytest.raises(HalfcarError, match="--workers"):
        sweep.cap_workers(-1)


ROLL_SWEEP = """
scenario = "seed-roll"
controllers = ["passive", "lqr"]
duration = 2.0
x0 = [0, 0, 0, 0, 0, 0, 0, 0]
[grid]
road_class = ["B"]
antiroll_stiffness = [0.0, 20000.0]
"""


def test_a_roll_car_sweep_in_process_varies_its_own_fields(tmp_path: Path) -> None:
    """The fast twin of the Dask test below: the same runs through run_batch, no cluster."""
    sw = sweep.load_sweep(_write(tmp_path, ROLL_SWEEP))
    specs = sweep.expand(sw)
    assert {s["params"]["antiroll_stiffness"] for s in specs} == {0.0, 20000.0}
    assert all(s["road"]["track_width"] == 1.5 for s in specs)
    rows = sweep.run_batch(specs)
    assert [r["status"] for r in rows] == ["ok"] * 4
    bars = {r["spec"]["params"]["antiroll_stiffness"]: r["metrics"]["rms_roll"]
            for r in rows if r["spec"]["controller"] == "passive"}
    assert bars[20000.0] > 1.05 * bars[0.0]
    assert all("peak_travel_left" in r["metrics"] for r in rows)


@pytest.mark.slow  # starts a two-process Dask cluster (the fast twin is above)
def test_a_roll_car_sweep_varies_its_own_fields_on_two_coherent_tracks(tmp_path: Path,
                                                                        client) -> None:
    """Issue 11: the sweep takes the base scenario's vehicle and its fields."""
    text = ROLL_SWEEP
    sw = sweep.load_sweep(_write(tmp_path, text))
    specs = sweep.expand(sw)
    assert {s["params"]["antiroll_stiffness"] for s in specs} == {0.0, 20000.0}
    assert all(s["road"]["track_width"] == 1.5 for s in specs)
    db = tmp_path / "roll.sqlite"
    stats = sweep.run_sweep(sw, db, client=client)
    assert stats["ok"] == 4 and stats["failed"] == 0
    rows = sweep.read_runs(db)
    assert all("rms_roll" in r["metrics"] and "peak_travel_left" in r["metrics"] for r in rows)
    bars = {r["spec"]["params"]["antiroll_stiffness"]: r["metrics"]["rms_roll"]
            for r in rows if r["controller"] == "passive"}
    # The bar is applied: on a road whose tracks differ, a stiffer roll spring passes
    # more of the road's roll to the body (it is against cornering roll that bars help).
    assert bars[20000.0] > 1.05 * bars[0.0]
    # A pitch-car field is refused for the roll car, naming the class.
    bad = _write(tmp_path, text.replace("antiroll_stiffness", "cg_to_front"), "bad.toml")
    with pytest.raises(ScenarioError, match="RollCarParams field"):
        sweep.load_sweep(bad)
    out = tmp_path / "rep"
    sweep.report(db, out)
    assert "peak_travel_left" in (out / "report.md").read_text()
