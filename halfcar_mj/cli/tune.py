"""``halfcar tune``: tune a controller's gains to minimise the cost J."""

from __future__ import annotations

import argparse

from halfcar_mj.cli._common import Command, add_quiet, add_scenario, add_timestep
from halfcar_mj.cli._output import check_file, write_json


def _flags(p: argparse.ArgumentParser) -> None:
    p.add_argument("controller", choices=["fuzzy"], help="controller to tune (only fuzzy)")
    add_scenario(p)
    p.add_argument("--maxiter", type=int, default=40,
                   help="optimiser iterations (Nelder-Mead: at most 2 x maxiter + 4 runs)")
    add_timestep(p, "physics step, replacing the scenario's [model] timestep", "the scenario's")
    p.add_argument("--out",
                   help="write the tuned options to this JSON file (default: none)")
    add_quiet(p)


def run(args: argparse.Namespace) -> int:
    """Tune, print the result, write the JSON file (checked before the tuning starts).

    ``args`` holds the parsed flags.
    """
    if args.out:
        check_file("--out", args.out)
    # lazy: a command imports its library only when it runs (`halfcar --help` loads no numpy)
    from halfcar_mj.cli._common import with_timestep
    from halfcar_mj.tune import describe, tune_fuzzy

    result = tune_fuzzy(with_timestep(args.scenario, args.timestep), maxiter=args.maxiter)
    print(describe(result))
    if args.out:
        print(f"wrote {write_json('--out', args.out, result)}")
    return 0


#: ``register(sub)`` adds the sub-command to the ``halfcar`` parser.
register = Command("tune", "tune a controller's gains to minimise the cost J",
                   _flags, run).register
