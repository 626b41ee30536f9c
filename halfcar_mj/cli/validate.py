"""``halfcar validate``: prove the MuJoCo model equals the analytic model."""

from __future__ import annotations

import argparse

from halfcar_mj import _io
from halfcar_mj.cli._output import check_file, prepare_file


def register(sub) -> None:
    """Add the ``validate`` sub-command."""
    p = sub.add_parser("validate", help="prove the MuJoCo model equals the analytic model")
    p.add_argument("--vehicle", choices=["quarter", "pitch", "roll", "full"], default="pitch",
                   help="vehicle to check (default pitch, the seed's half car)")
    p.add_argument("--params", help="TOML or JSON file of that vehicle's parameter fields")
    p.add_argument("--geometry", choices=["spatial", "joint"], default="spatial",
                   help="suspension geometry of the MuJoCo model (default spatial; joint: "
                        "fixed tendons in joint coordinates, exactly linear)")
    p.add_argument("--json", help="also write the checks to this JSON file")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run checks 1-7; exit 0 when all pass, 1 when one fails, 2 on bad input or output.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command-line flags.
    """
    if args.json:
        check_file("--json", args.json)
    from halfcar_mj.params import params_class
    from halfcar_mj.validate import validate

    cls = params_class(args.vehicle)
    params = cls.from_file(args.params) if args.params else cls()
    result = validate(params, geometry=args.geometry)
    print(result.table())
    if args.json:
        _io.write_json(prepare_file("--json", args.json), result.to_dict())
    return 0 if result.ok else 1
