"""The league at scale: the paper road sets, the paper preset (one source), H-infinity's weights."""

from __future__ import annotations

import argparse
import inspect

import numpy as np
import pytest

from halfcar_mj.cli import league as cli
from halfcar_mj.controllers.hinf import HInf
from halfcar_mj.errors import ParameterError
from halfcar_mj.league import PRESETS, LeagueOptions, paper, preset, roadsets, run_league, space
from halfcar_mj.league.run import PRESET_VEHICLES, count_runs
from halfcar_mj.params import VEHICLES, default_params
from halfcar_mj.sweep.spec import MAX_RUNS

# ---------------------------------------------------------------------------- road sets


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_paper_test_set_has_30_held_out_seeds_per_class_and_speed(vehicle):
    p = default_params(vehicle)
    te = roadsets.roadset("paper-test", p)
    iso = [c for c in te.cases if c.seed is not None]
    cells: dict[tuple[str, float], set[int]] = {}
    for c in iso:
        cells.setdefault((c.road["road_class"], c.speed), set()).add(c.seed)
    assert sorted({k[0] for k in cells}) == ["A", "B", "C", "D"]
    assert len({k[1] for k in cells}) == 3
    assert len(cells) == 12 and all(len(s) >= 30 for s in cells.values())
    assert len(iso) == 4 * 3 * 30
    events = sorted(c.kind for c in te.cases if c.seed is None)
    two_track = vehicle in ("roll", "full")
    assert events == (["bump", "bump-left", "pothole"] if two_track else ["bump", "pothole"])
    for c in te.cases:  # the road reaches beyond the front wheel's last position
        assert c.road["length"] >= roadsets.S_START + c.speed * c.duration
        assert c.duration == 5.0


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_paper_training_set_is_smaller_and_disjoint(vehicle):
    p = default_params(vehicle)
    tr, te = roadsets.roadset("paper-train", p), roadsets.roadset("paper-test", p)
    assert len(tr.cases) < len(te.cases) and len(tr.seeds) < len(te.seeds)
    assert not set(tr.seeds) & set(te.seeds) and not set(tr.speeds) & set(te.speeds)
    assert roadsets.held_out(tr, te) == {"seeds": True, "speeds": True}
    assert {c.road["road_class"] for c in tr.cases if c.seed is not None} == set("ABCD")
    # Every test ISO road differs from every training road (other seeds give other roads).
    assert not {(c.road["road_class"], c.seed) for c in tr.cases if c.seed is not None} & {
        (c.road["road_class"], c.seed) for c in te.cases if c.seed is not None}


# ------------------------------------------------------------------------------ preset


def _parse(*argv: str) -> argparse.Namespace:
    p = argparse.ArgumentParser()
    cli._flags(p)
    return p.parse_args(argv)


def test_paper_preset_is_one_source_for_the_api_and_the_cli():
    values = PRESETS["paper"]
    for vehicle in PRESET_VEHICLES:
        o = preset("paper", vehicle)
        assert all(getattr(o, k) == v for k, v in values.items())
        assert o.controllers == LeagueOptions(vehicle=vehicle).controllers  # every one
        assert cli._options(_parse("--preset", "paper"), vehicle) == o
    assert PRESET_VEHICLES == VEHICLES
    # The values the docs state: joint geometry, auto engine, 3 seeds, the paper sets.
    assert (values["train"], values["test"], values["geometry"], values["engine"],
            values["seeds"]) == ("paper-train", "paper-test", "joint", "auto", 3)
    # A flag replaces the preset's value, and only that one.
    o = cli._options(_parse("--preset", "paper", "--seed", "3", "--budget", "12"), "pitch")
    assert (o.seed, o.budget, o.test) == (3, 12, "paper-test")
    # Without a preset the flags' defaults are LeagueOptions' defaults.
    assert cli._options(_parse(), "pitch") == LeagueOptions(vehicle="pitch")
    with pytest.raises(ParameterError, match="--preset must be one of paper, got 'papr'"):
        preset("papr", "pitch")


def test_league_md_states_every_choice_of_the_preset():
    text = "\n".join(paper.setting_lines("paper"))
    for needle in ("`paper-train`", "`paper-test`", "1000..1029 (30)", "0, 1 (2)",
                   "at most 40 evaluations", "3 seeds (0..2)", "≤ 0.1 m", "≤ 1000 N",
                   "geometry `joint`", "Engine `auto`", "1e-09", "| 360 |", "| 16 |"):
        assert needle in text, needle
    md = paper.markdown("paper", {v: None for v in PRESET_VEHICLES})
    assert "Not run" in md and "--preset paper" in md


def test_paper_league_runs_fit_and_the_run_limit_fires_before_anything_runs(tmp_path):
    o = preset("paper", "roll")
    p = default_params("roll")
    n_train = len(roadsets.roadset(o.train, p).cases)
    n_test = len(roadsets.roadset(o.test, p).cases)
    assert (n_train, n_test) == (16 + 3, 360 + 3)
    assert count_runs(o, n_train, n_test) < MAX_RUNS
    big = preset("paper", "roll", budget=1000, seeds=20)
    assert count_runs(big, n_train, n_test) > MAX_RUNS
    db = tmp_path / "l.sqlite"
    with pytest.raises(ParameterError, match=r"--budget 1000 needs up to \d+ runs, above the "
                                             r"limit 1000000"):
        run_league(big, db, workers=0)
    assert not db.exists()  # refused before the store was opened
    # A road too long to hold in memory is refused before any road is made, too.
    with pytest.raises(ParameterError, match="duration must be <= 600 s for a league road, "
                                             "got 1e[+]06"):
        run_league(preset("paper", "roll", duration=1e6), db, workers=0)
    assert not db.exists()


# --------------------------------------------------------------------------- H-infinity


def test_hinf_parameterisation_starts_at_hinf_defaults():
    defaults = {k: v.default for k, v in inspect.signature(HInf).parameters.items()
                if v.default is not inspect.Parameter.empty}
    o = space.options("hinf", space.values("hinf", space.start("hinf")), 1, 0.1)
    assert o == {k: defaults[k] for k in ("beta", "force_scale", "noise_travel", "noise_acc")}
    assert [f.name for f in space.SPACES["hinf"]] == ["beta", "force_weight", "noise_weight"]
    # The factors scale what they name: Wact per N (1 / force_scale) and both noises.
    o2 = space.hinf_options(0.3, 2.0, 4.0)
    assert o2 == {"beta": 0.3, "force_scale": 500.0, "noise_travel": 0.04, "noise_acc": 2.0}


def _response(h: HInf) -> np.ndarray:
    """The designed controller's frequency response at 1 and 10 Hz (N per measured unit)."""
    return np.asarray(h.design.K(2j * np.pi * np.array([1.0, 10.0])))


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_hinf_options_build_a_valid_design_on_every_vehicle(vehicle):
    p = default_params(vehicle)
    start = HInf(p, **space.options("hinf", space.values("hinf", space.start("hinf")), 1, 0.1),
                 max_seconds=30.0)
    default = HInf(p, max_seconds=30.0)
    assert start.design.gamma == pytest.approx(default.design.gamma, rel=1e-12)
    assert np.allclose(_response(start), _response(default), rtol=1e-9)
    for z in ((0.2, 0.3, 0.7), (0.9, 0.7, 0.6)):
        o = space.options("hinf", space.values("hinf", np.array(z)), 1, 0.1)
        h = HInf(p, **o, max_seconds=30.0)
        assert h.settings()["beta"] == o["beta"]
        assert h.design.weights["force_scale"] == o["force_scale"]
        assert h.design.weights["noise_acc"] == o["noise_acc"]
        assert 0.0 < h.design.gamma < 10.0
        assert not np.allclose(_response(h), _response(default), rtol=1e-3)  # a new design


def test_pareto_front_keeps_the_points_nothing_dominates():
    from halfcar_mj.league import report

    def entry(a, d, t):
        return {"score": {"iso": {"comfort": {"mean": a}, "dtl": {"mean": d},
                                  "travel": {"mean": t}}}}

    pts = {"a": (1.0, 0.2, 0.05), "b": (0.9, 0.3, 0.05), "c": (1.1, 0.25, 0.06),
           "d": (1.0, 0.2, 0.04)}
    res = {"ranking": [{"controller": c, "status": "ok"} for c in pts] +
           [{"controller": "x", "status": "failed"}],
           "results": {c: entry(*p) for c, p in pts.items()}}
    # c is worse than a in every measure; a is worse than d in travel only.
    assert report.pareto_front(res) == ["b", "d"]
