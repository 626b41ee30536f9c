"""``halfcar compare``: run controllers on a scenario and write a report."""

from __future__ import annotations

import argparse
from pathlib import Path

from halfcar_mj.cli._output import check_folder
from halfcar_mj.cli._video import add_video_args, video_options


def register(sub) -> None:
    """Add the ``compare`` sub-command."""
    p = sub.add_parser("compare", help="run controllers on a scenario and write a report")
    p.add_argument("--scenario", default="seed", help="shipped name or TOML path (default seed)")
    p.add_argument("--vehicle", choices=["quarter", "pitch", "roll", "full"],
                   help="run the scenario on this vehicle's defaults instead of its own "
                        "(the initial error must fit the vehicle, or be zero)")
    p.add_argument("--controllers", default="passive,fuzzy,lqr,skyhook",
                   help="comma-separated controller names")
    p.add_argument("--out", default="out/compare", help="output folder")
    p.add_argument("--tuned", action="store_true", help="also tune the fuzzy gains and show them")
    p.add_argument("--video", action="store_true",
                   help="also render a side-by-side video (without it, an earlier compare.mp4 "
                        "in the folder is kept)")
    add_video_args(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the comparison, print J per run and the claims, write the report.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command-line flags.
    """
    out = check_folder("--out", args.out)
    from halfcar_mj.compare import compare

    scenario = args.scenario
    if args.vehicle:
        from halfcar_mj.scenario import with_vehicle

        scenario = with_vehicle(scenario, args.vehicle)
    data = compare(scenario, args.controllers, out=out, tuned=args.tuned,
                   video=video_options(args) if args.video else None)
    print(f"{'run':<12} {'J':>12}")
    for label, m in data.metrics.items():
        print(f"{label:<12} {m['J']:>12.5g}")
    if data.claims_note:
        print(f"claims not judged: {data.claims_note}")
    for c in data.claims:
        print(f"{c.id:<4} {c.claim:<46} {c.verdict}")
    print(f"wrote {Path(out) / 'report.md'}")
    return 0
