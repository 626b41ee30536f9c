"""Shared test helpers: strategies for random valid vehicles."""

from __future__ import annotations

import os

import pytest
from hypothesis import settings
from hypothesis import strategies as st

import halfcar_mj  # noqa: F401  (chooses the GL backend before mujoco is imported)
from halfcar_mj import VehicleParams
from halfcar_mj.params import FullCarParams, QuarterCarParams, RollCarParams

settings.register_profile("default", deadline=None, print_blob=True)
# CI draws the same examples every run, so a red run is reproducible; locally new
# examples are drawn each time.
settings.register_profile("ci", deadline=None, print_blob=True, derandomize=True)
_profile = os.environ.get("HYPOTHESIS_PROFILE", "ci" if os.environ.get("CI") else "default")
settings.load_profile(_profile)


@st.composite
def vehicles(draw, tire_damping: bool | None = None) -> VehicleParams:
    """Random passenger-car-like parameter sets (all valid)."""
    f = st.floats
    damped = draw(st.booleans()) if tire_damping is None else tire_damping
    ct = (lambda: draw(f(100.0, 8000.0))) if damped else (lambda: 0.0)
    return VehicleParams(
        sprung_mass=draw(f(600.0, 2500.0)),
        pitch_inertia=draw(f(600.0, 4000.0)),
        front_unsprung_mass=draw(f(30.0, 250.0)),
        rear_unsprung_mass=draw(f(30.0, 250.0)),
        front_spring_stiffness=draw(f(8000.0, 80000.0)),
        rear_spring_stiffness=draw(f(8000.0, 80000.0)),
        front_damping=draw(f(300.0, 6000.0)),
        rear_damping=draw(f(300.0, 6000.0)),
        front_tire_stiffness=draw(f(100000.0, 350000.0)),
        rear_tire_stiffness=draw(f(100000.0, 350000.0)),
        front_tire_damping=ct(),
        rear_tire_damping=ct(),
        cg_to_front=draw(f(0.6, 1.8)),
        cg_to_rear=draw(f(0.6, 1.8)),
    )


@st.composite
def family(draw, vehicle: str, damped: bool | None = None, bars: bool | None = None):
    """Random valid parameters of any vehicle, tire damping and anti-roll bars on or off."""
    f = st.floats
    damped = draw(st.booleans()) if damped is None else damped
    bars = draw(st.booleans()) if bars is None else bars

    def ct():
        return draw(f(100.0, 8000.0)) if damped else 0.0

    def bar():
        return draw(f(1000.0, 40000.0)) if bars else 0.0

    if vehicle == "pitch":
        return draw(vehicles(tire_damping=damped))
    if vehicle == "quarter":
        return QuarterCarParams(
            sprung_mass=draw(f(150.0, 3000.0)), unsprung_mass=draw(f(20.0, 400.0)),
            spring_stiffness=draw(f(8000.0, 90000.0)), damping=draw(f(300.0, 6000.0)),
            tire_stiffness=draw(f(100000.0, 500000.0)), tire_damping=ct())
    if vehicle == "roll":
        return RollCarParams(
            sprung_mass=draw(f(600.0, 2500.0)), roll_inertia=draw(f(200.0, 1200.0)),
            track_width=draw(f(1.2, 1.9)), unsprung_mass=draw(f(60.0, 400.0)),
            spring_stiffness=draw(f(10000.0, 80000.0)), damping=draw(f(500.0, 6000.0)),
            tire_stiffness=draw(f(100000.0, 400000.0)), tire_damping=ct(),
            antiroll_stiffness=bar())
    return FullCarParams(
        sprung_mass=draw(f(600.0, 2500.0)), pitch_inertia=draw(f(600.0, 4000.0)),
        roll_inertia=draw(f(200.0, 1200.0)), cg_to_front=draw(f(0.8, 1.6)),
        cg_to_rear=draw(f(0.8, 1.8)), front_track=draw(f(1.3, 1.8)),
        rear_track=draw(f(1.3, 1.8)), front_unsprung_mass=draw(f(25.0, 120.0)),
        rear_unsprung_mass=draw(f(25.0, 120.0)),
        front_spring_stiffness=draw(f(8000.0, 40000.0)),
        rear_spring_stiffness=draw(f(8000.0, 40000.0)), front_damping=draw(f(300.0, 3000.0)),
        rear_damping=draw(f(300.0, 3000.0)), front_tire_stiffness=draw(f(80000.0, 250000.0)),
        rear_tire_stiffness=draw(f(80000.0, 250000.0)), front_tire_damping=ct(),
        rear_tire_damping=ct(), front_antiroll_stiffness=bar(), rear_antiroll_stiffness=bar())


@pytest.fixture(scope="session")
def seed_params() -> VehicleParams:
    return VehicleParams()
