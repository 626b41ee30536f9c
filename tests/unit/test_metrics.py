"""Tests of halfcar_mj.metrics: LQ cost, ISO 2631-1 weighting, basic metrics, summary."""

from __future__ import annotations

import inspect
import json
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from scipy import signal

from halfcar_mj import cost, metrics
from halfcar_mj.errors import ParameterError

# ISO 2631-1 Table 3 values of Wk (x 1/1000 in the standard).
WK_TABLE = {1.0: 0.482, 6.31: 1.054, 20.0: 0.636}


# ---------------------------------------------------------------- Wk weighting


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
    with pytest.raises(ParameterError, match=r"fs must be > 0 Hz, got -1"):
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
    with pytest.raises(ParameterError, match="band must be > 0 fraction of the reference, got 0.0"):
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
        with pytest.raises(ParameterError,
                           match=r"atol must be (a finite number )?>= 0 in the unit of y, got"):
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
    assert metrics.SETTLING_ATOL == {"z_c": 1e-6, "phi": 1e-6, "roll": 1e-6}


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
    with pytest.raises(ParameterError, match=r"W must have shape \(8, 8\), found \(8, 7\)"):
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


# ---------------------------------------------------------------- stored pitch record

RECORD = Path(__file__).parent / "data" / "metrics_pitch_record.json"
#: The summary keys of the pitch car before the vehicle family, in their order.
PITCH_KEYS_BEFORE = (
    "J", "peak_z_c", "rms_z_c", "peak_phi", "rms_phi", "rms_z_c_acc", "rms_phi_acc",
    "iso2631_awk", "iso2631_vdv", "peak_travel_front", "peak_travel_rear", "rms_dtl_front",
    "rms_dtl_rear", "time_off_ground_front", "time_off_ground_rear", "peak_u_front",
    "peak_u_rear", "rms_u_front", "rms_u_rear", "energy_front", "energy_rear", "mean_power",
    "settling_time_z_c", "settling_time_phi",
)


def test_pitch_summary_equals_stored_record() -> None:
    # the numbers metrics.summary gave on main c8fc536 for the same synthetic record
    stored = json.loads(RECORD.read_text())["summary"]
    assert tuple(stored) == PITCH_KEYS_BEFORE
    Q, R = cost.bryson_weights(2)
    out = metrics.summary(_fake_result(), Q, R)
    for key, value in stored.items():
        assert out[key] == pytest.approx(value, rel=1e-12, abs=0.0), key
    # today's keys keep their relative order; the new ones are the We pitch and a_v values
    assert [k for k in out if k in stored] == list(PITCH_KEYS_BEFORE)
    assert set(out) - set(stored) == {"iso2631_awe_pitch", "iso2631_av"}
    assert list(out) == list(metrics.METRIC_UNITS)


def test_pitch_summary_reads_the_new_fields_like_the_state() -> None:
    # the generic SimResult (layout + travel ... fields) gives the same numbers as x
    old = _fake_result()
    new = _generic(old, ("front", "rear"), ("z", "pitch"), distinct=False)
    Q, R = cost.bryson_weights(2)
    assert metrics.summary(new, Q, R) == metrics.summary(old, Q, R)


# ---------------------------------------------------------------- registry


def _layout(corners, body_dofs, corner_x=None, corner_y=None) -> SimpleNamespace:
    return SimpleNamespace(corners=tuple(corners), body_dofs=tuple(body_dofs),
                           corner_x=corner_x, corner_y=corner_y)


def test_registry_keys_per_vehicle() -> None:
    quarter = metrics.metric_units(_layout(("",), ("z",)))
    assert "peak_travel" in quarter and "rms_dtl" in quarter and "energy" in quarter
    assert not any(k.endswith("_") for k in quarter)
    assert not any("phi" in k or "roll" in k or "pitch" in k for k in quarter)
    roll = metrics.metric_units(_layout(("left", "right"), ("z", "roll")))
    for key in ("peak_travel_left", "rms_dtl_right", "peak_roll", "rms_roll", "rms_roll_rate",
                "rms_roll_acc", "iso2631_awe_roll", "settling_time_roll"):
        assert key in roll
    assert roll["rms_roll_rate"] == "rad/s" and roll["iso2631_awe_roll"] == "rad/s^2"
    assert "peak_phi" not in roll and "iso2631_awe_pitch" not in roll
    full_layout = _layout(("front_left", "front_right", "rear_left", "rear_right"),
                          ("z", "pitch", "roll"))
    full = metrics.metric_units(full_layout)
    assert "rms_u_rear_right" in full and "peak_phi" in full and "peak_roll" in full
    assert sum(k.startswith("peak_travel_") for k in full) == 4
    desc = metrics.metric_descriptions(full_layout)
    assert desc["peak_travel_rear_left"] == "peak |rear left suspension deflection|"
    pitch = metrics.metric_units(_layout(("front", "rear"), ("z", "pitch")))
    assert pitch == metrics.METRIC_UNITS
    assert set(metrics.METRIC_DESCRIPTIONS) == set(metrics.METRIC_UNITS)
    specs = metrics.metric_specs(("front", "rear"), True, False)
    assert [m.name for m in specs] == list(metrics.METRIC_UNITS)
    assert all(isinstance(m, metrics.Metric) and m.unit and m.description for m in specs)


def test_registry_bad_input() -> None:
    with pytest.raises(ParameterError, match="corners must be a non-empty sequence"):
        metrics.metric_specs("front", True, False)
    with pytest.raises(ParameterError, match="corners must be a non-empty sequence"):
        metrics.metric_specs(("a", "a"), True, False)
    with pytest.raises(ParameterError, match=r"corners may be unnamed \(''\) only"):
        metrics.metric_specs(("", "rear"), True, False)
    with pytest.raises(ParameterError, match="has_pitch must be true or false"):
        metrics.metric_specs(("front", "rear"), "yes", False)
    with pytest.raises(ParameterError, match="layout must have 'corners' and 'body_dofs'"):
        metrics.metrics_for(42)


def test_docstring_table_is_the_registry() -> None:
    assert inspect.isfunction(metrics.summary)  # the function, not its module
    doc = metrics.summary.__doc__
    assert metrics.metric_table() in doc.replace("\n" + " " * 8, "\n")
    rows = [line.split()[0] for line in metrics.metric_table().splitlines()[3:-1]]
    families = {k if not k.endswith("_<corner>") else k[: -len("_<corner>")] for k in rows}
    every = set()
    for layout in (_layout(("",), ("z",)), _layout(("front", "rear"), ("z", "pitch")),
                   _layout(("left", "right"), ("z", "roll")),
                   _layout(("front_left", "front_right", "rear_left", "rear_right"),
                           ("z", "pitch", "roll"))):
        for m in metrics.metrics_for(layout):
            corner = next((c for c in layout.corners if c and m.name.endswith("_" + c)), "")
            every.add(m.name[: -len(corner) - 1] if corner else m.name)
    assert families == every


# ---------------------------------------------------------------- summary, every vehicle


def _generic(old: SimpleNamespace, corners, body_dofs, distinct: bool = True,
             **extra) -> SimpleNamespace:
    """A generic (vehicle-family) result holding the pitch record's columns.

    Column i repeats the record's column i mod 2, scaled by 1 + 0.1 i if ``distinct``.
    """
    n_c = len(corners)
    scale = 0.1 if distinct else 0.0

    def cols(a):
        return np.column_stack([a[:, i % a.shape[1]] * (1 + scale * i) for i in range(n_c)])

    x = old.x
    return SimpleNamespace(
        t=old.t, layout=_layout(corners, body_dofs, **extra),
        travel=cols(x[:, 0:2]), tire_deflection=cols(x[:, 2:4]),
        corner_velocity=cols(x[:, 4:6]), wheel_velocity=cols(x[:, 6:8]),
        u=cols(old.u), u_cmd=cols(old.u), z_c=old.z_c, z_c_acc=old.z_c_acc,
        phi=old.phi if "pitch" in body_dofs else None,
        phi_acc=old.phi_acc if "pitch" in body_dofs else None,
        roll=None, roll_acc=None, tire_load=np.column_stack(
            [old.tire_load[:, i % 2] for i in range(n_c)]),
        static_tire_load=np.array([old.static_tire_load[i % 2] for i in range(n_c)]),
        wheel_off_ground=np.column_stack([old.wheel_off_ground[:, i % 2]
                                          for i in range(n_c)]),
        actuator_power=cols(old.actuator_power))


def _with_roll(res: SimpleNamespace, rate_amp: float = 0.02) -> SimpleNamespace:
    """Give a result a roll motion whose rate shows in the corner velocities."""
    t = res.t
    w = 2 * np.pi * 1.1
    res.roll = rate_amp / w * np.sin(w * t) * np.exp(-3.0 * t)
    res.roll_acc = np.gradient(np.gradient(res.roll, t), t)
    rate = np.gradient(res.roll, t)
    res.true_roll_rate = rate
    x, y = np.asarray(res.layout.corner_x), np.asarray(res.layout.corner_y)
    base = res.corner_velocity[:, :1]
    res.corner_velocity = base + rate[:, None] * y[None, :] - 0.0 * x[None, :]
    return res


def _check_common(out: dict, res: SimpleNamespace, W, R) -> None:
    corners = res.layout.corners
    assert list(out) == list(metrics.metric_units(res.layout))
    assert all(isinstance(v, float) and math.isfinite(v) for v in out.values())
    e = np.hstack([res.travel, res.tire_deflection, res.corner_velocity, res.wheel_velocity])
    assert out["J"] == pytest.approx(metrics.cost(res.t, e, res.u, W, R), rel=1e-12)
    for i, c in enumerate(corners):
        key = metrics.corner_key
        assert out[key("peak_travel", c)] == pytest.approx(np.max(np.abs(res.travel[:, i])))
        assert out[key("peak_u", c)] == pytest.approx(np.max(np.abs(res.u[:, i])))
        dtl = res.tire_load[:, i] / res.static_tire_load[i] - 1.0
        assert out[key("rms_dtl", c)] == pytest.approx(np.sqrt(np.mean(dtl**2)))
        assert out[key("energy", c)] == pytest.approx(
            np.trapezoid(np.abs(res.actuator_power[:, i]), res.t))
    total = sum(out[metrics.corner_key("energy", c)] for c in corners)
    assert out["mean_power"] == pytest.approx(total / (res.t[-1] - res.t[0]))


def test_summary_quarter_car() -> None:
    res = _generic(_fake_result(), ("",), ("z",))
    W, R = cost.bryson_weights(1)
    out = metrics.summary(res, W, R)
    _check_common(out, res, W, R)
    assert "peak_travel" in out and "time_off_ground" in out
    assert out["time_off_ground"] == pytest.approx(0.05)
    assert out["iso2631_av"] == pytest.approx(out["iso2631_awk"], rel=1e-15)


def test_summary_roll_car() -> None:
    res = _generic(_fake_result(), ("left", "right"), ("z", "roll"),
                   corner_x=(0.0, 0.0), corner_y=(0.75, -0.75))
    res = _with_roll(res)
    W, R = cost.bryson_weights(2)
    out = metrics.summary(res, W, R)
    _check_common(out, res, W, R)
    assert out["peak_roll"] == pytest.approx(np.max(np.abs(res.roll)))
    assert out["rms_roll_acc"] == pytest.approx(np.sqrt(np.mean(res.roll_acc**2)))
    # the roll rate solved from the corner velocities is the one put into them
    assert out["rms_roll_rate"] == pytest.approx(
        np.sqrt(np.mean(res.true_roll_rate**2)), rel=1e-9)
    awe = metrics.iso2631_awe_roll(res.roll_acc, 1000.0)
    assert out["iso2631_awe_roll"] == pytest.approx(awe)
    assert out["iso2631_av"] == pytest.approx(
        math.hypot(out["iso2631_awk"], 0.63 * awe), rel=1e-12)
    assert 0.0 < out["settling_time_roll"] < 4.0
    # a roll_rate attribute is used as given
    res.roll_rate = 2.0 * res.true_roll_rate
    assert metrics.summary(res, W, R)["rms_roll_rate"] == pytest.approx(
        2.0 * out["rms_roll_rate"], rel=1e-9)


def test_summary_full_car() -> None:
    corners = ("front_left", "front_right", "rear_left", "rear_right")
    res = _generic(_fake_result(), corners, ("z", "pitch", "roll"),
                   corner_x=(1.2, 1.2, -1.5, -1.5), corner_y=(0.8, -0.8, 0.8, -0.8))
    res = _with_roll(res)
    W, R = cost.bryson_weights(4)
    out = metrics.summary(res, W, R)
    _check_common(out, res, W, R)
    assert out["rms_roll_rate"] == pytest.approx(
        np.sqrt(np.mean(res.true_roll_rate**2)), rel=1e-9)
    assert out["iso2631_av"] == pytest.approx(math.sqrt(
        out["iso2631_awk"] ** 2 + (0.4 * out["iso2631_awe_pitch"]) ** 2
        + (0.63 * out["iso2631_awe_roll"]) ** 2), rel=1e-12)
    assert out["peak_phi"] == pytest.approx(np.max(np.abs(res.phi)))
    assert out["time_off_ground_front_left"] == pytest.approx(0.05)
    assert out["time_off_ground_front_right"] == 0.0


def test_summary_without_layout_infers_corners_from_shapes() -> None:
    res = _generic(_fake_result(), ("left", "right"), ("z", "roll"),
                   corner_x=(0.0, 0.0), corner_y=(0.75, -0.75))
    res = _with_roll(res)
    res.roll_rate = res.true_roll_rate
    with_layout = metrics.summary(res, *cost.bryson_weights(2))
    del res.layout
    assert metrics.summary(res, *cost.bryson_weights(2)) == with_layout
    res.phi, res.phi_acc = res.roll, res.roll_acc
    with pytest.raises(ParameterError, match="exactly one of result.phi and result.roll"):
        metrics.summary(res, *cost.bryson_weights(2))


def test_summary_generic_bad_inputs() -> None:
    res = _generic(_fake_result(n=300), ("left", "right"), ("z", "roll"),
                   corner_x=(0.0, 0.0), corner_y=(0.75, -0.75))
    W, R = cost.bryson_weights(2)
    with pytest.raises(ParameterError, match=r"result\.roll must be an array for a vehicle "
                                             r"with body_dofs \('z', 'roll'\), got None"):
        metrics.summary(res, W, R)
    res = _with_roll(res)
    res.layout = _layout(("left", "right"), ("z", "roll"), (0.0, 0.0), (0.75, 0.75))
    with pytest.raises(ParameterError, match="corner positions do not determine the roll"):
        metrics.summary(res, W, R)
    res.layout = _layout(("left", "right"), ("z", "roll"))
    with pytest.raises(ParameterError, match="corner_x and corner_y"):
        metrics.summary(res, W, R)
    res = _generic(_fake_result(n=300), ("",), ("z",))
    with pytest.raises(ParameterError, match=r"W must have shape \(4, 4\), found \(8, 8\)"):
        metrics.summary(res, np.eye(8), np.eye(1))
    res.travel = res.travel[:, :0]
    with pytest.raises(ParameterError, match=r"result\.travel must have shape \(N, k\)"):
        metrics.summary(res, np.eye(4), np.eye(1))
    res = _generic(_fake_result(n=300), ("",), ("z",))
    del res.roll
    with pytest.raises(ParameterError, match="result must have attribute 'roll'"):
        metrics.summary(res, np.eye(4), np.eye(1))


def test_summary_settling_is_what_the_record_shows() -> None:
    # a bounce still decaying at the end of the record: inf, not an extrapolation
    res = _generic(_fake_result(n=1001), ("",), ("z",))  # 1 s, the bump at 0.5 s
    out = metrics.summary(res, *cost.bryson_weights(1))
    assert out["settling_time_z_c"] == math.inf
    json.dumps(out)  # Infinity


# ---------------------------------------------------------------- We and a_v


def test_we_digital_matches_analog_and_sinusoid() -> None:
    fs = 1000.0
    for f in (0.5, 1.0, 2.0, 8.0):
        _, h = signal.sosfreqz(metrics.we_sos(fs), worN=[f], fs=fs)
        assert abs(h[0]) == pytest.approx(metrics.we_gain(f), rel=2e-3)
    t = np.arange(0.0, 30.0, 1.0 / fs)
    a = 3.0 * np.sin(2 * np.pi * 1.0 * t)
    steady = metrics.we_filter(a, fs)[t >= 10.0]
    assert metrics.rms(steady) == pytest.approx(3.0 * metrics.we_gain(1.0) / math.sqrt(2),
                                                rel=5e-3)
    assert metrics.iso2631_awe_pitch(a, fs) == metrics.iso2631_awe_roll(a, fs)
    assert metrics.we_sos(200.0).shape == (2, 6)  # no 100 Hz low pass
    with pytest.raises(ParameterError, match=r"fs must be >= 4 Hz for the ISO 2631-1 We"):
        metrics.we_filter(a, 3.0)


def test_point_vibration_total() -> None:
    assert metrics.point_vibration_total(0.3) == 0.3
    assert metrics.point_vibration_total(0.3, 1.0) == pytest.approx(math.hypot(0.3, 0.4))
    assert metrics.point_vibration_total(0.3, None, 1.0) == pytest.approx(math.hypot(0.3, 0.63))
    assert metrics.ROTATIONAL_AXIS_FACTORS == {"roll": 0.63, "pitch": 0.40, "yaw": 0.20}
    with pytest.raises(ParameterError, match=r"awe_roll must be >= 0 rad/s\^2, got -1.0"):
        metrics.point_vibration_total(0.3, None, -1.0)


@pytest.mark.parametrize("module", ["halfcar_mj.metrics.basic", "halfcar_mj.metrics.iso2631",
                                    "halfcar_mj.metrics.registry", "halfcar_mj.metrics.summarize",
                                    "halfcar_mj.cost"])
def test_submodule_parameters_documented(module: str) -> None:
    from tests.unit.test_docs import _undocumented

    assert _undocumented(module) == []


# ---------------------------------------------------------------- cached designs


@pytest.mark.parametrize(("sos_of", "name"), [(metrics.wk_sos, "Wk"), (metrics.we_sos, "We")])
def test_designs_are_cached_by_sampling_rate(sos_of, name: str) -> None:
    from halfcar_mj.metrics import iso2631

    cached = iso2631._sos(name, 1000.0)
    assert iso2631._sos(name, 1000.0) is cached  # the same design, not a new one
    assert not cached.flags.writeable  # shared: callers cannot change it
    with pytest.raises(ValueError, match="read-only"):
        cached[0, 0] = 1.0
    public = sos_of(1000.0)  # the public function hands out a writable copy
    assert public.flags.writeable and public is not cached
    np.testing.assert_array_equal(public, cached)
    signal.sosfilt(public, np.ones(4))  # usable with scipy directly
    # equal to a fresh design (the uncached function) bit for bit
    fresh = iso2631._design.__wrapped__(name, 1000.0)
    assert fresh is not cached
    np.testing.assert_array_equal(cached, fresh)
    # another timestep gives another design, and its own gain at 1 Hz
    other = iso2631._sos(name, 500.0)
    assert other is not cached and not np.array_equal(other, cached)
    np.testing.assert_array_equal(other, iso2631._design.__wrapped__(name, 500.0))
    _, h = signal.sosfreqz(other, worN=[1.0], fs=500.0)
    gain = metrics.wk_gain(1.0) if name == "Wk" else metrics.we_gain(1.0)
    assert abs(h[0]) == pytest.approx(gain, rel=5e-3)
    # a bad rate is refused before the cache is reached
    with pytest.raises(ParameterError, match=r"fs must be > 0 Hz, got 0"):
        sos_of(0.0)


def test_filtering_with_a_cached_design_equals_a_fresh_design() -> None:
    from halfcar_mj.metrics import iso2631

    a = np.random.default_rng(3).normal(size=3000)
    for fs in (1000.0, 400.0):
        ref = signal.sosfilt(np.array(iso2631._design.__wrapped__("Wk", fs)), a)
        np.testing.assert_array_equal(metrics.wk_filter(a, fs), ref)
        np.testing.assert_array_equal(metrics.wk_filter(a, fs), ref)  # second call: cached


@pytest.mark.slow
def test_metrics_do_not_import_scipy_signal_until_used() -> None:
    # Bypass the package's __init__ (its other modules import python-control, which
    # loads scipy.signal itself): the metrics alone must not load it before a filter.
    import subprocess
    import sys

    pkg = Path(metrics.__file__).parents[1]
    code = (
        "import sys, types\n"
        f"pkg = types.ModuleType('halfcar_mj'); pkg.__path__ = [{str(pkg)!r}]\n"
        "sys.modules['halfcar_mj'] = pkg\n"
        "import numpy as np, halfcar_mj.metrics as m\n"
        "assert 'scipy.signal' not in sys.modules, 'import'\n"
        "m.weighted_rms(np.ones(100), 1000.0)\n"
        "assert 'scipy.signal' in sys.modules, 'use'\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
