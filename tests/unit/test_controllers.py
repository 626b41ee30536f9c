"""Controllers: LQR design and its use in MuJoCo, skyhook, passive, the factory."""

import control
import mujoco
import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings

from halfcar_mj import ParameterError, VehicleParams
from halfcar_mj.analytic import matrices
from halfcar_mj.controllers import CONTROLLERS, LQR, Skyhook, bryson_weights, make
from halfcar_mj.controllers.base import OBS_SIZE, Controller
from halfcar_mj.model import HalfCar, build_model
from halfcar_mj.simulate import simulate
from tests.conftest import vehicles


def test_lqr_gain_is_control_lqr_on_the_analytic_model():
    p = VehicleParams()
    ctrl = LQR(p)
    A, B, _ = matrices(p)
    Q, R = bryson_weights()
    K, S, E = control.lqr(A, B, Q, R)
    np.testing.assert_array_equal(ctrl.K, K)
    np.testing.assert_array_equal(ctrl.Q, Q)
    np.testing.assert_array_equal(ctrl.R, R)
    assert ctrl.K.shape == (2, 8) and ctrl.poles.shape == (8,)
    np.testing.assert_allclose(np.sort_complex(ctrl.poles),
                               np.sort_complex(np.linalg.eigvals(A - B @ K)), rtol=1e-8)
    assert np.all(ctrl.poles.real < 0)
    # The Riccati equation (19) holds.
    res = A.T @ S + S @ A - S @ B @ np.linalg.solve(R, B.T) @ S + Q
    assert np.abs(res).max() < 1e-6 * np.abs(Q).max()


def test_gain_applied_in_mujoco_is_the_analytic_gain():
    res = simulate("lqr", "seed", duration=3.0)
    K = np.asarray(res.controller_settings["K"])
    unsat = np.all(np.abs(res.u_cmd) < 2999.0, axis=1)
    assert unsat.sum() > 2000
    np.testing.assert_allclose(res.u_cmd[unsat], -res.x[unsat] @ K.T, rtol=1e-9, atol=1e-8)
    np.testing.assert_allclose(res.u[unsat], res.u_cmd[unsat], rtol=1e-12, atol=1e-9)


def _mujoco_closed_loop_spectral_radius(p: VehicleParams, K: np.ndarray) -> float:
    m = build_model(p)
    car = HalfCar(m, p)
    Am = np.zeros((8, 8))
    Bm = np.zeros((8, 2))
    mujoco.mjd_transitionFD(m, car.data, 1e-6, True, Am, Bm, None, None)
    T = scipy.linalg.block_diag(car.P, car.V)
    Ax, Bx = T @ Am @ np.linalg.inv(T), T @ Bm
    return float(np.abs(np.linalg.eigvals(Ax - Bx @ K)).max())


def test_closed_loop_is_stable_in_mujoco_seed():
    ctrl = LQR()
    assert _mujoco_closed_loop_spectral_radius(VehicleParams(), ctrl.K) < 1.0
    res = simulate("lqr", "seed", duration=12.0)
    late = res.t > 11.0
    assert np.abs(res.x[late]).max() < 1e-3 * np.abs(res.x).max()


@given(vehicles())
@settings(max_examples=10)
def test_closed_loop_is_stable_in_mujoco_random_vehicles(p):
    ctrl = LQR(p)
    assert np.all(ctrl.poles.real < 0)
    assert _mujoco_closed_loop_spectral_radius(p, ctrl.K) < 1.0


@pytest.mark.parametrize(
    "kwargs, needle",
    [
        ({"x_max": [0.1] * 7}, "x_max must be 4 or 8 numbers"),
        ({"x_max": [0.0] + [0.1] * 7}, "x_max[0] must be > 0"),
        ({"u_max": [3000.0, -1.0]}, "u_max[1] must be > 0"),
        ({"R": np.zeros((2, 2))}, "R must be positive definite"),
        ({"Q": -np.eye(8)}, "Q must be positive semi-definite"),
        ({"Q": np.eye(7)}, "Q must have shape (8, 8), found (7, 7)"),
    ],
)
def test_bad_lqr_weights(kwargs, needle):
    with pytest.raises(ParameterError) as exc:
        LQR(**kwargs)
    assert needle in str(exc.value)


def test_factory_names_and_options():
    for name in CONTROLLERS:
        c = make(name, VehicleParams())
        assert isinstance(c, Controller) and c.name == name
        if name == "preview":  # looks ahead: it needs the run's road (prepare(ctx))
            from halfcar_mj.errors import SimulationError

            with pytest.raises(SimulationError, match="prepare"):
                c(np.zeros(OBS_SIZE))
            continue
        u = c(np.zeros(OBS_SIZE))
        np.testing.assert_allclose(u, np.zeros(2), atol=1e-9)  # fuzzy: 0 up to rounding
    with pytest.raises(ParameterError) as exc:
        make("pid")
    assert "pid" in str(exc.value) and "mpc" in str(exc.value) and "hinf" in str(exc.value)
    with pytest.raises(ParameterError, match="unknown option 'gain' for controller 'lqr'"):
        make("lqr", gain=3)
    with pytest.raises(ParameterError, match="c_sky"):
        Skyhook(c_sky=-1.0)
    with pytest.raises(ParameterError, match="e_scale"):
        make("fuzzy", e_scale=-0.1)
    with pytest.raises(ParameterError, match="force_scale"):
        make("fuzzy", force_scale=0.0)


def test_skyhook_pushes_against_body_corner_velocity():
    from halfcar_mj.controllers.base import obs_layout

    obs = np.zeros(OBS_SIZE)
    obs[obs_layout().corner_v] = 0.2, -0.1
    obs[4], obs[5] = 7.0, 7.0  # x5, x6 hold the same corner velocities in a real run
    np.testing.assert_allclose(Skyhook(c_sky=2000.0)(obs), [-400.0, 200.0])


def test_measured_lqr_cost_equals_the_riccati_cost():
    """dm_control's LQR check: the cost MuJoCo accumulates from x0 is x0' S x0.

    Our J has no 1/2 (so it is x0' S x0, not 0.5 x0' S x0). Euler at 1 ms is
    first order: the gap shrinks ~4x when the step is 4x smaller.
    """
    from halfcar_mj import metrics
    from halfcar_mj import road as roads
    from halfcar_mj.model import ModelOptions

    lqr = LQR()
    x0 = np.array([0.02, -0.01, 0.002, -0.001, 0.05, -0.02, 0.1, 0.0])
    expected = x0 @ lqr.S @ x0
    gaps = []
    for dt in (1e-3, 2.5e-4):
        res = simulate(lqr, "seed", road=roads.flat(), x0=x0, duration=15.0,
                       model_options=ModelOptions(timestep=dt))
        assert np.abs(res.u).max() < 2999.0  # unsaturated: the LQ problem applies
        gaps.append(abs(metrics.cost(res.t, res.x, res.u, lqr.Q, lqr.R) / expected - 1.0))
    assert gaps[0] < 5e-3
    assert 3.0 < gaps[0] / gaps[1] < 5.0


def test_every_controller_declares_its_vehicles_and_builds_by_name():
    from halfcar_mj.controllers import registry, supported_vehicles
    from halfcar_mj.params import VEHICLES

    assert len(CONTROLLERS) == 10
    for name in CONTROLLERS:
        cls = registry.controller_class(name)
        assert "vehicles" in vars(cls), name  # declared on the class itself, not inherited
        assert set(cls.vehicles) <= set(VEHICLES) and supported_vehicles(name) == cls.vehicles
        assert make(name).name == name
    with pytest.raises(ParameterError, match=r"unknown controller 'lqq'.*did you mean 'lqr'"):
        make("lqq")
