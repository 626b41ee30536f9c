"""``halfcar tune``: tune a controller's gains to minimise the cost J."""

from __future__ import annotations

import argparse

from halfcar_mj.cli._common import add_quiet, add_scenario, add_timestep
from halfcar_mj.cli._output import check_file, prepare_file


def register(sub) -> None:
    """Add the ``tune`` sub-command.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The sub-command collection of the ``halfcar`` parser.
    """
    p = sub.add_parser("tune", help="tune a controller's gains to minimise the cost J")
    p.add_argument("controller", choices=["fuzzy"], help="controller to tune (only fuzzy)")
    add_scenario(p)
    p.add_argument("--maxiter", type=int, default=40,
                   help="optimiser iterations (Nelder-Mead: at most 2 x maxiter + 4 runs)")
    add_timestep(p, "physics step, replacing the scenario's [model] timestep", "the scenario's")
    p.add_argument("--out",
                   help="write the tuned options to this JSON file (default: none)")
    add_quiet(p)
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
    from halfcar_mj import _io
    from halfcar_mj.cli._common import with_timestep
    from halfcar_mj.tune import describe, tune_fuzzy

    result = tune_fuzzy(with_timestep(args.scenario, args.timestep), maxiter=args.maxiter)
    print(describe(result))
    if args.out:
        path = _io.write_json(prepare_file("--out", args.out), result)
        print(f"wrote {path}")
    return 0
