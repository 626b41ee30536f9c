"""Offscreen video of simulated runs: one car, or several controllers side by side.

A :class:`~halfcar_mj.simulate.SimResult` is replayed, not re-simulated: a model
is built for the run's parameters, road and options, and for every video frame
at time t the sample k = round(t / dt) is written into it (joint positions by
name, the mocap carrier at ``s_cg[k]``, the road points under the wheels at
``road[k]``), the kinematics are computed and the scene is drawn. Nothing
advances time here.

Entry points
------------
============================== ===============================================
``frames(result, ...)``        (F, H, W, 3) uint8 array, for notebooks
``iter_frames(result, ...)``   the same frames one at a time (streaming)
``write_video(frames, path)``  H.264 MP4 (yuv420p), written atomically
``render_video(result, out)``  one run to an MP4
``render_compare(results, out)`` several runs on the same road, tiled panes
``bench()``                    ms/frame of rendering and encoding
============================== ===============================================

In a notebook::

    import mediapy
    from halfcar_mj.render import frames
    from halfcar_mj.simulate import simulate

    video = frames(simulate("lqr", "seed", duration=4.0), fps=30)
    mediapy.show_video(video, fps=30)

Options shared by the frame functions
-------------------------------------
width, height : int
    Frame size in pixels: even (H.264 yuv420p) and at most the model's
    offscreen buffer (``<global offwidth offheight>`` in ``models/scene.xml``,
    1920 x 1080).
fps : float
    Frames per second of the video; frame i shows t = i / fps.
seconds : float, optional
    Length of the video in s (default and upper bound: the run's duration).
camera : str
    ``"side"`` (beside the car) or ``"chase"`` (behind and above); both ride on
    the mocap carrier. The horizontal field of view is kept whatever the
    aspect ratio, so the car has the same width in every frame size.
quality : str
    ``"fast"``: no shadows, no multisampling, a plain sky and a coarser road
    mesh (llvmpipe renders this at a few ms per 640 x 480 frame);
    ``"high"``: shadows, 4x MSAA, the gradient skybox and the full road mesh.
overlay : bool
    Draw time, bounce z_c (mm), pitch phi (deg), actuator forces u_f, u_r (N)
    and the controller's label (MuJoCo's own text overlay).
label : str, optional
    Text of the label (default: the controller's name).

Rendering only uses a model built for display: the road heightfield is cut to
the stretch the camera can see during the run, given a single row of cells
across the lane (the road is constant across it) and, at ``quality="fast"``,
resampled to at most :data:`FAST_ROAD_COLUMNS` columns; the infinite ground
plane becomes a finite one. The physics is untouched (the car's heights come
from the result).

Comparison videos (:func:`render_compare`) are ``width`` x ``height`` overall:
the panes share that frame (``layout="tiles"``: stacked rows for up to 3 runs,
a 2-column grid for 4 or more; ``"stack"``: one column; ``"row"``: one row),
separated by 2 pixel gaps, and all show the same instants.

When no offscreen OpenGL is available, rendering raises a one-line
:class:`~halfcar_mj.errors.RenderError` that says what to install.
"""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import mujoco
import numpy as np

from halfcar_mj import _gl
from halfcar_mj.errors import ParameterError, RenderError
from halfcar_mj.model import JOINTS, HalfCar, build_spec

#: Largest number of road heightfield columns drawn at ``quality="fast"``.
FAST_ROAD_COLUMNS = 1200
#: Qualities and layouts accepted.
QUALITIES = ("fast", "high")
LAYOUTS = ("tiles", "stack", "row")
#: Road kept ahead of / behind the car in the display model (m).
_ROAD_AHEAD, _ROAD_BEHIND = 90.0, 40.0
#: Aspect ratio at which the cameras' ``fovy`` in the XML applies.
_REF_ASPECT = 4.0 / 3.0
#: Smallest vertical field of view (deg): very wide panes still show the whole car.
_MIN_FOVY = 17.0
#: Shadow map size at quality="high" (at most; the scene asks for 4096).
_HIGH_SHADOW_SIZE = 2048
_GAP = 2  # pixels between comparison panes
#: Panes lower than this (pixels) get the compact overlay (two short tables).
_COMPACT_BELOW = 330
#: Smallest pane (width, height) that shows the telemetry overlay.
_MIN_OVERLAY_PANE = (150, 100)
_SKY_RGB = (0.62, 0.75, 0.92)

_ENCODER_ARGS = {
    "fast": (23, ["-preset", "ultrafast"]),
    "high": (18, ["-preset", "medium"]),
}


# ----------------------------------------------------------------- checks
def _check_int(name: str, value, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ParameterError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _check_size(width, height, limit: tuple[int, int] | None = None) -> tuple[int, int]:
    """Validate a video frame size: positive, even, within the offscreen buffer."""
    w = _check_int("width", width)
    h = _check_int("height", height)
    for name, v in (("width", w), ("height", h)):
        if v % 2:
            raise ParameterError(
                f"{name} must be even for H.264 yuv420p video, got {v}"
            )
    if limit is not None:
        for name, v, lim in (("width", w, limit[0]), ("height", h, limit[1])):
            if v > lim:
                raise ParameterError(
                    f"{name} must be at most the model's offscreen buffer "
                    f"off{name}={lim} pixels, got {v}"
                )
    return w, h


def _check_fps(fps) -> float:
    ok = (
        not isinstance(fps, bool)
        and isinstance(fps, (int, float, np.integer, np.floating))
        and math.isfinite(fps)
        and fps > 0
    )
    if not ok:
        raise ParameterError(f"fps must be a finite number > 0 frames/s, got {fps!r}")
    return float(fps)


def _check_seconds(seconds) -> float | None:
    if seconds is None:
        return None
    ok = (
        not isinstance(seconds, bool)
        and isinstance(seconds, (int, float, np.integer, np.floating))
        and math.isfinite(seconds)
        and seconds > 0
    )
    if not ok:
        raise ParameterError(f"seconds must be a finite number > 0 s, got {seconds!r}")
    return float(seconds)


def _check_choice(name: str, value, choices: Sequence[str]) -> str:
    if value not in choices:
        raise ParameterError(f"{name} must be one of {list(choices)}, got {value!r}")
    return value


def _check_results(results) -> list:
    from halfcar_mj.simulate import SimResult

    if isinstance(results, SimResult):
        results = [results]
    results = list(results)
    if not results:
        raise ParameterError("results must hold at least one SimResult, got none")
    for r in results:
        if not isinstance(r, SimResult):
            raise ParameterError(f"results must be SimResult objects, got {type(r).__name__}")
    return results


def _scene_limits() -> tuple[int, int]:
    """offwidth, offheight of the shipped scene (the largest frame size)."""
    spec = build_spec()
    return int(spec.visual.global_.offwidth), int(spec.visual.global_.offheight)


def _check_out(path) -> Path:
    """Check the video can be written at ``path`` (a probe file, removed at once)."""
    out = Path(path)
    if out.suffix.lower() != ".mp4":
        raise ParameterError(f"out must be an .mp4 file, got {str(out)!r}")
    if out.is_dir():
        raise RenderError(f"cannot write {out}: it is a directory")
    parent = out.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RenderError(f"cannot write {out}: {exc.strerror or exc}") from None
    probe = _temp_name(out)
    try:
        with open(probe, "xb"):
            pass
    except OSError as exc:
        raise RenderError(f"cannot write {out}: {exc.strerror or exc}") from None
    finally:
        _unlink(probe)
    return out


def _temp_name(out: Path) -> Path:
    return out.with_name(f".{out.name}.{os.getpid()}.part")


def _unlink(path: Path) -> None:
    try:
        path.unlink(missing_ok=True)
    except OSError:
        pass


# ---------------------------------------------------------- display model
def _display_road(result, s_lo: float, s_hi: float, max_columns: int | None):
    """The run's road cut to [s_lo, s_hi] (and resampled to <= max_columns)."""
    road = result.road_profile
    if road is None:
        return None
    z = np.asarray(road.z, dtype=float)
    ds, s0 = float(road.ds), float(road.s0)
    s_end = s0 + ds * (len(z) - 1)
    lo, hi = max(s_lo, s0), min(s_hi, s_end)
    if hi - lo < 2 * ds:
        return road
    i0 = int(math.floor((lo - s0) / ds))
    i1 = int(math.ceil((hi - s0) / ds))
    z, s0 = z[i0 : i1 + 1], s0 + i0 * ds
    if max_columns is not None and len(z) > max_columns:
        s = s0 + ds * np.arange(len(z))
        n = max_columns
        s_new = np.linspace(s[0], s[-1], n)
        z = np.interp(s_new, s, z)
        ds = float(s_new[1] - s_new[0])
    return SimpleNamespace(z=z, ds=ds, s0=s0)


def _display_model(result, quality: str, size: tuple[int, int]) -> mujoco.MjModel:
    """A model of the run for drawing only (see the module docstring)."""
    s_lo = float(np.min(result.s_cg)) - _ROAD_BEHIND
    s_hi = float(np.max(result.s_cg)) + _ROAD_AHEAD
    fast = quality == "fast"
    road = _display_road(result, s_lo, s_hi, FAST_ROAD_COLUMNS if fast else None)
    spec = build_spec(result.params, road, result.model_options)
    hfield = spec.hfield("road")
    if hfield.nrow == 3:  # one row of cells: the road is constant across the lane
        ncol = hfield.ncol
        hfield.nrow = 2
        hfield.userdata = list(hfield.userdata)[: 2 * ncol]
    road_geom = spec.geom("road")
    ground = spec.geom("ground")
    half = float(hfield.size[0]) + 150.0
    ground.size = [half, 150.0, 10.0]
    ground.pos = [float(road_geom.pos[0]), 0.0, float(ground.pos[2])]
    if fast:
        # A plain sky: flat-shaded walls on the carrier, behind and ahead of the
        # car, are far cheaper on llvmpipe than the textured skybox.
        mat = spec.add_material()
        mat.name = "_sky"
        mat.rgba = [c / 1.25 for c in _SKY_RGB] + [1.0]
        mat.emission = 0.1
        mat.specular = 0.0
        mat.shininess = 0.0
        carrier = spec.body("carrier")
        for name, half_size, pos in (
            ("_sky_side", [300.0, 0.5, 80.0], [0.0, 110.0, 70.0]),
            ("_sky_ahead", [0.5, 300.0, 80.0], [110.0, 0.0, 70.0]),
        ):
            wall = carrier.add_geom()
            wall.name = name
            wall.type = mujoco.mjtGeom.mjGEOM_BOX
            wall.size = half_size
            wall.pos = pos
            wall.material = "_sky"
            wall.contype = wall.conaffinity = 0
            wall.density = 0.0
            wall.group = 2
    model = spec.compile()
    w, h = size
    model.vis.global_.offwidth = max(w, 16)
    model.vis.global_.offheight = max(h, 16)
    model.vis.quality.offsamples = 0 if fast else 4
    if fast:
        model.vis.quality.shadowsize = 16
    else:  # llvmpipe draws the shadow map on the CPU: 2048 looks the same here, 4x cheaper
        model.vis.quality.shadowsize = min(int(model.vis.quality.shadowsize), _HIGH_SHADOW_SIZE)
    return model


def _same_display(a, b) -> bool:
    return (
        a.params == b.params
        and a.model_options == b.model_options
        and (a.road_profile is b.road_profile or a.road_profile == b.road_profile)
        and np.min(a.s_cg) == np.min(b.s_cg)
        and np.max(a.s_cg) == np.max(b.s_cg)
    )


def _font_scale(pane_height: int) -> int:
    """MuJoCo font scale (%) for a pane height; 100 is the smallest MuJoCo offers."""
    for limit, scale in ((600, 100), (900, 150)):
        if pane_height <= limit:
            return scale
    return 200


# ------------------------------------------------------------ the renderer
@dataclass
class _Pane:
    result: object
    label: str
    rect: mujoco.MjrRect  # OpenGL viewport (origin bottom-left)
    box: tuple[int, int, int, int]  # y0, y1, x0, x1 in image rows/columns
    scene: _DisplayScene | None = None


class _DisplayScene:
    """One display model with its data, scene and MuJoCo render context."""

    def __init__(self, result, quality, size, pane_size, camera, font_scale) -> None:
        self.model = m = _display_model(result, quality, size)
        names = [m.camera(i).name for i in range(m.ncam)]
        if camera not in names:
            raise ParameterError(f"camera must be one of {names}, got {camera!r}")
        self.car = HalfCar(m, result.params)
        self.data = self.car.data
        self.qpos_adr = np.array([m.joint(j).qposadr[0] for j in JOINTS])
        cam_id = m.camera(camera).id
        fovx = math.atan(math.tan(math.radians(m.cam_fovy[cam_id]) / 2) * _REF_ASPECT)
        aspect = pane_size[0] / pane_size[1]
        fovy = math.degrees(2 * math.atan(math.tan(fovx) / aspect))
        m.cam_fovy[cam_id] = max(fovy, _MIN_FOVY)
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self.camera.fixedcamid = cam_id
        self.option = mujoco.MjvOption()
        self.scene = mujoco.MjvScene(m, maxgeom=200)
        flags = self.scene.flags
        high = quality == "high"
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = high
        flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = high
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = high
        try:
            self.context = mujoco.MjrContext(m, font_scale)
        except Exception:  # e.g. "gladLoadGL error" when no usable GL was chosen
            raise RenderError(_gl.INSTALL_HINT) from None
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self.context)
        self.zero = np.zeros(2)

    def set(self, result, k: int) -> None:
        d = self.data
        self.car.place(result.s_cg[k], result.road[k], self.zero)
        d.qpos[self.qpos_adr] = result.qpos[k]
        mujoco.mj_fwdPosition(self.model, d)  # kinematics, cameras, tendon paths

    def draw(self, rect: mujoco.MjrRect) -> None:
        mujoco.mjv_updateScene(
            self.model, self.data, self.option, None, self.camera,
            mujoco.mjtCatBit.mjCAT_ALL, self.scene,
        )
        mujoco.mjr_render(rect, self.scene, self.context)

    def free(self) -> None:
        self.context.free()


def _gl_context(width: int, height: int):
    try:
        from mujoco.rendering.classic import gl_context

        if gl_context.GLContext is None:
            raise RenderError(_gl.INSTALL_HINT)
        ctx = gl_context.GLContext(width, height)
        ctx.make_current()
    except RenderError:
        raise
    except Exception:  # the backend's own errors vary (EGL, OSMesa, GLFW)
        raise RenderError(_gl.INSTALL_HINT) from None
    return ctx


def _layout(n: int, layout: str) -> tuple[int, int]:
    """(rows, columns) of the comparison grid."""
    if layout == "stack" or (layout == "tiles" and n <= 3):
        return n, 1
    if layout == "row":
        return 1, n
    cols = 2
    return (n + cols - 1) // cols, cols


def _overlay_text(result, k: int, t: float) -> list[tuple[str, str]]:
    """(names, values) columns of the telemetry overlay at sample k."""
    u = result.u[k]
    z = f"{result.z_c[k] * 1e3:+6.1f} mm"
    phi = f"{math.degrees(result.phi[k]):+5.2f} deg"
    return [("t\nz_c\nphi", f"{t:5.2f} s\n{z}\n{phi}"),
            ("u_f\nu_r", f"{u[0]:+6.0f} N\n{u[1]:+6.0f} N")]


class _Compositor:
    """Draws the panes of one video frame with one GL context."""

    def __init__(self, results, labels, width, height, camera, quality, overlay, layout):
        self.width, self.height = width, height
        rows, cols = _layout(len(results), layout)
        pw = (width - _GAP * (cols - 1)) // cols
        ph = (height - _GAP * (rows - 1)) // rows
        # Telemetry needs room: none on panes smaller than _MIN_OVERLAY_PANE.
        self.overlay = overlay and pw >= _MIN_OVERLAY_PANE[0] and ph >= _MIN_OVERLAY_PANE[1]
        if pw < 16 or ph < 16:
            raise ParameterError(
                f"width x height ({width} x {height}) is too small for {len(results)} panes "
                f"of at least 16 x 16 pixels"
            )
        self.panes: list[_Pane] = []
        for i, (r, lab) in enumerate(zip(results, labels)):
            row, col = divmod(i, cols)
            x0, y0 = col * (pw + _GAP), row * (ph + _GAP)
            rect = mujoco.MjrRect(x0, height - y0 - ph, pw, ph)
            self.panes.append(_Pane(r, lab, rect, (y0, y0 + ph, x0, x0 + pw)))
        self.full = mujoco.MjrRect(0, 0, width, height)
        self._compact = ph < _COMPACT_BELOW
        grid, font = mujoco.mjtGridPos, mujoco.mjtFont
        self._compact_pos = (grid.mjGRID_BOTTOMLEFT, grid.mjGRID_BOTTOMRIGHT)
        self._label_font = font.mjFONT_NORMAL if self._compact else font.mjFONT_BIG
        self._gl = _gl_context(width, height)
        self.scenes: list[_DisplayScene] = []
        font = _font_scale(ph)
        try:
            for pane in self.panes:
                for other in self.panes:
                    if other.scene is not None and _same_display(other.result, pane.result):
                        pane.scene = other.scene
                        break
                else:
                    pane.scene = _DisplayScene(
                        pane.result, quality, (width, height), (pw, ph), camera, font
                    )
                    self.scenes.append(pane.scene)
        except BaseException:
            self.close()
            raise
        self._buf = np.empty((height, width, 3), dtype=np.uint8)
        self._tmp = np.empty((ph, pw, 3), dtype=np.uint8)

    def frame(self, t: float) -> np.ndarray:
        """The frame at time t (s) as a new (H, W, 3) uint8 array, top row first."""
        self._gl.make_current()
        buf = self._buf
        single = len(self.scenes) == 1
        if not single:
            buf[:] = 0
        for scene in self.scenes:
            mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, scene.context)
            if single and len(self.panes) > 1:
                mujoco.mjr_rectangle(self.full, 0.0, 0.0, 0.0, 1.0)
            for pane in self.panes:
                if pane.scene is not scene:
                    continue
                r = pane.result
                k = min(int(round(t / r.dt)), len(r.t) - 1)
                scene.set(r, k)
                scene.draw(pane.rect)
                if self.overlay:
                    self._draw_overlay(_overlay_text(r, k, t), pane.rect, scene.context)
                if pane.label:
                    mujoco.mjr_overlay(
                        self._label_font, mujoco.mjtGridPos.mjGRID_TOPRIGHT,
                        pane.rect, pane.label, None, scene.context,
                    )
                if not single:
                    mujoco.mjr_readPixels(self._tmp, None, pane.rect, scene.context)
                    y0, y1, x0, x1 = pane.box
                    buf[y0:y1, x0:x1] = self._tmp[::-1]
            if single:
                mujoco.mjr_readPixels(buf, None, self.full, scene.context)
                return buf[::-1].copy()
        return buf.copy()

    def _draw_overlay(self, columns, rect, context) -> None:
        font = mujoco.mjtFont.mjFONT_NORMAL
        if self._compact:  # small pane: forces bottom right, the rest bottom left
            for (names, values), pos in zip(columns, self._compact_pos):
                mujoco.mjr_overlay(font, pos, rect, names, values, context)
        else:
            names = "\n".join(c[0] for c in columns)
            values = "\n".join(c[1] for c in columns)
            mujoco.mjr_overlay(font, mujoco.mjtGridPos.mjGRID_BOTTOMLEFT, rect, names, values,
                               context)

    def close(self) -> None:
        if self._gl is None:
            return
        self._gl.make_current()
        for scene in self.scenes:
            scene.free()
        self.scenes = []
        self._gl.free()
        self._gl = None


# --------------------------------------------------------------- frames
@dataclass(frozen=True)
class _Plan:
    results: list
    labels: list
    width: int
    height: int
    fps: float
    n_frames: int
    camera: str
    quality: str
    overlay: bool
    layout: str


def _plan(results, *, width, height, fps, seconds, camera, quality, overlay, labels,
          layout="tiles") -> _Plan:
    """Validate every option before anything is rendered."""
    results = _check_results(results)
    width, height = _check_size(width, height, _scene_limits())
    fps = _check_fps(fps)
    seconds = _check_seconds(seconds)
    quality = _check_choice("quality", quality, QUALITIES)
    layout = _check_choice("layout", layout, LAYOUTS)
    if not isinstance(camera, str):
        raise ParameterError(f"camera must be a camera name such as 'side', got {camera!r}")
    if labels is None:
        labels = [r.controller for r in results]
    elif isinstance(labels, str):
        labels = [labels]
    labels = ["" if lab is None else str(lab) for lab in labels]
    if len(labels) != len(results):
        raise ParameterError(
            f"labels must give one label per result ({len(results)}), got {len(labels)}"
        )
    span = min(r.duration for r in results)
    length = span if seconds is None else min(seconds, span)
    n = max(1, int(math.floor(length * fps + 1e-9)))
    return _Plan(results, labels, width, height, fps, n, camera, quality, bool(overlay), layout)


def _iter_plan(plan: _Plan, progress: bool = False, desc: str = "rendering") -> Iterator:
    comp = _Compositor(plan.results, plan.labels, plan.width, plan.height, plan.camera,
                       plan.quality, plan.overlay, plan.layout)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=plan.n_frames, desc=desc, unit="frame", leave=False, file=sys.stderr)
    try:
        for i in range(plan.n_frames):
            yield comp.frame(i / plan.fps)
            if bar is not None:
                bar.update()
    finally:
        if bar is not None:
            bar.close()
        comp.close()


def iter_frames(result, *, width=640, height=480, fps=30, seconds=None, camera="side",
                quality="fast", overlay=True, label=None) -> Iterator[np.ndarray]:
    """Yield the video frames of one run, each a new (H, W, 3) uint8 array.

    The options are those of :func:`frames`; they are checked when this is
    called, before the first frame is drawn.

    Parameters
    ----------
    result : SimResult
        The run to replay.
    width, height : int
        Frame size in pixels (even, at most 1920 x 1080); see the module docstring.
    fps : float
        Frames per second of the video (frame i shows t = i / fps).
    seconds : float, optional
        Length of the video in s (default: the run's duration).
    camera : {"side", "chase"}
        Camera riding on the mocap carrier.
    quality : {"fast", "high"}
        Rendering quality (shadows, MSAA, road mesh resolution).
    overlay : bool
        Draw the telemetry overlay (t, z_c in mm, phi in deg, u_f, u_r in N, label).
    label : str, optional
        Text of the label (default: the controller's name).

    Returns
    -------
    Iterator of numpy.ndarray
        (height, width, 3) uint8 frames.
    """
    plan = _plan([result], width=width, height=height, fps=fps, seconds=seconds,
                 camera=camera, quality=quality, overlay=overlay,
                 labels=[result.controller if label is None else label])
    return _iter_plan(plan)


def frames(result, *, width=640, height=480, fps=30, seconds=None, camera="side",
           quality="fast", overlay=True, label=None) -> np.ndarray:
    """Render one run to an array of frames.

    Parameters
    ----------
    result : SimResult
    width, height, fps, seconds, camera, quality, overlay, label
        See the module docstring.

    Returns
    -------
    numpy.ndarray
        (F, height, width, 3) uint8, F = floor(seconds * fps) (at least 1);
        ``mediapy.show_video(frames(r), fps=fps)`` plays it in a notebook.
    """
    return np.stack(list(iter_frames(
        result, width=width, height=height, fps=fps, seconds=seconds, camera=camera,
        quality=quality, overlay=overlay, label=label,
    )))


# ----------------------------------------------------------------- video
def _ffmpeg() -> None:
    import imageio_ffmpeg
    import mediapy

    mediapy.set_ffmpeg(imageio_ffmpeg.get_ffmpeg_exe())


def write_video(frames_or_iterable: Iterable[np.ndarray], path, fps: float = 30, *,
                quality: str = "fast") -> Path:
    """Encode frames to an H.264 MP4 (yuv420p) at ``path``, atomically.

    The video is written to a hidden temporary file in the same folder and
    renamed when complete: an error or an interrupt leaves neither a partial
    MP4 nor the temporary file.

    Parameters
    ----------
    frames_or_iterable : array (F, H, W, 3) uint8 or iterable of (H, W, 3) uint8
    path : str or Path
        ``.mp4`` file; its folder is created if needed.
    fps : float
    quality : {"fast", "high"}
        x264 preset ultrafast / medium (CRF 23 / 18).

    Returns
    -------
    Path
    """
    import mediapy

    fps = _check_fps(fps)
    quality = _check_choice("quality", quality, QUALITIES)
    out = _check_out(path)
    it = iter(frames_or_iterable)
    try:
        first = next(it)
    except StopIteration:
        raise ParameterError("frames must hold at least one frame, got none") from None
    first = np.asarray(first)
    if first.ndim != 3 or first.shape[2] != 3 or first.dtype != np.uint8:
        raise ParameterError(
            f"frames must be (H, W, 3) uint8 images, got shape {first.shape} {first.dtype}"
        )
    _check_size(first.shape[1], first.shape[0])
    _ffmpeg()
    crf, args = _ENCODER_ARGS[quality]
    tmp = _temp_name(out)
    try:
        with mediapy.VideoWriter(
            tmp, shape=first.shape[:2], fps=fps, codec="h264", crf=crf,
            encoded_format="yuv420p", ffmpeg_args=[*args, "-movflags", "+faststart", "-f", "mp4"],
        ) as writer:
            writer.add_image(first)
            for image in it:
                writer.add_image(image)
        os.replace(tmp, out)
    except RuntimeError as exc:
        _unlink(tmp)
        msg = " ".join(str(exc).split())
        raise RenderError(f"cannot write {out}: {msg}") from None
    except OSError as exc:
        _unlink(tmp)
        raise RenderError(f"cannot write {out}: {exc.strerror or exc}") from None
    except BaseException:
        _unlink(tmp)
        raise
    return out


def _progress_wanted(quiet: bool) -> bool:
    return not quiet and sys.stdout.isatty() and sys.stderr.isatty()


def render_video(result, out, *, width=640, height=480, fps=30, seconds=None, camera="side",
                 quality="fast", overlay=True, label=None, quiet=False) -> Path:
    """Render one run to an MP4 at ``out`` and return its path.

    Every option is checked (and the output folder probed) before rendering.
    A progress bar is drawn on stderr when the terminal shows it and not ``quiet``.

    Parameters
    ----------
    result : SimResult
        The run to replay.
    out : str or Path
        ``.mp4`` file to write; its folder is created if needed.
    width, height : int
        Frame size in pixels (even, at most 1920 x 1080); see the module docstring.
    fps : float
        Frames per second of the video (frame i shows t = i / fps).
    seconds : float, optional
        Length of the video in s (default: the run's duration).
    camera : {"side", "chase"}
        Camera riding on the mocap carrier.
    quality : {"fast", "high"}
        Rendering quality (shadows, MSAA, road mesh resolution).
    overlay : bool
        Draw the telemetry overlay (t, z_c in mm, phi in deg, u_f, u_r in N, label).
    label : str, optional
        Text of the label (default: the controller's name).
    quiet : bool
        No progress bar.

    Returns
    -------
    Path
    """
    plan = _plan([result], width=width, height=height, fps=fps, seconds=seconds,
                 camera=camera, quality=quality, overlay=overlay,
                 labels=[result.controller if label is None else label])
    _check_out(out)
    return write_video(_iter_plan(plan, _progress_wanted(quiet)), out, plan.fps,
                       quality=plan.quality)


def render_compare(results, out, *, labels=None, layout="tiles", width=640, height=480,
                   fps=30, seconds=None, camera="side", quality="fast", overlay=True,
                   quiet=False) -> Path:
    """Render several runs (same road, same instants) as panes of one MP4.

    Parameters
    ----------
    results : list of SimResult
    out : str or Path
    labels : list of str, optional
        One label per pane (default: each run's controller name).
    layout : {"tiles", "stack", "row"}
        See the module docstring; the whole video is ``width`` x ``height``.
    width, height, fps, seconds, camera, quality, overlay
        As for :func:`frames`; the video lasts as long as the shortest run at most.
    quiet : bool
        No progress bar.

    Returns
    -------
    Path
    """
    plan = _plan(results, width=width, height=height, fps=fps, seconds=seconds,
                 camera=camera, quality=quality, overlay=overlay, labels=labels, layout=layout)
    _check_out(out)
    return write_video(_iter_plan(plan, _progress_wanted(quiet), "rendering panes"), out,
                       plan.fps, quality=plan.quality)


def compare_frames(results, *, labels=None, layout="tiles", width=640, height=480, fps=30,
                   seconds=None, camera="side", quality="fast", overlay=True) -> np.ndarray:
    """The frames of :func:`render_compare` as an (F, H, W, 3) uint8 array.

    Parameters
    ----------
    results : list of SimResult
        Runs on the same road, one pane each.
    labels : list of str, optional
        One label per pane (default: each run's controller name).
    layout : {"tiles", "stack", "row"}
        Arrangement of the panes; the whole frame is ``width`` x ``height``.
    width, height : int
        Frame size in pixels (even, at most 1920 x 1080); see the module docstring.
    fps : float
        Frames per second of the video (frame i shows t = i / fps).
    seconds : float, optional
        Length of the video in s (default: the run's duration).
    camera : {"side", "chase"}
        Camera riding on the mocap carrier.
    quality : {"fast", "high"}
        Rendering quality (shadows, MSAA, road mesh resolution).
    overlay : bool
        Draw the telemetry overlay (t, z_c in mm, phi in deg, u_f, u_r in N, label).

    Returns
    -------
    numpy.ndarray
        (F, height, width, 3) uint8.
    """
    plan = _plan(results, width=width, height=height, fps=fps, seconds=seconds,
                 camera=camera, quality=quality, overlay=overlay, labels=labels, layout=layout)
    return np.stack(list(_iter_plan(plan)))


# ------------------------------------------------------------------- CLI
def _video_options(args) -> dict:
    return dict(width=args.width, height=args.height, fps=args.fps, seconds=args.seconds,
                camera=args.camera, quality=args.quality, quiet=args.quiet)


def cli_render(args) -> int:
    """``halfcar render``: simulate one controller on a scenario and write its MP4.

    With ``--seconds`` only that much is simulated (the run is deterministic,
    so this is the full run cut short).
    """
    from halfcar_mj.simulate import simulate

    options = _video_options(args)
    _check_seconds(options["seconds"])
    _check_size(options["width"], options["height"], _scene_limits())
    _check_fps(options["fps"])
    _check_out(args.out)
    duration = args.seconds
    if duration is not None:
        from halfcar_mj.scenario import load_scenario

        duration = min(duration, load_scenario(args.scenario).duration)
    result = simulate(args.controller, args.scenario, duration=duration)
    path = render_video(result, args.out, **options)
    print(path)
    return 0


def compare_video(results, out, args) -> Path:
    """``halfcar compare --video``: the runs side by side, with the flags in ``args``.

    Parameters
    ----------
    results : list of SimResult
        Runs on the same road, one pane each.
    out : str or Path
        ``.mp4`` file to write.
    args : argparse.Namespace
        Parsed CLI flags (width, height, fps, seconds, camera, quality, quiet).

    Returns
    -------
    Path
    """
    return render_compare(results, out, **_video_options(args))


# ----------------------------------------------------------------- bench
def bench(width: int = 640, height: int = 480, n_frames: int = 120) -> dict:
    """Milliseconds per frame of rendering, and of rendering plus H.264 encoding.

    Renders ``n_frames`` frames of the seed scenario (LQR) at 30 fps for both
    qualities; the set-up (model, GL context) is timed apart.

    Returns
    -------
    dict
        ``width``, ``height``, ``n_frames``; for q in fast, high: ``q_render_ms``
        (draw and read back), ``q_encode_ms`` (draw, read back and H.264 encode
        to an MP4, ffmpeg start-up included) and ``q_setup_s`` (display model,
        GL and MuJoCo contexts).
    """
    import tempfile

    from halfcar_mj.simulate import simulate

    n_frames = _check_int("n_frames", n_frames)
    fps = 30.0
    result = simulate("lqr", "seed", duration=max(n_frames / fps, 0.01) + 0.01)
    out: dict = {"width": width, "height": height, "n_frames": n_frames}
    with tempfile.TemporaryDirectory() as tmp:
        for quality in QUALITIES:
            plan = _plan([result], width=width, height=height, fps=fps, seconds=None,
                         camera="side", quality=quality, overlay=True, labels=["lqr"])
            t0 = time.perf_counter()
            comp = _Compositor(plan.results, plan.labels, width, height, "side", quality,
                               True, "tiles")
            out[f"{quality}_setup_s"] = time.perf_counter() - t0
            try:
                comp.frame(0.0)
                t0 = time.perf_counter()
                for i in range(n_frames):
                    comp.frame(i / fps)
                out[f"{quality}_render_ms"] = (time.perf_counter() - t0) / n_frames * 1e3

                def gen(comp=comp):
                    for i in range(n_frames):
                        yield comp.frame(i / fps)

                t0 = time.perf_counter()
                write_video(gen(), Path(tmp) / f"{quality}.mp4", fps, quality=quality)
                out[f"{quality}_encode_ms"] = (time.perf_counter() - t0) / n_frames * 1e3
            finally:
                comp.close()
    return out
