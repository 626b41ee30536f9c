"""The MJCF model: names, read-back, warnings, heightfield, packaging."""

import subprocess
import sys
import zipfile

import mujoco
import numpy as np
import pytest

from halfcar_mj import ParameterError, VehicleParams
from halfcar_mj import road as roads
from halfcar_mj.model import (
    ACTUATORS,
    JOINTS,
    TENDONS,
    HalfCar,
    ModelOptions,
    build_model,
    model_dir,
)


@pytest.mark.parametrize("stem, nq, nu", [("quarter_car", 2, 1), ("halfcar", 4, 2),
                                           ("roll_car", 4, 2), ("full_car", 7, 4)])
def test_model_files_load_on_their_own(stem, nq, nu):
    for name in (f"{stem}.xml", f"{stem}_scene.xml"):
        m = mujoco.MjModel.from_xml_path(str(model_dir() / name))
        assert m.nq == nq and m.nu == nu
    assert mujoco.MjModel.from_xml_path(str(model_dir() / "scene.xml")).nhfield == 1


def test_every_element_is_named():
    m = build_model()
    kinds = {
        "body": (m.nbody, mujoco.mjtObj.mjOBJ_BODY),
        "joint": (m.njnt, mujoco.mjtObj.mjOBJ_JOINT),
        "tendon": (m.ntendon, mujoco.mjtObj.mjOBJ_TENDON),
        "actuator": (m.nu, mujoco.mjtObj.mjOBJ_ACTUATOR),
        "sensor": (m.nsensor, mujoco.mjtObj.mjOBJ_SENSOR),
        "site": (m.nsite, mujoco.mjtObj.mjOBJ_SITE),
        "geom": (m.ngeom, mujoco.mjtObj.mjOBJ_GEOM),
        "camera": (m.ncam, mujoco.mjtObj.mjOBJ_CAMERA),
    }
    for kind, (n, obj) in kinds.items():
        start = 1 if kind == "body" else 0  # the world body is unnamed by design
        for i in range(start, n):
            assert mujoco.mj_id2name(m, obj, i), f"{kind} {i} has no name"
    for name in JOINTS:
        m.joint(name)
    for name in TENDONS:
        m.tendon(name)
    for name in ACTUATORS:
        m.actuator(name)
    for name in ("side", "chase"):
        m.camera(name)
    m.key("equilibrium")


def test_pitch_hinge_lowers_the_front():
    m = build_model()
    car = HalfCar(m, VehicleParams())
    car.data.qpos[m.joint("body_pitch").qposadr[0]] = 0.01
    mujoco.mj_kinematics(m, car.data)
    assert car.data.site("front_suspension_top").xpos[2] < car.data.site("cg").xpos[2]
    assert car.data.site("rear_suspension_top").xpos[2] > car.data.site("cg").xpos[2]


def test_random_control_raises_no_warning():
    """1 s of random control within ctrlrange on a bumpy road: no MuJoCo warning."""
    p = VehicleParams(front_tire_damping=7020.0, rear_tire_damping=7020.0)
    m = build_model(p, roads.iso8608("D", seed=3, length=60.0))
    car = HalfCar(m, p)
    d = car.data
    rng = np.random.default_rng(0)
    lo, hi = m.actuator_ctrlrange.T
    for k in range(1000):
        s = 5.0 + 10.0 * k * m.opt.timestep
        car.place(s, car.road.height(s + car.axle_x), np.zeros(2))
        d.ctrl[:] = rng.uniform(lo, hi)
        mujoco.mj_step(m, d)
    assert np.all(np.isfinite(d.qpos))
    assert [w.number for w in d.warning] == [0] * len(d.warning)


def test_options_apply_by_name():
    m = build_model(options=ModelOptions(u_max=(2000.0, 1500.0), actuator_lag=0.02,
                                         unilateral_tires=True, timestep=5e-4))
    assert m.opt.timestep == 5e-4
    np.testing.assert_allclose(m.actuator("u_front").ctrlrange, [-2000, 2000])
    np.testing.assert_allclose(m.actuator("u_rear").ctrlrange, [-1500, 1500])
    assert m.actuator("u_front").dynprm[0] == pytest.approx(0.02)
    assert m.na == 2
    low, high = m.tendon_lengthspring[m.tendon("front_tire").id]
    assert high > low + 100  # a dead band: the tire only pushes
    with pytest.raises(ParameterError, match="u_max"):
        ModelOptions(u_max=0.0)
    with pytest.raises(ParameterError, match="actuator_lag"):
        ModelOptions(actuator_lag=-1.0)
    with pytest.raises(ParameterError, match="unknown model option 'lag'"):
        build_model(lag=0.1)


def test_heightfield_is_the_road():
    profile = roads.speed_bump(amplitude=0.1, bump_length=3.0, start=10.0, length=40.0)
    car = HalfCar(build_model(road=profile), VehicleParams())
    s = np.linspace(-1.0, 45.0, 2000)
    np.testing.assert_allclose(car.road.height(s), profile.height(s), atol=1e-8)
    assert car.road.height(11.5) == pytest.approx(0.1, abs=1e-8)


def test_equilibrium_keyframe_is_static_equilibrium():
    for p in (VehicleParams(), VehicleParams(sprung_mass=1800.0, cg_to_front=1.4)):
        car = HalfCar(build_model(p), p)
        mujoco.mj_forward(car.model, car.data)
        assert np.abs(car.data.qacc).max() < 1e-9


@pytest.mark.slow  # builds a wheel with pip
def test_wheel_ships_the_models(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
         "-w", str(tmp_path), "."],
        capture_output=True, text=True, timeout=300,
    )
    if proc.returncode != 0 and "hatchling" in proc.stderr:
        proc = subprocess.run(
            [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path), "."],
            capture_output=True, text=True, timeout=300,
        )
    assert proc.returncode == 0, proc.stderr
    (wheel,) = tmp_path.glob("halfcar_mj-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert "halfcar_mj/models/halfcar.xml" in names
    assert "halfcar_mj/models/scene.xml" in names
    assert "halfcar_mj/scenarios/seed.toml" in names


@pytest.mark.parametrize("vehicle", ["quarter", "pitch", "roll", "full"])
def test_mjcf_literals_equal_the_default_parameters(vehicle):
    """Every physical number in a vehicle's MJCF file equals what build_model writes for
    the default parameters, so a file opened on its own (the viewer) is the default car.

    build_model overwrites them from VehicleParams (the one source); this test is what
    keeps the literals from drifting. Spring lengths are written to 4 decimals (m).
    """
    from halfcar_mj.params import default_params
    from halfcar_mj.vehicles import layout

    p = default_params(vehicle)
    raw = mujoco.MjModel.from_xml_path(str(model_dir() / layout(p).model_file))
    built = build_model(p, roads.flat(length=200.0))
    assert raw.opt.timestep == built.opt.timestep
    pairs = [("body", raw.nbody, ("body_mass", "body_inertia", "body_pos")),
             ("site", raw.nsite, ("site_pos",)),
             ("tendon", raw.ntendon, ("tendon_stiffness", "tendon_damping")),
             ("actuator", raw.nu, ("actuator_ctrlrange", "actuator_forcerange",
                                   "actuator_gainprm", "actuator_biasprm",
                                   "actuator_dynprm"))]
    for kind, count, fields in pairs:
        for i in range(count):
            name = getattr(raw, kind)(i).name
            j = getattr(built, kind)(name).id
            for field in fields:
                np.testing.assert_array_equal(getattr(raw, field)[i], getattr(built, field)[j],
                                              err_msg=f"{vehicle}: {kind} {name!r} {field}")
    for i in range(raw.ntendon):
        name = raw.tendon(i).name
        j = built.tendon(name).id
        np.testing.assert_allclose(raw.tendon_lengthspring[i], built.tendon_lengthspring[j],
                                   atol=5e-5, err_msg=f"{vehicle}: tendon {name!r} springlength")
