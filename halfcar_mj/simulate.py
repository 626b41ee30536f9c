"""The simulation loop: the only place where time advances.

:func:`simulate` builds the model for a scenario, places the car at static
equilibrium, applies the scenario's initial-condition error and steps MuJoCo at
the model's timestep. The road under each wheel is read from the model's
heightfield; the controller is called every ``control_dt`` with the observation
of :mod:`halfcar_mj.controllers.base` and its command is held in between.

Everything that can be computed before the loop is: road heights and
velocities under the wheels, mocap positions, the observation map. Inside the
loop one step is: write the road, (at control instants) compute the command,
``mj_step``, copy the MuJoCo state and the sensors into preallocated arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from halfcar_mj.controllers import make
from halfcar_mj.controllers.base import OBS_SIZE, Controller
from halfcar_mj.errors import ParameterError, SimulationError
from halfcar_mj.model import HalfCar, ModelOptions, build_model
from halfcar_mj.params import VehicleParams


@dataclass(frozen=True)
class SimResult:
    """One simulated run, sampled at every physics step t_k = k dt.

    All arrays have N rows; sample k holds the state at t_k, the force applied
    over [t_k, t_k + dt) and the accelerations MuJoCo computed at t_k.

    Attributes
    ----------
    t : (N,) s
    x : (N, 8) Table 1 states (m, m/s)
    u : (N, 2) N, force applied by the actuators (after saturation and lag)
    u_cmd : (N, 2) N, force commanded by the controller
    road : (N, 2) m, road height z_rf, z_rr under the wheels
    road_velocity : (N, 2) m/s, dz_r/dt under the wheels
    z_c : (N,) m, body bounce at the CG; phi : (N,) rad, pitch (+ nose down)
    z_c_acc : (N,) m/s^2, body vertical acceleration at the CG (MuJoCo sensor)
    phi_acc : (N,) rad/s^2, pitch acceleration (MuJoCo sensor)
    tire_load : (N, 2) N, tire normal load (static + dynamic)
    static_tire_load : (2,) N
    wheel_off_ground : (N, 2) bool, tire spring unloaded (unilateral tires only)
    actuator_power : (N, 2) W, u * d(x1, x2)/dt, power the actuators inject
    s_cg : (N,) m, distance of the CG along the road
    qpos, qvel : (N, 4), the MuJoCo joints body_z, body_pitch, front_wheel_z, rear_wheel_z
    controller : str; controller_settings : dict
    params : VehicleParams (the plant); speed : m/s; dt, control_dt : s
    scenario : str
    model_options : ModelOptions, the model the run used
    road_profile : RoadProfile, the road (rebuilds the model with build_model for replay)
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    u_cmd: np.ndarray
    road: np.ndarray
    road_velocity: np.ndarray
    z_c: np.ndarray
    phi: np.ndarray
    z_c_acc: np.ndarray
    phi_acc: np.ndarray
    tire_load: np.ndarray
    static_tire_load: np.ndarray
    wheel_off_ground: np.ndarray
    actuator_power: np.ndarray
    s_cg: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    controller: str
    controller_settings: dict
    params: VehicleParams
    speed: float
    dt: float
    control_dt: float
    scenario: str = ""
    model_options: ModelOptions = field(default_factory=ModelOptions)
    road_profile: object = None

    @property
    def duration(self) -> float:
        """Simulated time span N dt (s)."""
        return len(self.t) * self.dt


def _control_every(control_dt: float | None, dt: float) -> int:
    if control_dt is None:
        return 1
    if isinstance(control_dt, bool) or not isinstance(control_dt, (int, float)) or not (
        math.isfinite(control_dt) and control_dt > 0
    ):
        raise ParameterError(f"control_dt must be a finite number > 0 s, got {control_dt!r}")
    ratio = control_dt / dt
    every = round(ratio)
    if every < 1 or abs(ratio - every) > 1e-9 * max(1.0, ratio):
        raise ParameterError(
            f"control_dt ({control_dt}) must be an integer multiple of the physics timestep ({dt})"
        )
    return int(every)


def simulate(
    controller: str | Controller = "lqr",
    scenario="seed",
    params: VehicleParams | None = None,
    duration: float | None = None,
    *,
    control_dt: float | None = None,
    controller_options: dict | None = None,
    design_params: VehicleParams | None = None,
    model_options: ModelOptions | None = None,
    road=None,
    speed: float | None = None,
    x0=None,
) -> SimResult:
    """Run one controller on one scenario in MuJoCo.

    Parameters
    ----------
    controller : str or Controller
        A name for :func:`halfcar_mj.controllers.make` or a built controller.
    scenario : str, path or Scenario
        A shipped scenario name, a TOML path, or a :class:`~halfcar_mj.scenario.Scenario`.
    params : VehicleParams, optional
        The plant simulated (the scenario's vehicle when omitted).
    duration : float, optional
        Simulated time in s (the scenario's when omitted).
    control_dt : float, optional
        Control period in s, an integer multiple of the physics timestep
        (the scenario's, else every physics step).
    controller_options : dict, optional
        Options for a controller given by name (override the scenario's).
    design_params : VehicleParams, optional
        Parameters the controller is designed on (default: ``params``); a
        robustness study designs on nominal and simulates a perturbed plant.
    model_options : ModelOptions, optional
        Actuator limits and lag, unilateral tires, timestep (the scenario's).
    road, speed, x0 : optional
        Override the scenario's road profile, speed (m/s) and initial Table 1 state.

    Returns
    -------
    SimResult
    """
    from halfcar_mj.scenario import load_scenario

    sc = load_scenario(scenario)
    plant = sc.vehicle if params is None else params
    if not isinstance(plant, VehicleParams):
        raise ParameterError(f"params must be a VehicleParams, got {type(plant).__name__}")
    opts = sc.model if model_options is None else model_options
    road = sc.road() if road is None else road
    speed = sc.speed if speed is None else float(speed)
    if not (math.isfinite(speed) and speed >= 0):
        raise ParameterError(f"speed must be a finite number >= 0 m/s, got {speed!r}")
    duration = sc.duration if duration is None else duration
    if isinstance(duration, bool) or not isinstance(duration, (int, float)) or not (
        math.isfinite(duration) and duration > 0
    ):
        raise ParameterError(f"duration must be a finite number > 0 s, got {duration!r}")
    x0 = np.asarray(sc.x0 if x0 is None else x0, dtype=float)
    if x0.shape != (8,) or not np.all(np.isfinite(x0)):
        raise ParameterError(f"x0 must be 8 finite numbers (Table 1 state), found shape {x0.shape}")

    if isinstance(controller, str):
        options = dict(sc.controller_options.get(controller, {}))
        options.update(controller_options or {})
        ctrl = make(controller, design_params or plant, **options)
    else:
        if controller_options:
            raise ParameterError("controller_options apply to a controller given by name only")
        ctrl = controller
    model = build_model(plant, road, opts)
    car = HalfCar(model, plant)
    every = _control_every(sc.control_dt if control_dt is None else control_dt, model.opt.timestep)
    return run(car, ctrl, speed, duration, x0, sc.s_start, every, scenario=sc.name,
               model_options=opts, road_profile=road)


def run(
    car: HalfCar,
    ctrl: Controller,
    speed: float,
    duration: float,
    x0: np.ndarray,
    s_start: float,
    control_every: int,
    scenario: str = "",
    model_options: ModelOptions | None = None,
    road_profile=None,
) -> SimResult:
    """Step a built :class:`~halfcar_mj.model.HalfCar` under a controller (the loop).

    Most users call :func:`simulate`; this is the part that advances time.

    Parameters
    ----------
    car : HalfCar
        The compiled model with its data; it is reset to equilibrium first.
    ctrl : Controller
        Called every ``control_every`` steps (or served by its ``obs_gain``).
    speed : float
        Forward speed in m/s.
    duration : float
        Simulated time in s (rounded to whole timesteps).
    x0 : numpy.ndarray, shape (8,)
        Initial Table 1 state (error from equilibrium).
    s_start : float
        Distance of the CG along the road at t = 0, in m.
    control_every : int
        Control period in physics steps (>= 1).
    scenario : str
        Name recorded in the result.
    model_options : ModelOptions, optional
        Recorded in the result (the model itself is already built).
    road_profile : RoadProfile, optional
        Recorded in the result so the run can be replayed (video).

    Raises
    ------
    ParameterError
        If the road does not cover the wheels' travel, or the duration is too short.
    SimulationError
        If MuJoCo reports bad accelerations or the state becomes non-finite.
    """
    m, d = car.model, car.data
    dt = float(m.opt.timestep)
    n = int(round(duration / dt))
    if n < 2:
        raise ParameterError(f"duration ({duration}) must span at least 2 timesteps of {dt} s")
    t = np.arange(n) * dt
    s_cg = s_start + speed * t
    axle_s = s_cg[:, None] + car.axle_x[None, :]
    lo, hi = float(axle_s.min()), float(axle_s.max())
    if lo < car.road.s[0] - 1e-9 or hi > car.road.s[-1] + 1e-9:
        raise ParameterError(
            f"the road covers s = {car.road.s[0]:g}..{car.road.s[-1]:g} m but the wheels travel "
            f"s = {lo:g}..{hi:g} m; use a longer road (length), a shorter duration or a lower speed"
        )
    road_z = car.road.height(axle_s)
    road_zdot = speed * car.road.slope(axle_s)

    # Mocap rows per step: carrier at s_cg, road points under the wheels (the
    # precomputed road: mocap z is what the tire springs see).
    mocap = np.zeros((n, m.nmocap, 3))
    mocap[:] = d.mocap_pos
    mocap[:, car.carrier_mocap, 0] = s_cg
    mocap[:, car.road_mocap, 0] = axle_s
    mocap[:, car.road_mocap, 2] = road_z
    damped = bool(np.any(car.tire_damping))
    qfrc = np.zeros((n, m.nv))
    qfrc[:, car.dof_adr[2:]] = car.tire_damping * road_zdot

    # Initial state: equilibrium on the road at t = 0 plus the Table 1 error x0.
    car.reset(s_start)
    car.place(s_start, road_z[0], road_zdot[0])
    car.set_state(x0, road_z[0])
    mujoco.mj_forward(m, d)
    ctrl.reset()

    # One row per step, captured after the road is placed and before the step:
    # [qpos, qvel, act, ctrl (the command of the previous step), mocap_pos].
    spec = (mujoco.mjtState.mjSTATE_QPOS | mujoco.mjtState.mjSTATE_QVEL
            | mujoco.mjtState.mjSTATE_ACT | mujoco.mjtState.mjSTATE_CTRL
            | mujoco.mjtState.mjSTATE_MOCAP_POS)
    ns = mujoco.mj_stateSize(m, spec)
    ctrl_col = m.nq + m.nv + m.na
    mocap_col = ctrl_col + m.nu
    states = np.zeros((n + 1, ns))
    sensors = np.zeros((n, m.nsensordata))

    # Observation = obs_map @ row (see controllers.base): x3, x4 subtract the road points' z.
    obs_map = np.zeros((OBS_SIZE, ns))
    obs_map[0:4, car.qpos_adr] = car.P
    obs_map[4:8, m.nq + car.dof_adr] = car.V
    obs_map[8:10, car.qpos_adr] = car.V[0:2]
    obs_map[2, mocap_col + 3 * car.road_mocap[0] + 2] = -1.0
    obs_map[3, mocap_col + 3 * car.road_mocap[1] + 2] = -1.0
    gain = getattr(ctrl, "obs_gain", None)
    if gain is not None:  # linear state feedback: u = -G obs = (-G obs_map) row, one product
        state_gain = np.ascontiguousarray(-np.asarray(gain, dtype=float) @ obs_map)
    obs = np.zeros(OBS_SIZE)
    # ndarray.dot(v, out) is the cheapest matrix-vector product from Python (no ufunc
    # machinery); out must be C-contiguous float64 of the right shape, as d.ctrl is.
    gain_dot = state_gain.dot if gain is not None else None
    obs_dot = obs_map.dot

    mocap_pos, qfrc_applied, ctrl_buf = d.mocap_pos, d.qfrc_applied, d.ctrl
    sensordata = d.sensordata
    step, get_state = mujoco.mj_step, mujoco.mj_getState
    # MuJoCo's default warning handler prints and writes MUJOCO_LOG.TXT into the
    # working directory; during the loop warnings are only counted in d.warning
    # and turned into a SimulationError below.
    previous_handler = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(_count_only)
    try:
        for k in range(n):
            mocap_pos[:] = mocap[k]
            if damped:
                qfrc_applied[:] = qfrc[k]
            row = states[k]
            get_state(m, d, row, spec)
            if k % control_every == 0:
                if gain is not None:
                    gain_dot(row, ctrl_buf)
                else:
                    obs_dot(row, obs)
                    ctrl_buf[:] = ctrl(obs)
            step(m, d)
            sensors[k] = sensordata
        get_state(m, d, states[n], spec)
    finally:
        mujoco.set_mju_user_warning(previous_handler)
    _check_diverged(d, states)
    u_cmd = states[1:, ctrl_col : ctrl_col + m.nu]
    return _result(car, ctrl, t, s_cg, states[:n], sensors, u_cmd, control_every, road_z,
                   road_zdot, speed, scenario, model_options or ModelOptions(), road_profile)


def _count_only(message: str) -> None:
    """MuJoCo warning handler for the loop: MjData's warning counters keep the record."""


_DIVERGENCE_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADCTRL,
)


def _check_diverged(d: mujoco.MjData, states: np.ndarray) -> None:
    """Raise SimulationError if MuJoCo flagged bad values or the state is not finite.

    On a bad acceleration MuJoCo resets the data and carries on, so a finite state
    alone does not prove a healthy run: its warning counters do.
    """
    for w in _DIVERGENCE_WARNINGS:
        info = d.warning[w]
        if info.number > 0:
            raise SimulationError(
                f"the simulation diverged: MuJoCo warning {w.name} ({info.number}x, "
                f"last info {info.lastinfo}); check the parameters and the timestep"
            )
    if not np.all(np.isfinite(states)):
        raise SimulationError("the simulation diverged (non-finite state)")


def _result(car, ctrl, t, s_cg, states, sensors, u_cmd, every, road_z, road_zdot, speed,
            scenario, model_options, road_profile) -> SimResult:
    m, p = car.model, car.params
    qpos = states[:, car.qpos_adr]
    qvel = states[:, m.nq + car.dof_adr]
    x = np.empty((len(t), 8))
    x[:, :4] = qpos @ car.P.T
    x[:, 2:4] -= road_z
    x[:, 4:] = qvel @ car.V.T

    def sensor(name: str) -> np.ndarray:
        sid = m.sensor(name).id
        adr, dim = m.sensor_adr[sid], m.sensor_dim[sid]
        return sensors[:, adr : adr + dim]

    u = np.hstack([sensor("u_front_force"), sensor("u_rear_force")])
    tire_len = np.hstack([sensor("front_tire_length"), sensor("rear_tire_length")])
    ids = car.tire_tendon
    k_t = m.tendon_stiffness[ids]
    free = m.tendon_lengthspring[ids, 0]
    spring = k_t * np.maximum(free - tire_len, 0.0)
    bilateral = m.tendon_lengthspring[ids, 1] <= free
    spring = np.where(bilateral, k_t * (free - tire_len), spring)
    tire_load = spring - car.tire_damping * (x[:, 6:8] - road_zdot)
    off = (free - tire_len <= 0.0) & ~bilateral
    return SimResult(
        t=t,
        x=x,
        u=u,
        u_cmd=u_cmd.copy(),
        road=road_z,
        road_velocity=road_zdot,
        z_c=qpos[:, 0].copy(),
        phi=qpos[:, 1].copy(),
        # framelinacc reports the acceleration MuJoCo's RNE uses, which carries -gravity.
        z_c_acc=sensor("body_acc")[:, 2] + m.opt.gravity[2],
        phi_acc=sensor("body_angacc")[:, 1].copy(),
        tire_load=tire_load,
        static_tire_load=np.array(p.static_tire_load),
        wheel_off_ground=off,
        actuator_power=u * (x[:, 4:6] - x[:, 6:8]),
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
    )
