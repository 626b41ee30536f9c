"""The Gymnasium environments: check_env, seeding, episode end, vector env = single envs."""

from __future__ import annotations

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium", reason="gymnasium is in the dev extra")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from halfcar_mj.envs import ENV_ID, ActiveSuspensionEnv, ActiveSuspensionVectorEnv  # noqa: E402
from halfcar_mj.errors import ParameterError  # noqa: E402
from halfcar_mj.model import ModelOptions  # noqa: E402
from halfcar_mj.params import VEHICLES, VehicleParams  # noqa: E402

# Physical-unit spaces are the design (as in Gymnasium's MuJoCo envs); the checker
# only recommends normalised ones.
_CHECKER_ADVICE = [
    "ignore:.*symmetric and normalized space:UserWarning",
    "ignore:.*Box observation space m.* value is .*infinity:UserWarning",
]


@pytest.mark.filterwarnings(*_CHECKER_ADVICE)
def test_check_env_passes_with_every_observation_group():
    env = gym.make(ENV_ID, observation=("state", "sensors"), preview_points=4,
                   events=("bump", "pothole"), param_scale={"sprung_mass": (0.8, 1.2)},
                   episode_length=0.5)
    check_env(env.unwrapped, skip_render_check=True)


_VEHICLES = VEHICLES


@pytest.mark.filterwarnings(*_CHECKER_ADVICE)
@pytest.mark.parametrize("vehicle", _VEHICLES)
def test_check_env_passes_for_every_vehicle(vehicle):
    from halfcar_mj.params import params_class
    from halfcar_mj.vehicles import layout

    env = ActiveSuspensionEnv(vehicle=vehicle, observation=("state", "sensors"),
                              preview_points=2, episode_length=0.3)
    check_env(env, skip_render_check=True)
    lay = layout(params_class(vehicle)())
    assert env.action_space.shape == (lay.n_corners,)
    n_sensors = 1 + lay.has_pitch + lay.has_roll + lay.n_corners
    assert env.observation_space.shape == (lay.n_states + n_sensors + 2 * lay.n_corners,)


@pytest.mark.slow
def test_rgb_array_render_of_the_current_state():
    env = gym.make(ENV_ID, render_mode="rgb_array", episode_length=0.5)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (480, 640, 3) and frame.dtype == np.uint8 and frame.std() > 1.0
    env.close()


def _rollout(env, seed, steps=30):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    rng = np.random.default_rng(0)
    for _ in range(steps):
        obs, r, te, tr, info = env.step(rng.uniform(-1000, 1000, 2))
        out.append(np.append(obs, r))
    return np.concatenate(out), info


def test_reset_seed_is_reproducible_and_seeds_differ():
    env = ActiveSuspensionEnv(param_scale={"sprung_mass": (0.7, 1.3)}, events=("step",))
    a, info_a = _rollout(env, 7)
    b, info_b = _rollout(env, 7)
    c, _ = _rollout(env, 8)
    np.testing.assert_array_equal(a, b)
    assert info_a == info_b
    assert not np.array_equal(a, c)


def test_truncation_at_episode_end_and_info_terms():
    env = ActiveSuspensionEnv(episode_length=0.05, control_dt=0.01, road_classes=("A",))
    env.reset(seed=0)
    for k in range(5):
        _, reward, terminated, truncated, info = env.step(np.zeros(2))
        assert not terminated
        assert truncated == (k == 4)
    assert set(info) >= {"comfort", "travel", "tire_load", "force", "speed", "road_class"}
    assert info["force"] == 0.0 and info["comfort"] > 0.0
    assert reward == pytest.approx(-(info["comfort"] + info["travel"] + info["tire_load"]))


def test_travel_limit_violation_terminates():
    env = ActiveSuspensionEnv(travel_limit=0.01, road_classes=("A",), speed_range=(10, 10))
    env.reset(seed=0)
    for _ in range(50):  # full force pushes the body up past 1 cm of travel
        _, _, terminated, truncated, _ = env.step(np.array([3000.0, 3000.0]))
        if terminated:
            break
    assert terminated and not truncated


def _assert_vector_equals_singles(venv, singles) -> None:
    """Step 3 cars 13 times (one autoreset each): every observation, reward and flag equal."""
    obs, _ = venv.reset(seed=10)
    ref = [e.reset(seed=10 + i)[0] for i, e in enumerate(singles)]
    np.testing.assert_array_equal(obs, np.stack(ref))
    rng = np.random.default_rng(1)
    done = np.zeros(3, dtype=bool)
    for _ in range(13):  # 10 steps end the episode; step 11 autoresets
        act = rng.uniform(-2000, 2000, (3,) + venv.single_action_space.shape)
        obs, rew, term, trunc, _ = venv.step(act)
        for i, e in enumerate(singles):
            if done[i]:
                o, r = e.reset()[0], 0.0
                assert not term[i] and not trunc[i]
            else:
                o, r, te, tr, _ = e.step(act[i])
                assert (te, tr) == (term[i], trunc[i])
            np.testing.assert_array_equal(obs[i], o)
            assert rew[i] == r
        done = term | trunc


@pytest.mark.parametrize(("vehicle", "param_scale"), [
    ("pitch", None), ("pitch", {"front_spring_stiffness": (0.5, 1.5)}), ("quarter", None),
    ("full", {"front_spring_stiffness": (0.5, 1.5)})])
def test_vector_env_equals_single_envs_with_next_step_autoreset(vehicle, param_scale):
    kw = dict(episode_length=0.1, observation=("state", "sensors"), preview_points=2,
              param_scale=param_scale, vehicle=vehicle)
    venv = gym.make_vec(ENV_ID, num_envs=3, vectorization_mode="vector_entry_point", **kw)
    assert isinstance(venv, ActiveSuspensionVectorEnv)
    singles = [ActiveSuspensionEnv(**kw) for _ in range(3)]
    _assert_vector_equals_singles(venv, singles)
    assert venv.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"road_classes": ("Z",)}, "road_classes"),
        ({"control_dt": 0.0015}, r"control_dt \(0.0015\) must be an integer multiple"),
        ({"param_scale": {"mass": (1, 2)}}, "param_scale: unknown parameter 'mass'"),
        ({"observation": ("camera",)}, "observation"),
        ({"speed_range": (20.0, 10.0)}, "speed_range"),
        ({"vehicle": "bus"}, "vehicle"),
        ({"vehicle": "quarter", "params": VehicleParams()}, "params are a pitch car but vehicle"),
    ],
)
def test_bad_options_are_one_line_errors(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        ActiveSuspensionEnv(**kwargs)


def test_every_parameter_is_documented():
    from tests.unit.test_docs import _undocumented

    for module in ("config", "fleet", "reward", "render", "single", "vector", "suspension"):
        assert _undocumented(f"halfcar_mj.envs.{module}") == [], module
    assert _undocumented("halfcar_mj.envs") == []


@pytest.mark.parametrize("scenario", ["quarter-bump", "seed", "seed-roll", "full-bump"])
def test_zero_force_episode_follows_simulate_passive(scenario):
    """The env's physics is simulate's: same road, speed and car, zero force = passive."""
    import dataclasses

    from halfcar_mj import load_scenario, simulate
    from halfcar_mj.vehicles import layout

    nominal = load_scenario(scenario).vehicle
    lay = layout(nominal)
    first = dataclasses.fields(nominal)[0].name
    # param_scale (1, 1) takes the compiled-model path, whose road is the heightfield's.
    env = ActiveSuspensionEnv(params=nominal, param_scale={first: (1.0, 1.0)},
                              episode_length=0.5, road_classes=("C",), events=("bump",),
                              event_probability=1.0)
    obs = [env.reset(seed=3)[0]]
    for _ in range(49):
        obs.append(env.step(np.zeros(lay.n_corners))[0])
    ep = env._fleet.episodes[0]
    ref = simulate("passive", scenario, params=ep.params, road=ep.road, speed=ep.speed,
                   duration=0.5, x0=np.zeros(lay.n_states), model_options=ModelOptions())
    np.testing.assert_allclose(np.array(obs), ref.x[::10], rtol=0, atol=1e-12)
    assert np.max(np.abs(ref.x[:, 0])) > 1e-3  # the road did excite the car


@pytest.mark.parametrize("vector", [False, True])
def test_early_termination_is_charged_the_steps_it_skips(vector):
    """Ending an episode by exceeding the travel limit costs its last step once more per
    control step left, so an agent cannot gain by terminating (negative rewards)."""
    kw = dict(vehicle="quarter", travel_limit=1e-4, episode_length=1.0, w_comfort=1.0,
              w_travel=1.0, w_tire_load=1.0, w_force=0.1)
    env = ActiveSuspensionVectorEnv(num_envs=1, **kw) if vector else ActiveSuspensionEnv(**kw)
    env.reset(seed=0)
    action = np.full((1, 1), 3000.0) if vector else np.array([3000.0])
    steps, terminated, info = 0, False, {}
    while not terminated:
        obs, reward, term, trunc, info = env.step(action)
        steps += 1
        terminated = bool(np.asarray(term).ravel()[0])
        assert not np.asarray(trunc).ravel()[0]
    reward = float(np.asarray(reward).ravel()[0])
    terms = {k: float(np.asarray(info[k]).ravel()[0]) for k in
             ("comfort", "travel", "tire_load", "force")}
    base = -(terms["comfort"] + terms["travel"] + terms["tire_load"] + 0.1 * terms["force"])
    remaining = int(round(1.0 / 0.01)) - steps
    assert remaining > 0 and terms["travel"] > 1.0
    assert reward == pytest.approx(base * (1 + remaining), rel=1e-12)


# ------------------------------------------------------ nonlinear suspension elements
def _elements():
    from halfcar_mj.suspension import Curve, Stop, Suspension

    return Suspension(  # every branch acts on a class-C road with a bump
        damper=Curve(rebound=((0.05, 150.0), (0.3, 500.0)), bump=((0.05, 80.0), (0.3, 250.0))),
        spring=Curve(rebound=((0.004, 120.0), (0.02, 900.0))),
        bump_stop=Stop(0.008, 6e4, 300.0), rebound_stop=Stop(0.006, 6e4, 300.0))


class _Replay:
    """A Python controller that replays the env's actions (simulate then takes its Python
    loop, Vehicle.add_element_forces between mj_step1 and mj_step2)."""

    name = "replay"

    def __init__(self, actions) -> None:
        self.actions, self.j = actions, 0

    def __call__(self, obs):
        u = self.actions[self.j]
        self.j += 1
        return u

    def reset(self) -> None:
        self.j = 0


@pytest.mark.parametrize("scenario", ["quarter-bump", "seed", "seed-roll", "full-bump"])
def test_episode_with_elements_follows_simulate_with_the_same_actions(scenario):
    """The env applies the elements (its compiled loop) as simulate's Python loop does."""
    import dataclasses

    from halfcar_mj import load_scenario, simulate
    from halfcar_mj.vehicles import layout

    nominal = load_scenario(scenario).vehicle
    lay = layout(nominal)
    # param_scale (1, 1) takes the compiled-model path, whose road is the heightfield's.
    scale = {dataclasses.fields(nominal)[0].name: (1.0, 1.0)}
    kw = dict(params=nominal, param_scale=scale, episode_length=0.5, road_classes=("C",),
              events=("bump",), event_probability=1.0)
    env = ActiveSuspensionEnv(suspension=_elements(), **kw)
    actions = np.random.default_rng(2).uniform(-800.0, 800.0, (60, lay.n_corners))
    obs = [env.reset(seed=3)[0]]
    for a in actions[:49]:
        obs.append(env.step(a)[0])
    ep = env._fleet.episodes[0]
    assert ep.car.elements is not None and env._car is env._fleet.car_stepper(0)
    run = dict(params=ep.params, road=ep.road, speed=ep.speed, duration=0.5, control_dt=0.01,
               x0=np.zeros(lay.n_states))
    ref = simulate(_Replay(actions), scenario, **run,
                   model_options=ModelOptions(suspension=_elements()))
    got = np.array(obs)
    assert got.shape == ref.x[::10].shape
    scale_x = np.abs(ref.x).max(axis=0)
    np.testing.assert_allclose(got, ref.x[::10], rtol=0, atol=1e-12 * scale_x.max())
    lin = simulate(_Replay(actions), scenario, **run, model_options=ModelOptions())
    assert np.abs(lin.x - ref.x).max() > 1e-3 * scale_x.max()  # the elements acted
    lin_env = ActiveSuspensionEnv(**kw)
    lin_obs = [lin_env.reset(seed=3)[0]] + [lin_env.step(a)[0] for a in actions[:49]]
    assert np.abs(np.array(lin_obs) - got).max() > 1e-3 * scale_x.max()


@pytest.mark.parametrize(("vehicle", "param_scale"), [
    ("pitch", None), ("full", {"front_spring_stiffness": (0.5, 1.5)})])
def test_vector_env_with_elements_equals_single_envs(vehicle, param_scale):
    kw = dict(episode_length=0.1, observation=("state", "sensors"), param_scale=param_scale,
              vehicle=vehicle, suspension=_elements(), road_classes=("D",))
    venv = ActiveSuspensionVectorEnv(num_envs=3, **kw)
    singles = [ActiveSuspensionEnv(**kw) for _ in range(3)]
    _assert_vector_equals_singles(venv, singles)


def test_suspension_option_is_checked_in_one_line():
    with pytest.raises(ParameterError, match="one Suspension or 4") as exc:
        ActiveSuspensionEnv(vehicle="full", suspension=(_elements(),) * 2)
    assert "\n" not in str(exc.value)
    with pytest.raises(ParameterError, match="must be a Suspension"):
        ActiveSuspensionEnv(vehicle="quarter", suspension=("stiff",))


@pytest.mark.parametrize("vehicle", ["pitch", "quarter"])
def test_outputs_group_is_hinf_measurement_history(vehicle):
    """"outputs" = [y_k, ..., y_(k-h+1)], y = Cm x + Dm u_prev (HInf's map), 0 before the start."""
    from halfcar_mj.controllers.hinf import vehicle_plant
    from halfcar_mj.params import params_class

    _, n_c, Cm, Dm = vehicle_plant(params_class(vehicle)())
    env = ActiveSuspensionEnv(vehicle=vehicle, observation=("state", "outputs"),
                              output_history=3, episode_length=0.2)
    obs, _ = env.reset(seed=4)
    n = Cm.shape[1]
    assert env.observation_space.shape == (n + 3 * 2 * n_c,)
    rng = np.random.default_rng(2)
    ys, u_prev = [], np.zeros(n_c)
    for _ in range(12):
        x = obs[:n]
        ys.insert(0, Cm @ x + Dm @ u_prev)
        expected = np.concatenate((ys + [np.zeros(2 * n_c)] * 3)[:3])
        np.testing.assert_allclose(obs[n:], expected, rtol=0, atol=1e-12)
        u_prev = rng.uniform(-4000, 4000, n_c)  # beyond u_max: the applied force is clipped
        obs, *_ = env.step(u_prev)
        u_prev = np.clip(u_prev, -3000.0, 3000.0)
    assert np.abs(obs[n + n_c:n + 2 * n_c]).max() > 0.1  # the forces did move the body


def test_outputs_group_of_the_vector_env_equals_the_single_env_and_needs_every_step():
    from halfcar_mj.errors import SimulationError

    kw = dict(observation=("outputs",), episode_length=0.1, output_history=2)
    venv = ActiveSuspensionVectorEnv(2, **kw)
    singles = [ActiveSuspensionEnv(**kw) for _ in range(2)]
    obs, _ = venv.reset(seed=5)
    ref = np.stack([e.reset(seed=5 + i)[0] for i, e in enumerate(singles)])
    np.testing.assert_array_equal(obs, ref)
    rng = np.random.default_rng(0)
    for _ in range(14):  # past the end of the episode (10 steps): autoreset zeroes the history
        act = rng.uniform(-3000, 3000, (2, 2))
        obs, _, term, trunc, _ = venv.step(act)
        for i, e in enumerate(singles):
            o = e.step(act[i])[0] if e._fleet.steps[0] < 10 else e.reset()[0]
            # y = C x on one row or on the batch: the products may round differently
            np.testing.assert_allclose(obs[i], o, rtol=0, atol=1e-12)
    fleet = venv._fleet
    fleet.advance(np.zeros((2, 2)), None)
    fleet.advance(np.zeros((2, 2)), None)  # stepped twice without an observation
    with pytest.raises(SimulationError, match="observe\\(\\) must follow every control step"):
        fleet.observe(fleet.rows)


@pytest.mark.filterwarnings(*_CHECKER_ADVICE)
def test_check_env_passes_with_the_outputs_group_and_rejects_a_bad_history():
    check_env(ActiveSuspensionEnv(observation=("outputs",), episode_length=0.3),
              skip_render_check=True)
    with pytest.raises(ParameterError, match="output_history"):
        ActiveSuspensionEnv(observation=("outputs",), output_history=0)
