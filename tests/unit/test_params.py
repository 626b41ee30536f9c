import dataclasses
import math

import pytest

from halfcar_mj import ParameterError, VehicleParams
from halfcar_mj.params import GRAVITY


def test_defaults_are_seed_table_2():
    p = VehicleParams()
    assert (p.sprung_mass, p.pitch_inertia) == (1300.0, 2000.0)
    assert p.front_unsprung_mass == p.rear_unsprung_mass == 150.0
    assert p.front_spring_stiffness == p.rear_spring_stiffness == 20000.0
    assert p.front_damping == p.rear_damping == 1500.0
    assert p.front_tire_stiffness == p.rear_tire_stiffness == 150000.0
    assert p.front_tire_damping == p.rear_tire_damping == 0.0
    assert (p.cg_to_front, p.cg_to_rear) == (1.0, 1.5)
    VehicleParams(front_tire_damping=7020.0, rear_tire_damping=7020.0)


def test_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        VehicleParams().sprung_mass = 1.0


def test_static_loads_balance_weight_and_pitch():
    p = VehicleParams()
    sf, sr = p.static_suspension_load
    assert math.isclose(sf + sr, p.sprung_mass * GRAVITY)
    assert math.isclose(p.cg_to_front * sf, p.cg_to_rear * sr)
    tf, tr = p.static_tire_load
    assert math.isclose(tf + tr, (p.sprung_mass + 300.0) * GRAVITY)


@pytest.mark.parametrize(
    "field, value, rule",
    [
        ("sprung_mass", 0.0, "> 0"),
        ("pitch_inertia", -1.0, "> 0"),
        ("front_unsprung_mass", float("nan"), "finite"),
        ("rear_tire_stiffness", float("inf"), "finite"),
        ("cg_to_rear", 0.0, "> 0"),
        ("front_damping", -0.1, ">= 0"),
        ("rear_tire_damping", -5.0, ">= 0"),
        ("front_spring_stiffness", "stiff", "number"),
        ("sprung_mass", True, "number"),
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
    (tmp_path / "a.toml").write_text("[vehicle]\nsprung_mass = 1400.0\n")
    (tmp_path / "b.json").write_text('{"cg_to_front": 1.2}')
    assert VehicleParams.from_file(tmp_path / "a.toml").sprung_mass == 1400.0
    assert VehicleParams.from_file(tmp_path / "b.json").cg_to_front == 1.2
    (tmp_path / "c.toml").write_text("sprung_mass = [")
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


# ------------------------------------------------------------- one name per fact


@pytest.mark.parametrize("cls", ["VehicleParams", "RollCarParams", "FullCarParams"])
def test_body_mass_is_the_deprecated_name_of_sprung_mass(cls, tmp_path):
    from halfcar_mj import params

    c = getattr(params, cls)
    with pytest.warns(DeprecationWarning, match=f"{cls}: body_mass is deprecated; write "
                                                 "sprung_mass"):
        p = c(body_mass=1111.0)
    assert p.sprung_mass == 1111.0 and p == c(sprung_mass=1111.0)
    with pytest.warns(DeprecationWarning, match="body_mass is deprecated; use sprung_mass"):
        assert p.body_mass == 1111.0
    with pytest.warns(DeprecationWarning, match="replace: body_mass is deprecated"):
        assert p.replace(body_mass=900.0).sprung_mass == 900.0
    (tmp_path / "v.toml").write_text("[vehicle]\nbody_mass = 1400.0\n")
    with pytest.warns(DeprecationWarning, match=r"v\.toml: body_mass is deprecated"):
        assert c.from_file(tmp_path / "v.toml").sprung_mass == 1400.0
    with pytest.raises(ParameterError, match="body_mass and sprung_mass are the same field"):
        c.from_dict({"body_mass": 1.0, "sprung_mass": 2.0})
    assert "body_mass" not in p.to_dict() and "sprung_mass" in c.UNITS


def test_the_quarter_car_has_no_old_name():
    from halfcar_mj.params import QuarterCarParams

    with pytest.raises(TypeError):
        QuarterCarParams(body_mass=300.0)
    with pytest.raises(ParameterError, match="unknown QuarterCarParams field 'body_mass'"):
        QuarterCarParams.from_dict({"body_mass": 300.0})


def test_params_or_default():
    from halfcar_mj.params import FullCarParams, params_or_default

    assert params_or_default(None) == VehicleParams()
    full = FullCarParams(sprung_mass=1500.0)
    assert params_or_default(full) is full


@pytest.mark.parametrize("vehicle", ["quarter", "pitch", "roll", "full"])
def test_static_loads_of_every_vehicle_carry_its_weight(vehicle):
    from halfcar_mj.params import default_params
    from halfcar_mj.vehicles import layout

    p = default_params(vehicle).replace(sprung_mass=1234.5)
    lay = layout(p)
    susp, tire = p.static_suspension_load, p.static_tire_load
    assert len(susp) == len(tire) == lay.n_corners
    assert math.isclose(sum(susp), 1234.5 * GRAVITY)
    unsprung = sum(c.unsprung_mass for c in lay.corners)
    assert math.isclose(sum(tire), (1234.5 + unsprung) * GRAVITY)
    # The body is level at rest: the loads have no moment about the CG.
    assert abs(sum(s * c.x for s, c in zip(susp, lay.corners))) < 1e-9 * sum(susp)
    assert abs(sum(s * c.y for s, c in zip(susp, lay.corners))) < 1e-9 * sum(susp)


def test_wheelbase_is_written_once():
    from halfcar_mj.params import FullCarParams

    for p in (VehicleParams(cg_to_front=1.1, cg_to_rear=1.6),
              FullCarParams(cg_to_front=1.1, cg_to_rear=1.6)):
        assert p.wheelbase == 1.1 + 1.6
    assert VehicleParams.wheelbase is FullCarParams.wheelbase  # one property, shared


def test_a_json_parameter_file_error_names_line_and_column(tmp_path):
    (tmp_path / "b.json").write_text('{"cg_to_front": 1.2,\n "x": }')
    with pytest.raises(ParameterError,
                       match=r"b\.json: not valid JSON at line 2, column 7 \(Expecting value\)"):
        VehicleParams.from_file(tmp_path / "b.json")
    (tmp_path / "l.json").write_text("[1, 2]")
    with pytest.raises(ParameterError, match=r"l\.json: expected a parameter file"):
        VehicleParams.from_file(tmp_path / "l.json")
