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
])
def test_league_options_refuse_bad_input(kw, needle):
    with pytest.raises(ParameterError, match=needle):
        LeagueOptions(**kw)


def test_same_budget_counted_for_every_tuned_controller():
    o = LeagueOptions(controllers=("passive", "lqr", "hinf"), budget=7, sweep_points=4)
    assert count_runs(o, 14, 34) == 14 * (1 + 7 * 2) + 34 * (1 + 2 + 8)


def test_spec_key_ignores_labels():
    s = {"controller": "lqr", "speed": 10.0, "league": {"role": "tune"}}
    assert spec_key(s) == spec_key({**s, "league": {"role": "test"}, "key": "x"})
    assert spec_key(s) != spec_key({**s, "speed": 11.0})


@pytest.mark.parametrize("module", ["halfcar_mj.league", "halfcar_mj.league.roadsets",
                                    "halfcar_mj.league.space", "halfcar_mj.league.optimise",
                                    "halfcar_mj.league.evaluate", "halfcar_mj.league.run",
                                    "halfcar_mj.league.worker", "halfcar_mj.league.report"])
def test_every_parameter_is_documented(module):
    from tests.unit.test_docs import _undocumented

    assert _undocumented(module) == []
