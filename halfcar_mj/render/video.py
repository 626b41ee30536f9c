"""Planning (frame times, size limits), frame streams and the file writers.

Everything is checked before the first frame is drawn: the options, the
number of frames (at most :data:`~halfcar_mj.render.options.MAX_FRAMES`), the
estimated render time (at most ``MAX_RENDER_SECONDS``) and, for in-memory
arrays, their size (at most ``MAX_ARRAY_BYTES``). Files are written under a
hidden temporary name and renamed when complete (:func:`halfcar_mj._io.atomic_path`):
an error, Ctrl-C or SIGTERM leaves neither a partial file nor the temporary one.
"""

from __future__ import annotations

import contextlib
import itertools
import math
import subprocess
import tempfile
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import IO, cast

import numpy as np

from halfcar_mj import _checks, _io, _progress
from halfcar_mj.errors import ParameterError, RenderError
from halfcar_mj.render import options as _opt
from halfcar_mj.render.options import VideoOptions

#: Encoder settings per quality: x264 CRF and preset.
ENCODER = {"fast": (23, "ultrafast"), "high": (18, "medium")}
#: Output suffix per format.
SUFFIX = {"mp4": ".mp4", "gif": ".gif", "webp": ".webp"}


def ffmpeg_exe() -> str:
    """Path of the ffmpeg that imageio-ffmpeg ships (it has libx264 and libwebp)."""
    # lazy: mediapy and imageio-ffmpeg only for video files
    import imageio_ffmpeg

    return imageio_ffmpeg.get_ffmpeg_exe()


def check_results(results) -> list:
    """A non-empty list of SimResult (one result is wrapped).

    Parameters
    ----------
    results : SimResult or list of SimResult
    """
    # lazy: halfcar_mj.simulate (and MuJoCo) only when a video is planned
    from halfcar_mj.simulate import SimResult

    if isinstance(results, SimResult):
        results = [results]
    if not isinstance(results, (list, tuple)):
        raise ParameterError(f"results must be a list of SimResult, got {_checks.show(results)}")
    results = list(results)
    if not results:
        raise ParameterError("results must hold at least one SimResult, got none")
    for r in results:
        if not isinstance(r, SimResult):
            raise ParameterError(f"results must be SimResult objects, got {type(r).__name__}")
    return results


def check_png(path) -> Path:
    """Check a PNG can be written at ``path``."""
    return check_out(path, "png", "poster")


def check_out(path, fmt: str, name: str = "out") -> Path:
    """Check a file can be written at ``path`` (a probe file, removed at once).

    Parameters
    ----------
    path : str or Path
        The output file.
    fmt : str
        Output format (``mp4``, ``gif``, ``webp``, ``png``): the expected suffix.
    name : str
        The option's name for the message.
    """
    out = Path(path)
    suffix = SUFFIX.get(fmt, f".{fmt}")
    if out.suffix.lower() != suffix:
        raise ParameterError(f"{name} must be a {suffix} file for format {fmt}, got {str(out)!r}")
    if out.is_dir():
        raise RenderError(f"cannot write {out}: it is a directory")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        probe = _io.temp_name(out)
        with open(probe, "xb"):
            pass
        probe.unlink()
    except OSError as exc:
        raise RenderError(f"cannot write {out}: {exc.strerror or exc}") from None
    return out


@dataclass(frozen=True)
class Plan:
    """What will be drawn: the runs, their labels, the options and each frame's time.

    Attributes
    ----------
    results : list of SimResult
    labels : list of str
    options : VideoOptions
    times : numpy.ndarray
        Simulated time of each frame, s.
    rates : numpy.ndarray
        Playback rate of each frame (1, or the slow-motion rate).
    span : float
        Simulated time the video covers, s.
    """

    results: list
    labels: list
    options: VideoOptions
    times: np.ndarray  # simulated time of each frame, s
    rates: np.ndarray  # playback rate of each frame (1 or the slow-motion rate)
    span: float  # simulated time the video covers, s

    @property
    def n_frames(self) -> int:
        """Number of frames."""
        return len(self.times)


def frame_times(span: float, fps: float, events: list[float] | None = None,
                rate: float = 0.25, before: float = 0.5, after: float = 2.0,
                limit: int = _opt.MAX_FRAMES) -> tuple[np.ndarray, np.ndarray]:
    """Simulated time of each frame (s) and its playback rate.

    ``span`` (s) is the simulated time to cover, ``fps`` the playback rate,
    ``events`` the road-event times (s) that slow motion centres on (``rate``
    from ``before`` s before to ``after`` s after each), ``limit`` the most frames.

    Frame i is shown at i / fps of playback. Without events, t_i = i / fps.
    With slow motion around events (s), simulated time advances at ``rate``
    times playback from ``before`` s before each event to ``after`` s after it.
    Refuses more than ``limit`` frames before allocating them.
    """
    windows = [(max(0.0, e - before), min(span, e + after)) for e in events or []]
    windows = [(a, b) for a, b in sorted(windows) if b > a]
    merged: list[list[float]] = []
    for a, b in windows:
        if merged and a <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], b)
        else:
            merged.append([a, b])
    slow = sum(b - a for a, b in merged)
    playback = (span - slow) + slow / rate
    n = max(1, int(math.floor(playback * fps + 1e-9)))
    if n > limit:
        raise ParameterError(
            f"the video would have {n} frames ({playback:g} s at {fps:g} frames/s), "
            f"more than the limit of {limit}: lower fps or seconds"
        )
    if not merged:
        return np.arange(n) / fps, np.ones(n)
    # Piecewise-linear map from playback time to simulated time.
    knots_p, knots_t, p, t = [0.0], [0.0], 0.0, 0.0
    for a, b in merged:
        p += a - t
        knots_p.append(p)
        knots_t.append(a)
        p += (b - a) / rate
        knots_p.append(p)
        knots_t.append(b)
        t = b
    knots_p.append(p + span - t)
    knots_t.append(span)
    playback_t = np.arange(n) / fps
    times = np.interp(playback_t, knots_p, knots_t)
    inside = np.zeros(n, dtype=bool)
    for a, b in merged:
        inside |= (times >= a) & (times < b)
    return times, np.where(inside, rate, 1.0)


def check_budget(n: int, options: VideoOptions, in_memory: bool = False) -> None:
    """Refuse ``n`` frames whose estimated render time (or array size) exceeds the limits.

    Parameters
    ----------
    n : int
        Number of frames.
    options : VideoOptions
        Size and quality (the cost per pixel).
    in_memory : bool
        The frames are kept as one array (``frames()``): its size is limited too.
    """
    pixels = options.width * options.height
    estimate = n * pixels * _opt.COST_PER_PIXEL[options.quality]
    if estimate > _opt.MAX_RENDER_SECONDS:
        raise ParameterError(
            f"the video would take about {estimate / 60:.0f} min to render ({n} frames of "
            f"{options.width} x {options.height}, {options.quality}), more than the limit of "
            f"{_opt.MAX_RENDER_SECONDS / 60:.0f} min: lower fps, seconds or the frame size"
        )
    if in_memory:
        nbytes = n * pixels * 3
        if nbytes > _opt.MAX_ARRAY_BYTES:
            raise ParameterError(
                f"the frames would take {nbytes / 1024**3:.1f} GiB ({n} frames of "
                f"{options.width} x {options.height}), more than the limit of "
                f"{_opt.MAX_ARRAY_BYTES / 1024**3:.0f} GiB: stream them with iter_frames "
                f"or write_video"
            )


def plan(results, options: VideoOptions, labels=None, *, in_memory: bool = False,
         events: list[float] | None = None) -> Plan:
    """Check everything and fix each frame's time, before anything is rendered.

    Parameters
    ----------
    results : SimResult or list of SimResult
        The runs, one pane each.
    options : VideoOptions
        Checked options.
    labels : list of str, optional
        One label per pane (default: each run's controller name).
    in_memory : bool
        The frames will be stacked into one array: check its size too.
    events : list of float, optional
        Times (s) of road events, for slow motion.
    """
    results = check_results(results)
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
    if options.seconds is not None and options.seconds > span * (1 + 1e-9):
        # Refused, not cut short: a video of 12 s asked to be 1e6 s long would be
        # a silent wrong answer.
        raise ParameterError(f"seconds must be <= {span:g} s, the length of the run, got "
                             f"{options.seconds:g}")
    length = span if options.seconds is None else options.seconds
    times, rates = frame_times(length, options.fps, events if options.slowmo else None)
    check_budget(len(times), options, in_memory)
    return Plan(results, labels, options, times, rates, length)


def iter_plan(plan: Plan, make_compositor, desc: str = "rendering") -> Iterator[np.ndarray]:
    """Yield the frames of a plan (a progress bar on stderr unless quiet).

    Parameters
    ----------
    plan : Plan
    make_compositor : callable
        ``make_compositor(plan)`` returns the compositor that draws the frames.
    desc : str
        Label of the progress bar.
    """
    comp = make_compositor(plan)
    try:
        with _progress.progress(plan.n_frames, desc, "frame", quiet=plan.options.quiet) as step:
            for t, rate in zip(plan.times, plan.rates):
                yield comp.frame(float(t), float(rate))
                step.update(1)
    finally:
        comp.close()


def _encoder_args(fmt: str, quality: str, fps: float) -> list[str]:
    if fmt == "mp4":
        crf, preset = ENCODER[quality]
        return ["-c:v", "libx264", "-preset", preset, "-crf", str(crf), "-pix_fmt", "yuv420p",
                "-movflags", "+faststart", "-f", "mp4"]
    if fmt == "gif":
        palette = ("split[a][b];[a]palettegen=max_colors=128:stats_mode=diff[p];"
                   "[b][p]paletteuse=dither=bayer:bayer_scale=4:diff_mode=rectangle")
        return ["-filter_complex", palette, "-loop", "0", "-f", "gif"]
    q = 60 if quality == "fast" else 80
    return ["-c:v", "libwebp_anim", "-lossless", "0", "-quality", str(q),
            "-compression_level", "4", "-loop", "0", "-f", "webp"]


def write_video(frames: Iterable[np.ndarray], path, fps: float = 30.0, *,
                quality: str = "fast", format: str | None = None) -> Path:
    """Encode frames to a video file at ``path`` (MP4, GIF or WebP), atomically.

    The file is written under a hidden temporary name in the same folder and
    renamed when complete: an error, Ctrl-C or SIGTERM leaves neither a
    partial file nor the temporary one.

    Parameters
    ----------
    frames : array (F, H, W, 3) uint8 or iterable of (H, W, 3) uint8
        The images, top row first; H and W even.
    path : str or Path
        Output file; its suffix must match ``format``; its folder is created if needed.
    fps : float
        Frames per second.
    quality : {"fast", "high"}
        MP4: x264 preset ultrafast / medium (CRF 23 / 18); WebP: quality 60 / 80.
    format : {"mp4", "gif", "webp"}, optional
        Default: from the suffix of ``path`` (``.mp4`` when it is none of these).

    Returns
    -------
    Path
    """
    if format is None:
        suffix = Path(path).suffix.lower().lstrip(".")
        format = suffix if suffix in _opt.FORMATS else "mp4"
    fps = _checks.number("fps", fps, "frames/s", low=0.0, strict=True, high=_opt.MAX_FPS)
    quality = _checks.choice("quality", quality, _opt.QUALITIES)
    fmt = _checks.choice("format", format, _opt.FORMATS)
    out = check_out(path, fmt)
    it = iter(frames)
    try:
        first = next(it)
    except StopIteration:
        raise ParameterError("frames must hold at least one frame, got none") from None
    first = np.asarray(first)
    if first.ndim != 3 or first.shape[2] != 3 or first.dtype != np.uint8:
        raise ParameterError(
            f"frames must be (H, W, 3) uint8 images, got shape {first.shape} {first.dtype}"
        )
    h, w = first.shape[:2]
    for name, v in (("width", w), ("height", h)):
        if v % 2:
            raise ParameterError(f"{name} must be even for H.264 yuv420p video, got {v}")
    with _io.atomic_path(out, RenderError) as tmp, tempfile.TemporaryFile() as log:
        cmd = [ffmpeg_exe(), "-hide_banner", "-loglevel", "error", "-y",
               "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{w}x{h}", "-r", f"{fps:g}",
               "-i", "-", *_encoder_args(fmt, quality, fps), str(tmp)]
        proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                stderr=log)
        pipe = cast(IO[bytes], proc.stdin)  # stdin=PIPE: never None
        try:
            for frame in itertools.chain([first], it):
                image = np.asarray(frame)
                if image.shape != first.shape or image.dtype != np.uint8:
                    raise ParameterError(
                        f"frames must all be {first.shape} uint8, got {image.shape} "
                        f"{image.dtype}"
                    )
                pipe.write(np.ascontiguousarray(image).data)
            pipe.close()
            rc = proc.wait()
        except BrokenPipeError:
            rc = proc.wait()
        except BaseException:
            proc.kill()
            proc.wait()
            raise
        finally:
            with contextlib.suppress(OSError):
                pipe.close()
        if rc != 0:
            log.seek(0)
            msg = " ".join(log.read().decode(errors="replace").split())[-300:]
            raise RenderError(f"cannot write {out}: ffmpeg failed ({msg or f'exit {rc}'})")
    return out


def write_png(image: np.ndarray, path) -> Path:
    """Write one (H, W, 3) uint8 image as a PNG, atomically.

    Parameters
    ----------
    image : numpy.ndarray
        (H, W, 3) uint8, top row first.
    path : str or Path
        ``.png`` file; its folder is created if needed.

    Returns
    -------
    Path
    """
    # lazy: Pillow only for the poster image
    from PIL import Image

    out = check_png(path)
    image = np.asarray(image)
    if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
        raise ParameterError(f"image must be (H, W, 3) uint8, got {image.shape} {image.dtype}")
    with _io.atomic_path(out, RenderError) as tmp:
        Image.fromarray(image).save(tmp, format="PNG", optimize=True)
    return out
