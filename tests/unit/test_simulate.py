"""The simulation loop: determinism, saturation, control rate, lag, observation, tires."""

import dataclasses

import numpy as np
import pytest

from halfcar_mj import ParameterError, VehicleParams
from halfcar_mj import road as roads
from halfcar_mj.controllers import LQR, make
from halfcar_mj.controllers.base import OBS_SIZE
from halfcar_mj.model import ModelOptions
from halfcar_mj.simulate import SimResult, simulate

ARRAYS = [f.name for f in dataclasses.fields(SimResult)
          if isinstance(getattr(simulate("passive", duration=0.01), f.name), np.ndarray)]


@pytest.mark.parametrize("name", ["passive", "lqr", "fuzzy", "skyhook"])
def test_same_inputs_give_bit_identical_results(name):
    a = simulate(name, "seed", duration=6.0)
    b = simulate(name, "seed", duration=6.0)
    for field in ARRAYS:
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field), err_msg=field)
    assert a.controller == name and a.x.shape == (6000, 8) and a.u.shape == (6000, 2)


@pytest.mark.parametrize("name", ["lqr", "fuzzy", "skyhook"])
def test_saturation_is_never_exceeded(name):
    opts = ModelOptions(u_max=(400.0, 300.0))
    res = simulate(name, "seed", duration=7.0, model_options=opts)
    assert np.abs(res.u[:, 0]).max() <= 400.0 and np.abs(res.u[:, 1]).max() <= 300.0
    assert np.abs(res.u_cmd).max() > 400.0  # the command did ask for more
    np.testing.assert_allclose(res.u, np.clip(res.u_cmd, [-400, -300], [400, 300]), atol=1e-9)


def test_control_period_holds_the_command():
    res = simulate("lqr", "seed", duration=1.0, control_dt=0.005)
    assert res.control_dt == pytest.approx(0.005)
    blocks = res.u_cmd.reshape(-1, 5, 2)
    np.testing.assert_array_equal(blocks, np.repeat(blocks[:, :1], 5, axis=1))
    K = LQR().K
    np.testing.assert_allclose(res.u_cmd[::5], np.clip(-res.x[::5] @ K.T, -3000, 3000),
                               rtol=1e-9, atol=1e-8)


@pytest.mark.parametrize(
    "kwargs, needle",
    [
        ({"control_dt": 0.0015}, "control_dt (0.0015) must be an integer multiple of the physics"
                                 " timestep (0.001)"),
        ({"control_dt": -1.0}, "control_dt must be > 0 s"),
        ({"duration": 0.0}, "duration must be > 0 s"),
        ({"controller": "pid"}, "unknown controller 'pid'"),
        ({"x0": [0.0] * 7}, "x0 must have 8 entries"),
        ({"speed": -2.0}, "speed must be"),
        ({"controller_options": {"c_sky": -3.0}, "controller": "skyhook"}, "c_sky"),
    ],
)
def test_bad_options_name_the_option(kwargs, needle):
    with pytest.raises(ParameterError) as exc:
        simulate(**{"controller": "lqr", "duration": 1.0, **kwargs})
    assert needle in str(exc.value)


class _Recorder:
    name = "recorder"

    def __init__(self):
        self.seen = []

    def reset(self):
        self.seen.clear()

    def __call__(self, obs):
        self.seen.append(obs.copy())
        return np.array([100.0, -50.0])

    def settings(self):
        return {}


def test_observation_is_table_1_state_plus_corners():
    rec = _Recorder()
    res = simulate(rec, "seed", duration=6.0)
    obs = np.array(rec.seen)
    assert obs.shape == (6000, OBS_SIZE)
    np.testing.assert_allclose(obs[:, :8], res.x, atol=1e-12)
    p = res.params
    np.testing.assert_allclose(obs[:, 8], res.z_c - p.cg_to_front * res.phi, atol=1e-12)
    np.testing.assert_allclose(obs[:, 9], res.z_c + p.cg_to_rear * res.phi, atol=1e-12)
    np.testing.assert_allclose(res.u, np.tile([100.0, -50.0], (6000, 1)))
    # Initial-condition error of the seed scenario: body 5 cm up, level.
    np.testing.assert_allclose(res.x[0], [0.05, 0.05, 0, 0, 0, 0, 0, 0], atol=1e-12)


def test_fast_linear_path_equals_calling_the_controller():
    lqr = LQR()

    class Wrapped:
        name = "lqr"

        def reset(self):
            pass

        def __call__(self, obs):
            return lqr(obs)

        def settings(self):
            return {}

    a = simulate(lqr, "seed", duration=8.0)
    b = simulate(Wrapped(), "seed", duration=8.0)
    np.testing.assert_allclose(a.x, b.x, rtol=0, atol=1e-10)
    np.testing.assert_allclose(a.u, b.u, rtol=0, atol=1e-6)


def test_actuator_lag_is_first_order():
    class Step:
        name = "step"

        def reset(self):
            pass

        def __call__(self, obs):
            return np.array([1000.0, 0.0])

        def settings(self):
            return {}

    tau = 0.05
    res = simulate(Step(), "seed", duration=0.5, model_options=ModelOptions(actuator_lag=tau))
    expected = 1000.0 * (1.0 - np.exp(-res.t / tau))
    np.testing.assert_allclose(res.u[:, 0], expected, atol=1000.0 * 2e-3)


def test_road_under_wheels_and_tire_load():
    res = simulate("passive", "seed")
    delay = round(res.params.wheelbase / res.speed / res.dt)
    np.testing.assert_allclose(res.road[delay:, 1], res.road[:-delay, 0], atol=1e-9)
    assert res.road[:, 0].max() == pytest.approx(0.1, abs=1e-6)
    static = np.array(res.params.static_tire_load)
    k = np.array([res.params.front_tire_stiffness, res.params.rear_tire_stiffness])
    np.testing.assert_allclose(res.tire_load, static - k * res.x[:, 2:4], rtol=1e-9, atol=1e-6)


def test_unilateral_tires_lift_off_and_never_pull():
    bump = roads.speed_bump(amplitude=0.1, bump_length=1.0, start=30.0)
    opts = ModelOptions(unilateral_tires=True)
    res = simulate("passive", "seed", road=bump, speed=15.0, duration=3.0, model_options=opts)
    assert res.wheel_off_ground.any()
    assert res.tire_load.min() >= -1e-9
    bil = simulate("passive", "seed", road=bump, speed=15.0, duration=3.0)
    assert bil.tire_load.min() < 0  # a bilateral tire pulls the wheel down: unphysical


def test_design_params_differ_from_plant():
    plant = VehicleParams(sprung_mass=1500.0)
    res = simulate("lqr", "seed", params=plant, design_params=VehicleParams(), duration=1.0)
    assert res.params == plant
    np.testing.assert_allclose(res.controller_settings["K"], LQR(VehicleParams()).K)
    ctrl = make("lqr", plant)
    assert not np.allclose(ctrl.K, LQR(VehicleParams()).K)


def test_accelerations_from_mujoco_sensors_match_the_integrator():
    """Sensor accelerations equal (v[k+1] - v[k]) / dt of MuJoCo's Euler step."""
    res = simulate("lqr", "seed", duration=6.0)
    np.testing.assert_allclose(res.z_c_acc[:-1], np.diff(res.qvel[:, 0]) / res.dt,
                               rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(res.phi_acc[:-1], np.diff(res.qvel[:, 1]) / res.dt,
                               rtol=1e-6, atol=1e-6)


def test_divergence_is_an_error_not_a_result(tmp_path):
    """MuJoCo resets the data on a bad acceleration; the loop must not call that a run."""
    from halfcar_mj.errors import SimulationError

    class LateNaN:
        name = "late-nan"
        calls = 0

        def reset(self):
            self.calls = 0

        def __call__(self, obs):
            self.calls += 1
            return np.zeros(2) if self.calls < 500 else np.full(2, np.nan)

    with pytest.raises(SimulationError, match="diverged"):
        simulate(LateNaN(), "seed", duration=1.0)
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_an_unstable_euler_step_is_refused_before_the_run():
    """Issue 9: stiff tires (6e8 N/m) made LQR and fuzzy runs blow up to 54 m silently."""
    stiff = VehicleParams(front_tire_stiffness=6e8, rear_tire_stiffness=6e8)
    for name in ("lqr", "fuzzy", "passive"):
        with pytest.raises(ParameterError, match=r"unstable .* use timestep <= 0.0004 s"):
            simulate(name, "seed", params=stiff, duration=1.0)
    tiny = VehicleParams(front_unsprung_mass=0.001, rear_unsprung_mass=0.001)
    with pytest.raises(ParameterError, match="spectral radius"):
        simulate("passive", "seed", params=tiny, duration=1.0)
    # The smaller timestep the message names does run.
    from halfcar_mj.model import ModelOptions

    res = simulate("lqr", "seed", params=stiff, duration=0.2,
                   model_options=ModelOptions(timestep=4e-4))
    assert np.isfinite(res.x).all()


def test_an_unstable_closed_loop_is_refused():
    from halfcar_mj.controllers import LQR

    lqr = LQR()
    with pytest.raises(ParameterError, match="closed loop with 'lqr' is unstable"):
        simulate(lqr, "seed", duration=1.0, control_dt=0.05)


def test_leaving_the_physical_bounds_is_an_error_with_the_time():
    """A positive-feedback controller pumps energy in: refused mid-run, never returned."""
    from halfcar_mj.errors import SimulationError

    class Pump:
        name = "pump"

        def reset(self):
            pass

        def __call__(self, obs):
            return np.clip(4e4 * obs[4:6], -3000, 3000)

    with pytest.raises(SimulationError, match=r"physical bounds at t = [0-9.]+ s: "):
        simulate(Pump(), "seed", duration=10.0)


@pytest.mark.parametrize("value, needle", [(3.0, r"must return 2 forces in N \(shape"),
                                           (None, "must return 2 forces"),
                                           ([1.0, np.inf], "returned a non-finite force")])
def test_a_bad_first_command_names_the_controller(value, needle):
    class Bad:
        name = "bad"

        def reset(self):
            pass

        def __call__(self, obs):
            return value

    with pytest.raises(ParameterError, match="controller 'bad' " + needle):
        simulate(Bad(), "seed", duration=0.1)


def test_road_must_cover_the_run():
    with pytest.raises(ParameterError, match="the road covers s = 0..100 m"):
        simulate("passive", "seed", duration=30.0)
    with pytest.raises(ParameterError, match="wheels travel"):
        simulate("passive", "seed", speed=9.0)


def test_a_damper_never_injects_power():
    """A controller u = -c (x5 - x7) is a damper: the actuator power u * dx1/dt <= 0."""

    class Damper:
        name = "damper"

        def reset(self):
            pass

        def __call__(self, obs):
            return -2000.0 * (obs[4:6] - obs[6:8])

        def settings(self):
            return {}

    res = simulate(Damper(), "seed")
    assert res.actuator_power.max() <= 1e-9
    assert res.actuator_power.min() < -1.0


def test_the_full_car_starts_at_its_equilibrium_on_an_uneven_road():
    """x0 is the error from the static equilibrium on the road under the wheels, for all."""
    from halfcar_mj.params import FullCarParams
    from halfcar_mj.road import speed_bump

    # The seed scenario puts the CG at 5 m: the front wheels at 6 m, on the flank.
    bump = speed_bump(amplitude=0.1, bump_length=3.0, start=5.5, length=40.0, side="left")
    # The front-left wheel starts on the bump's flank: an absolute x0 = 0 would start
    # the car 1-2 cm off its equilibrium and it would bounce at once.
    res = simulate("passive", "seed", params=FullCarParams(), road=bump, speed=0.0,
                   duration=1.0, x0=np.zeros(14))
    assert np.abs(res.road[0]).max() > 0.01
    # At rest to the linear model's accuracy (the body tilts by ~1e-2 rad on the flank).
    assert np.abs(res.z_c_acc).max() < 1e-4
    from halfcar_mj.analytic import equilibrium_map

    absolute = -equilibrium_map(FullCarParams()) @ res.road[0]  # what "absolute 0" would be
    off = simulate("passive", "seed", params=FullCarParams(), road=bump, speed=0.0,
                   duration=1.0, x0=absolute)
    assert np.abs(off.z_c_acc).max() > 100 * np.abs(res.z_c_acc).max()
