"""``halfcar render`` and ``compare --video`` on every vehicle; ``--camera`` per model."""

from __future__ import annotations

import os

import pytest

from tests.cli._run import assert_usage_error, halfcar
from tests.cli.test_render_cli import _frames


@pytest.mark.slow
@pytest.mark.parametrize(("scenario", "camera"), [("quarter-bump", None), ("seed-roll", None),
                                                  ("full-bump", None), ("full-bump", "front")])
def test_render_every_vehicle(tmp_path, scenario, camera):
    out = tmp_path / "x.mp4"
    flags = ["--camera", camera] if camera else []
    proc = halfcar("render", "--scenario", scenario, "--seconds", "0.5", "--width", "160",
                   "--height", "120", "--fps", "10", "--out", out, "--quiet", *flags)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    assert proc.stdout.strip() == str(out)
    video = _frames(out)
    assert video.shape == (5, 120, 160, 3)
    assert abs(video[0].astype(int) - video[-1]).mean() > 0.5  # the picture moves
    assert sorted(os.listdir(tmp_path)) == ["x.mp4"]


@pytest.mark.parametrize(("command", "scenario", "vehicle"), [
    ("render", "seed", "pitch"),
    pytest.param("render", "quarter-bump", "quarter", marks=pytest.mark.slow),
    pytest.param("compare", "seed", "pitch", marks=pytest.mark.slow),
    pytest.param("compare", "full-bump", "quarter", marks=pytest.mark.slow)])
def test_front_camera_is_refused_where_the_model_lacks_it(tmp_path, command, scenario,
                                                          vehicle):
    out = tmp_path / ("x.mp4" if command == "render" else "report")
    flags = ["--video"] if command == "compare" else []
    if command == "compare" and vehicle == "quarter":
        flags += ["--vehicle", "quarter"]
    proc = halfcar(command, "--scenario", scenario, "--camera", "front", "--out", out, *flags)
    assert_usage_error(proc, "camera 'front'", f"{vehicle} car", "side, chase")
    assert os.listdir(tmp_path) == []  # nothing simulated or written


@pytest.mark.slow
def test_compare_video_of_the_full_car(tmp_path):
    out = tmp_path / "report"
    proc = halfcar("compare", "--scenario", "full-bump", "--controllers", "passive,lqr",
                   "--video", "--seconds", "0.5", "--width", "320", "--height", "240",
                   "--fps", "10", "--quiet", "--out", out)
    assert proc.returncode == 0, proc.stderr
    video = _frames(out / "compare.mp4")
    assert video.shape == (5, 240, 320, 3)
    assert (out / "poster.png").is_file()
