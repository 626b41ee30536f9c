"""``halfcar validate``: prove the MuJoCo model equals the analytic model."""

from __future__ import annotations

import argparse

from halfcar_mj.cli._common import add_quiet, add_timestep, add_vehicle
from halfcar_mj.cli._output import check_file, prepare_file


def register(sub) -> None:
    """Add the ``validate`` sub-command.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The sub-command collection of the ``halfcar`` parser.
    """
    p = sub.add_parser("validate", help="prove the MuJoCo model equals the analytic model")
    add_vehicle(p, "vehicle to check (pitch: the seed's half car)", default="pitch")
    p.add_argument("--params", metavar="FILE",
                   help="TOML or JSON file of that vehicle's parameter fields (default: the "
                        "vehicle's defaults)")
    add_timestep(p, "physics step of check 5, the time-domain run (a stiff vehicle needs a "
                    "smaller one)", "0.0001")
    p.add_argument("--json", metavar="FILE",
                   help="also write the checks to this JSON file (default: none)")
    p.add_argument("--geometry", choices=["spatial", "joint"], default="spatial",
                   help="suspension geometry of the MuJoCo model (default: spatial; joint: "
                        "fixed tendons in joint coordinates, exactly linear)")
    p.add_argument("--finite", action="store_true",
                   help="also run check 8: a 5 cm bump against the exact Euler map, the "
                        "geometry's nonlinearity (default: off)")
    add_quiet(p)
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
    from halfcar_mj import _io
    from halfcar_mj import validate as checks
    from halfcar_mj._progress import status
    from halfcar_mj.params import params_class

    cls = params_class(args.vehicle)
    params = cls.from_file(args.params) if args.params else cls()
    checks_run = "checks 1-8" if args.finite else "checks 1-7"
    with status(f"checking the {args.vehicle} car ({checks_run}, {args.geometry} geometry)"):
        kw = {} if args.timestep is None else {"timestep": args.timestep}
        result = checks.validate(params, geometry=args.geometry, finite=args.finite, **kw)
    print(result.table())
    if args.json:
        _io.write_json(prepare_file("--json", args.json), result.to_dict())
    return 0 if result.ok else 1
