"""The league's parts: road sets, search spaces, the optimiser, scores and confidence intervals."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy import stats

from halfcar_mj import road
from halfcar_mj.controllers import make
from halfcar_mj.errors import HalfcarError, ParameterError
from halfcar_mj.league import evaluate, optimise, roadsets, space
from halfcar_mj.league.run import LeagueOptions, count_runs
from halfcar_mj.league.worker import spec_key
from halfcar_mj.params import default_params

# ---------------------------------------------------------------------------- road sets


@pytest.mark.parametrize("vehicle", ["quarter", "pitch", "roll", "full"])
def test_roadsets_are_seeded_and_rebuild_identically(vehicle):
    p = default_params(vehicle)
    a, b = roadsets.roadset("iso-train", p), roadsets.roadset("iso-train", p)
    assert a == b
    names = [c.name for c in a.cases]
    assert len(set(names)) == len(names)
    for c in a.cases[:2]:
        opts = dict(c.road)
        r1, r2 = road.make(opts.pop("kind"), **opts), road.make(c.road["kind"], **opts)
        assert np.array_equal(r1.z, r2.z)
        assert r1.z[0] == 0.0  # flat under the wheels at the start
    one_sided = [c for c in a.cases if c.kind == "bump-left"]
    assert bool(one_sided) == (vehicle in ("roll", "full"))
    iso = [c for c in a.cases if c.seed is not None]
    assert (iso[0].road.get("track_width") is not None) == (vehicle in ("roll", "full"))


def test_training_set_contents_and_road_cover():
    p = default_params("pitch")
    tr = roadsets.roadset("iso-train", p)
    assert tr.seeds == (0, 1) and tr.speeds == (10.0, 20.0)
    assert len([c for c in tr.cases if c.seed is not None]) == 3 * 2 * 2
    assert {c.kind for c in tr.cases if c.seed is None} == {"bump", "pothole"}
    for c in tr.cases:  # the road reaches beyond the front wheel's last position
        assert c.road["length"] >= roadsets.S_START + p.cg_to_front + c.speed * c.duration


def test_test_sets_hold_out_seeds_and_speeds():
    p = default_params("pitch")
    tr, te = roadsets.roadset("iso-train", p), roadsets.roadset("iso-test", p)
    assert roadsets.held_out(tr, te) == {"seeds": True, "speeds": True}
    with pytest.raises(ParameterError, match="shares ISO seeds"):
        roadsets.held_out(tr, tr)


def test_roadset_bad_input():
    p = default_params("pitch")
    with pytest.raises(ParameterError, match="road set must be one of"):
        roadsets.roadset("iso-nope", p)
    with pytest.raises(ParameterError, match="duration must be > 0"):
        roadsets.roadset("iso-train", p, duration=-1.0)
    assert roadsets.roadset("iso-train", p, duration=2.0).cases[0].duration == 2.0


# ------------------------------------------------------------------------------ spaces


@pytest.mark.parametrize("name", [c for c in space.LEAGUE_CONTROLLERS if c != "hinf"])
def test_every_point_of_the_cube_builds_the_controller(name):
    p = default_params("pitch" if "pitch" in space.VEHICLES[name] else space.VEHICLES[name][0])
    for z in (space.start(name), np.zeros(len(space.SPACES[name])),
              np.ones(len(space.SPACES[name]))):
        vals = space.values(name, z)
        for f in space.SPACES[name]:
            assert f.low - 1e-12 <= vals[f.name] <= f.high + 1e-12
        make(name, p, **space.options(name, vals, 2, 0.1))


def test_start_point_is_the_controller_default():
    for name, free in space.SPACES.items():
        vals = space.values(name, space.start(name))
        for f in free:
            assert vals[f.name] == pytest.approx(f.start, rel=1e-12)
    lqr = make("lqr", None, **space.options("lqr", space.values("lqr", space.start("lqr")), 2,
                                            0.1))
    assert np.allclose(lqr.K, make("lqr", None).K, rtol=1e-12)


def test_default_controllers_are_those_that_support_the_vehicle(monkeypatch):
    from halfcar_mj.controllers.learned import LearnedPolicy
    from halfcar_mj.league import LeagueOptions

    monkeypatch.setitem(space.VEHICLES, "learned", ("quarter",))
    monkeypatch.setattr(LearnedPolicy, "vehicles", ("quarter",))
    assert "learned" in LeagueOptions(vehicle="quarter").controllers
    pitch = LeagueOptions(vehicle="pitch").controllers
    assert "learned" not in pitch and set(pitch) == set(space.LEAGUE_CONTROLLERS) - {"learned"}
    with pytest.raises(ParameterError, match="learned supports only the quarter car"):
        LeagueOptions(vehicle="pitch", controllers=("lqr", "learned"))


def test_supported_vehicles_are_refused_clearly(monkeypatch):
    from halfcar_mj.controllers.mpc import MPC
    from halfcar_mj.params import VEHICLES

    for name in space.SPACES:  # every designed controller runs on every vehicle today
        if name == "learned":  # where a policy is shipped (its own tests)
            continue
        assert space.VEHICLES[name] == VEHICLES
        for vehicle in VEHICLES:
            space.check_supported(name, vehicle)
    # the league reads the class attribute, the one list make() checks too
    monkeypatch.setattr(MPC, "vehicles", ("pitch",))
    with pytest.raises(ParameterError, match="mpc supports only the pitch car"):
        space.check_supported("mpc", "roll")
    with pytest.raises(ParameterError, match=r"controller 'mpc' supports the pitch car\(s\), "
                                             r"got the roll car"):
        make("mpc", default_params("roll"))
    with pytest.raises(ParameterError, match="unknown controller 'pid'"):
        space.check_supported("pid", "pitch")


# --------------------------------------------------------------------------- optimiser


def _toy(z):
    """A feasible quadratic objective with its optimum at 0.7 in every coordinate."""
    return {"status": "ok", "feasible": True, "objective": float(np.sum((z - 0.7) ** 2)),
            "violation": 0.0}


def _run(seed, budget, dim=3, name="lqr"):
    opt = optimise.OnePlusOne(np.full(dim, 0.2), seed, name)
    asked = []
    for _ in range(budget):
        z = opt.ask()
        asked.append(z.copy())
        opt.tell(_toy(z))
    return opt, np.array(asked)


def test_optimiser_is_seeded_and_budget_independent():
    _, a = _run(0, 30)
    _, b = _run(0, 30)
    _, c = _run(1, 30)
    _, d = _run(0, 10)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
    assert np.array_equal(a[:10], d)  # a larger budget extends a shorter search
    _, e = _run(0, 30, name="fuzzy")
    assert not np.array_equal(a, e)  # each controller has its own stream


def test_optimiser_starts_at_default_stays_in_cube_and_improves():
    opt, asked = _run(3, 60)
    assert np.array_equal(asked[0], np.full(3, 0.2))
    assert np.all((asked >= 0.0) & (asked <= 1.0))
    assert opt.best["objective"] < 0.1 * _toy(np.full(3, 0.2))["objective"]


def test_rank_key_feasibility_first():
    ok = {"status": "ok", "feasible": True, "objective": 9.0, "violation": 0.0}
    bad = {"status": "ok", "feasible": False, "objective": 0.1, "violation": 0.5}
    worse = {"status": "ok", "feasible": False, "objective": 0.1, "violation": 0.9}
    failed = {"status": "failed"}
    order = sorted([failed, worse, bad, ok], key=optimise.rank_key)
    assert order == [ok, bad, worse, failed]
    opt = optimise.OnePlusOne([], 0, "passive")
    assert opt.ask().size == 0
    with pytest.raises(RuntimeError):
        optimise.OnePlusOne([0.5], 0, "x").tell(ok)


def _hist(objectives, feasible=True):
    """A tuning history whose candidates have these objectives (None: a failed run)."""
    return [{"status": "failed"} if v is None else
            {"status": "ok", "feasible": feasible, "objective": float(v),
             "violation": 0.0 if feasible else 0.3} for v in objectives]


def test_convergence_rule_stops_once_the_last_quarter_of_the_budget_gains_at_most_one_percent():
    # best-so-far 1.0, 0.8, 0.7, 0.65, 0.64, 0.639, ... With a cap of 12 the window is
    # ceil(3) = 3 evaluations: at k = 8, best(5) = 0.64 and best(8) = 0.6385 (0.23 % better):
    # converged at 8, the minimum.
    h = _hist([1.0, 0.8, 0.7, 0.65, 0.64, 0.639, 0.9, 0.6385, 0.5])
    bests = optimise.best_so_far(h)
    assert bests[:3] == [1.0, 0.8, 0.7] and bests[6] == 0.639
    assert optimise.window_length(12) == 3 and optimise.window_length(40) == 10
    assert optimise.window_start(8, 12) == 5 and optimise.window_start(2, 12) == 1
    assert optimise.converged_at(h, 12) == 8
    v = optimise.convergence(h[:8], cap=12)
    assert v["verdict"] == "converged" and v["converged"] and v["at"] == 8
    assert v["window"] == 5 and v["improvement"] == pytest.approx(1.0 - 0.6385 / 0.64)
    # k = 4 against 1: 35 %; k = 5 against 2: 20 %; k = 6 against 3: 8.7 %; k = 7 against
    # 4: 1.7 %; k = 8 against 5: 0.23 %, stop
    assert optimise.converged_at(h, 12, minimum=1) == 8
    # The window is a share of the cap: with a cap of 40 (10 evaluations) the same history
    # is compared with evaluation 1 at k <= 11, where 0.5 / 1.0 is 50 % better.
    assert optimise.converged_at(h, 40) is None
    assert optimise.converged_at(h + _hist([0.5] * 10), 40) == 19


def test_the_window_does_not_stop_a_stalled_search_that_is_still_improving():
    """Two failures in a row (k = 8 against ceil(0.75 k) = 6) used to count as converged."""
    # improving 5 % at evaluations 3, 6, 9, 12 ... (one success in three): at a cap of 40
    # every window of 10 holds three improvements, so the search goes on to the cap.
    objs = [1.0 * 0.95 ** (k // 3) for k in range(40)]
    assert optimise.converged_at(_hist(objs), 40) is None
    assert optimise.convergence(_hist(objs), cap=40)["verdict"] == "capped"


def test_convergence_rule_does_not_stop_a_search_that_keeps_improving():
    h = _hist([1.0 * 0.97 ** k for k in range(12)])  # 3 % better every evaluation
    assert optimise.converged_at(h, 12) is None
    v = optimise.convergence(h, cap=12)
    assert v["verdict"] == "capped" and not v["converged"] and v["at"] is None
    assert v["evaluations"] == 12 and v["window"] == 9
    assert v["improvement"] == pytest.approx(1.0 - 0.97 ** 11 / 0.97 ** 8)
    assert v["improvement"] > optimise.TOLERANCE
    # at k = 8 the rule compares with evaluation 5: a 1.1 % gain goes on, a 0.9 % gain stops
    assert optimise.converged_at(_hist([2.0] * 4 + [1.0, 1.0, 1.0, 0.989]), 12) is None
    assert optimise.converged_at(_hist([2.0] * 4 + [1.0, 1.0, 1.0, 0.991]), 12) == 8


def test_an_infeasible_best_never_counts_as_converged():
    flat = _hist([0.5] * 12, feasible=False)  # no progress at all, but never feasible
    assert optimise.best_so_far(flat) == [None] * 12
    assert optimise.converged_at(flat, 12) is None
    v = optimise.convergence(flat, cap=12)
    assert v["verdict"] == "capped" and v["improvement"] is None
    assert optimise.converged_at(_hist([None] * 12), 12) is None  # failed runs neither
    # a search that becomes feasible inside the window has not converged there
    late = flat[:7] + _hist([0.4] * 5)
    assert optimise.improvement(optimise.best_so_far(late), 8, 12) == math.inf
    assert optimise.converged_at(late, 12) == 11  # window start 11 - 3 = 8 is feasible
    entered = optimise.convergence(late[:9], cap=12)  # best(9) feasible, best(6) not
    assert entered["improvement"] is None and entered["became_feasible_in_window"]
    json.dumps(entered, allow_nan=False)  # the league writes it as strict JSON
    fixed = optimise.convergence(_hist([0.4]), cap=12, fixed=True)
    assert fixed["verdict"] == "fixed" and not fixed["converged"]


def _bounded(z):
    """Objective 1 - z[0] (better to the right), feasible only at z[0] <= 0.6137."""
    z = np.asarray(z, dtype=float)
    f = float(1.0 - z[0] + 0.01 * np.sum(z[1:] ** 2))
    ok = bool(z[0] <= 0.6137)
    return {"status": "ok", "feasible": ok, "objective": f,
            "violation": 0.0 if ok else float(z[0] - 0.6137)}


def test_bisection_closes_on_the_bound_from_either_side_of_it():
    cands = [(np.array([x, 0.3]), _bounded([x, 0.3])) for x in (0.2, 0.5, 0.9, 0.7)]
    best_z = np.array([0.5, 0.3])
    far = optimise.nearest_better_infeasible(_bounded(best_z), best_z, cands)
    assert np.array_equal(far, [0.7, 0.3])  # the nearest of the better infeasible ones
    b = optimise.Bisection(best_z, far, _bounded(best_z))
    assert b.gap == pytest.approx(0.2)
    while not b.done:
        b.tell(_bounded(b.ask()))
    assert b.gap == pytest.approx(0.2 / 2 ** optimise.REFINE_STEPS)
    assert b.best["feasible"] and 0.6137 - b.gap <= b.best_z[0] <= 0.6137
    # Started from another feasible point, it ends within one final gap of the same bound.
    c = optimise.Bisection([0.3, 0.3], [0.9, 0.3], _bounded([0.3, 0.3]))
    while not c.done:
        c.tell(_bounded(c.ask()))
    assert abs(c.best_z[0] - b.best_z[0]) <= max(b.gap, c.gap)
    with pytest.raises(RuntimeError):
        c.ask()
    with pytest.raises(RuntimeError):
        optimise.Bisection([0.3], [0.9], _bounded([0.3])).tell(_bounded([0.5]))


def test_nothing_to_refine_without_a_better_infeasible_candidate():
    best_z = np.array([0.5, 0.3])
    worse = [(np.array([0.4, 0.3]), _bounded([0.4, 0.3]))]
    failed = [(np.array([0.55, 0.3]), {"status": "failed"})]
    assert optimise.nearest_better_infeasible(_bounded(best_z), best_z, worse + failed) is None
    infeasible_best = {"status": "ok", "feasible": False, "objective": 0.1, "violation": 1.0}
    assert optimise.nearest_better_infeasible(infeasible_best, best_z,
                                              [(np.array([0.9, 0.3]), _bounded([0.9, 0.3]))]
                                              ) is None


def test_space_coords_invert_values():
    for name in ("lqr", "hinf", "hybrid", "fuzzy"):
        z = np.linspace(0.1, 0.9, len(space.SPACES[name]))
        assert np.allclose(space.coords(name, space.values(name, z)), z, atol=1e-12)


def test_seed_spread():
    sp = optimise.spread([0.40, 0.44, 0.41])
    assert sp == {"n": 3, "feasible": 3, "min": 0.40, "max": 0.44,
                  "relative": pytest.approx(0.1)}
    part = optimise.spread([None, 0.5, None])
    assert part["feasible"] == 1 and part["relative"] == 0.0 and part["min"] == 0.5
    assert optimise.spread([None, None])["relative"] is None


def test_reflect():
    z = optimise.reflect(np.array([-0.25, 1.25, 0.5, 2.5]))
    assert np.allclose(z, [0.25, 0.75, 0.5, 0.5])


# ---------------------------------------------------------------------- scores and CIs


def test_t_interval_matches_scipy():
    x = [0.31, 0.35, 0.29, 0.40, 0.33]
    ci = evaluate.t_interval(x)
    lo, hi = stats.t.interval(0.95, len(x) - 1, loc=np.mean(x), scale=stats.sem(x))
    assert ci["low"] == pytest.approx(lo, rel=1e-12)
    assert ci["high"] == pytest.approx(hi, rel=1e-12)
    assert ci["n"] == 5
    one = evaluate.t_interval([0.3])
    assert one["half_width"] is None and one["mean"] == 0.3
    with pytest.raises(HalfcarError, match="finite samples"):
        evaluate.t_interval([0.3, math.nan])


def test_per_seed_means_over_cells_and_paired_difference():
    cases = [{"seed": s, "group": g, "comfort": v}
             for s, g, v in [(1, "B@15", 1.0), (1, "C@15", 3.0), (2, "B@15", 2.0),
                             (2, "C@15", 6.0)]]
    assert evaluate.per_seed(cases, "comfort") == {1: 2.0, 2: 4.0}
    with pytest.raises(HalfcarError, match="same"):
        evaluate.per_seed(cases[:3], "comfort")
    d = evaluate.paired_difference({1: 2.0, 2: 4.0}, {1: 1.0, 2: 3.5})
    assert d["mean"] == pytest.approx(0.75)


def _cases(dtl, seeds=(0, 1), **change):
    """Training cases on ISO seeds (one cell, "C@20"), then a bump, each with this tire load."""
    base = {"comfort": 0.3, "travel": 0.05, "force": 500.0, **change}
    iso = [{**base, "dtl": d, "seed": s, "group": "C@20"} for s, d in zip(seeds, dtl[:-1],
                                                                          strict=True)]
    return [*iso, {**base, "dtl": dtl[-1], "seed": None, "group": "bump"}]


def test_training_score_constraints():
    ref = _cases([0.12, 0.12, 0.30])
    case = _cases([0.10, 0.10, 0.30])
    s = evaluate.training_score([*case[:1], {**case[1], "comfort": 0.5}, case[2]], ref, 0.1,
                                1000.0)
    assert s["feasible"] and s["objective"] == pytest.approx(1.1 / 3) and s["violation"] == 0.0
    assert s["dtl_ratio"] == pytest.approx(0.10 / 0.12)
    s = evaluate.training_score(_cases([0.18, 0.18, 0.30], travel=0.15), ref, 0.1, 1000.0)
    assert not s["feasible"] and s["violation"] == pytest.approx(0.5 + 0.18 / (0.12 * 1.01) - 1)
    # Tuning uses the ranking's tolerance on passive's tire load (1 %): inside, feasible.
    assert evaluate.training_score(_cases([0.12 * 1.005] * 2 + [0.3]), ref, 0.1,
                                   1000.0)["feasible"]
    assert not evaluate.training_score(_cases([0.12 * 1.02] * 2 + [0.3]), ref, 0.1,
                                       1000.0)["feasible"]
    assert evaluate.training_score([case[0], None, case[2]], ref, 0.1,
                                   1000.0)["status"] == "failed"
    assert evaluate.training_score(case, None, 0.1, 1000.0)["dtl_ratio"] is None


def test_training_tire_load_is_judged_on_the_iso_roads_as_the_test_set_judges_it():
    ref = _cases([0.10, 0.20, 0.50])
    # 2 % over passive on both ISO roads, far under it on the bump: the mean over every road
    # is under passive's, but the bound is on the ISO seeds (each seed's ratio, averaged).
    s = evaluate.training_score(_cases([0.102, 0.204, 0.30]), ref, 0.1, 1000.0)
    assert np.mean([0.102, 0.204, 0.30]) < np.mean([0.10, 0.20, 0.50])
    assert s["dtl_ratio"] == pytest.approx(1.02) and not s["feasible"]
    assert s["violation"] == pytest.approx(1.02 / 1.01 - 1.0)
    # The seeds weigh alike (the ratio per seed, not of the sums), as on the test set.
    assert evaluate.dtl_ratio(_cases([0.10, 0.22, 0.5]), ref) == pytest.approx(1.05)
    # Two cells per seed: each seed's mean over its cells first.
    two = [{"dtl": d, "seed": s, "group": g} for s, g, d in
           ((0, "C@15", 1.0), (0, "C@25", 3.0), (1, "C@15", 1.0), (1, "C@25", 1.0))]
    mine = [{**c, "dtl": 1.1 * c["dtl"]} if c["seed"] == 0 else c for c in two]
    assert evaluate.dtl_ratio(mine, two) == pytest.approx(1.05)
    # Without ISO roads, the means over the events; different roads are refused.
    ev = [{"dtl": 0.2, "seed": None, "group": "bump"}]
    assert evaluate.dtl_ratio([{**ev[0], "dtl": 0.3}], ev) == pytest.approx(1.5)
    with pytest.raises(HalfcarError, match="same roads"):
        evaluate.dtl_ratio(ev, ev + ev)


def test_measures_take_the_worst_corner():
    m = {"iso2631_awk": 0.3, "rms_dtl_front": 0.1, "rms_dtl_rear": 0.2,
         "peak_travel_front": 0.05, "peak_travel_rear": 0.04, "rms_u_front": 10.0,
         "rms_u_rear": 30.0}
    assert evaluate.measures(m, ("front", "rear")) == {"comfort": 0.3, "dtl": 0.2,
                                                       "travel": 0.05, "force": 30.0}


# ----------------------------------------------------------------------------- options


@pytest.mark.parametrize("kw, needle", [
    ({"vehicle": "bus"}, "--vehicle must be one of"),
    ({"controllers": ("lqr", "pid")}, "unknown controller 'pid'"),
    ({"controllers": ("lqr", "lqr")}, "twice"),
    ({"train": "nope"}, "--train must be one of"),
    ({"budget": 0}, "--budget must be an integer >= 1"),
    ({"budget": 10**9}, "--budget must be an integer <= 1000"),
    ({"travel_limit": 0.0}, "--travel-limit must be > 0"),
    ({"sweep_points": -1}, "--sweep-points must be an integer >= 0"),
    ({"seeds": 0}, "--seeds must be an integer >= 1, got 0"),
    ({"seeds": 21}, "--seeds must be an integer <= 20"),
])
def test_league_options_refuse_bad_input(kw, needle):
    with pytest.raises(ParameterError, match=needle):
        LeagueOptions(**kw)


def test_same_budget_counted_for_every_tuned_controller():
    o = LeagueOptions(controllers=("passive", "lqr", "hinf"), budget=7, sweep_points=4)
    assert o.seeds == 3  # the default: three optimiser seeds per controller
    assert count_runs(o, 14, 34) == 14 * (1 + 7 * 2 * 3) + 34 * (1 + 2 + 8)
    one = LeagueOptions(controllers=("passive", "lqr", "hinf"), budget=7, sweep_points=4,
                        seeds=1)
    assert count_runs(one, 14, 34) == 14 * (1 + 7 * 2) + 34 * (1 + 2 + 8)


def test_spec_key_ignores_labels():
    s = {"controller": "lqr", "speed": 10.0, "league": {"role": "tune"}}
    assert spec_key(s) == spec_key({**s, "league": {"role": "test"}, "key": "x"})
    assert spec_key(s) != spec_key({**s, "speed": 11.0})


@pytest.mark.parametrize("module", ["halfcar_mj.league", "halfcar_mj.league.roadsets",
                                    "halfcar_mj.league.space", "halfcar_mj.league.optimise",
                                    "halfcar_mj.league.evaluate", "halfcar_mj.league.run",
                                    "halfcar_mj.league.worker", "halfcar_mj.league.report",
                                    "halfcar_mj.league.paper"])
def test_every_parameter_is_documented(module):
    from tests.unit.test_docs import _undocumented

    assert _undocumented(module) == []


# ------------------------------------------------------------------- seeds and ranking


def _ranks(res) -> dict[str, tuple[int, bool]]:
    """Each controller's (rank, printed as a number) in a league."""
    return {r["controller"]: (r["rank"], "=" not in r["rank_text"]) for r in res["ranking"]
            if r["status"] == "ok"}


@pytest.mark.slow
def test_another_optimiser_seed_gives_the_same_ranking_where_numbers_are_printed(tmp_path):
    """Seeds 0-2 against seeds 3-5 on the quarter car's smoke league (cap 12).

    The issue's property: the same ranking where the report prints ranks, ties elsewhere.
    Checked here as: every controller has the same constraint verdicts in both leagues;
    no pair of controllers is in the opposite order (one league may tie what the other
    separates); a rank that both leagues print as a number is the same number.

    Measured (December 17) before the training tire-load bound left the events out and
    before the refinement: skyhook's tuned c_sky was 1716 N s/m with seeds 0-2 and 2340
    with seeds 3-5, its test tire load +0.9 % (unresolved) and +1.8 % (exceeded), and it
    went from first to below every feasible controller. Now both leagues refine it onto
    the same bound (2582 and 2583 N s/m), and the ranks are 1=, 1=, 3=, 3= against
    1, 2, 3, 4 (skyhook, H-infinity, passive, LQR).
    """
    from halfcar_mj.league import run_league

    base = {"vehicle": "quarter", "controllers": ("passive", "skyhook", "hinf", "lqr"),
            "train": "smoke-train", "test": "smoke-test", "budget": 12, "sweep_points": 0}
    db = tmp_path / "l.sqlite"
    a = run_league(LeagueOptions(**base, seed=0, seeds=3), db, workers=0)
    b = run_league(LeagueOptions(**base, seed=3, seeds=3), db, workers=0)
    verdicts = [{r["controller"]: [(k["name"], k["status"] != "violated")
                                   for k in r["constraints"]] for r in res["ranking"]}
                for res in (a, b)]
    assert set(verdicts[0]) == set(base["controllers"]) and verdicts[0] == verdicts[1]
    ra, rb = _ranks(a), _ranks(b)
    for x in ra:
        for y in ra:
            assert not (ra[x][0] < ra[y][0] and rb[x][0] > rb[y][0]), (x, y, ra, rb)
            assert not (rb[x][0] < rb[y][0] and ra[x][0] > ra[y][0]), (x, y, ra, rb)
        if ra[x][1] and rb[x][1]:
            assert ra[x][0] == rb[x][0], (x, ra, rb)
    # Skyhook's one parameter is refined onto its tire-load bound from either seed set.
    sky = [res["tuned"]["skyhook"] for res in (a, b)]
    assert sky[0]["values"]["c_sky"] == pytest.approx(sky[1]["values"]["c_sky"], rel=0.01)
    for t, res in zip(sky, (a, b), strict=True):
        ref = res["refinement"]["skyhook"]
        assert ref["gap"] <= ref["first_gap"] / 2 ** optimise.REFINE_STEPS + 1e-12
        assert 1.0 + evaluate.DTL_TOLERANCE - 0.005 < t["dtl_ratio"] <= 1.0 + evaluate.DTL_TOLERANCE
    # Three optimiser seeds per league; each records its verdicts and spread.
    for res, seeds in ((a, ["0", "1", "2"]), (b, ["3", "4", "5"])):
        for c in ("skyhook", "hinf", "lqr"):
            v = res["convergence"][c]
            assert list(v) == seeds
            assert all(x["evaluations"] == (x["at"] or 12) for x in v.values())
            assert all(x["verdict"] in ("converged", "capped") for x in v.values())
            sp = res["seed_spread"][c]
            assert sp["n"] == 3 and res["tuned"][c]["objective"] <= sp["min"]  # best seed
            ref = res["refinement"][c]  # ... or its refinement, never worse
            if ref is None or not any(st["accepted"] for st in ref["steps"]):
                assert res["tuned"][c]["objective"] == sp["min"]
            assert str(res["tuned"][c]["seed"]) in seeds
    assert b["runs"]["stored"] > 0  # the passive runs and the default points are reused
    # The same league again reuses every stored run.
    again = run_league(LeagueOptions(**base, seed=3, seeds=3), db, workers=0)
    assert again["runs"]["new"] == 0 and again["ranking"] == b["ranking"]
