"""``halfcar compare``: run controllers on a scenario and write a report."""

from __future__ import annotations

from halfcar_mj.cli._video import add_video_args


def register(sub) -> None:
    """Add the ``compare`` sub-command."""
    p = sub.add_parser("compare", help="run controllers on a scenario and write a report")
    p.add_argument("--scenario", default="seed", help="shipped name or TOML path (default seed)")
    p.add_argument("--controllers", default="passive,fuzzy,lqr,skyhook",
                   help="comma-separated controller names")
    p.add_argument("--out", default="out/compare", help="output folder")
    p.add_argument("--tuned", action="store_true", help="also tune the fuzzy gains and show them")
    p.add_argument("--video", action="store_true", help="also render a side-by-side video")
    add_video_args(p)
    p.set_defaults(func=run)


def run(args) -> int:
    """Run the comparison."""
    from halfcar_mj.report import cli_compare

    return cli_compare(args)
