"""``halfcar league``: tune every controller with the same budget, rank them on held-out roads."""

from __future__ import annotations

import argparse
import sys

from halfcar_mj._names import CONTROLLERS
from halfcar_mj.cli._common import CONTROLLER_LIST, Command, add_quiet, add_vehicle, add_workers
from halfcar_mj.cli._output import check_folder

#: LeagueOptions fields a flag sets; a flag left out takes the preset's value or the default.
_FIELDS: tuple[str, ...] = ("train", "test", "budget", "seed", "seeds", "travel_limit",
                            "force_budget", "duration", "sweep_points", "geometry", "engine")


def _flags(p: argparse.ArgumentParser) -> None:
    add_vehicle(p, "vehicle of the league (default: pitch; with --preset: every vehicle, "
                   "one after the other)")
    p.add_argument("--preset", choices=("paper",), default=None,
                   help="a named setting (halfcar_mj.league.PRESETS; docs/guide/"
                        "league-paper.md): its values are the defaults of the flags below, "
                        "each vehicle goes to OUT/VEHICLE and OUT/league.md states the setting")
    # The league's controllers are all of make()'s (a test checks league.space against it).
    p.add_argument("--controllers", type=CONTROLLER_LIST, default=None, metavar="NAMES",
                   help="comma-separated controller names (default: every one that "
                        f"supports the vehicle, of {','.join(CONTROLLERS)})")
    p.add_argument("--train", help="training road set (default: iso-train)")
    p.add_argument("--test", help="test road set, held-out seeds (default: iso-test)")
    p.add_argument("--budget", type=int,
                   help="cap on the objective evaluations of each search (each: every "
                        "training road; default 10); a search stops earlier once converged "
                        "(at evaluation k >= 8, at most 1 %% better than at ceil(0.75 k))")
    p.add_argument("--seed", type=int, help="first optimiser seed (default 0)")
    p.add_argument("--seeds", type=int,
                   help="optimiser seeds per controller (SEED, SEED+1, ...; default 3); the "
                        "test set ranks the best seed's tuned point")
    p.add_argument("--travel-limit", type=float, help="peak travel limit, m (default 0.1)")
    p.add_argument("--force-budget", type=float, help="RMS force budget, N (default 1000)")
    p.add_argument("--duration", type=float, metavar="S",
                   help="simulated time of every road, s (default: the road set's)")
    p.add_argument("--sweep-points", type=int,
                   help="points of the LQR / H-inf trade-off curves (0: none; default 5)")
    p.add_argument("--geometry", choices=("spatial", "joint"),
                   help="suspension geometry of the model (default: spatial)")
    p.add_argument("--engine", choices=("mujoco", "linear", "auto"),
                   help="simulation engine (default: mujoco; auto: the linear engine where "
                        "it is proven exact, docs/guide/engines.md)")
    p.add_argument("--out", default="out/league", help="output folder")
    p.add_argument("--db", metavar="FILE",
                   help="SQLite results file (default: OUT/league.sqlite; not with --preset)")
    add_workers(p, "league's runs")
    add_quiet(p)


def _options(args: argparse.Namespace, vehicle: str):
    """The LeagueOptions of the flags: the preset's values (or the defaults), then the flags'."""
    # lazy: a command imports its library only when it runs (`halfcar --help` loads no numpy)
    from halfcar_mj.league import LeagueOptions, preset

    names = tuple(args.controllers.split(",")) if args.controllers else ()
    given = {f: getattr(args, f) for f in _FIELDS if getattr(args, f) is not None}
    if args.preset:
        return preset(args.preset, vehicle, controllers=names, **given)
    return LeagueOptions(vehicle=vehicle, controllers=names, **given)


def run(args: argparse.Namespace) -> int:
    """Check the input, run the league, write the report, print the ranking.

    ``args`` holds the parsed flags.
    """
    # lazy: a command imports its library only when it runs (`halfcar --help` loads no numpy)
    from pathlib import Path

    # lazy: a command imports its library only when it runs (`halfcar --help` loads no numpy)
    from halfcar_mj._progress import shown
    from halfcar_mj.errors import ParameterError
    from halfcar_mj.league import paper, report, run_league
    from halfcar_mj.league.run import PRESET_VEHICLES

    if args.preset and args.db:
        raise ParameterError(f"--db {args.db}: not with --preset (each vehicle has its own "
                             f"OUT/VEHICLE/league.sqlite)")
    if args.preset:
        vehicles = (args.vehicle,) if args.vehicle else PRESET_VEHICLES
    else:
        vehicles = (args.vehicle or "pitch",)
    plan = [(v, _options(args, v)) for v in vehicles]  # every vehicle checked before any runs
    out = check_folder("--out", args.out)
    for vehicle, opts in plan:
        where = out / vehicle if args.preset else out
        db = Path(args.db) if args.db else where / "league.sqlite"
        # Progress lines follow the package's rule: on a terminal, and not under --quiet.
        log = ((lambda s, v=vehicle: print(f"halfcar league {v}: {s}", file=sys.stderr))
               if shown() else None)
        res = run_league(opts, db, workers=args.workers, scheduler=args.scheduler, log=log,
                         quiet=args.quiet)
        files = report.write(res, where)
        print("\n".join(report.ranking_lines(res)))
        r = res["runs"]
        print(f"league {opts.vehicle}: {r['new']} runs new, {r['stored']} stored, "
              f"{r['wall_seconds']:.1f} s -> {', '.join(str(f) for f in files)}")
    if args.preset:
        print(f"league {args.preset}: -> {paper.write(args.preset, out)}")
    return 0


#: ``register(sub)`` adds the sub-command to the ``halfcar`` parser.
register = Command("league", "tune controllers with one budget, rank on held-out roads",
                   _flags, run).register
