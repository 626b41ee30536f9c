"""The result of a run, :class:`SimResult`, and its assembly from the recorded rows.

Every engine (one MjData, a :class:`mujoco.batch.Batch`, the linear map)
records the same signals (:class:`Signals`), and :func:`build_result` turns them
into a SimResult, so a result does not depend on the path that produced it. The
MuJoCo loops read them from the recorded rows (:data:`halfcar_mj.engine.plan.STATE_SPEC`)
and sensors (:func:`assemble`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from halfcar_mj.model import ModelOptions
from halfcar_mj.tire import contact_loads
from halfcar_mj.vehicles import Layout

if TYPE_CHECKING:
    from halfcar_mj.engine.plan import Plan


@dataclass(frozen=True)
class SimResult:
    """One simulated run of any vehicle, sampled at every physics step t_k = k dt.

    All arrays have N rows; sample k holds the state at t_k, the force applied
    over [t_k, t_k + dt) and the accelerations MuJoCo computed at t_k. Per-corner
    columns follow ``layout.corners`` (pitch car: front, rear).

    Attributes
    ----------
    t : (N,) s
    x : (N, n) the vehicle's state (pitch car: Table 1; m, m/s)
    u : (N, n_c) N, force applied by the actuators (after saturation and lag)
    u_cmd : (N, n_c) N, force commanded by the controller
    road : (N, n_c) m, road height under each wheel
    road_velocity : (N, n_c) m/s, dz_r/dt under each wheel
    z_c : (N,) m, body bounce at the CG
    phi : (N,) rad, pitch (+ nose down), or None when the vehicle has no pitch
    roll : (N,) rad, roll (+ left side up), or None when the vehicle has no roll
    z_c_acc : (N,) m/s^2, body vertical acceleration at the CG (MuJoCo sensor, no gravity)
    phi_acc, roll_acc : (N,) rad/s^2, pitch and roll acceleration (MuJoCo sensor), or None
    travel : (N, n_c) m, suspension deflection z_s - z_u
    tire_deflection : (N, n_c) m, z_u - z_r
    corner_velocity, wheel_velocity : (N, n_c) m/s, body-corner and wheel vertical velocity
    tire_load : (N, n_c) N, tire normal load (static + dynamic); with contact tires the
        road's vertical contact force on each tread (MuJoCo's contact data, 0 in the air)
    static_tire_load : (n_c,) N
    wheel_off_ground : (N, n_c) bool, tire spring unloaded (unilateral tires), or no
        contact between tread and road (contact tires)
    actuator_power : (N, n_c) W, u * d(travel)/dt, power the actuators inject
    s_cg : (N,) m, distance of the CG along the road
    qpos, qvel : (N, nq), the MuJoCo joints in ``layout.joints`` order
    controller : str; controller_settings : dict
    params : the plant's parameters; speed : m/s; dt, control_dt : s
    scenario : str
    model_options : ModelOptions, the model the run used
    road_profile : RoadProfile, the road (rebuilds the model with build_model for replay)
    layout : Layout, the vehicle's structure
    engine : str, the engine that produced the run: ``"mujoco"`` or ``"linear"``
    engine_deviation : float or None, the measured max |delta| / peak between the
        engines for this run's configuration (:mod:`halfcar_mj.engine.proof`), when
        one was measured (``engine="auto"`` or a re-check); None otherwise
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    u_cmd: np.ndarray
    road: np.ndarray
    road_velocity: np.ndarray
    z_c: np.ndarray
    phi: np.ndarray | None
    z_c_acc: np.ndarray
    phi_acc: np.ndarray | None
    tire_load: np.ndarray
    static_tire_load: np.ndarray
    wheel_off_ground: np.ndarray
    actuator_power: np.ndarray
    s_cg: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    controller: str
    controller_settings: dict
    params: object
    speed: float
    dt: float
    control_dt: float
    scenario: str = ""
    model_options: ModelOptions = field(default_factory=ModelOptions)
    road_profile: object = None
    layout: Layout | None = None
    roll: np.ndarray | None = None
    roll_acc: np.ndarray | None = None
    travel: np.ndarray | None = None
    tire_deflection: np.ndarray | None = None
    corner_velocity: np.ndarray | None = None
    wheel_velocity: np.ndarray | None = None
    engine: str = "mujoco"
    engine_deviation: float | None = None

    @property
    def duration(self) -> float:
        """Simulated time span N dt (s)."""
        return len(self.t) * self.dt

    @property
    def vehicle(self) -> str:
        """Vehicle name (``"quarter"``, ``"pitch"``, ``"roll"``, ``"full"``)."""
        if self.layout is None:
            raise AttributeError("this SimResult was made without a layout: no vehicle name")
        return self.layout.vehicle



@dataclass(frozen=True)
class RunLabel:
    """What a result records about its run besides its signals.

    Attributes
    ----------
    scenario : str
        Scenario name.
    model_options : ModelOptions
        The options the model was built with.
    road_profile : RoadProfile or None
        The road (the video rebuilds the model from it).
    """

    scenario: str = ""
    model_options: ModelOptions = field(default_factory=ModelOptions)
    road_profile: object = None


@dataclass(frozen=True)
class Signals:
    """The recorded signals of one run, in joint coordinates (any engine).

    Attributes
    ----------
    t, s_cg : (N,) s, m
    qpos, qvel : (N, nq) the joints in ``layout.joints`` order, m or rad, m/s or rad/s
    road_z, road_zdot : (N, n_c) m, m/s under each wheel
    u, u_cmd : (N, n_c) N, applied and commanded forces
    body_acc : dict of (N,) arrays, the body's accelerations by degree of freedom
        (``"z"`` m/s^2 without gravity; ``"pitch"``, ``"roll"`` rad/s^2)
    tire_load : (N, n_c) N
    wheel_off_ground : (N, n_c) bool
    """

    t: np.ndarray
    s_cg: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    road_z: np.ndarray
    road_zdot: np.ndarray
    u: np.ndarray
    u_cmd: np.ndarray
    body_acc: dict[str, np.ndarray]
    tire_load: np.ndarray
    wheel_off_ground: np.ndarray


@dataclass(frozen=True)
class RunRecord:
    """The run a result belongs to: vehicle structure, controller, rates and label.

    Attributes
    ----------
    layout : Layout
    maps : tuple of numpy.ndarray
        ``(P, V, R)``: state = [P qpos - R road_z, V qvel] (:meth:`Layout.state_maps`).
    ctrl : Controller
        The run's controller (its name and settings are recorded).
    params : vehicle parameters
        The plant simulated.
    speed : float
        m/s.
    dt : float
        Physics timestep, s.
    every : int
        Physics steps per control period.
    label : RunLabel
    """

    layout: Layout
    maps: tuple[np.ndarray, np.ndarray, np.ndarray]
    ctrl: Any
    params: object
    speed: float
    dt: float
    every: int
    label: RunLabel


def build_result(sig: Signals, rec: RunRecord) -> SimResult:
    """The SimResult of one run from its signals: states and derived channels.

    Parameters
    ----------
    sig : Signals
    rec : RunRecord

    Returns
    -------
    SimResult
    """
    lay = rec.layout
    nq, nb = lay.nq, lay.n_body
    P, V, R = rec.maps
    qpos, qvel = sig.qpos, sig.qvel
    x = np.empty((len(sig.t), lay.n_states))
    x[:, :nq] = qpos @ P.T - sig.road_z @ R.T
    x[:, nq:] = qvel @ V.T
    wheel_velocity = qvel @ lay.W.T
    corner_velocity = qvel[:, :nb] @ lay.G.T
    angle = {b: i for i, b in enumerate(lay.body_dofs)}

    def dof(series: np.ndarray, name: str) -> np.ndarray | None:
        return series[:, angle[name]].copy() if name in angle else None

    ctrl = rec.ctrl
    return SimResult(
        t=sig.t, x=x, u=sig.u, u_cmd=sig.u_cmd, road=sig.road_z,
        road_velocity=sig.road_zdot, z_c=qpos[:, 0].copy(), phi=dof(qpos, "pitch"),
        z_c_acc=sig.body_acc["z"], phi_acc=sig.body_acc.get("pitch"),
        tire_load=sig.tire_load, static_tire_load=lay.static_tire_load.copy(),
        wheel_off_ground=sig.wheel_off_ground,
        actuator_power=sig.u * (corner_velocity - wheel_velocity),
        s_cg=sig.s_cg, qpos=qpos, qvel=qvel,
        controller=getattr(ctrl, "name", type(ctrl).__name__),
        controller_settings=ctrl.settings() if hasattr(ctrl, "settings") else {},
        params=rec.params, speed=float(rec.speed), dt=float(rec.dt),
        control_dt=float(rec.dt) * rec.every, scenario=rec.label.scenario,
        model_options=rec.label.model_options, road_profile=rec.label.road_profile,
        layout=lay, roll=dof(qpos, "roll"), roll_acc=sig.body_acc.get("roll"),
        travel=qpos @ lay.S.T, tire_deflection=qpos @ lay.W.T - sig.road_z,
        corner_velocity=corner_velocity, wheel_velocity=wheel_velocity,
    )


def assemble(p: Plan, states: np.ndarray, sensors: np.ndarray, label: RunLabel) -> SimResult:
    """The SimResult of one MuJoCo run from its recorded rows and sensors.

    Parameters
    ----------
    p : Plan
        The run's plan (vehicle, controller, road under the wheels).
    states : numpy.ndarray, shape (n + 1, ns)
        STATE_SPEC rows before each step, and the last row after the run.
    sensors : numpy.ndarray, shape (n, nsensordata)
        MuJoCo's sensors after each step.
    label : RunLabel

    Returns
    -------
    SimResult
    """
    car, lay = p.car, p.car.layout
    m = car.model
    ctrl_col = m.nq + m.nv + m.na
    u_cmd = states[1:, ctrl_col : ctrl_col + m.nu]
    states = states[: p.n]
    qpos = states[:, car.qpos_adr]
    qvel = states[:, m.nq + car.dof_adr]

    def sensor(name: str) -> np.ndarray:
        sid = m.sensor(name).id
        adr, dim = m.sensor_adr[sid], m.sensor_dim[sid]
        return sensors[:, adr : adr + dim]

    tire_len = np.hstack([sensor(c.element("tire_length")) for c in lay.corners])
    ids = car.tire_tendon
    k_t = m.tendon_stiffness[ids]
    free = m.tendon_lengthspring[ids, 0]
    bilateral = m.tendon_lengthspring[ids, 1] <= free
    spring = np.where(bilateral, k_t * (free - tire_len),
                      k_t * np.maximum(free - tire_len, 0.0))
    wheel_velocity = qvel @ lay.W.T
    angacc = sensor("body_angacc")
    acc = {"z": sensor("body_acc")[:, 2] + m.opt.gravity[2]}  # framelinacc carries -gravity
    if "pitch" in lay.body_dofs:
        acc["pitch"] = angacc[:, 1].copy()
    if "roll" in lay.body_dofs:
        acc["roll"] = angacc[:, 0].copy()
    if car.contact_tire:  # MuJoCo's contact forces on the treads (0 off the road)
        load, off = contact_loads(m, [c.element("tire_contact") for c in lay.corners], sensors)
    else:
        load = spring - car.tire_damping * (wheel_velocity - p.road_zdot)
        off = (free - tire_len <= 0.0) & ~bilateral
    sig = Signals(
        t=p.t, s_cg=p.s_cg, qpos=qpos, qvel=qvel, road_z=p.road_z, road_zdot=p.road_zdot,
        u=np.hstack([sensor(f"{a}_force") for a in lay.actuator_names]), u_cmd=u_cmd.copy(),
        body_acc=acc, tire_load=load, wheel_off_ground=off,
    )
    rec = RunRecord(lay, (car.P, car.V, car.R), p.ctrl, car.params, p.speed,
                    float(m.opt.timestep), p.control_every, label)
    return build_result(sig, rec)


@dataclass(frozen=True)
class RunFailure:
    """A run of :func:`simulate_many` that failed; it stands in place of its SimResult.

    Attributes
    ----------
    index : int
        Position of the run in ``runs``.
    error : str
        What went wrong (the message :func:`simulate` would raise).
    controller : str
        Name of the run's controller.
    """

    index: int
    error: str
    controller: str = ""

    @property
    def failed(self) -> bool:
        """Always True (a :class:`SimResult` has no such attribute)."""
        return True
