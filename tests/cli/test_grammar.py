"""One CLI grammar: every parser walked, shared flags alike, one error form, light parsers."""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

import pytest

from halfcar_mj import _names
from halfcar_mj.cli import COMMANDS, build_parser
from tests.cli._run import assert_usage_error, halfcar


def _parsers(parser: argparse.ArgumentParser, prefix: str = "halfcar"):
    """(command line, parser) of every parser and sub-parser, depth first."""
    yield prefix, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _parsers(sub, f"{prefix} {name}")


def _options():
    """(command, option string, action) of every option of every parser."""
    for cmd, parser in _parsers(build_parser()):
        for action in parser._actions:
            if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
                continue
            for flag in action.option_strings or [action.dest]:
                yield cmd, flag, action


def test_every_subcommand_is_walked() -> None:
    cmds = {cmd for cmd, _ in _parsers(build_parser())}
    assert {f"halfcar {c}" for c in COMMANDS} <= cmds
    assert {"halfcar sweep run", "halfcar sweep report"} <= cmds


def test_every_option_has_help_with_its_default() -> None:
    parser = build_parser()
    missing, no_default = [], []
    for cmd, flag, action in _options():
        if not (action.help or "").strip():
            missing.append(f"{cmd} {flag}")
        if not action.option_strings or isinstance(action, argparse._StoreTrueAction):
            continue
        if flag == "--version":
            continue
        formatter = parser._get_formatter()
        shown = formatter._expand_help(action) if action.help else ""
        if "default" not in shown:
            no_default.append(f"{cmd} {flag}: {shown!r}")
    assert missing == []
    assert no_default == []


def test_shared_options_are_spelled_and_typed_alike() -> None:
    seen: dict[str, tuple] = {}
    different = []
    for cmd, flag, action in _options():
        if not flag.startswith("--"):
            continue
        kind = (type(action).__name__, action.type, tuple(action.choices or ()), action.metavar)
        if flag in seen and seen[flag][1] != kind:
            different.append(f"{flag}: {seen[flag][0]} {seen[flag][1]} vs {cmd} {kind}")
        seen.setdefault(flag, (cmd, kind))
    assert different == []
    # The flags every command spells the same way exist where they must.
    where = {}
    for cmd, flag, _action in _options():
        where.setdefault(flag, set()).add(cmd)
    assert {"halfcar validate", "halfcar compare", "halfcar render", "halfcar league"} <= \
        where["--vehicle"]
    assert {"halfcar sweep run", "halfcar league"} <= where["--workers"]
    assert {"halfcar sweep run", "halfcar league", "halfcar render", "halfcar compare",
            "halfcar tune", "halfcar bode"} <= where["--quiet"]
    assert {"halfcar validate", "halfcar compare", "halfcar render", "halfcar tune",
            "halfcar bode"} <= where["--timestep"]


def test_vehicle_choices_are_the_library_s() -> None:
    from halfcar_mj.params import PARAMS, VEHICLES

    assert _names.VEHICLES == VEHICLES == tuple(PARAMS)
    for _cmd, flag, action in _options():
        if flag == "--vehicle":
            assert action.type.options == VEHICLES


def test_name_lists_match_the_modules_that_check_them() -> None:
    from halfcar_mj.controllers import CONTROLLERS
    from halfcar_mj.league.space import LEAGUE_CONTROLLERS
    from halfcar_mj.render import options

    assert _names.CONTROLLERS == CONTROLLERS == LEAGUE_CONTROLLERS
    assert (_names.CAMERAS, _names.LAYOUTS, _names.QUALITIES) == \
        (options.CAMERAS, options.LAYOUTS, options.QUALITIES)


def test_did_you_mean() -> None:
    assert _names.did_you_mean("fuzy", _names.CONTROLLERS) == "; did you mean 'fuzzy'?"
    assert _names.did_you_mean("LQR", _names.CONTROLLERS) == "; did you mean 'lqr'?"
    assert _names.did_you_mean("zzzzzz", _names.CONTROLLERS) == ""
    assert _names.did_you_mean(3, _names.CONTROLLERS) == ""


def test_library_choice_suggests_too() -> None:
    from halfcar_mj import _checks
    from halfcar_mj.errors import ParameterError

    with pytest.raises(ParameterError, match=r"^vehicle must be one of quarter, pitch, roll, "
                                             r"full, got 'ful'; did you mean 'full'\?$"):
        _checks.choice("vehicle", "ful", _names.VEHICLES)


@pytest.mark.parametrize(("args", "needles"), [
    (("render", "--controller", "fuzy"),
     ("halfcar render: error: --controller must be one of passive, lqr, fuzzy",
      "got 'fuzy'; did you mean 'fuzzy'?")),
    (("compare", "--controllers", "passive,fuzy"),
     ("halfcar compare: error: --controllers must be one of passive, lqr, fuzzy",
      "got 'fuzy'; did you mean 'fuzzy'?")),
    (("league", "--vehicle", "ful"),
     ("--vehicle must be one of quarter, pitch, roll, full, got 'ful'; did you mean 'full'?",)),
    (("validate", "--vehicle", "Pitch"), ("got 'Pitch'; did you mean 'pitch'?",)),
    (("render", "--camera", "sid"),
     ("--camera must be one of side, chase, front, got 'sid'; did you mean 'side'?",)),
    (("rendr",), ("command must be one of", "got 'rendr'; did you mean 'render'?")),
    (("sweep", "run", "x.toml", "--workers", "-1"), ("--workers must be an integer >= 0",)),
    (("validate", "--timestep", "0"), ("--timestep must be a finite number > 0, got 0",)),
    (("validate", "--timestep", "abc"), ("--timestep must be a number, got 'abc'",)),
    (("render", "--width", "abc"), ("--width", "'abc'")),
    (("tune",), ("required", "controller")),
])
def test_parse_errors_are_one_line_in_one_wording(args, needles) -> None:
    proc = halfcar(*args, timeout=60)
    line = assert_usage_error(proc, *needles)
    assert "usage:" not in proc.stderr and proc.stdout == ""
    assert line.count("error:") == 1


def test_version_comes_from_the_package_metadata() -> None:
    from importlib import metadata

    proc = halfcar("--version", timeout=60)
    assert proc.returncode == 0 and proc.stderr == ""
    assert proc.stdout.strip() == f"halfcar {metadata.version('halfcar-mj')}"


_PROBE = """
import json, sys
sys.argv = ["halfcar", *json.loads(sys.argv[1])]
from halfcar_mj.cli import main
try:
    main()
except SystemExit as exc:
    code = exc.code
heavy = ["numpy", "mujoco", "scipy", "control", "numba", "dask", "matplotlib"]
print(json.dumps([code, [m for m in heavy if m in sys.modules]]))
"""


@pytest.mark.parametrize("args", [["--help"], ["--version"], *[[c, "--help"] for c in COMMANDS],
                                  ["sweep", "run", "--help"], ["sweep", "report", "--help"],
                                  ["sweep-report", "--help"]])
def test_help_imports_neither_numpy_nor_mujoco(args) -> None:
    proc = subprocess.run([sys.executable, "-c", _PROBE, json.dumps(args)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    code, loaded = json.loads(proc.stdout.strip().splitlines()[-1])
    assert code in (0, None)
    assert loaded == []


def test_timestep_defaults_in_help_are_the_library_s() -> None:
    import inspect

    from halfcar_mj import frequency, validate

    helps = {cmd: action.help for cmd, flag, action in _options() if flag == "--timestep"}
    assert helps["halfcar validate"].endswith(f"(default: {validate.TIME_DOMAIN_DT:g})")
    bode_default = inspect.signature(frequency.bode).parameters["timestep"].default
    assert helps["halfcar bode"].endswith(f"(default: {bode_default:g})")
