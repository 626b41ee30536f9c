"""H-infinity on the pitch car: verified gamma, measurement map, stability in MuJoCo."""

import control
import mujoco
import numpy as np
import pytest
import scipy.linalg

from halfcar_mj import ParameterError, VehicleParams
from halfcar_mj import road as roads
from halfcar_mj.analytic import matrices
from halfcar_mj.controllers import make
from halfcar_mj.controllers.hinf import HInf, mixed_sensitivity, sampled_loop_radius, vehicle_plant
from halfcar_mj.model import HalfCar, build_model
from halfcar_mj.simulate import simulate


@pytest.fixture(scope="module")
def hinf():
    return HInf(VehicleParams(), beta=0.5, max_seconds=30.0)


def test_gamma_is_python_controls_linfnorm_of_the_closed_loop(hinf):
    d = hinf.design
    cl = d.P.lft(d.K_scaled, 2, 4)
    assert np.linalg.eigvals(cl.A).real.max() < 0.0
    assert hinf.settings()["gamma"] == pytest.approx(float(control.linfnorm(cl)[0]), rel=1e-9)
    assert d.gamma <= d.gamma_bound
    s = hinf.settings()
    assert s["order"] == 16 and s["loop_order"] == 18 and s["beta"] == 0.5


def test_measurement_map_is_the_mujoco_acceleration(hinf):
    """y = Cm x + Dm u: travel is x1, x2; Euler's velocity update gives the acceleration."""
    res = simulate(hinf, "pothole", duration=2.5)
    k = np.arange(len(res.t) - 1)
    acc = (res.x[k + 1, 4:6] - res.x[k, 4:6]) / res.dt
    y = res.x[k] @ hinf.Cm.T + res.u[k] @ hinf.Dm.T
    np.testing.assert_array_equal(y[:, :2], res.x[k, :2])
    # Small-angle model against MuJoCo's hinge: agreement to ~2e-4 of the peak.
    err = np.abs(y[:, 2:] - acc).max() / np.abs(acc).max()
    assert err < 1e-3
    # Without the force term the map would be off by far more.
    assert np.abs(res.x[k] @ hinf.Cm[2:].T - acc).max() / np.abs(acc).max() > 100 * err


def test_closed_loop_is_stable_in_mujoco(hinf):
    p = VehicleParams()
    m = build_model(p)
    car = HalfCar(m, p)
    Am, Bm = np.zeros((8, 8)), np.zeros((8, 2))
    mujoco.mjd_transitionFD(m, car.data, 1e-6, True, Am, Bm, None, None)
    T = scipy.linalg.block_diag(car.P, car.V)
    rho = sampled_loop_radius(hinf, None, None, Ad=T @ Am @ np.linalg.inv(T), Bd=T @ Bm)
    assert rho < 1.0
    assert rho == pytest.approx(hinf.loop_radius, abs=1e-6)
    # And a run: the bump is absorbed and the car returns to rest.
    res = simulate(hinf, "seed")
    assert np.abs(res.x[-200:]).max() < 1e-3
    assert np.abs(res.u).max() < 2999.0  # unsaturated: the measurement map holds


def test_factory_and_other_rates():
    c = make("hinf", VehicleParams(), beta=0.9, control_dt=0.002)
    assert c.settings()["control_dt"] == 0.002
    res = simulate(c, "pothole", duration=3.0, control_dt=0.002)
    assert np.abs(res.x[-100:]).max() < 5e-3
    assert np.all(res.u_cmd[1::2] == res.u_cmd[0::2][: len(res.u_cmd[1::2])])


def test_bad_problems_are_refused():
    plant, n, _, _ = vehicle_plant(VehicleParams())
    with pytest.raises(ParameterError, match="beta must be < 1"):
        mixed_sensitivity(plant, 1.0, n_road=n, n_travel=n)
    with pytest.raises(ParameterError, match="noise_acc must be > 0"):
        mixed_sensitivity(plant, 0.5, n_road=n, n_travel=n, noise_acc=0.0)
    with pytest.raises(ParameterError, match="max_seconds"):
        mixed_sensitivity(plant, 0.5, n_road=n, n_travel=n, max_seconds=1e-9)
    A, B, _ = matrices()
    assert plant.A.shape == A.shape and np.array_equal(plant.B[:, 2:], B)
    assert roads.flat().length > 0
