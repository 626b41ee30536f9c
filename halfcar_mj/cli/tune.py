"""``halfcar tune``: tune a controller's gains to minimise the cost J."""

from __future__ import annotations


def register(sub) -> None:
    """Add the ``tune`` sub-command."""
    p = sub.add_parser("tune", help="tune a controller's gains to minimise the cost J")
    p.add_argument("controller", choices=["fuzzy"], help="controller to tune")
    p.add_argument("--scenario", default="seed")
    p.add_argument("--maxiter", type=int, default=40, help="optimiser iterations")
    p.add_argument("--out", help="write the tuned options to this JSON file")
    p.set_defaults(func=run)


def run(args) -> int:
    """Tune and print the result."""
    from halfcar_mj.tune import cli_tune

    return cli_tune(args)
