"""The foundation's proof: the MuJoCo model equals the analytic model (checks 1-7).

Cost: one ``validate`` is 3-9 s here, almost all of it the ``solve_ivp``
reference of check 5. Each default vehicle is validated once, by the CLI
(``halfcar validate --vehicle V --json``, a module-scoped cache): the CLI tests
and the per-vehicle test read the same run, and the seed's in-process run is
compared with it. The hypothesis-drawn vehicles are the slow cross-checks.
"""

import functools
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from hypothesis import given, settings

from halfcar_mj import VehicleParams
from halfcar_mj.validate import validate
from tests.conftest import family, vehicles

_TMP = tempfile.TemporaryDirectory(prefix="validate-cli-")


@functools.cache
def _cli(vehicle: str) -> tuple[subprocess.CompletedProcess, dict]:
    """``halfcar validate [--vehicle V] --json`` once per vehicle: (process, its JSON).

    The pitch car runs without ``--vehicle``: it is the command's default.
    """
    out = Path(_TMP.name) / f"{vehicle}.json"
    which = [] if vehicle == "pitch" else ["--vehicle", vehicle]
    proc = subprocess.run([sys.executable, "-m", "halfcar_mj", "validate", *which,
                           "--json", str(out)], capture_output=True, text=True, timeout=300)
    return proc, (json.loads(out.read_text()) if out.exists() else {})


@functools.cache
def _seed(tire_damping: float):
    p = VehicleParams(front_tire_damping=tire_damping, rear_tire_damping=tire_damping)
    return validate(p)


@pytest.mark.parametrize("tire_damping", [0.0, 7020.0])
def test_seed_parameters_pass_every_check(tire_damping):
    v = _seed(tire_damping)
    assert {c.number for c in v.checks} == {1, 2, 3, 4, 5, 6, 7}
    failed = [c for c in v.checks if not c.passed]
    assert not failed, v.table()


def test_the_cli_reports_the_in_process_checks():
    # the seed's Table 2 is the pitch car's defaults (tire damping 0)
    _, data = _cli("pitch")
    here = _seed(0.0).to_dict()["checks"]
    assert [(c["number"], c["name"], c["bound"], c["passed"]) for c in data["checks"]] == \
        [(c["number"], c["name"], c["bound"], c["passed"]) for c in here]
    for a, b in zip(data["checks"], here, strict=True):  # another process: same numbers
        assert a["error"] == pytest.approx(b["error"], rel=1e-6, abs=1e-15), a["name"]


@pytest.mark.slow
@given(vehicles(tire_damping=False))
@settings(max_examples=4)
def test_random_vehicles_pass_every_check_undamped_tires(p):
    v = validate(p)
    assert v.ok, v.table()


@pytest.mark.slow
@given(vehicles(tire_damping=True))
@settings(max_examples=4)
def test_random_vehicles_pass_every_check_damped_tires(p):
    v = validate(p)
    assert v.ok, v.table()


def test_validate_cli():
    proc, data = _cli("pitch")
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    assert "all 11 checks pass" in proc.stdout
    assert data["ok"] and len(data["checks"]) == 11


@pytest.mark.parametrize(
    "content, needle",
    [("sprung_mass = -3.0\n", "sprung_mass"), ("wheel = 3\n", "wheel"),
     ("sprung_mass = [", "TOML")],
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

    _, data = _cli(vehicle)
    assert data["vehicle"] == vehicle and data["params"] == params_class(vehicle)().to_dict()
    assert data["ok"], data["checks"]
    assert all(c["passed"] for c in data["checks"])
    assert {c["number"] for c in data["checks"]} == {1, 2, 3, 4, 5, 6, 7}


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
    proc, _ = _cli(vehicle)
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
