"""``halfcar mathworks``: the MathWorks H-infinity suspension example, in MuJoCo."""

from __future__ import annotations

import argparse

from halfcar_mj.cli._common import add_quiet


def register(sub) -> None:
    """Add the ``mathworks`` sub-command.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The sub-command collection of the ``halfcar`` parser.
    """
    p = sub.add_parser("mathworks", help="reproduce the MathWorks H-infinity active-suspension "
                                         "example (three designs beside passive) in MuJoCo")
    p.add_argument("--out", default="out/mathworks", help="output folder")
    add_quiet(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Design, run and tabulate; print the table.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command-line flags.
    """
    from halfcar_mj.cli._output import check_folder

    out = check_folder("--out", args.out)
    from halfcar_mj._progress import status
    from halfcar_mj.compare import mathworks

    with status("designing the three H-infinity controllers and running them"):
        rows = mathworks.reproduce()
    paths = mathworks.write(rows, out)
    print(paths[0].read_text(), end="")
    return 0
