"""``halfcar bode``: analytic frequency responses with MuJoCo sine-sweep points."""

from __future__ import annotations

import argparse

from halfcar_mj.cli._common import Command, add_quiet, add_timestep, timestep_option
from halfcar_mj.cli._output import check_folder


def _flags(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="out/bode", help="output folder")
    p.add_argument("--params", metavar="FILE",
                   help="TOML or JSON file of VehicleParams fields (default: the seed's Table 2)")
    add_timestep(p, "largest physics step of the MuJoCo sine runs (smaller at high "
                    "frequency)", "0.001")
    add_quiet(p)


def run(args: argparse.Namespace) -> int:
    """Compute the responses of the flags ``args``; print the table, write bode.png/json/md."""
    out = check_folder("--out", args.out)
    # lazy: a command imports its library only when it runs (`halfcar --help` loads no numpy)
    from halfcar_mj import frequency
    from halfcar_mj.params import VehicleParams

    params = VehicleParams.from_file(args.params) if args.params else None
    result = frequency.bode(params, **timestep_option(args))
    paths = frequency.write_bode(result, out)
    print(frequency.table_md(result))
    print(f"wrote {paths['png']}, {paths['json']}, {paths['md']}")
    return 0


#: ``register(sub)`` adds the sub-command to the ``halfcar`` parser.
register = Command("bode", "frequency responses, analytic and MuJoCo sine sweeps", _flags,
                   run).register
