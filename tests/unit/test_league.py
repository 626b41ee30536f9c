"""The league's parts: road sets, search spaces, the optimiser, scores and confidence intervals."""

from __future__ import annotations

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


def test_convergence_rule_stops_once_the_last_quarter_gains_at_most_one_percent():
    # best-so-far 1.0, 0.8, 0.7, 0.65, 0.64, 0.639, ... : at k = 8, ceil(6) = 6 and
    # best(6) = 0.639, best(8) = 0.6385 (0.08 % better): converged at 8, the minimum.
    h = _hist([1.0, 0.8, 0.7, 0.65, 0.64, 0.639, 0.9, 0.6385, 0.5])
    bests = optimise.best_so_far(h)
    assert bests[:3] == [1.0, 0.8, 0.7] and bests[6] == 0.639
    assert optimise.window_start(8) == 6 and optimise.window_start(9) == 7
    assert optimise.converged_at(h) == 8
    v = optimise.convergence(h[:8], cap=12)
    assert v["verdict"] == "converged" and v["converged"] and v["at"] == 8
    assert v["improvement"] == pytest.approx(1.0 - 0.6385 / 0.639)
    # why a minimum: below 4 evaluations the window ceil(0.75 k) is k itself (no gain)
    assert optimise.window_start(2) == 2 and optimise.window_start(3) == 3
    assert optimise.converged_at(h, minimum=1) == 1
    # k = 4 against 3: 7 %; k = 5 against 4: 1.5 %; k = 6 against 5: 0.16 %, stop
    assert optimise.converged_at(h, minimum=4) == 6


def test_convergence_rule_does_not_stop_a_search_that_keeps_improving():
    h = _hist([1.0 * 0.97 ** k for k in range(12)])  # 3 % better every evaluation
    assert optimise.converged_at(h) is None
    v = optimise.convergence(h, cap=12)
    assert v["verdict"] == "capped" and not v["converged"] and v["at"] is None
    assert v["evaluations"] == 12 and v["window"] == 9
    assert v["improvement"] == pytest.approx(1.0 - 0.97 ** 11 / 0.97 ** 8)
    assert v["improvement"] > optimise.TOLERANCE
    # at k = 8 the rule compares with evaluation 6: a 1.1 % gain goes on, a 0.9 % gain stops
    assert optimise.converged_at(_hist([2.0] * 5 + [1.0, 1.0, 0.989]), minimum=8) is None
    assert optimise.converged_at(_hist([2.0] * 5 + [1.0, 1.0, 0.991]), minimum=8) == 8


def test_an_infeasible_best_never_counts_as_converged():
    flat = _hist([0.5] * 12, feasible=False)  # no progress at all, but never feasible
    assert optimise.best_so_far(flat) == [None] * 12
    assert optimise.converged_at(flat) is None
    v = optimise.convergence(flat, cap=12)
    assert v["verdict"] == "capped" and v["improvement"] is None
    assert optimise.converged_at(_hist([None] * 12)) is None  # failed runs neither
    # a search that becomes feasible inside the window has not converged there
    late = flat[:7] + _hist([0.4] * 5)
    assert optimise.improvement(optimise.best_so_far(late), 8) == math.inf
    assert optimise.converged_at(late) == 10  # window start ceil(7.5) = 8 is feasible
    fixed = optimise.convergence(_hist([0.4]), cap=12, fixed=True)
    assert fixed["verdict"] == "fixed" and not fixed["converged"]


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


def test_training_score_constraints():
    case = {"comfort": 0.3, "dtl": 0.10, "travel": 0.05, "force": 500.0}
    s = evaluate.training_score([case, {**case, "comfort": 0.5}], 0.12, 0.1, 1000.0)
    assert s["feasible"] and s["objective"] == pytest.approx(0.4) and s["violation"] == 0.0
    s = evaluate.training_score([{**case, "travel": 0.15, "dtl": 0.18}], 0.12, 0.1, 1000.0)
    assert not s["feasible"] and s["violation"] == pytest.approx(0.5 + 0.18 / (0.12 * 1.01) - 1)
    # Tuning uses the ranking's tolerance on passive's tire load (1 %): inside, feasible.
    assert evaluate.training_score([{**case, "dtl": 0.12 * 1.005}], 0.12, 0.1, 1000.0)["feasible"]
    assert not evaluate.training_score([{**case, "dtl": 0.12 * 1.02}], 0.12, 0.1,
                                       1000.0)["feasible"]
    assert evaluate.training_score([case, None], 0.12, 0.1, 1000.0)["status"] == "failed"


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


def _groups(res) -> list[set[str]]:
    """The ranking as ordered groups: a printed number is a group of one, a tie shares one."""
    out: list[set[str]] = []
    last = None
    for r in res["ranking"]:
        if r["status"] != "ok":
            continue
        if r["rank"] == last:
            out[-1].add(r["controller"])
        else:
            out.append({r["controller"]})
        last = r["rank"]
    return out


def _bound_gap(res, c) -> float:
    """How far below the training tire-load bound a controller's tuned point is (relative)."""
    limit = (1.0 + evaluate.DTL_TOLERANCE) * res["reference"]["train"]["dtl"]
    return 1.0 - res["tuned"][c]["dtl"] / limit


@pytest.mark.slow
def test_another_optimiser_seed_gives_the_same_ranking_where_numbers_are_printed(tmp_path):
    """Seeds 0-2 against seeds 3-5 on the quarter car's smoke league (cap 12).

    Measured (December 17): the order and the ties agree for every controller whose
    test-set constraint verdict is the same in both leagues. Skyhook's does not: its
    tuned c_sky sits on the training tire-load bound (0.997 and 1.006 of passive's
    tire load on the three training roads, against the bound 1.01), its test tire load
    is +0.9 % (unresolved, counted as met) with seeds 0-2 and +1.8 % (exceeded) with
    seeds 3-5, which moves it from first to below every feasible controller. The test
    checks that this is the only way the ranking changes: a verdict flips only for a
    point within 2 % of the bound.
    """
    from halfcar_mj.league import run_league

    base = {"vehicle": "quarter", "controllers": ("passive", "skyhook", "hinf", "lqr"),
            "train": "smoke-train", "test": "smoke-test", "budget": 12, "sweep_points": 0}
    db = tmp_path / "l.sqlite"
    a = run_league(LeagueOptions(**base, seed=0, seeds=3), db, workers=0)
    b = run_league(LeagueOptions(**base, seed=3, seeds=3), db, workers=0)
    feas_a = {r["controller"]: r["feasible"] for r in a["ranking"]}
    feas_b = {r["controller"]: r["feasible"] for r in b["ranking"]}
    assert set(feas_a) == set(feas_b) == set(base["controllers"])
    flipped = {c for c in feas_a if feas_a[c] != feas_b[c]}
    for c in flipped:  # only a point on the tire-load bound may change its verdict
        assert max(_bound_gap(a, c), _bound_gap(b, c)) < 0.02, c
    ga = [g - flipped for g in _groups(a) if g - flipped]
    gb = [g - flipped for g in _groups(b) if g - flipped]
    where_a = {c: i for i, g in enumerate(ga) for c in g}
    where_b = {c: i for i, g in enumerate(gb) for c in g}
    # Controllers that both leagues separate are in the same order (ties may differ).
    for x in where_a:
        for y in where_a:
            if where_a[x] < where_a[y] and where_b[x] != where_b[y]:
                assert where_b[x] < where_b[y], (_groups(a), _groups(b))
    if not flipped:  # then a number printed in both leagues is the same number
        num_a = {r["controller"]: r["rank"] for r in a["ranking"] if "=" not in r["rank_text"]}
        num_b = {r["controller"]: r["rank"] for r in b["ranking"] if "=" not in r["rank_text"]}
        assert all(num_a[c] == num_b[c] for c in set(num_a) & set(num_b))
    # Three optimiser seeds per league; each records its verdicts and spread.
    for res, seeds in ((a, ["0", "1", "2"]), (b, ["3", "4", "5"])):
        for c in ("skyhook", "hinf", "lqr"):
            v = res["convergence"][c]
            assert list(v) == seeds
            assert all(x["evaluations"] == (x["at"] or 12) for x in v.values())
            assert all(x["verdict"] in ("converged", "capped") for x in v.values())
            sp = res["seed_spread"][c]
            assert sp["n"] == 3 and res["tuned"][c]["objective"] == sp["min"]  # best seed
            assert str(res["tuned"][c]["seed"]) in seeds
    assert b["runs"]["stored"] > 0  # the passive runs and the default points are reused
    # The same league again reuses every stored run.
    again = run_league(LeagueOptions(**base, seed=3, seeds=3), db, workers=0)
    assert again["runs"]["new"] == 0 and again["ranking"] == b["ranking"]
