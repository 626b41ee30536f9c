import dataclasses
import math

import pytest

from halfcar_mj import ParameterError, VehicleParams
from halfcar_mj.params import GRAVITY


def test_defaults_are_seed_table_2():
    p = VehicleParams()
    assert (p.body_mass, p.pitch_inertia) == (1300.0, 2000.0)
    assert p.front_unsprung_mass == p.rear_unsprung_mass == 150.0
    assert p.front_spring_stiffness == p.rear_spring_stiffness == 20000.0
    assert p.front_damping == p.rear_damping == 1500.0
    assert p.front_tire_stiffness == p.rear_tire_stiffness == 150000.0
    assert p.front_tire_damping == p.rear_tire_damping == 0.0
    assert (p.cg_to_front, p.cg_to_rear) == (1.0, 1.5)
    VehicleParams(front_tire_damping=7020.0, rear_tire_damping=7020.0)


def test_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        VehicleParams().body_mass = 1.0


def test_static_loads_balance_weight_and_pitch():
    p = VehicleParams()
    sf, sr = p.static_suspension_load
    assert math.isclose(sf + sr, p.body_mass * GRAVITY)
    assert math.isclose(p.cg_to_front * sf, p.cg_to_rear * sr)
    tf, tr = p.static_tire_load
    assert math.isclose(tf + tr, (p.body_mass + 300.0) * GRAVITY)


@pytest.mark.parametrize(
    "field, value, rule",
    [
        ("body_mass", 0.0, "> 0"),
        ("pitch_inertia", -1.0, "> 0"),
        ("front_unsprung_mass", float("nan"), "finite"),
        ("rear_tire_stiffness", float("inf"), "finite"),
        ("cg_to_rear", 0.0, "> 0"),
        ("front_damping", -0.1, ">= 0"),
        ("rear_tire_damping", -5.0, ">= 0"),
        ("front_spring_stiffness", "stiff", "number"),
        ("body_mass", True, "number"),
    ],
)
def test_bad_values_name_the_field(field, value, rule):
    with pytest.raises(ParameterError) as exc:
        VehicleParams(**{field: value})
    msg = str(exc.value)
    assert field in msg and rule in msg and "\n" not in msg


def test_from_dict_refuses_unknown_keys():
    with pytest.raises(ParameterError, match="unknown .*field 'mass'"):
        VehicleParams.from_dict({"mass": 3.0})
    with pytest.raises(ParameterError, match="unknown VehicleParams field"):
        VehicleParams().replace(wheel_mass=3.0)


def test_from_file_toml_and_json(tmp_path):
    (tmp_path / "a.toml").write_text("[vehicle]\nbody_mass = 1400.0\n")
    (tmp_path / "b.json").write_text('{"cg_to_front": 1.2}')
    assert VehicleParams.from_file(tmp_path / "a.toml").body_mass == 1400.0
    assert VehicleParams.from_file(tmp_path / "b.json").cg_to_front == 1.2
    (tmp_path / "c.toml").write_text("body_mass = [")
    with pytest.raises(ParameterError, match="not valid TOML"):
        VehicleParams.from_file(tmp_path / "c.toml")
    with pytest.raises(ParameterError, match="cannot read"):
        VehicleParams.from_file(tmp_path / "missing.toml")


def test_the_version_has_one_source():
    import tomllib
    from pathlib import Path

    import halfcar_mj

    pyproject = tomllib.loads((Path(__file__).parents[2] / "pyproject.toml").read_text())
    assert halfcar_mj.__version__ == pyproject["project"]["version"]
    init = (Path(halfcar_mj.__file__)).read_text()
    assert pyproject["project"]["version"] not in init
