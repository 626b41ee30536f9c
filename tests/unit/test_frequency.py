"""Frequency responses: the analytic side, the tables and the files (no MuJoCo runs)."""

from __future__ import annotations

import json

import control
import numpy as np
import pytest

from halfcar_mj import analytic, frequency
from halfcar_mj.controllers import make
from halfcar_mj.errors import ParameterError
from halfcar_mj.params import VehicleParams


@pytest.fixture(scope="module")
def curves() -> dict:
    return frequency.bode(mujoco=False)


def test_closed_loop_matches_python_control():
    p = VehicleParams()
    K = make("lqr", p).K
    A, B1, C, D = frequency.closed_loop(p, K)
    f = np.array([0.3, 1.0, 4.0, 12.0])
    ours = analytic.frequency_response(A, B1, C, D, f)
    ref = np.moveaxis(control.ss(A, B1, C, D)(2j * np.pi * f), -1, 0)
    np.testing.assert_allclose(ours, ref, rtol=1e-9)


def test_road_response_is_front_plus_delayed_rear():
    p = VehicleParams()
    f = np.array([0.7, 3.0, 9.0])
    v = 13.0
    r = frequency.analytic_response(p, None, f, v)
    A, B1, C, D = frequency.closed_loop(p, None)
    G = analytic.frequency_response(A, B1, C, D, f)
    jw = 2j * np.pi * f
    delay = np.exp(-jw * p.wheelbase / v)[:, None]
    np.testing.assert_allclose(r["road"], r["front"] + jw[:, None] * G[:, :, 1] * delay,
                               rtol=1e-12)


def test_low_frequency_limits():
    # A very slow road: the car follows it, travel and accelerations vanish.
    r = frequency.analytic_response(VehicleParams(), None, np.array([1e-4]), 20.0)["road"][0]
    idx = {o: i for i, o in enumerate(frequency.BODE_OUTPUTS)}
    for o in ("z_c_acc", "phi_acc", "travel_f", "travel_r"):
        assert abs(r[idx[o]]) < 1e-3, o


@pytest.mark.parametrize("kw", [{"speed": 0.0}, {"speed": True}, {"amplitude": -1e-3},
                                {"amplitude": "1mm"}])
def test_bad_bode_arguments_are_refused(kw):
    with pytest.raises(ParameterError, match=f"{next(iter(kw))} must be"):
        frequency.bode(mujoco=False, **kw)


@pytest.mark.slow
def test_analytic_only_table_and_files(curves, tmp_path):
    import matplotlib.image as mpimg

    assert curves["max_rel_error"] is None
    md = frequency.table_md(curves)
    assert "sweep" not in md.replace("sine sweep", "")
    assert md.count("\n| ") >= 2 * len(curves["sine_hz"])
    paths = frequency.write_bode(curves, tmp_path / "b")
    data = json.loads(paths["json"].read_text())
    assert set(data) >= {"sine_hz", "curve_hz", "controllers"} and "sweep_hz" not in data
    assert set(data["controllers"]["lqr"]) >= set(frequency.BODE_OUTPUTS)
    img = mpimg.imread(paths["png"])
    assert paths["png"].stat().st_size > 20000 and np.ptp(img[..., :3]) > 0.5
    assert paths["md"].read_text() == md
    assert sorted(p.name for p in (tmp_path / "b").iterdir()) == ["bode.json", "bode.md",
                                                                 "bode.png"]
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".part")]
