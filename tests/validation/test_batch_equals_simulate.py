"""simulate_many(runs)[i] equals simulate(**runs[i]), run by run, for every controller type."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from halfcar_mj import SimResult, VehicleParams, road, simulate
from halfcar_mj.batch import simulate_many
from halfcar_mj.model import ModelOptions

_FIELDS = [f.name for f in dataclasses.fields(SimResult)]
_VEHICLE_SCENARIOS = ("quarter-bump", "seed", "seed-roll", "full-bump")


def _same(a, b) -> None:
    assert isinstance(a, SimResult), getattr(a, "error", a)
    for name in _FIELDS:
        x, y = getattr(a, name), getattr(b, name)
        if isinstance(y, np.ndarray):
            assert x.shape == y.shape, name
            if y.dtype == bool:
                assert np.array_equal(x, y), name
                continue
            # bit-identical is the aim; 1e-12 relative is the promise.
            scale = max(1.0, float(np.max(np.abs(y)))) if y.size else 1.0
            assert np.max(np.abs(x - y), initial=0.0) <= 1e-12 * scale, name
        elif y is None:
            assert x is None, name
        elif name == "controller_settings":  # the MPC records its solve times (µs)
            assert _untimed(x) == _untimed(y), name
        elif name in ("controller", "params", "speed", "dt", "control_dt", "scenario",
                      "model_options", "layout"):
            assert x == y, name


def _untimed(settings: dict) -> dict:
    return {k: v for k, v in settings.items() if "_us" not in k}


class _Leaky:
    """A controller called per car, with state (a leaky integral of the travel)."""

    name = "leaky"

    def __init__(self, n):
        self.total = np.zeros(n)

    def reset(self):
        self.total[:] = 0.0

    def __call__(self, obs):
        self.total = 0.99 * self.total + obs[: self.total.size]
        return -20.0 * self.total

    def settings(self):
        return {}


@pytest.mark.parametrize("scenario", _VEHICLE_SCENARIOS)
def test_every_vehicle_and_controller_type_equals_simulate(scenario):
    from halfcar_mj import load_scenario
    from halfcar_mj.vehicles import layout

    sc = load_scenario(scenario)
    lay = layout(sc.vehicle)
    names = ["passive", "lqr", "skyhook", "groundhook", "hybrid", "fuzzy"]
    if lay.vehicle == "pitch":  # look-ahead controllers (prepare(ctx)) exist for the pitch car
        names += ["preview", "semi_active"]
    soft = dataclasses.replace(sc.vehicle, **{
        f.name: getattr(sc.vehicle, f.name) * 0.8
        for f in dataclasses.fields(sc.vehicle) if f.name.endswith("spring_stiffness")})
    runs = [dict(controller=c, scenario=scenario, duration=0.4) for c in names]
    runs += [
        dict(controller="lqr", scenario=scenario, duration=0.4, params=soft,
             design_params=sc.vehicle, speed=sc.speed * 0.7),
        dict(controller="fuzzy", scenario=scenario, duration=0.4, params=soft,
             controller_options=dict(error="suspension")),
        dict(controller=_Leaky(lay.n_corners), scenario=scenario, duration=0.4,
             x0=np.full(lay.n_states, 0.002)),
    ]
    results = simulate_many(runs, threads=2)
    for run, res in zip(runs, results):
        ref = simulate(**run)
        _same(res, ref)
        assert np.array_equal(res.x, ref.x), run["controller"]  # and in fact bit-identical


@pytest.mark.slow
def test_mpc_and_hinf_equal_simulate():
    runs = [dict(controller=c, duration=0.3) for c in ("mpc", "hinf")]
    for run, res in zip(runs, simulate_many(runs, threads=1)):
        _same(res, simulate(**run))


@pytest.mark.slow
def test_a_mix_of_controllers_params_roads_speeds_and_states():
    heavy = VehicleParams(sprung_mass=800.0, front_tire_damping=400.0, rear_tire_damping=300.0)
    soft = VehicleParams(front_spring_stiffness=12000.0, rear_damping=900.0)
    bump = road.make("bump")
    sine = road.make("sine", amplitude=0.01, wavelength=4.0)
    runs = [
        dict(controller="passive", duration=2.0),
        dict(controller="lqr", duration=2.0, params=heavy, road=bump, speed=6.0),
        dict(controller="lqr", duration=2.0, design_params=VehicleParams(), params=soft),
        dict(controller="skyhook", duration=2.0, road=sine, x0=[0.01, -0.01, 0, 0, 0, 0.1, 0, 0]),
        dict(controller="fuzzy", duration=2.0, road=bump),
        dict(controller="fuzzy", duration=2.0, params=heavy,
             controller_options=dict(error="suspension", e_scale=0.08)),
        dict(controller="lqr", duration=2.0, control_dt=0.005, speed=3.0),
        dict(controller="passive", scenario="pothole", duration=2.0),
        dict(controller="lqr", scenario="iso-c", duration=2.0, speed=12.0),
        dict(controller="lqr", duration=1.0, model_options=ModelOptions(actuator_lag=0.01)),
        dict(controller="fuzzy", duration=1.0, model_options=ModelOptions(unilateral_tires=True,
                                                                          u_max=(1500.0, 2000.0))),
    ]
    results = simulate_many(runs, threads=2)
    for run, res in zip(runs, results):
        _same(res, simulate(**run))
        assert np.array_equal(res.x, simulate(**run).x)  # and in fact bit-identical
