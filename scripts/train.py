"""Learn an active-suspension policy with stable-baselines3 on halfcar_mj/ActiveSuspension-v0.

The quarter car by default (``--vehicle`` picks another). The policy acts in [-1, 1]
(RescaleAction to the actuators' force range); it is compared with the passive
car (zero force) on the same seeded evaluation episodes.

Usage: scripts/train [--algo sac|ppo] [--vehicle quarter|pitch|roll|full] [--timesteps N]
                     [--seed S] [--out model.zip] [--export policy.npz] [--envs N]
                     [--observation state|preview|outputs]

``--export`` (PPO only) trains with normalised observations (VecNormalize) and writes
the actor for ``make("learned")`` (halfcar_mj.controllers.learned): the weights, the
frozen observation statistics, and the training record (seed, budget, wall time,
reward, environment, package version). It then checks the numpy actor against the
torch one on recorded observations (1e-6) and scores the policy and the passive
car with ``simulate`` on held-out ISO 8608 class C roads.

``--observation`` (with ``--export``) picks what the policy sees (:data:`OBSERVATIONS`):
``state`` (the state vector, matched by LQR), ``preview`` (the state and the road
ahead of each wheel, matched by preview LQR) or ``outputs`` (H-infinity's
measurements only, the last four of them, matched by H-infinity).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

import halfcar_mj  # noqa: F401  (GL backend before mujoco)
from halfcar_mj.params import default_params
from halfcar_mj.vehicles import layout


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


#: Environment of an exported policy: the ISO-road task, states observed.
EXPORT_ENV = {"road_classes": ("A", "B", "C"), "speed_range": (10.0, 25.0),
              "episode_length": 5.0, "observation": ("state",)}
#: Road preview of the "preview" policies: 11 heights 0..2.5 m ahead of each wheel
#: (0.25 m apart). 2.5 m is the pitch car's wheelbase: with it the policy sees the road
#: from the rear wheel to 2.5 m ahead of the front one, as PreviewLQR(lookahead=2.5) does.
PREVIEW = {"preview_points": 11, "preview_distance": 2.5}
#: What each kind of exported policy observes (environment options over EXPORT_ENV).
OBSERVATIONS: dict[str, dict] = {
    "state": {"observation": ("state",)},
    "preview": {"observation": ("state",), **PREVIEW},
    "outputs": {"observation": ("outputs",), "output_history": 4},
}
#: Metadata keys that describe the environment (rewritten with the final record).
ENV_KEYS = ("vehicle", "u_max", "control_dt", "observation", "observation_kind",
            "preview_points", "preview_distance", "output_history", "road_classes",
            "speed_range", "episode_length", "reward")


def export_env(vehicle: str, observation: str = "state") -> dict:
    """The environment options of an exported policy of ``vehicle`` observing ``observation``."""
    return {**EXPORT_ENV, **OBSERVATIONS[observation], "vehicle": vehicle}
#: Held-out evaluation roads: ISO 8608 seeds given explicitly (training draws its roads
#: from the environment's generator, seeded by the training seed).
HELD_OUT_SEEDS = tuple(range(90_000, 90_010))


def train_export(vehicle: str, timesteps: int, seed: int, path: Path, n_envs: int = 4,
                 net_arch: tuple[int, ...] = (64, 64), out: Path | None = None,
                 observation: str = "state") -> dict:
    """Train PPO on the ISO-road env of ``vehicle`` and export the actor to ``path``."""
    import stable_baselines3 as sb3
    import torch
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from halfcar_mj.controllers.learned import export_sb3_policy
    from halfcar_mj.envs.config import make_config

    torch.set_num_threads(1)
    kwargs = export_env(vehicle, observation)
    cfg = make_config(**kwargs)
    venv = DummyVecEnv([lambda i=i: make_env(seed=seed + i, **kwargs) for i in range(n_envs)])
    venv.seed(seed)
    norm = VecNormalize(venv, norm_obs=True, norm_reward=True, clip_obs=10.0)
    # Short rollouts (256 steps x n_envs per update) and a small initial action noise
    # (std e^-1 of the [-1, 1] range): a noisy force is paid for in the comfort term.
    model = sb3.PPO("MlpPolicy", norm, seed=seed, verbose=0, n_steps=256, batch_size=256,
                    policy_kwargs={"net_arch": list(net_arch), "log_std_init": -1.0})
    t0 = time.perf_counter()
    model.learn(total_timesteps=timesteps)
    elapsed = time.perf_counter() - t0
    norm.training = False
    if out is not None:  # the torch model first: the checks below may still fail
        out.parent.mkdir(parents=True, exist_ok=True)
        model.save(str(out))
        norm.save(str(out.with_suffix(".vecnormalize.pkl")))
    n_c = layout(cfg.params).n_corners  # u_max: one number serves every actuator
    env_record = {
        "vehicle": vehicle, "u_max": np.broadcast_to(cfg.u_max, n_c).tolist(),
        "control_dt": cfg.control_dt,
        "observation": list(cfg.observation), "observation_kind": observation,
        "preview_points": cfg.preview_points, "preview_distance": cfg.preview_distance,
        "output_history": cfg.output_history, "road_classes": list(cfg.road_classes),
        "speed_range": list(cfg.speed_range), "episode_length": cfg.episode_length,
        "reward": {"definition": "-(w_comfort mean a_z^2 + w_travel sum (d / travel_limit)^2"
                                 " + w_tire_load sum (dF / F_static)^2"
                                 " + w_force sum (u / u_max)^2) per control step",
                   "w_comfort": cfg.w_comfort, "w_travel": cfg.w_travel,
                   "w_tire_load": cfg.w_tire_load, "w_force": cfg.w_force,
                   "travel_limit": cfg.travel_limit}}
    record = {"algorithm": "PPO", "seed": seed, "timesteps": int(model.num_timesteps),
              "hyperparameters": {"n_steps": 256, "batch_size": 256, "log_std_init": -1.0,
                                  "learning_rate": model.learning_rate, "gamma": model.gamma,
                                  "normalised": "observations and rewards (VecNormalize)"},
              "train_seconds": round(elapsed, 1), "n_envs": n_envs,
              "net_arch": list(net_arch), "stable_baselines3": sb3.__version__,
              "torch": torch.__version__, "torch_threads": 1}
    export_sb3_policy(model, env_record, norm, path, record)
    return {"model": model, "normaliser": norm, "record": record, "path": path}


def check_export(model, normaliser, path: Path, vehicle: str, n_obs: int = 500,
                 observation: str = "state") -> float:
    """Largest |numpy action - torch action| on observations recorded in the env."""
    from halfcar_mj.controllers.learned import LearnedPolicy
    from halfcar_mj.params import default_params

    numpy_policy = LearnedPolicy(default_params(vehicle), policy=path)
    env = make_env(seed=12345, **export_env(vehicle, observation))
    obs, _ = env.reset(seed=12345)
    worst = 0.0
    for _ in range(n_obs):
        torch_action = model.predict(normaliser.normalize_obs(obs[None]), deterministic=True)[0][0]
        worst = max(worst, float(np.max(np.abs(numpy_policy.action(obs) - torch_action))))
        obs, _, terminated, truncated, _ = env.step(torch_action)
        if terminated or truncated:
            obs, _ = env.reset()
    return worst


def held_out_roads(vehicle: str) -> tuple:
    """The held-out evaluation of ``vehicle``: its parameters, scenario and ``(seed, road)``s.

    ISO 8608 class C roads of the vehicle's ISO scenario (``iso-c``, 20 m/s; the roll
    and full cars ``iso-c-full``), one per seed of :data:`HELD_OUT_SEEDS`.
    """
    from halfcar_mj import road as roads
    from halfcar_mj.scenario import load_scenario

    sc = load_scenario("iso-c-full" if vehicle in ("roll", "full") else "iso-c")
    out = []
    for s in HELD_OUT_SEEDS:
        spec = {**sc.road_spec, "seed": s}
        out.append((s, roads.make(spec.pop("kind"), **spec)))
    return default_params(vehicle), sc, out


def held_out_score(path: Path, vehicle: str) -> dict:
    """ISO 2631 a_wk (iso2631_awk) of the policy and of passive on held-out ISO C roads."""
    from halfcar_mj import metrics
    from halfcar_mj.controllers.learned import LearnedPolicy
    from halfcar_mj.cost import bryson_weights
    from halfcar_mj.simulate import simulate

    p, sc, held_out = held_out_roads(vehicle)
    W, R = bryson_weights(layout(p).n_corners)  # a_wk does not depend on them
    out: dict = {"scenario": sc.name, "seeds": list(HELD_OUT_SEEDS), "learned": [],
                 "passive": []}
    for _, road in held_out:
        for name in ("learned", "passive"):
            ctrl = LearnedPolicy(p, policy=path) if name == "learned" else "passive"
            r = simulate(ctrl, sc, params=p, road=road)
            out[name].append(float(metrics.summary(r, W, R)["iso2631_awk"]))
    ratio = np.array(out["learned"]) / np.array(out["passive"])
    out["awk_ratio_mean"] = float(ratio.mean())
    out["awk_ratio_max"] = float(ratio.max())
    return out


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
    ap.add_argument("--export", type=Path, default=None,
                    help="PPO: train on normalised observations and export the actor (.npz)")
    ap.add_argument("--envs", type=int, default=4, help="parallel envs of --export")
    ap.add_argument("--observation", choices=tuple(OBSERVATIONS), default="state",
                    help="what an exported policy observes (default state)")
    args = ap.parse_args(argv)
    if args.timesteps < 1 or args.eval_episodes < 1 or args.envs < 1:
        print("train: --timesteps, --eval-episodes and --envs must be >= 1", file=sys.stderr)
        return 2
    if args.export is not None:
        if args.algo != "ppo":
            print("train: --export needs --algo ppo", file=sys.stderr)
            return 2
        from halfcar_mj.controllers.learned import LearnedPolicy, export_sb3_policy

        done = train_export(args.vehicle, args.timesteps, args.seed, args.export, args.envs,
                            out=args.out, observation=args.observation)
        worst = check_export(done["model"], done["normaliser"], args.export, args.vehicle,
                             observation=args.observation)
        score = held_out_score(args.export, args.vehicle)
        record = {**done["record"], "numpy_vs_torch_max_abs": worst, "held_out": score}
        env = {k: v for k, v in LearnedPolicy(
            default_params(args.vehicle), policy=args.export).metadata.items()
            if k in ENV_KEYS}
        export_sb3_policy(done["model"], env, done["normaliser"], args.export, record)
        print(json.dumps({**record, "path": str(args.export)}, indent=2))
        return 0 if worst <= 1e-6 else 1
    result = train(args.algo, args.timesteps, args.seed, args.eval_episodes, args.out,
                   episode_length=args.episode_length, vehicle=args.vehicle)
    print(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
