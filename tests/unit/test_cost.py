"""Tests of halfcar_mj.cost: Bryson weights, the cost vector, J and the state weight."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from halfcar_mj import cost, metrics
from halfcar_mj.controllers import lqr
from halfcar_mj.errors import ParameterError


def test_pitch_defaults_are_todays_lqr_weights() -> None:
    W, R = cost.bryson_weights(2)
    Q0, R0 = lqr.bryson_weights()
    assert np.array_equal(W, Q0) and np.array_equal(R, R0)
    # and so with explicit Table 1 bounds (4 n_c numbers) and per-corner forces
    x_max = (0.04, 0.06, 0.02, 0.01, 0.2, 0.1, 1.0, 2.0)
    W, R = cost.bryson_weights(2, x_max, (2000.0, 2500.0))
    Q0, R0 = lqr.bryson_weights(x_max, (2000.0, 2500.0))
    assert np.array_equal(W, Q0) and np.array_equal(R, R0)
    assert cost.DEFAULT_X_MAX == (0.05, 0.01, 0.1, 1.0) and cost.DEFAULT_U_MAX == 3000.0
    assert cost.COST_BLOCKS == ("travel", "tire_deflection", "corner_velocity",
                                "wheel_velocity")


@pytest.mark.parametrize("n_c", [1, 2, 4])
def test_bryson_weights_per_block(n_c: int) -> None:
    W, R = cost.bryson_weights(n_c, (1.0, 2.0, 4.0, 5.0), 10.0)
    expected = np.repeat([1.0, 0.25, 1.0 / 16.0, 1.0 / 25.0], n_c)
    np.testing.assert_array_equal(np.diag(W), expected)
    assert np.count_nonzero(W - np.diag(np.diag(W))) == 0
    np.testing.assert_array_equal(R, np.eye(n_c) / 100.0)


def test_bryson_weights_bad_input() -> None:
    with pytest.raises(ParameterError, match=r"x_max must be 4 or 16 numbers \(m, m, m/s, m/s "
                                             r"per block\) for 4 corners, got 8"):
        cost.bryson_weights(4, [0.1] * 8)
    with pytest.raises(ParameterError, match=r"x_max\[1\] must be > 0"):
        cost.bryson_weights(1, (0.1, 0.0, 1.0, 1.0))
    with pytest.raises(ParameterError, match=r"u_max must be 2 numbers, got 3"):
        cost.bryson_weights(2, u_max=[1.0, 2.0, 3.0])
    with pytest.raises(ParameterError, match=r"u_max\[0\] must be > 0 N, got -1.0"):
        cost.bryson_weights(2, u_max=-1.0)
    with pytest.raises(ParameterError, match="n_corners must be an integer >= 1, got 0"):
        cost.bryson_weights(0)
    with pytest.raises(ParameterError, match="n_corners must be an integer, got True"):
        cost.bryson_weights(True)


def test_state_weights() -> None:
    W, _ = cost.bryson_weights(2)
    np.testing.assert_array_equal(cost.state_weights(np.eye(8), W), W)
    rng = np.random.default_rng(3)
    c = rng.normal(size=(16, 14))
    W4, _ = cost.bryson_weights(4)
    q = cost.state_weights(c, W4)
    x = rng.normal(size=14)
    assert x @ q @ x == pytest.approx((c @ x) @ W4 @ (c @ x), rel=1e-12)
    np.testing.assert_array_equal(q, q.T)
    with pytest.raises(ParameterError, match=r"W must have shape \(16, 16\), found \(8, 8\)"):
        cost.state_weights(c, W)
    with pytest.raises(ParameterError, match=r"C_e must be a 2-D array"):
        cost.state_weights(np.ones(3), W)


def test_cost_vector_from_fields_and_from_a_pitch_state() -> None:
    n = 5
    blocks = {name: np.full((n, 4), float(k)) for k, name in enumerate(cost.COST_BLOCKS)}
    e = cost.cost_vector(SimpleNamespace(**blocks))
    assert e.shape == (n, 16)
    np.testing.assert_array_equal(e[0], np.repeat([0.0, 1.0, 2.0, 3.0], 4))
    x = np.arange(40.0).reshape(n, 8)
    np.testing.assert_array_equal(cost.cost_vector(SimpleNamespace(x=x)), x)
    with pytest.raises(ParameterError, match=r"result\.x of a result without 'travel' must be"):
        cost.cost_vector(SimpleNamespace(x=np.zeros((n, 4))))
    blocks["wheel_velocity"] = np.zeros((n, 3))
    with pytest.raises(ParameterError, match=r"result\.wheel_velocity must have shape \(5, 4\) "
                                             r"like result\.travel, found \(5, 3\)"):
        cost.cost_vector(SimpleNamespace(**blocks))
    del blocks["wheel_velocity"]
    with pytest.raises(ParameterError, match="result must have attribute 'wheel_velocity'"):
        cost.cost_vector(SimpleNamespace(**blocks))


# ---------------------------------------------------------------- J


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
    assert cost.cost(t, x, u, q, r) == pytest.approx(expected, rel=1e-12)
    assert metrics.cost is cost.cost and metrics.cost_integrand is cost.cost_integrand
    integrand = cost.cost_integrand(x, u, q, r)
    assert integrand.shape == (t.size,)
    np.testing.assert_allclose(integrand, x0 @ q @ x0 + u0 @ r @ u0)


def test_cost_of_ramp_matches_hand_integral() -> None:
    # e1 = t on [0, 1], W = diag(2, 0, 0, 0) (a quarter car), no input: J = 2/3
    t = np.linspace(0.0, 1.0, 10001)
    e = np.zeros((t.size, 4))
    e[:, 0] = t
    w = np.zeros((4, 4))
    w[0, 0] = 2.0
    j = cost.cost(t, e, np.zeros((t.size, 1)), w, np.eye(1))
    assert j == pytest.approx(2.0 / 3.0, rel=1e-6)


@pytest.mark.parametrize(
    ("w_shape", "r_shape", "pattern"),
    [
        ((8, 7), (2, 2), r"W must have shape \(8, 8\), found \(8, 7\)"),
        ((8,), (2, 2), r"W must have shape \(8, 8\), found \(8,\)"),
        ((8, 8), (3, 3), r"R must have shape \(2, 2\), found \(3, 3\)"),
    ],
)
def test_cost_bad_weight_shapes(w_shape, r_shape, pattern: str) -> None:
    t = np.linspace(0.0, 1.0, 5)
    with pytest.raises(ParameterError, match=pattern):
        cost.cost(t, np.zeros((5, 8)), np.zeros((5, 2)), np.ones(w_shape), np.ones(r_shape))


def test_cost_bad_signal_shapes() -> None:
    t = np.linspace(0.0, 1.0, 5)
    w, r = np.eye(8), np.eye(2)
    with pytest.raises(ParameterError, match=r"W must have shape \(6, 6\), found \(8, 8\)"):
        cost.cost(t, np.zeros((5, 6)), np.zeros((5, 2)), w, r)
    with pytest.raises(ParameterError, match=r"e must have shape \(5, k\) in m, m/s, found "
                                             r"\(4, 8\)"):
        cost.cost(t, np.zeros((4, 8)), np.zeros((5, 2)), w, r)
    with pytest.raises(ParameterError, match=r"u must have shape \(5, k\) in N, found \(4, 2\)"):
        cost.cost(t, np.zeros((5, 8)), np.zeros((4, 2)), w, r)
    with pytest.raises(ParameterError, match=r"t must be strictly increasing"):
        cost.cost(t[::-1], np.zeros((5, 8)), np.zeros((5, 2)), w, r)
    with pytest.raises(ParameterError, match=r"W must be finite"):
        cost.cost(t, np.zeros((5, 8)), np.zeros((5, 2)), np.full((8, 8), np.nan), r)
    with pytest.raises(ParameterError, match=r"e must be finite"):
        cost.cost(t, np.full((5, 8), np.inf), np.zeros((5, 2)), w, r)
