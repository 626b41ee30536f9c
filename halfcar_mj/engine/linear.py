r"""The linear engine: MuJoCo's Euler step of the analytic model, stepped in numpy.

For the quarter, pitch and roll cars with ``geometry = "joint"``
(:class:`halfcar_mj.model.ModelOptions`) MuJoCo's model is exactly linear, and
its semi-implicit Euler step is the map of :func:`halfcar_mj.analytic.euler_map`
(``mjd_transitionFD`` agrees to 2e-11). This module steps that map directly,
with everything else a :func:`halfcar_mj.simulate.simulate` run does:

* the road as MuJoCo sees it: the model's float32 heightfield, reproduced
  without compiling (:func:`road_sampler`, equal to
  :class:`halfcar_mj.heightfield.RoadSampler` of the compiled model), sampled under
  each wheel at every physics step, the tire damping fed the road velocity;
* the same initial state (:meth:`halfcar_mj.model.Vehicle.start`: equilibrium
  on the road plus ``x0``);
* the controller at every ``control_every``-th step on the same observation,
  its command held in between, clipped to ``ctrlrange`` (+-u_max) and passed
  through the actuator lag (``filterexact``: s+ = s + (c - s)(1 - e^{-h/tau}),
  the force is s);
* the same checks before the loop (road coverage, memory, Euler stability of
  the plant and of a static linear closed loop) and in it (non-finite state,
  the physical bounds), with simulate's messages.

Accuracy against MuJoCo (max |delta| / peak per state, force and
acceleration, 1 s runs, ``tests/unit/test_linear_engine.py``): <= 1e-9 with
joint geometry on the quarter, pitch and roll cars (measured ~1e-12). The full
car's mass matrix depends on its roll angle (hinges in series) and its angular
acceleration sensor is in the world frame, so it differs by a few 1e-6 on a
1 cm bump; the spatial geometry's tendon directions turn with pitch and roll
(~1e-4 on a 1 cm bump, ~4e-3 on the seed bump). The engine computes the
linear (joint-geometry) model in every case; :func:`linear_refusal` refuses
what it cannot represent at all, and with ``exact=True`` also every run whose
MuJoCo model is not exactly linear (the test for choosing an engine
automatically).

Controllers represented: every static linear law (``obs_gain``: passive, LQR,
skyhook, groundhook, hybrid), H-infinity through
:meth:`halfcar_mj.controllers.hinf.HInf.loop_realisation`, and road preview
(linear in the state plus a road-only term,
:meth:`halfcar_mj.controllers.preview.PreviewLQR.feedforward`).
"""

from __future__ import annotations

import copy
import hashlib
import math
from collections.abc import Sequence
from dataclasses import dataclass, fields
from types import SimpleNamespace

import numpy as np

from halfcar_mj import _checks
from halfcar_mj.analytic import equilibrium_map, euler_map, joint_model
from halfcar_mj.controllers.base import RunContext, observation_matrices
from halfcar_mj.engine import cache as engine_cache
from halfcar_mj.engine.checks import ANGLE_LIMIT, CHECK_EVERY, Limits
from halfcar_mj.engine.plan import MAX_RUN_BYTES, RunArgs, check_closed_loop, check_plant_step
from halfcar_mj.engine.result import (
    RunFailure,
    RunLabel,
    RunRecord,
    Signals,
    SimResult,
    build_result,
)
from halfcar_mj.errors import ParameterError, SimulationError
from halfcar_mj.heightfield import RoadSampler, heightfield, road_tracks
from halfcar_mj.model import WHEEL_RADIUS, ModelOptions
from halfcar_mj.vehicles import Layout, layout

__all__ = ["LINEAR_OPTIONS", "linear_refusal", "road_sampler", "simulate_linear",
           "simulate_linear_many"]

#: ModelOptions fields the engine represents (a field added later is refused
#: unless it holds its default).
LINEAR_OPTIONS: tuple[str, ...] = ("u_max", "actuator_lag", "unilateral_tires", "timestep",
                                   "integrator", "geometry")
#: Controllers (by class name) with a nonlinear law, and why.
_NONLINEAR = {
    "FuzzyPDController": "its Mamdani inference is nonlinear",
    "FuzzyPD": "its Mamdani inference is nonlinear",
    "MPC": "its constrained optimisation is nonlinear",
    "SemiActive": "it clips the force to a damper's reachable interval (not linear)",
    "Policy": "a learned policy has no linear form",
    "LearnedPolicy": "its neural network is nonlinear",
}


# ------------------------------------------------------------------------------- refusal
def linear_refusal(args: RunArgs, ctrl, exact: bool = False) -> str | None:
    """Why a run cannot be stepped by the linear engine, or None if it can.

    Parameters
    ----------
    args : RunArgs
        The resolved run (:func:`halfcar_mj.simulate.resolve_args`).
    ctrl : Controller
        The built controller (:func:`halfcar_mj.simulate.make_controller`).
    exact : bool
        Also refuse runs whose MuJoCo model is not exactly linear, so that the
        engine's result equals MuJoCo's to rounding (<= 1e-9 relative): the
        spatial geometry of the pitch, roll and full cars (its tendons turn
        with pitch and roll) and the full car in either geometry (its mass
        matrix depends on the roll angle). The measured difference is in the
        message. Use it to choose an engine automatically; without it the
        engine steps the linear model of any such run (what it was asked for).

    Returns
    -------
    str or None
        A one-line reason naming what cannot be represented (unilateral tires,
        the contact tire, an integrator other than Euler, a later model option, a controller
        without a linear form; with ``exact`` a nonlinear geometry), or None.
    """
    o = args.opts
    if not isinstance(o, ModelOptions):
        return f"model_options must be a ModelOptions, got {type(o).__name__}"
    if o.unilateral_tires:
        return ("the linear engine cannot represent unilateral tires (a wheel that lifts off "
                "is not linear): use engine='mujoco'")
    if not o.linear_suspension:
        return ("the linear engine cannot represent nonlinear suspension elements (damper "
                "and spring curves, bump and rebound stops): use engine='mujoco'")
    if o.tire != "point":
        return (f"the linear engine cannot represent tire {o.tire!r} (a tread in MuJoCo contact "
                "with the road heightfield, which lifts off): use engine='mujoco'")
    if o.integrator != "Euler":
        return (f"the linear engine reproduces MuJoCo's Euler step only, got integrator "
                f"{o.integrator!r}: use engine='mujoco'")
    default = ModelOptions()
    for f in fields(ModelOptions):
        if f.name not in LINEAR_OPTIONS and getattr(o, f.name) != getattr(default, f.name):
            return (f"the linear engine cannot represent model option {f.name}="
                    f"{getattr(o, f.name)!r}: use engine='mujoco'")
    why = _controller_refusal(ctrl)
    if why is None and exact:
        vehicle = layout(args.plant).vehicle
        if vehicle == "full":
            return ("the full car's MuJoCo model is not exactly linear (its mass matrix depends "
                    "on the roll angle; the linear engine differs by ~2e-6 of peak on a 1 cm "
                    "bump): use engine='mujoco' or accept the linear model explicitly")
        if o.geometry == "spatial" and vehicle != "quarter":
            return (f"geometry 'spatial' is not exactly linear for the {vehicle} car (its "
                    "suspension tendons turn with pitch and roll; the linear engine differs by "
                    "1e-5..4e-3 of peak): use geometry='joint' or engine='mujoco'")
    return why


def _controller_refusal(ctrl) -> str | None:
    name = getattr(ctrl, "name", type(ctrl).__name__)
    why = _NONLINEAR.get(type(ctrl).__name__)
    if why is not None:
        return f"the linear engine cannot represent controller {name!r}: {why}"
    if getattr(ctrl, "obs_gain", None) is not None:
        return None
    if callable(getattr(ctrl, "loop_realisation", None)):
        return None
    from halfcar_mj.controllers.preview import PreviewLQR  # lazy: imports python-control

    if isinstance(ctrl, PreviewLQR):  # u = -K x - f_k, f_k from the road only
        return None
    return (f"the linear engine cannot represent controller {name!r}: a Python callable "
            "without a linear form (obs_gain, loop_realisation, or PreviewLQR)")


# --------------------------------------------------------------------------------- road
def road_sampler(params, road) -> RoadSampler:
    """The :class:`~halfcar_mj.heightfield.RoadSampler` of a vehicle on a road, without compiling.

    The heightfield :func:`halfcar_mj.model.build_spec` writes is reproduced
    as MuJoCo's compiler stores it: float32 elevations, normalised to [0, 1]
    in float32 when they span an interval; the sampler then reads it exactly
    as it reads a compiled model (equality is tested against one).

    Parameters
    ----------
    params : vehicle parameters
        Any class of :mod:`halfcar_mj.params`.
    road : RoadProfile or None
        The road (flat 400 m when None).

    Returns
    -------
    RoadSampler
    """
    lay = layout(params)
    hf = heightfield(lay, road)
    data = np.asarray(hf.data, dtype=np.float32)
    lo, hi = data.min(), data.max()
    if hi > lo:
        data = (data - lo) / (hi - lo)
    model = SimpleNamespace(
        hfield=lambda name: SimpleNamespace(id=0), geom=lambda name: SimpleNamespace(id=0),
        hfield_nrow=np.array([hf.nrow]), hfield_ncol=np.array([hf.ncol]),
        hfield_adr=np.array([0]), hfield_data=data.astype(np.float32),
        hfield_size=np.array([hf.size], dtype=float),
        geom_pos=np.array([hf.pos], dtype=float))
    return RoadSampler(model)


# --------------------------------------------------------------------------------- plan
@dataclass
class _Car:
    """One run, planned: matrices, road, initial state and the controller's linear law."""

    args: RunArgs
    ctrl: object
    every: int
    lay: Layout
    n: int
    dt: float
    t: np.ndarray
    s_cg: np.ndarray
    road_z: np.ndarray
    road_zdot: np.ndarray
    q0: np.ndarray
    v0: np.ndarray
    F: np.ndarray        # accelerations over [q, v, f, z, z'] (nq, 2nq + 3nc)
    u_max: np.ndarray
    lag: float
    Dw: np.ndarray       # command over w = [q, v, z] (nc, 2nq + nc)
    Ak: np.ndarray       # controller state z+ = Ak z + Bw w; u += Ck z
    Bw: np.ndarray
    Ck: np.ndarray
    ff: np.ndarray | None  # (n_calls, nc) feedforward added to the command


def _steps(a: RunArgs, sampler: RoadSampler, lay: Layout) -> int:
    """Steps of the run after simulate's road-coverage and memory checks."""
    dt = float(a.opts.timestep)
    steps = a.duration / dt
    if not math.isfinite(steps) or steps < 2 - 1e-9:
        raise ParameterError(f"duration ({a.duration:g}) must span at least 2 timesteps of "
                             f"{dt:g} s")
    n = int(round(steps))
    s_start = float(a.scenario.s_start)
    s_end = s_start + a.speed * (n - 1) * dt
    lo = s_start + float(lay.corner_x.min())
    hi = s_end + float(lay.corner_x.max())
    if lo < sampler.s[0] - 1e-9 or hi > sampler.s[-1] + 1e-9:
        raise ParameterError(
            f"the road covers s = {sampler.s[0]:g}..{sampler.s[-1]:g} m but the wheels travel "
            f"s = {lo:g}..{hi:g} m; use a longer road (length), a shorter duration or a lower speed"
        )
    need = 8 * n * _floats_per_step(lay)
    if need > MAX_RUN_BYTES:
        raise ParameterError(
            f"the run needs about {need / 2**30:.1f} GiB for {n} steps (limit "
            f"{MAX_RUN_BYTES / 2**30:.0f} GiB): use a shorter duration or a larger timestep")
    return n


def _floats_per_step(lay: Layout) -> int:
    """Numbers one step records and returns (work records plus the result's arrays)."""
    nq, nc = lay.nq, lay.n_corners
    return 2 * (2 * nq + 3 * nc + lay.n_body) + 2 * nq + 16 * nc + 4


def _check_stability(lay: Layout, ctrl, dt: float, lag: float, every: int, obs) -> None:
    """simulate's check_stability on the exact Euler map (same bounds and messages)."""
    Ad, Bc, _, _ = euler_map(lay, dt, lag)
    rho = check_plant_step(Ad, dt, lay.params)
    gain = getattr(ctrl, "obs_gain", None)
    if gain is None:
        return
    nq = lay.nq
    Oq, Ov, _ = obs
    G = np.asarray(gain, dtype=float)
    K = np.zeros((lay.n_corners, Ad.shape[0]))
    K[:, :nq] = G @ Oq
    K[:, nq:2 * nq] = G @ Ov
    check_closed_loop(Ad, Bc, K, every, dt, rho, ctrl)


def _law(lay: Layout, ctrl, n_calls: int,
         obs) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
    """The controller as u = Dw w + Ck z (+ ff), z+ = Ak z + Bw w, w = [q, v, z_r]."""
    Oq, Ov, Or = obs
    Ow = np.hstack([Oq, Ov, -Or])            # obs = Ow w
    nc, nw = lay.n_corners, Ow.shape[1]
    empty = (np.zeros((0, 0)), np.zeros((0, nw)), np.zeros((nc, 0)))
    gain = getattr(ctrl, "obs_gain", None)
    if gain is not None:
        return (-np.asarray(gain, dtype=float) @ Ow, *empty, None)
    if callable(getattr(ctrl, "loop_realisation", None)):
        Ak, Bk, Ck, Dk = (np.asarray(m, dtype=float) for m in ctrl.loop_realisation())
        Ox = Ow[: lay.n_states]              # the state is the observation's first entries
        return Dk @ Ox, Ak, Bk @ Ox, Ck, None
    K = np.asarray(ctrl.K, dtype=float)
    ff = np.asarray(ctrl.feedforward(), dtype=float)
    if ff.shape[0] < n_calls:  # pragma: no cover (feedforward covers every call)
        raise SimulationError(f"preview feedforward has {ff.shape[0]} steps, the run "
                              f"{n_calls}")
    return -K @ Ow[: K.shape[1]], *empty, -ff[:n_calls]


def _road_key(road) -> tuple:
    """Content of a road (both tracks, start, end): equal roads share their arrays."""
    left, right, s0, s_end = road_tracks(road)
    digest = hashlib.blake2b(np.ascontiguousarray(left, dtype=float).tobytes(), digest_size=16)
    digest.update(np.ascontiguousarray(right, dtype=float).tobytes())
    return digest.hexdigest(), len(left), s0, s_end


def _plan(a: RunArgs, ctrl, every: int, cache: dict | None = None) -> _Car:
    """Check and plan one run (no stepping); ``cache`` shares roads between runs of a call."""
    why = linear_refusal(a, ctrl)
    if why is not None:
        raise ParameterError(why)
    every = _checks.integer("control_every", every, low=1)
    dt = float(a.opts.timestep)
    if a.control_dt is not None and abs(every * dt - float(a.control_dt)) > 1e-9 * every * dt:
        raise ParameterError(
            f"control_every must be control_dt / timestep = {float(a.control_dt):g} / {dt:g} "
            f"= {float(a.control_dt) / dt:g} for this run, got {every}")
    lay = layout(a.plant)
    cache = {} if cache is None else cache
    key = ("road", _road_key(a.road), tuple(lay.corner_y), lay.corner_tracks)
    if key not in cache:
        cache[key] = road_sampler(lay.params, a.road)
    sampler = cache[key]
    n = _steps(a, sampler, lay)
    lag = float(a.opts.actuator_lag)
    gain = getattr(ctrl, "obs_gain", None)
    skey = ("linear", type(a.plant).__name__, a.plant, dt, lag, every,
            None if gain is None else np.asarray(gain, dtype=float).tobytes())
    obs = observation_matrices(lay.params)
    # raises for an unstable step; a stable one is checked once per process (engine cache)
    engine_cache.stability(skey, lambda: _check_stability(lay, ctrl, dt, lag, every, obs))
    # The road of n steps, as simulate.road_arrays computes it (shared by equal runs).
    s_start = float(a.scenario.s_start)
    rkey = ("road arrays", key, s_start, float(a.speed), n, dt, lay.corner_x.tobytes())
    if rkey not in cache:
        t = np.arange(n) * dt
        s_cg = s_start + a.speed * t
        axle_s = s_cg[:, None] + lay.corner_x[None, :]
        road_z, slope = sampler.under(axle_s, lay.corner_tracks)
        cache[rkey] = (t, s_cg, road_z, a.speed * slope)
    # each result owns its arrays (a caller may write into one run's result)
    t, s_cg, road_z, road_zdot = (arr.copy() for arr in cache[rkey])
    # The initial state, as Vehicle.start / set_state compute it.
    P, V = lay.state_maps()
    R = lay.road_map()
    x = np.asarray(a.x0, dtype=float)
    if not lay.relative_state:  # E = 0 for the others (x + 0 z_r is x)
        x = x + equilibrium_map(lay) @ road_z[0]
    nq = lay.nq
    q0 = np.linalg.inv(P) @ (x[:nq] + R @ road_z[0])
    v0 = np.linalg.inv(V) @ x[nq:]
    if hasattr(ctrl, "prepare"):
        ctrl.prepare(RunContext(dt, dt * every, float(a.speed), s_start, a.road,
                                lay.corner_x.copy(), lay.corner_tracks, road_z, road_zdot))
    ctrl.reset()
    Aq, Bq, Ez, Ev = joint_model(lay)
    F = np.hstack([Aq[nq:], Bq[nq:], Ez[nq:], Ev[nq:]])
    Dw, Ak, Bw, Ck, ff = _law(lay, ctrl, -(-n // every), obs)
    return _Car(a, ctrl, every, lay, n, dt, t, s_cg, road_z, road_zdot, q0, v0, F,
                np.asarray(a.opts.forces(lay.n_corners), dtype=float), lag, Dw, Ak, Bw, Ck, ff)


# --------------------------------------------------------------------------------- step
def _stack(mats: list[np.ndarray]) -> np.ndarray:
    """Per-car matrices as one (rows, cols, N) array, zero-padded to the largest shape."""
    r = max(m.shape[0] for m in mats)
    c = max(m.shape[1] for m in mats)
    out = np.zeros((r, c, len(mats)))
    for i, m in enumerate(mats):
        out[: m.shape[0], : m.shape[1], i] = m
    return out


def _run(cars: list[_Car]) -> list:
    """Step cars of one vehicle class, length, timestep and control period together.

    Every array holds the cars in its last axis; the step is the work vector
    X = [q, v, z_r, z_r', f] (joint positions and velocities, road, force):
    the command is u = Dw X[:2nq + nc] (+ Ck z_k + ff), the accelerations
    a = F X, then v += h a, q += h v (MuJoCo's semi-implicit Euler), stepped
    car by car in :func:`halfcar_mj.engine.compiled.linear_steps`.
    """
    c0 = cars[0]
    lay, n, every = c0.lay, c0.n, c0.every
    N, nq, nc = len(cars), lay.nq, lay.n_corners
    nw = 2 * nq + nc
    h = np.array([c.dt for c in cars])
    # F's columns follow [q, v, f, z, z']; the work vector puts f last.
    F = _stack([np.hstack([c.F[:, :2 * nq], c.F[:, 2 * nq + nc:], c.F[:, 2 * nq:2 * nq + nc]])
                for c in cars])
    Dw = _stack([c.Dw for c in cars])
    nk = max(c.Ak.shape[0] for c in cars)
    Ak, Bw, Ck = (_stack([getattr(c, k) for c in cars]) for k in ("Ak", "Bw", "Ck"))
    if not nk:  # no controller state: empty, rightly shaped
        Ak, Bw, Ck = np.zeros((0, 0, N)), np.zeros((0, nw, N)), np.zeros((nc, 0, N))
    has_ff = any(c.ff is not None for c in cars)
    ff = np.zeros((-(-n // every) if has_ff else 1, nc, N))  # zero for cars without preview
    for i, c in enumerate(cars):
        if c.ff is not None:
            ff[:, :, i] = c.ff
    u_max = np.stack([c.u_max for c in cars], axis=1)
    lagged = np.array([c.lag > 0 for c in cars])
    tau = np.array([c.lag if c.lag > 0 else 1.0 for c in cars])
    gfac = np.array([1.0 - math.exp(-c.dt / c.lag) if c.lag > 0 else 0.0 for c in cars])
    road_z = np.ascontiguousarray(np.stack([c.road_z for c in cars], axis=2))  # (n, nc, N)
    road_zdot = np.ascontiguousarray(np.stack([c.road_zdot for c in cars], axis=2))

    X = np.zeros((nw + 2 * nc, N))
    X[:nq] = np.stack([c.q0 for c in cars], axis=1)
    X[nq:2 * nq] = np.stack([c.v0 for c in cars], axis=1)
    act = np.zeros((nc, N))
    zk = np.zeros((nk, N))
    cmd = np.zeros((nc, N))
    Q = np.zeros((n, nq, N))  # zeros: a dead car's rows stay finite (it is skipped)
    Vr = np.zeros((n, nq, N))
    U = np.zeros((n, nc, N))
    C = np.zeros((n, nc, N))
    Acc = np.zeros((n, nq, N))
    alive = np.ones(N, dtype=bool)
    errors: dict[int, str] = {}
    bounds = _BoundsCheck(lay, cars)
    from halfcar_mj.engine.compiled import linear_steps  # numba: on the first run

    for k0 in range(0, n, CHECK_EVERY):
        k1 = min(k0 + CHECK_EVERY, n)
        linear_steps(k0, k1, every, nq, nc, road_z, road_zdot, X, F, Dw, Ak, Bw, Ck, ff,
                     has_ff, u_max, lagged, tau, gfac, act, zk, cmd, alive, Q, Vr, U, C, Acc, h)
        for i, message in bounds.check(Q[k0:k1], Vr[k0:k1], road_z[k0:k1], c0.t, k0,
                                       alive).items():
            alive[i] = False
            errors[i] = message
        if k1 == n:
            for i in np.flatnonzero(alive & ~np.isfinite(X[:2 * nq]).all(axis=0)).tolist():
                alive[i] = False
                errors[i] = "the simulation diverged (non-finite state)"
        # a failed car no longer matters; keep its numbers finite for the others
        X[:, ~alive] = 0.0
        act[:, ~alive] = 0.0
        zk[:, ~alive] = 0.0
        if not alive.any():
            break
    # cars first, each car's rows contiguous (one transpose instead of N strided gathers)
    Q, Vr, U, C, Acc = (np.ascontiguousarray(r.transpose(2, 0, 1)) for r in (Q, Vr, U, C, Acc))
    out: list = []
    for i, car in enumerate(cars):
        if i in errors:
            out.append(SimulationError(errors[i]))
        else:
            out.append(_result(car, Q[i], Vr[i], U[i], C[i], Acc[i]))
    return out


class _BoundsCheck:
    """simulate's in-loop checks on recorded rows, every car at once.

    A non-finite state, then the physical bounds (suspension travel, tire
    deflection, body angles) with simulate's limits (:class:`Limits`) and message.
    """

    def __init__(self, lay: Layout, cars: list[_Car]) -> None:
        self.limits = [Limits.of(c.lay) for c in cars]
        self.S = np.stack([c.lay.S for c in cars], axis=2)   # (nc, nq, N)
        self.travel_limit = np.stack([lim.travel for lim in self.limits], axis=1)  # (nc, N)
        self.tire_limit = np.stack([lim.tire for lim in self.limits], axis=1)
        self.angle_cols = list(self.limits[0].angle_cols)
        self.wheel_cols = list(range(lay.n_body, lay.nq))

    def check(self, q: np.ndarray, v: np.ndarray, road: np.ndarray, t: np.ndarray, k0: int,
              alive: np.ndarray) -> dict[int, str]:
        """Messages of the cars (alive ones only) whose rows q, v (k, nq, N) fail a check."""
        finite = np.isfinite(q).all(axis=1) & np.isfinite(v).all(axis=1)     # (k, N)
        with np.errstate(invalid="ignore"):
            travel = q[:, None, 0] * self.S[:, 0]             # (k, nc, N)
            for j in range(1, q.shape[1]):
                travel += q[:, None, j] * self.S[:, j]
            tire = np.abs(q[:, self.wheel_cols] - road)      # bilateral tires
            rows = ((np.abs(travel) > self.travel_limit).any(axis=1)
                    | (tire > self.tire_limit).any(axis=1))
            if self.angle_cols:
                rows |= (np.abs(q[:, self.angle_cols]) > ANGLE_LIMIT).any(axis=1)
        out: dict[int, str] = {}
        failed = (~finite | rows).any(axis=0) & alive
        for i in np.flatnonzero(failed):
            j_nan = int(np.argmax(~finite[:, i])) if not finite[:, i].all() else len(finite)
            j = int(np.argmax(rows[:, i])) if rows[:, i].any() else len(finite)
            if j_nan <= j:
                out[int(i)] = (f"the simulation diverged (non-finite state) at t = "
                               f"{t[k0 + j_nan]:.4g} s")
            else:
                out[int(i)] = self.limits[i].message(q[j, :, i], travel[j, :, i],
                                                     tire[j, :, i], float(t[k0 + j]))
        return out


def _result(car: _Car, qpos, qvel, u, u_cmd, acc) -> SimResult:
    """The SimResult of one car, every field as simulate fills it."""
    a, lay = car.args, car.lay
    qpos, qvel = np.ascontiguousarray(qpos), np.ascontiguousarray(qvel)
    k_t = np.array([c.tire_stiffness for c in lay.corners])
    c_t = np.array([c.tire_damping for c in lay.corners])
    free = WHEEL_RADIUS + lay.static_tire_load / k_t
    tire_len = WHEEL_RADIUS + qpos @ lay.W.T - car.road_z
    tire_load = k_t * (free - tire_len) - c_t * (qvel @ lay.W.T - car.road_zdot)
    sig = Signals(
        t=car.t, s_cg=car.s_cg, qpos=qpos, qvel=qvel, road_z=car.road_z,
        road_zdot=car.road_zdot, u=np.ascontiguousarray(u), u_cmd=np.ascontiguousarray(u_cmd),
        body_acc={b: acc[:, i].copy() for i, b in enumerate(lay.body_dofs)},
        tire_load=tire_load, wheel_off_ground=np.zeros((car.n, lay.n_corners), dtype=bool),
    )
    rec = RunRecord(lay, (*lay.state_maps(), lay.road_map()), car.ctrl, a.plant, a.speed,
                    car.dt, car.every, RunLabel(a.scenario.name, a.opts, a.road))
    return build_result(sig, rec)


# ------------------------------------------------------------------------------ public
def simulate_linear(args: RunArgs, ctrl, control_every: int) -> SimResult:
    """One run on the linear engine: what :func:`halfcar_mj.simulate.simulate` returns.

    Parameters
    ----------
    args : RunArgs
        The resolved run (:func:`halfcar_mj.simulate.resolve_args`).
    ctrl : Controller
        The built controller (prepared and reset here, as simulate does).
    control_every : int
        Physics steps per control step (>= 1).

    Returns
    -------
    SimResult
        Every field simulate fills; accelerations as MuJoCo's sensors report
        them (``z_c_acc`` without gravity), ``u`` after the clip and the lag,
        ``qpos``/``qvel`` in MuJoCo's joint coordinates.

    Raises
    ------
    ParameterError
        A run the engine cannot represent (the reason of :func:`linear_refusal`),
        or what simulate refuses before its loop (road coverage, memory, an
        unstable Euler step or closed loop).
    SimulationError
        The state became non-finite or left the vehicle's physical bounds.
    """
    res = _run([_plan(args, ctrl, control_every)])[0]
    if isinstance(res, SimulationError):
        raise res
    return res


def simulate_linear_many(items: Sequence) -> list:
    """Many runs stepped together, vectorised over cars in numpy.

    Parameters
    ----------
    items : sequence of (RunArgs, Controller, int)
        ``(args, ctrl, control_every)`` per run, as :func:`simulate_linear`
        takes them; all of one vehicle class, one number of steps, one timestep
        and one control period. A controller instance given in several runs is
        deep-copied for each after the first.

    Returns
    -------
    list of SimResult or RunFailure
        In the order of ``items``; entry i equals ``simulate_linear(*items[i])``
        (tested to 1e-12 relative), or is a
        :class:`halfcar_mj.batch.RunFailure` where it would raise
        SimulationError (the other cars go on).

    Raises
    ------
    ParameterError
        An item that is not a (RunArgs, controller, int) triple, a run the
        engine refuses (the message starts with ``items[i]:``), runs that do
        not share vehicle class, steps, timestep and control period, or
        results that together would need more than
        :data:`halfcar_mj.simulate.MAX_RUN_BYTES` bytes.
    """
    if isinstance(items, (str, bytes)) or not isinstance(items, Sequence):
        raise ParameterError(f"items must be a list of (RunArgs, controller, control_every), "
                             f"got {type(items).__name__}")
    if not items:
        return []
    # The results' memory, before any run is planned (and its road arrays allocated).
    need = 0
    for i, item in enumerate(items):
        if not (isinstance(item, (tuple, list)) and len(item) == 3
                and isinstance(item[0], RunArgs)):
            raise ParameterError(f"items[{i}] must be (RunArgs, controller, control_every), "
                                 f"got {type(item).__name__}")
        steps = item[0].duration / item[0].opts.timestep
        if math.isfinite(steps):
            need += 8 * int(round(steps)) * _floats_per_step(layout(item[0].plant))
    if need > MAX_RUN_BYTES:
        raise ParameterError(
            f"the {len(items)} runs need about {need / 2**30:.1f} GiB (limit "
            f"{MAX_RUN_BYTES / 2**30:.0f} GiB): step fewer runs at once")
    cars: list[_Car] = []
    seen: set[int] = set()
    cache: dict = {}
    for i, (args, ctrl, every) in enumerate(items):
        if id(ctrl) in seen:
            ctrl = copy.deepcopy(ctrl)
        seen.add(id(ctrl))
        try:
            cars.append(_plan(args, ctrl, every, cache))
        except ParameterError as exc:
            raise ParameterError(f"items[{i}]: {exc}") from None
    first = cars[0]
    key = (type(first.args.plant), first.n, first.dt, first.every)
    for i, c in enumerate(cars):
        if (type(c.args.plant), c.n, c.dt, c.every) != key:
            raise ParameterError(
                f"items[{i}] must match items[0] in vehicle class, steps, timestep and control "
                f"period {key[0].__name__}, {key[1]}, {key[2]:g} s, {key[3]}; got "
                f"{type(c.args.plant).__name__}, {c.n}, {c.dt:g} s, {c.every}")
    out = []
    for i, res in enumerate(_run(cars)):
        if isinstance(res, SimulationError):
            name = getattr(cars[i].ctrl, "name", type(cars[i].ctrl).__name__)
            out.append(RunFailure(i, str(res), name))
        else:
            out.append(res)
    return out

