"""The learned controller: a numpy actor exported from stable-baselines3 (issue 20 item 2)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from halfcar_mj.controllers import make
from halfcar_mj.controllers.learned import (
    OBSERVATION_KINDS,
    LearnedPolicy,
    policy_dir,
    shipped_policies,
)
from halfcar_mj.errors import ParameterError, SimulationError
from halfcar_mj.params import VEHICLES, default_params
from halfcar_mj.simulate import simulate
from tests._scripts import load_script

#: The environment options of each observation kind, as scripts/train exports them.
KINDS = {"state": {"observation": ["state"]},
         "preview": {"observation": ["state"], "preview_points": 11, "preview_distance": 2.5},
         "outputs": {"observation": ["outputs"], "output_history": 4}}


def _fake_policy(path: Path, vehicle: str, n_in: int, n_out: int, seed: int = 0,
                 **env) -> Path:
    rng = np.random.default_rng(seed)
    meta = {"vehicle": vehicle, "layers": 2, "activation": "tanh", "obs_eps": 1e-8,
            "obs_clip": 10.0, "u_max": [3000.0] * n_out, "control_dt": 0.01,
            "algorithm": "test", "seed": seed, "timesteps": 0, "observation": ["state"],
            **env}
    np.savez(path, W0=rng.normal(size=(8, n_in)), b0=rng.normal(size=8),
             W1=rng.normal(size=(n_out, 8)) * 0.1, b1=np.zeros(n_out),
             obs_mean=np.zeros(n_in), obs_var=np.full(n_in, 1e-4),
             metadata=np.array(json.dumps(meta)))
    return path


def test_action_is_the_documented_mlp(tmp_path):
    p = default_params("quarter")
    path = _fake_policy(tmp_path / "q.npz", "quarter", 4, 1)
    pol = LearnedPolicy(p, policy=path)
    with np.load(path) as f:
        x = np.array([0.01, -0.02, 0.1, 0.3])
        h = np.clip((x - f["obs_mean"]) / np.sqrt(f["obs_var"] + 1e-8), -10, 10)
        expected = np.clip(f["W1"] @ np.tanh(f["W0"] @ h + f["b0"]) + f["b1"], -1, 1)
    np.testing.assert_allclose(pol.action(x), expected, rtol=0, atol=1e-15)


def test_action_is_held_for_the_policy_period(tmp_path):
    p = default_params("quarter")
    pol = LearnedPolicy(p, policy=_fake_policy(tmp_path / "q.npz", "quarter", 4, 1))
    r = simulate(pol, "quarter-bump", params=p, duration=0.5)
    u = r.u_cmd[:, 0]
    assert np.all(u[:10] == u[0]) and np.any(u != u[0])  # 10 physics steps per 0.01 s
    changes = np.flatnonzero(np.diff(u) != 0) + 1
    assert np.all(changes % 10 == 0)


def test_refusals_are_one_line(tmp_path):
    path = _fake_policy(tmp_path / "q.npz", "quarter", 4, 1)
    with pytest.raises(ParameterError, match="trained on the quarter car, not the pitch car"):
        LearnedPolicy(default_params("pitch"), policy=path)
    with pytest.raises(ParameterError, match="does not exist"):
        LearnedPolicy(default_params("quarter"), policy=tmp_path / "missing.npz")
    bad = tmp_path / "bad.npz"
    np.savez(bad, x=np.zeros(2))
    with pytest.raises(ParameterError, match="not an exported actor"):
        LearnedPolicy(default_params("quarter"), policy=bad)
    with pytest.raises(ParameterError, match="policy"):
        LearnedPolicy(default_params("quarter"), policy="no-such-policy")


def _vehicle(name: str) -> str:
    """The vehicle of a shipped policy (``ppo-<vehicle>[-<kind>]``)."""
    return name.split("-")[1]


@pytest.mark.parametrize("name", shipped_policies())
def test_shipped_policy_records_its_training(name):
    pol = LearnedPolicy(default_params(_vehicle(name)), policy=name)
    meta = pol.metadata
    for key in ("algorithm", "seed", "timesteps", "train_seconds", "reward", "package_version",
                "observation", "u_max", "control_dt"):
        assert key in meta, key
    assert meta["timesteps"] > 0 and meta["vehicle"] in VEHICLES
    assert (policy_dir() / f"{name}.npz").stat().st_size < 200_000
    kind = name.split("-")[2] if name.count("-") == 2 else "state"
    assert pol.kind == kind and meta.get("observation_kind", "state") == kind


def test_default_policy_of_each_vehicle_observes_the_state():
    for v in LearnedPolicy.vehicles:
        assert LearnedPolicy(default_params(v)).kind == "state"


@pytest.mark.parametrize("kind", sorted(set(KINDS) - {"state"}))
def test_shipped_matched_pitch_policies_run_through_make(kind):
    name = f"ppo-pitch-{kind}"
    if name not in shipped_policies():
        pytest.fail(f"{name} is not shipped")
    ctrl = make("learned", default_params("pitch"), policy=name)
    assert ctrl.kind == kind and ctrl.settings()["observation_kind"] == kind
    r = simulate(ctrl, "iso-c", duration=1.0)
    assert np.isfinite(r.u).all() and np.abs(r.u).max() > 10.0


def _episode_context(env, dt: float = 0.001):
    """The RunContext of the env's current episode, as the simulation loop builds it."""
    from halfcar_mj.controllers.base import RunContext

    ep, cfg = env._fleet.episode(0), env.config
    n = cfg.episode_steps * cfg.frame_skip + 1
    return RunContext(dt, cfg.control_dt, ep.speed, cfg.s_start, ep.road, ep.car.axle_x.copy(),
                      ep.car.tracks, np.zeros((n, 2)), np.zeros((n, 2)))


@pytest.mark.parametrize(("kind", "n_in", "tol"), [("state", 8, 0.0), ("preview", 30, 1e-12),
                                                   ("outputs", 16, 1e-9)])
def test_observation_built_in_the_loop_equals_the_env(tmp_path, kind, n_in, tol):
    """The policy in the loop (prepare, reset, one call per control step) sees the env's obs."""
    from halfcar_mj.envs import ActiveSuspensionEnv

    pol = LearnedPolicy(policy=_fake_policy(tmp_path / "p.npz", "pitch", n_in, 2, **KINDS[kind]))
    env_kw = {k: tuple(v) if isinstance(v, list) else v for k, v in KINDS[kind].items()}
    env = ActiveSuspensionEnv(vehicle="pitch", episode_length=1.0, travel_limit=1.0, **env_kw)
    obs, _ = env.reset(seed=7)
    pol.prepare(_episode_context(env, dt=0.01))  # the loop's period is the policy's
    pol.reset()
    seen = []
    pol.observe = lambda o, f=pol.observe: seen.append(f(o)) or seen[-1]  # record them
    worst = 0.0
    for _ in range(100):
        u = pol(env._x[0])  # the loop's observation: controllers.base layout
        worst = max(worst, float(np.max(np.abs(seen[-1] - obs))))
        obs, _, terminated, _, _ = env.step(u)
        assert not terminated
    assert worst <= tol
    assert np.ptp(np.array(seen)[:, -1]) > 1e-4  # the observation did change


def test_preview_in_a_simulate_run_is_the_env_preview_of_the_same_road(tmp_path):
    """simulate's RunContext gives the policy the env's preview rows (same road, speed)."""
    from halfcar_mj import road as roads
    from halfcar_mj.envs import ActiveSuspensionEnv

    pol = LearnedPolicy(policy=_fake_policy(tmp_path / "p.npz", "pitch", 30, 2,
                                            **KINDS["preview"]))
    seen = []
    pol.observe = lambda o, f=pol.observe: seen.append(f(o)) or seen[-1]
    road = roads.iso8608("C", seed=3, length=150.0)
    simulate(pol, "iso-c", road=road, speed=17.0, duration=2.0)  # s_start 5 m, as the env's
    env = ActiveSuspensionEnv(vehicle="pitch", episode_length=2.0, observation=("state",),
                              preview_points=11, preview_distance=2.5)
    fleet = env._fleet
    fleet.sample = lambda rng: (env.config.params, road, 17.0, "C", "")
    env.reset(seed=0)
    got = np.array(seen)[:, 8:]
    assert got.shape == (200, 22) and np.ptp(got) > 0.01
    np.testing.assert_allclose(got, fleet.preview[0][:200], rtol=0, atol=1e-12)


def test_unbuildable_observations_are_refused_in_one_line(tmp_path):
    def load(n_in, **env):
        return LearnedPolicy(policy=_fake_policy(tmp_path / "p.npz", "pitch", n_in, 2, **env))

    with pytest.raises(ParameterError, match=r"observes \['state', 'sensors'\]; LearnedPolicy "
                                             r"builds only \['state', 'preview', 'outputs'\]"):
        load(12, observation=["state", "sensors"])
    with pytest.raises(ParameterError, match="observes \\['outputs'\\] with road preview"):
        load(38, observation=["outputs"], preview_points=11, output_history=4)
    with pytest.raises(ParameterError, match="records observation_kind 'state' but observes"):
        load(30, observation_kind="state", **KINDS["preview"])
    with pytest.raises(ParameterError, match="takes 8 inputs .* 'preview' observation of the "
                                             "pitch car has 30 values"):
        load(8, **KINDS["preview"])
    with pytest.raises(ParameterError, match="output_history = None; expected an int >= 1"):
        load(16, observation=["outputs"])
    assert set(OBSERVATION_KINDS) == set(KINDS)
    for msg in ("must be a road", "prepare"):
        assert "\n" not in msg


def test_preview_policy_needs_the_run_road(tmp_path):
    from halfcar_mj.envs import ActiveSuspensionEnv

    pol = LearnedPolicy(policy=_fake_policy(tmp_path / "p.npz", "pitch", 30, 2,
                                            **KINDS["preview"]))
    with pytest.raises(SimulationError, match="must call prepare\\(ctx\\) before the run"):
        pol(np.zeros(20))
    env = ActiveSuspensionEnv(vehicle="pitch", episode_length=0.1)
    env.reset(seed=0)
    ctx = _episode_context(env)  # 101 physics steps, 10 per decision: 11 decisions (+1)
    with pytest.raises(ParameterError, match="ctx.road_profile must be a road with height"):
        pol.prepare(type(ctx)(**{**ctx.__dict__, "road_profile": None}))
    pol.prepare(ctx)
    pol.reset()
    for _ in range(12):  # the loop's period is the policy's: one decision per call
        pol(np.zeros(20))
    with pytest.raises(SimulationError, match="preview decision 12 is past the prepared run"):
        pol(np.zeros(20))


@pytest.mark.slow
@pytest.mark.parametrize(("vehicle", "kind"), [("quarter", "state"), ("pitch", "preview"),
                                               ("pitch", "outputs")])
def test_numpy_actor_equals_the_torch_actor(tmp_path, vehicle, kind):
    pytest.importorskip("torch", reason="torch is not installed (optional rl extra)")
    pytest.importorskip("stable_baselines3",
                        reason="stable_baselines3 is not installed (optional rl extra)")
    train = load_script("train")
    done = train.train_export(vehicle, timesteps=512, seed=0, path=tmp_path / "p.npz",
                              n_envs=2, net_arch=(16, 16), observation=kind)
    assert LearnedPolicy(default_params(vehicle), policy=tmp_path / "p.npz").kind == kind
    worst = train.check_export(done["model"], done["normaliser"], tmp_path / "p.npz",
                               vehicle, n_obs=200, observation=kind)
    assert worst <= 1e-6


def test_matched_script_rows_and_table():
    """scripts/matched: every pair of the issue, the table's mean +- spread, bad --roads."""
    matched = load_script("matched")
    rows = {(sees, kind) for _, sees, name, _, kind in matched.ROWS if name == "learned"}
    assert rows == {("full state", "state"), ("state + road preview", "preview"),
                    ("outputs only", "outputs")}
    result = {"rows": {"lqr": {"observes": "full state", "awk": [0.5, 0.7],
                               "travel": [0.010, 0.012], "tire_load": [0.09, 0.11]}}}
    line = matched.table(result).splitlines()[-1]
    assert line == "| lqr | full state | 0.6 ± 0.14 | 11 ± 1.4 | 10 ± 1.4 |"
    assert matched.main(["--roads", "0"]) == 2
