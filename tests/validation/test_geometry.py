"""Both suspension geometries pass every validate check; check 8 measures the difference."""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import pytest
from hypothesis import HealthCheck, given, settings

from halfcar_mj.errors import ParameterError, ScenarioError
from halfcar_mj.params import params_class
from halfcar_mj.scenario import load_scenario, parse_scenario
from halfcar_mj.validate import FINITE_BOUNDS, finite_amplitude, validate
from tests.conftest import family

VEHICLES = ("quarter", "pitch", "roll", "full")


@pytest.mark.slow
@pytest.mark.parametrize("geometry", ["spatial", "joint"])
@pytest.mark.parametrize("vehicle", VEHICLES)
def test_every_check_passes_on_both_geometries(vehicle, geometry):
    v = validate(params_class(vehicle)(), geometry=geometry, finite=True)
    assert v.ok, v.table()
    assert {c.number for c in v.checks} == {1, 2, 3, 4, 5, 6, 7, 8}
    eight = next(c for c in v.checks if c.number == 8)
    assert eight.detail.startswith(geometry)


@pytest.mark.parametrize("vehicle, geometry, low, high", [
    # measured on the shipped vehicles (5 cm bump, 3 s): see validate.FINITE_BOUNDS
    ("quarter", "joint", 0.0, 1e-12), ("pitch", "joint", 0.0, 1e-12),
    ("roll", "joint", 0.0, 1e-12), ("full", "joint", 1e-6, 1e-4),
    ("pitch", "spatial", 1e-5, 3e-3), ("roll", "spatial", 1e-4, 2e-2),
])
def test_finite_amplitude_figures(vehicle, geometry, low, high):
    """Joint geometry is exact on quarter/pitch/roll; the others differ measurably."""
    err, detail = finite_amplitude(params_class(vehicle)(), geometry)
    assert low <= err <= high, detail
    assert err <= FINITE_BOUNDS[(vehicle, geometry)]


def test_finite_amplitude_catches_a_wrong_model():
    """A plant that is not the one MuJoCo built fails check 8 by far (the check can fail)."""
    from halfcar_mj import validate as val

    p = params_class("pitch")()
    wrong = dataclasses.replace(p, front_spring_stiffness=1.05 * p.front_spring_stiffness)
    original = val.euler_map
    try:
        val.euler_map = lambda params, dt, lag=0.0: original(wrong, dt, lag)
        err, _ = finite_amplitude(p, "joint")
    finally:
        val.euler_map = original
    assert err > 1e-3


@pytest.mark.slow
@pytest.mark.parametrize("vehicle", ["quarter", "pitch", "roll"])
def test_random_vehicles_pass_every_check_with_joint_geometry(vehicle):
    @given(family(vehicle))
    @settings(max_examples=2, deadline=None, suppress_health_check=list(HealthCheck))
    def check(p):
        v = validate(p, geometry="joint", finite=True)
        assert v.ok, v.table()

    check()


def test_validate_refuses_an_unknown_geometry():
    with pytest.raises(ParameterError, match="geometry must be one of spatial, joint, got 'x'"):
        validate(geometry="x", time_domain=False)


@pytest.mark.slow
def test_validate_cli_geometry():
    proc = subprocess.run([sys.executable, "-m", "halfcar_mj", "validate", "--vehicle", "roll",
                           "--geometry", "joint"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stderr == ""
    proc = subprocess.run([sys.executable, "-m", "halfcar_mj", "validate", "--geometry", "bent"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert "--geometry" in proc.stderr and "bent" in proc.stderr


def test_scenario_geometry_key():
    data = load_scenario("seed").to_dict()
    assert "geometry" not in data["model"]  # the default: stored run hashes are unchanged
    data.pop("source", None)
    if data.get("control_dt") is None:
        data.pop("control_dt", None)
    data["model"]["geometry"] = "joint"
    sc = parse_scenario(data)
    assert sc.model.geometry == "joint"
    assert sc.to_dict()["model"]["geometry"] == "joint"
    data["model"]["geometry"] = "bent"
    with pytest.raises(ScenarioError, match=r"\[model\] geometry must be one of spatial, joint, "
                                            r"got 'bent'"):
        parse_scenario(data)
