"""Offscreen rendering and video: the MP4 read back, the panes, the errors, the CLI."""

from __future__ import annotations

import os

import imageio_ffmpeg
import numpy as np
import pytest

import halfcar_mj  # noqa: F401  (chooses the GL backend before mujoco is imported)
from halfcar_mj import render
from halfcar_mj.errors import ParameterError, RenderError
from halfcar_mj.simulate import simulate
from tests.cli._run import read_video as _read


@pytest.fixture(scope="module")
def lqr():
    return simulate("lqr", "seed", duration=1.0)


@pytest.fixture(scope="module")
def passive():
    return simulate("passive", "seed", duration=1.0)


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
    assert diff[-45:, :60].sum() > 0  # telemetry, bottom left
    assert diff[:25, -60:].sum() > 0  # controller label, top right
    # The iterator yields the same frames.
    again = np.stack(list(render.iter_frames(lqr, width=160, height=120, fps=10, seconds=0.5,
                                             layout="none")))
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
                                     overlay=False, layout="none")
    bare = render.compare_frames(runs, width=320, height=240, fps=10, seconds=0.6,
                                 overlay=False, labels=["", ""], layout="none")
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
                                  fps=4, seconds=0.25, layout="none")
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
        ({"width": 71}, "width must be even"),
        ({"height": 0}, "height must be an integer >= 16"),
        ({"width": 4000}, "offwidth=1920"),
        ({"width": 160.0}, "width must be an integer, got 160.0"),
        ({"fps": 1e5}, "fps must be <= 240"),
        ({"exaggerate": 0.5}, "exaggerate must be >= 1"),
        ({"layout": "left"}, "layout must be one of"),
        ({"quiet": "no"}, "quiet must be true or false"),
        ({"fps": -1}, "fps must be"),
        ({"seconds": 0}, "seconds must be"),
        ({"camera": "top"}, "camera must be one of"),
        ({"quality": "ultra"}, "quality must be one of"),
    ],
)
def test_bad_options_are_clear_errors(tmp_path, lqr, options, match):
    opts = {"width": 160, "height": 120, "fps": 10, "seconds": 0.2, "quiet": True, **options}
    with pytest.raises(ParameterError, match=match) as info:
        render.render_video(lqr, tmp_path / "x.mp4", **opts)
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
            self.half_made = True
            raise RuntimeError("cannot initialise EGL")

        def __del__(self):  # as mujoco.osmesa's context does when __init__ failed
            raise AttributeError("'GLContext' object has no attribute '_context'")

    monkeypatch.setattr(gl_context, "GLContext", NoGL)
    with pytest.raises(RenderError, match="no offscreen OpenGL found") as info:
        render.frames(lqr, width=64, height=48, fps=4, seconds=0.25)
    assert "\n" not in str(info.value)




# ------------------------------------------------------------ issue 9 / 10 items
def test_import_points_mediapy_at_ffmpeg():
    import mediapy

    assert str(mediapy._config.ffmpeg_name_or_path) == imageio_ffmpeg.get_ffmpeg_exe()


def test_overlay_pitch_in_mrad_and_no_negative_zero(lqr):
    from halfcar_mj.render.compositor import overlay_text, signed

    assert signed(-0.4, 0, 6).strip() == "0"
    assert signed(-0.04, 1, 6).strip() == "0.0"
    assert signed(-3.6, 0, 6).strip() == "-4"
    assert signed(2.0, 1, 6).strip() == "+2.0"
    k = int(np.argmax(np.abs(lqr.phi)))
    assert abs(lqr.phi[k]) > 1e-4
    (names, values), (_, forces) = overlay_text(lqr, k, lqr.t[k])
    assert "mrad" in values and "deg" not in values
    assert f"{lqr.phi[k] * 1e3:+.1f} mrad" in values
    zero = overlay_text(lqr, 0, 0.0)[1][1]  # seed starts at rest: zero force
    assert "-0 " not in zero


def test_frame_count_and_budget_are_checked_before_rendering():
    from halfcar_mj.render import video

    with pytest.raises(ParameterError, match=r"would have 50000 frames .* limit of 36000") as e:
        video.frame_times(250.0, 200.0)
    assert "\n" not in str(e.value)
    big = render.VideoOptions(width=1920, height=1080, quality="high")
    with pytest.raises(ParameterError, match=r"about \d+ min to render \(20000 frames.*limit"):
        video.check_budget(20000, big)
    with pytest.raises(ParameterError, match=r"GiB \(2000 frames.*limit of 2 GiB"):
        video.check_budget(2000, render.VideoOptions(width=1280, height=720), in_memory=True)
    video.check_budget(2000, render.VideoOptions(width=1280, height=720))  # streamed: fine


def test_compare_video_takes_options_or_old_flag_objects(tmp_path, lqr, passive):
    from types import SimpleNamespace

    flags = SimpleNamespace(width=160, height=120, fps=10, seconds=0.3, camera="side",
                            quality="fast", quiet=True)
    opts = render.VideoOptions.from_attrs(flags)
    assert (opts.width, opts.height, opts.fps, opts.seconds) == (160, 120, 10.0, 0.3)
    out = render.compare_video([lqr, passive], tmp_path / "a.mp4", flags)
    _, video = _read(out)
    assert video.shape == (3, 120, 160, 3)
    out = render.compare_video([lqr, passive], tmp_path / "b.mp4", opts)
    assert _read(out)[1].shape == video.shape


def test_chase_view_sky_has_no_seam(lqr):
    for quality in ("fast", "high"):
        image = render.frames(lqr, width=320, height=240, fps=4, seconds=0.25, camera="chase",
                              quality=quality, overlay=False, label="", layout="none")[0]
        sky = image[:40].astype(float)  # top of the chase view: only sky
        assert sky.std(axis=(0, 1)).max() < 2.0, quality


@pytest.mark.slow  # two validate runs; the fast loop has test_render_family's per-vehicle check
def test_rendering_leaves_the_physics_model_unchanged(lqr, tmp_path):
    import mujoco

    from halfcar_mj.model import build_model
    from halfcar_mj.validate import validate

    def fingerprint():
        m = build_model(lqr.params, lqr.road_profile, lqr.model_options)
        names = [m.body(i).name for i in range(m.nbody)] + [m.geom(i).name
                                                            for i in range(m.ngeom)]
        return (m.nq, m.nv, m.nbody, m.ngeom, m.njnt, m.nsite, m.ntendon, tuple(names),
                bytes(m.body_mass.tobytes()), m.nbuffer)

    before = fingerprint()
    table = validate(lqr.params).table()
    render.frames(lqr, width=64, height=48, fps=4, seconds=0.25, exaggerate=3.0)
    render.poster(lqr, tmp_path / "p.png", width=64, height=48)
    assert fingerprint() == before
    assert validate(lqr.params).table() == table
    assert isinstance(mujoco.MjModel, type)


@pytest.mark.parametrize("module", ["halfcar_mj.render.options", "halfcar_mj._gl",
                                    "halfcar_mj._progress", "halfcar_mj.cli._video",
                                    "halfcar_mj.render.display", "halfcar_mj.render.charts",
                                    "halfcar_mj.render.compositor"])
def test_render_modules_document_every_parameter(module):
    from tests.unit.test_docs import _undocumented

    assert _undocumented(module) == []


# ------------------------------------------------------------ issue 14 (display)
@pytest.fixture(scope="module")
def bump_runs():
    """LQR and passive over the seed bump (front axle meets it at 4.8 s)."""
    return simulate("lqr", "seed", duration=7.0), simulate("passive", "seed", duration=7.0)


def test_wheels_spin_by_distance_over_radius(lqr):
    import mujoco

    from halfcar_mj import _gl
    from halfcar_mj.model import WHEEL_RADIUS
    from halfcar_mj.render.display import DisplayScene

    gl = _gl.gl_context(64, 48)
    scene = DisplayScene(lqr, "fast", (64, 48), (64, 48), "side", 100)
    try:
        m, d = scene.model, scene.data
        assert sorted(m.joint(i).name for i in range(m.njnt) if m.joint(i).name.endswith(
            "_spin")) == ["front_wheel_spin", "rear_wheel_spin"]
        for k in (0, 250, 999):
            scene.set(lqr, k)
            expected = lqr.s_cg[k] / WHEEL_RADIUS
            for wheel in ("front_wheel", "rear_wheel"):
                # Spoke 0 points up at angle 0; a forward roll turns its top forward (+x).
                z_axis = d.geom(f"{wheel}_spoke0_0").xmat.reshape(3, 3)[:, 2]
                angle = np.arctan2(z_axis[0], z_axis[2])
                wrapped = np.angle(np.exp(1j * (angle - expected)))
                assert abs(wrapped) < 1e-9, (wheel, k, angle, expected)
        assert lqr.s_cg[999] - lqr.s_cg[0] > 1.0  # the car did move
        assert m.geom("_body").type[0] == mujoco.mjtGeom.mjGEOM_BOX
    finally:
        scene.free()
        gl.free()


def _paint_rows(image: np.ndarray) -> float:
    """Mean image row of the car's red paint."""
    rgb = image.astype(int)
    mask = (rgb[..., 0] > 150) & (rgb[..., 1] < 60) & (rgb[..., 2] < 60)
    assert mask.sum() > 500
    return float(np.nonzero(mask)[0].mean())


def test_exaggerate_scales_the_image_displacement(bump_runs):
    _, passive = bump_runs
    rest = 4.0  # before the bump: the car at equilibrium
    k = int(np.argmax(np.abs(passive.z_c[int(4.8 / passive.dt):]))) + int(4.8 / passive.dt)
    moved = float(passive.t[k])
    shift = {}
    for factor in (1.0, 5.0):
        opts = render.VideoOptions(width=640, height=480, overlay=False, layout="none",
                                   exaggerate=factor, quiet=True)
        plan_frames = []
        for t in (rest, moved):
            from halfcar_mj.render.compositor import Compositor

            comp = Compositor([passive], [""], opts)
            try:
                plan_frames.append(comp.frame(t))
            finally:
                comp.close()
        shift[factor] = _paint_rows(plan_frames[0]) - _paint_rows(plan_frames[1])
    assert shift[1.0] > 2.0  # pixels: the body rose on the bump
    assert shift[5.0] / shift[1.0] == pytest.approx(5.0, rel=0.15)


def test_motion_scale_and_playback_rate_are_written_on_frames(lqr):
    from halfcar_mj.render.compositor import frame_note

    assert frame_note(1.0, 1.0) == ""
    assert frame_note(5.0, 0.25) == "motion x5\nplayback 0.25x"
    a = render.frames(lqr, width=320, height=240, fps=4, seconds=0.25, layout="none")
    b = render.frames(lqr, width=320, height=240, fps=4, seconds=0.25, layout="none",
                      exaggerate=1.0000001)
    assert np.abs(a[0, :30, :100].astype(int) - b[0, :30, :100]).sum() > 0  # top-left note


def test_slowmo_frame_times():
    from halfcar_mj.render.video import frame_times

    times, rates = frame_times(6.0, 10.0, events=[3.0])
    # 3.5 s at 1x (0-2.5, 5-6) plus 2.5 s at 0.25x = 10 s of playback.
    assert len(times) == 135
    assert times[0] == 0.0 and times[-1] <= 6.0
    slow = rates < 1
    assert np.all(rates[slow] == 0.25)
    dt = np.diff(times)
    assert np.allclose(dt[(times[:-1] > 2.6) & (times[:-1] < 4.9)], 0.025)
    assert np.allclose(dt[times[:-1] < 2.4], 0.1)
    assert times[slow].min() == pytest.approx(2.5, abs=0.1)
    assert times[slow].max() == pytest.approx(5.0, abs=0.1)
    none, ones = frame_times(6.0, 10.0)
    assert len(none) == 60 and np.all(ones == 1)


def test_chart_cursor_sits_at_the_frame_time(bump_runs):
    from halfcar_mj.render.compositor import Compositor

    runs = list(bump_runs)
    opts = render.VideoOptions(width=640, height=480, quiet=True)
    comp = Compositor(runs, ["lqr", "passive"], opts, span=7.0)
    try:
        y0, y1, x0, x1 = comp.chart_box
        assert (y0, y1, x0, x1) == (336, 480, 0, 640)
        assert len(comp.chart.areas) == 3  # bounce, pitch, force
        for t in (0.5, 3.0, 6.2):
            region = comp.frame(t)[y0:y1, x0:x1].astype(int)
            changed = np.flatnonzero(np.abs(region - comp.chart.image).sum(axis=(0, 2)))
            for area, (_r0, _r1, c0, c1) in enumerate(comp.chart.areas):
                col = comp.chart.column(t, area)
                assert col == round(c0 + t / 7.0 * (c1 - c0))
                cols = changed[(changed >= c0 - 2) & (changed <= c1 + 2)]
                assert cols.min() >= col - 1 and cols.max() <= col
    finally:
        comp.close()


@pytest.mark.slow
@pytest.mark.parametrize("fmt", ["gif", "webp"])
def test_gif_and_webp_open_with_the_requested_size(tmp_path, fmt):
    from PIL import Image

    run = simulate("lqr", "seed", duration=10.0)
    out = render.render_video(run, tmp_path / f"clip.{fmt}", width=480, height=360, fps=15,
                              format=fmt, quiet=True)
    assert sorted(os.listdir(tmp_path)) == [f"clip.{fmt}"]
    size = out.stat().st_size
    assert size <= 5 * 1024**2, size  # README target: <= 5 MB for 10 s at 480 px wide
    with Image.open(out) as image:
        assert image.size == (480, 360)
        assert image.n_frames == 150
        assert image.format == fmt.upper()


def test_poster_is_the_first_road_event(tmp_path, bump_runs):
    from PIL import Image

    runs = list(bump_runs)
    assert render.road_events(runs[0]) == pytest.approx([4.8], abs=0.01)
    out = render.poster(runs, tmp_path / "poster.png", width=320, height=240)
    assert sorted(os.listdir(tmp_path)) == ["poster.png"]
    with Image.open(out) as image:
        assert image.size == (320, 240) and image.format == "PNG"
        pixels = np.asarray(image.convert("RGB")).astype(int)
    yellow = (pixels[..., 0] > 200) & (pixels[..., 1] > 150) & (pixels[..., 2] < 80)
    assert yellow.sum() > 50  # the painted bump is in view
    with pytest.raises(ParameterError, match="poster must be a .png"):
        render.poster(runs, tmp_path / "poster.jpg")


def test_dressing_works_on_names_for_other_vehicles():
    import mujoco

    from halfcar_mj.render.display import dress_vehicle, wheel_bodies

    spec = mujoco.MjSpec.from_string("""
    <mujoco><worldbody><body name="carrier" mocap="true">
      <body name="chassis" pos="0 0 0.8"><joint name="body_z" type="slide" axis="0 0 1"/>
        <geom type="box" size="1 0.5 0.2" mass="300"/></body>
      <body name="wheel" pos="0 0 0.3"><joint name="wheel_z" type="slide" axis="0 0 1"/>
        <geom type="sphere" size="0.1" mass="40"/></body>
      <body name="left_wheel" pos="0 0.8 0.3"><geom type="sphere" size="0.1" mass="40"/></body>
    </body></worldbody></mujoco>""")
    assert wheel_bodies(spec) == ["wheel", "left_wheel"]
    spins, struts = dress_vehicle(spec)
    assert spins == ["wheel_spin", "left_wheel_spin"]
    assert len(struts) == 3  # a centre-line wheel is drawn as a pair
    model = spec.compile()
    assert model.joint("wheel_spin").type == mujoco.mjtJoint.mjJNT_HINGE
