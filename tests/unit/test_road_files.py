"""Tests of the road files: [road] kind = "crg" (OpenCRG) and kind = "profile" (CSV/NPZ)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from halfcar_mj import road, simulate
from halfcar_mj.errors import ParameterError
from halfcar_mj.road import files

CSV = files.EXAMPLE_DIR / files.EXAMPLE_FILES["profile"]
CRG = files.EXAMPLE_DIR / files.EXAMPLE_FILES["crg"]
WIDTH = files.EXAMPLE_ROAD["track_width"]


@pytest.fixture(scope="module")
def generated() -> road.RoadProfile:
    return files.example_road()


def _refused(pattern: str, call, *args, **kwargs) -> str:
    """Run ``call``, expect a one-line ParameterError matching ``pattern``; its message."""
    with pytest.raises(ParameterError, match=pattern) as info:
        call(*args, **kwargs)
    text = str(info.value)
    assert "\n" not in text
    return text


def _write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


# ---------------------------------------------------------------- shipped examples


def test_example_road_is_the_stated_iso_road(generated) -> None:
    assert generated.info["road_class"] == "C" and generated.info["seed"] == 8608
    assert generated.length == pytest.approx(200.0) and generated.ds == 0.05
    assert generated.is_two_track


def test_example_csv_reads_back_the_generated_road(generated) -> None:
    back = road.make("profile", path=CSV)
    assert back.is_two_track and back.z.size == generated.z.size
    assert back.ds == generated.ds and back.s0 == generated.s0
    # The CSV holds 9 significant digits: each height within half a unit of the 9th.
    for track in ("left", "right"):
        np.testing.assert_allclose(back.track_z(track), generated.track_z(track),
                                   rtol=5e-9, atol=1e-15)
    assert np.abs(back.z - generated.z).max() > 0.0  # it really went through text


def test_example_crg_reads_back_the_generated_road(generated) -> None:
    back = road.make("crg", path=str(CRG), track_width=WIDTH)
    assert back.is_two_track and back.ds == generated.ds and back.s0 == generated.s0
    for track in ("left", "right"):  # KDBI is float64; only the bilinear evaluation rounds
        np.testing.assert_allclose(back.track_z(track), generated.track_z(track),
                                   rtol=0.0, atol=1e-14)
    centre = road.make("crg", path=CRG)  # one track on the reference line: the mean
    assert not centre.is_two_track
    np.testing.assert_allclose(centre.z, generated.track_z("center"), rtol=0.0, atol=1e-14)
    # Off the written sections the surface is bilinear between the tracks.
    left_shifted = road.make("crg", path=CRG, track_width=1.0, offset=0.5)
    np.testing.assert_allclose(left_shifted.z, generated.z_left, atol=1e-14)


def test_script_writes_the_shipped_files(tmp_path, generated) -> None:
    script = Path(__file__).resolve().parents[2] / "scripts" / "make_road_files"
    namespace: dict = {"__name__": "make_road_files"}
    exec(compile(script.read_text(encoding="utf-8"), str(script), "exec"), namespace)
    assert namespace["main"]([str(tmp_path)]) == 0
    assert (tmp_path / CSV.name).read_bytes() == CSV.read_bytes()
    crg = road.make("crg", path=tmp_path / CRG.name, track_width=WIDTH)
    assert np.array_equal(crg.z, road.make("crg", path=CRG, track_width=WIDTH).z)


@pytest.mark.parametrize("kind", ["profile", "crg"])
def test_info_rebuilds_the_road(kind: str) -> None:
    options = {"path": str(CSV)} if kind == "profile" else {"path": str(CRG),
                                                             "track_width": WIDTH}
    profile = road.make(kind, **options)
    assert profile.info["kind"] == kind
    json.dumps(profile.info)
    assert road.make(**profile.info) == profile


def test_road_options_of_the_file_kinds() -> None:
    assert road.road_options("profile") == ("path", "ds")
    assert road.road_options("crg") == ("path", "track_width", "offset")
    _refused(r"road kind 'profile' needs option 'path'", road.make, "profile")
    _refused(r"unknown option 'file' for road kind 'crg'", road.make, "crg", file="x.crg")


# ---------------------------------------------------------------- profile tables


def test_npz_round_trip_is_exact(tmp_path, generated) -> None:
    path = files.write_profile(generated, tmp_path / "road.npz")
    back = road.read_profile(path)
    assert back.ds == generated.ds and back.s0 == generated.s0
    assert np.array_equal(back.z_left, generated.z_left)
    assert np.array_equal(back.track_z("right"), generated.track_z("right"))


def test_one_height_column_gives_equal_tracks(tmp_path) -> None:
    bump = road.speed_bump(s0=-5.0, length=40.0)
    for name in ("bump.csv", "bump.npz"):
        back = road.read_profile(files.write_profile(bump, tmp_path / name))
        assert not back.is_two_track and back.s0 == -5.0
        np.testing.assert_allclose(back.z, bump.z, rtol=5e-9, atol=1e-15)
        assert np.array_equal(back.track_z("right"), back.z)
        assert back.name == f"profile:{name}"


def test_csv_with_comments_and_spaces(tmp_path) -> None:
    path = _write(tmp_path / "r.csv", "# measured\n\n s , z \n0, 0\n0.5,0.01\n# gap\n1.0,0.02\n")
    back = road.read_profile(path)
    assert back.ds == 0.5 and np.allclose(back.z, [0.0, 0.01, 0.02])


def test_small_spacing_noise_is_uniform_but_beyond_tolerance_is_refused(tmp_path) -> None:
    s = np.arange(11) * 0.1
    _write(tmp_path / "ok.csv", "s,z\n" + "".join(f"{v + 1e-6 * (i % 2):.9f},0\n"
                                                  for i, v in enumerate(s)))
    assert road.read_profile(tmp_path / "ok.csv").ds == pytest.approx(0.1)
    s_bad = s.copy()
    s_bad[4] += 0.003  # 3 % of a cell
    rows = "".join(f"{float(v)!r},{float(v)!r}\n" for v in s_bad)  # z = s
    path = _write(tmp_path / "bad.csv", "s,z\n" + rows)
    text = _refused(r"bad\.csv: s must be uniformly spaced .* s = 0\.403 m at data row 5",
                    road.read_profile, path)
    assert "ds" in text
    resampled = road.read_profile(path, ds=0.05)
    assert resampled.ds == 0.05 and resampled.s0 == 0.0 and resampled.z.size == 21
    np.testing.assert_allclose(resampled.z, resampled.s, atol=1e-15)  # z = s is linear
    assert resampled.info["ds"] == 0.05


@pytest.mark.parametrize(
    ("name", "text", "pattern"),
    [
        ("cols.csv", "s,height\n0,0\n1,0\n",
         r"cols\.csv: columns must be s,z or s,z_left,z_right .*got s,height"),
        ("three.csv", "s,z_left\n0,0\n1,0\n", r"three\.csv: columns must be .*got s,z_left"),
        ("empty.csv", "# nothing\n", r"empty\.csv: no header line, expected s,z or"),
        ("short.csv", "s,z\n0,0\n", r"short\.csv: the road has 1 rows, expected at least 2"),
        ("width.csv", "s,z\n0,0,1\n1,0,1\n", r"width\.csv: .*(expected 2 numbers|rows have 3)"),
        ("text.csv", "s,z\n0,0\n1,abc\n", r"text\.csv: .*abc.*expected 2 numbers per row: s,z"),
        ("back.csv", "s,z\n0,0\n1,0\n0.5,0\n",
         r"back\.csv: s must increase from row to row, got s = 0\.5 m at data row 3 after 1 m"),
        ("same.csv", "s,z\n0,0\n1,0\n1,0\n", r"same\.csv: s must increase .*s = 1 m at data row 3"),
        ("nan.csv", "s,z_left,z_right\n0,0,0\n1,0,nan\n2,0,0\n",
         r"nan\.csv: z_right is nan at s = 1 m \(data row 2\), expected a finite number in m"),
        ("inf.csv", "s,z\n0,0\ninf,0\n",
         r"inf\.csv: s is inf at data row 2, expected a finite number in m"),
    ],
)
def test_bad_csv_files_are_refused_in_one_line(tmp_path, name, text, pattern) -> None:
    _refused(pattern, road.make, "profile", path=_write(tmp_path / name, text))


def test_bad_npz_files_are_refused_in_one_line(tmp_path) -> None:
    np.savez(tmp_path / "keys.npz", s=np.arange(3.0), height=np.zeros(3))
    _refused(r"keys\.npz: columns must be s,z or s,z_left,z_right .*got s,height",
             road.read_profile, tmp_path / "keys.npz")
    np.savez(tmp_path / "len.npz", s=np.arange(3.0), z=np.zeros(4))
    _refused(r"len\.npz: array z must have the length of s \(3\), got 4",
             road.read_profile, tmp_path / "len.npz")
    np.savez(tmp_path / "nan.npz", s=np.arange(3.0), z=np.array([0.0, np.nan, 0.0]))
    _refused(r"nan\.npz: z is nan at s = 1 m \(data row 2\)", road.read_profile,
             tmp_path / "nan.npz")
    _write(tmp_path / "junk.npz", "not a zip")
    _refused(r"junk\.npz: not a readable \.npz file", road.read_profile, tmp_path / "junk.npz")
    (tmp_path / "binary.csv").write_bytes(b"\xff\xfe\x00garbage")
    _refused(r"binary\.csv: not a UTF-8 text \(CSV\) file", road.read_profile,
             tmp_path / "binary.csv")


def test_missing_file_wrong_suffix_and_bad_ds(tmp_path) -> None:
    _refused(r"path must name an existing road file, got '.*nowhere\.csv'",
             road.make, "profile", path=str(tmp_path / "nowhere.csv"))
    _refused(r"path must name an existing road file", road.make, "crg",
             path=tmp_path / "nowhere.crg")
    _refused(r"path must end in \.csv or \.npz, got '.*road\.txt'", road.read_profile,
             _write(tmp_path / "road.txt", "s,z\n0,0\n1,0\n"))
    _refused(r"path must be a file path \(str\), got 3\.0", road.make, "profile", path=3.0)
    _refused(r"ds must be > 0 m, got 0\.0", road.read_profile, CSV, ds=0.0)
    _refused(r"at most \d+ samples per track", road.read_profile, CSV, ds=1e-6)


# ---------------------------------------------------------------- OpenCRG


def test_crg_tracks_outside_the_road_and_bad_options() -> None:
    _refused(r"iso8608-C-8608\.crg: the left track at v = 2 m .* must lie on the road's long "
             r"sections v = -1\.5\.\.1\.5 m", road.make, "crg", path=CRG, track_width=4.0)
    _refused(r"the right track at v = -1\.6 m", road.make, "crg", path=CRG, track_width=1.5,
             offset=-0.85)
    _refused(r"track_width must be > 0 m, got -1\.0", road.read_crg, CRG,
             track_width=-1.0)


def test_crg_unreadable_file_and_nan_hole(tmp_path) -> None:
    _refused(r"junk\.crg: not a readable OpenCRG file", road.read_crg,
             _write(tmp_path / "junk.crg", "hello\n"))
    holed = road.RoadProfile.two_track("holed", np.zeros(101), np.zeros(101), 0.1)
    path = files.write_crg(holed, tmp_path / "holed.crg", track_width=1.0)
    import pyopencrg

    crg = pyopencrg.read(str(path))
    z = crg.z.copy()
    z[40:45, 3:] = np.nan  # a hole under the left track only
    pyopencrg.CrgRoad(z, u_inc=0.1, v=crg.v).save(str(path), fmt="KDBI")
    _refused(r"holed\.crg: the left track at v = 0\.5 m has no height \(NaN\) at u = 4 m",
             road.read_crg, path, track_width=1.0)
    beside = road.read_crg(path, track_width=0.8, offset=-0.5)  # both wheels beside the hole
    assert beside.is_two_track and np.all(beside.z == 0.0)
    _refused(r"holed\.crg: the left track at v = 0\.1 m has no height", road.read_crg, path,
             track_width=0.8, offset=-0.3)  # the left wheel's cells touch the hole


# ---------------------------------------------------------------- simulate on the files


def _corner_roads(profile, result) -> np.ndarray:
    lay = result.layout
    names = [c.name for c in lay.corners]
    s = result.s_cg[:, None] + np.asarray(lay.corner_x)
    return road.track_heights(profile, s, road.corner_tracks(names))


@pytest.mark.parametrize("kind", ["profile", "crg"])
@pytest.mark.parametrize("scenario", ["seed", "iso-c-full"])  # pitch (one track), full (two)
def test_simulate_on_each_example_file(kind: str, scenario: str) -> None:
    options = {"path": CSV} if kind == "profile" else {"path": CRG, "track_width": WIDTH}
    profile = road.make(kind, **options)
    res = simulate("passive", scenario, duration=1.0, road=profile)
    assert np.all(np.isfinite(res.z_c_acc))
    np.testing.assert_allclose(res.road, _corner_roads(profile, res), atol=1e-8)
    assert np.abs(res.road).max() > 5e-3  # the class C road is really under the wheels
    if scenario == "iso-c-full":  # left and right wheels on different tracks
        assert np.abs(res.road[:, 0] - res.road[:, 1]).max() > 1e-3


def test_a_file_road_shorter_than_the_run_is_refused() -> None:
    profile = road.make("profile", path=CSV)
    _refused(r"the road covers s = 0\.\.200 m but the wheels travel s = .*\.\.20\d\.\d+ m",
             simulate, "passive", "iso-c-full", duration=10.0, road=profile)


def test_a_scenario_file_with_a_road_file(tmp_path) -> None:
    from halfcar_mj.errors import ScenarioError
    from halfcar_mj.scenario import load_scenario

    def scenario(duration: float) -> Path:
        return _write(tmp_path / f"crg-{duration:g}.toml", (
            f'name = "crg-full"\nspeed = 20.0\nduration = {duration}\n'
            f'[vehicle]\ntype = "full"\n'
            f'[road]\nkind = "crg"\npath = "{CRG.as_posix()}"\ntrack_width = {WIDTH}\n'))

    sc = load_scenario(scenario(2.0))
    assert sc.road() == road.make("crg", path=str(CRG), track_width=WIDTH)
    with pytest.raises(ScenarioError, match=r"the road covers s = 0\.\.200 m but the wheels "
                                            r"travel s = 3\.5\.\.246 m"):
        load_scenario(scenario(12.0))


def test_a_crg_road_of_a_two_track_car_gets_its_track_width(tmp_path) -> None:
    """Without track_width in [road], a roll or full car's crg road is sampled at the
    vehicle's own wheel paths (as an ISO 8608 road is), not on one track."""
    from halfcar_mj.params import default_params
    from halfcar_mj.scenario import load_scenario

    for vehicle in ("roll", "full"):
        path = _write(tmp_path / f"crg-{vehicle}.toml", (
            f'name = "crg-{vehicle}"\nspeed = 20.0\nduration = 2.0\n'
            f'[vehicle]\ntype = "{vehicle}"\n'
            f'[road]\nkind = "crg"\npath = "{CRG.as_posix()}"\n'))
        p = default_params(vehicle)
        width = getattr(p, "track_width", None) or p.front_track
        got = load_scenario(path).road()
        assert got == road.make("crg", path=str(CRG), track_width=width)
        assert not np.array_equal(got.z, got.z_right)
