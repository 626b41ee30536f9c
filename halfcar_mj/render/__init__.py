"""Offscreen video of simulated runs: one car, or several controllers side by side.

This package re-exports the entry points: :mod:`~halfcar_mj.render.arrays`
(arrays and streams), :mod:`~halfcar_mj.render.files` (video and PNG files),
:mod:`~halfcar_mj.render.events` (road events), :func:`write_video` from
:mod:`~halfcar_mj.render.video` (planning and encoding).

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

from halfcar_mj.render.arrays import compare_frames, frames, iter_frames
from halfcar_mj.render.display import DEFAULT_CAMERA, FAST_ROAD_COLUMNS
from halfcar_mj.render.events import road_events
from halfcar_mj.render.files import compare_video, poster, render_compare, render_video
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
)
from halfcar_mj.render.video import write_video

__all__ = [
    "CAMERAS", "DEFAULT_CAMERA", "FAST_ROAD_COLUMNS", "FORMATS", "LAYOUTS", "MAX_ARRAY_BYTES",
    "MAX_FPS", "MAX_FRAMES", "MAX_RENDER_SECONDS", "QUALITIES", "TILINGS", "VideoOptions",
    "compare_frames", "compare_video", "frames", "iter_frames", "poster", "render_compare",
    "render_video", "road_events", "write_video",
]


def _set_ffmpeg() -> None:
    # lazy: mediapy and imageio-ffmpeg only for video files
    import imageio_ffmpeg
    import mediapy

    mediapy.set_ffmpeg(imageio_ffmpeg.get_ffmpeg_exe())


_set_ffmpeg()  # on import, so that notebooks can mediapy.show_video at once
