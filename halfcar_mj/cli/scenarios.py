"""``halfcar scenarios``: list the shipped scenarios."""

from __future__ import annotations

import argparse


def register(sub) -> None:
    """Add the ``scenarios`` sub-command.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The sub-command collection of the ``halfcar`` parser.
    """
    p = sub.add_parser("scenarios", help="list the shipped scenarios")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print each shipped scenario with its description.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command-line flags.
    """
    from halfcar_mj.scenario import load_scenario, shipped_scenarios

    for name in shipped_scenarios():
        sc = load_scenario(name)
        print(f"{name:<16} {sc.description}")
    return 0
