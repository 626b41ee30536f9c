"""``halfcar scenarios``: list the shipped scenarios."""

from __future__ import annotations

import argparse

from halfcar_mj.cli._common import Command


def _flags(p: argparse.ArgumentParser) -> None:
    """No flags: the command lists what is shipped."""


def run(args: argparse.Namespace) -> int:
    """Print each shipped scenario with its description (``args``: no flags are read)."""
    # lazy: a command imports its library only when it runs (`halfcar --help` loads no numpy)
    from halfcar_mj.scenario import load_scenario, shipped_scenarios

    for name in shipped_scenarios():
        sc = load_scenario(name)
        print(f"{name:<16} {sc.description}")
    return 0


#: ``register(sub)`` adds the sub-command to the ``halfcar`` parser.
register = Command("scenarios", "list the shipped scenarios", _flags, run).register
