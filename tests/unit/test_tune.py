"""Fuzzy gain tuning: it lowers J and stays in its bounds (the CLI: tests/cli/test_tune.py)."""

from __future__ import annotations

import pytest

from halfcar_mj.errors import ParameterError
from halfcar_mj.scenario import load_scenario
from halfcar_mj.tune import BOUNDS, fuzzy_cost, tune_fuzzy


@pytest.fixture(scope="module")
def tuned() -> dict:
    return tune_fuzzy("seed", maxiter=3)


@pytest.mark.slow
def test_tuning_improves_J_over_the_default(tuned):
    assert tuned["tuned"]["J"] < tuned["default"]["J"]
    assert tuned["ratio"] == pytest.approx(tuned["tuned"]["J"] / tuned["default"]["J"])
    assert tuned["n_runs"] == len(tuned["history"]) <= 2 * 3 + 4


@pytest.mark.slow
def test_default_J_is_the_default_fuzzy_run(tuned):
    sc = load_scenario("seed")
    assert tuned["default"]["options"]["e_scale"] == 0.05
    assert tuned["default"]["J"] == pytest.approx(
        fuzzy_cost(sc, {"e_scale": 0.05, "de_scale": 0.5, "force_scale": 3000.0}), rel=1e-12)


@pytest.mark.slow
def test_tuned_gains_stay_in_bounds(tuned):
    u_max = min(load_scenario("seed").model.u_max)
    opts = tuned["tuned"]["options"]
    for key, (lo, hi) in BOUNDS.items():
        hi = min(hi, u_max) if key == "force_scale" else hi
        assert lo <= opts[key] <= hi, key
    assert tuned["bounds"]["force_scale"][1] == u_max
    # The reported J is the J of a run with the reported gains.
    assert fuzzy_cost(load_scenario("seed"), opts) == pytest.approx(tuned["tuned"]["J"],
                                                                   rel=1e-12)


@pytest.mark.parametrize("kw", [{"maxiter": 0}, {"maxiter": 2.5}, {"maxiter": True},
                                {"seed": -1}, {"method": "annealing"}])
def test_bad_arguments_raise(kw):
    with pytest.raises(ParameterError, match=f"{next(iter(kw))} must be"):
        tune_fuzzy("seed", **kw)
