"""A road file named in [road] ``path`` is found from the scenario file's folder.

The road kinds that read files are not on this branch: a fake kind stands in
for them (the resolution is kind-agnostic), recording what reaches road.make.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from halfcar_mj import road
from halfcar_mj.errors import ScenarioError
from halfcar_mj.scenario import load_scenario, parse_scenario

_MAKE = road.make


@pytest.fixture
def fake_kind(monkeypatch):
    """road.make with a kind ``"fake"`` that takes ``path`` and builds the default bump."""
    seen: list[dict] = []

    def make(kind, **options):
        if kind != "fake":
            return _MAKE(kind, **options)
        seen.append(dict(options))
        return _MAKE("bump")

    monkeypatch.setattr(road, "make", make)
    return seen


def _scenario(folder: Path, path_text: str) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    file = folder / "s.toml"
    file.write_text(f"[road]\nkind = 'fake'\npath = {path_text!r}\n")
    return file


def test_relative_path_is_taken_from_the_scenario_folder(tmp_path, monkeypatch, fake_kind):
    data = tmp_path / "cases" / "roads" / "r.csv"
    data.parent.mkdir(parents=True)
    data.write_text("0,0\n")
    file = _scenario(tmp_path / "cases", "roads/r.csv")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)  # the working folder must not matter
    sc = load_scenario(str(file))
    assert sc.road_spec["path"] == str(data)
    assert Path(sc.road_spec["path"]).is_absolute()
    assert fake_kind[-1] == {"path": str(data)}


def test_absolute_path_is_kept(tmp_path, fake_kind):
    data = tmp_path / "r.csv"
    data.write_text("0,0\n")
    sc = load_scenario(str(_scenario(tmp_path / "x", str(data))))
    assert sc.road_spec["path"] == str(data)


def test_missing_road_file_is_refused_in_one_line_with_the_resolved_path(tmp_path, fake_kind):
    file = _scenario(tmp_path / "cases", "roads/none.csv")
    with pytest.raises(ScenarioError) as exc:
        load_scenario(str(file))
    msg = str(exc.value)
    assert "\n" not in msg
    assert msg.startswith(f"{file}: [road] path = 'roads/none.csv' names no file")
    assert str(tmp_path / "cases" / "roads" / "none.csv") in msg
    assert fake_kind == []  # refused before the road is built


def test_a_mapping_takes_its_folder_from_base_dir_or_the_working_folder(
        tmp_path, monkeypatch, fake_kind):
    (tmp_path / "r.csv").write_text("0,0\n")
    table = {"road": {"kind": "fake", "path": "r.csv"}}
    sc = parse_scenario(table, base_dir=tmp_path)
    assert sc.road_spec["path"] == str(tmp_path / "r.csv")
    monkeypatch.chdir(tmp_path)
    assert parse_scenario(table).road_spec["path"] == str(tmp_path / "r.csv")
    monkeypatch.chdir(tmp_path.parent)
    with pytest.raises(ScenarioError, match=r"<dict>: \[road\] path = 'r.csv' names no file"):
        parse_scenario(table)


@pytest.mark.parametrize("value", [3, "", ["r.csv"]])
def test_path_must_be_a_non_empty_string(tmp_path, fake_kind, value):
    with pytest.raises(ScenarioError, match=r"\[road\] path must be a non-empty string"):
        parse_scenario({"road": {"kind": "fake", "path": value}}, base_dir=tmp_path)


def test_a_sweep_finds_its_scenario_and_that_scenario_its_road_file(
        tmp_path, monkeypatch, fake_kind):
    from halfcar_mj.sweep import load_sweep

    data = tmp_path / "study" / "cases" / "roads" / "r.csv"
    data.parent.mkdir(parents=True)
    data.write_text("0,0\n")
    _scenario(tmp_path / "study" / "cases", "roads/r.csv")
    sweep_file = tmp_path / "study" / "sw.toml"
    sweep_file.write_text('scenario = "cases/s.toml"\ncontrollers = ["passive"]\n')
    monkeypatch.chdir(tmp_path)  # neither the sweep's nor the scenario's folder
    sw = load_sweep(sweep_file)
    assert sw.scenario.road_spec["path"] == str(data)


def test_a_profile_road_file_next_to_the_scenario_loads_from_any_folder(tmp_path, monkeypatch):
    """The real file kind (merged from main): the same resolution, then road.make reads it."""
    import shutil

    from halfcar_mj.road import files

    csv = files.EXAMPLE_DIR / files.EXAMPLE_FILES["profile"]
    folder = tmp_path / "cases"
    (folder / "roads").mkdir(parents=True)
    shutil.copy(csv, folder / "roads" / "r.csv")
    (folder / "s.toml").write_text("speed = 20.0\nduration = 2.0\n[road]\nkind = 'profile'\n"
                                   "path = 'roads/r.csv'\n")
    monkeypatch.chdir(tmp_path)
    sc = load_scenario("cases/s.toml")
    assert sc.road_spec["path"] == str(tmp_path / "cases" / "roads" / "r.csv")
    got, ref = sc.road(), road.make("profile", path=str(csv))
    assert got.name == "profile:r.csv"  # the copy next to the scenario was read
    assert np.array_equal(got.s, ref.s) and np.array_equal(got.z, ref.z)
    assert np.array_equal(got.track_z("right"), ref.track_z("right"))
