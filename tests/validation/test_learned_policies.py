"""The shipped learned policies: each beats passive on held-out ISO 8608 class C roads.

Every shipped file is checked, whatever it observes: the state policies
(``ppo-<vehicle>``) and the pitch car's matched-information ones
(``ppo-pitch-preview``: state and road preview; ``ppo-pitch-outputs``: H-infinity's
measurements only).

The roads are the training script's held-out seeds (``scripts/train.py``,
``HELD_OUT_SEEDS``), which training never draws: it draws its roads from the
environment's generator. The score is ISO 2631-1's Wk-weighted RMS acceleration at
the CG (``iso2631_awk``), the league's objective.
"""

from __future__ import annotations

import pytest

from halfcar_mj import metrics
from halfcar_mj import road as roads
from halfcar_mj.controllers.learned import LearnedPolicy, shipped_policies
from halfcar_mj.cost import bryson_weights
from halfcar_mj.params import default_params
from halfcar_mj.scenario import load_scenario
from halfcar_mj.simulate import simulate
from halfcar_mj.vehicles import layout

SEEDS = (90_000, 90_001, 90_002)


@pytest.mark.parametrize("name", shipped_policies())
def test_shipped_policy_beats_passive_on_held_out_iso_c_roads(name):
    vehicle = name.split("-")[1]  # ppo-<vehicle>[-<observation kind>]
    p = default_params(vehicle)
    sc = load_scenario("iso-c-full" if vehicle in ("roll", "full") else "iso-c")
    W, R = bryson_weights(layout(p).n_corners)
    ratios = []
    for seed in SEEDS:
        spec = {**sc.road_spec, "seed": seed}
        road = roads.make(spec.pop("kind"), **spec)
        awk = [metrics.summary(simulate(c, sc, params=p, road=road), W, R)["iso2631_awk"]
               for c in (LearnedPolicy(p, policy=name), "passive")]
        ratios.append(awk[0] / awk[1])
    assert max(ratios) < 1.0, ratios
    recorded = LearnedPolicy(p, policy=name).metadata["held_out"]["awk_ratio_mean"]
    assert recorded < 1.0
