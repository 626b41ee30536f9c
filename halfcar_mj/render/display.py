"""The display model: what is drawn, built from the run's physics spec by name.

A :class:`~halfcar_mj.simulate.SimResult` is replayed, not re-simulated: the
run's scene spec (:func:`halfcar_mj.model.build_spec`) is edited for drawing
only, compiled, and for every frame the sample k = round(t / dt) is written
into it (joint positions by name, the carrier at ``s_cg[k]``, the road points
at ``road[k]``) and the kinematics are computed. The physics model itself is
never changed: everything added here lives in a separate, display-only model.

Display edits:
- the road heightfield is cut to the stretch the camera can see during the
  run, with a single row of cells across the lane (the road is constant across
  it) and, at ``quality="fast"``, at most :data:`FAST_ROAD_COLUMNS` columns;
- the infinite ground plane becomes a finite one;
- one flat sky wall faces the chosen camera (no skybox, so no cube seam);
- ``exaggerate`` scales every vertical display coordinate (road, wheels,
  body) about the flat-road equilibrium.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import mujoco
import numpy as np

from halfcar_mj.errors import RenderError
from halfcar_mj.model import JOINTS, HalfCar, build_spec

#: Largest number of road heightfield columns drawn at ``quality="fast"``.
FAST_ROAD_COLUMNS = 1200
#: Road kept ahead of / behind the car in the display model (m).
_ROAD_AHEAD, _ROAD_BEHIND = 90.0, 40.0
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
    """The run's road cut to [s_lo, s_hi] m (resampled to <= max_columns columns)."""
    if road is None:
        return None
    z = np.asarray(road.z, dtype=float)
    ds, s0 = float(road.ds), float(road.s0)
    s_end = s0 + ds * (len(z) - 1)
    lo, hi = max(s_lo, s0), min(s_hi, s_end)
    if hi - lo < 2 * ds:
        return road
    i0 = int(math.floor((lo - s0) / ds))
    i1 = int(math.ceil((hi - s0) / ds))
    z, s0 = z[i0 : i1 + 1], s0 + i0 * ds
    if max_columns is not None and len(z) > max_columns:
        s = s0 + ds * np.arange(len(z))
        s_new = np.linspace(s[0], s[-1], max_columns)
        z = np.interp(s_new, s, z)
        ds = float(s_new[1] - s_new[0])
    return SimpleNamespace(z=z, ds=ds, s0=s0)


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


def display_spec(result, quality: str, camera: str, exaggerate: float = 1.0) -> mujoco.MjSpec:
    """The run's scene spec edited for drawing (see the module docstring)."""
    s_lo = float(np.min(result.s_cg)) - _ROAD_BEHIND
    s_hi = float(np.max(result.s_cg)) + _ROAD_AHEAD
    fast = quality == "fast"
    road = display_road(result.road_profile, s_lo, s_hi, FAST_ROAD_COLUMNS if fast else None)
    spec = build_spec(result.params, road, result.model_options)
    names = [c.name for c in spec.cameras]
    if camera not in names:
        raise RenderError(f"camera must be one of {', '.join(names)}, got {camera!r}")
    hfield = spec.hfield("road")
    if hfield.nrow == 3:  # one row of cells: the road is constant across the lane
        ncol = hfield.ncol
        hfield.nrow = 2
        hfield.userdata = list(hfield.userdata)[: 2 * ncol]
    road_geom = spec.geom("road")
    if exaggerate != 1.0:
        size = list(hfield.size)
        size[2] *= exaggerate
        hfield.size = size
        pos = list(road_geom.pos)
        pos[2] *= exaggerate
        road_geom.pos = pos
    ground = spec.geom("ground")
    half = float(hfield.size[0]) + 200.0
    ground.size = [half, 200.0, 10.0]
    ground.pos = [float(road_geom.pos[0]), 0.0, float(ground.pos[2])]
    _add_sky(spec, camera)
    return spec


def display_model(spec: mujoco.MjSpec, quality: str, size: tuple[int, int]) -> mujoco.MjModel:
    """Compile a display spec with buffer, multisampling and shadows set for ``quality``."""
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
    """True when two runs can share one display model (same car, road and span)."""
    return (
        a.params == b.params
        and a.model_options == b.model_options
        and (a.road_profile is b.road_profile or a.road_profile == b.road_profile)
        and np.min(a.s_cg) == np.min(b.s_cg)
        and np.max(a.s_cg) == np.max(b.s_cg)
    )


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
    camera : str
        Camera name.
    font_scale : int
        MuJoCo font scale (%).
    exaggerate : float
        Vertical display scale about equilibrium.
    """

    def __init__(self, result, quality, size, pane_size, camera, font_scale,
                 exaggerate=1.0) -> None:
        self.exaggerate = float(exaggerate)
        spec = display_spec(result, quality, camera, self.exaggerate)
        self.model = m = display_model(spec, quality, size)
        self.car = HalfCar(m, result.params)
        self.data = self.car.data
        self.qpos_adr = np.array([m.joint(j).qposadr[0] for j in JOINTS])
        cam_id = m.camera(camera).id
        fovx = math.atan(math.tan(math.radians(m.cam_fovy[cam_id]) / 2) * _REF_ASPECT)
        aspect = pane_size[0] / pane_size[1]
        fovy = math.degrees(2 * math.atan(math.tan(fovx) / aspect))
        m.cam_fovy[cam_id] = max(fovy, _MIN_FOVY)
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self.camera.fixedcamid = cam_id
        self.option = mujoco.MjvOption()
        self.scene = mujoco.MjvScene(m, maxgeom=400)
        flags = self.scene.flags
        high = quality == "high"
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = high
        flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = False
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = high
        from halfcar_mj import _gl

        self.context = _gl.mjr_context(m, font_scale)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self.context)
        self.zero = np.zeros(2)
        # Vertical scaling: joint z offsets (body_z, wheel z) and pitch scale with K;
        # the reference (equilibrium) qpos is 0 for every joint (keyframe).
        self._scale = np.full(len(JOINTS), self.exaggerate)

    def set(self, result, k: int) -> None:
        """Pose the display model at sample ``k`` of ``result``."""
        d = self.data
        self.car.place(result.s_cg[k], result.road[k] * self.exaggerate, self.zero)
        d.qpos[self.qpos_adr] = result.qpos[k] * self._scale
        mujoco.mj_fwdPosition(self.model, d)  # kinematics, cameras, tendon paths

    def draw(self, rect: mujoco.MjrRect) -> None:
        """Draw the posed scene into ``rect`` of the offscreen buffer."""
        mujoco.mjv_updateScene(
            self.model, self.data, self.option, None, self.camera,
            mujoco.mjtCatBit.mjCAT_ALL, self.scene,
        )
        mujoco.mjr_render(rect, self.scene, self.context)

    def free(self) -> None:
        """Release the MuJoCo render context."""
        self.context.free()
