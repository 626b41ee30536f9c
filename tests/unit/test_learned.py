"""The learned controller: a numpy actor exported from stable-baselines3 (issue 20 item 2)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from halfcar_mj.controllers.learned import LearnedPolicy, policy_dir, shipped_policies
from halfcar_mj.errors import ParameterError
from halfcar_mj.params import VEHICLES, default_params
from halfcar_mj.simulate import simulate
from tests._scripts import load_script


def _fake_policy(path: Path, vehicle: str, n_in: int, n_out: int, seed: int = 0) -> Path:
    rng = np.random.default_rng(seed)
    meta = {"vehicle": vehicle, "layers": 2, "activation": "tanh", "obs_eps": 1e-8,
            "obs_clip": 10.0, "u_max": [3000.0] * n_out, "control_dt": 0.01,
            "algorithm": "test", "seed": seed, "timesteps": 0, "observation": ["state"]}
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


@pytest.mark.parametrize("name", shipped_policies())
def test_shipped_policy_records_its_training(name):
    pol = LearnedPolicy(default_params(name.split("-")[-1]), policy=name)
    meta = pol.metadata
    for key in ("algorithm", "seed", "timesteps", "train_seconds", "reward", "package_version",
                "observation", "u_max", "control_dt"):
        assert key in meta, key
    assert meta["timesteps"] > 0 and meta["vehicle"] in VEHICLES
    assert (policy_dir() / f"{name}.npz").stat().st_size < 200_000


@pytest.mark.slow
def test_numpy_actor_equals_the_torch_actor(tmp_path):
    pytest.importorskip("torch", reason="torch is not installed (optional rl extra)")
    pytest.importorskip("stable_baselines3",
                        reason="stable_baselines3 is not installed (optional rl extra)")
    train = load_script("train")
    done = train.train_export("quarter", timesteps=512, seed=0, path=tmp_path / "p.npz",
                              n_envs=2, net_arch=(16, 16))
    worst = train.check_export(done["model"], done["normaliser"], tmp_path / "p.npz",
                               "quarter", n_obs=200)
    assert worst <= 1e-6
