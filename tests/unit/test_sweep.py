"""Tests of halfcar_mj.sweep: file format, expansion, Dask execution, SQLite resume, report."""

from __future__ import annotations

import csv
import logging
import math
import os
import signal
import socket
import sqlite3
import subprocess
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


def _write(tmp_path: Path, text: str, name: str = "sweep.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _count(db: Path) -> tuple[int, int]:
    con = sqlite3.connect(str(db))
    try:
        return con.execute("SELECT count(*), count(DISTINCT key) FROM runs").fetchone()
    finally:
        con.close()


def _cli(*args: str, cwd: Path, timeout: float = 180.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "halfcar_mj", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=timeout)


SMALL = """
scenario = "seed"
controllers = ["passive", "lqr", "skyhook"]
duration = 2.0
[grid]
road_class = ["C"]
speed = [15.0]
[monte_carlo]
samples = 2
seed = 7
body_mass = { relative = 0.2 }
road_seed = { range = [0, 100] }
"""


@pytest.fixture(scope="module")
def client():
    """A real local cluster (2 worker processes) shared by the tests that run sweeps."""
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None, silence_logs=logging.CRITICAL) as cluster, \
            Client(cluster) as c:
        yield c


# ------------------------------------------------------------------ format and expansion


def test_shipped_sweeps_parse_and_expand() -> None:
    names = sweep.shipped_sweeps()
    assert {"robustness", "roads"} <= set(names)
    rob = sweep.expand(sweep.load_sweep("robustness"))
    ctrls = sweep.load_sweep("robustness").controllers
    assert len(rob) == 200 * len(ctrls)
    masses = [s["params"]["body_mass"] for s in rob]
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
body_mass = { relative = 0.1, points = 3 }
tire_stiffness = [100000.0, 200000.0]
speed = { range = [5.0, 10.0], points = 2 }
"""
    specs = sweep.expand(sweep.load_sweep(_write(tmp_path, text)))
    assert len(specs) == 3 * 2 * 2
    assert sorted({s["params"]["body_mass"] for s in specs}) == pytest.approx([1170, 1300, 1430])
    assert {s["speed"] for s in specs} == {5.0, 10.0}
    assert all(s["design_params"] == s["params"] for s in specs)
    assert all(s["road"] == dict(load_scenario("seed").road_spec) for s in specs)
    assert {s["swept"]["rear_tire_stiffness"] for s in specs} == {100000.0, 200000.0}
    assert all(s["scenario"]["x0"] == [0.01] + [0.0] * 7 for s in specs)


@pytest.mark.parametrize(("text", "needle"), [
    ("controlers = ['lqr']", "'controlers'"),
    ("duration = 'long'", "duration"),
    ("[grid]\nbody_mas = [1000.0]", "'body_mas'"),
    ("[grid]\nbody_mass = 'x'", "body_mass"),
    ("[monte_carlo]\nbody_mass = { relative = 0.2 }", "samples"),
    ("[monte_carlo]\nsamples = 3\nbody_mass = { relativ = 0.2 }", "'relativ'"),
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


def test_cli_refuses_malformed_sweep(tmp_path: Path) -> None:
    path = _write(tmp_path, 'scenario = "seed"\ncontrollers = ["lqr"]\nspeeds = [1.0]\n')
    proc = _cli("sweep", str(path), "--out", str(tmp_path / "r.sqlite"), "--quiet",
                cwd=tmp_path, timeout=60)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "'speeds'" in lines[0] and "sweep.toml" in lines[0]


# --------------------------------------------------------------------------- execution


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


def test_failed_draws_are_stored_and_resume_skips(tmp_path: Path, client) -> None:
    text = """
scenario = "seed"
controllers = ["passive", "lqr"]
duration = 1.0
[grid]
front_tire_stiffness = [0.0, 150000.0]
body_mass = { relative = [-1.5, 0.0] }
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
    assert any("body_mass must be > 0" in r["error"] for r in failed)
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
                               "body_mass", "J", "error"} <= set(runs[0])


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
body_mass = { relative = [-1.5, 0.0] }
"""
    specs = sweep.expand(sweep.load_sweep(_write(tmp_path, text, "small.toml")))
    db = tmp_path / "small.sqlite"
    con = sweep.connect(db)
    try:
        sweep._store(con, sweep.run_batch(specs))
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


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_port(port: int, proc: subprocess.Popen, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"dask scheduler exited with {proc.returncode}")
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.5):
                return
        except OSError:
            time.sleep(0.1)
    raise TimeoutError(f"dask scheduler did not listen on port {port}")


def _stop(proc: subprocess.Popen | None) -> None:
    if proc is None or proc.poll() is not None:
        return
    try:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=15)
    except (subprocess.TimeoutExpired, ProcessLookupError):
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait(timeout=15)


def test_sweep_through_a_running_scheduler(tmp_path: Path) -> None:
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    scheduler = worker = None
    try:
        scheduler = subprocess.Popen(
            [sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1", "--port",
             str(port), "--no-dashboard"], cwd=tmp_path, stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL, start_new_session=True)
        _wait_port(port, scheduler)
        worker = subprocess.Popen(
            [sys.executable, "-m", "dask", "worker", address, "--nworkers", "1", "--nthreads",
             "1", "--host", "127.0.0.1", "--no-dashboard"], cwd=tmp_path,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        db = tmp_path / "r.sqlite"
        proc = _cli("sweep", str(_write(tmp_path, SMALL)), "--out", str(db), "--scheduler",
                    address, "--quiet", cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr
        assert "6 new (6 ok, 0 failed)" in proc.stdout
        assert _count(db) == (6, 6)
        assert all(r["status"] == "ok" for r in sweep.read_runs(db))
    finally:
        _stop(worker)
        _stop(scheduler)


def test_sigkill_mid_sweep_resumes_without_loss_or_duplicates(tmp_path: Path) -> None:
    text = """
scenario = "seed"
controllers = ["passive", "lqr"]
duration = 2.0
batch_size = 3
[grid]
road_class = ["B"]
[monte_carlo]
samples = 60
body_mass = { relative = 0.2 }
"""
    path = _write(tmp_path, text)
    expected = len(sweep.expand(sweep.load_sweep(path)))
    assert expected == 120
    db = tmp_path / "r.sqlite"
    cmd = [sys.executable, "-m", "halfcar_mj", "sweep", str(path), "--out", str(db),
           "--workers", "2", "--quiet"]
    proc = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        seen = 0
        while time.monotonic() < deadline and proc.poll() is None:
            try:
                seen = _count(db)[0] if db.exists() else 0
            except sqlite3.OperationalError:
                seen = 0
            if seen > 0:
                break
            time.sleep(0.02)
        assert proc.poll() is None, "the sweep ended before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)
        os.killpg(proc.pid, signal.SIGKILL)  # the LocalCluster's nannies and workers too
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    partial, distinct = _count(db)
    assert 0 < partial < expected and partial == distinct
    before = {r["key"]: r["finished_at"] for r in sweep.read_runs(db)}

    done = _cli(*cmd[3:], cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert f"{partial} already stored" in done.stdout
    assert _count(db) == (expected, expected)
    after = {r["key"]: r["finished_at"] for r in sweep.read_runs(db)}
    assert {k: after[k] for k in before} == before  # the stored runs were not redone
    assert set(after) == {s["key"] for s in sweep.expand(sweep.load_sweep(path))}
    assert all(r["status"] == "ok" for r in sweep.read_runs(db))


def test_ctrl_c_mid_sweep_prints_one_line_and_resumes(tmp_path: Path, client) -> None:
    text = """
scenario = "seed"
controllers = ["passive", "lqr"]
duration = 2.0
batch_size = 3
[grid]
road_class = ["B"]
[monte_carlo]
samples = 20
body_mass = { relative = 0.2 }
"""
    path = _write(tmp_path, text)
    expected = len(sweep.expand(sweep.load_sweep(path)))
    db = tmp_path / "r.sqlite"
    cmd = [sys.executable, "-m", "halfcar_mj", "sweep", str(path), "--out", str(db),
           "--workers", "2", "--quiet"]
    # A new session: the SIGINT goes to the whole process group, as a terminal's Ctrl-C.
    proc = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            try:
                if db.exists() and _count(db)[0] > 0:
                    break
            except sqlite3.OperationalError:
                pass
            time.sleep(0.02)
        assert proc.poll() is None, "the sweep ended before it could be interrupted"
        os.killpg(proc.pid, signal.SIGINT)
        _out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=30)
    assert proc.returncode == 130, err
    lines = err.strip().splitlines()
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert len(lines) <= 2 and lines[-1] == "halfcar sweep: interrupted", err
    partial, distinct = _count(db)
    assert 0 < partial < expected and partial == distinct

    # The rerun (on the shared cluster, to save a cluster start-up) finishes the sweep.
    before = {r["key"]: r["finished_at"] for r in sweep.read_runs(db)}
    stats = sweep.run_sweep(sweep.load_sweep(path), db, client=client)
    assert stats["skipped"] == partial and stats["ok"] == expected - partial
    assert _count(db) == (expected, expected)
    after = {r["key"]: r["finished_at"] for r in sweep.read_runs(db)}
    assert {k: after[k] for k in before} == before
    assert set(after) == {s["key"] for s in sweep.expand(sweep.load_sweep(path))}
    assert all(r["status"] == "ok" for r in sweep.read_runs(db))


def test_batch_size_spreads_and_bounds_work() -> None:
    specs = sweep.expand(sweep.load_sweep("robustness"))
    size = sweep.batch_size(specs, 2)
    assert 1 <= size <= math.ceil(len(specs) / 8)
    assert sweep.batch_size(specs[:6], 2) == 1
    assert sweep.batch_size(specs, 2, requested=7) == 7
    assert np.isfinite(size)
