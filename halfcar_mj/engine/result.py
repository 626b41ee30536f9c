"""The result of a run, :class:`SimResult`, and its assembly from the recorded rows.

Every engine (one MjData, a :class:`mujoco.batch.Batch`, the linear map)
records the same rows (:data:`halfcar_mj.engine.plan.STATE_SPEC`) and sensors,
and :func:`assemble` turns them into a SimResult, so a result does not depend
on the path that produced it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from halfcar_mj.model import ModelOptions
from halfcar_mj.vehicles import Layout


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
    tire_load : (N, n_c) N, tire normal load (static + dynamic)
    static_tire_load : (n_c,) N
    wheel_off_ground : (N, n_c) bool, tire spring unloaded (unilateral tires only)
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
        return self.layout.vehicle



def assemble(car, ctrl, t, s_cg, states, sensors, u_cmd, every, road_z, road_zdot, speed,
            scenario, model_options, road_profile) -> SimResult:
    """The SimResult of one run from its recorded rows and sensors (any engine).

    Parameters
    ----------
    car : Vehicle
        The compiled vehicle (sensor addresses, tendon parameters, maps).
    ctrl : Controller
        The run's controller (its name and settings are recorded).
    t, s_cg : numpy.ndarray, shape (N,)
        Times (s) and CG distances (m) of the samples.
    states : numpy.ndarray, shape (N, ns)
        STATE_SPEC rows before each step.
    sensors : numpy.ndarray, shape (N, nsensordata)
        MuJoCo's sensors after each step.
    u_cmd : numpy.ndarray, shape (N, n_c)
        Commanded forces, N.
    every : int
        Physics steps per control period.
    road_z, road_zdot : numpy.ndarray, shape (N, n_c)
        Road height (m) and velocity (m/s) under each wheel.
    speed : float
        m/s.
    scenario : str
        Scenario name recorded.
    model_options : ModelOptions
    road_profile : RoadProfile or None
    """
    m, p, lay = car.model, car.params, car.layout
    nq, nb = lay.nq, lay.n_body
    qpos = states[:, car.qpos_adr]
    qvel = states[:, m.nq + car.dof_adr]
    x = np.empty((len(t), lay.n_states))
    x[:, :nq] = qpos @ car.P.T - road_z @ car.R.T
    x[:, nq:] = qvel @ car.V.T

    def sensor(name: str) -> np.ndarray:
        sid = m.sensor(name).id
        adr, dim = m.sensor_adr[sid], m.sensor_dim[sid]
        return sensors[:, adr : adr + dim]

    u = np.hstack([sensor(f"{a}_force") for a in lay.actuator_names])
    tire_len = np.hstack([sensor(c.element("tire_length")) for c in lay.corners])
    travel = qpos @ lay.S.T
    wheel_velocity = qvel @ lay.W.T
    corner_velocity = qvel[:, :nb] @ lay.G.T
    ids = car.tire_tendon
    k_t = m.tendon_stiffness[ids]
    free = m.tendon_lengthspring[ids, 0]
    spring = k_t * np.maximum(free - tire_len, 0.0)
    bilateral = m.tendon_lengthspring[ids, 1] <= free
    spring = np.where(bilateral, k_t * (free - tire_len), spring)
    tire_load = spring - car.tire_damping * (wheel_velocity - road_zdot)
    off = (free - tire_len <= 0.0) & ~bilateral
    angle = {b: i for i, b in enumerate(lay.body_dofs)}
    angacc = sensor("body_angacc")
    return SimResult(
        t=t,
        x=x,
        u=u,
        u_cmd=u_cmd.copy(),
        road=road_z,
        road_velocity=road_zdot,
        z_c=qpos[:, 0].copy(),
        phi=qpos[:, angle["pitch"]].copy() if "pitch" in angle else None,
        # framelinacc reports the acceleration MuJoCo's RNE uses, which carries -gravity.
        z_c_acc=sensor("body_acc")[:, 2] + m.opt.gravity[2],
        phi_acc=angacc[:, 1].copy() if "pitch" in angle else None,
        tire_load=tire_load,
        static_tire_load=lay.static_tire_load.copy(),
        wheel_off_ground=off,
        actuator_power=u * (corner_velocity - wheel_velocity),
        s_cg=s_cg,
        qpos=qpos,
        qvel=qvel,
        controller=getattr(ctrl, "name", type(ctrl).__name__),
        controller_settings=ctrl.settings() if hasattr(ctrl, "settings") else {},
        params=p,
        speed=float(speed),
        dt=float(m.opt.timestep),
        control_dt=float(m.opt.timestep) * every,
        scenario=scenario,
        model_options=model_options,
        road_profile=road_profile,
        layout=lay,
        roll=qpos[:, angle["roll"]].copy() if "roll" in angle else None,
        roll_acc=angacc[:, 0].copy() if "roll" in angle else None,
        travel=travel,
        tire_deflection=qpos @ lay.W.T - road_z,
        corner_velocity=corner_velocity,
        wheel_velocity=wheel_velocity,
    )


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
