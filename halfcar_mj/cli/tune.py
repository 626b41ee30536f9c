"""``halfcar tune``: tune a controller's gains to minimise the cost J."""

from __future__ import annotations

import argparse

from halfcar_mj import _io
from halfcar_mj.cli._output import check_file, prepare_file


def register(sub) -> None:
    """Add the ``tune`` sub-command."""
    p = sub.add_parser("tune", help="tune a controller's gains to minimise the cost J")
    p.add_argument("controller", choices=["fuzzy"], help="controller to tune")
    p.add_argument("--scenario", default="seed")
    p.add_argument("--maxiter", type=int, default=40, help="optimiser iterations")
    p.add_argument("--out", help="write the tuned options to this JSON file")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Tune, print the result, write the JSON file (checked before the tuning starts).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command-line flags.
    """
    if args.out:
        check_file("--out", args.out)
    from halfcar_mj.tune import describe, tune_fuzzy

    result = tune_fuzzy(args.scenario, maxiter=args.maxiter)
    print(describe(result))
    if args.out:
        path = _io.write_json(prepare_file("--out", args.out), result)
        print(f"wrote {path}")
    return 0
