"""The sweep and league workers summarise their batches with metrics.summaries.

Their rows equal the run-by-run path (run_spec, run_case) exactly, a summary
that refuses falls back to run by run, and one batched summary call is made.
"""

from __future__ import annotations

import copy
from pathlib import Path
from types import SimpleNamespace

import pytest

from halfcar_mj import metrics, sweep
from halfcar_mj.league import roadsets
from halfcar_mj.league import worker as league_worker
from halfcar_mj.league.run import _specs
from halfcar_mj.params import VehicleParams
from halfcar_mj.sweep import worker as sweep_worker
from halfcar_mj.vehicles import layout

_SWEEP = """
scenario = "seed"
controllers = ["passive", "lqr", "skyhook"]
duration = 0.4
[grid]
road_class = ["C"]
speed = [15.0]
[monte_carlo]
samples = 2
seed = 5
sprung_mass = { relative = 0.2 }
road_seed = { range = [0, 100] }
"""


@pytest.fixture()
def sweep_specs(tmp_path: Path) -> list[dict]:
    path = tmp_path / "s.toml"
    path.write_text(_SWEEP)
    return sweep.expand(sweep.load_sweep(path))


def _count_calls(monkeypatch) -> list[int]:
    """Wrap halfcar_mj.metrics.summaries; record each call's batch size."""
    calls: list[int] = []
    real = metrics.summaries

    def wrapped(results, weights):
        calls.append(len(results))
        return real(results, weights)

    monkeypatch.setattr(metrics, "summaries", wrapped)
    return calls


def test_sweep_batch_summarises_once_and_equals_run_spec(sweep_specs, monkeypatch) -> None:
    calls = _count_calls(monkeypatch)
    rows = sweep_worker.run_batch(sweep_specs)
    assert calls == [len(sweep_specs)]
    for row, spec in zip(rows, sweep_specs, strict=True):
        assert row["status"] == "ok" and row["metrics"] == sweep_worker.run_spec(spec)


def test_sweep_batch_falls_back_when_a_summary_refuses(sweep_specs, monkeypatch) -> None:
    want = [sweep_worker.run_spec(s) for s in sweep_specs]
    real = metrics.summary
    bad = sweep_specs[1]

    def no_batch(results, weights):
        raise ValueError("one result refuses")

    def picky(res, W, R):  # refuses the second spec's result, on every path
        if res.controller == bad["controller"] and \
                res.params.sprung_mass == bad["params"]["sprung_mass"]:
            raise ValueError("this one refuses")
        return real(res, W, R)

    monkeypatch.setattr(metrics, "summaries", no_batch)
    monkeypatch.setattr(metrics, "summary", picky)
    rows = sweep_worker.run_batch(sweep_specs)
    assert rows[1]["status"] == "failed" and rows[1]["error"] == "ValueError: this one refuses"
    # the others come out run by run, equal to run_spec
    for i, row in enumerate(rows):
        if i != 1:
            assert row["status"] == "ok" and row["metrics"] == want[i]


def _league_specs(n_bad: int = 0) -> list[dict]:
    params = VehicleParams()
    cases = roadsets.roadset("smoke-train", params, duration=0.4).cases
    opts = SimpleNamespace(vehicle="pitch")
    specs = _specs(opts, params, layout(params), "lqr", {}, cases, "train")
    specs += _specs(opts, params, layout(params), "passive", {}, cases[:1], "train")
    for s in specs[:n_bad]:
        s["duration"] = 1e5  # the road does not cover it: simulate refuses
        s["key"] = league_worker.spec_key(s)
    return specs


def test_league_batch_summarises_once_and_equals_run_case(monkeypatch) -> None:
    specs = _league_specs(n_bad=1)
    calls = _count_calls(monkeypatch)
    rows = league_worker.run_batch(specs)
    assert calls == [len(specs) - 1]  # the refused run is not summarised
    assert rows[0]["status"] == "failed" and rows[0]["metrics"] is None
    assert rows[0]["error"].startswith("ParameterError: the road covers")
    for row, spec in zip(rows[1:], specs[1:], strict=True):
        assert row["status"] == "ok" and row["error"] is None
        assert row["metrics"] == league_worker.run_case(spec)
        assert row["seconds"] > 0 and row["cpu_seconds"] >= 0
    assert [r["key"] for r in rows] == [s["key"] for s in specs]


def test_league_batch_groups_by_held_samples(monkeypatch) -> None:
    specs = _league_specs()
    calls = _count_calls(monkeypatch)
    monkeypatch.setattr(league_worker, "_PENDING_SAMPLES", 700)  # two 0.4 s runs per group
    rows = league_worker.run_batch(specs)
    assert sum(calls) == len(specs) and max(calls) == 2 and len(calls) == -(-len(specs) // 2)
    assert all(r["status"] == "ok" for r in rows)


def test_league_batch_reports_a_summary_that_refuses(monkeypatch) -> None:
    specs = _league_specs()
    real = metrics.summary
    first = specs[0]

    def no_batch(results, weights):
        raise ValueError("one result refuses")

    def picky(res, W, R):
        if res.speed == first["speed"] and res.controller == "lqr" and not picky.done:
            picky.done = True
            raise ValueError("this one refuses")
        return real(res, W, R)

    picky.done = False
    monkeypatch.setattr(metrics, "summaries", no_batch)
    monkeypatch.setattr(metrics, "summary", picky)
    rows = league_worker.run_batch(copy.deepcopy(specs))
    assert rows[0]["status"] == "failed" and rows[0]["error"] == "ValueError: this one refuses"
    assert all(r["status"] == "ok" for r in rows[1:])
