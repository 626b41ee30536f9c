"""Every fenced ``python`` and ``bash`` block of README.md and docs/**/*.md runs, as a reader would.

Issue 18, item 1: on 079d28b the README's Python snippet failed at its 9th line
and no test ran the README. Issue 19, item 6: the docs pages (built by mkdocs
from ``docs/``) are held to the same rule. Each block runs in a fresh temporary folder in its
own process: Python blocks with this interpreter, bash blocks with ``halfcar``
on PATH as ``python -m halfcar_mj`` of this interpreter (the package under
test). A marker comment on the line right before a fence changes how it runs:

``<!-- readme-test: slow -->``
    the block runs under the ``slow`` marker;
``<!-- readme-test: skip (REASON) -->``
    the block does not run (REASON says why: the whole suite, other machines,
    an 800-run sweep); it is reported as skipped with its reason.
"""

from __future__ import annotations

import os
import re
import stat
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
#: Every page of the docs (the mkdocs hooks are Python files, not pages).
DOCS = sorted((ROOT / "docs").rglob("*.md"))
LANGUAGES = ("python", "bash")
_MARKER = re.compile(r"<!--\s*readme-test:\s*(\w+)\s*(?:\((.*)\))?\s*-->")
#: Longest a block may run, s.
TIMEOUT = 900


@dataclass(frozen=True)
class Block:
    """One fenced code block of the README."""

    line: int  # 1-based line of the opening fence
    language: str
    code: str
    mode: str  # "run", "slow" or "skip"
    reason: str
    file: str = "README.md"  # relative to the repository


def blocks(text: str, file: str = "README.md") -> list[Block]:
    """Every fenced block of ``text`` (the file ``file``) with the marker right before its fence."""
    out, lines, i = [], text.splitlines(), 0
    while i < len(lines):
        m = re.match(r"^```(\S*)\s*$", lines[i])
        if not m:
            i += 1
            continue
        start, lang = i, m.group(1)
        j = i + 1
        while j < len(lines) and not lines[j].startswith("```"):
            j += 1
        if j == len(lines):
            raise AssertionError(f"{file}:{start + 1}: the fence is never closed")
        mode, reason = "run", ""
        prev = lines[start - 1] if start else ""
        mk = _MARKER.search(prev)
        if mk:
            mode, reason = mk.group(1), (mk.group(2) or "").strip()
        out.append(Block(start + 1, lang, "\n".join(lines[start + 1:j]) + "\n", mode, reason,
                         file))
        i = j + 1
    return out


def _name(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


PAGES = [README, *DOCS]
BLOCKS = [b for page in PAGES for b in blocks(page.read_text(), _name(page))]
RUNNABLE = [b for b in BLOCKS if b.language in LANGUAGES]


def _param(b: Block):
    marks = [pytest.mark.slow] if b.mode == "slow" else []
    where = b.file.removesuffix(".md").replace("/", "-")
    return pytest.param(b, id=f"{where}-{b.language}-line{b.line}", marks=marks)


@pytest.mark.parametrize("page", PAGES, ids=_name)
def test_markers_are_known_and_skips_give_a_reason(page: Path):
    name = _name(page)
    mine = [b for b in BLOCKS if b.file == name]
    runnable = [b for b in mine if b.language in LANGUAGES]
    for b in mine:
        assert b.mode in ("run", "slow", "skip"), f"{name}:{b.line}: unknown marker {b.mode}"
        if b.mode == "skip":
            assert b.reason, f"{name}:{b.line}: a skipped block must say why"
            assert b.language in LANGUAGES, f"{name}:{b.line}: only code blocks are skipped"
    # every marker comment sits right before a fence (a stray one would be ignored)
    lines = page.read_text().splitlines()
    for n, line in enumerate(lines):
        if _MARKER.search(line):
            assert n + 1 < len(lines) and lines[n + 1].startswith("```"), \
                f"{name}:{n + 1}: a readme-test marker must be right before a fence"
    skipped = [b for b in runnable if b.mode == "skip"]
    print(f"{name}: {len(runnable)} python/bash blocks, {len(skipped)} skipped: "
          + "; ".join(f"line {b.line} ({b.reason})" for b in skipped))


def test_the_readme_and_the_docs_have_code_that_runs():
    assert [b for b in RUNNABLE if b.file == "README.md"], "no python or bash block in README.md"
    docs_python = [b for b in RUNNABLE if b.file.startswith("docs/") and b.language == "python"]
    assert len(docs_python) >= 10, f"only {len(docs_python)} python blocks in docs/"
    assert not [b for b in docs_python if b.mode == "skip"], "a docs python block is skipped"
    assert len([b for b in RUNNABLE if b.mode == "skip"]) < len(RUNNABLE) / 2  # most of it runs


def test_the_parser_reads_markers_and_languages():
    text = ("x\n<!-- readme-test: skip (no) -->\n```bash\nfalse\n```\n"
            "<!-- readme-test: slow -->\n```python\npass\n```\n```\nusage\n```\n")
    got = blocks(text, "docs/x.md")
    assert [(b.language, b.mode, b.reason) for b in got] == [
        ("bash", "skip", "no"), ("python", "slow", ""), ("", "run", "")]
    assert got[1].code == "pass\n" and got[0].line == 3 and got[0].file == "docs/x.md"


def test_every_docs_page_is_collected():
    names = {b.file for b in BLOCKS}
    for page in ("docs/index.md", "docs/roads-metrics.md", "docs/vehicles/full.md",
                 "docs/controllers/lqr.md"):
        assert (ROOT / page).is_file(), page
    assert "docs/vehicles/full.md" in names and "docs/controllers/lqr.md" in names


def _env(tmp_path: Path) -> dict:
    bindir = tmp_path / "_bin"
    bindir.mkdir()
    shim = bindir / "halfcar"
    shim.write_text(f'#!/bin/sh\nexec "{sys.executable}" -m halfcar_mj "$@"\n')
    shim.chmod(shim.stat().st_mode | stat.S_IEXEC)
    env = dict(os.environ)
    env["PATH"] = f"{bindir}{os.pathsep}{env.get('PATH', '')}"
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH")) if p)
    env["MPLBACKEND"] = "Agg"
    return env


@pytest.mark.parametrize("block", [_param(b) for b in RUNNABLE])
def test_readme_block_runs(tmp_path, block: Block):
    if block.mode == "skip":
        pytest.skip(f"{block.file}:{block.line}: {block.reason}")
    work = tmp_path / "work"
    work.mkdir()
    env = _env(tmp_path)
    if block.language == "python":
        cmd = [sys.executable, "-c", block.code]
    else:
        script = tmp_path / "block.sh"
        script.write_text("set -euo pipefail\n" + block.code)
        cmd = ["bash", str(script)]
    proc = subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True,
                          timeout=TIMEOUT)
    assert proc.returncode == 0, (f"{block.file}:{block.line} ({block.language}) exited "
                                  f"{proc.returncode}:\n{proc.stdout[-2000:]}\n"
                                  f"{proc.stderr[-4000:]}")
    assert "Traceback" not in proc.stderr, proc.stderr[-4000:]
