"""Groundhook and hybrid damping: sign convention, blend, and the loop."""

import numpy as np
import pytest

from halfcar_mj import ParameterError, VehicleParams
from halfcar_mj.analytic import matrices
from halfcar_mj.controllers.base import state_to_obs
from halfcar_mj.controllers.groundhook import Groundhook, Hybrid, corner_signals
from halfcar_mj.simulate import simulate


def test_groundhook_pushes_the_wheel_against_its_velocity():
    x = np.zeros(8)
    x[6], x[7] = 0.3, -0.2  # wheels moving up (front) and down (rear)
    u = Groundhook(c_gnd=1000.0)(state_to_obs() @ x)
    # +u pushes the wheel down: a wheel moving up gets pushed down.
    np.testing.assert_allclose(u, [300.0, -200.0])


def test_hybrid_blends_skyhook_and_groundhook():
    rng = np.random.default_rng(0)
    x = rng.normal(size=8)
    obs = state_to_obs() @ x
    h = Hybrid(c_sky=2000.0, c_gnd=800.0, alpha=0.3)
    expected = 0.3 * (-2000.0 * x[4:6]) + 0.7 * (800.0 * x[6:8])
    np.testing.assert_allclose(h(obs), expected, rtol=1e-12)
    np.testing.assert_allclose(Hybrid(c_sky=2000.0, alpha=1.0)(obs), -2000.0 * x[4:6])


def test_groundhook_damps_the_wheel_hop_mode():
    """Closed-loop wheel-hop modes are more damped than passive (fails on a wrong sign)."""
    p = VehicleParams()
    A, B, _ = matrices(p)
    K = Groundhook(p, c_gnd=1500.0).obs_gain @ state_to_obs(p)

    def hop_damping(Acl):
        ev = np.linalg.eigvals(Acl)
        hop = ev[np.abs(ev) > 20.0]  # wheel hop, |s| ~ 33 rad/s (body modes ~ 5)
        return np.min(-hop.real / np.abs(hop))

    assert hop_damping(A - B @ K) > hop_damping(A) + 0.05


def test_corner_signals_of_the_pitch_car():
    sig = corner_signals(VehicleParams())
    x = np.arange(1.0, 9.0)
    obs = state_to_obs() @ x
    np.testing.assert_allclose(sig.travel_rate @ obs, x[4:6] - x[6:8], rtol=1e-15)
    assert sig.n_corners == 2 and sig.size == obs.size


def test_hybrid_runs_in_mujoco():
    res = simulate("hybrid", "pothole", duration=2.0)
    G = np.asarray(Hybrid().obs_gain) @ state_to_obs()
    unsat = np.all(np.abs(res.u_cmd) < 2999.0, axis=1)
    np.testing.assert_allclose(res.u_cmd[unsat], -res.x[unsat] @ G.T, atol=1e-8)


@pytest.mark.parametrize(("kwargs", "needle"), [
    ({"c_gnd": -1.0}, "c_gnd must be >= 0"),
    ({"alpha": 1.5}, "alpha must be <= 1"),
    ({"c_sky": float("nan")}, "c_sky must be a finite number"),
])
def test_bad_options(kwargs, needle):
    with pytest.raises(ParameterError, match=needle):
        Hybrid(**kwargs)
