"""Cross-checks of the compare numbers against the analytic model."""

from __future__ import annotations

import math

import pytest

from halfcar_mj.compare import compare
from halfcar_mj.modal import modal_analysis
from halfcar_mj.params import VehicleParams

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def seed():
    return compare("seed", controllers=("passive", "fuzzy", "lqr"))


def test_lqr_cost_of_initial_error_is_x0_S_x0(seed):
    # Before the bump the LQR run sees only the initial error: J -> x0' S x0
    # (dm_control's lqr_test idea); the run has nearly decayed by the bump.
    ex = seed.extra["lqr"]
    assert ex["J_before_event"] == pytest.approx(seed.lqr_x0_cost, rel=0.01)


def test_passive_settling_in_the_record_matches_the_slowest_mode(seed):
    modes = seed.modes
    assert {"bounce", "pitch"} <= {m["kind"] for m in modes}
    bounce = next(m for m in modes if m["kind"] == "bounce")
    assert 0.5 < bounce["freq_hz"] < 1.2 and 0.1 < bounce["damping_ratio"] < 0.3
    ts = seed.extra["passive"]["settling_time_z_c_after"]
    assert math.isfinite(ts)  # inside the 12 s record: no extended run needed
    assert ts == pytest.approx(modes[0]["settling_2pct_s"], rel=0.5)


def test_modal_analysis_matches_single_mass_formula():
    # A heavy, soft body on stiff tires: bounce ~ sqrt(k_eff / m) with the
    # springs and tires in series.
    p = VehicleParams()
    bounce = next(m for m in modal_analysis(p) if m["kind"] == "bounce")
    k = sum(ks * kt / (ks + kt) for ks, kt in (
        (p.front_spring_stiffness, p.front_tire_stiffness),
        (p.rear_spring_stiffness, p.rear_tire_stiffness)))
    f = math.sqrt(k / p.sprung_mass) / (2 * math.pi)
    assert bounce["freq_hz"] == pytest.approx(f, rel=0.1)


@pytest.mark.parametrize("name", ["iso-c", "pothole", "chirp"])
def test_shipped_extra_scenarios_run(name):
    data = compare(name, controllers=("passive", "lqr"))
    for m in data.metrics.values():
        assert math.isfinite(m["J"]) and m["J"] > 0
    assert data.metrics["lqr"]["J"] < data.metrics["passive"]["J"]
