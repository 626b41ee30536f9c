"""Running ``halfcar`` as a subprocess, and the checks of a bad-input exit."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path


def halfcar(*args: str, cwd: Path | None = None, timeout: float = 300
            ) -> subprocess.CompletedProcess:
    """Run ``python -m halfcar_mj ARGS`` and capture its output as text."""
    return subprocess.run([sys.executable, "-m", "halfcar_mj", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, timeout=timeout)


def assert_usage_error(proc: subprocess.CompletedProcess, *needles: str) -> str:
    """Exit code 2, exactly one line on stderr, no traceback; return that line."""
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert "Traceback" not in proc.stderr, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    for text in needles:
        assert text in lines[0], (text, lines[0])
    return lines[0]


def part_files(*folders: Path) -> list[Path]:
    """Temporary ``.part`` files or folders left in ``folders`` (there should be none)."""
    return [p for f in folders if f.is_dir() for p in f.iterdir() if p.name.endswith(".part")]
