"""Bode: the analytic responses and the MuJoCo sine runs agree within 2 %."""

from __future__ import annotations

import numpy as np
import pytest

from halfcar_mj import frequency

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def measured() -> dict:
    return frequency.bode()


def test_mujoco_sine_runs_within_2_percent_of_analytic(measured):
    assert list(measured["controllers"]) == ["passive", "lqr"]
    hz = measured["sine_hz"]
    assert len(hz) >= 8 and hz[0] <= 0.5 and hz[-1] >= 20.0
    for name, e in measured["controllers"].items():
        rel = np.abs(e["rel_error"])
        assert rel.shape == (len(hz), len(frequency.BODE_OUTPUTS))
        assert rel.max() < 0.02, (name, rel.max())
        assert e["peak_u"] < 3000.0  # never saturated: the linear regime
    assert measured["max_rel_error"] < 0.02


def test_mujoco_phase_agrees_too(measured):
    for e in measured["controllers"].values():
        dphi = np.angle(e["mujoco"] / e["analytic_at_sine"])
        assert np.degrees(np.abs(dphi)).max() < 5.0


def test_table_reports_the_largest_deviation(measured, tmp_path):
    md = frequency.table_md(measured)
    assert f"{100 * measured['max_rel_error']:.3f} %" in md
    paths = frequency.write_bode(measured, tmp_path)
    assert "Largest deviation" in paths["md"].read_text()
