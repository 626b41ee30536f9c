"""MkDocs hook: the CLI reference, rendered from the ``halfcar`` argparse parsers at build time.

A page that holds the line ``<!-- cli-reference -->`` gets, in its place, one
section per sub-command (and per action of ``halfcar sweep``): its help line,
its usage, and a table of its arguments with their help text. The text is that
of :func:`halfcar_mj.cli.build_parser`, so the page cannot drift from the
command. Building the parsers imports neither numpy nor MuJoCo.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

PLACEHOLDER = "<!-- cli-reference -->"
#: Width of the usage lines, characters.
WIDTH = 90


def _subparsers(parser: argparse.ArgumentParser) -> list[tuple[str, str, argparse.ArgumentParser]]:
    """(name, help, parser) of every sub-command of ``parser``, in registration order."""
    out = []
    for action in parser._actions:  # argparse keeps no public list of sub-parsers
        if isinstance(action, argparse._SubParsersAction):
            helps = {a.dest: a.help or "" for a in action._choices_actions}
            for name, sub in action.choices.items():
                out.append((name, helps.get(name, ""), sub))
    return out


def _cell(text: str) -> str:
    return " ".join(text.split()).replace("|", "\\|")


def _arguments_table(parser: argparse.ArgumentParser) -> list[str]:
    formatter = parser._get_formatter()
    rows = []
    for action in parser._actions:
        if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
            continue
        if action.help is argparse.SUPPRESS:
            continue
        if action.option_strings:
            metavar = formatter._format_args(action, action.dest.upper()) if action.nargs != 0 \
                else ""
            names = ", ".join(f"`{o}{' ' + metavar if metavar else ''}`"
                              for o in action.option_strings)
        else:
            names = f"`{formatter._metavar_formatter(action, action.dest)(1)[0]}`"
        help_text = formatter._expand_help(action) if action.help else ""
        rows.append(f"| {names} | {_cell(help_text)} |")
    if not rows:
        return []
    return ["| argument | meaning |", "|---|---|", *rows, ""]


def _section(title: str, help_line: str, parser: argparse.ArgumentParser) -> list[str]:
    lines = [f"## `{title}`", ""]
    if help_line:
        lines += [help_line[0].upper() + help_line[1:] + ".", ""]
    if parser.description:
        lines += [parser.description, ""]
    usage = parser.format_usage().strip().removeprefix("usage: ")
    lines += ["```text", usage, "```", ""]
    lines += _arguments_table(parser)
    if parser.epilog:
        lines += [parser.epilog, ""]
    return lines


def render() -> str:
    """The Markdown of the CLI reference (every sub-command of ``halfcar``)."""
    os.environ["COLUMNS"] = str(WIDTH)  # argparse wraps usage at the terminal width
    from halfcar_mj.cli import build_parser

    root = build_parser()
    lines = _section("halfcar", "", root)
    for name, help_line, sub in _subparsers(root):
        lines += _section(f"halfcar {name}", help_line, sub)
        for action, action_help, subsub in _subparsers(sub):
            lines += _section(f"halfcar {name} {action}", action_help, subsub)
    return "\n".join(lines)


def on_config(config):
    """Import ``halfcar_mj`` from this checkout, not from whatever copy is installed."""
    root = str(Path(config.config_file_path).resolve().parent)
    if root not in sys.path:
        sys.path.insert(0, root)
    return config


def on_page_markdown(markdown: str, page, config, files) -> str:  # noqa: ARG001 (MkDocs hook)
    """Replace the placeholder line with the rendered reference."""
    if PLACEHOLDER not in markdown:
        return markdown
    return markdown.replace(PLACEHOLDER, render())
