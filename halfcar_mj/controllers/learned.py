"""A learned policy, shipped as numpy weights and evaluated without torch.

``make("learned", params, policy=name)`` loads ``halfcar_mj/data/policies/<name>.npz``:
the actor of a policy trained with stable-baselines3 on the ISO-road environment
(:mod:`halfcar_mj.envs`, ``scripts/train``) and exported by
:func:`export_sb3_policy`. Each vehicle has its default policy (:data:`DEFAULT_POLICY`).

What the policy sees and does, as trained:

* **Observation**: the vehicle's state vector (the environment's ``"state"``
  group: the seed's Table 1 states for the pitch car; m and m/s), normalised
  as in training (``(x - mean) / sqrt(var + eps)``, clipped to ``+-clip``: the
  running statistics of stable-baselines3's ``VecNormalize``, frozen at export).
  No road preview and no sensors: it is matched by full-state LQR.
* **Action**: the actor's mean (the deterministic action), clipped to [-1, 1],
  times the actuators' force range ``u_max`` (N).
* **Period**: the action is computed every ``control_dt`` of training (0.01 s)
  and held in between, whatever the loop's period (an integer multiple is
  required, as for MPC).

The file also records the training seed, algorithm, budget (environment steps and
wall time), the reward definition and the package version it was trained on
(:attr:`LearnedPolicy.metadata`).
"""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from halfcar_mj import _checks
from halfcar_mj.errors import ParameterError
from halfcar_mj.params import VehicleParams
from halfcar_mj.vehicles import layout

#: The shipped policy each vehicle uses when ``policy`` is not given.
DEFAULT_POLICY: dict[str, str] = {v: f"ppo-{v}" for v in ("quarter", "pitch", "roll", "full")}
#: Activation functions an exported actor may use.
ACTIVATIONS = ("tanh", "relu")


def policy_dir() -> Path:
    """Folder of the shipped policies (inside the installed package)."""
    return Path(str(resources.files("halfcar_mj"))) / "data" / "policies"


def shipped_policies() -> tuple[str, ...]:
    """Names of the shipped policies (the ``.npz`` files of :func:`policy_dir`)."""
    folder = policy_dir()
    return tuple(sorted(p.stem for p in folder.glob("*.npz"))) if folder.is_dir() else ()


def _path(policy: str | Path) -> Path:
    if isinstance(policy, Path) or (isinstance(policy, str) and policy.endswith(".npz")):
        path = Path(policy)
    else:
        _checks.choice("policy", policy, shipped_policies() or ("<none shipped>",))
        path = policy_dir() / f"{policy}.npz"
    if not path.is_file():
        raise ParameterError(f"policy file {str(path)!r} does not exist")
    return path


def _shipped_vehicles() -> tuple[str, ...]:
    return tuple(v for v, name in DEFAULT_POLICY.items()
                 if (policy_dir() / f"{name}.npz").is_file())


class LearnedPolicy:
    """A shipped (or exported) learned policy as a controller, in numpy.

    Parameters
    ----------
    params : vehicle parameters, optional
        The vehicle (the seed's pitch car when omitted); it must be the vehicle
        the policy was trained on.
    policy : str or path, optional
        A shipped policy name (:func:`shipped_policies`) or a ``.npz`` path; the
        vehicle's :data:`DEFAULT_POLICY` when omitted.

    Raises
    ------
    ParameterError
        Unknown policy, a file that is not an exported actor, or a policy trained
        on another vehicle.
    """

    name = "learned"
    #: Vehicles with a shipped default policy (the others need ``policy=`` a file of theirs).
    vehicles: tuple[str, ...] = _shipped_vehicles()

    def __init__(self, params=None, policy: str | Path | None = None) -> None:
        p = VehicleParams() if params is None else params
        lay = layout(p)
        self.vehicle = lay.vehicle
        if policy is None:
            if lay.vehicle not in self.vehicles:
                raise ParameterError(
                    f"no learned policy is shipped for the {lay.vehicle} car (shipped: "
                    f"{', '.join(shipped_policies()) or 'none'}); give policy= an exported .npz")
            policy = DEFAULT_POLICY[lay.vehicle]
        self.path = _path(policy)
        self.policy = self.path.stem
        with np.load(self.path, allow_pickle=False) as f:
            data = {k: f[k] for k in f.files}
        try:
            self.metadata: dict[str, Any] = json.loads(str(data["metadata"]))
            n_layers = int(self.metadata["layers"])
            self.weights = [np.asarray(data[f"W{i}"], dtype=float) for i in range(n_layers)]
            self.biases = [np.asarray(data[f"b{i}"], dtype=float) for i in range(n_layers)]
            self.obs_mean = np.asarray(data["obs_mean"], dtype=float)
            self.obs_scale = 1.0 / np.sqrt(np.asarray(data["obs_var"], dtype=float)
                                           + float(self.metadata["obs_eps"]))
        except (KeyError, ValueError, TypeError) as exc:
            raise ParameterError(f"policy file {str(self.path)!r} is not an exported actor "
                                 f"(missing or bad {exc})") from None
        meta = self.metadata
        if meta.get("vehicle") != lay.vehicle:
            raise ParameterError(f"policy {self.policy!r} was trained on the "
                                 f"{meta.get('vehicle')} car, not the {lay.vehicle} car")
        self.activation = _checks.choice("activation", meta.get("activation"), ACTIVATIONS)
        self.obs_clip = float(meta["obs_clip"])
        self.u_max = np.asarray(meta["u_max"], dtype=float)
        self.control_dt = float(meta["control_dt"])
        self.n_states = lay.n_states
        if self.weights[0].shape[1] != lay.n_states or self.u_max.shape != (lay.n_corners,):
            raise ParameterError(f"policy {self.policy!r} takes {self.weights[0].shape[1]} "
                                 f"inputs and {self.u_max.size} actuators; the "
                                 f"{lay.vehicle} car has {lay.n_states} states and "
                                 f"{lay.n_corners} actuators")
        self._hold = 1
        self.reset()

    def prepare(self, ctx) -> None:
        """Hold each action for the policy's own period (an integer number of loop calls).

        Parameters
        ----------
        ctx : RunContext
            The loop's ``control_dt`` (s).

        Raises
        ------
        ParameterError
            If the policy's ``control_dt`` is not an integer multiple of the loop's.
        """
        loop = _checks.number("ctx.control_dt", ctx.control_dt, "s", low=0.0, strict=True)
        ratio = self.control_dt / loop
        hold = round(ratio)
        if hold < 1 or abs(ratio - hold) > 1e-9 * ratio:
            raise ParameterError(
                f"the learned policy's control_dt ({self.control_dt:g} s) must be an integer "
                f"multiple of the loop's control period ({loop:g} s)")
        self._hold = int(hold)

    def reset(self) -> None:
        """Forget the held action (a new run)."""
        self._calls = 0
        self._u = np.zeros(self.u_max.size)

    def action(self, state: np.ndarray) -> np.ndarray:
        """The policy's action in [-1, 1] for a state vector (what the torch actor gives).

        Parameters
        ----------
        state : numpy.ndarray, shape (n_states,)
            m, m/s.
        """
        h = np.clip((np.asarray(state, dtype=float) - self.obs_mean) * self.obs_scale,
                    -self.obs_clip, self.obs_clip)
        last = len(self.weights) - 1
        for i, (W, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            h = W @ h + b
            if i < last:
                h = np.tanh(h) if self.activation == "tanh" else np.maximum(h, 0.0)
        return np.clip(h, -1.0, 1.0)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """Force per actuator, N: ``action(state) * u_max``, held for ``control_dt``."""
        if self._calls % self._hold == 0:
            self._u = self.action(obs[: self.n_states]) * self.u_max
        self._calls += 1
        return self._u.copy()

    def settings(self) -> dict:
        """What a report prints: the policy, its training and what it observes."""
        meta = self.metadata
        return {"policy": self.policy, "algorithm": meta.get("algorithm"),
                "timesteps": meta.get("timesteps"), "train_seconds": meta.get("train_seconds"),
                "seed": meta.get("seed"), "observation": meta.get("observation"),
                "control_dt": self.control_dt}


def export_sb3_policy(model, env_config: dict, normaliser, path: str | Path,
                      training: dict) -> Path:
    """Write a stable-baselines3 PPO actor (and its observation normaliser) to ``.npz``.

    Parameters
    ----------
    model : stable_baselines3.PPO
        A trained PPO with an ``MlpPolicy`` (separate actor network).
    env_config : dict
        The environment's settings: ``vehicle``, ``u_max`` (N per actuator),
        ``control_dt`` (s), ``observation`` and the reward weights.
    normaliser : stable_baselines3.common.vec_env.VecNormalize or None
        The observation statistics used in training (None: no normalisation).
    path : str or Path
        Output file.
    training : dict
        ``algorithm``, ``seed``, ``timesteps``, ``train_seconds`` and anything else to record.

    Returns
    -------
    Path
    """
    from halfcar_mj import __version__  # the version the policy was trained on

    policy = model.policy
    layers = [m for m in policy.mlp_extractor.policy_net if hasattr(m, "weight")]
    layers.append(policy.action_net)
    acts = {type(m).__name__ for m in policy.mlp_extractor.policy_net if not hasattr(m, "weight")}
    activation = {"Tanh": "tanh", "ReLU": "relu"}[acts.pop()] if acts else "tanh"
    arrays: dict[str, np.ndarray] = {}
    for i, layer in enumerate(layers):
        arrays[f"W{i}"] = layer.weight.detach().cpu().double().numpy()
        arrays[f"b{i}"] = layer.bias.detach().cpu().double().numpy()
    n_obs = arrays["W0"].shape[1]
    if normaliser is not None:
        arrays["obs_mean"] = np.asarray(normaliser.obs_rms.mean, dtype=float)
        arrays["obs_var"] = np.asarray(normaliser.obs_rms.var, dtype=float)
        eps, clip = float(normaliser.epsilon), float(normaliser.clip_obs)
    else:
        arrays["obs_mean"], arrays["obs_var"] = np.zeros(n_obs), np.ones(n_obs)
        eps, clip = 0.0, float("inf")
    meta = {**training, **env_config, "layers": len(layers), "activation": activation,
            "obs_eps": eps, "obs_clip": clip, "package_version": __version__}
    arrays["metadata"] = np.array(json.dumps(meta, sort_keys=True))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez(path, **arrays)  # type: ignore[arg-type]  # the metadata is a 0-d str array
    return path
