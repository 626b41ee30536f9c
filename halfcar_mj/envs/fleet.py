"""The cars of an environment and their episodes: :class:`Fleet`.

N cars on a :class:`mujoco.batch.Batch` (through
:class:`halfcar_mj.engine.kernel.FleetStepper`, which does the stepping), each on
its own compiled model (per-episode parameters and road), with the road written
into the cars' mocap bodies at every physics step exactly as
:func:`halfcar_mj.simulate.simulate` writes it. The fleet draws the episodes,
computes the observations and the rewards; the single environment is a fleet of
one (stepped on its own MjData by :class:`~halfcar_mj.engine.kernel.CarStepper`),
so the vector environment's sub-environment ``i`` follows the same trajectory as
a single environment given the same seed.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, replace
from typing import Any

import gymnasium as gym
import mujoco
import mujoco.batch
import numpy as np

from halfcar_mj import road as roads
from halfcar_mj.controllers.base import obs_layout
from halfcar_mj.engine import cache, kernel
from halfcar_mj.engine.checks import DIVERGENCE_WARNINGS
from halfcar_mj.engine.plan import observation_map, road_arrays
from halfcar_mj.envs.config import EnvConfig, n_outputs, obs_size
from halfcar_mj.envs.reward import TERMS, charge_termination, reward_terms, weights
from halfcar_mj.errors import SimulationError
from halfcar_mj.model import ModelOptions, RoadSampler, Vehicle, build_model
from halfcar_mj.vehicles import layout

__all__ = ["Episode", "Fleet", "check_data", "spaces"]


@dataclass
class Episode:
    """One sub-environment's episode: its car, road plan and bookkeeping.

    Parameters
    ----------
    car : Vehicle
        The car, on the episode's model.
    mocap_vals : numpy.ndarray, shape (n + 1, ncol)
        Road writes per physics step, m.
    qfrc_vals : numpy.ndarray, shape (n + 1, nv)
        Tire-damping force per physics step, N.
    preview : numpy.ndarray, shape (episode_steps + 1, n_c * preview_points)
        Road heights ahead of the corners per control step, m.
    obs_map : numpy.ndarray, shape (ObsLayout.size, ns)
        State row to the controllers' observation.
    k_tire : numpy.ndarray, shape (n_c,)
        Tire stiffness per corner, N/m.
    static_load : numpy.ndarray, shape (n_c,)
        Static tire load per corner, N.
    speed : float
        Forward speed, m/s.
    road_class : str
        ISO 8608 class of the road.
    event : str
        Road event added ("" for none).
    params : vehicle parameters
        The episode's (possibly randomised) parameters.
    road : RoadProfile
        The episode's road.
    """

    car: Vehicle
    mocap_vals: np.ndarray
    qfrc_vals: np.ndarray
    preview: np.ndarray
    obs_map: np.ndarray
    k_tire: np.ndarray
    static_load: np.ndarray
    speed: float
    road_class: str
    event: str
    params: Any
    road: Any


class Fleet:
    """N cars on one mujoco.batch.Batch, each running its own episode.

    Parameters
    ----------
    cfg : EnvConfig
        The environment's options.
    n : int
        Number of cars.
    threads : int
        Threads of the Batch.
    render : bool
        Compile every episode's model with its display textures (to render it).
    """

    def __init__(self, cfg: EnvConfig, n: int, threads: int, render: bool) -> None:
        self.cfg, self.n, self.render_models = cfg, n, render
        self.episodes: list[Episode | None] = [None] * n
        self.k = np.zeros(n, dtype=np.int64)  # physics step index within the episode
        self.steps = np.zeros(n, dtype=np.int64)  # control steps done
        base = self._model(cfg.params, None)
        self.model = base
        self.models = [base] * n
        # Cars with nonlinear suspension elements step one by one on their own MjData
        # (kernel.FleetStepper): mujoco.batch has no mj_step1/mj_step2 split.
        self.elements = cfg.suspension is not None
        self.stepper = kernel.FleetStepper(base, n, threads, self.elements)
        self.batch = self.stepper.batch
        self.state = self.stepper.state
        self.sensordata = self.stepper.sensordata
        self.sel = self.stepper.sel
        car = Vehicle(base, cfg.params, cfg.suspension)
        self.base_car = car
        # The car each slot's episode copies on the shared model: one MjData for all
        # when the Batch steps them, one each when they step on their own data.
        self.slot_cars = [car] + [Vehicle(base, cfg.params, cfg.suspension) if self.elements
                                  else car for _ in range(n - 1)]
        lay = car.layout
        ol = obs_layout(cfg.params)
        self.lay, self.ol = lay, ol
        # Without parameter randomisation or rendering every episode runs on the
        # base model: the road enters only through the mocap rows, so no compile.
        self.shared_model = not cfg.param_scale and not render
        self.acc_adr = self.stepper.acc_adr
        self.frame_skip = cfg.frame_skip
        ang = int(base.sensor_adr[base.sensor("body_angacc").id])
        # body_angacc is (roll, pitch, yaw) about x, y, z
        self.ang_adr = np.array([ang + 1] * lay.has_pitch + [ang] * lay.has_roll, dtype=int)
        self.gravity_z = float(base.opt.gravity[2])
        self.u_max = np.array([base.actuator_ctrlrange[base.actuator(a).id, 1]
                               for a in lay.actuator_names])
        self.u_min = -self.u_max
        self.weights = weights(cfg, self.u_max)
        # first columns of the travels, corner heights and road heights in table1()
        self.columns = np.array([ol.travel.start, ol.corner_z.start, ol.road_z.start],
                                dtype=np.int64)
        n_phys = cfg.episode_steps * cfg.frame_skip + 1
        self.mocap_vals = np.zeros((n, n_phys, self.stepper.mocap_cols.size))
        self.qfrc_vals = np.zeros((n, n_phys, base.nv))
        self.obs_maps = np.zeros((n, ol.size, self.sel.size))
        nc = lay.n_corners
        self.tires = np.ones((n, 2, nc))  # per car and corner: k_t (N/m), static load (N)
        self.k_tire, self.static = self.tires[:, 0], self.tires[:, 1]
        self.preview = np.zeros((n, cfg.episode_steps + 1, nc * cfg.preview_points))
        self.u_last = np.zeros((n, nc))  # forces applied over the last control period, N
        self._outputs_init(cfg, n)
        self.rows = np.arange(n)
        # Tire damping can only appear through the parameters (nominal or scaled).
        self.damped = any(c.tire_damping for c in lay.corners) or any(
            "tire_damping" in name for name, _, _ in cfg.param_scale)

    def _outputs_init(self, cfg: EnvConfig, n: int) -> None:
        """H-infinity's measurement map and the measurement history of the "outputs" group."""
        self.n_out = n_outputs(cfg)
        if not self.n_out:
            return
        # lazy: halfcar_mj.controllers.hinf imports python-control (~1 s), which only
        # the "outputs" group needs (for H-infinity's own measurement map)
        from halfcar_mj.controllers.hinf import vehicle_plant

        _, _, self.meas_C, self.meas_D = vehicle_plant(cfg.params)
        self.y_hist = np.zeros((n, cfg.episode_steps + 1, self.meas_C.shape[0]))
        self.y_seen = np.full(n, -1, dtype=np.int64)  # last control step observed

    def _model(self, params, road) -> mujoco.MjModel:
        opts = ModelOptions(u_max=self.cfg.u_max, timestep=self.cfg.timestep,
                            suspension=self.cfg.suspension)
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
            car = copy.copy(self.slot_cars[i])
            car.road = _ProfileSampler(road)
        else:
            model = self._model(params, road)
            car = Vehicle(model, params, cfg.suspension)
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
        self.episodes[i] = Episode(car, self.mocap_vals[i], self.qfrc_vals[i], self.preview[i],
                                    self.obs_maps[i], self.k_tire[i], self.static[i], speed,
                                    road_class, event, params, road)
        self.k[i] = 0
        self.steps[i] = 0
        self.batch.warning[i] = 0
        if self.elements:
            self.stepper.attach(i, kernel.CarStepper(car, self.mocap_vals[i],
                                                     self.qfrc_vals[i] if self.damped else None))

    def car_stepper(self, i: int) -> kernel.CarStepper:
        """Car i's episode stepped on its own MjData (the single environment's path).

        With nonlinear suspension elements, the one the fleet steps car i with.
        """
        if self.elements:
            return self.stepper.car(i)
        return kernel.CarStepper(self.episode(i).car, self.mocap_vals[i],
                                 self.qfrc_vals[i] if self.damped else None)

    def episode(self, i: int) -> Episode:
        """Car i's episode (raises ``gym.error.ResetNeeded`` before its first start)."""
        ep = self.episodes[i]
        if ep is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        return ep

    def commit(self, ids: np.ndarray) -> None:
        """Give the batch the models of start(ids) (per-car fields), compute their sensors."""
        if not self.shared_model:
            kernel.expand_models(self.batch, self.model, [self.models[i] for i in ids],
                                 [int(i) for i in ids])
        self.batch.forward(ids)

    # ---------------------------------------------------------------- stepping
    def advance(self, action: np.ndarray, ids: np.ndarray | None) -> dict[str, np.ndarray]:
        """Apply forces (n, n_c) N to the cars ids (None: all) for one control period."""
        cfg = self.cfg
        sel = self.rows if ids is None else ids
        u = np.clip(action, -self.u_max, self.u_max)
        self.u_last[sel] = u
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
        terms = np.empty((len(TERMS), len(sel)))
        terminated = np.empty(len(sel), dtype=np.bool_)
        reward_terms(obs, u, comfort, self.columns, self.tires[sel], self.weights, terms,
                     terminated)
        charge_termination(terms[0], terminated, self.cfg.episode_steps - self.steps[sel])
        out: dict[str, np.ndarray] = dict(zip(TERMS, terms))
        out["terminated"] = terminated
        out["truncated"] = self.steps[sel] >= self.cfg.episode_steps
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
        if self.n_out:
            parts.append(self.outputs(sel, x, self.u_last[sel]))
        if cfg.preview_points:
            parts.append(self.preview[sel, self.steps[sel]])
        return np.concatenate(parts, axis=1)

    def outputs(self, sel: np.ndarray, x: np.ndarray, u_prev: np.ndarray) -> np.ndarray:
        """The "outputs" group of cars ``sel``: their last measurements, newest first.

        y_k = Cm x_k + Dm u_(k-1), H-infinity's noise-free measurement (suspension
        travel per corner, m, then body-corner acceleration per corner, m/s^2;
        :func:`halfcar_mj.controllers.hinf.vehicle_plant`), is recorded at the
        car's control step k; the group is [y_k, y_(k-1), ..., y_(k-h+1)]
        (h = ``output_history``), with 0 before the episode's start. Call it at
        every control step of an episode (both environments do, through their
        observation), else the history would have holes: that raises.

        Parameters
        ----------
        sel : numpy.ndarray of int
            The cars.
        x : numpy.ndarray, shape (len(sel), ObsLayout.size)
            Their :meth:`table1` observations.
        u_prev : numpy.ndarray, shape (len(sel), n_c)
            The forces applied over the last control period, N (ignored at step 0:
            no force before the start).

        Returns
        -------
        numpy.ndarray, shape (len(sel), output_history * 2 n_c)

        Raises
        ------
        SimulationError
            If a car was stepped without being observed since its last observation.
        """
        steps = self.steps[sel]
        gap = (steps > 0) & (steps != self.y_seen[sel]) & (steps != self.y_seen[sel] + 1)
        if np.any(gap):
            i = int(np.flatnonzero(gap)[0])
            raise SimulationError(
                f"the outputs group of car {int(sel[i])} has no measurement at control step "
                f"{int(steps[i]) - 1}: observe() must follow every control step")
        u = np.where((steps > 0)[:, None], u_prev, 0.0)
        self.y_hist[sel, steps] = x[:, self.ol.x] @ self.meas_C.T + u @ self.meas_D.T
        self.y_seen[sel] = steps
        back = steps[:, None] - np.arange(self.cfg.output_history)[None, :]
        past = self.y_hist[sel[:, None], np.maximum(back, 0)]
        past[back < 0] = 0.0
        return past.reshape(len(sel), -1)


def check_data(d: mujoco.MjData) -> None:
    """Raise SimulationError if MuJoCo flagged bad values in the single env's data.

    Parameters
    ----------
    d : mujoco.MjData
        The car's data after a control period.
    """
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


def spaces(fleet: Fleet) -> tuple[gym.spaces.Box, gym.spaces.Box]:
    """The observation and action spaces of one car of ``fleet`` (actions in N)."""
    size = obs_size(fleet.cfg)
    obs = gym.spaces.Box(-np.inf, np.inf, shape=(size,), dtype=np.float64)
    act = gym.spaces.Box(-fleet.u_max, fleet.u_max, dtype=np.float64)
    return obs, act


