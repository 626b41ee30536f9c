"""Video for every vehicle of the family: quarter, pitch, roll and full car (issues 11, 14)."""

from __future__ import annotations

import re

import numpy as np
import pytest

import halfcar_mj  # noqa: F401  (chooses the GL backend before mujoco is imported)
from halfcar_mj import render
from halfcar_mj.errors import ParameterError
from halfcar_mj.render.compositor import Compositor, overlay_text
from halfcar_mj.simulate import simulate

#: A shipped bump scenario per vehicle.
SCENARIOS = {"quarter": "quarter-bump", "pitch": "seed", "roll": "seed-roll",
             "full": "full-bump"}


def _event_time(scenario: str) -> float:
    """When the frontmost corner meets the scenario's road event (s), from its file."""
    from halfcar_mj.scenario import load_scenario
    from halfcar_mj.vehicles import layout

    sc = load_scenario(scenario)
    front = float(np.max(layout(sc.vehicle).corner_x))
    return (sc.road_spec["start"] - sc.s_start - front) / sc.speed


def _first_event(scenario: str):
    """The run up to 0.6 s after the first road event, and that event's time (s)."""
    event = _event_time(scenario)
    return simulate("passive", scenario, duration=event + 0.6), event


@pytest.fixture(scope="module")
def runs():
    return {v: _first_event(s) for v, s in SCENARIOS.items()}


@pytest.mark.parametrize("vehicle", list(SCENARIOS))
def test_render_smoke_per_vehicle(runs, vehicle):
    run, event = runs[vehicle]
    assert run.vehicle == vehicle
    opts = render.VideoOptions(width=320, height=240, quiet=True)
    comp = Compositor([run], ["passive"], opts, span=run.duration)
    try:
        times = (max(event - 0.4, 0.0), event + 0.15, event + 0.3)
        images = [comp.frame(t) for t in times]
        n_charts = len(comp.chart.areas)
    finally:
        comp.close()
    for image in images:
        assert image.shape == (240, 320, 3) and image.std() > 20
    view = slice(0, comp.chart_box[0])  # the 3D view, above the charts
    for a, b in zip(images[:-1], images[1:]):  # the car and road move: the 3D view changes
        assert np.abs(a[view].astype(int) - b[view]).mean() > 0.5
    lay = run.layout
    assert n_charts == 2 + lay.has_pitch + lay.has_roll  # bounce, angles, forces


def test_road_events_come_from_the_frontmost_corner(runs):
    for vehicle, scenario in SCENARIOS.items():
        run, _ = runs[vehicle]
        assert render.road_events(run) == pytest.approx([_event_time(scenario)],
                                                        abs=run.dt), vehicle


def test_overlay_shows_every_actuator_and_the_angles_the_vehicle_has(runs):
    expected = {
        "quarter": (["t", "z_c"], ["u"]),
        "pitch": (["t", "z_c", "pitch"], ["u_f", "u_r"]),
        "roll": (["t", "z_c", "roll"], ["u_l", "u_r"]),
        "full": (["t", "z_c", "pitch", "roll"], ["u_fl", "u_fr", "u_rl", "u_rr"]),
    }
    for vehicle, (names, forces) in expected.items():
        run, event = runs[vehicle]
        k = int(round((event + 0.2) / run.dt))
        (n1, v1), (n2, v2) = overlay_text(run, k, run.t[k])
        assert n1.split("\n") == names and n2.split("\n") == forces, vehicle
        assert len(v2.split("\n")) == run.u.shape[1]
        if run.roll is not None:
            assert f"{run.roll[k] * 1e3:+.1f} mrad" in v1


def test_default_camera_per_vehicle_and_front_only_where_the_model_has_it():
    from halfcar_mj.render.display import check_camera, vehicle_cameras

    assert [check_camera(None, v) for v in SCENARIOS] == ["side", "side", "front", "chase"]
    for vehicle in ("roll", "full"):
        assert check_camera("front", vehicle) == "front"
    for vehicle in ("quarter", "pitch"):
        assert "front" not in vehicle_cameras(vehicle)
        with pytest.raises(ParameterError, match=rf"camera 'front' is not in the {vehicle} car"
                                                 r"'s model; expected one of side, chase") as e:
            check_camera("front", vehicle)
        assert "\n" not in str(e.value)


def test_front_camera_is_refused_before_drawing_on_the_pitch_car(runs):
    run, _ = runs["pitch"]
    with pytest.raises(ParameterError, match="camera 'front' is not in the pitch car"):
        render.frames(run, width=64, height=48, fps=4, seconds=0.25, camera="front")


def test_one_sided_bump_is_painted_and_raised_only_under_its_track(runs):
    from halfcar_mj.model import RoadSampler
    from halfcar_mj.render.display import display_model, display_spec

    for vehicle in ("roll", "full"):
        run, _ = runs[vehicle]
        assert run.road_profile.info["side"] == "left"
        spec, _, _ = display_spec(run, "fast", None)
        model = display_model(spec, "fast", (64, 48))
        bump = [i for i in range(model.ngeom) if re.match(r"_bump\d", model.geom(i).name)]
        assert len(bump) > 10
        assert model.geom_pos[bump, 1].min() > 0.1  # all over the left (y > 0) half
        assert model.hfield_nrow[model.hfield("road").id] == 4  # right, right, left, left
        road = RoadSampler(model)  # the display heightfield keeps both tracks
        assert np.ptp(road.tracks["left"]) == pytest.approx(0.1, abs=1e-3)
        assert np.ptp(road.tracks["right"]) < 1e-9
    from halfcar_mj.scenario import with_vehicle

    # A one-track car (all wheels on the left track) on the same road: its
    # heightfield carries the left track across the lane, and so does the paint.
    one_track = simulate("passive", with_vehicle("full-bump", "pitch"), duration=0.2)
    for run in (runs["pitch"][0], one_track):
        spec, _, _ = display_spec(run, "fast", None)
        ys = {round(float(g.pos[1]), 9) for g in spec.geoms
              if re.match(r"_bump\d", g.name or "")}
        assert ys == {0.0}


def _paint(image: np.ndarray) -> np.ndarray:
    rgb = image.astype(int)
    return (rgb[..., 0] > 150) & (rgb[..., 1] < 60) & (rgb[..., 2] < 60)


def _left_minus_right_rise(image: np.ndarray) -> float:
    """Rows by which the car's left half stands above its right half (front view), px.

    The front camera looks back along -x, so the car's left (y > 0) is the image's
    right half; image rows grow downwards.
    """
    rows, cols = np.nonzero(_paint(image))
    assert rows.size > 2000
    centre = (cols.min() + cols.max()) / 2
    return float(rows[cols < centre].mean() - rows[cols > centre].mean())


def test_full_car_visibly_rolls_over_the_one_sided_bump():
    run = simulate("passive", "full-bump", duration=4.0)
    k_up, k_down = int(np.argmax(run.roll)), int(np.argmin(run.roll))
    assert run.roll[k_up] > 0.02 and run.roll[k_down] < -0.005  # left side up, then down
    rise = {}
    for factor in (1.0, 5.0):
        opts = render.VideoOptions(width=640, height=480, camera="front", overlay=False,
                                   layout="none", exaggerate=factor, quiet=True)
        comp = Compositor([run], [""], opts)
        try:
            rest, up, down = (_left_minus_right_rise(comp.frame(t))
                              for t in (1.0, run.t[k_up], run.t[k_down]))
        finally:
            comp.close()
        assert abs(rest) < 0.5  # level before the bump
        rise[factor] = (up - rest, down - rest)
    assert rise[1.0][0] > 1.5  # pixels: the left side visibly up
    assert rise[1.0][1] < 0 and rise[5.0][1] < 0  # and then down
    assert rise[5.0][0] / rise[1.0][0] == pytest.approx(5.0, rel=0.2)


def test_full_car_chase_is_the_default_view(runs):
    run, event = runs["full"]
    default = render.frames(run, width=160, height=120, fps=4, seconds=0.5, layout="none")
    chase = render.frames(run, width=160, height=120, fps=4, seconds=0.5, layout="none",
                          camera="chase")
    side = render.frames(run, width=160, height=120, fps=4, seconds=0.5, layout="none",
                         camera="side")
    np.testing.assert_array_equal(default, chase)
    assert np.abs(default.astype(int) - side).mean() > 5


@pytest.mark.parametrize("vehicle", list(SCENARIOS))
def test_rendering_leaves_every_vehicle_model_unchanged(runs, vehicle, tmp_path):
    from halfcar_mj.model import build_model
    from halfcar_mj.validate import validate

    run, event = runs[vehicle]

    def fingerprint():
        m = build_model(run.params, run.road_profile, run.model_options)
        names = [m.body(i).name for i in range(m.nbody)] + [m.geom(i).name
                                                            for i in range(m.ngeom)]
        return (m.nq, m.nv, m.nbody, m.ngeom, m.njnt, m.nsite, m.ntendon, tuple(names),
                m.body_mass.tobytes(), m.hfield_data.tobytes(), m.nbuffer)

    before = fingerprint()
    table = validate(run.params, time_domain=False).table()
    render.frames(run, width=64, height=48, fps=4, seconds=0.25, exaggerate=3.0)
    render.poster(run, tmp_path / "p.png", width=64, height=48)
    assert fingerprint() == before
    assert validate(run.params, time_domain=False).table() == table
