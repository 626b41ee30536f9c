"""Smoke test of scripts/train: a few hundred SAC steps (skipped without the rl extra)."""

from __future__ import annotations

import numpy as np
import pytest

from tests._scripts import load_script

pytest.importorskip("gymnasium", reason="gymnasium is in the dev extra")
pytest.importorskip(
    "stable_baselines3",
    reason="stable_baselines3 is not installed (optional extra: pip install -e '.[rl]')")


@pytest.mark.slow
def test_sac_trains_a_few_hundred_steps_and_saves(tmp_path):
    train = load_script("train")
    out = tmp_path / "policy.zip"
    res = train.train("sac", timesteps=300, seed=0, eval_episodes=1, out=out,
                      net_arch=(32, 32), episode_length=0.5)
    assert out.is_file() and out.stat().st_size > 0
    assert np.isfinite(res["policy_return"]) and np.isfinite(res["passive_return"])
    assert res["passive_return"] < 0.0  # the road excites the car: every step costs
