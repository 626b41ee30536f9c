"""``halfcar sweep``: subprocess runs of the CLI (exit codes, one-line errors, resume, locks)."""

from __future__ import annotations

import fcntl
import os
import signal
import socket
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from halfcar_mj import sweep
from tests.cli._run import SMALL_SWEEP, TINY_SWEEP, assert_usage_error
from tests.cli._run import count_runs as _count
from tests.cli._run import halfcar as _cli
from tests.cli._run import write_file as _write


def _one_error_line(proc: subprocess.CompletedProcess) -> str:
    line = assert_usage_error(proc)
    assert line.startswith("halfcar sweep: error: ")
    return line


#: How long a sweep may take to store its first run: the local Dask workers start,
#: import the package and, with a cold numba cache, compile its kernels first (40-55 s
#: measured on a loaded 2-core box, warm or cold).
FIRST_RUN_SECONDS = 600.0


def _wait_for_first_run(proc: subprocess.Popen, db: Path) -> None:
    """Return once ``db`` holds a run, while ``proc`` still works; fail otherwise.

    Only then is the sweep past the start of its workers, during which a Ctrl-C
    is ignored by design (the workers are spawned then and inherit the ignored
    SIGINT), and inside the loop that stores the batches.
    """
    deadline = time.monotonic() + FIRST_RUN_SECONDS
    while proc.poll() is None:
        try:
            if db.exists() and _count(db)[0] > 0:
                return
        except sqlite3.OperationalError:  # the file exists, its tables not yet
            pass
        assert time.monotonic() < deadline, f"no run stored within {FIRST_RUN_SECONDS:g} s"
        time.sleep(0.02)
    raise AssertionError(f"the sweep ended (exit {proc.returncode}) before it could be "
                         "interrupted")


SMALL = SMALL_SWEEP

TINY = TINY_SWEEP


def test_cli_refuses_malformed_sweep(tmp_path: Path) -> None:
    path = _write(tmp_path, 'scenario = "seed"\ncontrollers = ["lqr"]\nspeeds = [1.0]\n')
    proc = _cli("sweep", str(path), "--out", str(tmp_path / "r.sqlite"), "--quiet",
                cwd=tmp_path, timeout=60)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "'speeds'" in lines[0] and "sweep.toml" in lines[0]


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


@pytest.mark.slow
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


@pytest.mark.slow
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
sprung_mass = { relative = 0.2 }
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
        _wait_for_first_run(proc, db)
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


@pytest.mark.slow
def test_ctrl_c_mid_sweep_prints_one_line_and_resumes(tmp_path: Path) -> None:
    text = """
scenario = "seed"
controllers = ["passive", "lqr"]
duration = 8.0  # runs long enough that the sweep is still at work when the SIGINT comes
batch_size = 3
[grid]
road_class = ["B"]
[monte_carlo]
samples = 120
sprung_mass = { relative = 0.2 }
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
        # The SIGINT must find the sweep storing batches, not starting its workers (where
        # it is ignored). It used to go after 120 s whether a run was stored or not: on a
        # slow start (cold numba cache, a loaded box) it was then lost (no exit within
        # 60 s) or found no run stored.
        _wait_for_first_run(proc, db)
        os.killpg(proc.pid, signal.SIGINT)
        _out, err = proc.communicate(timeout=180)  # closing the workers: seconds
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=30)
    assert proc.returncode == 130, (proc.returncode, err, _count(db))
    lines = err.strip().splitlines()
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert len(lines) <= 2 and lines[-1] == "halfcar sweep: interrupted", err
    partial, distinct = _count(db)
    assert 0 < partial < expected and partial == distinct

    # The rerun finishes the sweep.
    before = {r["key"]: r["finished_at"] for r in sweep.read_runs(db)}
    done = _cli(*cmd[3:], cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert f"{partial} already stored, {expected - partial} new" in done.stdout
    assert _count(db) == (expected, expected)
    after = {r["key"]: r["finished_at"] for r in sweep.read_runs(db)}
    assert {k: after[k] for k in before} == before
    assert set(after) == {s["key"] for s in sweep.expand(sweep.load_sweep(path))}
    assert all(r["status"] == "ok" for r in sweep.read_runs(db))


@pytest.mark.parametrize(("body", "needles"), [
    ("[monte_carlo]\nsamples = 100000000\nsprung_mass = { relative = 0.2 }",
     ["200000000 runs", "CPU hours", "limit is 1000000 runs"]),
    ("[monte_carlo]\nsamples = 1e8\nsprung_mass = { relative = 0.2 }",
     ["samples must be an integer", "100000000.0"]),
    ("[grid]\nsprung_mass = { relative = 0.2, points = 100000000 }",
     ["points must be an integer <= 1000000", "100000000"]),
    ("[grid]\nsprung_mass = { relative = 0.2, points = 1000 }\n"
     "spring_stiffness = { relative = 0.2, points = 1000 }",
     ["2000000 runs", "limit is 1000000 runs"]),
    ("[grid]\nroad_class = ['C']\nroad_seed = { range = [0, 1000000000000] }",
     ["road_seed range must be at most 1000000 seeds wide"]),
])
def test_huge_sweeps_are_refused_before_expanding(tmp_path: Path, body: str,
                                                  needles: list[str]) -> None:
    path = _write(tmp_path, 'scenario = "seed"\ncontrollers = ["passive", "lqr"]\n' + body)
    t0 = time.monotonic()
    proc = _cli("sweep", str(path), "--out", str(tmp_path / "r.sqlite"), "--quiet",
                cwd=tmp_path, timeout=60)
    line = _one_error_line(proc)
    assert time.monotonic() - t0 < 30
    for needle in needles:
        assert needle in line
    assert not (tmp_path / "r.sqlite").exists()


@pytest.mark.slow
def test_workers_are_capped_with_one_warning_line(tmp_path: Path) -> None:
    path = _write(tmp_path, TINY)
    db = tmp_path / "r.sqlite"
    specs = sweep.expand(sweep.load_sweep(path))
    con = sweep.connect(db)
    try:  # every run stored already (in-process), so no cluster is started
        sweep.record_sweep(con, sweep.load_sweep(path))
        sweep.store_rows(con, sweep.run_batch(specs))
    finally:
        con.close()
    cap = 2 * (os.cpu_count() or 1)
    proc = _cli("sweep", "run", str(path), "--out", str(db), "--workers", "100", "--quiet",
                cwd=tmp_path, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.strip().splitlines() == [
        f"halfcar sweep: warning: --workers 100 is more than 2 x {os.cpu_count()} cores; "
        f"using {cap}"]
    assert f"all {len(specs)} runs already stored" in proc.stdout
    assert sweep.cap_workers(100)[0] == cap and sweep.cap_workers(1) == (1, None)


@pytest.mark.slow
def test_a_different_definition_is_refused_unless_added(tmp_path: Path) -> None:
    path = _write(tmp_path, TINY)
    db = tmp_path / "r.sqlite"
    first = sweep.load_sweep(path)
    con = sweep.connect(db)
    try:
        assert sweep.record_sweep(con, first)
        sweep.store_rows(con, sweep.run_batch(sweep.expand(first)), first.definition_hash)
    finally:
        con.close()
    before = db.read_bytes()
    edited = _write(tmp_path, TINY.replace("duration = 0.3", "duration = 0.2"), "edited.toml")
    line = _one_error_line(_cli("sweep", str(edited), "--out", str(db), "--quiet",
                                cwd=tmp_path, timeout=60))
    assert "--add" in line and "edited.toml" in line and first.definition_hash[:12] in line
    assert _count(db) == (6, 6) and db.read_bytes() == before
    # A comment or a batch size is not a different definition.
    same = _write(tmp_path, "# a comment\nbatch_size = 2\n" + TINY, "same.toml")
    proc = _cli("sweep", str(same), "--out", str(db), "--quiet", cwd=tmp_path, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert "all 6 runs already stored" in proc.stdout

    # With --add the edited sweep is a second sweep of the file; reports keep them apart.
    other = sweep.load_sweep(edited)
    con = sweep.connect(db)
    try:
        assert sweep.record_sweep(con, other, add=True)
        sweep.store_rows(con, sweep.run_batch(sweep.expand(other)), other.definition_hash)
    finally:
        con.close()
    proc = _cli("sweep", "report", str(db), "--out", str(tmp_path / "rep"), cwd=tmp_path,
                timeout=60)
    assert proc.returncode == 0, proc.stderr
    md = (tmp_path / "rep" / "report.md").read_text()
    assert md.count("## Sweep ") == 2
    assert first.definition_hash[:12] in md and other.definition_hash[:12] in md
    assert "| lqr | J | 3 |" in md and "| lqr | J | 6 |" not in md
    proc = _cli("sweep-report", str(db), "--out", str(tmp_path / "rep2"), cwd=tmp_path,
                timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "rep2" / "report.md").read_text() == md


@pytest.mark.slow
def test_two_sweep_processes_on_one_file(tmp_path: Path) -> None:
    text = """
scenario = "seed"
controllers = ["passive", "lqr"]
duration = 4.0
batch_size = 2
[grid]
road_class = ["B"]
[monte_carlo]
samples = 150
sprung_mass = { relative = 0.2 }
"""
    # Enough work (300 runs) that the first process is still writing when the second
    # starts, now that sweep tasks run on the batch.
    path = _write(tmp_path, text)
    expected = len(sweep.expand(sweep.load_sweep(path)))
    db = tmp_path / "r.sqlite"
    args = [str(path), "--out", str(db), "--workers", "1", "--quiet"]
    first = subprocess.Popen([sys.executable, "-m", "halfcar_mj", "sweep", "run", *args],
                             cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and first.poll() is None:
            try:
                if db.exists() and _count(db)[0] > 0:
                    break
            except sqlite3.OperationalError:
                pass
            time.sleep(0.02)
        assert first.poll() is None, "the first sweep ended before the second started"
        # The first process holds the writer lock: the second is refused at once.
        with open(db.with_name(db.name + ".lock"), "a") as fh:
            with pytest.raises(BlockingIOError):
                fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        second = _cli("sweep", *args, cwd=tmp_path, timeout=60)
        line = _one_error_line(second)
        assert "being written by another halfcar sweep" in line and second.stdout == ""
        out, err = first.communicate(timeout=180)
    finally:
        if first.poll() is None:
            os.killpg(first.pid, signal.SIGKILL)
            first.communicate(timeout=30)  # also closes its pipes
    assert first.returncode == 0, err
    assert f"{expected} new ({expected} ok, 0 failed)" in out
    assert _count(db) == (expected, expected)
    again = _cli("sweep", *args, cwd=tmp_path, timeout=60)
    assert again.returncode == 0 and f"all {expected} runs already stored" in again.stdout
