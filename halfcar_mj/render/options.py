"""Video options (a frozen dataclass) and the size limits checked before rendering."""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass
from typing import Any

from halfcar_mj import _checks
from halfcar_mj.errors import ParameterError

#: Qualities, chart layouts, comparison tilings, cameras and file formats accepted.
QUALITIES = ("fast", "high")
LAYOUTS = ("below", "beside", "none")
TILINGS = ("tiles", "stack", "row")
CAMERAS = ("side", "chase", "front")
FORMATS = ("mp4", "gif", "webp")

#: Highest frame rate (frames/s); above it frames repeat physics samples for nothing.
MAX_FPS = 240.0
#: Most frames one video may hold (20 min at 30 frames/s).
MAX_FRAMES = 36_000
#: Most bytes an in-memory frame array (:func:`halfcar_mj.render.frames`, the function) may take.
MAX_ARRAY_BYTES = 2 * 1024**3
#: Longest estimated render time accepted (s).
MAX_RENDER_SECONDS = 3600.0
#: Measured cost of drawing one pixel (s) on llvmpipe (scripts/bench.py, render
#: section: 640 x 480 at about 7 ms fast and 40 ms high), with a 2x margin.
COST_PER_PIXEL = {"fast": 2 * 7e-3 / (640 * 480), "high": 2 * 40e-3 / (640 * 480)}
#: Largest exaggeration of the displayed motion.
MAX_EXAGGERATE = 100.0


@functools.cache
def frame_limit() -> tuple[int, int]:
    """Largest frame (width, height) in pixels: the scene's offscreen buffer."""
    # lazy: halfcar_mj.model imports MuJoCo; the options are checked without it
    from halfcar_mj.model import build_spec

    spec = build_spec()
    return int(spec.visual.global_.offwidth), int(spec.visual.global_.offheight)


@dataclass(frozen=True)
class VideoOptions:
    """What a video looks like; every field is checked when it is made.

    Parameters
    ----------
    width, height : int
        Frame size in pixels: even (H.264 yuv420p) and at most the scene's
        offscreen buffer (``<global offwidth offheight>`` in ``models/scene.xml``,
        1920 x 1080). A comparison video is this size overall.
    fps : float
        Frames per second of the video, > 0 and at most :data:`MAX_FPS`.
    seconds : float, optional
        Length of the simulated span shown, s (default and upper bound: the run).
    camera : {"side", "chase", "front"}, optional
        Camera riding on the car's carrier: beside the car, behind and above, or
        ahead of it looking back (roll and full cars only). Default (None): the
        vehicle's own, ``front`` for the roll car, ``chase`` for the full car and
        ``side`` for the others. A camera the vehicle's model lacks is refused
        when rendering.
    quality : {"fast", "high"}
        ``fast``: no shadows or multisampling, a coarser road mesh;
        ``high``: shadows and 4x MSAA.
    quiet : bool
        No progress bar.
    overlay : bool
        Telemetry text (t, bounce in mm, pitch and roll in mrad when the vehicle has
        them, one force per actuator in N) and labels.
    layout : {"below", "beside", "none"}
        Where the live strip charts go: under the 3D view, to its right, or none.
    tiling : {"tiles", "stack", "row"}
        Comparison panes: stacked rows for up to 3 runs and a 2-column grid
        for 4 or more; always one column; always one row.
    exaggerate : float
        The displayed vertical motion (body, wheels and road) is scaled by this
        factor about the flat-road equilibrium, >= 1; frames then say "motion xK".
    slowmo : bool
        Play 0.25x from 0.5 s before to 2 s after each road event (bump, pothole,
        step, start of a sine or chirp), with the playback rate on the frames.
    format : {"mp4", "gif", "webp"}
        File format written: H.264 MP4 (yuv420p, faststart), or an animated GIF
        or WebP for READMEs.
    """

    width: int = 640
    height: int = 480
    fps: float = 30.0
    seconds: float | None = None
    camera: str | None = None
    quality: str = "fast"
    quiet: bool = False
    overlay: bool = True
    layout: str = "below"
    tiling: str = "tiles"
    exaggerate: float = 1.0
    slowmo: bool = False
    format: str = "mp4"

    def __post_init__(self) -> None:
        limit = frame_limit()
        size = {}
        for name, lim in (("width", limit[0]), ("height", limit[1])):
            v = _checks.integer(name, getattr(self, name), low=16)
            if v % 2:
                raise ParameterError(f"{name} must be even for H.264 yuv420p video, got {v}")
            if v > lim:
                raise ParameterError(
                    f"{name} must be at most the scene's offscreen buffer off{name}={lim} "
                    f"pixels, got {v}"
                )
            size[name] = v
        fps = _checks.number("fps", self.fps, "frames/s", low=0.0, strict=True, high=MAX_FPS)
        seconds = _checks.number("seconds", self.seconds, "s", low=0.0, strict=True,
                                 allow_none=True)
        exaggerate = _checks.number("exaggerate", self.exaggerate, low=1.0,
                                    high=MAX_EXAGGERATE)
        checked = dict(
            **size,
            fps=fps,
            seconds=seconds,
            camera=None if self.camera is None else _checks.choice("camera", self.camera,
                                                                   CAMERAS),
            quality=_checks.choice("quality", self.quality, QUALITIES),
            quiet=_checks.boolean("quiet", self.quiet),
            overlay=_checks.boolean("overlay", self.overlay),
            layout=_checks.choice("layout", self.layout, LAYOUTS),
            tiling=_checks.choice("tiling", self.tiling, TILINGS),
            exaggerate=exaggerate,
            slowmo=_checks.boolean("slowmo", self.slowmo),
            format=_checks.choice("format", self.format, FORMATS),
        )
        for name, value in checked.items():
            object.__setattr__(self, name, value)

    def replace(self, **changes: Any) -> VideoOptions:
        """A copy with some fields changed (checked again); unknown names are refused.

        Parameters
        ----------
        **changes
            Field names of :class:`VideoOptions` and their new values.
        """
        unknown = sorted(set(changes) - set(FIELDS))
        if unknown:
            raise ParameterError(
                f"unknown video option {unknown[0]!r}; expected one of {', '.join(FIELDS)}"
            )
        return dataclasses.replace(self, **changes)

    @classmethod
    def from_attrs(cls, obj: Any) -> VideoOptions:
        """Options from any object with some of the field names as attributes.

        Accepts a :class:`VideoOptions` as is, and an object such as the parsed
        flags of ``halfcar compare --video`` (missing attributes keep their
        defaults; None width/height/fps too).

        Parameters
        ----------
        obj : object
            A VideoOptions, or an object whose attributes are named as its fields.
        """
        if isinstance(obj, cls):
            return obj
        if obj is None:
            return cls()
        given = {}
        for name in FIELDS:
            value = getattr(obj, name, None)
            if value is not None:
                given[name] = value
        return cls(**given)


#: Field names of :class:`VideoOptions`.
FIELDS = tuple(f.name for f in dataclasses.fields(VideoOptions))


def options_from(options: VideoOptions | None, changes: dict) -> VideoOptions:
    """``options`` (default VideoOptions()) with keyword ``changes`` applied."""
    base = VideoOptions() if options is None else VideoOptions.from_attrs(options)
    return base.replace(**changes) if changes else base
