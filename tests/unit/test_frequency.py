"""Bode: analytic responses and the MuJoCo sine sweep agree within 2 %."""

from __future__ import annotations

import json

import control
import numpy as np
import pytest

from halfcar_mj import analytic, frequency
from halfcar_mj.controllers import make
from halfcar_mj.params import VehicleParams


@pytest.fixture(scope="module")
def sweep() -> dict:
    return frequency.bode()


def test_mujoco_sweep_within_2_percent_of_analytic(sweep):
    assert list(sweep["controllers"]) == ["passive", "lqr"]
    assert len(sweep["sweep_hz"]) >= 8
    assert sweep["sweep_hz"][0] <= 0.5 and sweep["sweep_hz"][-1] >= 20.0
    for name, e in sweep["controllers"].items():
        rel = np.abs(e["rel_error"])
        assert rel.shape == (len(sweep["sweep_hz"]), len(frequency.BODE_OUTPUTS))
        assert rel.max() < 0.02, (name, rel.max())
        assert e["peak_u"] < 3000.0  # never saturated: the linear regime
    assert sweep["max_rel_error"] < 0.02


def test_mujoco_phase_agrees_too(sweep):
    for e in sweep["controllers"].values():
        dphi = np.angle(e["mujoco"] / e["analytic_at_sweep"])
        assert np.degrees(np.abs(dphi)).max() < 5.0


def test_closed_loop_matches_python_control():
    p = VehicleParams()
    K = make("lqr", p).K
    A, B1, C, D = frequency.closed_loop(p, K)
    f = np.array([0.3, 1.0, 4.0, 12.0])
    ours = analytic.frequency_response(A, B1, C, D, f)
    sys_cl = control.ss(A, B1, C, D)
    ref = np.moveaxis(sys_cl(2j * np.pi * f), -1, 0)
    np.testing.assert_allclose(ours, ref, rtol=1e-9)


def test_road_response_is_front_plus_delayed_rear():
    p = VehicleParams()
    f = np.array([0.7, 3.0, 9.0])
    v = 13.0
    r = frequency.analytic_response(p, None, f, v)
    A, B1, C, D = frequency.closed_loop(p, None)
    G = analytic.frequency_response(A, B1, C, D, f)
    jw = 2j * np.pi * f
    rear = jw[:, None] * G[:, :, 1]
    delay = np.exp(-jw * p.wheelbase / v)[:, None]
    np.testing.assert_allclose(r["road"], r["front"] + rear * delay, rtol=1e-12)


def test_low_frequency_limits():
    # A very slow road: the car follows it, travel and accelerations vanish.
    p = VehicleParams()
    r = frequency.analytic_response(p, None, np.array([1e-4]), 20.0)["road"][0]
    idx = {o: i for i, o in enumerate(frequency.BODE_OUTPUTS)}
    for o in ("z_c_acc", "phi_acc", "travel_f", "travel_r"):
        assert abs(r[idx[o]]) < 1e-3, o


def test_write_bode_files(sweep, tmp_path):
    import matplotlib.image as mpimg

    paths = frequency.write_bode(sweep, tmp_path / "b")
    data = json.loads(paths["json"].read_text())
    assert data["max_rel_error"] == pytest.approx(sweep["max_rel_error"])
    assert set(data["controllers"]["lqr"]) >= set(frequency.BODE_OUTPUTS)
    img = mpimg.imread(paths["png"])
    assert paths["png"].stat().st_size > 20000 and np.ptp(img[..., :3]) > 0.5
    md = paths["md"].read_text()
    assert md.count("\n| ") >= 2 * len(sweep["sweep_hz"])
    assert not list((tmp_path / "b").glob("*.part"))


def test_cli_bode_writes_the_files(sweep, tmp_path, monkeypatch, capsys):
    # The CLI path (parser, lazy import, handler) with the sweep above, not a second one.
    from halfcar_mj import cli

    monkeypatch.setattr(frequency, "bode", lambda params=None: sweep)
    assert cli.main(["bode", "--out", str(tmp_path)]) == 0
    assert "Largest deviation" in capsys.readouterr().out
    for name in ("bode.json", "bode.png", "bode.md"):
        assert (tmp_path / name).is_file()
