"""The sweep worker's batched task (run_batch on simulate_many) equals run_spec, run by run."""

from __future__ import annotations

import copy
from pathlib import Path

from halfcar_mj import sweep
from halfcar_mj.sweep.worker import run_spec

_SWEEP = """
scenario = "seed"
controllers = ["passive", "lqr", "fuzzy", "groundhook"]
duration = 0.5
[grid]
road_class = ["C"]
speed = [10.0, 20.0]
[monte_carlo]
samples = 2
seed = 3
sprung_mass = { relative = 0.2 }
road_seed = { range = [0, 100] }
"""


def test_run_batch_rows_equal_run_spec_and_failures_stay_alone(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text(_SWEEP)
    specs = sweep.expand(sweep.load_sweep(path))
    bad = copy.deepcopy(specs[0])
    bad["key"] = "bad"
    bad["duration"] = 1e4  # the road does not cover it: simulate refuses
    rows = sweep.run_batch(specs + [bad])
    assert [r["key"] for r in rows] == [s["key"] for s in specs] + ["bad"]
    for row, spec in zip(rows, specs):
        assert row["status"] == "ok" and row["error"] is None
        assert row["metrics"] == run_spec(spec)  # exactly: simulate_many equals simulate
        assert row["seconds"] > 0 and row["cpu_seconds"] >= 0
    assert rows[-1]["status"] == "failed" and rows[-1]["metrics"] is None
    assert rows[-1]["error"].startswith("ParameterError: the road covers")
