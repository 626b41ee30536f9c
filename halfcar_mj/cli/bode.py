"""``halfcar bode``: analytic frequency responses with MuJoCo sine-sweep points."""

from __future__ import annotations


def register(sub) -> None:
    """Add the ``bode`` sub-command."""
    p = sub.add_parser("bode", help="frequency responses, analytic and MuJoCo sine sweeps")
    p.add_argument("--out", default="out/bode", help="output folder")
    p.add_argument("--params", help="TOML or JSON file of VehicleParams fields")
    p.set_defaults(func=run)


def run(args) -> int:
    """Write the bode plots."""
    from halfcar_mj.frequency import cli_bode

    return cli_bode(args)
