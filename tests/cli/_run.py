"""Running ``halfcar`` as a subprocess, and the checks of what it leaves behind.

The one runner of the test suite (:func:`halfcar`), the check of a bad-input
exit (:func:`assert_usage_error`) and the readers of its outputs: video frames,
stored sweep runs, temporary files.
"""

from __future__ import annotations

import gc
import os
import sqlite3
import subprocess
import sys
import warnings
from pathlib import Path

import imageio_ffmpeg
import numpy as np

#: The installed console script (``halfcar``), as a new user runs it.
HALFCAR_SCRIPT = Path(sys.executable).with_name("halfcar")

#: A sweep of 6 runs of 0.3 s (two controllers, three body masses).
TINY_SWEEP = """
scenario = "seed"
controllers = ["passive", "lqr"]
duration = 0.3
[grid]
sprung_mass = { relative = [-0.1, 0.0, 0.1] }
"""
#: A sweep of 6 runs of 2 s (three controllers, two Monte-Carlo samples).
SMALL_SWEEP = """
scenario = "seed"
controllers = ["passive", "lqr", "skyhook"]
duration = 2.0
[grid]
road_class = ["C"]
speed = [15.0]
[monte_carlo]
samples = 2
seed = 7
sprung_mass = { relative = 0.2 }
road_seed = { range = [0, 100] }
"""


def halfcar(*args: str | Path, cwd: Path | None = None, timeout: float = 300,
            env: dict[str, str] | None = None, script: bool = False
            ) -> subprocess.CompletedProcess:
    """Run ``python -m halfcar_mj ARGS`` (``script``: the ``halfcar`` script) and capture it.

    ``env`` is added to this process's environment.
    """
    command = [str(HALFCAR_SCRIPT)] if script else [sys.executable, "-m", "halfcar_mj"]
    return subprocess.run([*command, *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=timeout,
                          env=None if env is None else {**os.environ, **env})


def assert_usage_error(proc: subprocess.CompletedProcess, *needles: str) -> str:
    """Exit code 2, exactly one line on stderr, no traceback; return that line."""
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert "Traceback" not in proc.stderr, proc.stderr
    assert "Exception ignored" not in proc.stderr, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    for text in needles:
        assert text in lines[0], (text, lines[0])
    return lines[0]


def part_files(*folders: Path) -> list[Path]:
    """Temporary ``.part`` files or folders left in ``folders`` (there should be none)."""
    return [p for f in folders if f.is_dir() for p in f.iterdir() if p.name.endswith(".part")]


def write_file(folder: Path, text: str, name: str = "sweep.toml") -> Path:
    """Write ``text`` to ``folder / name`` and return the path."""
    path = folder / name
    path.write_text(text)
    return path


def count_runs(db: Path) -> tuple[int, int]:
    """(rows, distinct keys) of the ``runs`` table of a sweep results file."""
    con = sqlite3.connect(str(db))
    try:
        return con.execute("SELECT count(*), count(DISTINCT key) FROM runs").fetchone()
    finally:
        con.close()


def read_video(path: Path) -> tuple[dict, np.ndarray]:
    """The metadata and the (F, H, W, 3) uint8 frames of a video file."""
    # imageio-ffmpeg leaves its pipes to the garbage collector: collect them here,
    # where their ResourceWarning is expected.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ResourceWarning)
        gen = imageio_ffmpeg.read_frames(str(path))
        try:
            meta = next(gen)
            w, h = meta["size"]
            video = np.stack([np.frombuffer(f, np.uint8).reshape(h, w, 3) for f in gen])
        finally:
            gen.close()
            del gen
            gc.collect()
    return meta, video
