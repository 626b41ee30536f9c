"""A learned policy, shipped as numpy weights and evaluated without torch.

``make("learned", params, policy=name)`` loads ``halfcar_mj/data/policies/<name>.npz``:
the actor of a policy trained with stable-baselines3 on the ISO-road environment
(:mod:`halfcar_mj.envs`, ``scripts/train``) and exported by
:func:`export_sb3_policy`. Each vehicle has its default policy (:data:`DEFAULT_POLICY`,
a state-observing one).

What the policy sees and does, as trained:

* **Observation**: one of :data:`OBSERVATION_KINDS`, recorded in the file
  (``observation_kind``; the environment's groups under ``observation``), built
  here from the loop's observation exactly as the environment builds it:

  - ``"state"``: the vehicle's state vector (the environment's ``"state"``
    group; the seed's Table 1 states for the pitch car; m and m/s). Matched by
    full-state LQR. Files without ``observation_kind`` are of this kind.
  - ``"preview"``: the state, then ``preview_points`` road heights (m) from 0 to
    ``preview_distance`` m ahead of each wheel, on its track, at the decision's
    instant (front wheel's first, as the environment's preview). Read from the
    run's road (:meth:`LearnedPolicy.prepare`: ``ctx.road_profile``, at
    ``s_start + speed * control_dt * k`` for the k-th decision). Matched by
    preview LQR with the same look-ahead.
  - ``"outputs"``: H-infinity's measurements only (the environment's
    ``"outputs"`` group): y_k = Cm x_k + Dm u_(k-1), suspension travel per corner
    (m) then body-corner vertical acceleration per corner (m/s^2), with Cm, Dm of
    :func:`halfcar_mj.controllers.hinf.vehicle_plant` and u_(k-1) the policy's
    previous command (0 after :meth:`~LearnedPolicy.reset`), as
    :class:`~halfcar_mj.controllers.HInf` measures; the last ``output_history``
    of them, newest first, 0 before the run. Several samples because one cannot
    give the velocities (H-infinity has its own state; the policy has none).
    Matched by H-infinity.

  Normalised as in training (``(o - mean) / sqrt(var + eps)``, clipped to
  ``+-clip``: the running statistics of stable-baselines3's ``VecNormalize``,
  frozen at export).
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
from halfcar_mj.errors import ParameterError, SimulationError
from halfcar_mj.params import VehicleParams
from halfcar_mj.vehicles import layout

#: The shipped policy each vehicle uses when ``policy`` is not given.
DEFAULT_POLICY: dict[str, str] = {v: f"ppo-{v}" for v in ("quarter", "pitch", "roll", "full")}
#: Activation functions an exported actor may use.
ACTIVATIONS = ("tanh", "relu")
#: What a policy may observe (module docstring), by the environment options it was
#: trained with: (observation groups, with road preview).
OBSERVATION_KINDS: dict[str, tuple[tuple[str, ...], bool]] = {
    "state": (("state",), False), "preview": (("state",), True),
    "outputs": (("outputs",), False)}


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


def observation_kind(meta: dict, policy: str = "policy") -> str:
    """The :data:`OBSERVATION_KINDS` entry of a policy's metadata.

    Parameters
    ----------
    meta : dict
        The file's metadata: ``observation`` (the environment's groups, default
        ``["state"]``), ``preview_points`` (default 0) and, when recorded,
        ``observation_kind``.
    policy : str
        Name used in the error message.

    Raises
    ------
    ParameterError
        An observation this class cannot build from the loop (sensors, say), or a
        recorded kind that contradicts the groups.
    """
    groups = tuple(meta.get("observation", ("state",)))
    preview = int(meta.get("preview_points", 0)) > 0
    kinds = [k for k, spec in OBSERVATION_KINDS.items() if spec == (groups, preview)]
    if not kinds:
        raise ParameterError(
            f"policy {policy!r} observes {list(groups)}{' with road preview' * preview}; "
            f"LearnedPolicy builds only {list(OBSERVATION_KINDS)} observations")
    recorded = meta.get("observation_kind", kinds[0])
    if recorded != kinds[0]:
        raise ParameterError(f"policy {policy!r} records observation_kind {recorded!r} but "
                             f"observes {list(groups)}{' with road preview' * preview} "
                             f"(kind {kinds[0]!r})")
    return kinds[0]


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

    Attributes
    ----------
    kind : str
        What the policy observes, one of :data:`OBSERVATION_KINDS`.
    n_obs : int
        Length of its observation (:meth:`observe`).
    preview_points, preview_distance, output_history
        The preview window (points, m) and the measurements stacked, as trained.

    Raises
    ------
    ParameterError
        Unknown policy, a file that is not an exported actor, a policy trained
        on another vehicle, or one whose observation cannot be built from the
        loop (:func:`observation_kind`).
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
        self.kind = observation_kind(meta, self.policy)
        self._set_observation(p, lay)
        if self.weights[0].shape[1] != self.n_obs or self.u_max.shape != (lay.n_corners,):
            raise ParameterError(f"policy {self.policy!r} takes {self.weights[0].shape[1]} "
                                 f"inputs and {self.u_max.size} actuators; its {self.kind!r} "
                                 f"observation of the {lay.vehicle} car has {self.n_obs} "
                                 f"values and the car {lay.n_corners} actuators")
        self._hold = 1
        self._preview: np.ndarray | None = None
        self.reset()

    def _set_observation(self, params, lay) -> None:
        """The observation's size and what building it needs (preview window, output map)."""
        meta, nc = self.metadata, lay.n_corners
        self.preview_points = int(meta.get("preview_points", 0)) if self.kind == "preview" else 0
        self.preview_distance = float(meta.get("preview_distance", 0.0))
        self.output_history = int(meta.get("output_history", 0)) if self.kind == "outputs" else 0
        if self.kind == "outputs" and self.output_history < 1:
            raise ParameterError(f"policy {self.policy!r} observes outputs but records "
                                 f"output_history = {meta.get('output_history')!r}; "
                                 "expected an int >= 1")
        if self.kind == "outputs":
            # lazy: halfcar_mj.controllers.hinf imports python-control (~1 s), which only
            # an outputs policy needs (for H-infinity's own measurement map)
            from halfcar_mj.controllers.hinf import vehicle_plant

            _, _, self.meas_C, self.meas_D = vehicle_plant(params)
            self.n_obs = self.output_history * self.meas_C.shape[0]
        else:
            self.n_obs = lay.n_states + nc * self.preview_points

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
        if self.kind == "preview":
            self._preview = self.preview_table(ctx)

    def preview_table(self, ctx) -> np.ndarray:
        """The road heights the policy previews at each of its decisions in a run, m.

        Decision k is at t = k control_dt (the policy's period), with the CG at
        ``s_start + speed * control_dt * k``; each wheel (``ctx.corner_x`` ahead of
        the CG, on its ``ctx.corner_track``) sees ``preview_points`` heights from 0
        to ``preview_distance`` m ahead, read from ``ctx.road_profile.height`` as
        the environment reads its episode's road.

        Parameters
        ----------
        ctx : RunContext
            Needs ``road_profile``, ``s_start`` (m), ``speed`` (m/s), ``corner_x``
            (m), ``corner_track``, ``road_z`` (its length: the run's physics
            steps) and the periods ``dt``, ``control_dt`` (s).

        Returns
        -------
        numpy.ndarray, shape (n_decisions + 1, n_c * preview_points)

        Raises
        ------
        ParameterError
            Without a road profile in the context.
        """
        road = ctx.road_profile
        if road is None or not hasattr(road, "height"):
            raise ParameterError(f"policy {self.policy!r} previews the road: ctx.road_profile "
                                 f"must be a road with height(s, track), got {road!r}")
        every = max(1, int(round(ctx.control_dt / ctx.dt)))
        calls = -(-len(ctx.road_z) // every)
        n_dec = -(-calls // self._hold) + 1
        s_cg = ctx.s_start + ctx.speed * self.control_dt * np.arange(n_dec)
        ahead = np.linspace(0.0, self.preview_distance, self.preview_points)
        corner_x = np.asarray(ctx.corner_x, dtype=float)
        pts = s_cg[:, None, None] + corner_x[None, :, None] + ahead[None, None, :]
        heights = np.stack([road.height(pts[:, j], track)
                            for j, track in enumerate(ctx.corner_track)], axis=1)
        return heights.reshape(n_dec, -1)

    def reset(self) -> None:
        """Forget the held action and the measurement history (a new run)."""
        self._calls = 0
        self._decisions = 0
        self._u = np.zeros(self.u_max.size)
        if self.kind == "outputs":
            self._y_hist = np.zeros((self.output_history, self.meas_C.shape[0]))

    def observe(self, obs: np.ndarray) -> np.ndarray:
        """The policy's observation (before normalisation) at its next decision.

        Call it once per decision: it advances the decision counter (preview) and
        the measurement history (outputs), as :meth:`__call__` does.

        Parameters
        ----------
        obs : numpy.ndarray
            The loop's observation (:mod:`halfcar_mj.controllers.base`); only the
            state (its first ``n_states`` entries) is read.

        Returns
        -------
        numpy.ndarray, shape (n_obs,)
            See the module docstring (m, m/s, m/s^2).

        Raises
        ------
        SimulationError
            A preview policy without :meth:`prepare`, or past the prepared run.
        """
        x = np.asarray(obs, dtype=float)[: self.n_states]
        k = self._decisions
        self._decisions += 1
        if self.kind == "state":
            return x.copy()
        if self.kind == "outputs":
            self._y_hist[1:] = self._y_hist[:-1]
            self._y_hist[0] = self.meas_C @ x + self.meas_D @ self._u
            return self._y_hist.flatten()  # a copy: the history moves on
        if self._preview is None:
            raise SimulationError(f"policy {self.policy!r} previews the road: the loop must "
                                  "call prepare(ctx) before the run")
        if k >= self._preview.shape[0]:
            raise SimulationError(f"preview decision {k} is past the prepared run "
                                  f"({self._preview.shape[0]} decisions)")
        return np.concatenate([x, self._preview[k]])

    def action(self, observation: np.ndarray) -> np.ndarray:
        """The policy's action in [-1, 1] for its observation (what the torch actor gives).

        Parameters
        ----------
        observation : numpy.ndarray, shape (n_obs,)
            The environment's observation (:meth:`observe`): for a state policy
            the state vector, m and m/s.
        """
        h = np.clip((np.asarray(observation, dtype=float) - self.obs_mean) * self.obs_scale,
                    -self.obs_clip, self.obs_clip)
        last = len(self.weights) - 1
        for i, (W, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            h = W @ h + b
            if i < last:
                h = np.tanh(h) if self.activation == "tanh" else np.maximum(h, 0.0)
        return np.clip(h, -1.0, 1.0)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """Force per actuator, N: ``action(observe(obs)) * u_max``, held for ``control_dt``."""
        if self._calls % self._hold == 0:
            self._u = self.action(self.observe(obs)) * self.u_max
        self._calls += 1
        return self._u.copy()

    def settings(self) -> dict:
        """What a report prints: the policy, its training and what it observes."""
        meta = self.metadata
        return {"policy": self.policy, "algorithm": meta.get("algorithm"),
                "timesteps": meta.get("timesteps"), "train_seconds": meta.get("train_seconds"),
                "seed": meta.get("seed"), "observation": meta.get("observation"),
                "observation_kind": self.kind, "preview_points": self.preview_points,
                "preview_distance": self.preview_distance if self.preview_points else None,
                "output_history": self.output_history or None, "control_dt": self.control_dt}


def export_sb3_policy(model, env_config: dict, normaliser, path: str | Path,
                      training: dict) -> Path:
    """Write a stable-baselines3 PPO actor (and its observation normaliser) to ``.npz``.

    Parameters
    ----------
    model : stable_baselines3.PPO
        A trained PPO with an ``MlpPolicy`` (separate actor network).
    env_config : dict
        The environment's settings: ``vehicle``, ``u_max`` (N per actuator),
        ``control_dt`` (s), ``observation`` (groups), ``observation_kind``
        (:data:`OBSERVATION_KINDS`), ``preview_points``, ``preview_distance`` (m),
        ``output_history`` and the reward weights.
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
