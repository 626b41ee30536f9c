"""The ``halfcar`` command line.

Every sub-command returns an exit code: 0 on success, 1 when a validation or
check fails, 2 on bad input (one line on stderr, no traceback).

Building the parsers imports neither numpy nor MuJoCo (``halfcar --help`` is
instant); each command imports the library inside its ``run``. The shared
grammar (flags, types, error wording) is in :mod:`halfcar_mj.cli._common`.
"""

from __future__ import annotations

import argparse
import importlib
import re
import sys

from halfcar_mj.cli._common import Parser
from halfcar_mj.errors import HalfcarError

#: Sub-command modules, in the order ``halfcar --help`` lists them. Each has
#: ``register(subparsers)``, which adds its parser and sets ``func``.
COMMANDS = ("validate", "scenarios", "compare", "mathworks", "league", "tune", "bode", "render",
            "sweep")


class _Version(argparse.Action):
    """``--version``: read from the package metadata only when asked (~80 ms to import)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS,
                 help="print the version of halfcar-mj and exit"):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        # lazy: a command imports its library only when it runs (`halfcar --help` loads no numpy)
        import halfcar_mj

        print(f"halfcar {halfcar_mj.__version__}")
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``halfcar`` command (imports no numpy, no MuJoCo)."""
    parser = Parser(prog="halfcar", description="Vehicle active suspension in MuJoCo.")
    parser.add_argument("--version", action=_Version)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f"halfcar_mj.cli.{name}").register(sub)
    return parser


def _advice(args: argparse.Namespace, message: str) -> str:
    """Point the stability check's timestep advice at the flag or key that sets it.

    ``"... use timestep <= 1e-05 s"`` gains ``": rerun with --timestep 1e-05"``
    (or the scenario key, for a command without ``--timestep``); ``"... use a
    smaller timestep or control period"`` gains the flag's name.
    """
    m = re.search(r"use timestep <= (\S+) s", message)
    if m is not None:
        if hasattr(args, "timestep"):
            return f"{message}: rerun with --timestep {m.group(1)}"
        return f"{message}: set timestep = {m.group(1)} in the [model] table of the scenario file"
    if "use a smaller timestep" in message:
        where = ("--timestep" if hasattr(args, "timestep")
                 else "timestep in the [model] table of the scenario file")
        return f"{message} ({where})"
    return message


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``halfcar``; returns the exit code.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (``sys.argv[1:]`` when omitted).
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    from halfcar_mj.cli.sweep import default_action  # `halfcar sweep FILE` = `sweep run FILE`

    argv = default_action(argv)
    args = build_parser().parse_args(argv)
    # lazy: a command imports its library only when it runs (`halfcar --help` loads no numpy)
    from halfcar_mj._progress import quiet_scope

    try:
        with quiet_scope(getattr(args, "quiet", False)):
            return int(args.func(args) or 0)
    except HalfcarError as exc:
        text = " ".join(str(exc).split())  # one line, whatever the message held
        print(f"halfcar {args.command}: error: {_advice(args, text)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"halfcar {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
