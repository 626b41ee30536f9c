"""The ``halfcar`` command line.

Every sub-command returns an exit code: 0 on success, 1 when a validation or
check fails, 2 on bad input (one line on stderr, no traceback).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from halfcar_mj.errors import HalfcarError


def _validate(args: argparse.Namespace) -> int:
    from halfcar_mj.params import VehicleParams
    from halfcar_mj.validate import validate

    params = VehicleParams.from_file(args.params) if args.params else VehicleParams()
    result = validate(params)
    print(result.table())
    if args.json:
        _write_json(Path(args.json), result.to_dict())
    return 0 if result.ok else 1


def _scenarios(args: argparse.Namespace) -> int:
    from halfcar_mj.scenario import load_scenario, shipped_scenarios

    for name in shipped_scenarios():
        sc = load_scenario(name)
        print(f"{name:<16} {sc.description}")
    return 0


def _write_json(path: Path, data: dict) -> None:
    """Write JSON atomically: a temporary file renamed into place."""
    tmp = path.with_name(path.name + ".part")
    try:
        tmp.write_text(json.dumps(data, indent=2, allow_nan=False) + "\n")
        tmp.replace(path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise HalfcarError(f"cannot write {path}: {exc.strerror}") from None


def _lazy(module: str, func: str):
    def handler(args: argparse.Namespace) -> int:
        import importlib

        return getattr(importlib.import_module(module), func)(args)

    return handler


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``halfcar`` command."""
    parser = argparse.ArgumentParser(
        prog="halfcar", description="Half-car active suspension in MuJoCo."
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("validate", help="prove the MuJoCo model equals the analytic model")
    p.add_argument("--params", help="TOML or JSON file of VehicleParams fields")
    p.add_argument("--json", help="also write the checks to this JSON file")
    p.set_defaults(func=_validate)

    p = sub.add_parser("scenarios", help="list the shipped scenarios")
    p.set_defaults(func=_scenarios)

    p = sub.add_parser("compare", help="run controllers on a scenario and write a report")
    p.add_argument("--scenario", default="seed", help="shipped name or TOML path (default seed)")
    p.add_argument("--controllers", default="passive,fuzzy,lqr,skyhook",
                   help="comma-separated controller names")
    p.add_argument("--out", default="out/compare", help="output folder")
    p.add_argument("--tuned", action="store_true", help="also tune the fuzzy gains and show them")
    p.add_argument("--video", action="store_true", help="also render a side-by-side video")
    _video_args(p)
    p.set_defaults(func=_lazy("halfcar_mj.report", "cli_compare"))

    p = sub.add_parser("tune", help="tune a controller's gains to minimise the cost J")
    p.add_argument("controller", choices=["fuzzy"], help="controller to tune")
    p.add_argument("--scenario", default="seed")
    p.add_argument("--maxiter", type=int, default=40, help="optimiser iterations")
    p.add_argument("--out", help="write the tuned options to this JSON file")
    p.set_defaults(func=_lazy("halfcar_mj.tune", "cli_tune"))

    p = sub.add_parser("bode", help="frequency responses, analytic and MuJoCo sine sweeps")
    p.add_argument("--out", default="out/bode", help="output folder")
    p.add_argument("--params", help="TOML or JSON file of VehicleParams fields")
    p.set_defaults(func=_lazy("halfcar_mj.frequency", "cli_bode"))

    p = sub.add_parser("render", help="render one run to an MP4")
    p.add_argument("--scenario", default="seed")
    p.add_argument("--controller", default="lqr")
    p.add_argument("--out", default="out/run.mp4", help="MP4 file to write")
    _video_args(p)
    p.set_defaults(func=_lazy("halfcar_mj.render", "cli_render"))

    p = sub.add_parser("sweep", help="parameter / Monte-Carlo sweep on Dask into SQLite")
    p.add_argument("sweep_file", help="sweep TOML file")
    p.add_argument("--out", default="out/sweep.sqlite", help="SQLite results file")
    grp = p.add_mutually_exclusive_group()
    grp.add_argument("--workers", type=int, help="local worker processes (default: cores)")
    grp.add_argument("--scheduler", help="address of a running Dask scheduler, tcp://HOST:PORT")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_lazy("halfcar_mj.sweep", "cli_sweep"))

    p = sub.add_parser("sweep-report", help="report on a sweep (also: halfcar sweep report DB)")
    p.add_argument("db", help="SQLite results file")
    p.add_argument("--out", default="out/sweep-report", help="output folder")
    p.add_argument("--csv", help="also export every run to this CSV file")
    p.set_defaults(func=_lazy("halfcar_mj.sweep", "cli_sweep_report"))
    return parser


def _video_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.add_argument("--fps", type=int, default=30)
    p.add_argument("--seconds", type=float, help="length of video (default: whole run)")
    p.add_argument("--camera", choices=["side", "chase"], default="side")
    p.add_argument("--quality", choices=["fast", "high"], default="fast")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``halfcar``; returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:2] == ["sweep", "report"]:
        argv = ["sweep-report", *argv[2:]]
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
