"""The foundation's proof: the MuJoCo model equals the analytic model (checks 1-7)."""

import json
import subprocess
import sys

import pytest
from hypothesis import given, settings

from halfcar_mj import VehicleParams
from halfcar_mj.validate import validate
from tests.conftest import family, vehicles


@pytest.mark.parametrize("tire_damping", [0.0, 7020.0])
def test_seed_parameters_pass_every_check(tire_damping):
    p = VehicleParams(front_tire_damping=tire_damping, rear_tire_damping=tire_damping)
    v = validate(p)
    assert {c.number for c in v.checks} == {1, 2, 3, 4, 5, 6, 7}
    failed = [c for c in v.checks if not c.passed]
    assert not failed, v.table()


@given(vehicles(tire_damping=False))
@settings(max_examples=4)
def test_random_vehicles_pass_every_check_undamped_tires(p):
    v = validate(p)
    assert v.ok, v.table()


@given(vehicles(tire_damping=True))
@settings(max_examples=4)
def test_random_vehicles_pass_every_check_damped_tires(p):
    v = validate(p)
    assert v.ok, v.table()


def test_validate_cli(tmp_path):
    out = tmp_path / "v.json"
    proc = subprocess.run([sys.executable, "-m", "halfcar_mj", "validate", "--json", str(out)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    assert "all 11 checks pass" in proc.stdout
    data = json.loads(out.read_text())
    assert data["ok"] and len(data["checks"]) == 11


@pytest.mark.parametrize(
    "content, needle",
    [("body_mass = -3.0\n", "body_mass"), ("wheel = 3\n", "wheel"), ("body_mass = [", "TOML")],
)
def test_validate_cli_bad_parameter_file(tmp_path, content, needle):
    bad = tmp_path / "bad.toml"
    bad.write_text(content)
    proc = subprocess.run([sys.executable, "-m", "halfcar_mj", "validate", "--params", str(bad)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stdout == ""
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and str(bad) in lines[0]


@pytest.mark.parametrize("vehicle", ["quarter", "pitch", "roll", "full"])
def test_every_vehicle_passes_on_its_defaults(vehicle):
    from halfcar_mj.params import params_class

    v = validate(params_class(vehicle)())
    assert v.ok, v.table()
    assert {c.number for c in v.checks} == {1, 2, 3, 4, 5, 6, 7}


@pytest.mark.slow
@pytest.mark.parametrize("vehicle", ["quarter", "roll", "full"])
@pytest.mark.parametrize("damped, bars", [(False, False), (True, True)])
def test_random_vehicles_of_the_family_pass_every_check(vehicle, damped, bars):
    @given(family(vehicle, damped=damped, bars=bars))
    @settings(max_examples=2)
    def check(p):
        v = validate(p)
        assert v.ok, v.table()

    check()


@pytest.mark.parametrize("vehicle", ["quarter", "roll", "full"])
def test_validate_cli_per_vehicle(vehicle):
    proc = subprocess.run([sys.executable, "-m", "halfcar_mj", "validate", "--vehicle", vehicle],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "all 11 checks pass" in proc.stdout and proc.stderr == ""


def test_validate_cli_refuses_a_field_of_another_vehicle(tmp_path):
    bad = tmp_path / "p.toml"
    bad.write_text("roll_inertia = 400.0\n")
    proc = subprocess.run([sys.executable, "-m", "halfcar_mj", "validate", "--vehicle",
                           "quarter", "--params", str(bad)], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    line = proc.stderr.strip()
    assert len(line.splitlines()) == 1 and "roll_inertia" in line and "roll vehicle" in line
