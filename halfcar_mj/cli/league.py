"""``halfcar league``: tune every controller with the same budget, rank them on held-out roads."""

from __future__ import annotations

import argparse
import sys

from halfcar_mj._names import CONTROLLERS
from halfcar_mj.cli._common import CONTROLLER_LIST, Command, add_quiet, add_vehicle, add_workers
from halfcar_mj.cli._output import check_folder


def _flags(p: argparse.ArgumentParser) -> None:
    add_vehicle(p, "vehicle of the league", default="pitch")
    # The league's controllers are all of make()'s (a test checks league.space against it).
    p.add_argument("--controllers", type=CONTROLLER_LIST, default=None, metavar="NAMES",
                   help="comma-separated controller names (default: every one that "
                        f"supports the vehicle, of {','.join(CONTROLLERS)})")
    p.add_argument("--train", default="iso-train", help="training road set")
    p.add_argument("--test", default="iso-test", help="test road set (held-out seeds)")
    p.add_argument("--budget", type=int, default=10,
                   help="cap on the objective evaluations of each search (each: every "
                        "training road); a search stops earlier once converged (at "
                        "evaluation k >= 8, at most 1 %% better than at ceil(0.75 k))")
    p.add_argument("--seed", type=int, default=0, help="first optimiser seed")
    p.add_argument("--seeds", type=int, default=3,
                   help="optimiser seeds per controller (SEED, SEED+1, ...); the test set "
                        "ranks the best seed's tuned point")
    p.add_argument("--travel-limit", type=float, default=0.1, help="peak travel limit, m")
    p.add_argument("--force-budget", type=float, default=1000.0, help="RMS force budget, N")
    p.add_argument("--duration", type=float, metavar="S",
                   help="simulated time of every road, s (default: the road set's)")
    p.add_argument("--sweep-points", type=int, default=5,
                   help="points of the LQR / H-inf trade-off curves (0: none)")
    p.add_argument("--out", default="out/league", help="output folder")
    p.add_argument("--db", metavar="FILE",
                   help="SQLite results file (default: OUT/league.sqlite)")
    add_workers(p, "league's runs")
    add_quiet(p)


def run(args: argparse.Namespace) -> int:
    """Check the input, run the league, write the report, print the ranking.

    ``args`` holds the parsed flags.
    """
    # lazy: a command imports its library only when it runs (`halfcar --help` loads no numpy)
    from pathlib import Path

    # lazy: a command imports its library only when it runs (`halfcar --help` loads no numpy)
    from halfcar_mj._progress import shown
    from halfcar_mj.league import LeagueOptions, report, run_league

    names = tuple(args.controllers.split(",")) if args.controllers else ()
    opts = LeagueOptions(vehicle=args.vehicle, controllers=names, train=args.train,
                         test=args.test, budget=args.budget, seed=args.seed, seeds=args.seeds,
                         travel_limit=args.travel_limit, force_budget=args.force_budget,
                         duration=args.duration, sweep_points=args.sweep_points)
    out = check_folder("--out", args.out)
    db = Path(args.db) if args.db else out / "league.sqlite"
    # Progress lines follow the package's rule: on a terminal, and not under --quiet.
    log = (lambda s: print(f"halfcar league: {s}", file=sys.stderr)) if shown() else None
    res = run_league(opts, db, workers=args.workers, scheduler=args.scheduler, log=log,
                     quiet=args.quiet)
    files = report.write(res, out)
    print("\n".join(report.ranking_lines(res)))
    r = res["runs"]
    print(f"league {opts.vehicle}: {r['new']} runs new, {r['stored']} stored, "
          f"{r['wall_seconds']:.1f} s -> {', '.join(str(f) for f in files)}")
    return 0


#: ``register(sub)`` adds the sub-command to the ``halfcar`` parser.
register = Command("league", "tune controllers with one budget, rank on held-out roads",
                   _flags, run).register
