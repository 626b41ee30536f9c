"""The grammar every sub-command shares: the parser, the shared flags and their wording.

Nothing here imports numpy or MuJoCo: ``halfcar --help`` and every
``halfcar SUB --help`` build their parsers from :mod:`halfcar_mj._names` alone,
and each command imports the library inside its ``run``.

- One error form: a bad flag value, an unknown name, a missing argument all give
  one line on stderr, ``halfcar SUB: error: ...``, exit code 2, no usage block.
  Unknown names read ``"--vehicle must be one of quarter, pitch, roll, full,
  got 'ful'; did you mean 'full'?"``, like the library's errors.
- One spelling and type per shared flag: :func:`add_vehicle`, :func:`add_quiet`,
  :func:`add_workers`, :func:`add_timestep`, :func:`add_scenario`,
  :func:`add_controller` (a test walks every parser and compares them).
- Every option's help says its unit and its default.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from halfcar_mj._names import CONTROLLERS, VEHICLES, one_of_message


@dataclass(frozen=True)
class Command:
    """A sub-command: its name, its one-line help, the flags it adds and what runs it.

    Each command module holds one and exports its :meth:`register` as ``register``.

    Parameters
    ----------
    name : str
        The sub-command (``"bode"``).
    help : str
        Its line in ``halfcar --help``.
    flags : callable
        ``flags(parser)`` adds the command's arguments.
    run : callable
        ``run(args) -> int``: runs the command on the parsed flags, returns the exit code.
    """

    name: str
    help: str
    flags: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]

    def register(self, sub) -> None:
        """Add the sub-command to ``sub`` (the ``halfcar`` parser's ``add_subparsers()``)."""
        p = sub.add_parser(self.name, help=self.help)
        self.flags(p)
        p.set_defaults(func=self.run)


class Formatter(argparse.HelpFormatter):
    """Help with ``(default: X)`` after every option that has a default.

    argparse makes it (``prog``, ``indent_increment``, ``max_help_position``,
    ``width``: those of :class:`argparse.HelpFormatter`).
    """

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if ("%(default)" in text or "default:" in text or default is None or default is False
                or default is argparse.SUPPRESS or not action.option_strings):
            return text
        shown = ",".join(default) if isinstance(default, (list, tuple)) else default
        return f"{text} (default: {shown})"


class Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors are one line (exit 2), with a did-you-mean.

    Its arguments are those of :class:`argparse.ArgumentParser`; the help
    formatter defaults to :class:`Formatter`.
    """

    def __init__(self, *args, **kwargs) -> None:
        kwargs.setdefault("formatter_class", Formatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str):  # noqa: D102 (argparse's hook)
        # "argument --vehicle: --vehicle must be ..." -> "--vehicle must be ..."
        m = re.match(r"argument ([^:]+): (.*)$", message, re.S)
        if m and m.group(2).startswith(m.group(1).split("/")[0]):
            message = m.group(2)
        m = re.match(r"argument (\S+): invalid choice: '([^']*)' \(choose from (.*)\)$", message)
        if m:  # a sub-command name
            options = re.findall(r"'([^']*)'", m.group(3)) or m.group(3).split(", ")
            message = one_of_message(m.group(1).lower(), m.group(2), options)
        sys.stderr.write(f"{self.prog}: error: {' '.join(message.split())} "
                         f"(see {self.prog} --help)\n")
        sys.exit(2)


class Choice:
    """An argparse ``type`` for one name out of a fixed list, with the package's wording.

    Parameters
    ----------
    flag : str
        The option, for the message (``"--vehicle"``).
    options : sequence of str
        The valid names.
    """

    def __init__(self, flag: str, options: Sequence[str]) -> None:
        self.flag, self.options = flag, tuple(options)
        self.__name__ = flag  # argparse names the type in some messages

    def __call__(self, value: str) -> str:
        """Return ``value`` if it is one of the options, else raise ArgumentTypeError.

        Parameters
        ----------
        value : str
            The text given on the command line.
        """
        if value not in self.options:
            raise argparse.ArgumentTypeError(one_of_message(self.flag, value, self.options))
        return value

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.flag!r}, {self.options!r})"

    @property
    def metavar(self) -> str:
        """``{a,b,c}``, as argparse shows ``choices``."""
        return "{" + ",".join(self.options) + "}"


class NameList(Choice):
    """An argparse ``type`` for a comma-separated list of names out of a fixed list.

    Its arguments are those of :class:`Choice` (``flag``, ``options``).
    """

    def __call__(self, value: str) -> str:
        """Return ``value`` (the names, checked) or raise ArgumentTypeError.

        Parameters
        ----------
        value : str
            Comma-separated names.
        """
        names = [c.strip() for c in value.split(",") if c.strip()]
        if not names:
            raise argparse.ArgumentTypeError(f"{self.flag} must name at least one of "
                                             f"{', '.join(self.options)}, got {value!r}")
        for name in names:
            if name not in self.options:
                raise argparse.ArgumentTypeError(one_of_message(self.flag, name, self.options))
        return ",".join(names)


def _positive_float(flag: str):
    def parse(text: str) -> float:
        """The number in ``text`` (finite, > 0), else ArgumentTypeError naming the flag."""
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{flag} must be a number, got {text!r}") from None
        if not value > 0 or value == float("inf"):
            raise argparse.ArgumentTypeError(f"{flag} must be a finite number > 0, got {text}")
        return value

    parse.__name__ = flag
    return parse


def _count(flag: str, low: int):
    def parse(text: str) -> int:
        """The integer in ``text`` (>= the bound), else ArgumentTypeError naming the flag."""
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{flag} must be an integer, got {text!r}") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"{flag} must be an integer >= {low}, got {value}")
        return value

    parse.__name__ = flag
    return parse


#: The shared types: one object per flag, so a test can see that they are alike.
VEHICLE = Choice("--vehicle", VEHICLES)
CONTROLLER = Choice("--controller", CONTROLLERS)
CONTROLLER_LIST = NameList("--controllers", CONTROLLERS)
TIMESTEP = _positive_float("--timestep")
WORKERS = _count("--workers", 0)


def add_vehicle(p: argparse.ArgumentParser, help: str, default: str | None = None) -> None:
    """Add ``--vehicle {quarter,pitch,roll,full}`` to the sub-command's parser ``p``.

    ``help`` says what the vehicle is for in this command; ``default`` is the
    default vehicle (None: the scenario's).
    """
    p.add_argument("--vehicle", type=VEHICLE, default=default, metavar=VEHICLE.metavar,
                   help=help)


def add_controller(p: argparse.ArgumentParser, default: str, help: str) -> None:
    """Add ``--controller NAME`` (a controller of :func:`halfcar_mj.controllers.make`) to ``p``.

    ``default`` is the default controller, ``help`` what it is for in this command.
    """
    p.add_argument("--controller", type=CONTROLLER, default=default, metavar="NAME",
                   help=f"{help}: one of {', '.join(CONTROLLERS)}")


def add_scenario(p: argparse.ArgumentParser, default: str = "seed") -> None:
    """Add ``--scenario NAME_OR_TOML`` to ``p``, with the scenario ``default`` (seed)."""
    p.add_argument("--scenario", default=default, metavar="NAME_OR_TOML",
                   help="shipped scenario name (halfcar scenarios lists them) or a TOML file")


def add_quiet(p: argparse.ArgumentParser) -> None:
    """Add ``--quiet`` to ``p``: no progress bar or status line on stderr (errors still print)."""
    p.add_argument("--quiet", action="store_true",
                   help="no progress bar or status lines on stderr (they show only on a "
                        "terminal anyway); errors and warnings still print")


def add_workers(p, what: str) -> None:
    """Add ``--workers N`` (0: in this process) and ``--scheduler ADDRESS``, exclusive, to ``p``.

    ``what`` names what the workers run (``"sweep batches"``).
    """
    grp = p.add_mutually_exclusive_group()
    grp.add_argument("--workers", type=WORKERS, metavar="N",
                     help=f"local Dask worker processes for the {what}; 0: run in this "
                          f"process, no Dask (default: the CPU cores; at most 2 x cores)")
    grp.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                     help="address of a running Dask scheduler (default: none, local workers)")


def add_timestep(p: argparse.ArgumentParser, help: str, default: str) -> None:
    """Add ``--timestep DT`` (s), the physics step that the stability check advises, to ``p``.

    ``help`` says which step it sets; ``default`` what applies without the flag
    (``"the scenario's"``, ``"0.0001"``).
    """
    p.add_argument("--timestep", type=TIMESTEP, metavar="DT",
                   help=f"{help}, s (default: {default})")


def with_timestep(scenario, timestep: float | None, vehicle: str | None = None):
    """The scenario (name, path or Scenario), on ``vehicle`` and at ``timestep`` when given.

    Imports the library: call it from a command's ``run``.

    Parameters
    ----------
    scenario : str, path or Scenario
        The ``--scenario`` value.
    timestep : float or None
        ``--timestep`` (s), replacing the scenario's ``[model] timestep``.
    vehicle : str or None
        ``--vehicle``: the scenario on that vehicle's defaults.
    """
    # lazy: a command imports its library only when it runs (`halfcar --help` loads no numpy)
    import dataclasses

    # lazy: a command imports its library only when it runs (`halfcar --help` loads no numpy)
    from halfcar_mj.scenario import load_scenario, with_vehicle

    if vehicle:
        scenario = with_vehicle(scenario, vehicle)
    if timestep is None:
        return scenario
    sc = load_scenario(scenario)
    return dataclasses.replace(sc, model=dataclasses.replace(sc.model, timestep=timestep))


def timestep_option(args: argparse.Namespace) -> dict[str, Any]:
    """``{"timestep": DT}`` when ``--timestep`` was given in ``args``, else ``{}``."""
    return {} if args.timestep is None else {"timestep": args.timestep}
