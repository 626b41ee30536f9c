"""The display model: what is drawn, built from the run's physics spec by name.

A :class:`~halfcar_mj.simulate.SimResult` is replayed, not re-simulated: the
run's scene spec (:func:`halfcar_mj.model.build_spec`) is edited for drawing
only, compiled, and for every frame the sample k = round(t / dt) is written
into it (the joints of the run's :class:`~halfcar_mj.vehicles.Layout` by name,
the carrier at ``s_cg[k]``, the road points at ``road[k]``) and the kinematics
are computed. The physics model itself is never changed: everything added here
lives in a separate, display-only model. Every vehicle of the family is drawn
the same way (quarter, pitch, roll and full car).

Display edits:
- the road heightfield is cut to the stretch the camera can see during the
  run (both tracks of a two-track road), with a single row of cells across the
  lane when the road is constant across it and, at ``quality="fast"``, at most
  :data:`FAST_ROAD_COLUMNS` columns;
- the infinite ground plane becomes a finite one;
- one flat sky wall faces the chosen camera (no skybox, so no cube seam);
- ``exaggerate`` scales every vertical display coordinate (road, wheels,
  body) about the flat-road equilibrium: every joint of the layout (slides and
  body angles) by the same factor;
- the vehicle is dressed by body name: the sprung body ``chassis`` and one
  wheel body per corner of the layout (``wheel``, ``front_wheel``,
  ``front_left_wheel``, ...; found by name, ``*_wheel``, without one): a painted
  body shell, glasshouse, bumpers and lights on the chassis; on each wheel a
  display-only hinge ``<wheel>_spin`` carrying tyre, rim and spokes (a wheel
  on the car's centre line is drawn as a pair, one each side); a coil spring
  and damper from each hub to the body, drawn per frame so they stretch with
  the suspension travel. The physics geoms, tendons and markers are hidden
  (geom/tendon group 4), not removed;
- the road is asphalt with a dashed near (right) edge line and a solid far
  (left) one, road events are painted (yellow/black stripes on a bump, a dark
  pothole, a yellow line at a step) over the track they lie under (the whole
  lane, or its left or right half for a one-sided event), every piece following
  its own track's height, and distance posts stand every 10 m (a red top every
  50 m);
- cameras: the vehicle's model names them (``side`` and ``chase`` on every
  car, ``front`` on the roll and full cars); :data:`DEFAULT_CAMERA` picks one
  per vehicle when none is asked for.
"""

from __future__ import annotations

import functools
import math
import re
from types import SimpleNamespace

import mujoco
import numpy as np

from halfcar_mj.errors import ParameterError, RenderError
from halfcar_mj.model import WHEEL_RADIUS, Vehicle, build_spec
from halfcar_mj.params import default_params
from halfcar_mj.vehicles import layout as vehicle_layout

#: Largest number of road heightfield columns drawn at ``quality="fast"``.
FAST_ROAD_COLUMNS = 1200
#: Road kept ahead of / behind the car in the display model (m); a camera that
#: looks backwards (``front``) sees the road behind the car to the horizon.
_ROAD_AHEAD, _ROAD_BEHIND, _ROAD_BEHIND_FRONT = 90.0, 40.0, 130.0
#: Heightfield rows of a two-track road in the display model: right, right, left,
#: left (the physics model has more; each track is flat beyond |y| = half width / 3,
#: inside every wheel). Fewer triangles to draw on llvmpipe.
_DISPLAY_TWO_TRACK_ROWS = 4
#: Camera used when none is asked for, per vehicle (``side`` for the others): the
#: roll car moves across the view of a front camera, the full car is best seen
#: from behind and above.
DEFAULT_CAMERA = {"roll": "front", "full": "chase"}
#: Aspect ratio at which the cameras' ``fovy`` in the XML applies.
_REF_ASPECT = 4.0 / 3.0
#: Smallest vertical field of view (deg): very wide panes still show the whole car.
_MIN_FOVY = 17.0
#: Shadow map size at quality="high" (at most; the scene asks for 4096).
_HIGH_SHADOW_SIZE = 2048
_SKY_RGB = (0.62, 0.75, 0.92)
#: Distance of the sky wall from the carrier (m).
_SKY_DISTANCE = 120.0


def display_road(road, s_lo: float, s_hi: float, max_columns: int | None):
    """The run's road cut to [s_lo, s_hi] m (resampled to <= max_columns columns).

    Both tracks are kept (``z_left``, ``z_right``): a one-sided event stays
    under its own track.

    Parameters
    ----------
    road : RoadProfile or None
        The run's road (None: flat, returned as None).
    s_lo, s_hi : float
        Stretch kept, m along the road.
    max_columns : int or None
        Most heightfield columns (None: the road's own grid).
    """
    if road is None:
        return None
    left = np.asarray(getattr(road, "z_left", road.z), dtype=float)
    right = np.asarray(getattr(road, "z_right", road.z), dtype=float)
    ds, s0 = float(road.ds), float(road.s0)
    s_end = s0 + ds * (len(left) - 1)
    lo, hi = max(s_lo, s0), min(s_hi, s_end)
    if hi - lo < 2 * ds:
        return road
    i0 = int(math.floor((lo - s0) / ds))
    i1 = int(math.ceil((hi - s0) / ds))
    left, right, s0 = left[i0 : i1 + 1], right[i0 : i1 + 1], s0 + i0 * ds
    if max_columns is not None and len(left) > max_columns:
        s = s0 + ds * np.arange(len(left))
        s_new = np.linspace(s[0], s[-1], max_columns)
        left, right = np.interp(s_new, s, left), np.interp(s_new, s, right)
        ds = float(s_new[1] - s_new[0])
    return SimpleNamespace(z=left, z_left=left, z_right=right, ds=ds, s0=s0)


@functools.cache
def vehicle_cameras(vehicle: str) -> tuple[str, ...]:
    """Names of the cameras in a vehicle's model.

    Parameters
    ----------
    vehicle : str
        Vehicle name (``"quarter"``, ``"pitch"``, ``"roll"``, ``"full"``).
    """
    return tuple(c.name for c in build_spec(default_params(vehicle)).cameras)


def default_camera(vehicle: str) -> str:
    """The camera a video of ``vehicle`` uses when none is asked for.

    Parameters
    ----------
    vehicle : str
        Vehicle name (``"quarter"``, ``"pitch"``, ``"roll"``, ``"full"``).
    """
    return DEFAULT_CAMERA.get(vehicle, "side")


def check_camera(camera: str | None, vehicle: str) -> str:
    """``camera`` (None: the vehicle's default) if the vehicle's model has it, else raise.

    Parameters
    ----------
    camera : str or None
        Camera name.
    vehicle : str
        Vehicle name (``"quarter"``, ``"pitch"``, ``"roll"``, ``"full"``).
    """
    if camera is None:
        return default_camera(vehicle)
    names = vehicle_cameras(vehicle)
    if camera not in names:
        raise ParameterError(
            f"camera {camera!r} is not in the {vehicle} car's model; expected one of "
            f"{', '.join(names)}"
        )
    return camera


def _camera_direction(spec: mujoco.MjSpec, camera: str) -> np.ndarray:
    """Horizontal unit vector the camera looks along (carrier frame)."""
    xy = np.asarray(spec.camera(camera).alt.xyaxes, dtype=float)
    view = -np.cross(xy[:3], xy[3:])
    flat = np.array([view[0], view[1], 0.0])
    return flat / np.linalg.norm(flat)


def _add_sky(spec: mujoco.MjSpec, camera: str) -> None:
    """One flat, evenly lit wall facing the camera: a sky without seams."""
    mat = spec.add_material()
    mat.name = "_sky"
    mat.rgba = [c / 1.25 for c in _SKY_RGB] + [1.0]
    mat.emission = 0.1
    mat.specular = 0.0
    mat.shininess = 0.0
    direction = _camera_direction(spec, camera)
    cam_pos = np.asarray(spec.camera(camera).pos, dtype=float)
    wall = spec.body("carrier").add_geom()
    wall.name = "_sky"
    wall.type = mujoco.mjtGeom.mjGEOM_BOX
    wall.size = [0.5, 400.0, 150.0]
    wall.pos = (cam_pos + _SKY_DISTANCE * direction + [0.0, 0.0, 130.0]).tolist()
    yaw = math.atan2(direction[1], direction[0])
    wall.quat = [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
    wall.material = "_sky"
    wall.contype = wall.conaffinity = 0
    wall.density = 0.0
    wall.group = 2


#: Display geometry (m): half track of a centre-line wheel pair, tyre half width,
#: body half width, and the lateral position of the drawn struts.
_TRACK_HALF, _TYRE_HALF, _BODY_HALF = 0.80, 0.11, 0.70
_STRUT_Y = _TRACK_HALF + _TYRE_HALF + 0.06
_HIDDEN = 4  # a geom / tendon group MuJoCo does not draw by default
_SPOKES = 5
_WHEEL_NAME = re.compile(r"^(wheel|.+_wheel)$")
#: Coil spring drawn per strut: turns, segments per turn, coil radius and wire (m).
_COIL = (5, 6, 0.055, 0.011)

_MATERIALS: dict[str, dict[str, object]] = {
    "_paint": dict(rgba=[0.72, 0.08, 0.06, 1], specular=0.6, shininess=0.6, reflectance=0.05),
    "_glass": dict(rgba=[0.15, 0.22, 0.30, 0.85], specular=0.9, shininess=0.9),
    "_trim": dict(rgba=[0.10, 0.10, 0.11, 1], specular=0.2),
    "_tyre": dict(rgba=[0.06, 0.06, 0.06, 1], specular=0.05),
    "_rim": dict(rgba=[0.78, 0.79, 0.82, 1], specular=0.8, shininess=0.8),
    "_lamp": dict(rgba=[1.0, 0.95, 0.7, 1], emission=0.6),
    "_tail": dict(rgba=[0.8, 0.05, 0.05, 1], emission=0.4),
    "_asphalt": dict(rgba=[0.20, 0.20, 0.22, 1], specular=0.05, shininess=0.1),
    "_paint_white": dict(rgba=[0.92, 0.92, 0.90, 1], emission=0.15),
    "_paint_yellow": dict(rgba=[0.98, 0.78, 0.05, 1], emission=0.15),
    "_paint_black": dict(rgba=[0.04, 0.04, 0.04, 1]),
    "_pothole": dict(rgba=[0.05, 0.045, 0.04, 1]),
    "_post": dict(rgba=[0.95, 0.95, 0.95, 1]),
    "_post_red": dict(rgba=[0.85, 0.1, 0.1, 1]),
}
SPRING_RGBA = np.array([0.95, 0.75, 0.10, 1.0], dtype=np.float32)
DAMPER_RGBA = np.array([0.30, 0.30, 0.33, 1.0], dtype=np.float32)


def _materials(spec: mujoco.MjSpec) -> None:
    for name, props in _MATERIALS.items():
        mat = spec.add_material()
        mat.name = name
        for key, value in props.items():
            setattr(mat, key, value)


def _geom(body, name, gtype, size, pos, material, **extra):
    g = body.add_geom()
    g.name = name
    g.type = gtype
    g.size = list(size) + [0.0] * (3 - len(size))
    g.pos = list(pos)
    g.material = material
    g.contype = g.conaffinity = 0
    g.density = 0.0
    g.group = 1
    for key, value in extra.items():
        setattr(g, key, value)
    return g


def wheel_bodies(spec: mujoco.MjSpec) -> list[str]:
    """Names of the wheel bodies: ``wheel`` or ``*_wheel``.

    Parameters
    ----------
    spec : mujoco.MjSpec
        The vehicle's spec.
    """
    return [b.name for b in spec.bodies if _WHEEL_NAME.match(b.name or "")]


def _hide_physics_geoms(spec: mujoco.MjSpec, bodies: list[str]) -> None:
    for name in bodies:
        for g in spec.body(name).geoms:
            g.group = _HIDDEN
    for body in spec.bodies:  # road-point markers (mocap bodies outside the carrier)
        if body.name and body.name.endswith("_road"):
            for g in body.geoms:
                g.group = _HIDDEN
    for tendon in spec.tendons:
        tendon.group = _HIDDEN


def _body_half(wheel_y: list[float]) -> float:
    """Half width of the drawn body (m): just inside the wheels of a two-track car."""
    y = max((abs(v) for v in wheel_y), default=0.0)
    return _BODY_HALF if y < 1e-9 else max(y - 0.10, 0.3)


def _dress_chassis(spec: mujoco.MjSpec, wheel_x: list[float], B: float) -> None:
    """Body shell (half width B, m), glasshouse, bumpers and lights on ``chassis``."""
    box = mujoco.mjtGeom.mjGEOM_BOX
    chassis = spec.body("chassis")
    z_cg = float(chassis.pos[2])
    front, rear = max(wheel_x) + 0.85, min(wheel_x) - 0.85
    xc, half = (front + rear) / 2, (front - rear) / 2
    bottom, belt, roof = 0.42 - z_cg, 0.92 - z_cg, 1.36 - z_cg  # heights above the road
    _geom(chassis, "_body", box, [half, B, (belt - bottom) / 2], [xc, 0, (belt + bottom) / 2],
          "_paint")
    g_front, g_rear = max(wheel_x) - 0.35, min(wheel_x) + 0.15
    gx, gh = (g_front + g_rear) / 2, (g_front - g_rear) / 2
    if gh < 0.35 * half:  # short cars (one axle): a glasshouse over the middle
        gx, gh = xc - 0.1 * half, 0.5 * half
    _geom(chassis, "_glass", box, [gh, B - 0.06, (roof - belt) / 2 - 0.02],
          [gx, 0, (roof + belt) / 2 - 0.02], "_glass")
    _geom(chassis, "_roof", box, [gh + 0.02, B - 0.05, 0.03], [gx, 0, roof - 0.02], "_paint")
    for name, x in (("_bumper_front", front + 0.06), ("_bumper_rear", rear - 0.06)):
        _geom(chassis, name, box, [0.08, B + 0.02, 0.07], [x, 0, bottom + 0.10], "_trim")
    for sy in (-1, 1):
        _geom(chassis, f"_lamp_{'lr'[sy > 0]}", box, [0.02, 0.14, 0.05],
              [front + 0.005, sy * (B - 0.18), belt - 0.10], "_lamp")
        _geom(chassis, f"_tail_{'lr'[sy > 0]}", box, [0.02, 0.12, 0.05],
              [rear - 0.005, sy * (B - 0.16), belt - 0.10], "_tail")
    _geom(chassis, "_sill", box, [half - 0.05, B + 0.01, 0.04], [xc, 0, bottom + 0.04], "_trim")


def _dress_wheel(spec: mujoco.MjSpec, name: str, z_cg: float,
                 body_half: float) -> list[tuple[str, str]]:
    """Spinning tyre, rim and spokes on wheel body ``name``; returns strut site pairs.

    A wheel on the centre line is drawn as a pair (one each side, struts outboard);
    a wheel off it is drawn where it is, its strut just outboard of the tyre.
    """
    wheel = spec.body(name)
    chassis = spec.body("chassis")
    wpos = np.asarray(wheel.pos, dtype=float)
    cpos = np.asarray(chassis.pos, dtype=float)
    if abs(wpos[1]) < 1e-9:
        sides = [-1.0, 1.0]  # a centre-line wheel: draw the pair
        offsets = [(s * _TRACK_HALF, s) for s in sides]
    else:
        offsets = [(0.0, math.copysign(1.0, wpos[1]))]
    hub = wheel.add_body()
    hub.name = f"{name}_spin"
    joint = hub.add_joint()
    joint.name = f"{name}_spin"
    joint.type = mujoco.mjtJoint.mjJNT_HINGE
    joint.axis = [0.0, 1.0, 0.0]
    hub.mass = 1e-6
    hub.inertia = [1e-6, 1e-6, 1e-6]
    hub.explicitinertial = True
    cyl, box = mujoco.mjtGeom.mjGEOM_CYLINDER, mujoco.mjtGeom.mjGEOM_BOX
    axis_y = [math.cos(math.pi / 4), math.sin(math.pi / 4), 0.0, 0.0]  # cylinder along y
    R = WHEEL_RADIUS
    pairs = []
    for i, (dy, side) in enumerate(offsets):
        _geom(hub, f"{name}_tyre{i}", cyl, [R, _TYRE_HALF], [0, dy, 0], "_tyre", quat=axis_y)
        _geom(hub, f"{name}_rim{i}", cyl, [0.62 * R, _TYRE_HALF + 0.004], [0, dy, 0], "_trim",
              quat=axis_y)
        _geom(hub, f"{name}_hubcap{i}", cyl, [0.16 * R, _TYRE_HALF + 0.012], [0, dy, 0],
              "_rim", quat=axis_y)
        for k in range(_SPOKES):
            a = 2 * math.pi * k / _SPOKES
            r = 0.34 * R
            quat = [math.cos(-a / 2), 0.0, math.sin(-a / 2), 0.0]  # about y
            _geom(hub, f"{name}_spoke{i}_{k}", box, [0.03, 0.006, 0.28 * R],
                  [r * math.sin(a), dy + side * (_TYRE_HALF + 0.008), r * math.cos(a)],
                  "_rim", quat=quat)
        y = side * _STRUT_Y if len(offsets) > 1 else wpos[1] + side * (_STRUT_Y - _TRACK_HALF)
        bottom = wheel.add_site()
        bottom.name = f"{name}_strut_bottom{i}"
        bottom.pos = [0.0, y - wpos[1], 0.0]
        bottom.group = _HIDDEN
        top = chassis.add_site()
        top.name = f"{name}_strut_top{i}"
        top.pos = [wpos[0] - cpos[0], y - cpos[1], 0.72 - z_cg]
        top.group = _HIDDEN
        _geom(chassis, f"{name}_mount{i}", box, [0.06, abs(y - side * body_half) / 2 + 0.02,
                                                 0.03],
              [wpos[0] - cpos[0], (y + side * body_half) / 2 - cpos[1], 0.72 - z_cg + 0.03],
              "_trim")
        pairs.append((bottom.name, top.name))
    return pairs


def dress_vehicle(spec: mujoco.MjSpec,
                  wheels: list[str] | None = None) -> tuple[list[str], list[tuple[str, str]]]:
    """Dress the vehicle in ``spec`` by body names; return spin joints and strut site pairs.

    ``wheels`` names the wheel bodies (one per corner of the vehicle's Layout);
    by default they are found by name (``wheel`` or ``*_wheel``).
    """
    names = [b.name for b in spec.bodies]
    if "chassis" not in names:
        raise RenderError("the display needs a body named 'chassis', found none")
    wheels = wheel_bodies(spec) if wheels is None else list(wheels)
    missing = [w for w in wheels if w not in names]
    if missing:
        raise RenderError(f"the display needs a wheel body named {missing[0]!r}, found none")
    _materials(spec)
    _hide_physics_geoms(spec, ["chassis", *wheels])
    z_cg = float(spec.body("chassis").pos[2])
    chassis = np.asarray(spec.body("chassis").pos, dtype=float)
    wheel_pos = [np.asarray(spec.body(w).pos, dtype=float) - chassis for w in wheels]
    body_half = _body_half([p[1] for p in wheel_pos])
    _dress_chassis(spec, [p[0] for p in wheel_pos] or [0.0], body_half)
    struts = []
    for w in wheels:
        struts += _dress_wheel(spec, w, z_cg, body_half)
    return [f"{w}_spin" for w in wheels], struts


def _events_on_road(road) -> list[tuple[str, float, float, str]]:
    """(kind, start, end, side) of the painted road features (m; side "both",
    "left" or "right": the track the event lies under)."""
    info = getattr(road, "info", None) or {}
    kind, start = info.get("kind"), info.get("start")
    if start is None:
        return []
    side = info.get("side", "both")
    if kind == "bump":
        return [("bump", start, start + info["bump_length"], side)]
    if kind == "pothole":
        return [("pothole", start, start + info["pothole_length"], side)]
    if kind == "step":
        return [("step", start, start + max(info.get("rise_length") or 0.0, 0.12), side)]
    return []


def _paint_road(  # noqa: C901 (one pass over the lane's paint; listed in pyproject)
        spec: mujoco.MjSpec, road, s_lo: float, s_hi: float, k: float) -> None:
    """Asphalt, edge lines, painted events and distance posts along [s_lo, s_hi] m.

    Every painted piece follows the height of the track it lies on; a one-sided
    event is painted only over its own track (the half of the lane with y > 0
    for the left track, y < 0 for the right one).
    """
    spec.geom("road").material = "_asphalt"
    if road is None:
        def height(s, track="left"):
            return np.zeros_like(np.asarray(s, dtype=float))
        slo, shi = s_lo, s_hi
    else:
        def height(s, track="left"):
            return k * road.height(s, track)
        slo, shi = max(s_lo, road.s0), min(s_hi, road.s_end)
    world = spec.worldbody
    box = mujoco.mjtGeom.mjGEOM_BOX
    hfield = spec.hfield("road")
    half_w = float(hfield.size[1])
    # A two-track heightfield (rows y < 0: right track, y > 0: left) has an even
    # number of rows, at least 4; a one-track one (every row the left track) has
    # 2 or 3. |y| beyond which a track's height does not depend on y: inner (m).
    two_track = hfield.nrow >= 4 and hfield.nrow % 2 == 0
    inner = half_w / (hfield.nrow - 1) if two_track else 0.0

    def _track_of(y):
        return "right" if two_track and y < 0 else "left"

    def strip(name, s0, s1, y, half_y, material, lift=0.004, pieces=None):
        n = pieces or max(1, int(math.ceil((s1 - s0) / 0.25)))
        edges = np.linspace(s0, s1, n + 1)
        z = height(edges, _track_of(y))
        for i in range(n):
            dx, dz = edges[i + 1] - edges[i], z[i + 1] - z[i]
            a = math.atan2(dz, dx)
            _geom(world, f"{name}_{i}", box, [math.hypot(dx, dz) / 2, half_y, 0.002],
                  [(edges[i] + edges[i + 1]) / 2, y, (z[i] + z[i + 1]) / 2 + lift], material,
                  quat=[math.cos(-a / 2), 0.0, math.sin(-a / 2), 0.0])

    def flat_runs(s0, s1, step, track):
        """Split [s0, s1] into stretches that are flat (one piece) or not (fine pieces)."""
        grid = np.arange(s0, s1 + step / 2, step)
        bumpy = np.abs(np.diff(height(grid, track))) > 1e-4
        out, i = [], 0
        while i < len(bumpy):
            j = i
            while j < len(bumpy) and bumpy[j] == bumpy[i]:
                j += 1
            out.append((grid[i], grid[j], bool(bumpy[i])))
            i = j
        return out

    # Far (left) edge: a solid line, one piece per flat stretch.
    for n, (a, b, bumpy) in enumerate(flat_runs(slo, shi, 0.25, _track_of(1.0))):
        strip(f"_line_far{n}", a, b, half_w - 0.12, 0.06, "_paint_white",
              pieces=None if bumpy else 1)
    # Near (right) edge: 2 m dashes every 5 m.
    for n, a in enumerate(np.arange(math.ceil(slo / 5.0) * 5.0, shi - 2.0, 5.0)):
        flat = np.ptp(height(np.linspace(a, a + 2.0, 9), _track_of(-1.0))) < 1e-4
        strip(f"_dash{n}", a, a + 2.0, -(half_w - 0.12), 0.06, "_paint_white",
              pieces=1 if flat else 8)
    # Painted events: across the lane, or over one track only.
    for n, (kind, a, b, side) in enumerate(_events_on_road(road)):
        if side == "both" or not two_track:  # one-track road: the event spans the lane
            bands = [(0.0, half_w - 0.2)]
        else:  # centre and half width of the band over that track
            lo, hi = inner + 0.03, half_w - 0.2
            sign = 1.0 if side == "left" else -1.0
            bands = [(sign * (lo + hi) / 2, (hi - lo) / 2)]
        for m, (y, half_y) in enumerate(bands):
            tag = f"{n}_{m}"
            if kind == "bump":
                stripes = max(2, int(round((b - a) / 0.3)))
                edges = np.linspace(a, b, stripes + 1)
                for i in range(stripes):
                    strip(f"_bump{tag}_{i}", edges[i], edges[i + 1], y, half_y,
                          "_paint_yellow" if i % 2 == 0 else "_paint_black", lift=0.006,
                          pieces=3)
            elif kind == "pothole":
                strip(f"_pothole{tag}", a - 0.05, b + 0.05, y, min(0.55, half_y), "_pothole",
                      lift=0.003, pieces=12)
            else:
                strip(f"_step{tag}", a, b, y, half_y, "_paint_yellow", lift=0.006)
    # Distance posts every 10 m on the far (left) side, a red top every 50 m.
    for s in np.arange(math.ceil(slo / 10.0) * 10.0, shi + 1e-9, 10.0):
        z = float(height(s, "left"))
        major = int(round(s)) % 50 == 0
        _geom(world, f"_post{int(round(s))}", box, [0.05, 0.05, 0.45],
              [s, half_w + 0.45, z + 0.45], "_post")
        _geom(world, f"_post_top{int(round(s))}", box, [0.06, 0.06, 0.08],
              [s, half_w + 0.45, z + 0.98], "_post_red" if major else "_paint_black")


def display_spec(result, quality: str, camera: str, exaggerate: float = 1.0):
    """The run's scene spec edited for drawing (see the module docstring).

    Parameters
    ----------
    result : SimResult
        The run drawn.
    quality : {"fast", "high"}
        Rendering quality.
    camera : str or None
        Camera name (None: the vehicle's default, :data:`DEFAULT_CAMERA`).
    exaggerate : float
        Vertical display scale about equilibrium.

    Returns
    -------
    spec, spins, struts
        The spec, the names of the wheel spin joints and the strut site pairs
        (bottom on the wheel, top on the chassis).
    """
    lay = result_layout(result)
    camera = check_camera(camera, lay.vehicle)
    behind = _ROAD_BEHIND_FRONT if camera == "front" else _ROAD_BEHIND
    s_lo = float(np.min(result.s_cg)) - behind
    s_hi = float(np.max(result.s_cg)) + _ROAD_AHEAD
    fast = quality == "fast"
    road = display_road(result.road_profile, s_lo, s_hi, FAST_ROAD_COLUMNS if fast else None)
    spec = build_spec(result.params, road, result.model_options)
    hfield = spec.hfield("road")
    ncol = hfield.ncol
    if hfield.nrow == 3:  # one row of cells: the road is constant across the lane
        hfield.nrow = 2
        hfield.userdata = list(hfield.userdata)[: 2 * ncol]
    elif (hfield.nrow > _DISPLAY_TWO_TRACK_ROWS  # two tracks: 3 rows of cells suffice
          and np.abs(lay.corner_y).min() - _TYRE_HALF
          > float(hfield.size[1]) / (_DISPLAY_TWO_TRACK_ROWS - 1)):
        data = np.asarray(hfield.userdata, dtype=float).reshape(hfield.nrow, ncol)
        half = _DISPLAY_TWO_TRACK_ROWS // 2
        hfield.nrow = _DISPLAY_TWO_TRACK_ROWS
        hfield.userdata = np.concatenate([np.tile(data[0], half),
                                          np.tile(data[-1], half)]).tolist()
    road_geom = spec.geom("road")
    if exaggerate != 1.0:
        size = list(hfield.size)
        size[2] *= exaggerate
        hfield.size = size
        pos = list(road_geom.pos)
        pos[2] *= exaggerate
        road_geom.pos = pos
    ground = spec.geom("ground")
    ground_half = float(hfield.size[0]) + 200.0  # m
    ground.size = [ground_half, 200.0, 10.0]
    ground.pos = [float(road_geom.pos[0]), 0.0, float(ground.pos[2])]
    _add_sky(spec, camera)
    spins, struts = dress_vehicle(spec, [c.element("wheel") for c in lay.corners])
    _paint_road(spec, result.road_profile, s_lo, s_hi, exaggerate)
    return spec, spins, struts


def result_layout(result):
    """The run's :class:`~halfcar_mj.vehicles.Layout` (from its params if not stored).

    Parameters
    ----------
    result : SimResult
        The run.
    """
    lay = getattr(result, "layout", None)
    return vehicle_layout(result.params) if lay is None else lay


def display_model(spec: mujoco.MjSpec, quality: str, size: tuple[int, int]) -> mujoco.MjModel:
    """Compile a display spec with buffer, multisampling and shadows set for ``quality``.

    Parameters
    ----------
    spec : mujoco.MjSpec
        A spec from :func:`display_spec`.
    quality : {"fast", "high"}
        Rendering quality.
    size : (int, int)
        Offscreen buffer (width, height) in pixels.
    """
    model = spec.compile()
    w, h = size
    model.vis.global_.offwidth = max(w, 16)
    model.vis.global_.offheight = max(h, 16)
    fast = quality == "fast"
    model.vis.quality.offsamples = 0 if fast else 4
    if fast:
        model.vis.quality.shadowsize = 16
    else:  # llvmpipe draws the shadow map on the CPU: 2048 looks the same here, 4x cheaper
        model.vis.quality.shadowsize = min(int(model.vis.quality.shadowsize), _HIGH_SHADOW_SIZE)
    return model


def same_display(a, b) -> bool:
    """True when two runs can share one display model (same car, road and span).

    Parameters
    ----------
    a, b : SimResult
        The runs.
    """
    return (
        a.params == b.params
        and a.model_options == b.model_options
        and (a.road_profile is b.road_profile or a.road_profile == b.road_profile)
        and np.min(a.s_cg) == np.min(b.s_cg)
        and np.max(a.s_cg) == np.max(b.s_cg)
    )


def _coil_shape() -> np.ndarray:
    """Points of a unit-length helix along z (x, y in m, z in 0..1), ends on the axis."""
    turns, per_turn, radius, _ = _COIL
    n = turns * per_turn
    a = 2 * math.pi * np.arange(n + 1) / per_turn
    z = np.linspace(0.06, 0.94, n + 1)
    pts = np.column_stack([radius * np.cos(a), radius * np.sin(a), z])
    return np.vstack([[0.0, 0.0, 0.0], pts, [0.0, 0.0, 1.0]])


class DisplayScene:
    """One display model with its data, scene and MuJoCo render context.

    Parameters
    ----------
    result : SimResult
        The run drawn (others with :func:`same_display` may share the scene).
    quality : {"fast", "high"}
        Rendering quality.
    size : (int, int)
        Whole frame (width, height) in pixels.
    pane_size : (int, int)
        This pane's (width, height) in pixels (sets the field of view).
    camera : str or None
        Camera name (None: the vehicle's default).
    font_scale : int
        MuJoCo font scale (%).
    exaggerate : float
        Vertical display scale about equilibrium.
    """

    def __init__(self, result, quality, size, pane_size, camera, font_scale,
                 exaggerate=1.0) -> None:
        self.exaggerate = float(exaggerate)
        self.layout = lay = result_layout(result)
        camera = check_camera(camera, lay.vehicle)
        spec, spins, struts = display_spec(result, quality, camera, self.exaggerate)
        self.model = m = display_model(spec, quality, size)
        self.spin_adr = np.array([m.joint(j).qposadr[0] for j in spins], dtype=int)
        # Only the struts on the camera's side: the body hides the others.
        cam_y = float(m.cam_pos[m.camera(camera).id][1])
        near = [(a, b) for a, b in struts
                if abs(cam_y) < 1e-9 or m.site_pos[m.site(b).id][1] * cam_y > 0]
        self.struts = np.array([[m.site(a).id, m.site(b).id] for a, b in near],
                               dtype=int).reshape(-1, 2)
        self.wheel_radius = WHEEL_RADIUS
        self.option = mujoco.MjvOption()
        self.car = Vehicle(m, result.params)
        self.data = self.car.data
        self.qpos_adr = np.array([m.joint(j).qposadr[0] for j in lay.joints])
        cam_id = m.camera(camera).id
        fovx = math.atan(math.tan(math.radians(m.cam_fovy[cam_id]) / 2) * _REF_ASPECT)
        aspect = pane_size[0] / pane_size[1]
        fovy = math.degrees(2 * math.atan(math.tan(fovx) / aspect))
        m.cam_fovy[cam_id] = max(fovy, _MIN_FOVY)
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self.camera.fixedcamid = cam_id
        self.scene = mujoco.MjvScene(m, maxgeom=m.ngeom + len(self.struts) * (
            _COIL[0] * _COIL[1] + 1) + 50)
        flags = self.scene.flags
        high = quality == "high"
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = high
        flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = False
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = high
        # lazy: the GL backend is chosen (and probed) only when a scene is first drawn
        from halfcar_mj import _gl

        self.context = _gl.mjr_context(m, font_scale)
        self._coil = _coil_shape()
        self._line_px = max(1.5, pane_size[1] / 160.0)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self.context)
        self.zero = np.zeros(lay.n_corners)
        # Vertical scaling per joint of layout.joints: the slides (body_z, the wheels)
        # and the body angles (pitch, roll: corner heights -x theta, +y phi) all
        # scale with K; the reference (equilibrium) qpos is 0 for every joint.
        self._scale = np.full(len(lay.joints), self.exaggerate)

    def set(self, result, k: int) -> None:
        """Pose the display model at sample ``k`` of ``result``.

        The wheels turn by distance / radius: the spin angle is ``s_cg[k] / R``
        (a hinge about +y with a positive angle moves the tyre's top forward).
        """
        d = self.data
        self.car.place(result.s_cg[k], result.road[k] * self.exaggerate, self.zero)
        d.qpos[self.qpos_adr] = result.qpos[k] * self._scale
        d.qpos[self.spin_adr] = result.s_cg[k] / self.wheel_radius
        mujoco.mj_kinematics(self.model, d)  # bodies and sites
        mujoco.mj_camlight(self.model, d)  # cameras and lights

    def draw(self, rect: mujoco.MjrRect) -> None:
        """Draw the posed scene into ``rect`` of the offscreen buffer."""
        mujoco.mjv_updateScene(
            self.model, self.data, self.option, None, self.camera,
            mujoco.mjtCatBit.mjCAT_ALL, self.scene,
        )
        self._add_struts()
        mujoco.mjr_render(rect, self.scene, self.context)

    def _add_struts(self) -> None:
        """Coil springs and dampers from each hub to the body, in the current pose."""
        scn, xpos = self.scene, self.data.site_xpos
        # Lines (width in pixels) are far cheaper on llvmpipe than capsules.
        unit, cap = self._coil, mujoco.mjtGeom.mjGEOM_LINE
        eye, size = np.eye(3).ravel(), np.zeros(3)
        for bottom, top in self.struts:
            a, b = xpos[bottom], xpos[top]
            axis = b - a
            length = float(np.linalg.norm(axis))
            if length < 1e-6 or scn.ngeom + len(unit) + 1 > scn.maxgeom:
                continue
            ez = axis / length
            ex = np.cross([0.0, 1.0, 0.0], ez)
            ex /= np.linalg.norm(ex)
            ey = np.cross(ez, ex)
            pts = a + np.outer(unit[:, 2] * length, ez) + np.outer(unit[:, 0], ex) + np.outer(
                unit[:, 1], ey)
            for p, q in zip(pts[:-1], pts[1:]):
                g = scn.geoms[scn.ngeom]
                mujoco.mjv_initGeom(g, cap, size, size, eye, SPRING_RGBA)
                mujoco.mjv_connector(g, cap, self._line_px, p, q)
                scn.ngeom += 1
            g = scn.geoms[scn.ngeom]
            mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_CYLINDER, size, size, eye, DAMPER_RGBA)
            mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_CYLINDER, 0.022, a, a + 0.8 * axis)
            scn.ngeom += 1

    def free(self) -> None:
        """Release the MuJoCo render context."""
        self.context.free()
