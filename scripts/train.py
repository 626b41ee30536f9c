"""Learn an active-suspension policy with stable-baselines3 on halfcar_mj/ActiveSuspension-v0.

The quarter car by default (``--vehicle`` picks another). The policy acts in [-1, 1]
(RescaleAction to the actuators' force range); it is compared with the passive
car (zero force) on the same seeded evaluation episodes.

Usage: scripts/train [--algo sac|ppo] [--vehicle quarter|pitch|roll|full] [--timesteps N]
                     [--seed S] [--out model.zip]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

import halfcar_mj  # noqa: F401  (GL backend before mujoco)


def make_env(seed: int | None = None, **kwargs):
    """The training environment: ActiveSuspensionEnv with actions rescaled to [-1, 1]."""
    import gymnasium as gym

    from halfcar_mj.envs import ENV_ID

    env = gym.make(ENV_ID, **kwargs)
    env = gym.wrappers.RescaleAction(env, -1.0, 1.0)
    env.reset(seed=seed)
    return env


def evaluate(policy, episodes: int, seed: int, **kwargs) -> float:
    """Mean episode return of policy(obs) -> action in [-1, 1] over seeded episodes."""
    env = make_env(**kwargs)
    total = 0.0
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        done = False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(policy(obs))
            total += reward
            done = terminated or truncated
    return total / episodes


def train(algo: str = "sac", timesteps: int = 20000, seed: int = 0, eval_episodes: int = 5,
          out: Path | None = None, net_arch: tuple[int, ...] = (256, 256),
          **env_kwargs) -> dict:
    """Train, evaluate against passive, optionally save; return the numbers."""
    import stable_baselines3 as sb3
    import torch

    torch.set_num_threads(1)  # small networks: threads only contend on a shared box

    env = make_env(seed=seed, **env_kwargs)
    cls = {"sac": sb3.SAC, "ppo": sb3.PPO}[algo]
    options = {"learning_starts": min(1000, timesteps // 2)} if algo == "sac" else {
        "n_steps": max(64, min(2048, timesteps // 2)), "batch_size": 64}
    model = cls("MlpPolicy", env, seed=seed, verbose=0,
                policy_kwargs={"net_arch": list(net_arch)}, **options)
    t0 = time.perf_counter()
    model.learn(total_timesteps=timesteps)
    elapsed = time.perf_counter() - t0
    act = lambda obs: model.predict(obs, deterministic=True)[0]  # noqa: E731
    zero = env.action_space.shape
    passive = lambda obs: np.zeros(zero)  # noqa: E731  (0 in [-1, 1] is 0 N)
    result = {
        "algo": algo, "timesteps": timesteps, "seed": seed, "train_s": elapsed,
        "eval_episodes": eval_episodes,
        "policy_return": evaluate(act, eval_episodes, 10_000 + seed, **env_kwargs),
        "passive_return": evaluate(passive, eval_episodes, 10_000 + seed, **env_kwargs),
    }
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        model.save(str(out))
        result["model"] = str(out)
    return result


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--algo", choices=("sac", "ppo"), default="sac")
    ap.add_argument("--timesteps", type=int, default=20000)
    ap.add_argument("--vehicle", choices=("quarter", "pitch", "roll", "full"),
                    default="quarter")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--eval-episodes", type=int, default=5)
    ap.add_argument("--episode-length", type=float, default=5.0, help="s")
    ap.add_argument("--out", type=Path, default=None, help="save the policy (.zip)")
    args = ap.parse_args(argv)
    if args.timesteps < 1 or args.eval_episodes < 1:
        print("train: --timesteps and --eval-episodes must be >= 1", file=sys.stderr)
        return 2
    result = train(args.algo, args.timesteps, args.seed, args.eval_episodes, args.out,
                   episode_length=args.episode_length, vehicle=args.vehicle)
    print(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
