"""The linear engine against MuJoCo: same road, same steps, same result (joint geometry)."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from halfcar_mj.analytic import euler_map
from halfcar_mj.batch import RunFailure
from halfcar_mj.engine.linear import (
    linear_refusal,
    road_sampler,
    simulate_linear,
    simulate_linear_many,
)
from halfcar_mj.engine.plan import control_every as _control_every
from halfcar_mj.errors import ParameterError, SimulationError
from halfcar_mj.model import ModelOptions, RoadSampler, Vehicle, build_model
from halfcar_mj.params import FullCarParams, QuarterCarParams, RollCarParams, VehicleParams
from halfcar_mj.road import make as make_road
from halfcar_mj.simulate import make_controller, resolve_args, simulate
from halfcar_mj.vehicles import layout
from tests.conftest import family

VEHICLES = {"quarter": QuarterCarParams, "pitch": VehicleParams, "roll": RollCarParams,
            "full": FullCarParams}
#: A 1 cm bump under both tracks, met by the front wheel after ~0.1 s at 5 m/s.
BUMP = make_road("bump", amplitude=0.01, bump_length=2.0, start=6.5, length=40.0, ds=0.02)
#: The same bump under the left track only: roll is excited.
LEFT_BUMP = make_road("bump", amplitude=0.01, bump_length=2.0, start=6.5, length=40.0,
                      ds=0.02, side="left")
#: Fields compared as max |delta| / peak per column.
FIELDS = ("x", "u", "u_cmd", "z_c", "phi", "roll", "z_c_acc", "phi_acc", "roll_acc",
          "tire_load", "travel", "tire_deflection", "corner_velocity", "wheel_velocity",
          "actuator_power", "qpos", "qvel")
#: Fields that must be bit-identical (the same arithmetic on the same inputs).
EXACT = ("t", "s_cg", "road", "road_velocity", "static_tire_load", "wheel_off_ground")


def deviation(ref, got) -> dict[str, float]:
    """max |delta| / peak of every column of every compared field (0/0 counts as 0)."""
    out = {}
    for name in FIELDS:
        a, b = getattr(ref, name), getattr(got, name)
        if a is None:
            assert b is None, name
            continue
        a = a.reshape(len(a), -1)
        b = b.reshape(len(b), -1)
        assert a.shape == b.shape, name
        err = np.abs(a - b).max(axis=0)
        peak = np.abs(a).max(axis=0)
        rel = np.where(peak > 0, err / np.where(peak > 0, peak, 1.0), np.where(err > 0, np.inf, 0))
        out[name] = float(rel.max())
    return out


def both(controller, params, *, road=None, geometry="joint", duration=0.5, **kw):
    """(MuJoCo result, linear result) of the same run."""
    lay = layout(params)
    road = (LEFT_BUMP if lay.has_roll else BUMP) if road is None else road
    opts = ModelOptions(geometry=geometry, **{k: kw.pop(k) for k in ("u_max", "actuator_lag")
                                               if k in kw})
    kw.setdefault("x0", np.zeros(lay.n_states))
    a = resolve_args(controller, "seed", params, duration, model_options=opts, road=road, **kw)
    ctrl = make_controller(a)
    got = simulate_linear(a, ctrl, _control_every(a.control_dt, opts.timestep))
    ref = simulate(controller, "seed", params, duration, model_options=opts, road=road, **kw)
    return ref, got


def assert_same(ref, got, tol=1e-9):
    d = deviation(ref, got)
    worst = max(d, key=d.get)
    assert d[worst] <= tol, f"{worst}: {d[worst]:.3g} > {tol:g} ({d})"
    for name in EXACT:
        assert np.array_equal(getattr(ref, name), getattr(got, name)), name
    for name in ("controller", "controller_settings", "speed", "dt", "control_dt", "scenario",
                 "model_options", "params"):
        assert getattr(ref, name) == getattr(got, name), name
    assert ref.layout.vehicle == got.layout.vehicle
    return d


# ------------------------------------------------------------------------------- model
@pytest.mark.parametrize("vehicle", list(VEHICLES))
@pytest.mark.parametrize("lag", [0.0, 0.02])
def test_euler_map_is_mujocos_transition(vehicle, lag):
    """analytic.euler_map = mjd_transitionFD of the joint-geometry model (joint order)."""
    p = VEHICLES[vehicle]()
    m = build_model(p, options=ModelOptions(geometry="joint", actuator_lag=lag))
    car = Vehicle(m, p)
    car.reset()
    nx = 2 * m.nv + m.na
    A = np.zeros((nx, nx))
    B = np.zeros((nx, m.nu))
    mujoco.mjd_transitionFD(m, car.data, 1e-6, True, A, B, None, None)
    perm = np.r_[car.dof_adr, m.nv + car.dof_adr, 2 * m.nv + np.arange(m.na)]
    A, B = A[np.ix_(perm, perm)], B[perm][:, car.actuator_id]
    Ad, Bc, _, _ = euler_map(p, m.opt.timestep, lag)
    assert np.abs(A - Ad).max() <= 1e-10 * np.abs(Ad).max()
    assert np.abs(B - Bc).max() <= 1e-10 * np.abs(Bc).max()


@pytest.mark.parametrize("vehicle", list(VEHICLES))
def test_joint_geometry_keeps_names_equilibrium_and_moment_arms(vehicle):
    p = VEHICLES[vehicle]()
    lay = layout(p)
    m = build_model(p, options=ModelOptions(geometry="joint"))
    car = Vehicle(m, p)
    mujoco.mj_forward(m, car.data)
    assert np.abs(car.data.qacc).max() < 1e-9
    for i, c in enumerate(lay.corners):
        tid = m.tendon(c.element("suspension")).id
        assert m.wrap_type[m.tendon_adr[tid]] == mujoco.mjtWrap.mjWRAP_JOINT
        assert m.actuator(c.actuator).trnid[0] == tid
        m.sensor(c.element("travel"))  # the sensor is still there, by name
        # The actuator's moment arms are the deflection row S_i: force +u lengthens it.
        moment = np.zeros(m.nv)
        d = car.data
        mujoco.mj_forward(m, d)
        d.ctrl[:] = 0.0
        d.ctrl[car.actuator_id[i]] = 1.0
        mujoco.mj_forward(m, d)
        moment = d.qfrc_actuator[car.dof_adr].copy()
        assert np.allclose(moment, lay.S[i], rtol=0, atol=1e-12)
        d.ctrl[:] = 0.0
    spatial = build_model(p)
    assert spatial.ntendon == m.ntendon and spatial.nsensor == m.nsensor


@pytest.mark.parametrize("vehicle", list(VEHICLES))
@pytest.mark.parametrize("geometry", ["spatial", "joint"])
def test_tire_tendons_are_exact(vehicle, geometry):
    """Tire length = wheel radius + z_u - z_r and moment arms W at any pose (both geometries)."""
    from halfcar_mj.model import WHEEL_RADIUS

    p = VEHICLES[vehicle]()
    lay = layout(p)
    m = build_model(p, options=ModelOptions(geometry=geometry))
    car = Vehicle(m, p)
    rng = np.random.default_rng(1)
    d = car.data
    for _ in range(3):
        q = rng.uniform(-0.05, 0.05, lay.nq)
        z = rng.uniform(-0.05, 0.05, lay.n_corners)
        car.place(0.0, z, np.zeros(lay.n_corners))
        v = rng.uniform(-1.0, 1.0, lay.nq)
        d.qpos[car.qpos_adr] = q
        d.qvel[car.dof_adr] = v
        mujoco.mj_forward(m, d)
        length = d.ten_length[car.tire_tendon]
        assert np.allclose(length, WHEEL_RADIUS + lay.W @ q - z, rtol=0, atol=1e-14)
        # the moment arms (J = d length / dq) are W: the tendon velocity is W v
        assert np.allclose(d.ten_velocity[car.tire_tendon], lay.W @ v, rtol=0, atol=1e-14)
        if geometry == "joint":  # and the suspensions: length S q from equilibrium
            sus = d.ten_length[car.susp_tendon]
            assert np.allclose(sus, lay.S @ q, rtol=0, atol=1e-14)
            assert np.allclose(d.ten_velocity[car.susp_tendon], lay.S @ v, rtol=0, atol=1e-14)


def test_spatial_geometry_is_todays_model():
    """The default geometry builds the model of before the option, bit for bit."""
    p = VehicleParams()
    a = build_model(p)
    b = build_model(p, options=ModelOptions(geometry="spatial"))
    for field in ("tendon_stiffness", "tendon_lengthspring", "wrap_type", "wrap_objid",
                  "body_mass", "actuator_trnid", "hfield_data"):
        assert np.array_equal(getattr(a, field), getattr(b, field)), field
    assert all(a.wrap_type[a.tendon_adr[a.tendon(n).id]] == mujoco.mjtWrap.mjWRAP_SITE
               for n in ("front_suspension", "rear_suspension"))


def test_geometry_is_checked():
    with pytest.raises(ParameterError, match=r"geometry must be one of spatial, joint, got "
                                             r"'fixed'"):
        ModelOptions(geometry="fixed")


@pytest.mark.parametrize("vehicle", ["pitch", "full"])
@pytest.mark.parametrize("road", [None, BUMP, LEFT_BUMP,
                                  make_road("iso8608", road_class="C", length=60.0, seed=3,
                                            ds=0.05)])
def test_road_sampler_without_compile_equals_the_compiled_one(vehicle, road):
    p = VEHICLES[vehicle]()
    got, ref = road_sampler(p, road), RoadSampler(build_model(p, road))
    assert np.array_equal(got.s, ref.s)
    for track in ("left", "right"):
        assert np.array_equal(got.tracks[track], ref.tracks[track])
        assert np.array_equal(got.slopes[track], ref.slopes[track])
    assert got.track_inner_y == ref.track_inner_y and got.half_width == ref.half_width


# ------------------------------------------------------------------ engine == MuJoCo
@pytest.mark.parametrize("vehicle", ["quarter", "pitch", "roll"])
@pytest.mark.parametrize("controller", ["passive", "lqr", "skyhook", "groundhook", "hybrid"])
def test_linear_engine_equals_mujoco(vehicle, controller):
    ref, got = both(controller, VEHICLES[vehicle]())
    assert_same(ref, got)
    assert np.abs(ref.x).max() > 1e-4  # the bump moved the car


@pytest.mark.parametrize("vehicle", ["quarter", "pitch", "roll"])
@pytest.mark.parametrize("controller", ["lqr", "skyhook", "groundhook", "hybrid"])
@pytest.mark.parametrize("u_max, lag, control_dt", [(20.0, 0.0, None), (3000.0, 0.02, None),
                                                    (20.0, 0.02, 0.004)])
def test_linear_engine_equals_mujoco_saturated_lagged_held(vehicle, controller, u_max, lag,
                                                           control_dt):
    """Clip, lag and a held command: u_cmd beyond u_max, u after the filter."""
    ref, got = both(controller, VEHICLES[vehicle](), u_max=u_max, actuator_lag=lag,
                    control_dt=control_dt)
    if u_max < 3000.0:
        assert np.abs(ref.u_cmd).max() > u_max  # the clip acted
    if lag:
        assert np.abs(ref.u - np.clip(ref.u_cmd, -u_max, u_max)).max() > 1.0  # the lag acted
    assert_same(ref, got)


def test_linear_engine_initial_error_and_tire_damping():
    p = VehicleParams(front_tire_damping=3000.0, rear_tire_damping=2000.0)
    x0 = np.array([0.02, -0.01, 0.0, 0.0, 0.1, 0.0, 0.0, -0.2])
    ref, got = both("lqr", p, x0=x0)
    assert_same(ref, got)


def test_preview_equals_mujoco():
    ref, got = both("preview", VehicleParams(), controller_options={"lookahead": 2.0})
    assert_same(ref, got)
    ref, got = both("preview", VehicleParams(), control_dt=0.005, u_max=100.0)
    assert np.abs(ref.u_cmd).max() > 100.0
    assert_same(ref, got)


@pytest.mark.slow
@pytest.mark.parametrize("vehicle", ["quarter", "pitch"])
def test_hinf_equals_mujoco(vehicle):
    ref, got = both("hinf", VEHICLES[vehicle](), control_dt=0.002, actuator_lag=0.01)
    assert np.abs(ref.u).max() > 1.0
    assert_same(ref, got)


@pytest.mark.slow
@pytest.mark.parametrize("vehicle", ["quarter", "pitch", "roll"])
def test_random_vehicles_equal_mujoco(vehicle):
    @given(family(vehicle))
    @settings(max_examples=3, deadline=None, suppress_health_check=list(HealthCheck))
    def check(p):
        ref, got = both("lqr", p, u_max=300.0, actuator_lag=0.01, duration=0.5)
        assert_same(ref, got)

    check()


def test_full_car_deviation_is_measured_and_bounded():
    """The full car's mass matrix depends on roll: measured 1.9e-6 (passive), 9e-7 (LQR)."""
    for controller in ("passive", "lqr"):
        ref, got = both(controller, FullCarParams(), duration=1.0)
        d = deviation(ref, got)
        assert max(d.values()) <= 2e-5, d
        assert max(d.values()) > 1e-12  # the nonlinearity is real: not a vacuous bound


@pytest.mark.parametrize("vehicle, measured", [("quarter", 1e-13), ("pitch", 1.5e-5),
                                               ("roll", 1.7e-4), ("full", 2.6e-5)])
def test_spatial_geometry_deviation_is_measured_and_bounded(vehicle, measured):
    """Spatial tendons turn with pitch and roll; 1 cm bump, 1 s (figures measured)."""
    ref, got = both("passive", VEHICLES[vehicle](), geometry="spatial", duration=1.0)
    worst = max(deviation(ref, got).values())
    assert worst <= 10 * measured


# ------------------------------------------------------------------------------ many
def test_many_equals_one_by_one():
    rng = np.random.default_rng(7)
    items = []
    for i, name in enumerate(["passive", "lqr", "skyhook", "preview", "lqr", "hybrid"]):
        p = dataclasses.replace(VehicleParams(),
                                sprung_mass=1300.0 * (1 + 0.2 * rng.uniform(-1, 1)))
        opts = ModelOptions(geometry="joint", u_max=3000.0 if i < 4 else 80.0,
                            actuator_lag=0.02 if i % 2 else 0.0)
        a = resolve_args(name, "seed", p, 0.5, model_options=opts, road=BUMP,
                         x0=np.zeros(8), control_dt=0.002)
        items.append((a, make_controller(a), 2))
    many = simulate_linear_many(items)
    for (a, _ctrl, every), res in zip(items, many):
        one = simulate_linear(a, make_controller(a), every)
        d = deviation(one, res)
        assert max(d.values()) <= 1e-12, d


def test_many_reports_a_failed_car_and_runs_the_others():
    p = VehicleParams()
    opts = ModelOptions(geometry="joint")
    good = resolve_args("passive", "seed", p, 0.5, model_options=opts, road=BUMP,
                        x0=np.zeros(8))
    bad = resolve_args("passive", "seed", p, 0.5, model_options=opts, road=BUMP,
                       x0=np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 40.0, 0.0]))
    out = simulate_linear_many([(good, make_controller(good), 1), (bad, make_controller(bad), 1)])
    assert not isinstance(out[0], RunFailure)
    assert isinstance(out[1], RunFailure) and "physical bounds" in out[1].error
    with pytest.raises(SimulationError) as lin:
        simulate_linear(bad, make_controller(bad), 1)
    with pytest.raises(SimulationError) as mj:
        simulate("passive", "seed", p, 0.5, model_options=opts, road=BUMP, x0=bad.x0)
    assert str(lin.value) == str(mj.value) == out[1].error


def test_many_refuses_mixed_lengths_and_names_the_item():
    opts = ModelOptions(geometry="joint")
    a = resolve_args("passive", "seed", VehicleParams(), 0.5, model_options=opts, road=BUMP,
                     x0=np.zeros(8))
    b = resolve_args("passive", "seed", VehicleParams(), 0.4, model_options=opts, road=BUMP,
                     x0=np.zeros(8))
    with pytest.raises(ParameterError, match=r"items\[1\] must match items\[0\].*500, .*400"):
        simulate_linear_many([(a, make_controller(a), 1), (b, make_controller(b), 1)])
    with pytest.raises(ParameterError, match=r"items\[0\] must be \(RunArgs"):
        simulate_linear_many([("passive", None, 1)])


# ------------------------------------------------------------------- same checks
def _args(**kw):
    kw.setdefault("model_options", ModelOptions(geometry="joint"))
    kw.setdefault("road", BUMP)
    kw.setdefault("x0", np.zeros(8))
    kw.setdefault("duration", 0.5)
    return resolve_args(kw.pop("controller", "passive"), "seed", VehicleParams(), **kw)


@pytest.mark.parametrize("kw", [
    {"duration": 20.0},                                           # road coverage
    {"model_options": ModelOptions(geometry="joint", timestep=0.08)},  # unstable Euler step
    {"duration": 1e-3},                                           # fewer than 2 steps
])
def test_refuses_what_simulate_refuses_with_its_message(kw):
    a = _args(**kw)
    with pytest.raises(ParameterError) as lin:
        simulate_linear(a, make_controller(a), 1)
    with pytest.raises(ParameterError) as mj:
        simulate("passive", "seed", VehicleParams(), a.duration, model_options=a.opts,
                 road=a.road, x0=a.x0)
    assert str(lin.value) == str(mj.value)


def test_control_every_is_checked_against_the_run():
    a = _args(control_dt=0.004)
    with pytest.raises(ParameterError, match=r"control_every must be control_dt / timestep = "
                                             r"0.004 / 0.001 = 4 for this run, got 2"):
        simulate_linear(a, make_controller(a), 2)
    with pytest.raises(ParameterError, match=r"control_every must be an integer, got 2.0"):
        simulate_linear(a, make_controller(a), 2.0)
    assert simulate_linear(a, make_controller(a), 4).control_dt == pytest.approx(0.004)


# --------------------------------------------------------------------------- refusals
class _Callable:
    name = "mine"

    def reset(self):
        pass

    def __call__(self, obs):
        return np.zeros(2)


@pytest.mark.parametrize("kw, ctrl, needle", [
    ({"model_options": ModelOptions(unilateral_tires=True)}, None, "unilateral tires"),
    ({"model_options": ModelOptions(integrator="RK4")}, None, "integrator 'RK4'"),
    ({"controller": "fuzzy"}, None, "controller 'fuzzy': its Mamdani inference is nonlinear"),
    ({"controller": "semi_active"}, None, "controller 'semi_active': it clips the force"),
    ({"controller": "mpc"}, None, "controller 'mpc': its constrained optimisation"),
    ({}, _Callable(), "controller 'mine': a Python callable without a linear form"),
])
def test_refusals_name_what_cannot_be_represented(kw, ctrl, needle):
    a = _args(**kw)
    ctrl = make_controller(a) if ctrl is None else ctrl
    why = linear_refusal(a, ctrl)
    assert why is not None and needle in why and "\n" not in why
    with pytest.raises(ParameterError, match=needle.replace("(", r"\(").replace(")", r"\)")):
        simulate_linear(a, ctrl, 1)


@pytest.mark.parametrize("vehicle, geometry, needle", [
    ("pitch", "spatial", "geometry 'spatial' is not exactly linear for the pitch car"),
    ("roll", "spatial", "geometry 'spatial' is not exactly linear for the roll car"),
    ("full", "joint", "the full car's MuJoCo model is not exactly linear"),
    ("full", "spatial", "the full car's MuJoCo model is not exactly linear"),
])
def test_exact_refuses_nonlinear_geometry(vehicle, geometry, needle):
    p = VEHICLES[vehicle]()
    a = resolve_args("passive", "seed", p, 0.5, model_options=ModelOptions(geometry=geometry),
                     road=BUMP, x0=np.zeros(layout(p).n_states))
    ctrl = make_controller(a)
    why = linear_refusal(a, ctrl, exact=True)
    assert why is not None and needle in why and "\n" not in why
    assert linear_refusal(a, ctrl) is None  # asked for explicitly, the linear model runs


@pytest.mark.parametrize("vehicle, geometry", [("quarter", "spatial"), ("quarter", "joint"),
                                               ("pitch", "joint"), ("roll", "joint")])
def test_exact_accepts_exactly_linear_models(vehicle, geometry):
    p = VEHICLES[vehicle]()
    a = resolve_args("lqr", "seed", p, 0.5, model_options=ModelOptions(geometry=geometry),
                     road=BUMP, x0=np.zeros(layout(p).n_states))
    assert linear_refusal(a, make_controller(a), exact=True) is None


def test_many_with_one_shared_vehicle_equals_one_by_one():
    """Cars with equal matrices take the one-product path; still equal to single runs."""
    opts = ModelOptions(geometry="joint", u_max=100.0)
    items = []
    for speed in (3.0, 5.0, 8.0):
        a = resolve_args("lqr", "seed", VehicleParams(), 0.5, model_options=opts, road=BUMP,
                         x0=np.zeros(8), speed=speed)
        items.append((a, make_controller(a), 1))
    for (a, _ctrl, every), res in zip(items, simulate_linear_many(items)):
        d = deviation(simulate_linear(a, make_controller(a), every), res)
        assert max(d.values()) <= 1e-12, d


@pytest.mark.parametrize("controller", ["passive", "lqr", "skyhook", "groundhook", "hybrid",
                                        "preview"])
def test_linear_controllers_are_not_refused(controller):
    a = _args(controller=controller)
    assert linear_refusal(a, make_controller(a)) is None
    assert linear_refusal(_args(controller=controller, model_options=ModelOptions()),
                          make_controller(a)) is None  # spatial: stepped as the linear model


def test_memory_is_checked_before_anything_is_allocated(monkeypatch):
    import halfcar_mj.engine.linear as linear

    a = _args()
    per_run = 8 * 500 * linear._floats_per_step(layout(a.plant))
    monkeypatch.setattr(linear, "MAX_RUN_BYTES", per_run - 1)
    with pytest.raises(ParameterError, match=r"the run needs about .* GiB for 500 steps"):
        simulate_linear(a, make_controller(a), 1)
    monkeypatch.setattr(linear, "MAX_RUN_BYTES", 2 * per_run)
    items = [(a, make_controller(a), 1) for _ in range(3)]
    with pytest.raises(ParameterError, match=r"the 3 runs need about .* step fewer runs at once"):
        simulate_linear_many(items)
    assert len(simulate_linear_many(items[:2])) == 2
