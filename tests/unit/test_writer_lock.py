"""The results file's writer lock: gone after a clean exit, stale after a crash, taken over."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from halfcar_mj.errors import HalfcarError
from halfcar_mj.sweep import store


def _lock(db: Path) -> Path:
    return db.with_name(db.name + ".lock")


def test_lock_is_removed_after_a_clean_exit(tmp_path: Path) -> None:
    db = tmp_path / "r.sqlite"
    with store.writer_lock(db) as lock:
        assert lock == _lock(db)
        assert lock.read_text().strip() == str(os.getpid())
    assert not _lock(db).exists()
    assert os.listdir(tmp_path) == []


def test_lock_is_removed_when_the_block_raises(tmp_path: Path) -> None:
    db = tmp_path / "r.sqlite"
    with pytest.raises(KeyboardInterrupt), store.writer_lock(db):
        raise KeyboardInterrupt
    assert not _lock(db).exists()


_HOLD = textwrap.dedent("""
    import os, signal, sys, time
    from halfcar_mj.sweep import store
    with store.writer_lock(sys.argv[1]):
        print("locked", flush=True)
        if sys.argv[2] == "crash":
            os.kill(os.getpid(), signal.SIGKILL)
        time.sleep(60)
""")


def _holder(db: Path, mode: str) -> subprocess.Popen:
    proc = subprocess.Popen([sys.executable, "-c", _HOLD, str(db), mode], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "locked", proc.stderr.read()
    return proc


def test_a_crash_leaves_a_stale_lock_that_the_next_writer_takes_over(tmp_path: Path) -> None:
    db = tmp_path / "r.sqlite"
    proc = _holder(db, "crash")
    assert proc.wait(timeout=60) == -signal.SIGKILL
    proc.stdout.close()
    proc.stderr.close()
    lock = _lock(db)
    assert lock.read_text().strip() == str(proc.pid)  # left behind, naming the dead writer
    notes: list[str] = []
    with store.writer_lock(db, note=notes.append):
        assert lock.read_text().strip() == str(os.getpid())
    assert len(notes) == 1
    assert f"left by process {proc.pid}, which is not running: taking it over" in notes[0]
    assert not lock.exists()


def test_a_stale_lock_note_is_one_line_on_stderr(tmp_path: Path, capsys) -> None:
    db = tmp_path / "r.sqlite"
    _lock(db).write_text("999999999\n")  # no such PID (above the kernel's pid_max)
    with store.writer_lock(db):
        pass
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith("halfcar: note: ") and "999999999" in err and "not running" in err


def test_a_live_writer_is_refused_with_its_pid(tmp_path: Path) -> None:
    db = tmp_path / "r.sqlite"
    proc = _holder(db, "hold")
    try:
        with pytest.raises(HalfcarError, match=rf"being written by another halfcar league "
                                               rf"\(PID {proc.pid}\)"), \
                store.writer_lock(db, "halfcar league"):
            pass  # pragma: no cover
        assert _lock(db).exists()  # the refused process leaves the holder's lock alone
    finally:
        proc.kill()
        proc.communicate(timeout=30)
