"""``halfcar mathworks``: the MathWorks H-infinity suspension example, in MuJoCo."""

from __future__ import annotations

import argparse

from halfcar_mj.cli._common import Command, add_quiet


def _flags(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="out/mathworks", help="output folder")
    add_quiet(p)


def run(args: argparse.Namespace) -> int:
    """Design, run and tabulate into the folder ``args.out``; print the table."""
    # lazy: a command imports its library only when it runs (`halfcar --help` loads no numpy)
    from halfcar_mj.cli._output import check_folder

    out = check_folder("--out", args.out)
    # lazy: a command imports its library only when it runs (`halfcar --help` loads no numpy)
    from halfcar_mj._progress import status
    from halfcar_mj.compare import mathworks

    with status("designing the three H-infinity controllers and running them"):
        rows = mathworks.reproduce()
    paths = mathworks.write(rows, out)
    print(paths[0].read_text(), end="")
    return 0


#: ``register(sub)`` adds the sub-command to the ``halfcar`` parser.
register = Command("mathworks", "reproduce the MathWorks H-infinity active-suspension example "
                   "(three designs beside passive) in MuJoCo", _flags, run).register
