"""simulate_many(runs)[i] equals simulate(**runs[i]), run by run, for every controller type."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from halfcar_mj import VehicleParams, road, simulate
from halfcar_mj.batch import simulate_many
from halfcar_mj.model import ModelOptions

_ARRAYS = [f.name for f in dataclasses.fields(simulate(duration=0.01)) if f.type == "np.ndarray"]


def _same(a, b) -> None:
    for name in _ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        if y.dtype == bool:
            assert np.array_equal(x, y), name
            continue
        # bit-identical is the aim; 1e-12 relative is the promise.
        scale = max(1.0, float(np.max(np.abs(y)))) if y.size else 1.0
        assert np.max(np.abs(x - y), initial=0.0) <= 1e-12 * scale, name
    for name in ("controller", "controller_settings", "params", "speed", "dt", "control_dt",
                 "scenario", "model_options"):
        assert getattr(a, name) == getattr(b, name), name


@pytest.mark.slow
def test_a_mix_of_controllers_params_roads_speeds_and_states():
    heavy = VehicleParams(body_mass=800.0, front_tire_damping=400.0, rear_tire_damping=300.0)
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
