"""The compositor: panes of 3D views, the telemetry overlay, the strip charts.

Comparison frames are ``width`` x ``height`` overall: the panes share the 3D
area (``tiling="tiles"``: stacked rows for up to 3 runs, a 2-column grid for 4
or more; ``"stack"``: one column; ``"row"``: one row), separated by 2 pixel
gaps, and all show the same instants.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from halfcar_mj import _gl
from halfcar_mj.errors import ParameterError
from halfcar_mj.render.charts import COLOURS, StripChart, force_name
from halfcar_mj.render.display import DisplayScene, result_layout, same_display

if TYPE_CHECKING:  # the annotation only: simulate imports the engine
    from halfcar_mj.simulate import SimResult

GAP = 2  # pixels between comparison panes
#: Panes lower than this (pixels) get the compact overlay (two short tables).
_COMPACT_BELOW = 330
#: Most overlay lines in one table; more are split in two (forces bottom right).
_MAX_OVERLAY_LINES = 6
#: Smallest pane (width, height) that shows the telemetry overlay.
_MIN_OVERLAY_PANE = (150, 100)
#: Share of the frame given to the strip charts (height below, width beside).
CHART_SHARE = {"below": 0.30, "beside": 0.38}
#: Smallest chart (pixels, height below / width beside); smaller frames get none.
_MIN_CHART = 64
_STRIPE = 3  # pixels of the pane-colour stripe on comparison panes


def font_scale(pane_height: int) -> int:
    """MuJoCo font scale (%) for a pane height; 100 is the smallest MuJoCo offers.

    Parameters
    ----------
    pane_height : int
        Pixels.
    """
    for limit, scale in ((600, 100), (900, 150)):
        if pane_height <= limit:
            return scale
    return 200


def grid(n: int, tiling: str) -> tuple[int, int]:
    """(rows, columns) of the comparison grid for n panes.

    Parameters
    ----------
    n : int
        Number of panes.
    tiling : {"tiles", "stack", "row"}
        See :class:`~halfcar_mj.render.VideoOptions`.
    """
    if tiling == "stack" or (tiling == "tiles" and n <= 3):
        return n, 1
    if tiling == "row":
        return 1, n
    cols = 2
    return (n + cols - 1) // cols, cols


def signed(value: float, decimals: int, width: int) -> str:
    """``value`` with an explicit sign, except that zero prints as ``0`` (never ``-0``).

    Parameters
    ----------
    value : float
        The number.
    decimals : int
        Digits after the point.
    width : int
        Right-justified to this many characters.
    """
    r = round(float(value), decimals)
    text = f"{0.0:.{decimals}f}" if r == 0 else f"{r:+.{decimals}f}"
    return text.rjust(width)


def overlay_text(result, k: int, t: float) -> list[tuple[str, str]]:
    """(names, values) columns of the telemetry overlay at sample k.

    First column: time, bounce z_c in mm and the angles the vehicle has (pitch,
    + nose down; roll, + left side up) in mrad, as in the report's plots.
    Second column: the force of every actuator in N, named by corner
    (``u_f``/``u_r``, ``u_l``/``u_r``, ``u_fl`` ... ``u_rr``; ``u`` on the quarter car).

    Parameters
    ----------
    result : SimResult
        The run.
    k : int
        Sample index.
    t : float
        Time shown, s.
    """
    names, values = ["t", "z_c"], [f"{t:5.2f} s", f"{signed(result.z_c[k] * 1e3, 1, 6)} mm"]
    for name, angle in (("pitch", result.phi), ("roll", getattr(result, "roll", None))):
        if angle is not None:
            names.append(name)
            values.append(f"{signed(angle[k] * 1e3, 1, 6)} mrad")
    u = np.atleast_1d(result.u[k])
    forces = [force_name(c) for c in result_layout(result).corner_names]
    return [("\n".join(names), "\n".join(values)),
            ("\n".join(forces), "\n".join(f"{signed(v, 0, 6)} N" for v in u))]


def _overlay_lines(result) -> int:
    """Number of telemetry lines of a run: t, z_c, its angles and its forces."""
    angles = sum(a is not None for a in (result.phi, getattr(result, "roll", None)))
    return 2 + angles + result_layout(result).n_corners


def frame_note(exaggerate: float, rate: float) -> str:
    """Top-left text: the motion scale and the playback rate when they are not 1.

    Parameters
    ----------
    exaggerate : float
        Motion scale K.
    rate : float
        Playback rate of the frame.
    """
    parts = []
    if exaggerate != 1.0:
        parts.append(f"motion x{exaggerate:g}")
    if rate != 1.0:
        parts.append(f"playback {rate:g}x")
    return "\n".join(parts)


@dataclass
class Pane:
    """One run's 3D view inside the frame.

    Parameters
    ----------
    result : SimResult
        The run.
    label : str
        Label drawn top right.
    rect : mujoco.MjrRect
        OpenGL viewport (origin bottom left).
    box : (int, int, int, int)
        y0, y1, x0, x1 in image rows and columns.
    scene : DisplayScene, optional
        The display scene that draws it.
    """

    result: SimResult
    label: str
    rect: mujoco.MjrRect  # OpenGL viewport (origin bottom-left)
    box: tuple[int, int, int, int]  # y0, y1, x0, x1 in image rows/columns
    scene: DisplayScene | None = None


class Compositor:
    """Draws the panes of one video frame with one GL context.

    Parameters
    ----------
    results : list of SimResult
        One pane each.
    labels : list of str
        Label drawn top right of each pane ("" for none).
    options : VideoOptions
        Frame size, camera, quality, overlay, tiling, exaggeration.
    span : float, optional
        Simulated time on the charts' x axis, s (default: the shortest run).
    reference : list of SimResult, optional
        One run per pane, drawn faint in the charts (:class:`StripChart`): the
        same controllers on the linear plant.
    """

    def __init__(self, results, labels, options, span: float | None = None,
                 reference=None) -> None:
        if reference is not None and len(reference) != len(results):
            raise ParameterError(f"reference must give one run per result ({len(results)}), "
                                 f"got {len(reference)}")
        self.options = options
        width, height = options.width, options.height
        self.width, self.height = width, height
        # The 3D area (top left) and the chart area (below or to the right).
        share = CHART_SHARE.get(options.layout)
        self.chart_box: tuple[int, int, int, int] | None = None  # y0, y1, x0, x1
        view_w, view_h = width, height
        if share is not None:
            if options.layout == "below" and int(height * share) >= _MIN_CHART:
                ch = int(height * share) // 2 * 2
                view_h = height - ch
                self.chart_box = (view_h, height, 0, width)
            elif options.layout == "beside" and int(width * share) >= _MIN_CHART:
                cw = int(width * share) // 2 * 2
                view_w = width - cw
                self.chart_box = (0, height, view_w, width)
        rows, cols = grid(len(results), options.tiling)
        pw = (view_w - GAP * (cols - 1)) // cols
        ph = (view_h - GAP * (rows - 1)) // rows
        if pw < 16 or ph < 16:
            raise ParameterError(
                f"width x height ({width} x {height}) is too small for {len(results)} panes "
                f"of at least 16 x 16 pixels"
            )
        # Telemetry needs room: none on panes smaller than _MIN_OVERLAY_PANE.
        self.overlay = (options.overlay and pw >= _MIN_OVERLAY_PANE[0]
                        and ph >= _MIN_OVERLAY_PANE[1])
        self.panes: list[Pane] = []
        for i, (r, lab) in enumerate(zip(results, labels)):
            row, col = divmod(i, cols)
            x0, y0 = col * (pw + GAP), row * (ph + GAP)
            rect = mujoco.MjrRect(x0, height - y0 - ph, pw, ph)
            self.panes.append(Pane(r, lab, rect, (y0, y0 + ph, x0, x0 + pw)))
        self.full = mujoco.MjrRect(0, 0, width, height)
        self._compact = ph < _COMPACT_BELOW
        # Many lines (the full car: 4 + 4) would hide the car: split them the same way.
        self._split = self._compact or max(
            _overlay_lines(r) for r in results) > _MAX_OVERLAY_LINES
        gridpos, font = mujoco.mjtGridPos, mujoco.mjtFont
        self._compact_pos = (gridpos.mjGRID_BOTTOMLEFT, gridpos.mjGRID_BOTTOMRIGHT)
        self._label_font = font.mjFONT_NORMAL if self._compact else font.mjFONT_BIG
        self._gl = _gl.gl_context(width, height)
        self.scenes: list[DisplayScene] = []
        scale = font_scale(ph)
        try:
            for pane in self.panes:
                for other in self.panes:
                    if other.scene is not None and same_display(other.result, pane.result):
                        pane.scene = other.scene
                        break
                else:
                    pane.scene = DisplayScene(pane.result, options.quality, (width, height),
                                              (pw, ph), options.camera, scale,
                                              options.exaggerate)
                    self.scenes.append(pane.scene)
        except BaseException:
            self.close()
            raise
        self._buf = np.empty((height, width, 3), dtype=np.uint8)
        self._tmp = np.empty((ph, pw, 3), dtype=np.uint8)
        self.chart = None
        if self.chart_box is not None:
            y0, y1, x0, x1 = self.chart_box
            if span is None:
                span = min(r.duration for r in results)
            self.chart = StripChart(results, (x1 - x0, y1 - y0), span,
                                    vertical=options.layout == "beside", reference=reference)
        self._stripes = len(self.panes) > 1

    def _finish(self, buf: np.ndarray, t: float) -> np.ndarray:
        """Charts and pane stripes on the assembled frame (top row first)."""
        if self.chart is not None and self.chart_box is not None:  # set together
            y0, y1, x0, x1 = self.chart_box
            self.chart.paste(buf[y0:y1, x0:x1], t)
        if self._stripes:
            for i, pane in enumerate(self.panes):
                y0, _, x0, x1 = pane.box
                buf[y0 : y0 + _STRIPE, x0:x1] = COLOURS[i % len(COLOURS)]
        return buf

    def frame(self, t: float, rate: float = 1.0) -> np.ndarray:
        """The frame at time t (s) as a new (H, W, 3) uint8 array, top row first.

        Parameters
        ----------
        t : float
            Simulated time shown, s.
        rate : float
            Playback rate of this frame (slow motion below 1), shown on the frame.
        """
        note = frame_note(self.options.exaggerate, rate)
        self._gl.make_current()
        buf = self._buf
        single = len(self.scenes) == 1
        if not single:
            buf[:] = 0
        for scene in self.scenes:
            mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, scene.context)
            if single and (len(self.panes) > 1 or self.chart_box is not None):
                mujoco.mjr_rectangle(self.full, 0.0, 0.0, 0.0, 1.0)
            for pane in self.panes:
                if pane.scene is not scene:
                    continue
                r = pane.result
                k = min(int(round(t / r.dt)), len(r.t) - 1)
                scene.set(r, k)
                scene.draw(pane.rect)
                if self.overlay:
                    self._draw_overlay(overlay_text(r, k, t), pane.rect, scene.context)
                if pane.label:
                    mujoco.mjr_overlay(
                        self._label_font, mujoco.mjtGridPos.mjGRID_TOPRIGHT,
                        pane.rect, pane.label, None, scene.context,
                    )
                if note:
                    mujoco.mjr_overlay(
                        mujoco.mjtFont.mjFONT_NORMAL, mujoco.mjtGridPos.mjGRID_TOPLEFT,
                        pane.rect, note, None, scene.context,
                    )
                if not single:
                    mujoco.mjr_readPixels(self._tmp, None, pane.rect, scene.context)
                    y0, y1, x0, x1 = pane.box
                    buf[y0:y1, x0:x1] = self._tmp[::-1]
            if single:
                mujoco.mjr_readPixels(buf, None, self.full, scene.context)
                return self._finish(buf[::-1].copy(), t)
        return self._finish(buf.copy(), t)

    def _draw_overlay(self, columns, rect, context) -> None:
        font = mujoco.mjtFont.mjFONT_NORMAL
        if self._split:  # small pane or many lines: forces bottom right, the rest bottom left
            for (names, values), pos in zip(columns, self._compact_pos):
                mujoco.mjr_overlay(font, pos, rect, names, values, context)
        else:
            names = "\n".join(c[0] for c in columns)
            values = "\n".join(c[1] for c in columns)
            mujoco.mjr_overlay(font, mujoco.mjtGridPos.mjGRID_BOTTOMLEFT, rect, names, values,
                               context)

    def close(self) -> None:
        """Free the MuJoCo and GL contexts (idempotent)."""
        if self._gl is None:
            return
        self._gl.make_current()
        for scene in self.scenes:
            scene.free()
        self.scenes = []
        self._gl.free()
        self._gl = None
