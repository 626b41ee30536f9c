"""Offscreen rendering and video: the MP4 read back, the panes, the errors, the CLI."""

from __future__ import annotations

import gc
import os
import subprocess
import sys
import warnings
from pathlib import Path

import imageio_ffmpeg
import numpy as np
import pytest

import halfcar_mj  # noqa: F401  (chooses the GL backend before mujoco is imported)
from halfcar_mj import render
from halfcar_mj.errors import ParameterError, RenderError
from halfcar_mj.simulate import simulate

HALFCAR = Path(sys.executable).with_name("halfcar")


@pytest.fixture(scope="module")
def lqr():
    return simulate("lqr", "seed", duration=1.0)


@pytest.fixture(scope="module")
def passive():
    return simulate("passive", "seed", duration=1.0)


def _read(path: Path) -> tuple[dict, np.ndarray]:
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


def test_video_round_trip(tmp_path, lqr):
    out = render.render_video(lqr, tmp_path / "run.mp4", width=160, height=120, fps=20,
                              quiet=True)
    assert out == tmp_path / "run.mp4"
    assert sorted(os.listdir(tmp_path)) == ["run.mp4"]  # no temporary file left
    meta, video = _read(out)
    assert video.shape == (20, 120, 160, 3)  # 1 s at 20 fps
    assert meta["size"] == (160, 120)
    assert meta["fps"] == pytest.approx(20.0)
    assert "h264" in meta["codec"]
    assert meta.get("pix_fmt", "yuv420p").startswith("yuv420p")
    assert video.std() > 20  # not blank
    # The car moves (bounce, pitch, road): the picture changes.
    assert np.abs(video[0].astype(int) - video[-1].astype(int)).mean() > 1.0


def test_frames_array_and_overlay(lqr):
    plain = render.frames(lqr, width=160, height=120, fps=10, seconds=0.5, overlay=False,
                          label="")
    assert plain.shape == (5, 120, 160, 3) and plain.dtype == np.uint8
    shown = render.frames(lqr, width=160, height=120, fps=10, seconds=0.5)
    diff = np.abs(shown.astype(int) - plain.astype(int)).sum(axis=(0, 3))
    assert diff[-30:, :60].sum() > 0  # telemetry, bottom left
    assert diff[:25, -60:].sum() > 0  # controller label, top right
    # The iterator yields the same frames.
    again = np.stack(list(render.iter_frames(lqr, width=160, height=120, fps=10, seconds=0.5)))
    np.testing.assert_array_equal(again, shown)


def test_chase_camera_and_high_quality(lqr):
    side = render.frames(lqr, width=64, height=48, fps=4, seconds=0.25)
    chase = render.frames(lqr, width=64, height=48, fps=4, seconds=0.25, camera="chase",
                          quality="high")
    assert chase.shape == side.shape == (1, 48, 64, 3)
    assert np.abs(chase.astype(int) - side.astype(int)).mean() > 5


def test_compare_has_one_labelled_pane_per_controller(tmp_path, lqr, passive):
    runs = [lqr, passive]
    out = render.render_compare(runs, tmp_path / "cmp.mp4", width=320, height=240, fps=10,
                                seconds=0.6, quiet=True)
    meta, video = _read(out)
    assert video.shape == (6, 240, 320, 3)
    assert sorted(os.listdir(tmp_path)) == ["cmp.mp4"]

    # Two stacked panes of 320 x 119 with a 2 pixel gap.
    labelled = render.compare_frames(runs, width=320, height=240, fps=10, seconds=0.6,
                                     overlay=False)
    bare = render.compare_frames(runs, width=320, height=240, fps=10, seconds=0.6,
                                 overlay=False, labels=["", ""])
    diff = np.abs(labelled.astype(int) - bare.astype(int)).sum(axis=(0, 3))
    for y0 in (0, 121):
        pane = diff[y0 : y0 + 119]
        assert pane[:25, -80:].sum() > 0  # this pane's label, top right
        assert pane[30:, :].sum() == 0  # nothing else changed
    # Different controllers: the panes differ at the last frame (passive bounces more).
    top, bottom = bare[-1, :119].astype(int), bare[-1, 121:240].astype(int)
    assert np.abs(top - bottom).mean() > 0.5
    assert (bare[:, 119:121] == 0).all()  # the gap


def test_compare_grid_of_four(lqr, passive):
    video = render.compare_frames([lqr, passive, lqr, passive], width=320, height=240,
                                  fps=4, seconds=0.25)
    assert video.shape == (1, 240, 320, 3)
    assert (video[0, :, 159:161] == 0).all() and (video[0, 119:121] == 0).all()
    for y0 in (0, 121):
        for x0 in (0, 161):
            assert video[0, y0 : y0 + 119, x0 : x0 + 159].std() > 20
    with pytest.raises(ParameterError, match="labels"):
        render.compare_frames([lqr, passive], labels=["one"])


def test_unwritable_path_is_a_clear_error(tmp_path, lqr):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    with pytest.raises(RenderError) as info:
        render.render_video(lqr, blocker / "x.mp4", width=160, height=120, fps=10, quiet=True)
    message = str(info.value)
    assert "\n" not in message and str(blocker / "x.mp4") in message
    assert sorted(os.listdir(tmp_path)) == ["file"]


@pytest.mark.parametrize(
    ("options", "match"),
    [
        ({"width": 7}, "width must be even"),
        ({"height": 0}, "height must be an integer >= 1"),
        ({"width": 4000}, "offwidth=1920"),
        ({"fps": -1}, "fps must be"),
        ({"seconds": 0}, "seconds must be"),
        ({"camera": "top"}, "camera must be one of"),
        ({"quality": "ultra"}, "quality must be one of"),
    ],
)
def test_bad_options_are_clear_errors(tmp_path, lqr, options, match):
    opts = {"width": 160, "height": 120, "fps": 10, "seconds": 0.2, **options}
    with pytest.raises(ParameterError, match=match) as info:
        render.render_video(lqr, tmp_path / "x.mp4", quiet=True, **opts)
    assert "\n" not in str(info.value)
    assert os.listdir(tmp_path) == []


def test_failed_encoding_leaves_no_file(tmp_path, lqr):
    def broken():
        yield from render.iter_frames(lqr, width=64, height=48, fps=10, seconds=0.2)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        render.write_video(broken(), tmp_path / "x.mp4", fps=10)
    assert os.listdir(tmp_path) == []


def test_missing_gl_backend_is_one_line(monkeypatch, lqr):
    from mujoco.rendering.classic import gl_context

    class NoGL:
        def __init__(self, *args):
            raise RuntimeError("cannot initialise EGL")

    monkeypatch.setattr(gl_context, "GLContext", NoGL)
    with pytest.raises(RenderError, match="no offscreen OpenGL found") as info:
        render.frames(lqr, width=64, height=48, fps=4, seconds=0.25)
    assert "\n" not in str(info.value)


def test_bench_reports_ms_per_frame():
    numbers = render.bench(width=64, height=48, n_frames=3)
    for key in ("fast_render_ms", "fast_encode_ms", "high_render_ms", "high_encode_ms"):
        assert numbers[key] > 0


def test_cli_render(tmp_path):
    out = tmp_path / "x.mp4"
    cmd = [str(HALFCAR), "render", "--seconds", "0.5", "--width", "160", "--height", "120",
           "--fps", "10", "--out", str(out), "--quiet"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    assert proc.stdout.strip() == str(out)
    _, video = _read(out)
    assert video.shape == (5, 120, 160, 3)

    bad = tmp_path / "bad.mp4"
    cmd[cmd.index("160")] = "7"
    cmd[cmd.index(str(out))] = str(bad)
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "width" in lines[0] and "7" in lines[0]
    assert not bad.exists()
