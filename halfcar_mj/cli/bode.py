"""``halfcar bode``: analytic frequency responses with MuJoCo sine-sweep points."""

from __future__ import annotations

import argparse

from halfcar_mj.cli._output import check_folder


def register(sub) -> None:
    """Add the ``bode`` sub-command."""
    p = sub.add_parser("bode", help="frequency responses, analytic and MuJoCo sine sweeps")
    p.add_argument("--out", default="out/bode", help="output folder")
    p.add_argument("--params", help="TOML or JSON file of VehicleParams fields")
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
    result = frequency.bode(params)
    paths = frequency.write_bode(result, out)
    print(frequency.table_md(result))
    print(f"wrote {paths['png']}, {paths['json']}, {paths['md']}")
    return 0
