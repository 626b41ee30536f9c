"""``halfcar bode``: analytic frequency responses with MuJoCo sine-sweep points."""

from __future__ import annotations

import argparse

from halfcar_mj.cli._common import add_quiet, add_timestep
from halfcar_mj.cli._output import check_folder


def register(sub) -> None:
    """Add the ``bode`` sub-command.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The sub-command collection of the ``halfcar`` parser.
    """
    p = sub.add_parser("bode", help="frequency responses, analytic and MuJoCo sine sweeps")
    p.add_argument("--out", default="out/bode", help="output folder")
    p.add_argument("--params", metavar="FILE",
                   help="TOML or JSON file of VehicleParams fields (default: the seed's Table 2)")
    add_timestep(p, "largest physics step of the MuJoCo sine runs (smaller at high "
                    "frequency)", "0.001")
    add_quiet(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Compute the responses, print the table, write bode.png, bode.json and bode.md.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command-line flags.
    """
    out = check_folder("--out", args.out)
    from halfcar_mj import frequency
    from halfcar_mj.params import VehicleParams

    params = VehicleParams.from_file(args.params) if args.params else None
    extra = {} if args.timestep is None else {"timestep": args.timestep}
    result = frequency.bode(params, **extra)
    paths = frequency.write_bode(result, out)
    print(frequency.table_md(result))
    print(f"wrote {paths['png']}, {paths['json']}, {paths['md']}")
    return 0
