"""``halfcar sweep run|report``: parameter / Monte-Carlo sweeps on Dask into SQLite.

``halfcar sweep FILE`` is short for ``halfcar sweep run FILE``, and
``halfcar sweep-report DB`` for ``halfcar sweep report DB``.
"""

from __future__ import annotations

import sys

from halfcar_mj.cli._common import add_quiet, add_workers

_ACTIONS = ("run", "report")


def default_action(argv: list[str]) -> list[str]:
    """``sweep FILE ...`` -> ``sweep run FILE ...`` (other command lines unchanged).

    Parameters
    ----------
    argv : list of str
        The command line after the program name.
    """
    if argv[:1] == ["sweep"] and len(argv) > 1 and argv[1] not in (*_ACTIONS, "-h", "--help"):
        return ["sweep", "run", *argv[1:]]
    return argv


def _add_run(p) -> None:
    p.add_argument("sweep_file", help="sweep TOML file, or a shipped sweep's name")
    p.add_argument("--out", default="out/sweep.sqlite", help="SQLite results file")
    add_workers(p, "sweep's batches")
    p.add_argument("--add", action="store_true",
                   help="store a sweep whose definition differs from the file's as a "
                        "separate sweep")
    add_quiet(p)
    p.set_defaults(func=run)


def _add_report(p) -> None:
    p.add_argument("db", help="SQLite results file")
    p.add_argument("--out", default="out/sweep-report", help="output folder")
    p.add_argument("--csv", metavar="FILE",
                   help="also export every run to this CSV file (default: none)")
    p.set_defaults(func=run_report)


def register(sub) -> None:
    """Add ``sweep`` (with ``run`` and ``report``) and the ``sweep-report`` alias.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The sub-command collection of the ``halfcar`` parser.
    """
    p = sub.add_parser("sweep", help="parameter / Monte-Carlo sweep on Dask into SQLite",
                       description="halfcar sweep FILE is short for halfcar sweep run FILE.")
    actions = p.add_subparsers(dest="sweep_action", required=True, metavar="ACTION")
    _add_run(actions.add_parser("run", help="run a sweep file into a results file"))
    _add_report(actions.add_parser("report", help="percentiles, box plots and CSV of a "
                                                  "results file"))
    _add_report(sub.add_parser("sweep-report", help="same as: halfcar sweep report DB"))


def run(args) -> int:
    """Run a sweep: print the counts of what this run stored.

    Parameters
    ----------
    args : argparse.Namespace
        ``sweep_file``, ``out``, ``workers``, ``scheduler``, ``add``, ``quiet``.
    """
    # lazy: a command imports its library only when it runs (`halfcar --help` loads no numpy)
    from halfcar_mj.sweep import cap_workers, load_sweep, run_sweep

    sw = load_sweep(args.sweep_file)
    workers = args.workers
    if workers is not None:
        workers, warning = cap_workers(workers)
        if warning:
            print(f"halfcar sweep: warning: {warning}", file=sys.stderr)
    stats = run_sweep(sw, args.out, workers=workers, scheduler=args.scheduler,
                      quiet=args.quiet, add=args.add)
    added = " (stored as a separate sweep)" if stats["new_definition"] and args.add else ""
    new = stats["ok"] + stats["failed"]
    if not new and not stats["lost"]:
        print(f"sweep {sw.name}: all {stats['total']} runs already stored in {args.out}{added}")
        return 0
    rate = f", {new / stats['seconds']:.1f} runs/s" if stats["seconds"] > 0 and new else ""
    where = f"on {stats['workers']} workers" if stats["workers"] else "in this process"
    print(f"sweep {sw.name}: {stats['total']} runs, {stats['skipped']} already stored, "
          f"{new} new ({stats['ok']} ok, {stats['failed']} failed) in "
          f"{stats['seconds']:.1f} s{rate} {where} -> {args.out}{added}")
    if stats["lost"]:
        print(f"sweep {sw.name}: {stats['lost']} batches lost; run the same command again to "
              f"finish", file=sys.stderr)
        return 1
    return 0


def run_report(args) -> int:
    """Report on a results file.

    Parameters
    ----------
    args : argparse.Namespace
        ``db``, ``out``, ``csv``.
    """
    # lazy: a command imports its library only when it runs (`halfcar --help` loads no numpy)
    from halfcar_mj.sweep import report

    res = report(args.db, args.out, args.csv)
    print(f"{res['runs']} runs -> " + ", ".join(str(f) for f in res["files"]))
    return 0
