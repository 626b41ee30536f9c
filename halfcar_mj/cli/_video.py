"""Video flags shared by ``compare --video`` and ``render``, and the options they make."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from halfcar_mj._names import CAMERAS, LAYOUTS, QUALITIES, VIDEO_FORMATS
from halfcar_mj.cli._common import add_quiet

if TYPE_CHECKING:  # imports numpy: the parser must not
    from halfcar_mj.render.options import VideoOptions


def add_video_args(p: argparse.ArgumentParser, formats: bool = False) -> None:
    """Add the video size, rate, length, camera, quality and look flags to ``p``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The sub-command's parser.
    formats : bool
        Also add ``--format`` and ``--poster`` (``render`` only).
    """
    p.add_argument("--width", type=int, default=640, help="video width, pixels")
    p.add_argument("--height", type=int, default=480, help="video height, pixels")
    p.add_argument("--fps", type=float, default=30.0, help="video frame rate, frames/s")
    p.add_argument("--seconds", type=float, metavar="S",
                   help="length of the video in simulated seconds, at most the run's "
                        "duration (default: the whole run)")
    p.add_argument("--camera", choices=CAMERAS,
                   help="camera (default: front for the roll car, chase for the full car, "
                        "else side; front only on the roll and full cars)")
    p.add_argument("--quality", choices=QUALITIES, default="fast",
                   help="fast: no shadows or anti-aliasing (about 3 ms/frame on CPU); "
                        "high: both (about 50 ms/frame)")
    p.add_argument("--layout", choices=LAYOUTS, default="below",
                   help="strip charts below or beside the 3D view, or none")
    p.add_argument("--exaggerate", type=float, default=1.0, metavar="K",
                   help="scale the displayed vertical motion by K (dimensionless)")
    p.add_argument("--slowmo", action="store_true",
                   help="0.25x playback from 0.5 s before to 2 s after each road event")
    if formats:
        p.add_argument("--format", choices=VIDEO_FORMATS,
                       help="file format (default: from the --out suffix, else mp4)")
        p.add_argument("--poster", metavar="PNG",
                       help="also write a PNG of the first road event (default: none)")
    add_quiet(p)


def _vehicle(args: argparse.Namespace) -> str | None:
    """Vehicle name the flags will render: ``--vehicle``, else the scenario's."""
    if getattr(args, "vehicle", None):
        return args.vehicle
    if getattr(args, "scenario", None) is None:
        return None
    # lazy: a command imports its library only when it runs (`halfcar --help` loads no numpy)
    from halfcar_mj.scenario import load_scenario

    return load_scenario(args.scenario).vehicle_name


def video_options(args: argparse.Namespace) -> VideoOptions:
    """The :class:`VideoOptions` of parsed flags (checked: bad values raise ParameterError).

    A ``--camera`` the vehicle's model lacks is refused here, before anything is
    simulated: the vehicle is ``args.vehicle`` when given, else the one of
    ``args.scenario``.

    Parameters
    ----------
    args : argparse.Namespace
        Flags added by :func:`add_video_args`.
    """
    if args.camera is not None:
        vehicle = _vehicle(args)
        if vehicle is not None:
            # lazy: imported when a command runs (`halfcar --help` loads no numpy)
            from halfcar_mj.render.display import check_camera

            check_camera(args.camera, vehicle)
    # lazy: a command imports its library only when it runs (`halfcar --help` loads no numpy)
    from halfcar_mj.render.options import VideoOptions

    fields = dict(width=args.width, height=args.height, fps=args.fps, seconds=args.seconds,
                  camera=args.camera, quality=args.quality, layout=args.layout,
                  exaggerate=args.exaggerate, slowmo=args.slowmo, quiet=args.quiet)
    fmt = getattr(args, "format", None)
    if fmt is None and getattr(args, "out", None):
        suffix = str(args.out).rsplit(".", 1)[-1].lower()
        fmt = suffix if suffix in ("mp4", "gif", "webp") else "mp4"
    if fmt is not None:
        fields["format"] = fmt
    return VideoOptions(**fields)
