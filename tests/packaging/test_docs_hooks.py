"""The docs build hooks: the CLI reference says what the parsers say; Sphinx roles become code.

``mkdocs build --strict`` itself runs in ``scripts/test``; these tests check the
two hooks of ``docs/hooks/`` without building the site.
"""

from __future__ import annotations

import argparse
import importlib.util
from pathlib import Path

import pytest

from halfcar_mj.cli import COMMANDS, build_parser

ROOT = Path(__file__).resolve().parents[2]


def _hook(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "docs" / "hooks" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def cli_page() -> str:
    return _hook("cli_reference").render()


def test_every_command_and_option_is_in_the_cli_reference(cli_page: str):
    for name in COMMANDS:
        assert f"## `halfcar {name}`" in cli_page, name
    assert "## `halfcar sweep run`" in cli_page and "## `halfcar sweep report`" in cli_page
    parser = build_parser()
    subs = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, sub in subs.choices.items():
        for action in sub._actions:
            for flag in action.option_strings:
                if flag not in ("-h", "--help"):
                    assert f"`{flag}" in cli_page, f"halfcar {name} {flag} missing"
    # help text with its default, as `halfcar validate --help` prints it
    assert "(default: pitch)" in cli_page


def test_the_placeholder_is_replaced_only_where_it_stands(cli_page: str):
    hook = _hook("cli_reference")
    assert hook.on_page_markdown("no placeholder", None, None, None) == "no placeholder"
    out = hook.on_page_markdown(f"# CLI\n\n{hook.PLACEHOLDER}\n", None, None, None)
    assert hook.PLACEHOLDER not in out and "## `halfcar compare`" in out
    assert hook.PLACEHOLDER in (ROOT / "docs" / "cli.md").read_text()


def test_sphinx_roles_become_optional_autorefs():
    hook = _hook("sphinx_roles")
    html = ("see :func:<code>halfcar_mj.road.make</code>, :class:<code>~halfcar_mj.scenario"
            ".Scenario</code> and :math:<code>x^2</code>")
    out = hook.on_page_content(html, None, None, None)
    assert ('<autoref identifier="halfcar_mj.road.make" optional>'
            "<code>halfcar_mj.road.make()</code></autoref>") in out
    assert ('<autoref identifier="halfcar_mj.scenario.Scenario" optional>'
            "<code>Scenario</code></autoref>") in out
    assert "<code>x^2</code>" in out and ":math:" not in out and ":func:" not in out


def test_the_docs_config_fails_on_warnings_and_broken_links():
    # scripts/test runs `mkdocs build --strict`: each validation below is a warning, so an
    # error (checked by hand: a link to a missing page or anchor aborts the build).
    import yaml  # a dependency of mkdocs (dev extra)

    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text())
    assert config["strict"] is True
    links = config["validation"]["links"]
    assert links["not_found"] == links["anchors"] == links["unrecognized_links"] == "warn"
    assert config["validation"]["nav"]["omitted_files"] == "warn"
    assert "docs/hooks/cli_reference.py" in config["hooks"]
    assert config["theme"]["font"] is False  # no web fonts: the build needs no network
    assert "strict" in (ROOT / "scripts" / "test").read_text()
