"""``halfcar compare``: run controllers on a scenario and write a report."""

from __future__ import annotations

import argparse
from pathlib import Path

from halfcar_mj.cli._common import CONTROLLER_LIST, Command, add_scenario, add_timestep, add_vehicle
from halfcar_mj.cli._output import check_folder
from halfcar_mj.cli._video import add_video_args, video_options


def _flags(p: argparse.ArgumentParser) -> None:
    add_scenario(p)
    add_vehicle(p, "run the scenario on this vehicle's defaults instead of its own (the "
                   "initial error is mapped by meaning and the mapping printed; default: the "
                   "scenario's)")
    p.add_argument("--controllers", type=CONTROLLER_LIST, default="passive,fuzzy,lqr,skyhook",
                   metavar="NAMES", help="comma-separated controller names")
    add_timestep(p, "physics step, replacing the scenario's [model] timestep", "the scenario's")
    p.add_argument("--out", default="out/compare", help="output folder")
    p.add_argument("--tuned", action="store_true",
                   help="also tune the fuzzy gains and show them (about 45 s)")
    p.add_argument("--video", action="store_true",
                   help="also render a side-by-side video (without it, an earlier compare.mp4 "
                        "in the folder is kept)")
    add_video_args(p)


def run(args: argparse.Namespace) -> int:
    """Run the comparison the flags ``args`` ask for; print J and the claims, write the report."""
    out = check_folder("--out", args.out)
    # lazy: a command imports its library only when it runs (`halfcar --help` loads no numpy)
    from halfcar_mj.cli._common import with_timestep
    from halfcar_mj.compare import compare

    scenario = with_timestep(args.scenario, args.timestep, args.vehicle)
    data = compare(scenario, args.controllers, out=out, tuned=args.tuned,
                   video=video_options(args) if args.video else None)
    if data.plant_change:  # a nonlinear scenario: J on both plants
        print(f"nonlinear plant ({'; '.join(data.nonlinear)}); the linear plant's J beside it")
        print(f"{'run':<12} {'J':>12} {'J linear':>12} {'change':>8}")
        for label, m in data.metrics.items():
            c = data.plant_change[label]["J"]
            rel = "" if c["relative"] is None else f"{100.0 * c['relative']:+.1f} %"
            print(f"{label:<12} {m['J']:>12.5g} {c['linear']:>12.5g} {rel:>8}")
    else:
        print(f"{'run':<12} {'J':>12}")
        for label, m in data.metrics.items():
            print(f"{label:<12} {m['J']:>12.5g}")
    if data.claims_note:
        print(f"claims not judged: {data.claims_note}")
    for c in data.claims:
        print(f"{c.id:<4} {c.claim:<46} {c.verdict}")
    print(f"wrote {Path(out) / 'report.md'}")
    return 0


#: ``register(sub)`` adds the sub-command to the ``halfcar`` parser.
register = Command("compare", "run controllers on a scenario and write a report",
                   _flags, run).register
