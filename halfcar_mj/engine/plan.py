"""The part of a run before its loop: arguments resolved, checks, road arrays, controller.

:func:`resolve_args` checks :func:`halfcar_mj.simulate.simulate`'s arguments
against the scenario; :func:`plan` does everything a run computes before its
first step (road coverage and memory, the Euler step's stability, the road
under the wheels, the initial state, the controller's ``prepare``), for any
engine. Nothing here advances time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from halfcar_mj import _checks
from halfcar_mj.analytic import matrices
from halfcar_mj.controllers import make
from halfcar_mj.controllers.base import Controller, RunContext, observation_matrices
from halfcar_mj.engine import cache
from halfcar_mj.engine.result import RunLabel, SimResult, assemble
from halfcar_mj.errors import ParameterError
from halfcar_mj.model import ModelOptions, Vehicle
from halfcar_mj.params import AnyParams, check_params
from halfcar_mj.scenario import Scenario
from halfcar_mj.vehicles import layout

if TYPE_CHECKING:
    from halfcar_mj.road import RoadProfile

#: Largest memory one run may allocate for its records (bytes); refused above.
MAX_RUN_BYTES: int = 4 * 2**30


def control_every(control_dt: float | None, dt: float) -> int:
    """Physics steps per control period (1 when ``control_dt`` is None).

    Parameters
    ----------
    control_dt : float or None
        Control period, s; an integer multiple of ``dt``.
    dt : float
        Physics timestep, s.

    Raises
    ------
    ParameterError
        If ``control_dt`` is not a positive integer multiple of ``dt``.
    """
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



@dataclass(frozen=True)
class Drive:
    """How the car is driven in one run.

    Attributes
    ----------
    speed : float
        Forward speed, m/s.
    duration : float
        Simulated time, s (rounded to whole timesteps).
    x0 : numpy.ndarray, shape (n,)
        Initial error from the static equilibrium on the road under the wheels at
        t = 0 (for the full car, whose state is absolute, the run starts at that
        equilibrium plus x0).
    s_start : float
        Distance of the CG along the road at t = 0, m.
    control_every : int
        Control period in physics steps (>= 1).
    """

    speed: float
    duration: float
    x0: np.ndarray
    s_start: float = 0.0
    control_every: int = 1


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

    scenario: Scenario
    plant: AnyParams
    opts: ModelOptions
    road: RoadProfile
    speed: float
    duration: float
    x0: np.ndarray
    controller: str | Controller
    options: dict
    design: AnyParams | None
    control_dt: float | None

    def drive(self, control_every: int) -> Drive:
        """The run's :class:`Drive` at ``control_every`` physics steps per control period.

        Parameters
        ----------
        control_every : int
        """
        return Drive(self.speed, self.duration, self.x0, self.scenario.s_start, control_every)


def resolve_args(controller="lqr", scenario="seed", params=None, duration=None, *,  # noqa: PLR0913
                 control_dt=None, controller_options=None, design_params=None,
                 model_options=None, road=None, speed=None, x0=None) -> RunArgs:
    """Check :func:`simulate`'s arguments and resolve them against the scenario (no compile).

    Its options are :func:`~halfcar_mj.simulate.simulate`'s, one to one: they are the
    keys of a run dict of :func:`~halfcar_mj.batch.simulate_many` (``RUN_KEYS``), so
    they stay separate keywords rather than an options object.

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

    if not isinstance(scenario, (str, Scenario)) and not hasattr(scenario, "__fspath__"):
        raise ParameterError(
            f"scenario must be a shipped name, a TOML path or a Scenario, got "
            f"{type(scenario).__name__}")
    sc = cache.scenario(scenario)
    plant = check_params(sc.vehicle if params is None else params)
    opts = sc.model if model_options is None else model_options
    if not isinstance(opts, ModelOptions):
        raise ParameterError(f"model_options must be a ModelOptions, got {type(opts).__name__}")
    road = cache.road(sc) if road is None else road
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

        name = a.controller
        return cache.controller(name, a.design, a.options,
                                lambda: make(name, a.design, **a.options))
    return a.controller


def plan_size(car: Vehicle, speed: float, duration: float, s_start: float) -> int:
    """Steps of a run, after the road-coverage and memory checks (nothing allocated yet).

    Parameters
    ----------
    car : Vehicle
    speed : float
        m/s.
    duration : float
        s.
    s_start : float
        Distance of the CG along the road at t = 0, m.

    Raises
    ------
    ParameterError
        If the run is shorter than 2 steps, leaves the road or needs more than
        :data:`MAX_RUN_BYTES`.
    """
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
    rho = check_plant_step(Ad, dt, car.params)
    gain = getattr(ctrl, "obs_gain", None)
    if gain is None:
        return
    Oq, Ov, _ = observation_matrices(car.params)
    K = np.zeros((m.nu, nx))
    G = np.asarray(gain, dtype=float)
    K[:, car.dof_adr] = G @ Oq     # tangent position columns (slides and hinges: dq)
    K[:, m.nv + car.dof_adr] = G @ Ov
    check_closed_loop(Ad, Bd, K, control_every, dt, rho, ctrl)


def check_plant_step(Ad: np.ndarray, dt: float, params) -> float:
    """The spectral radius of a plant's discrete step; refused above 1 (1e-9 slack).

    Parameters
    ----------
    Ad : numpy.ndarray
        The discrete step (n x n).
    dt : float
        Physics timestep, s.
    params : vehicle parameters
        For the fastest mode and the advised timestep.

    Raises
    ------
    ParameterError
        Naming the spectral radius, the fastest mode and a timestep that works.
    """
    rho = float(np.abs(np.linalg.eigvals(Ad)).max())
    if rho > 1.0 + 1e-9:

        fastest = float(np.abs(np.linalg.eigvals(matrices(params)[0])).max())
        good = round_down(1.0 / fastest)
        raise ParameterError(
            f"the Euler step at timestep {dt:g} s is unstable for this vehicle (spectral radius "
            f"{rho:.4g} > 1; fastest mode {fastest:.3g} rad/s): use timestep <= {good:g} s")
    return rho


def check_closed_loop(Ad: np.ndarray, Bd: np.ndarray, K: np.ndarray, every: int, dt: float,
                      rho: float, ctrl) -> None:
    """Refuse a static linear law whose loop over one control period is unstable.

    The state is held for ``every`` steps of x+ = Ad x + Bd u with u = -K x
    taken at the period's start: x+ = (Ad^every - sum_i Ad^i Bd K) x.

    Parameters
    ----------
    Ad, Bd : numpy.ndarray
        The plant's discrete step (n x n, n x nu).
    K : numpy.ndarray
        The law u = -K x (nu x n).
    every : int
        Physics steps per control period.
    dt : float
        Physics timestep, s.
    rho : float
        The plant's own spectral radius (for the message).
    ctrl : Controller
        The controller (for its name).

    Raises
    ------
    ParameterError
        Naming the spectral radius and what to change.
    """
    Ak = np.linalg.matrix_power(Ad, every)
    Sk = sum(np.linalg.matrix_power(Ad, i) for i in range(every))
    rho_cl = float(np.abs(np.linalg.eigvals(Ak - Sk @ Bd @ K)).max())
    if rho_cl > 1.0 + 1e-9:
        name = getattr(ctrl, "name", type(ctrl).__name__)
        raise ParameterError(
            f"the closed loop with {name!r} is unstable in discrete time at timestep {dt:g} s and "
            f"control period {every * dt:g} s (spectral radius {rho_cl:.4g} > 1, the "
            f"plant alone {rho:.4g}): use a smaller timestep or control period")


def round_down(x: float) -> float:
    """x rounded down to one significant digit.

    Parameters
    ----------
    x : float
        > 0.
    """
    e = math.floor(math.log10(x))
    return math.floor(x / 10**e) * 10**e


def check_command(ctrl: Controller, value, n: int) -> np.ndarray:
    """The first command of a run: n finite forces, else a ParameterError naming the controller.

    Parameters
    ----------
    ctrl : Controller
        The controller (for its name).
    value : array_like
        What it returned.
    n : int
        Number of actuators.
    """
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
        label = RunLabel(scenario, model_options or ModelOptions(), road_profile)
        return assemble(self, states, sensors, label)


def plan(car: Vehicle, ctrl: Controller, drive: Drive, road_profile=None, *,
         options: ModelOptions | None = None) -> Plan:
    """The part of a run before its loop: checks, road arrays, initial state, controller.

    Checks the road coverage and memory (:func:`plan_size`) and the Euler step
    (:func:`check_stability`), precomputes the road under the wheels, places the
    car at equilibrium plus ``drive.x0`` (``car.data``, after ``mj_forward``), calls
    the controller's ``prepare(ctx)`` if it has one, then ``reset()``.

    Parameters
    ----------
    car : Vehicle
        The compiled model with its data.
    ctrl : Controller
    drive : Drive
        Speed, duration, initial state, start and control period.
    road_profile : RoadProfile, optional
        Handed to the controller's ``prepare`` (preview reads the road ahead).
    options : ModelOptions, optional
        The options ``car`` was built with: when given, the stability verdict is
        cached for (parameters, options, gain, control period).

    Returns
    -------
    Plan

    Raises
    ------
    ParameterError
        As :func:`halfcar_mj.simulate.run`, before anything is stepped.
    """
    speed, s_start, control_every = drive.speed, drive.s_start, drive.control_every
    m = car.model
    dt = float(m.opt.timestep)
    n = plan_size(car, speed, drive.duration, s_start)
    gain = getattr(ctrl, "obs_gain", None)
    if options is None:
        check_stability(car, ctrl, control_every)
    else:
        gain_key = None if gain is None else np.asarray(gain, dtype=float).tobytes()
        cache.stability((*cache.model_key(car.params, options), gain_key, control_every),
                        lambda: check_stability(car, ctrl, control_every))
    t, s_cg, road_z, road_zdot, mocap, qfrc = road_arrays(car, speed, n, s_start)

    car.start(s_start, road_z[0], road_zdot[0], drive.x0)
    if hasattr(ctrl, "prepare"):
        ctrl.prepare(RunContext(dt, dt * control_every, float(speed), float(s_start),
                                road_profile, car.axle_x.copy(), car.tracks, road_z,
                                road_zdot))
    ctrl.reset()
    obs_map = observation_map(car)
    gain = getattr(ctrl, "obs_gain", None)  # after prepare(), which may set it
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
        # A contact tire's tendon ends on its tread (a child of the road point): the
        # damper's road-velocity term acts on the tread too, with the opposite sign.
        qfrc[:, car.tread_dof] = -car.tire_damping * road_zdot if car.contact_tire else 0.0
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

