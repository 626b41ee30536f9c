"""Unwritable outputs of validate, tune, compare and bode: exit 2, one line, nothing written.

On 71cd6a2 ``validate --json FILE/v.json`` and ``tune fuzzy --out FILE/t.json``
ended in chained tracebacks with exit code 1 (a failed check's code). The paths
are now checked before any work, so each case is also fast.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from tests.cli._run import assert_usage_error, halfcar, part_files


@pytest.fixture
def a_file(tmp_path) -> Path:
    path = tmp_path / "FILE"
    path.write_text("keep me\n")
    return path


CASES = {
    "validate": lambda f: ("validate", "--json", f / "v.json"),
    "tune": lambda f: ("tune", "fuzzy", "--maxiter", "1", "--out", f / "t.json"),
    "compare": lambda f: ("compare", "--controllers", "passive", "--out", f / "rep"),
    "bode": lambda f: ("bode", "--out", f / "b"),
}


@pytest.mark.parametrize("command", list(CASES))
def test_output_under_a_file_is_refused(command, a_file):
    proc = halfcar(*CASES[command](a_file), timeout=60)
    assert_usage_error(proc, "cannot write", str(a_file))
    assert a_file.read_text() == "keep me\n"
    assert sorted(p.name for p in a_file.parent.iterdir()) == ["FILE"]


@pytest.mark.parametrize("command,flag", [("validate", "--json"), ("tune", "--out")])
def test_output_that_is_a_folder_is_refused(command, flag, tmp_path):
    args = ("validate",) if command == "validate" else ("tune", "fuzzy", "--maxiter", "1")
    proc = halfcar(*args, flag, tmp_path, timeout=60)
    assert_usage_error(proc, "it is a folder")
    assert list(tmp_path.iterdir()) == []


def test_compare_out_that_is_a_file_is_refused(a_file):
    proc = halfcar("compare", "--controllers", "passive", "--out", a_file, timeout=60)
    assert_usage_error(proc, "is not a folder")
    assert a_file.read_text() == "keep me\n"


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs Linux /proc (unwritable folder)")
@pytest.mark.parametrize("command", ["validate", "tune"])
def test_unwritable_folder_is_refused(command):
    # /proc refuses new files even for root (a chmod 555 folder does not stop root).
    proc = halfcar(*CASES[command](Path("/proc/halfcar-no")), timeout=300)
    assert_usage_error(proc, "cannot write", "/proc/halfcar-no")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
@pytest.mark.parametrize("command", ["validate", "tune", "compare"])
def test_read_only_folder_is_refused(command, tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        proc = halfcar(*CASES[command](ro), timeout=60)
        assert_usage_error(proc, "not writable")
        assert list(ro.iterdir()) == [] and not part_files(tmp_path)
    finally:
        ro.chmod(0o755)
