"""Build the MuJoCo half-car from a VehicleParams and a road, and reach it by name.

``models/halfcar.xml`` holds the vehicle and ``models/scene.xml`` the road, light
and sky; both ship inside the package. :func:`build_spec` edits the canonical
scene through :class:`mujoco.MjSpec` so that every physical number comes from one
:class:`~halfcar_mj.params.VehicleParams` (no copied XML).

Geometry (fixed, visual only): CG 0.8 m above the road at equilibrium, wheel
centres 0.3 m above it, suspension tendons vertical between the body at CG
height and the wheel centre, tire tendons from the wheel centre to the road
point under it.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import mujoco
import numpy as np

from halfcar_mj.errors import ParameterError
from halfcar_mj.params import GRAVITY, VehicleParams

#: Height of the CG above the road at static equilibrium (m, visual choice).
CG_HEIGHT = 0.8
#: Height of the wheel centres above the road at static equilibrium (m), = wheel radius.
WHEEL_RADIUS = 0.3
#: Half width of the road heightfield (m).
ROAD_HALF_WIDTH = 1.5
#: Upper end of the tire spring's dead band when tires are unilateral (m).
_LIFTOFF_LENGTH = 1.0e3

JOINTS = ("body_z", "body_pitch", "front_wheel_z", "rear_wheel_z")
TENDONS = ("front_suspension", "rear_suspension", "front_tire", "rear_tire")
ACTUATORS = ("u_front", "u_rear")
ROAD_BODIES = ("front_road", "rear_road")


def model_dir() -> Path:
    """Folder holding ``halfcar.xml`` and ``scene.xml``.

    The wheel ships the repository's top-level ``models/`` as ``halfcar_mj/models``;
    an editable install falls back to the repository folder.
    """
    packaged = Path(str(resources.files("halfcar_mj"))) / "models"
    if (packaged / "scene.xml").is_file():
        return packaged
    return Path(__file__).resolve().parent.parent / "models"


def _check_positive(name: str, value: float, unit: str, allow_zero: bool = False) -> float:
    ok = np.isfinite(value) and (value >= 0 if allow_zero else value > 0)
    if isinstance(value, bool) or not ok:
        rule = ">= 0" if allow_zero else "> 0"
        raise ParameterError(f"{name} must be a finite number {rule} {unit}, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class ModelOptions:
    """Options of the MuJoCo model that are not vehicle parameters.

    Attributes
    ----------
    u_max : tuple of float
        Actuator force limits (front, rear) in N; they become ``ctrlrange``.
    actuator_lag : float
        First-order actuator time constant in s (MuJoCo ``dyntype="filter"``);
        0 means the force follows the command at once.
    unilateral_tires : bool
        If True the tire spring only pushes (a dead band on ``springlength``) so
        a wheel can lift off. Tire damping, if any, is not gated (documented
        limitation).
    timestep : float
        Physics time step in s.
    integrator : str
        MuJoCo integrator: ``"Euler"`` (default; semi-implicit, and the one
        whose step the analytic discretisation reproduces to 1e-10),
        ``"implicitfast"``, ``"implicit"`` or ``"RK4"``.
    """

    u_max: tuple[float, float] = (3000.0, 3000.0)
    actuator_lag: float = 0.0
    unilateral_tires: bool = False
    timestep: float = 0.001
    integrator: str = "Euler"

    def __post_init__(self) -> None:
        u = tuple(np.broadcast_to(np.asarray(self.u_max, dtype=float), (2,)))
        for side, value in zip(("front", "rear"), u):
            _check_positive(f"u_max ({side})", value, "N")
        object.__setattr__(self, "u_max", (float(u[0]), float(u[1])))
        _check_positive("actuator_lag", self.actuator_lag, "s", allow_zero=True)
        _check_positive("timestep", self.timestep, "s")
        if self.integrator not in _INTEGRATORS:
            raise ParameterError(
                f"integrator must be one of {sorted(_INTEGRATORS)}, got {self.integrator!r}"
            )


_INTEGRATORS = {
    "Euler": mujoco.mjtIntegrator.mjINT_EULER,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "RK4": mujoco.mjtIntegrator.mjINT_RK4,
}


def _road_grid(road) -> tuple[np.ndarray, float, float]:
    """(z, s0, s_end) of a road profile, or a flat 400 m road when None."""
    if road is None:
        return np.zeros(401), -200.0, 200.0
    z = np.asarray(road.z, dtype=float)
    s0 = float(road.s0)
    return z, s0, s0 + float(road.ds) * (len(z) - 1)


def build_spec(
    params: VehicleParams | None = None, road=None, options: ModelOptions | None = None
) -> mujoco.MjSpec:
    """Return the scene as an :class:`mujoco.MjSpec` with params, road and options applied.

    Parameters
    ----------
    params : VehicleParams, optional
        Vehicle parameters (seed Table 2 when omitted).
    road : RoadProfile, optional
        Road profile (``z``, ``ds``, ``s0``); a flat road when omitted.
    options : ModelOptions, optional
    """
    p = VehicleParams() if params is None else params
    o = ModelOptions() if options is None else options
    spec = mujoco.MjSpec.from_file(str(model_dir() / "scene.xml"))
    spec.option.timestep = o.timestep
    spec.option.integrator = _INTEGRATORS[o.integrator]
    spec.option.gravity = [0.0, 0.0, -GRAVITY]

    l1, l2 = p.cg_to_front, p.cg_to_rear
    chassis = spec.body("chassis")
    chassis.mass = p.body_mass
    chassis.inertia = [max(p.pitch_inertia, 1e-9) * 0.25, p.pitch_inertia, p.pitch_inertia]
    chassis.explicitinertial = True
    spec.site("front_suspension_top").pos = [l1, 0.0, 0.0]
    spec.site("rear_suspension_top").pos = [-l2, 0.0, 0.0]
    wheels = (("front", l1, p.front_unsprung_mass), ("rear", -l2, p.rear_unsprung_mass))
    for side, x, mass in wheels:
        wheel = spec.body(f"{side}_wheel")
        wheel.pos = [x, 0.0, WHEEL_RADIUS]
        wheel.mass = mass
        wheel.inertia = [1.0, 1.0, 1.0]
        wheel.explicitinertial = True
        spec.body(f"{side}_road").pos = [x, 0.0, 0.0]

    susp_load = p.static_suspension_load
    tire_load = p.static_tire_load
    travel = CG_HEIGHT - WHEEL_RADIUS
    springs = {
        "front_suspension": (p.front_spring_stiffness, p.front_damping, susp_load[0], travel),
        "rear_suspension": (p.rear_spring_stiffness, p.rear_damping, susp_load[1], travel),
        "front_tire": (p.front_tire_stiffness, p.front_tire_damping, tire_load[0], WHEEL_RADIUS),
        "rear_tire": (p.rear_tire_stiffness, p.rear_tire_damping, tire_load[1], WHEEL_RADIUS),
    }
    for name, (k, c, load, length) in springs.items():
        tendon = spec.tendon(name)
        tendon.stiffness = [k, 0.0, 0.0]
        tendon.damping = [c, 0.0, 0.0]
        # Unloaded length: the spring carries the static load at the equilibrium length.
        free = length + load / k
        high = _LIFTOFF_LENGTH if (o.unilateral_tires and name.endswith("tire")) else free
        tendon.springlength = [free, high]

    for name, umax in zip(ACTUATORS, o.u_max):
        act = spec.actuator(name)
        act.ctrlrange = [-umax, umax]
        act.ctrllimited = True
        if o.actuator_lag > 0:
            act.dyntype = mujoco.mjtDyn.mjDYN_FILTEREXACT
            act.dynprm = [o.actuator_lag] + [0.0] * 9
            act.actlimited = False

    key = spec.key("equilibrium")
    key.mpos = [0.0, 0.0, 0.0, l1, 0.0, 0.0, -l2, 0.0, 0.0]

    # Road heightfield: three identical rows across the lane; columns along x.
    z, s0, s_end = _road_grid(road)
    if len(z) < 2 or not np.all(np.isfinite(z)):
        raise ParameterError(f"road.z must hold >= 2 finite heights, got {len(z)} values")
    zmin = float(z.min())
    elev = max(float(z.max()) - zmin, 1e-6)
    hfield = spec.hfield("road")
    hfield.nrow, hfield.ncol = 3, len(z)
    hfield.size = [(s_end - s0) / 2.0, ROAD_HALF_WIDTH, elev, 0.2]
    hfield.userdata = np.tile((z - zmin) / elev, 3).tolist()
    spec.geom("road").pos = [(s0 + s_end) / 2.0, 0.0, zmin]
    return spec


def build_model(
    params: VehicleParams | None = None, road=None, options: ModelOptions | None = None, **kw
) -> mujoco.MjModel:
    """Compile the half-car scene for a VehicleParams and a road.

    Parameters
    ----------
    params : VehicleParams, optional
        Vehicle parameters; the seed's Table 2 when omitted.
    road : RoadProfile, optional
        Road profile; flat when omitted.
    options : ModelOptions, optional
        Model options; keyword arguments of :class:`ModelOptions` may be given
        directly instead (``build_model(p, u_max=2000.0)``).

    Returns
    -------
    mujoco.MjModel
    """
    if kw:
        if options is not None:
            raise ParameterError("give either options=ModelOptions(...) or keywords, not both")
        valid = sorted(ModelOptions.__dataclass_fields__)
        unknown = sorted(set(kw) - set(valid))
        if unknown:
            raise ParameterError(f"unknown model option {unknown[0]!r}; expected one of {valid}")
        options = ModelOptions(**kw)
    return build_spec(params, road, options).compile()


class RoadSampler:
    """Road height under a point, read from the compiled model's heightfield.

    The heightfield (float32 data in ``model.hfield_data``) is the one source of
    truth: MuJoCo's triangles interpolate linearly between columns, and so does
    this sampler, so it agrees with :func:`mujoco.mj_ray` onto the road.
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        hid = model.hfield("road").id
        gid = model.geom("road").id
        nrow, ncol = int(model.hfield_nrow[hid]), int(model.hfield_ncol[hid])
        adr = int(model.hfield_adr[hid])
        data = np.asarray(model.hfield_data[adr : adr + nrow * ncol], dtype=float)
        rx, _, elev, _ = model.hfield_size[hid]
        cx, _, cz = model.geom_pos[gid]
        row = data.reshape(nrow, ncol)[nrow // 2]
        self.s = cx - rx + 2.0 * rx * np.arange(ncol) / (ncol - 1)
        self.z = cz + elev * row
        self.slopes = np.diff(self.z) / np.diff(self.s)

    def height(self, s: np.ndarray) -> np.ndarray:
        """Road height (m) at distance s (m); the edge value outside the field."""
        return np.interp(s, self.s, self.z)

    def slope(self, s: np.ndarray) -> np.ndarray:
        """dz/ds of the segment containing s (right-continuous), 0 outside."""
        s = np.asarray(s, dtype=float)
        i = np.searchsorted(self.s, s, side="right") - 1
        inside = (i >= 0) & (i < len(self.slopes))
        return np.where(inside, self.slopes[np.clip(i, 0, len(self.slopes) - 1)], 0.0)


class HalfCar:
    """Named read-outs and writes on a compiled half-car (the dm_control "Physics").

    Parameters
    ----------
    model : mujoco.MjModel
        A model from :func:`build_model`.
    params : VehicleParams
        The parameters it was built from (for the state maps).
    """

    def __init__(self, model: mujoco.MjModel, params: VehicleParams) -> None:
        from halfcar_mj.analytic import joint_maps

        self.model = model
        self.params = params
        self.data = mujoco.MjData(model)
        self.qpos_adr = np.array([model.joint(j).qposadr[0] for j in JOINTS])
        self.dof_adr = np.array([model.joint(j).dofadr[0] for j in JOINTS])
        self.actuator_id = np.array([model.actuator(a).id for a in ACTUATORS])
        self.carrier_mocap = int(model.body_mocapid[model.body("carrier").id])
        self.road_mocap = np.array([model.body_mocapid[model.body(b).id] for b in ROAD_BODIES])
        self.tire_tendon = np.array([model.tendon(t).id for t in ("front_tire", "rear_tire")])
        self.susp_tendon = np.array(
            [model.tendon(t).id for t in ("front_suspension", "rear_suspension")]
        )
        self.tire_damping = np.array(
            [params.front_tire_damping, params.rear_tire_damping], dtype=float
        )
        self.P, self.V = joint_maps(params)
        self.P_inv = np.linalg.inv(self.P)
        self.V_inv = np.linalg.inv(self.V)
        self.road = RoadSampler(model)
        self.axle_x = np.array([params.cg_to_front, -params.cg_to_rear])
        self.reset()

    # --------------------------------------------------------------- writes
    def reset(self, s_cg: float = 0.0) -> None:
        """Static equilibrium on the road (keyframe ``equilibrium``), CG at distance s_cg (m)."""
        mujoco.mj_resetDataKeyframe(self.model, self.data, self.model.key("equilibrium").id)
        self.place(s_cg, self.road.height(s_cg + self.axle_x), np.zeros(2))
        mujoco.mj_forward(self.model, self.data)

    def place(self, s_cg: float, road_z: np.ndarray, road_zdot: np.ndarray) -> None:
        """Move the carrier to s_cg (m) and the road points to heights road_z (m).

        road_zdot (m/s) enters through the tire damping: mocap bodies carry no
        velocity, so the c_t * dz_r/dt force is applied as ``qfrc_applied`` on
        the wheel joints.
        """
        d = self.data
        d.mocap_pos[self.carrier_mocap, 0] = s_cg
        d.mocap_pos[self.road_mocap, 0] = s_cg + self.axle_x
        d.mocap_pos[self.road_mocap, 2] = road_z
        d.qfrc_applied[self.dof_adr[2:]] = self.tire_damping * road_zdot

    def set_state(self, x: np.ndarray, road_z: np.ndarray) -> None:
        """Set joint positions and velocities from a Table 1 state x (8,) and road heights."""
        xp = np.asarray(x[:4], dtype=float).copy()
        xp[2:] += road_z
        self.data.qpos[self.qpos_adr] = self.P_inv @ xp
        self.data.qvel[self.dof_adr] = self.V_inv @ np.asarray(x[4:], dtype=float)

    # ---------------------------------------------------------------- reads
    def road_heights(self) -> np.ndarray:
        """Heights of the two road points (m)."""
        return self.data.mocap_pos[self.road_mocap, 2].copy()

    def state(self) -> np.ndarray:
        """The Table 1 state x (8,) from the joints and the road points."""
        x = np.empty(8)
        x[:4] = self.P @ self.data.qpos[self.qpos_adr]
        x[2:4] -= self.data.mocap_pos[self.road_mocap, 2]
        x[4:] = self.V @ self.data.qvel[self.dof_adr]
        return x
