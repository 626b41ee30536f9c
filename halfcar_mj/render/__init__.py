"""Offscreen video of simulated runs: one car, or several controllers side by side.

A :class:`~halfcar_mj.simulate.SimResult` is replayed, not re-simulated (see
:mod:`halfcar_mj.render.display`); nothing advances time here. The look of a
video is one frozen :class:`VideoOptions`; the functions below take it as
``options`` and/or its fields as keywords (``frames(r, seconds=5)``).

Entry points
------------
================================== ===========================================
``frames(result, ...)``            (F, H, W, 3) uint8 array, for notebooks
``iter_frames(result, ...)``       the same frames one at a time (streaming)
``write_video(frames, path)``      MP4 (H.264 yuv420p, faststart), GIF or WebP
``render_video(result, out)``      one run to a video file
``render_compare(results, out)``   several runs on the same road, tiled panes
``compare_frames(results)``        the frames of render_compare as an array
``compare_video(results, out, o)`` ``halfcar compare --video``
``poster(results, path)``          PNG of the moment of the first road event
================================== ===========================================

In a notebook (importing this package points mediapy at imageio-ffmpeg's
ffmpeg, so ``mediapy.show_video`` works on a bare machine)::

    import mediapy
    from halfcar_mj.render import frames
    from halfcar_mj.simulate import simulate

    video = frames(simulate("lqr", "seed", duration=4.0), fps=30)
    mediapy.show_video(video, fps=30)

Sizes are checked before anything is allocated or drawn: at most
:data:`MAX_FRAMES` frames, an estimated render time of at most
``MAX_RENDER_SECONDS`` and, for arrays, at most ``MAX_ARRAY_BYTES``. When no
offscreen OpenGL is available, rendering raises a one-line
:class:`~halfcar_mj.errors.RenderError` that says what to install.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from pathlib import Path

import numpy as np

from halfcar_mj.render import video as _video
from halfcar_mj.render.compositor import Compositor
from halfcar_mj.render.display import DEFAULT_CAMERA, FAST_ROAD_COLUMNS, result_layout
from halfcar_mj.render.options import (
    CAMERAS,
    FORMATS,
    LAYOUTS,
    MAX_ARRAY_BYTES,
    MAX_FPS,
    MAX_FRAMES,
    MAX_RENDER_SECONDS,
    QUALITIES,
    TILINGS,
    VideoOptions,
    options_from,
)

__all__ = [
    "CAMERAS", "DEFAULT_CAMERA", "FAST_ROAD_COLUMNS", "FORMATS", "LAYOUTS", "MAX_ARRAY_BYTES",
    "MAX_FPS", "MAX_FRAMES", "MAX_RENDER_SECONDS", "QUALITIES", "TILINGS", "VideoOptions",
    "compare_frames", "compare_video", "frames", "iter_frames", "poster", "render_compare",
    "render_video", "road_events", "write_video",
]


def _set_ffmpeg() -> None:
    import imageio_ffmpeg
    import mediapy

    mediapy.set_ffmpeg(imageio_ffmpeg.get_ffmpeg_exe())


_set_ffmpeg()  # on import, so that notebooks can mediapy.show_video at once


def road_events(result) -> list[float]:
    """Times (s) at which the frontmost corner reaches each road event of the run.

    Events are the feature starts recorded in the road's ``info``: a bump, a
    pothole, a step, the start of a sine or chirp. Random (ISO 8608) and flat
    roads have none. The frontmost corner is the one with the largest x in the
    vehicle's layout (the front axle; the CG for the quarter and roll cars).

    Parameters
    ----------
    result : SimResult
        The run.

    Returns
    -------
    list of float
    """
    road = result.road_profile
    info = getattr(road, "info", None) or {}
    if info.get("kind") not in ("bump", "pothole", "step", "sine", "chirp"):
        return []
    start = float(info.get("start", np.nan))
    front = np.asarray(result.s_cg) + float(np.max(result_layout(result).corner_x))
    hit = np.flatnonzero(front >= start)
    if not np.isfinite(start) or hit.size == 0:
        return []
    return [float(result.t[hit[0]])]


def _events(results) -> list[float]:
    return sorted({t for r in results for t in road_events(r)})


def _plan(results, options, labels, in_memory=False):
    results = _video.check_results(results)
    return _video.plan(results, options, labels, in_memory=in_memory,
                       events=_events(results))


def _compositor(plan):
    return Compositor(plan.results, plan.labels, plan.options, plan.span)


def _single_label(result, label):
    return [result.controller if label is None else label]


def iter_frames(result, options: VideoOptions | None = None, *, label: str | None = None,
                **changes) -> Iterator[np.ndarray]:
    """Yield the video frames of one run, each a new (H, W, 3) uint8 array.

    The options are checked when this is called, before the first frame is drawn.

    Parameters
    ----------
    result : SimResult
        The run to replay.
    options : VideoOptions, optional
        The look of the video (default ``VideoOptions()``).
    label : str, optional
        Text of the label, top right (default: the controller's name).
    **changes
        Fields of :class:`VideoOptions` to change (``width=320, fps=10``).

    Returns
    -------
    Iterator of numpy.ndarray
        (height, width, 3) uint8 frames.
    """
    opts = options_from(options, changes)
    plan = _plan([result], opts, _single_label(result, label))
    return _video.iter_plan(plan, _compositor)


def frames(result, options: VideoOptions | None = None, *, label: str | None = None,
           **changes) -> np.ndarray:
    """Render one run to an array of frames.

    Parameters
    ----------
    result : SimResult
        The run to replay.
    options : VideoOptions, optional
        The look of the video (default ``VideoOptions()``).
    label : str, optional
        Text of the label (default: the controller's name).
    **changes
        Fields of :class:`VideoOptions` to change.

    Returns
    -------
    numpy.ndarray
        (F, height, width, 3) uint8, F = floor(seconds * fps) (at least 1) without
        slow motion; ``mediapy.show_video(frames(r), fps=fps)`` plays it.
    """
    opts = options_from(options, changes)
    plan = _plan([result], opts, _single_label(result, label), in_memory=True)
    return np.stack(list(_video.iter_plan(plan, _compositor)))


def compare_frames(results, options: VideoOptions | None = None, *, labels=None,
                   **changes) -> np.ndarray:
    """The frames of :func:`render_compare` as an (F, H, W, 3) uint8 array.

    Parameters
    ----------
    results : list of SimResult
        Runs on the same road, one pane each.
    options : VideoOptions, optional
        The look of the video; the whole frame is ``width`` x ``height``.
    labels : list of str, optional
        One label per pane (default: each run's controller name).
    **changes
        Fields of :class:`VideoOptions` to change.

    Returns
    -------
    numpy.ndarray
    """
    opts = options_from(options, changes)
    plan = _plan(results, opts, labels, in_memory=True)
    return np.stack(list(_video.iter_plan(plan, _compositor)))


def write_video(frames: Iterable[np.ndarray], path, fps: float = 30.0, *,
                quality: str = "fast", format: str | None = None) -> Path:
    """Encode frames to a video file at ``path``, atomically.

    The file is written under a hidden temporary name in the same folder and
    renamed when complete: an error, Ctrl-C or SIGTERM leaves neither a
    partial file nor the temporary one.

    Parameters
    ----------
    frames : array (F, H, W, 3) uint8 or iterable of (H, W, 3) uint8
        The images, top row first; H and W even.
    path : str or Path
        Output file; its folder is created if needed.
    fps : float
        Frames per second.
    quality : {"fast", "high"}
        MP4: x264 preset ultrafast / medium (CRF 23 / 18).
    format : {"mp4", "gif", "webp"}, optional
        Default: from the suffix of ``path`` (``.mp4`` when it is none of these).

    Returns
    -------
    Path
    """
    if format is None:
        suffix = Path(path).suffix.lower().lstrip(".")
        format = suffix if suffix in FORMATS else "mp4"
    return _video.write_frames(frames, path, fps, quality=quality, fmt=format)


def _write(plan, out, desc: str) -> Path:
    opts = plan.options
    return _video.write_frames(_video.iter_plan(plan, _compositor, desc), out, opts.fps,
                               quality=opts.quality, fmt=opts.format)


def render_video(result, out, options: VideoOptions | None = None, *,
                 label: str | None = None, **changes) -> Path:
    """Render one run to a video file at ``out`` and return its path.

    Every option is checked (and the output folder probed) before rendering.
    A progress bar is drawn on stderr when it is a terminal and not ``quiet``.

    Parameters
    ----------
    result : SimResult
        The run to replay.
    out : str or Path
        File to write, with the suffix of ``options.format`` (``.mp4`` by default).
    options : VideoOptions, optional
        The look of the video.
    label : str, optional
        Text of the label (default: the controller's name).
    **changes
        Fields of :class:`VideoOptions` to change.

    Returns
    -------
    Path
    """
    opts = options_from(options, changes)
    plan = _plan([result], opts, _single_label(result, label))
    _video.check_out(out, opts.format)
    return _write(plan, out, "rendering")


def render_compare(results, out, options: VideoOptions | None = None, *, labels=None,
                   **changes) -> Path:
    """Render several runs (same road, same instants) as panes of one video.

    Parameters
    ----------
    results : list of SimResult
        Runs on the same road, one pane each.
    out : str or Path
        File to write, with the suffix of ``options.format``.
    options : VideoOptions, optional
        The look of the video; the whole video is ``width`` x ``height``.
    labels : list of str, optional
        One label per pane (default: each run's controller name).
    **changes
        Fields of :class:`VideoOptions` to change.

    Returns
    -------
    Path
    """
    opts = options_from(options, changes)
    plan = _plan(results, opts, labels)
    _video.check_out(out, opts.format)
    return _write(plan, out, "rendering panes")


def compare_video(results, out, options) -> Path:
    """``halfcar compare --video``: the runs side by side.

    Parameters
    ----------
    results : list of SimResult
        Runs on the same road, one pane each.
    out : str or Path
        File to write.
    options : VideoOptions or object
        The look of the video; an object with some of its field names as
        attributes (such as parsed CLI flags) is accepted too.

    Returns
    -------
    Path
    """
    return render_compare(results, out, VideoOptions.from_attrs(options))


def poster(results, path, options: VideoOptions | None = None, *, labels=None,
           **changes) -> Path:
    """Write a PNG of the moment the frontmost corner meets the first road event.

    On a road without events (random or flat), the middle of the run is shown.

    Parameters
    ----------
    results : SimResult or list of SimResult
        One pane each, as in :func:`render_compare`.
    path : str or Path
        ``.png`` file to write.
    options : VideoOptions, optional
        The look of the frame (``fps``, ``seconds`` and ``slowmo`` do not matter).
    labels : list of str, optional
        One label per pane (default: each run's controller name).
    **changes
        Fields of :class:`VideoOptions` to change.

    Returns
    -------
    Path
    """
    opts = options_from(options, changes)
    results = _video.check_results(results)
    plan = _video.plan(results, opts.replace(slowmo=False), labels)
    events = _events(results)
    span = min(r.duration for r in results)
    t = events[0] + 0.15 if events else span / 2
    t = min(t, span - min(r.dt for r in results))
    comp = _compositor(plan)
    try:
        image = comp.frame(t)
    finally:
        comp.close()
    return _video.write_png(image, path)

