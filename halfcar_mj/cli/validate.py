"""``halfcar validate``: prove the MuJoCo model equals the analytic model."""

from __future__ import annotations

import argparse
from typing import Any

from halfcar_mj.cli._common import Command, add_quiet, add_timestep, add_vehicle, timestep_option
from halfcar_mj.cli._output import check_file, write_json


def _flags(p: argparse.ArgumentParser) -> None:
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
    p.add_argument("--nonlinear", action="store_true",
                   help="also run check 9: damper and spring curves and bump/rebound stops "
                        "against solve_ivp of the nonlinear ODE, 0.1 ms (default: off)")
    p.add_argument("--contact", action="store_true",
                   help="also run checks 10: the contact tire (tire = \"contact\") against "
                        "m g / k_t, the point tire on an ISO C road, and lift-off (default: off)")
    add_quiet(p)


def run(args: argparse.Namespace) -> int:
    """Run checks 1-7 on the flags ``args`` (8 with ``--finite``, 9 with ``--nonlinear``,
    10 with ``--contact``).

    Exit 0 when all pass, 1 when one fails, 2 on bad input or output.
    """
    if args.json:
        check_file("--json", args.json)
    # lazy: a command imports its library only when it runs (`halfcar --help` loads no numpy)
    from halfcar_mj import validate as checks
    from halfcar_mj._progress import status
    from halfcar_mj.params import params_class

    cls: Any = params_class(args.vehicle)  # a parameter class, each with from_file
    params = cls.from_file(args.params) if args.params else cls()
    extra = [n for n, on in (("8", args.finite), ("9", args.nonlinear), ("10", args.contact))
             if on]
    checks_run = "checks 1-7" + "".join(f", {n}" for n in extra)
    with status(f"checking the {args.vehicle} car ({checks_run}, {args.geometry} geometry)"):
        result = checks.validate(params, geometry=args.geometry, finite=args.finite,
                                 nonlinear=args.nonlinear, contact=args.contact,
                                 **timestep_option(args))
    print(result.table())
    if args.json:
        write_json("--json", args.json, result.to_dict())
    return 0 if result.ok else 1


#: ``register(sub)`` adds the sub-command to the ``halfcar`` parser.
register = Command("validate", "prove the MuJoCo model equals the analytic model",
                   _flags, run).register
