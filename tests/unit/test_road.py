"""Tests of halfcar_mj.road: profiles, interpolation, wheel inputs, ISO 8608 spectra."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy import signal

from halfcar_mj import road
from halfcar_mj.errors import ParameterError

# ---------------------------------------------------------------- ISO 8608 spectrum

# The spectrum is checked with Welch's method on a 4 km road: 2**14-sample
# segments (328 m at ds = 0.02 m, 0.003 cycles/m resolution, so the n^-2 slope is
# resolved down to 0.05 cycles/m without window leakage) give ~23 overlapping
# segments, and the level is averaged over the ~650 frequency bins in
# 0.05-2 cycles/m. The random-phase method fixes each line's amplitude, so only
# the phases (segment-to-segment interference) scatter the estimate; two seeds
# per class show it does not hinge on one lucky draw. Measured: slope -1.999 and
# -2.000, level +0.2 % and +1.3 % of Gd(n0) (seeds 0 and 12345).
PSD_LENGTH = 4000.0
PSD_BAND = (0.05, 2.0)


def _welch_fit(profile: road.RoadProfile) -> tuple[float, float]:
    """(log-log slope, mean level Gd(n) (n/n0)^2 in m^3) over PSD_BAND."""
    f, pxx = signal.welch(profile.z, fs=1.0 / profile.ds, nperseg=2**14,
                          return_onesided=True, scaling="density")
    band = (f >= PSD_BAND[0]) & (f <= PSD_BAND[1])
    slope = np.polyfit(np.log10(f[band]), np.log10(pxx[band]), 1)[0]
    level = np.mean(pxx[band] * (f[band] / road.ISO8608_N0) ** 2)
    return float(slope), float(level)


@pytest.mark.parametrize("road_class", ["A", "C", "E"])
@pytest.mark.parametrize("seed", [0, 12345])
def test_iso8608_psd_slope_and_level(road_class: str, seed: int) -> None:
    profile = road.iso8608(road_class, seed, length=PSD_LENGTH)
    slope, level = _welch_fit(profile)
    assert slope == pytest.approx(-2.0, abs=0.15)
    assert level == pytest.approx(road.ISO8608_GD0[road_class], rel=0.10)


def test_iso8608_variance_is_integral_of_one_sided_psd() -> None:
    profile = road.iso8608("D", 3, length=2000.0, fade_in=0.0)
    n = np.arange(1, profile.z.size // 2) / (profile.z.size * profile.ds)
    n = n[(n >= 0.011) & (n <= 0.25 / profile.ds)]
    expected = np.sum(road.iso8608_psd(n, "D")) * (n[1] - n[0])
    assert np.var(profile.z) == pytest.approx(expected, rel=1e-6)


def test_iso8608_class_levels() -> None:
    levels = [road.ISO8608_GD0[c] for c in "ABCDEFGH"]
    assert levels == pytest.approx([g * 1e-6 for g in
                                    (16, 64, 256, 1024, 4096, 16384, 65536, 262144)])
    assert road.iso8608_psd(0.1, "C") == pytest.approx(256e-6)
    assert road.iso8608_psd(0.2, "C") == pytest.approx(64e-6)


def test_iso8608_same_seed_same_road_different_seed_differs() -> None:
    a = road.iso8608("C", 7)
    b = road.iso8608("C", 7)
    c = road.iso8608("C", 8)
    assert a == b
    np.testing.assert_array_equal(a.z, b.z)
    assert not np.allclose(a.z, c.z)
    gen = road.iso8608("C", np.random.default_rng(7))
    np.testing.assert_array_equal(gen.z, a.z)
    assert gen.info["seed"] is None
    assert a.name == "iso8608-C"


def test_iso8608_fade_in_and_start() -> None:
    profile = road.iso8608("E", 1, start=10.0, fade_in=5.0)
    s = profile.s
    assert np.all(profile.z[s <= 10.0] == 0.0)
    # the fade weight is tiny just after start, so height and slope start small
    early = (s > 10.0) & (s < 10.2)
    assert np.max(np.abs(profile.z[early])) < 1e-3
    assert np.std(profile.z[s > 20.0]) > 0.01


# ---------------------------------------------------------------- deterministic shapes


def test_bump_peak_and_zero_outside() -> None:
    bump = road.speed_bump()  # 0.1 m, 3 m, from 20 m: centre 21.5 m is on the grid
    assert bump.name == "bump"
    assert np.max(bump.z) == pytest.approx(0.1, rel=1e-12)
    assert bump.height(21.5) == pytest.approx(0.1, rel=1e-12)
    s = bump.s
    outside = (s <= 20.0) | (s >= 23.0)
    assert np.all(bump.z[outside] == 0.0)
    assert np.all(bump.z[~outside] > 0.0)
    # raised cosine: zero slope at both ends, continuous velocity input
    assert abs(bump.slope(20.0)) < 0.01
    assert bump.slope(22.99999) <= 0.0


@pytest.mark.parametrize("shape", road.BUMP_SHAPES)
def test_bump_shapes_peak(shape: str) -> None:
    bump = road.speed_bump(amplitude=0.08, bump_length=2.0, start=10.0, shape=shape)
    assert np.max(bump.z) == pytest.approx(0.08, rel=1e-9)
    assert np.all(bump.z[(bump.s <= 10.0) | (bump.s >= 12.0)] == 0.0)


def test_pothole_step_sine_chirp() -> None:
    hole = road.pothole(depth=0.04, pothole_length=0.6, start=20.0)
    assert np.min(hole.z) == pytest.approx(-0.04)
    assert hole.height(20.3) == pytest.approx(-0.04)
    assert np.max(hole.z) == 0.0

    up = road.step(height=0.05, start=20.0)
    assert up.height(19.99) == 0.0
    assert up.height(20.02) == pytest.approx(0.05)
    assert up.z[-1] == pytest.approx(0.05)
    smooth = road.step(height=-0.03, start=20.0, rise_length=1.0)
    assert smooth.height(20.5) == pytest.approx(-0.015)

    wave = road.sine(amplitude=0.02, wavelength=4.0, start=10.0, cycles=3)
    assert np.max(wave.z) == pytest.approx(0.02)
    assert wave.height(11.0) == pytest.approx(0.02)
    assert np.all(wave.z[wave.s > 22.0] == 0.0)

    for sweep in road.CHIRP_SWEEPS:
        sweep_road = road.chirp(amplitude=0.01, start=10.0, end=90.0, sweep=sweep)
        assert np.max(np.abs(sweep_road.z)) == pytest.approx(0.01, rel=1e-3)
        assert np.all(sweep_road.z[(sweep_road.s < 10.0) | (sweep_road.s > 90.0)] == 0.0)
        # zero crossings get denser along the sweep (wavelength 10 m -> 0.5 m)
        z = sweep_road.z
        first = np.count_nonzero(np.diff(np.sign(z[(sweep_road.s > 10) & (sweep_road.s < 30)])))
        last = np.count_nonzero(np.diff(np.sign(z[(sweep_road.s > 70) & (sweep_road.s < 90)])))
        assert last > 3 * first


def test_flat_and_grid() -> None:
    f = road.flat(length=50.0, ds=0.05, s0=-5.0)
    assert f.z.size == 1001
    assert f.s0 == -5.0 and f.s_end == pytest.approx(45.0) and f.length == pytest.approx(50.0)
    np.testing.assert_allclose(f.s, -5.0 + 0.05 * np.arange(1001))
    assert np.all(f.z == 0.0)


# ---------------------------------------------------------------- interpolation


def test_height_matches_np_interp_and_slope() -> None:
    profile = road.iso8608("D", 5, length=20.0, ds=0.05)
    rng = np.random.default_rng(0)
    s = rng.uniform(-2.0, 22.0, size=500)
    np.testing.assert_array_equal(profile.height(s), np.interp(s, profile.s, profile.z))
    # held edge values outside the grid
    assert profile.height(-1.0) == profile.z[0]
    assert profile.height(25.0) == profile.z[-1]
    # slope is the finite difference of the segment, right-continuous
    inside = (s > 0.0) & (s < profile.s_end)
    i = np.floor(s[inside] / profile.ds).astype(int)
    expected = (profile.z[i + 1] - profile.z[i]) / profile.ds
    np.testing.assert_allclose(profile.slope(s[inside]), expected, rtol=1e-12, atol=1e-12)
    assert profile.slope(profile.s[3]) == pytest.approx(
        (profile.z[4] - profile.z[3]) / profile.ds, rel=1e-12
    )
    assert profile.slope(-0.5) == 0.0
    assert profile.slope(profile.s_end) == 0.0
    # slope integrates back to height along a segment
    a, b = 3.01, 3.04
    assert profile.height(b) - profile.height(a) == pytest.approx(
        profile.slope(3.02) * (b - a), rel=1e-9
    )


def test_z_is_read_only_and_profile_frozen() -> None:
    profile = road.flat()
    with pytest.raises(ValueError):
        profile.z[0] = 1.0
    with pytest.raises(AttributeError):
        profile.ds = 1.0  # type: ignore[misc]
    source = np.zeros(5)
    made = road.RoadProfile("custom", source, 0.1)
    source[0] = 1.0
    assert made.z[0] == 0.0


# ---------------------------------------------------------------- wheels


def test_rear_wheel_sees_front_road_delayed() -> None:
    profile = road.iso8608("C", 2, length=200.0)
    speed, lf, lr = 15.0, 1.2, 1.5
    delay = (lf + lr) / speed
    t = np.arange(0.0, 8.0, 1e-3)
    z, zdot = profile.under_wheels(t, speed, 30.0, lf, lr)
    assert z.shape == (t.size, 2) and zdot.shape == (t.size, 2)
    zf_delayed, zdotf_delayed = profile.under_wheels(t - delay, speed, 30.0, lf, lr)
    np.testing.assert_allclose(z[:, 1], zf_delayed[:, 0], atol=1e-12)
    np.testing.assert_allclose(zdot[:, 1], zdotf_delayed[:, 0], atol=1e-9)
    # positions and road velocity
    np.testing.assert_allclose(z[:, 0], profile.height(30.0 + speed * t + lf))
    np.testing.assert_allclose(zdot[:, 0], speed * profile.slope(30.0 + speed * t + lf))


def test_bump_velocity_integrates_to_height() -> None:
    bump = road.speed_bump()
    t = np.linspace(0.0, 5.0, 50001)
    z, zdot = bump.under_wheels(t, 10.0, 15.0, 1.0, 1.5)
    from scipy.integrate import cumulative_trapezoid

    rebuilt = z[0, 0] + cumulative_trapezoid(zdot[:, 0], t, initial=0.0)
    np.testing.assert_allclose(rebuilt, z[:, 0], atol=2e-4)


# ---------------------------------------------------------------- make / info


#: The kinds built from options alone (the road files have their own tests, test_road_files).
GENERATED_KINDS = tuple(k for k in road.ROAD_KINDS if k not in ("crg", "profile"))


def test_road_kinds_include_the_file_kinds() -> None:
    assert road.ROAD_KINDS == (*GENERATED_KINDS, "crg", "profile")


@pytest.mark.parametrize("kind", GENERATED_KINDS)
def test_make_by_name_round_trips_info(kind: str) -> None:
    options: dict = {"iso8608": {"road_class": "B", "seed": 4},
                     "sum": {"parts": [{"kind": "bump"}, {"kind": "cleat", "start": 40.0}]},
                     }.get(kind, {})
    profile = road.make(kind, **options)
    assert profile.info["kind"] == kind
    json.dumps(profile.info)
    assert road.make(**profile.info) == profile


def test_make_options_and_unknown_names() -> None:
    bump = road.make("bump", amplitude=0.05, start=10.0)
    assert np.max(bump.z) == pytest.approx(0.05)
    with pytest.raises(ParameterError, match=r"kind must be one of flat, bump, .*iso8608.*'ramp'"):
        road.make("ramp")
    with pytest.raises(ParameterError, match=r"unknown option 'height'.*amplitude"):
        road.make("bump", height=0.1)
    with pytest.raises(ParameterError, match="needs option 'seed'"):
        road.make("iso8608", road_class="C")
    assert road.road_options("pothole")[:3] == ("depth", "pothole_length", "start")


# ---------------------------------------------------------------- bad inputs


@pytest.mark.parametrize(
    ("call", "pattern"),
    [
        (lambda: road.iso8608("Z", 0), r"road_class must be one of A\.\.H, got 'Z'"),
        (lambda: road.iso8608("C", -1), r"seed must be an int >= 0 .*got -1"),
        (lambda: road.iso8608("C", 1.5), r"seed must be .*got 1\.5"),
        (lambda: road.iso8608("C", 0, n_max=30.0),
         r"ds = 0\.02 m under-samples the shortest wavelength 1 / n_max .*use ds <= 0\.008333 m"),
        (lambda: road.iso8608("C", 0, n_min=20.0), r"n_min must be < n_max"),
        (lambda: road.flat(length=-1.0), r"length must be > 0 m, got -1"),
        (lambda: road.flat(ds=0.0), r"ds must be > 0 m, got 0"),
        (lambda: road.flat(ds=float("nan")), r"ds must be a finite number > 0 m, got nan"),
        (lambda: road.flat(length="long"), r"length must be a finite number > 0 m, got 'long'"),
        (lambda: road.speed_bump(amplitude=-0.1), r"amplitude must be >= 0 m, got -0\.1"),
        (lambda: road.speed_bump(shape="square"), r"shape must be one of cosine, .*'square'"),
        (lambda: road.speed_bump(start=99.0), r"the bump must lie inside the road"),
        (lambda: road.chirp(start=50.0, end=40.0), r"end must be > start = 50 m, got 40"),
        (lambda: road.chirp(sweep="cubic"), r"sweep must be one of log, linear, got 'cubic'"),
        (lambda: road.pothole(pothole_length=0.0), r"pothole_length must be > 0 m, got 0"),
        (lambda: road.step(rise_length=-1.0), r"rise_length must be > 0 m, got -1"),
        (lambda: road.sine(wavelength=0.0), r"wavelength must be > 0 m, got 0"),
        (lambda: road.RoadProfile("x", np.zeros(1), 0.1), r"z must be .*at least 2"),
        (lambda: road.RoadProfile("x", np.zeros((3, 2)), 0.1), r"z must be a 1-D"),
        (lambda: road.RoadProfile("x", [0.0, np.nan], 0.1), r"z must be finite, got nan"),
        (lambda: road.RoadProfile("x", np.zeros(3), -0.1), r"ds must be > 0 m, got -0\.1"),
        (lambda: road.RoadProfile("x", np.zeros(3), np.inf), r"ds must be a finite number"),
        (lambda: road.flat().under_wheels(0.0, 10.0, 0.0, -1.0, 1.0),
         r"l_front must be >= 0 m, got -1"),
        (lambda: road.flat().under_wheels(np.zeros((2, 2)), 10.0, 0.0, 1.0, 1.0),
         r"t must be a scalar or 1-D"),
    ],
)
def test_bad_inputs_raise_parameter_error(call, pattern: str) -> None:
    with pytest.raises(ParameterError, match=pattern):
        call()


def test_parameter_error_is_value_error() -> None:
    with pytest.raises(ValueError):
        road.flat(ds=-1.0)


# ---------------------------------------------------------------- two tracks


def test_one_track_road_has_equal_tracks() -> None:
    bump = road.speed_bump()
    assert not bump.is_two_track
    assert bump.z_left is bump.z and bump.z_right is bump.z
    s = np.linspace(15.0, 25.0, 101)
    for track in road.TRACKS:
        np.testing.assert_array_equal(bump.height(s, track), bump.height(s))
        np.testing.assert_array_equal(bump.slope(s, track), bump.slope(s))


@pytest.mark.parametrize("kind", ["bump", "pothole"])
@pytest.mark.parametrize("side", ["left", "right"])
def test_one_sided_event_leaves_other_track_flat(kind: str, side: str) -> None:
    both = road.make(kind)
    one = road.make(kind, side=side)
    other = "right" if side == "left" else "left"
    assert one.is_two_track and one.info["side"] == side
    np.testing.assert_array_equal(one.track_z(side), both.z)
    assert np.all(one.track_z(other) == 0.0)
    s = one.s
    np.testing.assert_array_equal(one.height(s, side), both.z)
    np.testing.assert_allclose(one.height(s, "center"), 0.5 * both.z)
    assert np.all(one.slope(s, other) == 0.0)
    assert road.make(**one.info) == one
    assert one != both
    # the one-track code path reads the left track
    np.testing.assert_array_equal(one.z, one.track_z("left"))


def test_track_heights_match_per_track_queries() -> None:
    profile = road.iso8608("C", 3, length=60.0, track_width=1.5)
    rng = np.random.default_rng(1)
    s = rng.uniform(-1.0, 61.0, size=(200, 4))
    tracks = road.corner_tracks(("front_left", "front_right", "rear_left", "rear_right"))
    assert tracks == ("left", "right", "left", "right")
    z = road.track_heights(profile, s, tracks)
    dz = road.track_slopes(profile, s, tracks)
    assert z.shape == dz.shape == (200, 4)
    for j, track in enumerate(tracks):
        np.testing.assert_array_equal(z[:, j], profile.height(s[:, j], track))
        np.testing.assert_array_equal(dz[:, j], profile.slope(s[:, j], track))
    assert not np.allclose(z[:, 0], profile.height(s[:, 0], "right"))
    # one name for all columns, and the centre line
    np.testing.assert_allclose(road.track_heights(profile, s, "center"),
                               0.5 * (profile.height(s, "left") + profile.height(s, "right")))
    assert road.corner_tracks(("", )) == ("left",)
    assert road.corner_tracks(("front", "rear")) == ("left", "left")
    assert road.corner_tracks(("left", "right")) == ("left", "right")


def test_two_track_constructor_and_iso_left_track_unchanged() -> None:
    one = road.iso8608("C", 5, length=200.0)
    two = road.iso8608("C", 5, length=200.0, track_width=1.6)
    np.testing.assert_array_equal(one.z, two.z_left)
    assert two.info["track_width"] == 1.6 and one.info["track_width"] is None
    assert road.make(**two.info) == two
    assert not np.allclose(two.z_left, two.z_right)
    made = road.RoadProfile.two_track("custom", [0.0, 1.0, 2.0], [0.0, 0.0, 0.0], 0.5)
    assert made.is_two_track and made.height(0.75, "right") == 0.0
    assert made.height(0.75) == pytest.approx(1.5)
    with pytest.raises(ParameterError, match=r"z_right must have the shape of z \(3,\)"):
        road.RoadProfile("x", np.zeros(3), 0.1, z_right=np.zeros(4))
    with pytest.raises(ParameterError, match=r"track must be one of left, right, center, got 'up'"):
        made.height(0.0, "up")
    with pytest.raises(ParameterError, match=r"tracks must name one track per column of s \(4\)"):
        road.track_heights(two, np.zeros((3, 4)), ["left", "right"])
    with pytest.raises(ParameterError, match=r"side must be one of both, left, right, got 'top'"):
        road.speed_bump(side="top")
    with pytest.raises(ParameterError, match=r"track_width must be > 0 m, got 0\.0"):
        road.iso8608("C", 0, track_width=0.0)


# ---------------------------------------------------------------- grid resolution


@pytest.mark.parametrize(
    ("call", "feature", "largest"),
    [
        (lambda ds: road.speed_bump(ds=ds), "the bump length", 3.0 / 16),
        (lambda ds: road.pothole(ds=ds), "the pothole length", 0.6 / 16),
        (lambda ds: road.step(rise_length=1.0, ds=ds), "the step rise", 1.0 / 16),
        (lambda ds: road.sine(wavelength=4.0, ds=ds), "the sine wavelength", 4.0 / 16),
        (lambda ds: road.chirp(ds=ds), "the shortest chirp wavelength", 0.5 / 16),
        (lambda ds: road.iso8608("C", 0, ds=ds), "the shortest ISO 8608 wavelength",
         1.0 / (4 * road.ISO8608_N_UPPER)),
        (lambda ds: road.iso8608("C", 0, n_max=1.0, ds=ds), "the shortest wavelength 1 / n_max",
         0.25),
    ],
)
def test_coarse_grid_is_refused_naming_the_largest_ds(call, feature: str, largest: float) -> None:
    with pytest.raises(ParameterError) as exc:
        call(largest * 1.01)
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith(f"ds = {largest * 1.01:g} m under-samples {feature}")
    suggested = float(msg.split("use ds <= ")[1].split(" m")[0])
    assert largest * 0.999 <= suggested <= largest
    call(suggested)  # the suggested spacing is accepted


def test_seed_issue_ds_cases_refused() -> None:
    # issue 9: ds = 5 gave a flat road, ds = 1 cut the 0.1 m bump's peak by 25 %
    for ds in (5.0, 1.0):
        with pytest.raises(ParameterError, match=r"under-samples the bump length"):
            road.make("bump", amplitude=0.1, bump_length=3.0, start=30.0, ds=ds)
    # at the largest accepted ds the peak is within 1 % wherever it falls
    for start in np.linspace(30.0, 30.2, 7):
        bump = road.speed_bump(start=float(start), ds=3.0 / 16)
        assert np.max(bump.z) >= 0.99 * 0.1


def test_oversized_grid_is_refused_before_allocation() -> None:
    import tracemalloc

    tracemalloc.start()
    try:
        for call in (lambda: road.flat(length=1e8, ds=0.02),
                     lambda: road.iso8608("C", 0, length=1e9),
                     lambda: road.speed_bump(length=1e12, ds=0.1),
                     lambda: road.make("sine", length=float(road.MAX_SAMPLES), ds=0.5)):
            with pytest.raises(ParameterError, match=rf"at most {road.MAX_SAMPLES} samples"):
                call()
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 1e6  # bytes: nothing of the requested size was allocated


def test_numpy_scalars_accepted_bools_refused() -> None:
    bump = road.speed_bump(amplitude=np.float32(0.05), bump_length=np.int64(2), ds=np.float64(0.02))
    assert np.max(bump.z) == pytest.approx(0.05, rel=1e-6)
    with pytest.raises(ParameterError, match=r"amplitude must be a finite number >= 0 m, got True"):
        road.speed_bump(amplitude=True)
    with pytest.raises(ParameterError, match=r"length must be a finite number > 0 m, got '100'"):
        road.flat(length="100")
