"""Tests of halfcar_mj.metrics: LQ cost, ISO 2631-1 weighting, basic metrics, summary."""

from __future__ import annotations

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy import signal

from halfcar_mj import metrics
from halfcar_mj.errors import ParameterError

# ISO 2631-1 Table 3 values of Wk (x 1/1000 in the standard).
WK_TABLE = {1.0: 0.482, 6.31: 1.054, 20.0: 0.636}


# ---------------------------------------------------------------- Wk weighting


@pytest.mark.parametrize(("f", "expected"), WK_TABLE.items())
def test_wk_analog_gain_matches_standard(f: float, expected: float) -> None:
    assert metrics.wk_gain(f) == pytest.approx(expected, rel=0.01)


def test_wk_analog_polynomials_and_asymptotes() -> None:
    b, a = metrics.wk_analog()
    assert a.size - 1 == 8 and b.size - 1 == 5  # 4 second-order denominators
    gains = metrics.wk_gain(np.array([0.01, 1000.0]))
    assert gains.shape == (2,)
    assert np.all(gains < 0.01)  # band limited at both ends
    _, h = signal.freqs(b, a, worN=[2 * np.pi * 6.31])
    assert abs(h[0]) == pytest.approx(metrics.wk_gain(6.31))


@pytest.mark.parametrize(("f", "expected"), WK_TABLE.items())
def test_wk_digital_matches_analog_at_1khz(f: float, expected: float) -> None:
    fs = 1000.0
    _, h = signal.sosfreqz(metrics.wk_sos(fs), worN=[f], fs=fs)
    assert abs(h[0]) == pytest.approx(metrics.wk_gain(f), rel=0.01)
    # and in the time domain: steady-state RMS of a filtered unit sinusoid
    t = np.arange(0.0, 20.0, 1.0 / fs)
    aw = metrics.wk_filter(np.sin(2 * np.pi * f * t), fs)
    steady = aw[t >= 10.0]  # the 0.4 Hz high pass has settled after 10 s
    assert metrics.rms(steady) == pytest.approx(expected / math.sqrt(2.0), rel=0.01)


def test_wk_low_sampling_rate_drops_band_limit_and_rejects_too_low() -> None:
    assert metrics.wk_sos(1000.0).shape == (4, 6)
    assert metrics.wk_sos(200.0).shape == (3, 6)  # no 100 Hz low pass
    _, h = signal.sosfreqz(metrics.wk_sos(200.0), worN=[6.31], fs=200.0)
    assert abs(h[0]) == pytest.approx(1.054, rel=0.01)
    with pytest.raises(ParameterError, match=r"fs must be >= 50 Hz .*got 40"):
        metrics.wk_filter(np.zeros(10), 40.0)
    with pytest.raises(ParameterError, match=r"fs must be a finite number > 0 in Hz, got -1"):
        metrics.wk_sos(-1.0)


def test_weighted_rms_and_vdv_of_sinusoid() -> None:
    fs, f, amp, duration = 1000.0, 6.31, 2.0, 60.0
    t = np.arange(0.0, duration, 1.0 / fs)
    a = amp * np.sin(2 * np.pi * f * t)
    # unweighted: RMS A/sqrt(2), VDV = A (3 T / 8)^(1/4) (mean of sin^4 is 3/8)
    assert metrics.rms(a) == pytest.approx(amp / math.sqrt(2.0), rel=1e-3)
    assert metrics.vdv(a, fs, weighted=False) == pytest.approx(
        amp * (3.0 * duration / 8.0) ** 0.25, rel=1e-3
    )
    # weighted: the same with amplitude |Wk(f)| A (start-up transient is < 1 s of 60 s)
    gain = metrics.wk_gain(f)
    assert metrics.weighted_rms(a, fs) == pytest.approx(gain * amp / math.sqrt(2.0), rel=0.01)
    assert metrics.vdv(a, fs) == pytest.approx(gain * amp * (3.0 * duration / 8.0) ** 0.25,
                                               rel=0.01)


# ---------------------------------------------------------------- cost


def test_cost_of_constant_signal_is_integrand_times_duration() -> None:
    t = np.linspace(0.0, 2.5, 251)
    x0 = np.array([0.01, -0.02, 0.003, 0.0, 0.1, -0.2, 0.5, 0.0])
    u0 = np.array([100.0, -50.0])
    x = np.tile(x0, (t.size, 1))
    u = np.tile(u0, (t.size, 1))
    rng = np.random.default_rng(1)
    m = rng.normal(size=(8, 8))
    q = m @ m.T
    r = np.diag([1e-4, 2e-4])
    expected = (x0 @ q @ x0 + u0 @ r @ u0) * 2.5
    assert metrics.cost(t, x, u, q, r) == pytest.approx(expected, rel=1e-12)
    integrand = metrics.cost_integrand(x, u, q, r)
    assert integrand.shape == (t.size,)
    np.testing.assert_allclose(integrand, x0 @ q @ x0 + u0 @ r @ u0)


def test_cost_of_ramp_matches_hand_integral() -> None:
    # x1 = t on [0, 1], Q = diag(2, 0, ...), no input: J = integral of 2 t^2 = 2/3
    t = np.linspace(0.0, 1.0, 10001)
    x = np.zeros((t.size, 8))
    x[:, 0] = t
    q = np.zeros((8, 8))
    q[0, 0] = 2.0
    j = metrics.cost(t, x, np.zeros((t.size, 2)), q, np.eye(2))
    assert j == pytest.approx(2.0 / 3.0, rel=1e-6)


@pytest.mark.parametrize(
    ("q_shape", "r_shape", "pattern"),
    [
        ((8, 7), (2, 2), r"Q must have shape \(8, 8\), found \(8, 7\)"),
        ((8,), (2, 2), r"Q must have shape \(8, 8\), found \(8,\)"),
        ((8, 8), (3, 3), r"R must have shape \(2, 2\), found \(3, 3\)"),
    ],
)
def test_cost_bad_weight_shapes(q_shape, r_shape, pattern: str) -> None:
    t = np.linspace(0.0, 1.0, 5)
    with pytest.raises(ParameterError, match=pattern):
        metrics.cost(t, np.zeros((5, 8)), np.zeros((5, 2)), np.ones(q_shape), np.ones(r_shape))


def test_cost_bad_signal_shapes() -> None:
    t = np.linspace(0.0, 1.0, 5)
    q, r = np.eye(8), np.eye(2)
    with pytest.raises(ParameterError, match=r"x must have shape \(5, 8\), found \(5, 6\)"):
        metrics.cost(t, np.zeros((5, 6)), np.zeros((5, 2)), q, r)
    with pytest.raises(ParameterError, match=r"u must have shape \(5, 2\), found \(4, 2\)"):
        metrics.cost(t, np.zeros((5, 8)), np.zeros((4, 2)), q, r)
    with pytest.raises(ParameterError, match=r"t must be strictly increasing"):
        metrics.cost(t[::-1], np.zeros((5, 8)), np.zeros((5, 2)), q, r)
    with pytest.raises(ParameterError, match=r"Q must be finite"):
        metrics.cost(t, np.zeros((5, 8)), np.zeros((5, 2)), np.full((8, 8), np.nan), r)


# ---------------------------------------------------------------- basic metrics


def test_rms_peak_columns() -> None:
    y = np.array([[1.0, -3.0], [-1.0, 2.0]])
    np.testing.assert_allclose(metrics.rms(y), [1.0, math.sqrt(6.5)])
    np.testing.assert_allclose(metrics.peak(y), [1.0, 3.0])
    assert isinstance(metrics.peak(y[:, 1]), float)
    with pytest.raises(ParameterError, match="y must not be empty"):
        metrics.rms([])


def test_settling_time_of_decaying_exponential() -> None:
    rate, dt = 2.0, 1e-3
    t = np.arange(0.0, 5.0, dt)
    y = np.exp(-rate * t) * np.cos(0.0 * t)
    expected = math.log(50.0) / rate  # exp(-rate T) = 0.02
    assert metrics.settling_time(t, y) == pytest.approx(expected, abs=dt)
    assert metrics.settling_time(t, -y) == pytest.approx(expected, abs=dt)
    # a 5 % band and an explicit reference
    assert metrics.settling_time(t, y, band=0.05) == pytest.approx(math.log(20.0) / rate,
                                                                   abs=dt)
    assert metrics.settling_time(t, y, reference=0.5) == pytest.approx(
        math.log(100.0) / rate, abs=dt
    )


def test_settling_time_edge_cases() -> None:
    t = np.linspace(0.0, 1.0, 101)
    assert metrics.settling_time(t, np.zeros_like(t)) == 0.0
    assert metrics.settling_time(t, np.ones_like(t)) == math.inf  # offset never decays
    assert metrics.settling_time(t, np.full_like(t, 0.01), reference=1.0) == 0.0  # always in
    assert metrics.settling_time(t, t) == math.inf  # still growing at the end
    # measured from t[0]
    assert metrics.settling_time(t + 10.0, np.exp(-8.0 * t)) == pytest.approx(
        math.log(50.0) / 8.0, abs=0.01
    )
    with pytest.raises(ParameterError, match="band must be a finite number > 0"):
        metrics.settling_time(t, t, band=0.0)


def test_settling_time_absolute_floor() -> None:
    t = np.linspace(0.0, 1.0, 101)
    noise = 1e-16 * np.random.default_rng(0).standard_normal(t.size)
    noise[-1] = 1e-16  # the last sample outside its own relative band
    assert metrics.settling_time(t, noise) == math.inf  # 2 % of rounding noise
    assert metrics.settling_time(t, noise, atol=1e-6) == 0.0  # never leaves the floor
    # a real excursion above the floor is timed as before (the floor is below 2 %)
    y = np.exp(-8.0 * t)
    assert metrics.settling_time(t, y, atol=1e-6) == metrics.settling_time(t, y)
    # a floor above 2 % of the peak sets the threshold: exp(-8 T) = 0.1
    assert metrics.settling_time(t, y, atol=0.1) == pytest.approx(math.log(10.0) / 8.0,
                                                                  abs=0.01)
    for bad in (-1e-6, math.nan, True, "1e-6"):
        with pytest.raises(ParameterError, match="atol must be a finite number >= 0"):
            metrics.settling_time(t, y, atol=bad)


def test_summary_of_a_car_at_rest_settles_at_zero() -> None:
    # rounding-noise motion (|z_c|, |phi| ~ 1e-16) is below SETTLING_ATOL: settled at 0
    n = 1001
    t = np.linspace(0.0, 1.0, n)
    rng = np.random.default_rng(1)
    res = SimpleNamespace(
        t=t, x=1e-16 * rng.standard_normal((n, 8)), u=np.zeros((n, 2)),
        z_c=1e-16 * rng.standard_normal(n), phi=1e-17 * rng.standard_normal(n),
        z_c_acc=np.zeros(n), phi_acc=np.zeros(n), tire_load=np.full((n, 2), 5000.0),
        static_tire_load=np.array([5000.0, 5000.0]),
        wheel_off_ground=np.zeros((n, 2), bool), actuator_power=np.zeros((n, 2)),
    )
    out = metrics.summary(res, np.eye(8), np.eye(2))
    assert out["settling_time_z_c"] == 0.0
    assert out["settling_time_phi"] == 0.0
    assert metrics.SETTLING_ATOL == {"z_c": 1e-6, "phi": 1e-6}


# ---------------------------------------------------------------- summary


def _fake_result(n: int = 4001, dt: float = 1e-3) -> SimpleNamespace:
    """A synthetic 4 s run: decaying bounce and pitch after a bump at 0.5 s."""
    t = np.arange(n) * dt
    after = np.clip(t - 0.5, 0.0, None)
    envelope = np.where(t >= 0.5, np.exp(-3.0 * after), 0.0)
    z_c = 0.05 * envelope * np.sin(2 * np.pi * 1.2 * after)
    phi = 0.01 * envelope * np.sin(2 * np.pi * 1.5 * after)
    z_c_acc = np.gradient(np.gradient(z_c, dt), dt)
    phi_acc = np.gradient(np.gradient(phi, dt), dt)
    x = np.zeros((n, 8))
    x[:, 0], x[:, 1] = 0.5 * z_c, 0.4 * z_c
    x[:, 4], x[:, 5] = np.gradient(z_c, dt), np.gradient(z_c, dt)
    u = np.column_stack((800.0 * envelope, -600.0 * envelope))
    static = np.array([3500.0, 3000.0])
    tire_load = static + np.column_stack((500.0 * envelope, 400.0 * envelope))
    off = np.zeros((n, 2), dtype=bool)
    off[600:650, 0] = True
    power = u * np.column_stack((x[:, 4], x[:, 5]))
    return SimpleNamespace(t=t, dt=dt, x=x, u=u, z_c=z_c, phi=phi, z_c_acc=z_c_acc,
                           phi_acc=phi_acc, tire_load=tire_load, static_tire_load=static,
                           wheel_off_ground=off, actuator_power=power)


def test_summary_keys_finite_and_consistent() -> None:
    res = _fake_result()
    q = np.diag([1e4, 1e4, 1e5, 1e5, 1e2, 1e2, 1.0, 1.0])
    r = np.eye(2) * 1e-5
    out = metrics.summary(res, q, r)
    assert list(out) == list(metrics.METRIC_UNITS)
    assert set(out) == set(metrics.METRIC_DESCRIPTIONS)
    assert all(isinstance(v, float) and math.isfinite(v) for v in out.values())
    json.dumps(out)
    assert out["J"] == pytest.approx(metrics.cost(res.t, res.x, res.u, q, r))
    assert out["peak_z_c"] == pytest.approx(np.max(np.abs(res.z_c)))
    assert out["peak_travel_front"] == pytest.approx(np.max(np.abs(res.x[:, 0])))
    assert out["time_off_ground_front"] == pytest.approx(0.05)
    assert out["time_off_ground_rear"] == 0.0
    assert out["peak_u_front"] == pytest.approx(800.0)
    assert out["rms_dtl_front"] == pytest.approx(metrics.rms(500.0 / 3500.0 *
                                                             (res.tire_load[:, 0] - 3500.0)
                                                             / 500.0))
    assert out["energy_front"] == pytest.approx(
        np.trapezoid(np.abs(res.actuator_power[:, 0]), res.t)
    )
    assert out["mean_power"] == pytest.approx((out["energy_front"] + out["energy_rear"]) / 4.0)
    assert out["iso2631_awk"] == pytest.approx(metrics.weighted_rms(res.z_c_acc, 1000.0))
    assert 0.5 < out["settling_time_z_c"] < 4.0
    assert 0.5 < out["settling_time_phi"] < 4.0


def test_summary_bad_inputs() -> None:
    res = _fake_result(n=200)
    q, r = np.eye(8), np.eye(2)
    with pytest.raises(ParameterError, match=r"Q must have shape \(8, 8\), found \(8, 7\)"):
        metrics.summary(res, np.eye(8)[:, :7], r)
    res.phi = res.phi[:-1]
    with pytest.raises(ParameterError, match=r"result\.phi must have shape \(200,\), found"):
        metrics.summary(res, q, r)
    del res.phi
    with pytest.raises(ParameterError, match="result must have attribute 'phi'"):
        metrics.summary(res, q, r)
    res = _fake_result(n=200)
    res.t = res.t.copy()
    res.t[100:] += 1e-4
    with pytest.raises(ParameterError, match=r"result\.t must be uniformly sampled"):
        metrics.summary(res, q, r)
    res = _fake_result(n=200)
    res.static_tire_load = np.array([0.0, 1.0])
    with pytest.raises(ParameterError, match="static_tire_load must be > 0 N"):
        metrics.summary(res, q, r)
