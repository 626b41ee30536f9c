"""The ``halfcar`` command line.

Every sub-command returns an exit code: 0 on success, 1 when a validation or
check fails, 2 on bad input (one line on stderr, no traceback).
"""

from __future__ import annotations

import argparse
import importlib
import sys

from halfcar_mj.errors import HalfcarError

#: Sub-command modules, in the order ``halfcar --help`` lists them. Each has
#: ``register(subparsers)``, which adds its parser and sets ``func``.
COMMANDS = ("validate", "scenarios", "compare", "mathworks", "tune", "bode", "render", "sweep")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``halfcar`` command."""
    parser = argparse.ArgumentParser(
        prog="halfcar", description="Vehicle active suspension in MuJoCo."
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f"halfcar_mj.cli.{name}").register(sub)
    return parser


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
    try:
        return int(args.func(args) or 0)
    except HalfcarError as exc:
        print(f"halfcar {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"halfcar {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
