"""``halfcar league``: a small league end to end, resume, and one-line errors on bad input."""

from __future__ import annotations

import json
import sqlite3
import time

import pytest

from tests.cli._run import assert_usage_error, halfcar, part_files

SMALL = ("league", "--vehicle", "pitch", "--controllers", "passive,lqr,skyhook",
         "--train", "smoke-train", "--test", "smoke-test", "--budget", "3", "--duration", "2",
         "--sweep-points", "2", "--workers", "0", "--quiet")


@pytest.mark.slow
def test_small_league_runs_ranks_and_resumes(tmp_path):
    out = tmp_path / "lg"
    t0 = time.perf_counter()
    proc = halfcar(*SMALL, "--out", out)
    first = time.perf_counter() - t0
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    for name in ("report.md", "league.json", "pareto.png", "tuning.png", "tuning.csv",
                 "league.sqlite"):
        assert (out / name).is_file(), name
    assert not part_files(tmp_path, out)
    res = json.loads((out / "league.json").read_text())
    # The same cap for every tuned controller and seed (3 < the 8 the convergence rule
    # needs: every search is capped); passive is the untuned reference.
    assert {c: len(h) for c, h in res["history"].items()} == {"lqr": 3, "skyhook": 3}
    assert {c: sorted(h) for c, h in res["histories"].items()} == {
        "lqr": ["0", "1", "2"], "skyhook": ["0", "1", "2"]}
    for per_seed in res["convergence"].values():
        assert [v["verdict"] for v in per_seed.values()] == ["capped"] * 3
    report = (out / "report.md").read_text()
    assert "## Convergence of the tuning" in report and "capped at 3" in report
    assert "## Spread over the optimiser seeds" in report and "seeds 0, 1, 2" in report
    assert res["held_out"] == {"seeds": True, "speeds": True}
    ranks = [r["controller"] for r in res["ranking"]]
    assert sorted(ranks) == ["lqr", "passive", "skyhook"]
    means = [r["comfort"]["mean"] for r in res["ranking"] if r["feasible"]]
    assert means == sorted(means)
    for r in res["ranking"]:  # the CI is over the 3 held-out seeds
        assert r["comfort"]["n"] == 3 and r["comfort"]["half_width"] > 0
        assert f"| {r['controller']} |" in proc.stdout
    assert len(res["sweeps"]["lqr"]) == 2
    con = sqlite3.connect(str(out / "league.sqlite"))
    n_runs = con.execute("SELECT count(*) FROM runs").fetchone()[0]
    con.close()
    # passive on 3 train + 4 test roads; 2 tuned x (the default point, shared by the 3
    # seeds, + 3 seeds x 2 evaluations) x 3 training roads; the refinement's bisection
    # steps on the 3 training roads; 2 tuned points and 2 LQR sweep points on the 4 test
    # roads: every run stored once.
    steps = sum(len(r["steps"]) for r in res["refinement"].values() if r is not None)
    assert steps == 2 * 5  # both tuned controllers had a better, infeasible candidate
    assert "## Refinement onto the bound" in report
    assert n_runs == 3 + 4 + 2 * (1 + 3 * 2) * 3 + steps * 3 + 2 * 4 + 2 * 4
    # Resume: nothing is run again and the results are the same.
    proc2 = halfcar(*SMALL, "--out", out)
    assert proc2.returncode == 0, proc2.stderr
    assert "0 runs new" in proc2.stdout
    res2 = json.loads((out / "league.json").read_text())
    assert res2["ranking"] == res["ranking"]
    # A fourth seed adds only its own runs: 2 tuned x 2 evaluations x 3 training roads
    # (and, where the best point changes, its refinement and its test runs).
    proc3 = halfcar(*SMALL, "--seeds", "4", "--out", out)
    assert proc3.returncode == 0, proc3.stderr
    res3 = json.loads((out / "league.json").read_text())
    assert 12 <= res3["runs"]["new"] <= 12 + 2 * 5 * 3 + 2 * 4 + 2 * 4
    assert res3["runs"]["stored"] >= n_runs - 2 * 5 * 3 - 2 * 4 - 2 * 4
    print(f"small league: {first:.1f} s")


@pytest.mark.parametrize("args, needle", [
    (("--controllers", "lqr,pid"), "--controllers must be one of passive, lqr"),
    (("--controllers", "lqr,fuzy"), "got 'fuzy'; did you mean 'fuzzy'?"),
    (("--vehicle", "bus"), "--vehicle must be one of quarter, pitch, roll, full, got 'bus'"),
    (("--vehicle", "ful"), "got 'ful'; did you mean 'full'?"),
    (("--train", "iso-nope"), "--train must be one of"),
    (("--test", "smoke-train", "--train", "smoke-train"), "shares ISO seeds"),
    (("--budget", "0"), "--budget must be an integer >= 1, got 0"),
    (("--budget", "100000000"), "--budget must be an integer <= 1000"),
    (("--workers", "-1"), "--workers must be an integer >= 0"),
    (("--seeds", "0"), "--seeds must be an integer >= 1, got 0"),
    (("--preset", "paper", "--db", "x.sqlite"), "--db x.sqlite: not with --preset"),
    (("--preset", "paper", "--budget", "0"), "--budget must be an integer >= 1, got 0"),
    (("--preset", "papr"), "--preset must be one of paper, got 'papr'"),
])
def test_bad_input_one_line_exit_2(tmp_path, args, needle):
    proc = halfcar("league", "--train", "smoke-train", "--test", "smoke-test", "--out",
                   tmp_path / "o", *args)
    line = assert_usage_error(proc, needle)
    assert line.startswith("halfcar league: error: ")
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_dask_workers_give_the_in_process_results(tmp_path):
    base = [a for a in SMALL if a not in ("--workers", "0")]
    base[base.index("passive,lqr,skyhook")] = "passive,skyhook"
    a = halfcar(*base, "--workers", "0", "--out", tmp_path / "a")
    b = halfcar(*base, "--workers", "1", "--out", tmp_path / "b")
    assert a.returncode == 0 and b.returncode == 0, (a.stderr, b.stderr)
    ra = json.loads((tmp_path / "a" / "league.json").read_text())
    rb = json.loads((tmp_path / "b" / "league.json").read_text())
    assert ra["ranking"] == rb["ranking"] and ra["history"] == rb["history"]
    assert rb["runs"]["workers"] == "1 local Dask workers"


@pytest.mark.slow
def test_a_preset_runs_each_vehicle_into_its_folder_and_writes_league_md(tmp_path):
    """The paper preset with smoke roads on one vehicle: OUT/quarter/ and OUT/league.md."""
    out = tmp_path / "paper"
    proc = halfcar("league", "--preset", "paper", "--vehicle", "quarter", "--controllers",
                   "passive,skyhook", "--train", "smoke-train", "--test", "smoke-test",
                   "--budget", "2", "--seeds", "1", "--duration", "1", "--sweep-points", "0",
                   "--workers", "0", "--quiet", "--out", out)
    assert proc.returncode == 0, proc.stderr
    res = json.loads((out / "quarter" / "league.json").read_text())
    o = res["options"]  # the preset's values, the flags' where given
    assert (o["geometry"], o["engine"], o["train"], o["budget"]) == ("joint", "auto",
                                                                      "smoke-train", 2)
    cost = res["runs"]["cost"]
    assert cost["skyhook"]["engines"].get("linear", 0) > 0  # auto proved the linear engine
    assert sum(v["runs"] for v in cost.values()) == res["runs"]["new"]  # a fresh store
    md = (out / "league.md").read_text()
    assert "## quarter car" in md and "| skyhook |" in md
    assert "Not run (no pitch/league.json, roll/league.json, full/league.json)" in md
    assert not (out / "pitch").exists()
