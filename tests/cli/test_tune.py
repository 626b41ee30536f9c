"""``halfcar tune fuzzy``: the JSON file it writes (its output errors: test_output_errors)."""

from __future__ import annotations

import json

import pytest

from tests.cli._run import halfcar, part_files


@pytest.mark.slow
def test_cli_tune_writes_json(tmp_path):
    out = tmp_path / "t" / "tuned.json"  # the missing folder is made
    proc = halfcar("tune", "fuzzy", "--scenario", "seed", "--maxiter", "1", "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    assert "default" in proc.stdout and "tuned" in proc.stdout and f"wrote {out}" in proc.stdout
    data = json.loads(out.read_text())
    assert data["tuned"]["J"] <= data["default"]["J"]
    assert set(data["tuned"]["options"]) >= {"e_scale", "de_scale", "force_scale"}
    assert not part_files(out.parent)
