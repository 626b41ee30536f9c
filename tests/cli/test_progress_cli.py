"""Progress as a terminal sees it: the CLI's stderr on a pseudo-terminal."""

from __future__ import annotations

import os
import pty
import subprocess
import sys
import threading
from pathlib import Path

import pytest

TINY = """
scenario = "seed"
controllers = ["passive"]
duration = 0.3
[grid]
sprung_mass = { relative = [-0.1, 0.1] }
"""


def _on_a_terminal(args: list[str], cwd: Path, timeout: float = 300) -> tuple[int, str, str]:
    """Run ``halfcar ARGS`` with stderr on a pty; return (exit code, stdout, terminal text)."""
    master, slave = pty.openpty()
    chunks: list[bytes] = []

    def read() -> None:
        while True:
            try:
                data = os.read(master, 4096)
            except OSError:  # EIO: the other side is closed
                return
            if not data:
                return
            chunks.append(data)

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    try:
        proc = subprocess.run([sys.executable, "-m", "halfcar_mj", *args], cwd=cwd,
                              stdout=subprocess.PIPE, stderr=slave, text=True, timeout=timeout,
                              env={**os.environ, "COLUMNS": "100", "LINES": "20"})
    finally:
        os.close(slave)
        reader.join(timeout=10)
        os.close(master)
    return proc.returncode, proc.stdout, b"".join(chunks).decode(errors="replace")


@pytest.mark.slow
def test_sweep_shows_the_dask_start_up_and_a_bar_on_a_terminal(tmp_path: Path) -> None:
    path = tmp_path / "tiny.toml"
    path.write_text(TINY)
    rc, out, tty = _on_a_terminal(["sweep", str(path), "--out", str(tmp_path / "r.sqlite"),
                                   "--workers", "1"], tmp_path)
    assert rc == 0, tty
    assert "halfcar: starting 1 local Dask worker ... done (" in tty
    assert "2/2" in tty  # the run bar reached its end
    assert "2 new (2 ok, 0 failed)" in out


@pytest.mark.slow
def test_quiet_shows_nothing_on_a_terminal(tmp_path: Path) -> None:
    path = tmp_path / "tiny.toml"
    path.write_text(TINY)
    rc, out, tty = _on_a_terminal(["sweep", str(path), "--out", str(tmp_path / "r.sqlite"),
                                   "--workers", "1", "--quiet"], tmp_path)
    assert rc == 0, tty
    assert tty == "" and "2 new" in out


@pytest.mark.slow
def test_tune_shows_its_run_bar_on_a_terminal(tmp_path: Path) -> None:
    rc, out, tty = _on_a_terminal(["tune", "fuzzy", "--maxiter", "1"], tmp_path)
    assert rc == 0, tty
    assert "tune fuzzy on seed" in tty and "run" in tty
    assert "tuned / default J" in out
