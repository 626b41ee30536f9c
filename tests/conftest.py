"""Shared test helpers: strategies for random valid vehicles."""

from __future__ import annotations

import os

import pytest
from hypothesis import settings
from hypothesis import strategies as st

import halfcar_mj  # noqa: F401  (chooses the GL backend before mujoco is imported)
from halfcar_mj import VehicleParams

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
        body_mass=draw(f(600.0, 2500.0)),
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


@pytest.fixture(scope="session")
def seed_params() -> VehicleParams:
    return VehicleParams()
