"""The league's ranking rule: tolerances, margins over seeds, ties, and the reason for each rank.

Issue 18, item 7: on 079d28b the league ranked skyhook last with the best comfort
(a_wk 0.918) because its tire load, 0.2520, exceeded passive's 0.2516 by 0.16 %
in a raw comparison.
"""

import numpy as np
import pytest

from halfcar_mj.errors import ParameterError
from halfcar_mj.league import ranking
from halfcar_mj.league.ranking import limit_constraint, rank, relative_constraint

SEEDS = (100, 101, 102, 103, 104)


def _seeds(values) -> dict:
    return dict(zip(SEEDS, (float(v) for v in values), strict=True))


# Passive's tire load over five held-out seeds (spread ~1 %), mean 0.2516.
PASSIVE_DTL = _seeds([0.2490, 0.2541, 0.2503, 0.2530, 0.2516])


def test_skyhook_016_percent_above_passive_meets_the_tire_load_bound():
    sky = {s: v * 1.0016 for s, v in PASSIVE_DTL.items()}  # 0.2520 mean: +0.16 %
    c = relative_constraint("dtl", sky, PASSIVE_DTL)
    assert c.value == pytest.approx(1.0016) and c.limit == 1.0 + ranking.DTL_TOLERANCE
    assert c.status == "met" and c.ok and "+0.16 % against passive" in c.text


def test_a_clear_excess_is_violated_and_ranks_below_every_feasible_controller():
    bad = {s: v * 1.05 for s, v in PASSIVE_DTL.items()}
    c = relative_constraint("dtl", bad, PASSIVE_DTL)
    assert c.status == "violated" and not c.ok and c.low > 0.0
    entries = [
        {"controller": "passive", "comfort_per_seed": _seeds([1.00, 1.02, 0.98, 1.01, 0.99]),
         "constraints": [limit_constraint("travel", 0.08, 0.1, "m")]},
        {"controller": "greedy", "comfort_per_seed": _seeds([0.50, 0.52, 0.49, 0.51, 0.50]),
         "constraints": [c, limit_constraint("travel", 0.08, 0.1, "m")]},
    ]
    out = rank(entries)
    assert [r["controller"] for r in out] == ["passive", "greedy"]
    assert not out[1]["feasible"] and out[1]["rank"] == 2 and out[1]["rank_text"] == "2"
    assert "below every controller that meets the constraints: dtl exceeded" in \
        out[1]["decided_by"]
    assert out[0]["decided_by"].startswith("meets every constraint")


def test_an_excess_the_seeds_cannot_resolve_is_unresolved_not_violated():
    # +1.5 % on average (above the 1 % tolerance) but -1 .. +4 % from seed to seed
    noisy = {s: v * f for (s, v), f in zip(PASSIVE_DTL.items(),
                                           (0.99, 1.04, 1.00, 1.03, 1.005), strict=True)}
    c = relative_constraint("dtl", noisy, PASSIVE_DTL)
    assert c.value > 1.0 + ranking.DTL_TOLERANCE
    assert c.status == "unresolved" and c.ok and c.low < 0.0 < c.high
    assert "not resolved by the seeds" in c.text


def test_the_margin_is_the_paired_one():
    # Every seed 2 % above passive although passive's own spread is larger: paired, violated.
    two = {s: v * 1.02 for s, v in PASSIVE_DTL.items()}
    c = relative_constraint("dtl", two, PASSIVE_DTL)
    assert c.status == "violated" and c.low == pytest.approx(c.high)
    # a tighter tolerance is stated and used
    assert relative_constraint("dtl", two, PASSIVE_DTL, tolerance=0.03).status == "met"


def test_one_seed_decides_by_the_point_value_and_says_so():
    one = relative_constraint("dtl", {7: 1.005}, {7: 1.0})
    assert one.status == "met" and one.low is None and "no spread measured" in one.text
    assert relative_constraint("dtl", {7: 1.02}, {7: 1.0}).status == "violated"


def test_limit_constraints_compare_with_rounding_only():
    assert limit_constraint("travel", 0.1 * (1 + 1e-12), 0.1, "m").status == "met"
    over = limit_constraint("travel", 0.102, 0.1, "m")
    assert over.status == "violated" and "+2.00 %" in over.text


def _entry(name, comfort, cons=()):
    return {"controller": name, "comfort_per_seed": _seeds(comfort), "constraints": list(cons)}


def test_neighbours_within_the_seed_noise_are_tied():
    rng = np.random.default_rng(3)
    base = 0.9 + 0.05 * rng.standard_normal(5)
    out = rank([
        _entry("a", base),
        _entry("b", base + 0.001 * rng.standard_normal(5)),  # noise around a
        _entry("c", base + 0.2),                             # clearly worse
    ])
    first_two = {out[0]["controller"], out[1]["controller"]}
    assert first_two == {"a", "b"}
    assert out[1]["tied_with_previous"] and out[0]["rank"] == out[1]["rank"] == 1
    assert out[0]["rank_text"] == out[1]["rank_text"] == "1="
    assert out[2]["controller"] == "c" and out[2]["rank"] == 3 and out[2]["rank_text"] == "3"
    assert "not tied with" in out[2]["decided_by"]
    assert "tied with" in out[1]["decided_by"]


def test_a_tie_is_with_its_best_member_not_a_chain():
    # b is within the noise of a, c within the noise of b, but c is 0.02 worse than a on
    # every seed.
    noise = np.array([0.02, -0.02, 0.024, -0.024, 0.0])
    a = np.full(5, 0.90)
    out = rank([_entry("a", a), _entry("b", a + 0.01 + noise), _entry("c", a + 0.02)])
    assert out[2]["vs_previous"]["low"] < 0.0 < out[2]["vs_previous"]["high"]  # c ~ b
    assert [r["rank_text"] for r in out] == ["1=", "1=", "3"]
    assert "not tied with a" in out[2]["decided_by"]


def test_the_paired_rule_is_stronger_than_non_overlapping_intervals():
    # b is 0.01 worse than a on every seed while both vary by +-0.05 from seed to seed:
    # their marginal intervals overlap, the paired one excludes 0 -> a number, not a tie.
    spread = np.array([0.05, -0.05, 0.03, -0.03, 0.0])
    a = 0.9 + spread
    out = rank([_entry("a", a), _entry("b", a + 0.01)])
    assert out[1]["marginal_overlap"] is True and out[0]["marginal_overlap"] is None
    assert [r["rank_text"] for r in out] == ["1", "2"]
    # Whenever the marginal intervals do not overlap, the paired interval excludes 0.
    rng = np.random.default_rng(5)
    apart = parted = 0
    for _ in range(200):
        x = rng.normal(1.0, 0.1, 5)
        y = x * rng.normal(1.0, 0.2, 5) + rng.normal(0.0, 0.15)
        r = rank([_entry("x", np.abs(x)), _entry("y", np.abs(y))])
        if r[1]["marginal_overlap"] is False:
            apart += 1
            assert not r[1]["tied_with_previous"]
        parted += r[1]["marginal_overlap"] is True and not r[1]["tied_with_previous"]
    assert apart >= 5 and parted >= 5  # both cases drawn (12 and 33 with this seed)


def test_rank_refuses_bad_input():
    with pytest.raises(ParameterError, match="dtl seeds must be those of the reference"):
        relative_constraint("dtl", {1: 1.0}, {2: 1.0})
    with pytest.raises(ParameterError, match="reference dtl of seed 2 must be > 0"):
        relative_constraint("dtl", {2: 1.0}, {2: 0.0})
    with pytest.raises(ParameterError, match="tolerance must be <= 0.5"):
        relative_constraint("dtl", {2: 1.0}, {2: 1.0}, tolerance=2.0)
    with pytest.raises(ParameterError, match="comfort seeds must be the same"):
        rank([_entry("a", [1] * 5), {"controller": "b", "comfort_per_seed": {1: 1.0},
                                     "constraints": []}])
    with pytest.raises(ParameterError, match="comfort of a on seed 100 must be a finite"):
        rank([_entry("a", [np.nan, 1, 1, 1, 1])])


@pytest.mark.slow
def test_a_small_league_reports_why_each_controller_stands(tmp_path):
    from halfcar_mj.league import LeagueOptions, report, run_league

    opts = LeagueOptions(vehicle="quarter", controllers=("passive", "skyhook"),
                         train="smoke-train", test="smoke-test", budget=1, duration=2.0,
                         sweep_points=0)
    res = run_league(opts, tmp_path / "l.sqlite", workers=0)
    rows = {r["controller"]: r for r in res["ranking"]}
    assert set(rows) == {"passive", "skyhook"}
    for r in rows.values():
        assert r["decided_by"] and r["rank_text"].rstrip("=").isdigit()
    assert [k["name"] for k in rows["skyhook"]["constraints"]] == ["dtl", "travel", "force"]
    assert [k["name"] for k in rows["passive"]["constraints"]] == ["travel"]
    text = report.markdown(res)
    assert "## Why each controller stands where it does" in text
    assert "tolerance of 1 %" in text and rows["skyhook"]["decided_by"] in text
