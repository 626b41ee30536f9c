"""The one validation and parsing layer: _checks helpers, the JSON encoder, old names."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from halfcar_mj import _checks, _io
from halfcar_mj.errors import ParameterError, ScenarioError
from halfcar_mj.scenario import load_scenario, parse_scenario

FLAT = {"kind": "flat"}


# ------------------------------------------------------------------ _checks


def test_keys_names_the_closest_valid_key():
    with pytest.raises(ScenarioError) as exc:
        _checks.keys("f.toml: [model]", {"timestep": 1, "integrater": 2},
                     ("timestep", "integrator"), error=ScenarioError)
    assert str(exc.value) == ("f.toml: [model] unknown key 'integrater'; expected one of "
                              "integrator, timestep; did you mean 'integrator'?")
    _checks.keys("x", {"timestep": 1}, ("timestep",))  # no error
    with pytest.raises(ParameterError, match=r"^unknown key 'zzz'; expected one of a, b$"):
        _checks.keys("", {"zzz": 1}, ("b", "a"))


def test_keys_hint_replaces_the_suggestion():
    with pytest.raises(ParameterError) as exc:
        _checks.keys("w", {"roll_inertia": 1}, ("pitch_inertia",), what="field",
                     hint=lambda k: " (a field of the roll vehicle)")
    assert str(exc.value).endswith("(a field of the roll vehicle); expected one of "
                                   "pitch_inertia")


@pytest.mark.parametrize(("text", "where"), [
    ("a = 1\nb = =\n", "at line 2, column 5 (Invalid value)"),
    ("a = 1\na = 2\n", "at line 2, column 6 (Cannot overwrite a value)"),
    ("a = [\n", "at the end of the document"),
])
def test_read_toml_has_one_wording_with_line_and_column(tmp_path, text, where):
    path = tmp_path / "f.toml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as exc:
        _checks.read_toml(path, "a scenario file", error=ScenarioError)
    msg = str(exc.value)
    assert msg.startswith(f"{path}: not valid TOML {where}")
    assert msg.endswith("; expected a scenario file") and "\n" not in msg


def test_read_toml_reports_a_missing_file(tmp_path):
    with pytest.raises(ParameterError, match=r"none\.toml: cannot read \(No such file"):
        _checks.read_toml(tmp_path / "none.toml")
    (tmp_path / "ok.toml").write_text("a = 1\n")
    assert _checks.read_toml(tmp_path / "ok.toml") == {"a": 1}


def test_real_string_table():
    assert _checks.real("x", np.float32(2.5)) == 2.5
    assert isinstance(_checks.real("x", 3), float)
    for bad in (None, True, "1", math.nan):
        with pytest.raises(ParameterError, match="x must be a finite number"):
            _checks.real("x", bad)
    with pytest.raises(ParameterError, match=r"^x must be > 0 s, got 0\.0$"):
        _checks.real("x", 0.0, "s", low=0.0, strict=True)
    assert _checks.string("s", "") == ""
    with pytest.raises(ParameterError, match="^s must be a non-empty string, got ''$"):
        _checks.string("s", "", empty=False)
    with pytest.raises(ParameterError, match="^s must be a string, got 3$"):
        _checks.string("s", 3)
    assert _checks.table("t", {"a": 1}) == {"a": 1}
    with pytest.raises(ParameterError, match=r"^\[t\] must be a table, got \[1\]$"):
        _checks.table("[t]", [1])


def test_show_cuts_at_the_width_asked_and_stays_on_one_line():
    long = list(range(100))
    assert len(_checks.show(long)) == 80 and _checks.show(long).endswith("...")
    assert len(_checks.show(long, width=120)) == 120
    assert "\n" not in _checks.show({"a": "x" * 10, "b": [1, 2]})
    assert _checks.show(np.array([1.0, 2.0])) == "[1., 2.]"
    assert _checks.show("a  b") == "'a  b'"  # a string is shown as given


# ------------------------------------------------------------------ JSON


def test_json_text_forms():
    data = {"b": np.float64(1.5), "a": np.arange(2), "c": np.int64(3)}
    text = _io.json_text(data)
    assert text.endswith("}\n") and json.loads(text) == {"b": 1.5, "a": [0, 1], "c": 3}
    assert _io.json_text({"b": 1, "a": [1, 2]}, compact=True) == '{"b":1,"a":[1,2]}'
    assert _io.json_text({"b": 1, "a": 2}, canonical=True) == '{"a":2,"b":1}'
    with pytest.raises(ValueError):
        _io.json_text({"x": math.nan})
    assert _io.json_text({"x": math.inf}, compact=True, allow_nan=True) == '{"x":Infinity}'


def test_canonical_json_is_what_the_run_keys_hash():
    from halfcar_mj.sweep.spec import canonical

    obj = {"z": [1.0, {"b": 2, "a": "é"}], "a": None}
    assert canonical(obj) == json.dumps(obj, sort_keys=True, separators=(",", ":"),
                                        allow_nan=False, default=str)


def test_write_json_is_atomic_and_indented(tmp_path):
    path = _io.write_json(tmp_path / "o.json", {"a": np.float64(0.25)})
    assert path.read_text() == '{\n  "a": 0.25\n}\n'


# ------------------------------------------------------------------ old names in files


def test_a_vehicle_table_with_body_mass_warns_and_reads_sprung_mass(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text("[vehicle]\ntype = 'full'\nbody_mass = 1500.0\n[road]\nkind = 'flat'\n")
    with pytest.warns(DeprecationWarning, match=r"\[vehicle\]: body_mass is deprecated; "
                                                "write sprung_mass"):
        sc = load_scenario(str(path))
    assert sc.vehicle.sprung_mass == 1500.0
    assert sc == parse_scenario({"vehicle": {"type": "full", "sprung_mass": 1500.0},
                                 "road": FLAT}, source=str(path))


def test_a_sweep_axis_named_body_mass_warns_and_defines_the_same_runs():
    from halfcar_mj.sweep import expand, parse_sweep

    def sweep(name):
        return {"scenario": "seed", "controllers": ["passive"], "duration": 0.2,
                "grid": {name: {"relative": [-0.1, 0.1]}},
                "monte_carlo": {"samples": 2, "cg_to_front": {"relative": 0.1}}}

    new = parse_sweep(sweep("sprung_mass"))
    with pytest.warns(DeprecationWarning, match=r"\[grid\]: body_mass is deprecated"):
        old = parse_sweep(sweep("body_mass"))
    assert list(old.grid) == list(new.grid) == ["sprung_mass"]
    assert old.definition_hash == new.definition_hash
    specs_old, specs_new = expand(old), expand(new)
    assert [s["key"] for s in specs_old] == [s["key"] for s in specs_new]
    assert {s["params"]["sprung_mass"] for s in specs_new} == {1300.0 * 0.9, 1300.0 * 1.1}
    assert all("body_mass" not in s["params"] for s in specs_new)


def test_run_keys_hash_the_old_name_so_stored_runs_resume():
    from halfcar_mj.sweep import expand, parse_sweep
    from halfcar_mj.sweep.spec import canonical, run_key, stored_names

    spec = expand(parse_sweep({"scenario": "seed", "controllers": ["lqr"],
                               "duration": 0.2}))[0]
    assert stored_names(spec["params"], "pitch")["body_mass"] == 1300.0
    assert stored_names({"sprung_mass": 300.0}, "quarter") == {"sprung_mass": 300.0}
    # The key is the one of the spec written with the old name.
    old = {k: spec[k] for k in ("scenario", "params", "design_params", "controller",
                                "controller_options", "speed", "road", "duration")}
    for part in ("params", "design_params"):
        old[part] = stored_names(old[part], "pitch")
    old["scenario"] = {**old["scenario"],
                       "vehicle": stored_names(old["scenario"]["vehicle"], "pitch")}
    old["version"] = spec["version"]
    import hashlib

    assert run_key(spec) == hashlib.sha256(canonical(old).encode()).hexdigest()
