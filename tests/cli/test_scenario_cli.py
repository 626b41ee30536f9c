"""``halfcar compare --scenario FILE`` on the bad scenario inputs of issue 9.

Each bad file exits 2 with one stderr line naming the key, no traceback and no
report written; a good short scenario exits 0.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest

# Each case is a subprocess (package import included): several seconds each.
pytestmark = pytest.mark.slow

SEED_BUMP = "[road]\nkind = 'bump'\namplitude = 0.1\nbump_length = 3.0\nstart = 30.0\n"


def _compare(tmp_path, text: str) -> tuple[subprocess.CompletedProcess, float]:
    path = tmp_path / "s.toml"
    path.write_text(text)
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "halfcar_mj", "compare", "--scenario",
                           str(path), "--controllers", "passive", "--out",
                           str(tmp_path / "out")],
                          capture_output=True, text=True, timeout=120, env=env)
    return proc, time.perf_counter() - t0


@pytest.mark.parametrize(
    ("text", "needles"),
    [
        ("[model]\nunilateral_tires = 'no'\n", ["unilateral_tires", "'no'", "boolean"]),
        ("[model]\nunilateral_tires = 'false'\n", ["unilateral_tires", "'false'"]),
        ("[model]\nu_max = [1, 2, 3]\n", ["[model] u_max", "2 numbers", "got 3 entries"]),
        (SEED_BUMP + "ds = 5.0\n", ["ds = 5 m under-samples the bump length",
                                   "use ds <= 0.1875 m"]),
        (SEED_BUMP + "ds = 1.0\n", ["ds = 1 m under-samples the bump length"]),
        ("duration = 1e6\n", ["duration = 1e+06 s", "above the limit"]),
        ("x0 = [0.0, 0.0]\n", ["x0 must be 8 numbers for the pitch car"]),
        ("speed = true\n", ["speed must be a finite number", "True"]),
    ],
    ids=["tires-no", "tires-false", "u_max-3", "ds-5", "ds-1", "duration-1e6", "x0-2",
         "speed-bool"],
)
def test_bad_scenario_exits_2_with_one_line(tmp_path, text: str, needles: list[str]) -> None:
    proc, seconds = _compare(tmp_path, text)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    for needle in needles:
        assert needle in lines[0]
    assert not (tmp_path / "out" / "report.md").exists()
    assert seconds < 60  # refused up front, not after a long run


def test_short_good_scenario_exits_0(tmp_path) -> None:
    proc, _ = _compare(tmp_path, "duration = 0.5\nx0 = [0.01, 0.01, 0, 0, 0, 0, 0, 0]\n"
                                 "[road]\nkind = \"flat\"\n")
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "out" / "report.md").exists()
