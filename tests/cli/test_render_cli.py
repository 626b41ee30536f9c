"""``halfcar render`` (and GL set-up) as a new user runs it: exit codes, one-line errors."""

from __future__ import annotations

import ctypes.util
import os
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from tests.cli._run import HALFCAR_SCRIPT, assert_usage_error, halfcar, read_video


def _run(args, env=None, timeout=180):
    return halfcar(*args, env=env, timeout=timeout, script=True)


def _frames(path: Path) -> np.ndarray:
    return read_video(path)[1]


def test_render_writes_the_video(tmp_path):
    out = tmp_path / "x.mp4"
    proc = _run(["render", "--seconds", "0.5", "--width", "160", "--height", "120",
                 "--fps", "10", "--out", str(out), "--quiet"])
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    assert proc.stdout.strip() == str(out)
    assert _frames(out).shape == (5, 120, 160, 3)
    assert sorted(os.listdir(tmp_path)) == ["x.mp4"]


@pytest.mark.parametrize(
    ("flags", "words"),
    [
        (["--width", "7"], ["width", "7"]),
        (["--fps", "100000", "--seconds", "1"], ["fps", "100000", "240"]),
        (["--width", "100000"], ["width", "100000", "1920"]),
        (["--height", "100000"], ["height", "100000", "1080"]),
        (["--exaggerate", "0"], ["exaggerate", "0"]),
        (["--format", "gif"], [".gif", "x.mp4"]),
    ],
)
def test_bad_flags_are_one_line_and_write_nothing(tmp_path, flags, words):
    t0 = time.perf_counter()
    proc = _run(["render", *flags, "--out", str(tmp_path / "x.mp4")])
    assert_usage_error(proc, *words)
    assert os.listdir(tmp_path) == []
    assert time.perf_counter() - t0 < 60  # refused before simulating or rendering


def test_help_needs_no_gl():
    proc = _run(["--help"], env={"MUJOCO_GL": "nonsense"})
    assert proc.returncode == 0, proc.stderr
    assert "usage: halfcar" in proc.stdout and proc.stderr == ""
    proc = _run(["scenarios"], env={"MUJOCO_GL": "nonsense"})
    assert proc.returncode == 0 and "seed" in proc.stdout


def test_invalid_mujoco_gl_is_one_line_when_rendering(tmp_path):
    proc = _run(["render", "--seconds", "0.2", "--out", str(tmp_path / "x.mp4")],
                env={"MUJOCO_GL": "nonsense"})
    assert_usage_error(proc, "MUJOCO_GL", "nonsense")
    assert os.listdir(tmp_path) == []


@pytest.mark.skipif(bool(ctypes.util.find_library("OSMesa")), reason="OSMesa is installed")
def test_osmesa_without_the_library_is_one_line(tmp_path):
    proc = _run(["render", "--seconds", "0.2", "--out", str(tmp_path / "x.mp4")],
                env={"MUJOCO_GL": "osmesa"})
    assert_usage_error(proc, "OSMesa")
    assert os.listdir(tmp_path) == []


def _size(path: Path) -> int:
    """Bytes in a file that may vanish meanwhile (0 then)."""
    try:
        return path.stat().st_size
    except FileNotFoundError:
        return 0


@pytest.mark.slow
def test_sigterm_during_render_leaves_no_file(tmp_path):
    out = tmp_path / "x.mp4"
    proc = subprocess.Popen(
        [str(HALFCAR_SCRIPT), "render", "--seconds", "6", "--width", "320", "--height", "240",
         "--out", str(out), "--quiet"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    try:
        deadline = time.monotonic() + 120
        # The encoder's temporary file, once it holds data: the empty probe files
        # that check the folder is writable come and go before the signal handler.
        while not any(_size(p) > 0 for p in tmp_path.iterdir() if p.name.endswith(".part")):
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline
            time.sleep(0.05)
        time.sleep(0.3)  # frames are being encoded
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert err.strip().splitlines() == ["halfcar render: interrupted"]
    assert os.listdir(tmp_path) == []


def test_render_gif_with_poster_slowmo_and_exaggeration(tmp_path):
    from PIL import Image

    out, png = tmp_path / "clip.gif", tmp_path / "poster.png"
    proc = _run(["render", "--seconds", "0.6", "--width", "160", "--height", "120",
                 "--fps", "10", "--out", str(out), "--poster", str(png), "--slowmo",
                 "--exaggerate", "3", "--layout", "beside", "--quiet"])
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == [str(out), str(png)]
    assert sorted(os.listdir(tmp_path)) == ["clip.gif", "poster.png"]
    with Image.open(out) as image:
        assert image.format == "GIF" and image.size == (160, 120) and image.n_frames == 6
    with Image.open(png) as image:
        assert image.size == (160, 120)


def test_bad_poster_name_is_refused_before_rendering(tmp_path):
    proc = _run(["render", "--seconds", "0.2", "--out", str(tmp_path / "x.mp4"),
                 "--poster", str(tmp_path / "p.jpg")])
    assert_usage_error(proc, "poster", ".png")
    assert os.listdir(tmp_path) == []
