"""The PSD oracle (halfcar_mj.spectral) against the frequency module, closed forms and symmetry."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

from halfcar_mj import analytic, frequency, road, spectral
from halfcar_mj.controllers import make
from halfcar_mj.errors import ParameterError
from halfcar_mj.params import FullCarParams, QuarterCarParams, RollCarParams, VehicleParams
from halfcar_mj.scenario import Scenario
from halfcar_mj.simulate import simulate


@pytest.mark.parametrize("controller", ["passive", "lqr"])
def test_pitch_car_response_is_the_frequency_modules(controller: str) -> None:
    """The wheelbase delay: sum_i G_i e^{j 2 pi n x_i} = e^{j w l1 / v} G_road (frequency.py)."""
    p = VehicleParams()
    K = getattr(make(controller, p), "K", None)
    speed = 20.0
    f = np.geomspace(0.2, 30.0, 40)
    n = f / speed
    G = spectral.road_response(p, K, n, speed)
    x = np.array([p.cg_to_front, -p.cg_to_rear])
    mine = np.sum(G * np.exp(2j * np.pi * n[:, None] * x), axis=1)
    theirs = frequency.analytic_response(p, K, f, speed)["road"][:, 0]  # z_c_acc
    np.testing.assert_allclose(mine, np.exp(2j * np.pi * f * p.cg_to_front / speed) * theirs,
                               rtol=1e-10)


def test_quarter_car_on_white_road_velocity_is_the_lyapunov_variance() -> None:
    """Gd ~ n^-2 is a white road velocity: one-sided PSD v (2 pi n0)^2 Gd(n0) per Hz."""
    p = QuarterCarParams()
    speed, cls = 20.0, "C"
    A, _, B1 = analytic.matrices(p)
    C, _, D1, names = analytic.output_matrices(p)
    i = names.index("body_acc")
    assert not np.any(D1[i])
    intensity = 0.5 * speed * (2 * math.pi * road.ISO8608_N0) ** 2 * road.ISO8608_GD0[cls]
    P = scipy.linalg.solve_continuous_lyapunov(A, -intensity * B1 @ B1.T)
    closed = math.sqrt(float(C[i] @ P @ C[i]))
    wide = spectral.rms_from_road_psd(p, None, cls, speed, (1e-6, 1e4))
    assert wide == pytest.approx(closed, rel=1e-5)
    # the generator's band loses a little of it, at both ends
    band = spectral.rms_from_road_psd(p, None, cls, speed)
    assert 0.99 * closed < band < closed


def test_two_tracks_mix_with_the_square_root_of_the_coherence() -> None:
    """Roll car bounce: symmetric corners, so PSD(B) = PSD(one track) (1 + rho) / 2."""
    p = RollCarParams()
    n = np.geomspace(0.011, 12.5, 200)
    one = spectral.output_psd(p, None, n, "B", 20.0, None)
    two = spectral.output_psd(p, None, n, "B", 20.0, 1.5)
    rho = np.sqrt(road.iso8608_coherence(n, 1.5))
    np.testing.assert_allclose(two, one * (1.0 + rho) / 2.0, rtol=1e-10)
    # roll is excited only by the difference of the tracks
    roll_one = spectral.rms_from_road_psd(p, None, "B", 20.0, output="roll_acc")
    roll_two = spectral.rms_from_road_psd(p, None, "B", 20.0, track_width=1.5,
                                          output="roll_acc")
    assert roll_two > 0.1 and roll_one < 1e-7 * roll_two  # rounding: sqrt(1e-16)
    S = spectral.input_psd(p, n, "B", 1.5)
    np.testing.assert_allclose(S[:, 0, 1], rho * road.iso8608_psd(n, "B"), rtol=1e-12)


def test_full_car_on_one_track_road_is_the_pitch_car() -> None:
    pitch = VehicleParams()
    full = FullCarParams()  # the pitch car's corners split in two
    for output in ("body_acc", "pitch_acc"):
        a = spectral.rms_from_road_psd(pitch, None, "B", 20.0, output=output)
        b = spectral.rms_from_road_psd(full, None, "B", 20.0, output=output)
        assert b == pytest.approx(a, rel=1e-9)


def test_euler_response_tends_to_the_continuous_one() -> None:
    p = QuarterCarParams()
    K = make("lqr", p).K
    cont = spectral.rms_from_road_psd(p, K, "B", 20.0)
    coarse = spectral.rms_from_road_psd(p, K, "B", 20.0, dt=1e-3)
    fine = spectral.rms_from_road_psd(p, K, "B", 20.0, dt=1e-6)
    assert abs(fine / cont - 1) < 1e-4 < abs(coarse / cont - 1)


def test_loop_road_velocity_is_the_forward_difference_of_its_heights() -> None:
    """At speed * dt = ds the wheels reach every column with rounding below it; the
    tire-damping road velocity must be the segment being entered (regression)."""
    p = QuarterCarParams.preset("ctms-bus")
    rd = road.iso8608("B", 1, length=100.0)
    r = simulate("passive", Scenario(name="x", speed=20.0, duration=2.0, s_start=10.0),
                 params=p, road=rd, speed=20.0)
    fd = np.diff(r.road[:, 0]) / r.dt
    scale = float(np.max(np.abs(fd)))
    assert scale > 0.1
    np.testing.assert_allclose(r.road_velocity[:-1, 0], fd, rtol=0, atol=1e-9 * scale)


def test_bad_input_is_refused() -> None:
    p = QuarterCarParams()
    with pytest.raises(ParameterError, match="output must be one of"):
        spectral.rms_from_road_psd(p, output="pitch_acc")
    with pytest.raises(ParameterError, match="n_band must be"):
        spectral.rms_from_road_psd(p, n_band=(2.0, 1.0))
    with pytest.raises(ParameterError, match="n_band"):
        spectral.rms_from_road_psd(p, n_band=(0.0, 1.0))
    with pytest.raises(ParameterError, match="K must have shape"):
        spectral.rms_from_road_psd(p, K=np.zeros((2, 4)))
    with pytest.raises(ParameterError, match="not stable"):
        spectral.rms_from_road_psd(p, K=np.array([[0.0, 0.0, -1e5, 0.0]]))
    with pytest.raises(ParameterError, match="road_class"):
        spectral.rms_from_road_psd(p, road_class="Z")
    with pytest.raises(ParameterError, match="n must be"):
        spectral.output_psd(p, n=[])
    with pytest.raises(ParameterError, match="speed"):
        spectral.road_response(p, n=[0.1], speed=0.0)
