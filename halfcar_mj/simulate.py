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

from halfcar_mj import _checks
from halfcar_mj.controllers import make
from halfcar_mj.controllers.base import Controller, RunContext, observation_matrices
from halfcar_mj.errors import ParameterError, SimulationError
from halfcar_mj.model import ModelOptions, Vehicle, build_model
from halfcar_mj.params import check_params
from halfcar_mj.vehicles import Layout

#: Largest memory one run may allocate for its records (bytes); refused above.
MAX_RUN_BYTES: int = 4 * 2**30
#: Sanity bounds of a run, as multiples of the vehicle's static deflections: a
#: suspension beyond this many static deflections, or a tire compressed (or, for
#: bilateral tires, stretched) beyond this many, means the run went numerically
#: wrong (or the vehicle left the regime the model describes).
TRAVEL_LIMIT_STATIC: float = 5.0
TIRE_LIMIT_STATIC: float = 10.0
#: Largest body pitch or roll angle, rad: the linear model's small-angle regime.
ANGLE_LIMIT: float = 0.5
#: Physics steps between two sanity checks in the loop.
CHECK_EVERY: int = 1000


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

    @property
    def duration(self) -> float:
        """Simulated time span N dt (s)."""
        return len(self.t) * self.dt

    @property
    def vehicle(self) -> str:
        """Vehicle name (``"quarter"``, ``"pitch"``, ``"roll"``, ``"full"``)."""
        return self.layout.vehicle


def _control_every(control_dt: float | None, dt: float) -> int:
    if control_dt is None:
        return 1
    control_dt = _checks.number("control_dt", control_dt, "s", low=0.0, strict=True)
    ratio = control_dt / dt
    every = round(ratio)
    if every < 1 or abs(ratio - every) > 1e-9 * max(1.0, ratio):
        raise ParameterError(
            f"control_dt ({control_dt:g}) must be an integer multiple of the physics timestep "
            f"({dt:g})"
        )
    return int(every)


def simulate(
    controller: str | Controller = "lqr",
    scenario="seed",
    params=None,
    duration: float | None = None,
    *,
    control_dt: float | None = None,
    controller_options: dict | None = None,
    design_params=None,
    model_options: ModelOptions | None = None,
    road=None,
    speed: float | None = None,
    x0=None,
) -> SimResult:
    """Run one controller on one scenario in MuJoCo, for any vehicle.

    Parameters
    ----------
    controller : str or Controller
        A name for :func:`halfcar_mj.controllers.make` or a built controller.
    scenario : str, path or Scenario
        A shipped scenario name, a TOML path, or a :class:`~halfcar_mj.scenario.Scenario`.
    params : vehicle parameters, optional
        The plant simulated (the scenario's vehicle when omitted); any class of
        :mod:`halfcar_mj.params`.
    duration : float, optional
        Simulated time in s (the scenario's when omitted).
    control_dt : float, optional
        Control period in s, an integer multiple of the physics timestep
        (the scenario's, else every physics step).
    controller_options : dict, optional
        Options for a controller given by name (override the scenario's).
    design_params : vehicle parameters, optional
        Parameters the controller is designed on (default: ``params``); a
        robustness study designs on nominal and simulates a perturbed plant.
        Must be the same vehicle as ``params``.
    model_options : ModelOptions, optional
        Actuator limits and lag, unilateral tires, timestep (the scenario's).
    road, speed, x0 : optional
        Override the scenario's road profile, speed (m/s) and initial state
        (the vehicle's state vector, error from equilibrium).

    Returns
    -------
    SimResult

    Raises
    ------
    ParameterError
        Bad input (named), a road that does not cover the run, a run too large
        for memory, or an Euler step that is unstable for this vehicle and timestep.
    SimulationError
        If the run diverges or leaves the physical bounds of the vehicle.
    """
    a = resolve_args(controller, scenario, params, duration, control_dt=control_dt,
                     controller_options=controller_options, design_params=design_params,
                     model_options=model_options, road=road, speed=speed, x0=x0)
    ctrl = make_controller(a)
    model = build_model(a.plant, a.road, a.opts)
    car = Vehicle(model, a.plant)
    every = _control_every(a.control_dt, model.opt.timestep)
    return run(car, ctrl, a.speed, a.duration, a.x0, a.scenario.s_start, every,
               scenario=a.scenario.name, model_options=a.opts, road_profile=a.road)


@dataclass(frozen=True)
class RunArgs:
    """:func:`simulate`'s arguments, checked and resolved against the scenario.

    Attributes
    ----------
    scenario : Scenario
    plant : vehicle parameters simulated
    opts : ModelOptions
    road : RoadProfile
    speed : float, m/s
    duration : float, s
    x0 : numpy.ndarray, the initial state error
    controller : str or Controller, as given
    options : dict, controller options (scenario's updated by the run's), names only
    design : vehicle parameters the controller is designed on (names only)
    control_dt : float or None, s
    """

    scenario: object
    plant: object
    opts: ModelOptions
    road: object
    speed: float
    duration: float
    x0: np.ndarray
    controller: object
    options: dict
    design: object
    control_dt: float | None


def resolve_args(controller="lqr", scenario="seed", params=None, duration=None, *,
                 control_dt=None, controller_options=None, design_params=None,
                 model_options=None, road=None, speed=None, x0=None) -> RunArgs:
    """Check :func:`simulate`'s arguments and resolve them against the scenario (no compile).

    Parameters
    ----------
    controller, scenario, params, duration, control_dt, controller_options : see simulate
    design_params, model_options, road, speed, x0 : see simulate

    Returns
    -------
    RunArgs

    Raises
    ------
    ParameterError
        Bad input, named.
    """
    from halfcar_mj.scenario import Scenario, load_scenario
    from halfcar_mj.vehicles import layout

    if not isinstance(scenario, (str, Scenario)) and not hasattr(scenario, "__fspath__"):
        raise ParameterError(
            f"scenario must be a shipped name, a TOML path or a Scenario, got "
            f"{type(scenario).__name__}")
    sc = load_scenario(scenario)
    plant = check_params(sc.vehicle if params is None else params)
    opts = sc.model if model_options is None else model_options
    if not isinstance(opts, ModelOptions):
        raise ParameterError(f"model_options must be a ModelOptions, got {type(opts).__name__}")
    road = sc.road() if road is None else road
    speed = sc.speed if speed is None else _checks.number("speed", speed, "m/s", low=0.0)
    duration = sc.duration if duration is None else duration
    duration = _checks.number("duration", duration, "s", low=0.0, strict=True)
    lay = layout(plant)
    if x0 is None:  # the scenario's; a scenario at rest fits any vehicle
        x0 = sc.x0 if np.any(sc.x0) else np.zeros(lay.n_states)
    x0 = _checks.vector("x0", x0, None, "m, m/s")
    if x0.shape != (lay.n_states,):
        raise ParameterError(
            f"x0 must have {lay.n_states} entries (the {lay.vehicle} car's state "
            f"{', '.join(lay.state_names)}), found {x0.size}")
    options: dict = {}
    design = None
    if isinstance(controller, str):
        options = dict(sc.controller_options.get(controller, {}))
        options.update(controller_options or {})
        design = plant if design_params is None else check_params(design_params, "design_params")
        if type(design) is not type(plant):
            raise ParameterError(
                f"design_params must be {type(plant).__name__} like params, got "
                f"{type(design).__name__}")
    else:
        if controller_options:
            raise ParameterError("controller_options apply to a controller given by name only")
        if not callable(controller):
            raise ParameterError(
                f"controller must be a name or a callable controller, got "
                f"{type(controller).__name__}")
    return RunArgs(sc, plant, opts, road, float(speed), float(duration), x0, controller,
                   options, design, sc.control_dt if control_dt is None else control_dt)


def make_controller(a: RunArgs) -> Controller:
    """The run's controller: built by name on ``a.design``, or the instance given.

    Parameters
    ----------
    a : RunArgs

    Returns
    -------
    Controller
    """
    if isinstance(a.controller, str):
        return make(a.controller, a.design, **a.options)
    return a.controller


def _plan_size(car: Vehicle, speed: float, duration: float, s_start: float) -> int:
    """Steps of a run, after the road-coverage and memory checks (nothing allocated yet)."""
    m = car.model
    dt = float(m.opt.timestep)
    steps = duration / dt
    if not math.isfinite(steps) or steps < 2 - 1e-9:
        raise ParameterError(f"duration ({duration:g}) must span at least 2 timesteps of {dt:g} s")
    n = int(round(steps))
    s_end = s_start + speed * (n - 1) * dt
    lo = s_start + float(car.axle_x.min())
    hi = s_end + float(car.axle_x.max())
    if lo < car.road.s[0] - 1e-9 or hi > car.road.s[-1] + 1e-9:
        raise ParameterError(
            f"the road covers s = {car.road.s[0]:g}..{car.road.s[-1]:g} m but the wheels travel "
            f"s = {lo:g}..{hi:g} m; use a longer road (length), a shorter duration or a lower speed"
        )
    # Records: the state rows, sensors, mocap rows, applied forces, road arrays and the
    # result's arrays (about 3 copies of the per-corner and joint columns).
    ns = m.nq + m.nv + m.na + m.nu + 3 * m.nmocap
    per_step = ns + m.nsensordata + 3 * m.nmocap + m.nv + 3 * (2 * m.nq + 14 * m.nu)
    need = 8 * n * per_step
    if need > MAX_RUN_BYTES:
        raise ParameterError(
            f"the run needs about {need / 2**30:.1f} GiB for {n} steps (limit "
            f"{MAX_RUN_BYTES / 2**30:.0f} GiB): use a shorter duration or a larger timestep")
    return n


def check_stability(car: Vehicle, ctrl: Controller, control_every: int) -> None:
    """Refuse a run whose Euler step is unstable for the plant or the linear closed loop.

    The discrete map of MuJoCo's step (``mjd_transitionFD`` at equilibrium, with
    actuator states) must have spectral radius <= 1 (1e-9 slack: an undamped
    mode sits on 1); for a controller with a static linear law (``obs_gain``)
    so must the closed loop over one control period. A numerically unstable
    step gives a growing oscillation that MuJoCo's warnings may not catch.

    Parameters
    ----------
    car : Vehicle
        The compiled vehicle (reset to equilibrium here).
    ctrl : Controller
        The controller of the run.
    control_every : int
        Control period in physics steps.

    Raises
    ------
    ParameterError
        Naming the spectral radius and a timestep (or control period) that works.
    """
    m, d = car.model, car.data
    car.reset()
    nx = 2 * m.nv + m.na
    Ad = np.zeros((nx, nx))
    Bd = np.zeros((nx, m.nu))
    mujoco.mjd_transitionFD(m, d, 1e-6, True, Ad, Bd, None, None)
    dt = float(m.opt.timestep)
    rho = float(np.abs(np.linalg.eigvals(Ad)).max())
    if rho > 1.0 + 1e-9:
        from halfcar_mj.analytic import matrices

        fastest = float(np.abs(np.linalg.eigvals(matrices(car.params)[0])).max())
        good = _round_down(1.0 / fastest)
        raise ParameterError(
            f"the Euler step at timestep {dt:g} s is unstable for this vehicle (spectral radius "
            f"{rho:.4g} > 1; fastest mode {fastest:.3g} rad/s): use timestep <= {good:g} s")
    gain = getattr(ctrl, "obs_gain", None)
    if gain is None:
        return
    Oq, Ov, _ = observation_matrices(car.params)
    K = np.zeros((m.nu, nx))
    G = np.asarray(gain, dtype=float)
    K[:, car.dof_adr] = G @ Oq     # tangent position columns (slides and hinges: dq)
    K[:, m.nv + car.dof_adr] = G @ Ov
    Ak = np.linalg.matrix_power(Ad, control_every)
    Sk = sum(np.linalg.matrix_power(Ad, i) for i in range(control_every))
    closed = Ak - Sk @ Bd @ K
    rho_cl = float(np.abs(np.linalg.eigvals(closed)).max())
    if rho_cl > 1.0 + 1e-9:
        name = getattr(ctrl, "name", type(ctrl).__name__)
        raise ParameterError(
            f"the closed loop with {name!r} is unstable in discrete time at timestep {dt:g} s and "
            f"control period {control_every * dt:g} s (spectral radius {rho_cl:.4g} > 1, the "
            f"plant alone {rho:.4g}): use a smaller timestep or control period")


def _round_down(x: float) -> float:
    """x rounded down to one significant digit."""
    e = math.floor(math.log10(x))
    return math.floor(x / 10**e) * 10**e


def _check_command(ctrl: Controller, value, n: int) -> np.ndarray:
    """The first command of a run: n finite forces, else a ParameterError naming the controller."""
    name = getattr(ctrl, "name", type(ctrl).__name__)
    try:
        u = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(
            f"controller {name!r} must return {n} forces in N, got {_checks.show(value)}"
        ) from None
    if u.shape != (n,):
        raise ParameterError(
            f"controller {name!r} must return {n} forces in N (shape ({n},)), got shape "
            f"{u.shape}: {_checks.show(value)}")
    if not np.all(np.isfinite(u)):
        raise ParameterError(f"controller {name!r} returned a non-finite force: {u.tolist()}")
    return u


#: The row recorded per step (mj_getState), captured after the road is placed and
#: before the step: [qpos, qvel, act, ctrl (the command of the previous step), mocap_pos].
STATE_SPEC = (mujoco.mjtState.mjSTATE_QPOS | mujoco.mjtState.mjSTATE_QVEL
              | mujoco.mjtState.mjSTATE_ACT | mujoco.mjtState.mjSTATE_CTRL
              | mujoco.mjtState.mjSTATE_MOCAP_POS)


@dataclass
class Plan:
    """Everything a run computes before its loop (:func:`plan`), for one car.

    Attributes
    ----------
    car, ctrl : the Vehicle (its data at the initial state) and the prepared controller
    speed : float, m/s; control_every : int, physics steps per control period
    n : int, steps; t, s_cg : (n,) s, m
    road_z, road_zdot : (n, n_c) m, m/s under the wheels
    mocap : (n, nmocap, 3) m, the mocap positions written before each step
    qfrc : (n, nv) N, the tire-damping forces written before each step, or None (undamped)
    ns : int, numbers in a recorded row (STATE_SPEC)
    obs_map : (n_obs, ns), obs = obs_map @ row
    state_gain : (nu, ns) or None, u = state_gain @ row for a static linear law
    obs : (n_obs,) work array for the observation
    """

    car: Vehicle
    ctrl: Controller
    speed: float
    control_every: int
    n: int
    t: np.ndarray
    s_cg: np.ndarray
    road_z: np.ndarray
    road_zdot: np.ndarray
    mocap: np.ndarray
    qfrc: np.ndarray | None
    ns: int
    obs_map: np.ndarray
    state_gain: np.ndarray | None
    obs: np.ndarray

    def result(self, states, sensors, scenario="", model_options=None,
               road_profile=None) -> SimResult:
        """The SimResult from the recorded rows ``states`` ((n + 1, ns)) and ``sensors``.

        Parameters
        ----------
        states : numpy.ndarray, shape (n + 1, ns)
        sensors : numpy.ndarray, shape (n, nsensordata)
        scenario : str
        model_options : ModelOptions, optional
        road_profile : RoadProfile, optional

        Returns
        -------
        SimResult
        """
        m = self.car.model
        col = m.nq + m.nv + m.na
        u_cmd = states[1:, col : col + m.nu]
        return _result(self.car, self.ctrl, self.t, self.s_cg, states[: self.n], sensors, u_cmd,
                       self.control_every, self.road_z, self.road_zdot, self.speed, scenario,
                       model_options or ModelOptions(), road_profile)


def plan(car: Vehicle, ctrl: Controller, speed: float, duration: float, x0: np.ndarray,
         s_start: float, control_every: int, road_profile=None) -> Plan:
    """The part of a run before its loop: checks, road arrays, initial state, controller.

    Checks the road coverage and memory (:func:`_plan_size`) and the Euler step
    (:func:`check_stability`), precomputes the road under the wheels, places the
    car at equilibrium plus ``x0`` (``car.data``, after ``mj_forward``), calls the
    controller's ``prepare(ctx)`` if it has one, then ``reset()``.

    Parameters
    ----------
    car, ctrl, speed, duration, x0, s_start, control_every, road_profile : see :func:`run`

    Returns
    -------
    Plan

    Raises
    ------
    ParameterError
        As :func:`run`, before anything is stepped.
    """
    m = car.model
    dt = float(m.opt.timestep)
    n = _plan_size(car, speed, duration, s_start)
    check_stability(car, ctrl, control_every)
    t, s_cg, road_z, road_zdot, mocap, qfrc = road_arrays(car, speed, n, s_start)

    car.start(s_start, road_z[0], road_zdot[0], x0)
    if hasattr(ctrl, "prepare"):
        ctrl.prepare(RunContext(dt, dt * control_every, float(speed), float(s_start),
                                road_profile, car.axle_x.copy(), car.tracks, road_z,
                                road_zdot))
    ctrl.reset()
    obs_map = observation_map(car)
    gain = getattr(ctrl, "obs_gain", None)
    state_gain = None
    if gain is not None:  # linear state feedback: u = -G obs = (-G obs_map) row, one product
        state_gain = np.ascontiguousarray(-np.asarray(gain, dtype=float) @ obs_map)
    return Plan(car, ctrl, float(speed), control_every, n, t, s_cg, road_z, road_zdot, mocap,
                qfrc, obs_map.shape[1], obs_map, state_gain, np.zeros(obs_map.shape[0]))


def road_arrays(car: Vehicle, speed: float, n: int, s_start: float):
    """The road of n steps: t, s_cg, road_z, road_zdot, mocap rows, tire-damping forces.

    Parameters
    ----------
    car : Vehicle
    speed : float
        m/s.
    n : int
        Physics steps.
    s_start : float
        Distance of the CG along the road at t = 0, m.

    Returns
    -------
    tuple
        ``t`` (n,) s, ``s_cg`` (n,) m, ``road_z`` (n, n_c) m, ``road_zdot`` (n, n_c) m/s,
        ``mocap`` (n, nmocap, 3) m and ``qfrc`` (n, nv) N or None (undamped tires).
    """
    m, d = car.model, car.data
    t = np.arange(n) * float(m.opt.timestep)
    s_cg = s_start + speed * t
    axle_s = s_cg[:, None] + car.axle_x[None, :]
    road_z, slope = car.road.under(axle_s, car.tracks)
    road_zdot = speed * slope

    # Mocap rows per step: carrier at s_cg, road points under the wheels (the
    # precomputed road: mocap z is what the tire springs see).
    mocap = np.zeros((n, m.nmocap, 3))
    mocap[:] = d.mocap_pos
    mocap[:, car.carrier_mocap, 0] = s_cg
    mocap[:, car.road_mocap, 0] = axle_s
    mocap[:, car.road_mocap, 2] = road_z
    qfrc = None
    if np.any(car.tire_damping):
        qfrc = np.zeros((n, m.nv))
        qfrc[:, car.wheel_dof] = car.tire_damping * road_zdot
    return t, s_cg, road_z, road_zdot, mocap, qfrc


def observation_map(car: Vehicle) -> np.ndarray:
    """(n_obs, ns) matrix: the observation is ``observation_map(car) @ row`` (STATE_SPEC row).

    Parameters
    ----------
    car : Vehicle

    Returns
    -------
    numpy.ndarray
    """
    m = car.model
    # Observation = obs_map @ row (see controllers.base): the position states and the
    # body-corner displacements subtract the road points' z.
    ns = mujoco.mj_stateSize(m, STATE_SPEC)
    mocap_col = m.nq + m.nv + m.na + m.nu
    Oq, Ov, Or = observation_matrices(car.params)
    obs_map = np.zeros((Oq.shape[0], ns))
    obs_map[:, car.qpos_adr] = Oq
    obs_map[:, m.nq + car.dof_adr] = Ov
    obs_map[:, mocap_col + 3 * car.road_mocap + 2] = -Or
    return obs_map


def run(
    car: Vehicle,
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
    """Step a built :class:`~halfcar_mj.model.Vehicle` under a controller (the loop).

    Most users call :func:`simulate`; this is the part that advances time.

    Parameters
    ----------
    car : Vehicle
        The compiled model with its data; it is reset to equilibrium first.
    ctrl : Controller
        Called every ``control_every`` steps (or served by its ``obs_gain``).
    speed : float
        Forward speed in m/s.
    duration : float
        Simulated time in s (rounded to whole timesteps).
    x0 : numpy.ndarray, shape (n,)
        Initial error from the static equilibrium on the road under the wheels
        at t = 0 (for the full car, whose state is absolute, the run starts at
        that equilibrium plus x0).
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
        If the road does not cover the wheels' travel, the duration is too short
        or too long for memory, the Euler step is unstable, or the controller's
        first command is not one finite force per actuator.
    SimulationError
        If MuJoCo reports bad accelerations, the state becomes non-finite, or the
        motion leaves the vehicle's physical bounds (with the time and state).
    """
    m, d = car.model, car.data
    p = plan(car, ctrl, speed, duration, x0, s_start, control_every, road_profile)
    n, t, spec, gain, obs = p.n, p.t, STATE_SPEC, p.state_gain, p.obs
    mocap, qfrc, damped = p.mocap, p.qfrc, p.qfrc is not None
    states = np.zeros((n + 1, p.ns))
    sensors = np.zeros((n, m.nsensordata))
    # ndarray.dot(v, out) is the cheapest matrix-vector product from Python (no ufunc
    # machinery); out must be C-contiguous float64 of the right shape, as d.ctrl is.
    gain_dot = gain.dot if gain is not None else None
    obs_dot = p.obs_map.dot
    n_corners = car.layout.n_corners

    mocap_pos, qfrc_applied, ctrl_buf = d.mocap_pos, d.qfrc_applied, d.ctrl
    sensordata = d.sensordata
    step, get_state = mujoco.mj_step, mujoco.mj_getState
    bounds = _Bounds(car, m, spec)
    # MuJoCo's default warning handler prints and writes MUJOCO_LOG.TXT into the
    # working directory; during the loop warnings are only counted in d.warning
    # and turned into a SimulationError below.
    previous_handler = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(_count_only)
    try:
        for k0 in range(0, n, CHECK_EVERY):
            for k in range(k0, min(k0 + CHECK_EVERY, n)):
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
                        if k == 0:
                            ctrl_buf[:] = _check_command(ctrl, ctrl(obs), n_corners)
                        else:
                            ctrl_buf[:] = ctrl(obs)
                step(m, d)
                sensors[k] = sensordata
            _check_diverged(d, states[k0 : k + 1], t)
            bounds.check(states, k0, k + 1, t)
        get_state(m, d, states[n], spec)
    finally:
        mujoco.set_mju_user_warning(previous_handler)
    _check_diverged(d, states, t)
    return p.result(states, sensors, scenario, model_options, road_profile)


class _Bounds:
    """Physical sanity bounds of a run, derived from the vehicle's static deflections."""

    def __init__(self, car: Vehicle, m: mujoco.MjModel, spec) -> None:
        lay = car.layout
        self.lay = lay
        self.qcols = car.qpos_adr
        mocap_col = m.nq + m.nv + m.na + m.nu
        self.road_cols = mocap_col + 3 * car.road_mocap + 2
        static_travel = np.array([c.static_suspension_load / c.spring_stiffness
                                  for c in lay.corners])
        static_tire = lay.static_tire_load / np.array([c.tire_stiffness for c in lay.corners])
        self.travel_limit = TRAVEL_LIMIT_STATIC * static_travel
        self.tire_limit = TIRE_LIMIT_STATIC * static_tire
        free = m.tendon_lengthspring[car.tire_tendon]
        self.unilateral = free[:, 1] > free[:, 0]
        self.angle_cols = [i for i, b in enumerate(lay.body_dofs) if b != "z"]

    def check(self, states: np.ndarray, k0: int, k1: int, t: np.ndarray) -> None:
        q = states[k0:k1, self.qcols]
        travel = q @ self.lay.S.T
        tire = q @ self.lay.W.T - states[k0:k1, self.road_cols]
        bad = np.abs(travel) > self.travel_limit
        over = np.where(self.unilateral, -tire, np.abs(tire)) > self.tire_limit
        angles = np.abs(q[:, self.angle_cols]) > ANGLE_LIMIT if self.angle_cols else None
        rows = bad.any(axis=1) | over.any(axis=1)
        if angles is not None:
            rows |= angles.any(axis=1)
        if not rows.any():
            return
        i = int(np.argmax(rows))
        k = k0 + i
        corners = self.lay.corner_names
        what = []
        for j in np.flatnonzero(bad[i]):
            what.append(f"travel {corners[j] or 'suspension'} {travel[i, j]:.3g} m (limit "
                        f"{self.travel_limit[j]:.3g} m = {TRAVEL_LIMIT_STATIC:g} x static)")
        for j in np.flatnonzero(over[i]):
            what.append(f"tire deflection {corners[j] or 'tire'} {tire[i, j]:.3g} m (limit "
                        f"{self.tire_limit[j]:.3g} m = {TIRE_LIMIT_STATIC:g} x static)")
        if angles is not None:
            for j in np.flatnonzero(angles[i]):
                dof = self.lay.body_dofs[self.angle_cols[j]]
                what.append(f"{dof} {q[i, self.angle_cols[j]]:.3g} rad (limit {ANGLE_LIMIT:g})")
        raise SimulationError(
            f"the run left the vehicle's physical bounds at t = {t[k]:.4g} s: "
            f"{'; '.join(what)}; joints q = {np.array2string(q[i], precision=4)}; check the "
            "parameters, the timestep and the controller")


def _count_only(message: str) -> None:
    """MuJoCo warning handler for the loop: MjData's warning counters keep the record."""


_DIVERGENCE_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADCTRL,
)


def _check_diverged(d: mujoco.MjData, states: np.ndarray, t: np.ndarray) -> None:
    """Raise SimulationError if MuJoCo flagged bad values or the state is not finite.

    On a bad acceleration MuJoCo resets the data and carries on, so a finite state
    alone does not prove a healthy run: its warning counters do.
    """
    for w in _DIVERGENCE_WARNINGS:
        info = d.warning[w]
        if info.number > 0:
            raise SimulationError(
                f"the simulation diverged: MuJoCo warning {w.name} ({info.number}x, "
                f"last info {info.lastinfo}) by t = {d.time:.4g} s; check the parameters and "
                "the timestep"
            )
    bad = ~np.isfinite(states).all(axis=1)
    if bad.any():
        k = int(np.argmax(bad))
        when = f" at t = {t[k]:.4g} s" if k < len(t) else ""
        raise SimulationError(f"the simulation diverged (non-finite state){when}")


def _result(car, ctrl, t, s_cg, states, sensors, u_cmd, every, road_z, road_zdot, speed,
            scenario, model_options, road_profile) -> SimResult:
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
