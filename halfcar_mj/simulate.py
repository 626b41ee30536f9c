"""Run one controller on one scenario: :func:`simulate`, the front door of the engine.

:func:`simulate` resolves its arguments against the scenario
(:func:`~halfcar_mj.engine.plan.resolve_args`), takes the compiled physics
model from the engine's cache (:func:`halfcar_mj.engine.cache.physics_model`:
compiled once per vehicle parameters and model options, the run's road
written into it), designs the controller by name (cached too), plans the run
(:func:`~halfcar_mj.engine.plan.plan`: stability, road under the wheels,
initial state) and steps it in the engine's kernel
(:func:`halfcar_mj.engine.kernel.run_one`), where time advances. The road
under each wheel is read from the model's heightfield; the controller is
called every ``control_dt`` with the observation of
:mod:`halfcar_mj.controllers.base` and its command is held in between.

:class:`SimResult`, :class:`RunArgs`, :func:`resolve_args`, :func:`plan` and the
other engine names used by callers are re-exported here.
"""

from __future__ import annotations

from dataclasses import replace

from halfcar_mj.controllers.base import Controller
from halfcar_mj.engine import cache, kernel, linear, proof
from halfcar_mj.engine.checks import (
    ANGLE_LIMIT,
    CHECK_EVERY,
    TIRE_LIMIT_STATIC,
    TRAVEL_LIMIT_STATIC,
)
from halfcar_mj.engine.plan import (
    MAX_RUN_BYTES,
    STATE_SPEC,
    Drive,
    Plan,
    RunArgs,
    check_stability,
    make_controller,
    observation_map,
    plan,
    resolve_args,
    road_arrays,
)
from halfcar_mj.engine.plan import control_every as steps_per_control
from halfcar_mj.engine.result import SimResult
from halfcar_mj.errors import ParameterError
from halfcar_mj.model import ModelOptions, Vehicle

__all__ = [
    "ANGLE_LIMIT", "CHECK_EVERY", "MAX_RUN_BYTES", "STATE_SPEC", "TIRE_LIMIT_STATIC",
    "TRAVEL_LIMIT_STATIC", "Drive", "Plan", "RunArgs", "SimResult", "check_stability",
    "make_controller", "observation_map", "plan", "resolve_args", "road_arrays", "run",
    "simulate",
]


def simulate(  # noqa: PLR0913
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
    engine: str = "mujoco",
    linear_tolerance: float = proof.LINEAR_TOLERANCE,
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
    engine : {"mujoco", "linear", "auto"}, optional
        ``"mujoco"`` (default) steps MuJoCo; ``"linear"`` the analytic model's
        exact Euler map (:mod:`halfcar_mj.engine.linear`), refused in one line
        for what it cannot represent; ``"auto"`` the linear engine only for a
        configuration proven equal to MuJoCo within ``linear_tolerance``
        (:mod:`halfcar_mj.engine.proof`). ``result.engine`` says which ran.
    linear_tolerance : float, optional
        Largest max |delta| / peak for ``"auto"`` to use the linear engine
        (default 1e-9).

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
    engine, tol = proof.check_engine(engine, linear_tolerance)
    ctrl = make_controller(a)
    every = steps_per_control(a.control_dt, a.opts.timestep)
    if engine == "mujoco":
        return _on_mujoco(a, ctrl, every)

    why = linear.linear_refusal(a, ctrl)
    if engine == "linear":
        if why is not None:
            raise ParameterError(f"engine='linear' refused: {why}")
        return replace(linear.simulate_linear(a, ctrl, every), engine="linear")
    if why is not None:  # auto: not representable, MuJoCo
        return _on_mujoco(a, ctrl, every)
    key = proof.configuration(a, ctrl, every)
    dev = proof.proven(key)
    if dev is None:  # the configuration's first run: both engines
        ref = _on_mujoco(a, ctrl, every)
        dev = proof.compare_engines(ref, a, make_controller(a), every)
        proof.record(key, dev)
        return replace(ref, engine_deviation=dev)
    if dev <= tol:
        return replace(linear.simulate_linear(a, ctrl, every), engine="linear",
                       engine_deviation=dev)
    return replace(_on_mujoco(a, ctrl, every), engine_deviation=dev)


def _on_mujoco(a: RunArgs, ctrl: Controller, every: int) -> SimResult:
    """A resolved run on the cached physics model, stepped by the kernel."""
    car = Vehicle(cache.physics_model(a.plant, a.road, a.opts), a.plant,
                  suspension=a.opts.suspension)
    # The model is the options' own: its stability verdict may be cached under them.
    p = plan(car, ctrl, a.drive(every), a.road, options=a.opts)
    states, sensors = kernel.run_one(p)
    return p.result(states, sensors, a.scenario.name, a.opts, a.road)


def run(
    car: Vehicle,
    ctrl: Controller,
    drive: Drive,
    *,
    scenario: str = "",
    model_options: ModelOptions | None = None,
    road_profile=None,
) -> SimResult:
    """Plan and step a built :class:`~halfcar_mj.model.Vehicle` under a controller.

    Most users call :func:`simulate`; the stepping is :func:`halfcar_mj.engine.kernel.run_one`.

    Parameters
    ----------
    car : Vehicle
        The compiled model with its data; it is reset to equilibrium first.
    ctrl : Controller
        Called every ``drive.control_every`` steps (or served by its ``obs_gain``).
    drive : Drive
        Speed (m/s), duration (s), initial state error, start distance (m) and
        control period (physics steps).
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
    # A model built elsewhere: checked afresh (model_options only label the result).
    p = plan(car, ctrl, drive, road_profile)
    states, sensors = kernel.run_one(p)
    return p.result(states, sensors, scenario, model_options, road_profile)


