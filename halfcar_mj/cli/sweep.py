"""``halfcar sweep``: parameter / Monte-Carlo sweeps on Dask into SQLite."""

from __future__ import annotations


def register(sub) -> None:
    """Add the ``sweep`` and ``sweep-report`` sub-commands."""
    p = sub.add_parser("sweep", help="parameter / Monte-Carlo sweep on Dask into SQLite")
    p.add_argument("sweep_file", help="sweep TOML file")
    p.add_argument("--out", default="out/sweep.sqlite", help="SQLite results file")
    grp = p.add_mutually_exclusive_group()
    grp.add_argument("--workers", type=int, help="local worker processes (default: cores)")
    grp.add_argument("--scheduler", help="address of a running Dask scheduler, tcp://HOST:PORT")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)

    p = sub.add_parser("sweep-report", help="report on a sweep (also: halfcar sweep report DB)")
    p.add_argument("db", help="SQLite results file")
    p.add_argument("--out", default="out/sweep-report", help="output folder")
    p.add_argument("--csv", help="also export every run to this CSV file")
    p.set_defaults(func=run_report)


def run(args) -> int:
    """Run a sweep."""
    from halfcar_mj.sweep import cli_sweep

    return cli_sweep(args)


def run_report(args) -> int:
    """Report on a results file."""
    from halfcar_mj.sweep import cli_sweep_report

    return cli_sweep_report(args)
