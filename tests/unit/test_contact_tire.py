"""The contact tire (``ModelOptions(tire="contact")``, halfcar_mj.tire): model, loads, engines.

Fast checks: the derived parameters, the option's validation, the compiled
model (what collides with what), the static load from MuJoCo's contact data
on every vehicle, lift-off as exactly zero force, the linear engine's
refusal, the scenario key, batching by road, and every controller running
with the option. The validation checks (static deflection, ISO C, lift-off
over a step) are in tests/validation/test_contact_tire.py.
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from halfcar_mj import tire
from halfcar_mj._names import CONTROLLERS
from halfcar_mj.batch import simulate_many
from halfcar_mj.errors import ParameterError, ScenarioError
from halfcar_mj.model import ModelOptions, Vehicle, build_model
from halfcar_mj.params import VEHICLES, QuarterCarParams, default_params
from halfcar_mj.road import RoadProfile, make
from halfcar_mj.scenario import load_scenario, parse_scenario
from halfcar_mj.simulate import simulate
from halfcar_mj.vehicles import layout

CONTACT = ModelOptions(tire="contact")
#: Each vehicle's bump scenario (as tests/unit/test_vehicle_controllers.py).
SCENARIOS = {"quarter": "quarter-bump", "pitch": "seed", "roll": "seed-roll",
             "full": "full-bump"}


def test_parameters_follow_the_derivation():
    p = tire.contact_parameters(190000.0, 0.0, 60.0, 0.001)
    assert p.tread_mass == pytest.approx(4 * 190000.0 * 1e-6)  # omega dt = 0.5
    assert p.solref == (0.002, 1.0)  # tau = 2 dt, critically damped
    assert p.solimp[:2] == (tire.CONTACT_IMPEDANCE,) * 2  # constant impedance: hard
    # The damper's bound governs when c_t dt / m_c would exceed 0.5.
    assert tire.contact_parameters(190000.0, 15020.0, 320.0, 0.001).tread_mass == \
        pytest.approx(2 * 15020.0 * 0.001)
    # (1 - d) W tau^2 / m_c
    assert p.penetration(3531.6) == pytest.approx(1e-3 * 3531.6 * 4e-6 / 0.76)


def test_too_coarse_a_timestep_is_refused_in_one_line():
    with pytest.raises(ParameterError, match=r"timestep 0\.01 s is too coarse") as err:
        tire.contact_parameters(190000.0, 0.0, 60.0, 0.01)
    assert "\n" not in str(err.value) and "6 kg" in str(err.value)


def test_option_values_are_checked():
    with pytest.raises(ParameterError, match="tire") as err:
        ModelOptions(tire="brush")
    assert "'brush'" in str(err.value) and "contact" in str(err.value)
    with pytest.raises(ParameterError, match="unilateral_tires must be False"):
        ModelOptions(tire="contact", unilateral_tires=True)
    assert ModelOptions().tire == "point"


def test_only_the_treads_collide_and_only_with_the_road():
    m = build_model(default_params("full"), options=CONTACT)
    assert not m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    treads = {m.geom(f"{c.name}_tread_geom").id for c in layout(default_params("full")).corners}
    road = m.geom("road").id
    for g in range(m.ngeom):
        for h in range(g + 1, m.ngeom):
            pair = bool(m.geom_contype[g] & m.geom_conaffinity[h]
                        or m.geom_contype[h] & m.geom_conaffinity[g])
            assert pair == (({g, h} - treads) == {road} and len({g, h} & treads) == 1), (g, h)
    # the tire tendon runs from the wheel centre to the tread, not to the road point
    tid = m.tendon("front_left_tire").id
    sites = [m.wrap_objid[a] for a in range(m.tendon_adr[tid], m.tendon_adr[tid] + 2)]
    assert [m.site(s).name for s in sites] == ["front_left_wheel_center",
                                               "front_left_tread_point"]
    point = build_model(default_params("full"))
    assert point.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT  # unchanged


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_static_load_comes_from_the_contact_and_matches_the_point_tire(vehicle):
    p = default_params(vehicle)
    lay = layout(p)
    res = simulate("passive", SCENARIOS[vehicle], params=p, duration=0.3, model_options=CONTACT,
                   road=make("flat", length=60.0), speed=10.0, x0=np.zeros(lay.n_states))
    np.testing.assert_allclose(res.tire_load[-50:].mean(axis=0), lay.static_tire_load,
                               rtol=2e-3)
    assert not res.wheel_off_ground.any()
    # the state's tire deflection z_u - z_r: the point tire's (0) to the contact's sinking
    assert np.abs(res.tire_deflection).max() < 1e-4
    # tire_load is the contact force, not the tendon: zero the contact and it is gone
    car = Vehicle(build_model(p, None, CONTACT), p)
    car.reset()
    names = [c.element("tire_contact") for c in lay.corners]
    rows = np.tile(car.data.sensordata, (8, 1))
    load, _ = tire.contact_loads(car.model, names, rows)
    np.testing.assert_allclose(load[4], lay.static_tire_load, rtol=1e-3)
    for name in names:
        rows[:, car.model.sensor_adr[car.model.sensor(name).id]] = 0.0  # "found" = 0
    load, off = tire.contact_loads(car.model, names, rows)
    assert off.all() and not load.any()


def test_lift_off_is_zero_force_never_negative():
    """Quarter car started 5 cm above the road: in the air, then landing, then resting."""
    p = QuarterCarParams()
    x0 = np.zeros(4)
    x0[1] = 0.05  # tire deflection z_u - z_r: the wheel 5 cm up
    res = simulate("passive", "quarter-bump", params=p, duration=0.6, model_options=CONTACT,
                   road=make("flat", length=60.0), speed=10.0, x0=x0)
    off, load = res.wheel_off_ground[:, 0], res.tire_load[:, 0]
    assert off[:20].all() and not off[-100:].any()
    assert np.all(load[off] == 0.0) and load.min() >= 0.0
    assert load[~off].max() > 2 * res.static_tire_load[0]  # the landing


def test_envelope_of_the_wheel_circle_over_a_cleat():
    s = np.arange(101) * 0.01
    z = np.where((s >= 0.5) & (s <= 0.6 + 1e-9), 0.05, 0.0)
    r = 0.3
    assert tire.envelope(s, z, 0.55, r) == pytest.approx(0.05)
    assert tire.envelope(s, z, 0.1, r) == 0.0  # out of reach
    ahead = 0.5 - 0.1  # the circle touches the cleat's edge 10 cm before it
    assert tire.envelope(s, z, ahead, r) == pytest.approx(0.05 - (r - np.sqrt(r**2 - 0.01)))


def test_linear_engine_refuses_and_auto_runs_mujoco():
    with pytest.raises(ParameterError, match="tire 'contact'") as err:
        simulate("lqr", "quarter-bump", duration=0.2, model_options=CONTACT, engine="linear")
    assert "\n" not in str(err.value)
    res = simulate("lqr", "quarter-bump", duration=0.2, model_options=CONTACT, engine="auto")
    assert res.engine == "mujoco" and res.model_options.tire == "contact"


def test_scenario_model_tire_key():
    base = load_scenario("quarter-bump").to_dict()
    assert "tire" not in base["model"]  # the default does not enter stored run hashes
    data = {k: v for k, v in base.items()
            if k != "source" and not (k == "control_dt" and v is None)}
    data["model"] = {**data["model"], "tire": "contact"}
    sc = parse_scenario(data)
    assert sc.model.tire == "contact" and sc.to_dict()["model"]["tire"] == "contact"
    data["model"]["tire"] = "pointy"
    with pytest.raises(ScenarioError, match=r"\[model\] tire") as err:
        parse_scenario(data)
    assert "\n" not in str(err.value) and "'pointy'" in str(err.value)


def _cleat(height: float, length: float = 60.0) -> RoadProfile:
    s = np.arange(int(round(length / 0.01)) + 1) * 0.01
    return RoadProfile("cleat", np.where((s >= 12.0) & (s <= 12.1 + 1e-9), height, 0.0), 0.01)


def test_batching_by_road():
    shared, other = _cleat(0.05), _cleat(0.03)
    base = dict(controller="lqr", scenario="quarter-bump", duration=0.8, speed=10.0,
                model_options=CONTACT)
    m1 = build_model(QuarterCarParams(), shared, CONTACT)
    assert tire.road_key(m1) == tire.road_key(build_model(QuarterCarParams(), shared, CONTACT))
    assert tire.road_key(m1) != tire.road_key(build_model(QuarterCarParams(), other, CONTACT))
    assert tire.road_key(build_model(QuarterCarParams(), shared)) == ()
    runs = [dict(base, road=shared), dict(base, road=shared, controller="skyhook"),
            dict(base, road=other)]
    for res, run in zip(simulate_many(runs, threads=2), runs):
        one = simulate(**run)
        np.testing.assert_array_equal(res.x, one.x)
        np.testing.assert_array_equal(res.tire_load, one.tire_load)
    assert np.abs(res.tire_load - simulate(**runs[0]).tire_load).max() > 100.0  # roads differ


@pytest.mark.parametrize("name", CONTROLLERS)
def test_every_controller_runs_with_the_contact_tire(name):
    res = simulate(name, "quarter-bump", duration=0.2, model_options=CONTACT)
    assert np.all(np.isfinite(res.x)) and np.all(np.isfinite(res.tire_load))
    assert res.x.shape == (res.t.size, 4)
    point = simulate(name, "quarter-bump", duration=0.2)
    # same interface: the state (tire deflection z_u - z_r) the controllers see
    assert np.abs(res.x - point.x).max() < 0.05 * np.abs(point.x).max() + 1e-3


@pytest.mark.parametrize("vehicle", VEHICLES)
@pytest.mark.parametrize("name", ["passive", "lqr"])
def test_passive_and_lqr_on_every_vehicle(vehicle, name):
    res = simulate(name, SCENARIOS[vehicle], duration=0.3, model_options=CONTACT)
    lay = layout(default_params(vehicle))
    assert res.x.shape == (res.t.size, lay.n_states) and np.all(np.isfinite(res.x))
    assert res.tire_load.shape == (res.t.size, lay.n_corners) and res.tire_load.min() >= 0.0


def test_tire_damper_sees_the_road_velocity_as_the_point_tire_does():
    """On a steady 2 % ramp at 10 m/s with c_t = 2000 N s/m, both tires carry the same load.

    The damper's road-velocity term c_t dz_r/dt (400 N here) enters on the wheel
    and, for the contact tire, with the opposite sign on the tread.
    """
    p = dataclasses.replace(QuarterCarParams(), tire_damping=2000.0)
    s = np.arange(8001) * 0.01
    ramp = RoadProfile("ramp", 0.02 * np.maximum(s - 10.0, 0.0), 0.01)
    loads = {}
    for options in (ModelOptions(), CONTACT):
        res = simulate("passive", "quarter-bump", params=p, duration=4.0, road=ramp,
                       speed=10.0, x0=np.zeros(4), model_options=options)
        loads[options.tire] = res.tire_load[-500:, 0].mean()
    assert loads["contact"] == pytest.approx(loads["point"], rel=2e-3)
    assert loads["point"] == pytest.approx(res.static_tire_load[0], rel=0.01)


def test_treads_must_clear_the_blended_rows_of_a_two_track_road():
    p = dataclasses.replace(default_params("roll"), track_width=0.6)
    road = make("iso8608", road_class="C", seed=1, length=50.0, track_width=0.6)
    build_model(p, road)  # the point tires sample the tracks' rows only
    with pytest.raises(ParameterError, match="too narrow for contact tires") as err:
        build_model(p, road, CONTACT)
    assert "\n" not in str(err.value)
