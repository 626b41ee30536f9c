"""``halfcar render``: render one run to an MP4."""

from __future__ import annotations

from halfcar_mj.cli._video import add_video_args


def register(sub) -> None:
    """Add the ``render`` sub-command."""
    p = sub.add_parser("render", help="render one run to an MP4")
    p.add_argument("--scenario", default="seed")
    p.add_argument("--controller", default="lqr")
    p.add_argument("--out", default="out/run.mp4", help="MP4 file to write")
    add_video_args(p)
    p.set_defaults(func=run)


def run(args) -> int:
    """Simulate and render."""
    from halfcar_mj.render import cli_render

    return cli_render(args)
