"""The single environment: one car, stepped on its own MjData."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import mujoco
import numpy as np

from halfcar_mj._checks import integer
from halfcar_mj.engine import kernel
from halfcar_mj.envs.config import KWARGS_DOC, make_config, obs_size
from halfcar_mj.envs.fleet import Fleet, check_data, spaces
from halfcar_mj.envs.render import SideView
from halfcar_mj.envs.reward import TERMS, charge_termination, reward_terms
from halfcar_mj.errors import ParameterError

__all__ = ["ActiveSuspensionEnv"]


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
    after ``episode_length``. A MuJoCo divergence raises SimulationError. The last
    step of a terminated episode is charged its reward once more for every control
    step the episode had left (:func:`halfcar_mj.envs.reward.charge_termination`),
    so ending an episode early never pays.
    {kwargs}
    render_mode : {{"rgb_array", None}}, optional
        "rgb_array": :meth:`render` returns the side-camera view of the current
        state, 640x480, from the episode's model (with its road).
    threads : int, optional
        Threads of the underlying mujoco.batch (default 1).

    ## Version History
    * v0: initial version (halfcar_mj 0.1): quarter, pitch, roll and full car,
      ISO 8608 roads with optional events, state / sensor / preview observations;
      the ``suspension`` option (nonlinear suspension elements, off by default, so
      default episodes are unchanged).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, *, render_mode: str | None = None, threads: int = 1, **kwargs: Any):
        if render_mode not in (None, "rgb_array"):
            raise ParameterError(f"render_mode must be 'rgb_array' or None, got {render_mode!r}")
        self.config = make_config(**kwargs)
        self.render_mode = render_mode
        self._fleet = Fleet(self.config, 1, integer("threads", threads, low=1),
                            render_mode is not None)
        self.observation_space, self.action_space = spaces(self._fleet)
        self._view = SideView(640, 480)
        self._car: kernel.CarStepper | None = None
        self._u = np.zeros((1, self._fleet.u_max.size))
        # The one car's reward terms (rows of reward.TERMS), comfort sum and end flag.
        self._terms = np.zeros((len(TERMS), 1))
        self._comfort = np.zeros(1)
        self._terminated = np.zeros(1, dtype=np.bool_)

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
        # One car steps on its own MjData (the lean path); the fleet keeps the episode.
        self._car = fleet.car_stepper(0)
        self._x = np.zeros((1, fleet.obs_maps.shape[1]))
        self._obs = np.zeros(obs_size(self.config))
        return self._observe(), self._info()

    def _stepper(self) -> kernel.CarStepper:
        if self._car is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        return self._car

    def _observe(self) -> np.ndarray:
        """The observation, as :meth:`Fleet.observe` stacks it, for the one car."""
        fleet, x, car = self._fleet, self._x, self._stepper()
        fleet.obs_maps[0].dot(car.state_row(), x[0])
        cfg, ol, out = fleet.cfg, fleet.ol, self._obs
        col = 0
        if "state" in cfg.observation:
            out[:ol.n_states] = x[0, ol.x]
            col = ol.n_states
        if "sensors" in cfg.observation:
            sd = car.car.data.sensordata
            out[col] = sd[fleet.acc_adr] + fleet.gravity_z
            na = fleet.ang_adr.size
            out[col + 1:col + 1 + na] = sd[fleet.ang_adr]
            col += 1 + na
            out[col:col + ol.n_corners] = x[0, ol.travel_rate]
            col += ol.n_corners
        if fleet.n_out:
            out[col:col + fleet.n_out] = fleet.outputs(np.zeros(1, dtype=np.int64), x, self._u)[0]
            col += fleet.n_out
        if cfg.preview_points:
            out[col:] = fleet.preview[0, fleet.steps[0]]
        return out.copy()

    def _info(self, terms: np.ndarray | None = None) -> dict[str, Any]:
        """The episode's speed, road class and event, and the unweighted terms after a step."""
        ep = self._fleet.episode(0)
        info: dict[str, Any] = {"speed": ep.speed, "road_class": ep.road_class,
                                "event": ep.event}
        if terms is not None:
            info.update({k: float(terms[j, 0]) for j, k in enumerate(TERMS) if j})  # not reward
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
        car = self._stepper()
        fleet, u, terms = self._fleet, self._u, self._terms
        np.minimum(np.maximum(np.asarray(action, dtype=float).reshape(1, -1), fleet.u_min,
                              out=u), fleet.u_max, out=u)  # np.clip's wrapper costs more
        self._comfort[0] = car.advance(u[0], fleet.frame_skip)
        fleet.k[0] += fleet.frame_skip
        fleet.steps[0] += 1
        check_data(car.car.data)
        obs = self._observe()
        reward_terms(self._x, u, self._comfort, fleet.columns, fleet.tires, fleet.weights,
                     terms, self._terminated)
        charge_termination(terms[0], self._terminated, fleet.cfg.episode_steps - fleet.steps[:1])
        return (obs, float(terms[0, 0]), bool(self._terminated[0]),
                bool(fleet.steps[0] >= fleet.cfg.episode_steps), self._info(terms))

    def render(self):
        """The side-camera view of the current state, (480, 640, 3) uint8, or None."""
        if self.render_mode is None:
            return None
        car = self._stepper().car
        row = np.empty(mujoco.mj_stateSize(car.model, kernel.INTEGRATION))
        mujoco.mj_getState(car.model, car.data, row, kernel.INTEGRATION)
        return self._view.frame(self._fleet.models[0], row)

    def close(self):
        """Release the renderer."""
        self._view.close()


ActiveSuspensionEnv.__doc__ = (ActiveSuspensionEnv.__doc__ or "").format(kwargs=KWARGS_DOC)
