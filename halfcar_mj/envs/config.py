"""The environments' options: :func:`make_config` checks them, :class:`EnvConfig` holds them.

Both :class:`~halfcar_mj.envs.ActiveSuspensionEnv` and
:class:`~halfcar_mj.envs.ActiveSuspensionVectorEnv` take these keyword arguments;
:data:`KWARGS_DOC` is their one description, shared by the docstrings.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any

from halfcar_mj._checks import choice, integer, number
from halfcar_mj.errors import ParameterError
from halfcar_mj.model import ModelOptions
from halfcar_mj.params import VEHICLES, check_params, current_names, params_class
from halfcar_mj.suspension import per_corner
from halfcar_mj.vehicles import layout

__all__ = ["EVENTS", "KWARGS_DOC", "OBSERVATION_GROUPS", "EnvConfig", "make_config",
           "n_outputs", "obs_size"]

#: Observation groups an environment can be asked for, in the order they are stacked.
OBSERVATION_GROUPS = ("state", "sensors", "outputs")
#: Road events that may be added to an episode's random road.
EVENTS = ("bump", "pothole", "step")

#: The keyword arguments of the environments, in numpydoc (shared by their docstrings).
KWARGS_DOC = """
    Parameters
    ----------
    params : vehicle parameters, optional
        Nominal vehicle, any class of :mod:`halfcar_mj.params` (default: the
        default parameters of ``vehicle``).
    vehicle : {"quarter", "pitch", "roll", "full"}, optional
        Vehicle when ``params`` is omitted (default "pitch", the seed's Table 2);
        with ``params`` it must match them.
    param_scale : dict of str to (float, float), optional
        Randomisation: each named field of ``params`` is multiplied by a factor drawn
        uniformly from (low, high) at every reset. Default: no randomisation.
    road_classes : sequence of str, optional
        ISO 8608 classes drawn uniformly per episode (default A, B, C); a new random
        road (seeded from the environment's generator) every episode.
    speed_range : (float, float), optional
        Forward speed drawn uniformly per episode, m/s (default 10-25).
    events : sequence of str, optional
        Road events ("bump", "pothole", "step") one of which is added, with
        ``event_probability``, at a random place of the episode (default none).
    event_probability : float, optional
        Probability of an event per episode (default 0.5).
    control_dt : float, optional
        Control period in s, an integer multiple of ``timestep`` (default 0.01: a
        frame skip of 10).
    timestep : float, optional
        Physics step in s (default 0.001).
    u_max : float or (float, float), optional
        Actuator force limits in N (default 3000); they are the action bounds.
    w_comfort, w_travel, w_tire_load, w_force : float, optional
        Reward weights (>= 0; defaults 1, 1, 1, 0.1). The reward of a step is
        ``-(w_comfort a^2 + w_travel sum (x_i / travel_limit)^2 + w_tire_load
        sum (k_t x_tire / F_static)^2 + w_force sum (u / u_max)^2)`` with ``a``
        the body acceleration (m/s^2, mean square over the period) and the other
        terms at the end of the period.
    episode_length : float, optional
        Episode duration in s (default 5); the episode is truncated after it.
    observation : sequence of str, optional
        Observation groups, stacked in the order of :data:`OBSERVATION_GROUPS`:
        "state" (the vehicle's state, n values; pitch car: Table 1), "sensors"
        (1 + angles + n_c values) and "outputs" (H-infinity's measurements,
        ``output_history`` x 2 n_c values: see ``output_history``).
        Default ("state",).
    output_history : int, optional
        Measurements stacked by the "outputs" group (default 4), newest first:
        y_k, y_(k-1), ... with y = [suspension travel per corner (m), body-corner
        vertical acceleration per corner (m/s^2)] = Cm x + Dm u_prev, exactly
        :class:`~halfcar_mj.controllers.HInf`'s noise-free measurement (its
        ``Cm``, ``Dm`` of the nominal ``params``; u_prev is the force applied over
        the last control period, 0 at the episode's start). Samples before the
        start are 0 (the car stood in equilibrium). One sample alone cannot
        give the velocities; a few let a memoryless policy difference them.
    preview_points : int, optional
        Road heights ahead of each wheel appended to the observation (default 0).
    preview_distance : float, optional
        Distance covered by the preview points ahead of each wheel, m (default 2).
    travel_limit : float, optional
        Suspension travel limit, m (default 0.08); exceeding it terminates.
    suspension : Suspension or sequence of Suspension, optional
        Nonlinear suspension elements (:mod:`halfcar_mj.suspension`: damper and
        spring curves, bump and rebound stops), one for every corner or one per
        corner in ``layout.corners`` order, applied at every physics step as
        :func:`halfcar_mj.simulate.simulate` applies them (default None: the
        linear suspension).
"""


@dataclass(frozen=True)
class EnvConfig:
    """Validated options of :class:`~halfcar_mj.envs.ActiveSuspensionEnv` (see its docstring)."""

    params: Any
    param_scale: tuple[tuple[str, float, float], ...]
    road_classes: tuple[str, ...]
    speed_range: tuple[float, float]
    events: tuple[str, ...]
    event_probability: float
    control_dt: float
    timestep: float
    u_max: tuple[float, ...]
    w_comfort: float
    w_travel: float
    w_tire_load: float
    w_force: float
    episode_length: float
    observation: tuple[str, ...]
    preview_points: int
    preview_distance: float
    travel_limit: float
    s_start: float = 5.0
    suspension: Any = None
    output_history: int = 4

    @property
    def frame_skip(self) -> int:
        """Physics steps per control step."""
        return int(round(self.control_dt / self.timestep))

    @property
    def episode_steps(self) -> int:
        """Control steps per episode."""
        return int(round(self.episode_length / self.control_dt))


def _real(name: str, value: Any, unit: str = "", **bounds: Any) -> float:
    """:func:`halfcar_mj._checks.number` for a value that may not be None."""
    checked = number(name, value, unit, **bounds)
    if checked is None:  # number() returns None only with allow_none, never asked here
        raise ParameterError(f"{name} must be a number, got None")
    return checked


def _ordered_pair(name: str, pair: Sequence[Any], unit: str = "") -> tuple[float, float]:
    """``(low, high)``, both > 0, with low <= high."""
    lo, hi = (_real(name, v, unit, low=0.0, strict=True) for v in pair)
    if hi < lo:
        raise ParameterError(f"{name} must be (low, high) with low <= high, got {tuple(pair)!r}")
    return lo, hi


def _vehicle_params(params: Any, vehicle: str | None) -> Any:
    """The nominal parameters from ``params`` and/or ``vehicle``, checked."""
    if vehicle is not None:
        choice("vehicle", vehicle, VEHICLES)
        if params is not None and layout(check_params(params)).vehicle != vehicle:
            raise ParameterError(f"params are a {layout(params).vehicle} car but vehicle is "
                                 f"{vehicle!r}")
    if params is None:
        params = params_class(vehicle or "pitch")()
    return check_params(params)


def _param_scale(p: Any, param_scale: Mapping[str, tuple[float, float]] | None
                 ) -> tuple[tuple[str, float, float], ...]:
    valid = [f.name for f in fields(type(p))]
    scale = []
    for name, rng in current_names(type(p), dict(param_scale or {}), "param_scale").items():
        if name not in valid:
            raise ParameterError(
                f"param_scale: unknown parameter {name!r}; expected one of {valid}")
        scale.append((name, *_ordered_pair(f"param_scale[{name!r}]", rng)))
    return tuple(scale)


def _periods(control_dt: float, timestep: float, episode_length: float) -> tuple[float, float]:
    """``(control_dt, episode_length)``, checked against the physics step."""
    dt = _real("control_dt", control_dt, "s", low=0.0, strict=True)
    ratio = dt / timestep
    if round(ratio) < 1 or abs(ratio - round(ratio)) > 1e-9 * max(1.0, ratio):
        raise ParameterError(f"control_dt ({control_dt}) must be an integer multiple of the "
                             f"physics timestep ({timestep})")
    length = _real("episode_length", episode_length, "s", low=0.0, strict=True)
    if round(length / dt) < 1:
        raise ParameterError(f"episode_length ({episode_length}) must span at least one "
                             f"control period of {dt} s")
    return dt, length


def make_config(  # noqa: PLR0913
    *,
    params: Any = None,
    vehicle: str | None = None,
    param_scale: Mapping[str, tuple[float, float]] | None = None,
    road_classes: Sequence[str] = ("A", "B", "C"),
    speed_range: tuple[float, float] = (10.0, 25.0),
    events: Sequence[str] = (),
    event_probability: float = 0.5,
    control_dt: float = 0.01,
    timestep: float = 0.001,
    u_max: float | tuple[float, float] = 3000.0,
    w_comfort: float = 1.0,
    w_travel: float = 1.0,
    w_tire_load: float = 1.0,
    w_force: float = 0.1,
    episode_length: float = 5.0,
    observation: Sequence[str] = ("state",),
    preview_points: int = 0,
    preview_distance: float = 2.0,
    travel_limit: float = 0.08,
    suspension: Any = None,
    output_history: int = 4,
) -> EnvConfig:
    """Check the environment's keyword arguments and freeze them.

    Its keyword-only options mirror the keyword arguments of
    :class:`~halfcar_mj.envs.ActiveSuspensionEnv` one for one (Gymnasium's
    ``gym.make(id, **kwargs)`` passes them through), hence their number.
    """
    p = _vehicle_params(params, vehicle)
    classes = tuple(road_classes)
    if not classes:
        raise ParameterError("road_classes must name at least one ISO 8608 class, got ()")
    for c in classes:
        choice("road_classes", c, tuple("ABCDEFGH"))
    for e in events:
        choice("events", e, EVENTS)
    obs = tuple(observation)
    for o in obs:
        choice("observation", o, OBSERVATION_GROUPS)
    n_prev = integer("preview_points", preview_points, low=0)
    if not obs and n_prev == 0:
        raise ParameterError("observation is empty: give a group of "
                             f"{list(OBSERVATION_GROUPS)} or preview_points >= 1")
    opts = ModelOptions(u_max=u_max, timestep=timestep, suspension=suspension)
    elements = per_corner(opts.suspension, layout(p).n_corners)  # None: all linear
    dt, length = _periods(control_dt, opts.timestep, episode_length)
    limits = opts.u_max if isinstance(opts.u_max, tuple) else (opts.u_max,)  # a tuple by now
    return EnvConfig(
        params=p, param_scale=_param_scale(p, param_scale), road_classes=classes,
        speed_range=_ordered_pair("speed_range", speed_range, "m/s"), events=tuple(events),
        event_probability=_real("event_probability", event_probability, low=0.0, high=1.0),
        control_dt=dt, timestep=opts.timestep, u_max=limits,
        w_comfort=_real("w_comfort", w_comfort, low=0.0),
        w_travel=_real("w_travel", w_travel, low=0.0),
        w_tire_load=_real("w_tire_load", w_tire_load, low=0.0),
        w_force=_real("w_force", w_force, low=0.0),
        episode_length=length, observation=obs, preview_points=n_prev,
        preview_distance=_real("preview_distance", preview_distance, "m", low=0.0,
                               strict=True),
        travel_limit=_real("travel_limit", travel_limit, "m", low=0.0, strict=True),
        suspension=elements,
        output_history=integer("output_history", output_history, low=1),
    )


def n_outputs(cfg: EnvConfig) -> int:
    """Length of the "outputs" group under ``cfg`` (0 when it is not observed)."""
    if "outputs" not in cfg.observation:
        return 0
    return 2 * layout(cfg.params).n_corners * cfg.output_history


def obs_size(cfg: EnvConfig) -> int:
    """Length of the agent's observation vector under ``cfg``."""
    lay = layout(cfg.params)
    n_sensors = 1 + lay.has_pitch + lay.has_roll + lay.n_corners
    return (lay.n_states * ("state" in cfg.observation)
            + n_sensors * ("sensors" in cfg.observation) + n_outputs(cfg)
            + lay.n_corners * cfg.preview_points)


make_config.__doc__ = (make_config.__doc__ or "") + "\n" + KWARGS_DOC
EnvConfig.__doc__ = (EnvConfig.__doc__ or "") + "\n" + KWARGS_DOC + """    s_start : float
        Distance of the CG along the road at the start of an episode, m (5).
"""
