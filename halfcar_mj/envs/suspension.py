"""Gymnasium environments: the active suspension as a learning task, single and vectorised.

Both environments run on one core, :class:`_Fleet`: N cars on a
:class:`mujoco.batch.Batch`, each on its own compiled model (per-episode
parameters and road), with the road written into the cars' mocap bodies at every
physics step exactly as :func:`halfcar_mj.simulate.simulate` writes it. The
single environment is a fleet of one, so the vector environment's sub-environment
``i`` follows the same trajectory as a single environment given the same seed.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields, replace
from typing import Any

import gymnasium as gym
import mujoco
import mujoco.batch
import numba  # light once imported: the engine's loops use it too
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from halfcar_mj import road as roads
from halfcar_mj._checks import choice, integer, number
from halfcar_mj.controllers.base import obs_layout
from halfcar_mj.engine import cache, kernel
from halfcar_mj.engine.checks import DIVERGENCE_WARNINGS
from halfcar_mj.engine.plan import observation_map, road_arrays
from halfcar_mj.errors import ParameterError, SimulationError
from halfcar_mj.model import ModelOptions, RoadSampler, Vehicle, build_model
from halfcar_mj.params import VEHICLES, check_params, current_names, params_class
from halfcar_mj.vehicles import layout

#: Observation groups an environment can be asked for, in the order they are stacked.
OBSERVATION_GROUPS = ("state", "sensors")
#: Road events that may be added to an episode's random road.
EVENTS = ("bump", "pothole", "step")


@dataclass(frozen=True)
class EnvConfig:
    """Validated options of :class:`ActiveSuspensionEnv` (see its docstring)."""

    params: Any
    param_scale: tuple[tuple[str, float, float], ...]
    road_classes: tuple[str, ...]
    speed_range: tuple[float, float]
    events: tuple[str, ...]
    event_probability: float
    control_dt: float
    timestep: float
    u_max: tuple[float, float]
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

    @property
    def frame_skip(self) -> int:
        """Physics steps per control step."""
        return int(round(self.control_dt / self.timestep))

    @property
    def episode_steps(self) -> int:
        """Control steps per episode."""
        return int(round(self.episode_length / self.control_dt))


def make_config(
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
) -> EnvConfig:
    """Check the environment's keyword arguments and freeze them (see ActiveSuspensionEnv)."""
    if vehicle is not None:
        choice("vehicle", vehicle, VEHICLES)
        if params is not None and layout(check_params(params)).vehicle != vehicle:
            raise ParameterError(f"params are a {layout(params).vehicle} car but vehicle is "
                                 f"{vehicle!r}")
    if params is None:
        params = params_class(vehicle or "pitch")()
    p = check_params(params)
    valid = [f.name for f in fields(type(p))]
    scale = []
    for name, rng in current_names(type(p), dict(param_scale or {}), "param_scale").items():
        if name not in valid:
            raise ParameterError(
                f"param_scale: unknown parameter {name!r}; expected one of {valid}")
        lo, hi = (number(f"param_scale[{name!r}]", v, low=0.0, strict=True) for v in rng)
        if hi < lo:
            raise ParameterError(f"param_scale[{name!r}] must be (low, high) with low <= high, "
                                 f"got {tuple(rng)!r}")
        scale.append((name, lo, hi))
    classes = tuple(road_classes)
    if not classes:
        raise ParameterError("road_classes must name at least one ISO 8608 class, got ()")
    for c in classes:
        choice("road_classes", c, tuple("ABCDEFGH"))
    v_lo, v_hi = (number("speed_range", v, "m/s", low=0.0, strict=True) for v in speed_range)
    if v_hi < v_lo:
        raise ParameterError(f"speed_range must be (low, high) with low <= high, "
                             f"got {tuple(speed_range)!r}")
    for e in events:
        choice("events", e, EVENTS)
    obs = tuple(observation)
    for o in obs:
        choice("observation", o, OBSERVATION_GROUPS)
    n_prev = integer("preview_points", preview_points, low=0)
    if not obs and n_prev == 0:
        raise ParameterError("observation is empty: give a group of "
                             f"{list(OBSERVATION_GROUPS)} or preview_points >= 1")
    opts = ModelOptions(u_max=u_max, timestep=timestep)
    dt = number("control_dt", control_dt, "s", low=0.0, strict=True)
    ratio = dt / opts.timestep
    if round(ratio) < 1 or abs(ratio - round(ratio)) > 1e-9 * max(1.0, ratio):
        raise ParameterError(f"control_dt ({control_dt}) must be an integer multiple of the "
                             f"physics timestep ({opts.timestep})")
    length = number("episode_length", episode_length, "s", low=0.0, strict=True)
    if round(length / dt) < 1:
        raise ParameterError(f"episode_length ({episode_length}) must span at least one "
                             f"control period of {dt} s")
    return EnvConfig(
        params=p, param_scale=tuple(scale), road_classes=classes, speed_range=(v_lo, v_hi),
        events=tuple(events),
        event_probability=number("event_probability", event_probability, low=0.0, high=1.0),
        control_dt=dt, timestep=opts.timestep, u_max=opts.u_max,
        w_comfort=number("w_comfort", w_comfort, low=0.0),
        w_travel=number("w_travel", w_travel, low=0.0),
        w_tire_load=number("w_tire_load", w_tire_load, low=0.0),
        w_force=number("w_force", w_force, low=0.0),
        episode_length=length, observation=obs, preview_points=n_prev,
        preview_distance=number("preview_distance", preview_distance, "m", low=0.0,
                                strict=True),
        travel_limit=number("travel_limit", travel_limit, "m", low=0.0, strict=True),
    )


def _obs_size(cfg: EnvConfig) -> int:
    lay = layout(cfg.params)
    n_sensors = 1 + lay.has_pitch + lay.has_roll + lay.n_corners
    return (lay.n_states * ("state" in cfg.observation)
            + n_sensors * ("sensors" in cfg.observation) + lay.n_corners * cfg.preview_points)


@dataclass
class _Episode:
    """One sub-environment's episode: its car, road plan and bookkeeping."""

    car: Vehicle
    mocap_vals: np.ndarray   # (n + 1, ncol) road writes per physics step
    qfrc_vals: np.ndarray    # (n + 1, nv) tire-damping force per physics step
    preview: np.ndarray      # (episode_steps + 1, 2 * preview_points) m
    obs_map: np.ndarray      # (10, ns)
    k_tire: np.ndarray       # (2,) N/m
    static_load: np.ndarray  # (2,) N
    speed: float
    road_class: str
    event: str
    params: Any
    road: Any


class _Fleet:
    """N cars on one mujoco.batch.Batch, each running its own episode."""

    def __init__(self, cfg: EnvConfig, n: int, threads: int, render: bool) -> None:
        self.cfg, self.n, self.render_models = cfg, n, render
        self.episodes: list[_Episode | None] = [None] * n
        self.k = np.zeros(n, dtype=np.int64)  # physics step index within the episode
        self.steps = np.zeros(n, dtype=np.int64)  # control steps done
        base = self._model(cfg.params, None)
        self.model = base
        self.models = [base] * n
        self.stepper = kernel.FleetStepper(base, n, threads)
        self.batch = self.stepper.batch
        self.state = self.stepper.state
        self.sensordata = self.stepper.sensordata
        self.sel = self.stepper.sel
        car = Vehicle(base, cfg.params)
        self.base_car = car
        lay = car.layout
        ol = obs_layout(cfg.params)
        self.lay, self.ol = lay, ol
        # Without parameter randomisation or rendering every episode runs on the
        # base model: the road enters only through the mocap rows, so no compile.
        self.shared_model = not cfg.param_scale and not render
        self.acc_adr = self.stepper.acc_adr
        self.weights = np.array([cfg.w_comfort, cfg.w_travel, cfg.w_tire_load, cfg.w_force,
                                 cfg.travel_limit, cfg.frame_skip], dtype=float)
        self.frame_skip = cfg.frame_skip
        ang = int(base.sensor_adr[base.sensor("body_angacc").id])
        # body_angacc is (roll, pitch, yaw) about x, y, z
        self.ang_adr = np.array([ang + 1] * lay.has_pitch + [ang] * lay.has_roll, dtype=int)
        self.gravity_z = float(base.opt.gravity[2])
        self.u_max = np.array([base.actuator_ctrlrange[base.actuator(a).id, 1]
                               for a in lay.actuator_names])
        self.u_min = -self.u_max
        n_phys = cfg.episode_steps * cfg.frame_skip + 1
        self.mocap_vals = np.zeros((n, n_phys, self.stepper.mocap_cols.size))
        self.qfrc_vals = np.zeros((n, n_phys, base.nv))
        self.obs_maps = np.zeros((n, ol.size, self.sel.size))
        nc = lay.n_corners
        self.k_tire = np.zeros((n, nc))
        self.static = np.ones((n, nc))
        self.preview = np.zeros((n, cfg.episode_steps + 1, nc * cfg.preview_points))
        self.rows = np.arange(n)
        # Tire damping can only appear through the parameters (nominal or scaled).
        self.damped = any(c.tire_damping for c in lay.corners) or any(
            "tire_damping" in name for name, _, _ in cfg.param_scale)

    def _model(self, params, road) -> mujoco.MjModel:
        opts = ModelOptions(u_max=self.cfg.u_max, timestep=self.cfg.timestep)
        return build_model(params, road, opts) if self.render_models else cache.physics_model(
            params, road, opts)

    # ------------------------------------------------------------------ episodes
    def sample(self, rng: np.random.Generator) -> tuple[Any, Any, float, str, str]:
        """Draw one episode's vehicle, road, speed (all from rng)."""
        cfg = self.cfg
        changes = {name: getattr(cfg.params, name) * rng.uniform(lo, hi)
                   for name, lo, hi in cfg.param_scale}
        params = replace(cfg.params, **changes)
        speed = float(rng.uniform(*cfg.speed_range))
        road_class = str(cfg.road_classes[int(rng.integers(len(cfg.road_classes)))])
        length = (cfg.s_start + cfg.speed_range[1] * cfg.episode_length
                  + float(np.max(self.lay.corner_x)) + cfg.preview_distance + 10.0)
        road = roads.iso8608(road_class, seed=int(rng.integers(2**31)), length=length)
        event = ""
        if cfg.events and rng.uniform() < cfg.event_probability:
            event = str(cfg.events[int(rng.integers(len(cfg.events)))])
            where = cfg.s_start + rng.uniform(0.2, 0.8) * speed * cfg.episode_length
            bump = roads.make(event, start=float(where), length=length)
            road = roads.RoadProfile(f"{road.name}+{event}", road.z + bump.z, road.ds, road.s0,
                                     {"kind": "sum", "parts": [road.info, bump.info]})
        return params, road, speed, road_class, event

    def start(self, i: int, rng: np.random.Generator) -> None:
        """Begin a new episode for car i (its row and model; call commit() after)."""
        cfg = self.cfg
        params, road, speed, road_class, event = self.sample(rng)
        if self.shared_model:  # nominal car, no pictures: only the road changes
            model = self.model
            car = copy.copy(self.base_car)
            car.road = _ProfileSampler(road)
        else:
            model = self._model(params, road)
            car = Vehicle(model, params)
        n_phys = cfg.episode_steps * cfg.frame_skip + 1
        _, _, road_z, road_zdot, mocap, qfrc = road_arrays(car, speed, n_phys, cfg.s_start)
        self.mocap_vals[i] = mocap.reshape(n_phys, -1)
        self.qfrc_vals[i] = 0.0 if qfrc is None else qfrc
        self.obs_maps[i] = observation_map(car)
        lay = layout(params)
        self.k_tire[i] = [c.tire_stiffness for c in lay.corners]
        self.static[i] = lay.static_tire_load
        car.start(cfg.s_start, road_z[0], road_zdot[0])
        init_row = np.empty(mujoco.mj_stateSize(car.model, kernel.INTEGRATION))
        mujoco.mj_getState(car.model, car.data, init_row, kernel.INTEGRATION)
        if cfg.preview_points:
            s_axle = (cfg.s_start + speed * cfg.control_dt * np.arange(cfg.episode_steps + 1))
            ahead = np.linspace(0.0, cfg.preview_distance, cfg.preview_points)
            pts = s_axle[:, None, None] + car.axle_x[None, :, None] + ahead[None, None, :]
            heights = np.stack([car.road.height(pts[:, j], track)
                                for j, track in enumerate(car.tracks)], axis=1)
            self.preview[i] = heights.reshape(cfg.episode_steps + 1, -1)
        self.state[i] = init_row
        self.models[i] = model
        self.episodes[i] = _Episode(car, self.mocap_vals[i], self.qfrc_vals[i], self.preview[i],
                                    self.obs_maps[i], self.k_tire[i], self.static[i], speed,
                                    road_class, event, params, road)
        self.k[i] = 0
        self.steps[i] = 0
        self.batch.warning[i] = 0

    def commit(self, ids: np.ndarray) -> None:
        """Give the batch the models of start(ids) (per-car fields), compute their sensors."""
        if not self.shared_model:
            kernel.expand_models(self.batch, self.model, [self.models[i] for i in ids], ids)
        self.batch.forward(ids)

    # ---------------------------------------------------------------- stepping
    def advance(self, action: np.ndarray, ids: np.ndarray | None) -> dict[str, np.ndarray]:
        """Apply forces (n, n_c) N to the cars ids (None: all) for one control period."""
        cfg = self.cfg
        sel = self.rows if ids is None else ids
        u = np.clip(action, -self.u_max, self.u_max)
        comfort = self.stepper.advance(u, ids, self.k, cfg.frame_skip,
                                       (self.mocap_vals, self.qfrc_vals if self.damped else None))
        self.steps[sel] += 1
        self._check(sel)
        return self.rewards(self.table1(sel), u, comfort, sel)

    def rewards(self, obs: np.ndarray, u: np.ndarray, comfort: np.ndarray,
                sel: np.ndarray) -> dict[str, np.ndarray]:
        """The reward terms of cars ``sel`` after a control period.

        Parameters
        ----------
        obs : numpy.ndarray, shape (len(sel), ObsLayout.size)
            Their observations (:meth:`table1`).
        u : numpy.ndarray, shape (len(sel), n_c)
            The forces applied, N.
        comfort : numpy.ndarray, shape (len(sel),)
            Sum of squared vertical accelerations over the period, m^2/s^4.
        sel : numpy.ndarray of int
            The cars.
        """
        cfg, ol, n = self.cfg, self.ol, len(sel)
        out = {name: np.empty(n) for name in ("reward", "comfort", "travel", "tire_load",
                                               "force")}
        terminated = np.empty(n, dtype=np.bool_)
        _reward_terms(obs, u, comfort, ol.travel.start, ol.corner_z.start, ol.road_z.start,
                      self.k_tire[sel], self.static[sel], self.u_max, self.weights,
                      out["reward"], out["comfort"], out["travel"], out["tire_load"],
                      out["force"], terminated)
        out["terminated"] = terminated
        out["truncated"] = self.steps[sel] >= cfg.episode_steps
        return out

    def _check(self, sel: np.ndarray) -> None:
        for w in DIVERGENCE_WARNINGS:
            bad = sel[self.batch.warning[sel, int(w), 1] > 0]
            if bad.size:
                raise SimulationError(
                    f"the simulation diverged in environment {int(bad[0])}: MuJoCo warning "
                    f"{w.name}; check param_scale and the timestep")

    def table1(self, sel: np.ndarray) -> np.ndarray:
        """The controllers' observation (controllers.base), (len(sel), ObsLayout.size)."""
        row = self.state[sel][:, self.sel]
        return np.matmul(self.obs_maps[sel], row[:, :, None])[:, :, 0]

    def observe(self, sel: np.ndarray, x: np.ndarray | None = None,
                sensordata: np.ndarray | None = None) -> np.ndarray:
        """The agents' observations of cars ``sel`` (n_sel, observation size).

        Parameters
        ----------
        sel : numpy.ndarray of int
            The cars.
        x : numpy.ndarray, optional
            Their :meth:`table1` observations (computed from the Batch when omitted).
        sensordata : numpy.ndarray, optional
            Their MuJoCo sensors (n_sel, nsensordata) (the Batch's when omitted).
        """
        cfg = self.cfg
        parts = []
        x = self.table1(sel) if x is None else x
        sensors = self.sensordata[sel] if sensordata is None else sensordata
        if "state" in cfg.observation:
            parts.append(x[:, self.ol.x])
        if "sensors" in cfg.observation:
            parts.append(np.column_stack([
                sensors[:, self.acc_adr] + self.gravity_z,
                sensors[:, self.ang_adr], x[:, self.ol.travel_rate]]))
        if cfg.preview_points:
            parts.append(self.preview[sel, self.steps[sel]])
        return np.concatenate(parts, axis=1)


@numba.njit(cache=True)
def _reward_terms(obs, u, comfort, travel0, corner0, road0, k_tire, static, u_max, w,
                  reward, comfort_out, travel_out, tire_out, force_out,
                  terminated):  # pragma: no cover - compiled
    # Per car c: the unweighted terms and the reward of ActiveSuspensionEnv (see its
    # docstring); w = (w_comfort, w_travel, w_tire_load, w_force, travel_limit, frame_skip).
    limit = w[4]
    for c in range(obs.shape[0]):
        travel = 0.0
        tire = 0.0
        force = 0.0
        over = False
        for j in range(k_tire.shape[1]):
            d = obs[c, travel0 + j]
            travel += d * d
            over = over or abs(d) > limit
            deflection = obs[c, corner0 + j] - d - obs[c, road0 + j]
            load = k_tire[c, j] * deflection / static[c, j]
            tire += load * load
            f = u[c, j] / u_max[j]
            force += f * f
        travel = travel / (limit * limit)
        mean = comfort[c] / w[5]
        comfort_out[c], travel_out[c], tire_out[c], force_out[c] = mean, travel, tire, force
        reward[c] = -(w[0] * mean + w[1] * travel + w[2] * tire + w[3] * force)
        terminated[c] = over


def _check_data(d: mujoco.MjData) -> None:
    """Raise SimulationError if MuJoCo flagged bad values in the single env's data."""
    for w in DIVERGENCE_WARNINGS:
        if d.warning[w].number > 0:
            raise SimulationError(
                f"the simulation diverged: MuJoCo warning {w.name}; check param_scale and "
                "the timestep")


class _ProfileSampler(RoadSampler):
    """RoadSampler's height, slope and under, on a RoadProfile instead of a heightfield.

    Linear between grid points as MuJoCo's heightfield, but in float64 (the
    heightfield stores float32): used when episodes share one compiled model.
    """

    def __init__(self, road) -> None:  # noqa: D107 - no model to read
        self.s = np.asarray(road.s, dtype=float)
        self.tracks = {t: np.asarray(road.height(self.s, t), dtype=float)
                       for t in ("left", "right")}
        self.slopes = {t: np.diff(z) / np.diff(self.s) for t, z in self.tracks.items()}


def _spaces(fleet: _Fleet) -> tuple[gym.spaces.Box, gym.spaces.Box]:
    size = _obs_size(fleet.cfg)
    obs = gym.spaces.Box(-np.inf, np.inf, shape=(size,), dtype=np.float64)
    act = gym.spaces.Box(-fleet.u_max, fleet.u_max, dtype=np.float64)
    return obs, act


def _render_frame(model, state_row, renderer_box: list, width: int, height: int) -> np.ndarray:
    """One RGB frame (height, width, 3) uint8 of a car's current state, side camera.

    renderer_box holds (model, mujoco.Renderer); a new episode's model (its own
    road heightfield) gets a new renderer.
    """
    if not renderer_box or renderer_box[0] is not model:
        if renderer_box:
            renderer_box[1].close()
        renderer_box[:] = [model, mujoco.Renderer(model, height, width)]
    renderer = renderer_box[1]
    data = mujoco.MjData(model)
    mujoco.mj_setState(model, data, state_row, kernel.INTEGRATION)
    mujoco.mj_forward(model, data)
    renderer.update_scene(data, camera="side")
    renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
    return renderer.render().copy()


_KWARGS_DOC = """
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
        Observation groups stacked in this order: "state" (the vehicle's state,
        n values; pitch car: Table 1) and "sensors" (1 + angles + n_c values).
        Default ("state",).
    preview_points : int, optional
        Road heights ahead of each wheel appended to the observation (default 0).
    preview_distance : float, optional
        Distance covered by the preview points ahead of each wheel, m (default 2).
    travel_limit : float, optional
        Suspension travel limit, m (default 0.08); exceeding it terminates.
"""


class ActiveSuspensionEnv(gym.Env):
    """Active suspension of any vehicle of the family on random ISO 8608 roads.

    The vehicle is ``vehicle`` or ``params`` (quarter, pitch, roll or full car);
    its :class:`~halfcar_mj.vehicles.Layout` fixes the sizes: n_c actuators (one
    per corner) and n states. The tables below are those of the default pitch
    car; for another vehicle the action is one force per corner in
    ``layout.corners`` order, "state" is ``layout.state_names`` (from static
    equilibrium), "sensors" is the body vertical acceleration, the pitch and/or
    roll acceleration the vehicle has, and one travel rate per corner, and the
    preview is P heights ahead of each corner on its track.

    The agent commands the suspension forces every ``control_dt``; the car
    drives at a random speed over a random road; the reward penalises body
    acceleration, suspension travel, tire-load variation and force.

    ## Action Space
    ``Box(-u_max, u_max, (2,), float64)``: forces across the suspensions, from the
    actuators' ``ctrlrange``; positive pushes the body up and the wheel down.

    | Num | Action                       | Min    | Max   | XML name | Unit |
    |-----|------------------------------|--------|-------|----------|------|
    | 0   | front suspension force       | -u_max | u_max | u_front  | N    |
    | 1   | rear suspension force        | -u_max | u_max | u_rear   | N    |

    ## Observation Space
    ``Box(-inf, inf, (n,), float64)``, the selected groups stacked in order.
    "state" (seed Table 1, from static equilibrium):

    | Num | Observation                             | Min  | Max | XML name             | Unit |
    |-----|-----------------------------------------|------|-----|----------------------|------|
    | 0   | front suspension deflection z_sf - z_uf | -Inf | Inf | front_suspension     | m    |
    | 1   | rear suspension deflection z_sr - z_ur  | -Inf | Inf | rear_suspension      | m    |
    | 2   | front tire deflection z_uf - z_rf       | -Inf | Inf | front_tire           | m    |
    | 3   | rear tire deflection z_ur - z_rr        | -Inf | Inf | rear_tire            | m    |
    | 4   | front body-corner velocity              | -Inf | Inf | front_suspension_top | m/s  |
    | 5   | rear body-corner velocity               | -Inf | Inf | rear_suspension_top  | m/s  |
    | 6   | front wheel velocity                    | -Inf | Inf | front_wheel_z        | m/s  |
    | 7   | rear wheel velocity                     | -Inf | Inf | rear_wheel_z         | m/s  |

    "sensors" (what an accelerometer and travel sensors measure):

    | Num | Observation                          | Min  | Max | XML name         | Unit    |
    |-----|--------------------------------------|------|-----|------------------|---------|
    | 0   | body vertical acceleration at the CG | -Inf | Inf | body_acc         | m/s^2   |
    | 1   | body pitch acceleration              | -Inf | Inf | body_angacc      | rad/s^2 |
    | 2   | front suspension travel rate x5 - x7 | -Inf | Inf | front_suspension | m/s     |
    | 3   | rear suspension travel rate x6 - x8  | -Inf | Inf | rear_suspension  | m/s     |

    Preview (``preview_points`` = P > 0): P road heights ahead of the front wheel
    (0 .. ``preview_distance`` m), then P ahead of the rear wheel, in m (road
    bodies front_road, rear_road). The accelerations are those of the last
    physics step of the period.

    ## Rewards
    See ``w_comfort`` ... ``w_force`` below; ``info`` holds each unweighted term
    ("comfort" in m^2/s^4, "travel", "tire_load", "force" dimensionless) and the
    episode's "speed" (m/s), "road_class" and "event".

    ## Episode End
    Terminated when a suspension deflection exceeds ``travel_limit``; truncated
    after ``episode_length``. A MuJoCo divergence raises SimulationError.
    {kwargs}
    render_mode : {{"rgb_array", None}}, optional
        "rgb_array": :meth:`render` returns the side-camera view of the current
        state, 640x480, from the episode's model (with its road).
    threads : int, optional
        Threads of the underlying mujoco.batch (default 1).

    ## Version History
    * v0: initial version (halfcar_mj 0.1): quarter, pitch, roll and full car,
      ISO 8608 roads with optional events, state / sensor / preview observations.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, *, render_mode: str | None = None, threads: int = 1, **kwargs: Any):
        if render_mode not in (None, "rgb_array"):
            raise ParameterError(f"render_mode must be 'rgb_array' or None, got {render_mode!r}")
        self.config = make_config(**kwargs)
        self.render_mode = render_mode
        self._fleet = _Fleet(self.config, 1, integer("threads", threads, low=1),
                             render_mode is not None)
        self.observation_space, self.action_space = _spaces(self._fleet)
        self._renderer: list = []
        self._started = False
        self._zero = np.array([0])
        self._u = np.zeros((1, self._fleet.u_max.size))
        # reward, comfort, travel, tire_load, force, comfort sum, terminated (one car each)
        self._terms = tuple(np.zeros(1) for _ in range(6)) + (np.zeros(1, dtype=np.bool_),)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode (new road, speed and parameters drawn from the seeded generator).

        Parameters
        ----------
        seed : int, optional
            Seeds the environment's generator (``self.np_random``).
        options : dict, optional
            Unused.

        Returns
        -------
        observation : numpy.ndarray
        info : dict
        """
        super().reset(seed=seed)
        fleet = self._fleet
        fleet.start(0, self.np_random)
        ep = fleet.episodes[0]
        # One car steps on its own MjData (the lean path); the fleet keeps the episode.
        self._car = kernel.CarStepper(ep.car, fleet.mocap_vals[0],
                                      fleet.qfrc_vals[0] if fleet.damped else None)
        self._started = True
        self._x = np.zeros((1, fleet.obs_maps.shape[1]))
        self._obs = np.zeros(self.observation_space.shape[0])
        return self._observe(), self._info()

    def _observe(self) -> np.ndarray:
        """The observation, as :meth:`_Fleet.observe` stacks it, for the one car."""
        fleet, x = self._fleet, self._x
        fleet.obs_maps[0].dot(self._car.state_row(), x[0])
        cfg, ol, out = fleet.cfg, fleet.ol, self._obs
        col = 0
        if "state" in cfg.observation:
            out[:ol.n_states] = x[0, ol.x]
            col = ol.n_states
        if "sensors" in cfg.observation:
            sd = self._car.car.data.sensordata
            out[col] = sd[fleet.acc_adr] + fleet.gravity_z
            na = fleet.ang_adr.size
            out[col + 1:col + 1 + na] = sd[fleet.ang_adr]
            col += 1 + na
            out[col:col + ol.n_corners] = x[0, ol.travel_rate]
            col += ol.n_corners
        if cfg.preview_points:
            out[col:] = fleet.preview[0, fleet.steps[0]]
        return out.copy()

    def _info(self, out: dict | None = None) -> dict:
        ep = self._fleet.episodes[0]
        info = {"speed": ep.speed, "road_class": ep.road_class, "event": ep.event}
        if out is not None:
            info.update({k: float(out[k][0]) for k in ("comfort", "travel", "tire_load",
                                                       "force")})
        return info

    def step(self, action):
        """Apply the forces (N) for one control period.

        Parameters
        ----------
        action : array_like, shape (n_c,)
            One force per corner in N (clipped to the action space).

        Returns
        -------
        observation, reward, terminated, truncated, info
        """
        if not self._started:
            raise gym.error.ResetNeeded("call reset() before step()")
        fleet, u, terms = self._fleet, self._u, self._terms
        np.minimum(np.maximum(np.asarray(action, dtype=float).reshape(1, -1), fleet.u_min,
                              out=u), fleet.u_max, out=u)  # np.clip's wrapper costs more
        comfort = self._car.advance(u[0], fleet.frame_skip)
        fleet.k[0] += fleet.frame_skip
        fleet.steps[0] += 1
        _check_data(self._car.car.data)
        obs = self._observe()
        terms[5][0] = comfort
        ol = fleet.ol
        _reward_terms(self._x, u, terms[5], ol.travel.start, ol.corner_z.start,
                      ol.road_z.start, fleet.k_tire, fleet.static, fleet.u_max,
                      fleet.weights, *terms[:5], terms[6])
        ep = fleet.episodes[0]
        info = {"speed": ep.speed, "road_class": ep.road_class, "event": ep.event,
                "comfort": float(terms[1][0]), "travel": float(terms[2][0]),
                "tire_load": float(terms[3][0]), "force": float(terms[4][0])}
        return (obs, float(terms[0][0]), bool(terms[6][0]),
                bool(fleet.steps[0] >= fleet.cfg.episode_steps), info)

    def render(self):
        """The side-camera view of the current state, (480, 640, 3) uint8, or None."""
        if self.render_mode is None:
            return None
        fleet, car = self._fleet, self._car.car
        row = np.empty(mujoco.mj_stateSize(car.model, kernel.INTEGRATION))
        mujoco.mj_getState(car.model, car.data, row, kernel.INTEGRATION)
        return _render_frame(fleet.models[0], row, self._renderer, 640, 480)

    def close(self):
        """Release the renderer."""
        if self._renderer:
            self._renderer[1].close()
            self._renderer.clear()


class ActiveSuspensionVectorEnv(VectorEnv):
    """``num_envs`` ActiveSuspensionEnv on one mujoco.batch, with next-step autoreset.

    Sub-environment ``i`` follows the trajectory of a single
    :class:`ActiveSuspensionEnv` seeded as ``reset(seed=seed + i)``. After an
    episode ends, the next :meth:`step` resets that sub-environment (its action is
    ignored, its reward is 0), as Gymnasium's own vector environments do.

    Parameters
    ----------
    num_envs : int
        Number of sub-environments (>= 1).
    threads : int, optional
        Threads of the mujoco.batch (default 1; results do not depend on it).
    **kwargs
        The options of :class:`ActiveSuspensionEnv` (not ``render_mode``).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int, *, threads: int = 1, **kwargs: Any):
        self.num_envs = integer("num_envs", num_envs, low=1)
        self.config = make_config(**kwargs)
        self._fleet = _Fleet(self.config, self.num_envs, integer("threads", threads, low=1),
                             False)
        self.single_observation_space, self.single_action_space = _spaces(self._fleet)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._generators: list[np.random.Generator] = []
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self.render_mode = None

    def reset(self, *, seed: int | Sequence[int] | None = None, options: dict | None = None):
        """Reset every sub-environment (seeds ``seed + i``, or one each).

        Parameters
        ----------
        seed : int or sequence of int, optional
        options : dict, optional
            Unused.

        Returns
        -------
        observations : numpy.ndarray, (num_envs, n)
        infos : dict of arrays
        """
        if seed is None:
            seeds: list = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ParameterError(f"seed must be an int or {self.num_envs} ints, got "
                                     f"{len(seeds)}")
        if seed is not None or not self._generators:
            self._generators = [np.random.default_rng(s) if s is None else
                                gym.utils.seeding.np_random(s)[0] for s in seeds]
        for i in range(self.num_envs):
            self._fleet.start(i, self._generators[i])
        self._fleet.commit(self._fleet.rows)
        self._autoreset[:] = False
        return self._fleet.observe(self._fleet.rows), self._infos(None, self._fleet.rows)

    def _infos(self, out: dict | None, sel: np.ndarray) -> dict:
        eps = self._fleet.episodes
        infos: dict[str, np.ndarray] = {
            "speed": np.array([eps[i].speed for i in range(self.num_envs)]),
            "road_class": np.array([eps[i].road_class for i in range(self.num_envs)],
                                   dtype=object),
            "event": np.array([eps[i].event for i in range(self.num_envs)], dtype=object),
        }
        ones = np.ones(self.num_envs, dtype=bool)
        for key in ("speed", "road_class", "event"):
            infos[f"_{key}"] = ones
        if out is not None:
            mask = np.zeros(self.num_envs, dtype=bool)
            mask[sel] = True
            for key in ("comfort", "travel", "tire_load", "force"):
                arr = np.zeros(self.num_envs)
                arr[sel] = out[key]
                infos[key], infos[f"_{key}"] = arr, mask
        return infos

    def step(self, actions):
        """Step every sub-environment one control period (autoreset on the next step).

        Parameters
        ----------
        actions : array_like, (num_envs, n_c)
            Forces in N.

        Returns
        -------
        observations, rewards, terminations, truncations, infos
        """
        if not self._generators:
            raise gym.error.ResetNeeded("call reset() before step()")
        actions = np.asarray(actions, dtype=float).reshape(self.num_envs, -1)
        fleet = self._fleet
        resetting = np.flatnonzero(self._autoreset)
        for i in resetting:
            fleet.start(int(i), self._generators[i])
        if resetting.size:
            fleet.commit(resetting)
        active = np.flatnonzero(~self._autoreset)
        rewards = np.zeros(self.num_envs)
        terminated = np.zeros(self.num_envs, dtype=bool)
        truncated = np.zeros(self.num_envs, dtype=bool)
        out = None
        if active.size:
            ids = None if active.size == self.num_envs else active
            out = fleet.advance(actions[active], ids)
            rewards[active] = out["reward"]
            terminated[active] = out["terminated"]
            truncated[active] = out["truncated"]
        self._autoreset = terminated | truncated
        return (fleet.observe(fleet.rows), rewards, terminated, truncated,
                self._infos(out, active))



ActiveSuspensionEnv.__doc__ = ActiveSuspensionEnv.__doc__.format(kwargs=_KWARGS_DOC)
make_config.__doc__ += "\n" + _KWARGS_DOC
EnvConfig.__doc__ += "\n" + _KWARGS_DOC + """    s_start : float
        Distance of the CG along the road at the start of an episode, m (5).
"""
