"""Many runs at once: :func:`simulate_many` steps them together on ``mujoco.batch``.

Each run is a dict of :func:`halfcar_mj.simulate.simulate`'s keyword arguments;
the result of run ``i`` equals ``simulate(**runs[i])``: bit-identical in every
case tested (mujoco.batch steps each car as mj_step does, and the stacked feedback
products run the same BLAS gemv per car as simulate's ``ndarray.dot``); the
promise is 1e-12 relative.

How it works
------------
* Every run is prepared exactly as :func:`~halfcar_mj.simulate.simulate` prepares
  it: scenario, controller, model, the road under the wheels, the initial state.
  Its model is compiled from :func:`halfcar_mj.model.build_spec` without the
  display textures (sky, asphalt): they take ~90 % of a compile (14 ms -> 1.8 ms)
  and no part of the dynamics reads them.
* Runs of one vehicle type, model options, length and control period form a
  group; a group is stepped in chunks of up to ``batch_size`` cars by one
  :class:`mujoco.batch.Batch`, each car on its own compiled model
  (``Batch.set_models``: per-car parameters, exactly as compiled). Roads go in
  through the cars' mocap positions and the tire damping through
  ``qfrc_applied``, both precomputed for every step as in ``simulate``.
* Linear controllers (an ``obs_gain``) are one stacked product per control step
  for all of them; the fuzzy PD controllers are one compiled call per rule base;
  any other controller is called per car with its own observation.
* A car that diverges (MuJoCo's bad-value warnings, or a non-finite state) comes
  back as a :class:`RunFailure`; the other cars go on.
"""

from __future__ import annotations

import copy
import inspect
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import mujoco
import mujoco.batch
import numba
import numpy as np

from halfcar_mj.controllers import make
from halfcar_mj.controllers.base import OBS_SIZE
from halfcar_mj.controllers.fuzzy import FuzzyPDController, _infer, _work_size
from halfcar_mj.errors import HalfcarError, ParameterError
from halfcar_mj.model import HalfCar, build_spec
from halfcar_mj.params import VehicleParams
from halfcar_mj.simulate import (
    _DIVERGENCE_WARNINGS,
    SimResult,
    _control_every,
    _count_only,
    _result,
    simulate,
)

__all__ = ["MEMORY_LIMIT", "RunFailure", "simulate_many"]

#: Largest memory (bytes) simulate_many may plan for its results and work arrays.
MEMORY_LIMIT = 8 * 2**30
#: Keyword arguments a run may hold (those of simulate).
RUN_KEYS: tuple[str, ...] = tuple(inspect.signature(simulate).parameters)

# The row simulate records per step: mj_getState with this spec.
_ROW_SPEC = (mujoco.mjtState.mjSTATE_QPOS | mujoco.mjtState.mjSTATE_QVEL
             | mujoco.mjtState.mjSTATE_ACT | mujoco.mjtState.mjSTATE_CTRL
             | mujoco.mjtState.mjSTATE_MOCAP_POS)
_ROW_FIELDS = ("qpos", "qvel", "act", "ctrl", "mocap_pos")
_INTEGRATION = mujoco.mjtState.mjSTATE_INTEGRATION


@dataclass(frozen=True)
class RunFailure:
    """A run of :func:`simulate_many` that diverged; it stands in place of its SimResult.

    Attributes
    ----------
    index : int
        Position of the run in ``runs``.
    error : str
        What went wrong (the message :func:`simulate` would raise).
    controller : str
        Name of the run's controller.
    """

    index: int
    error: str
    controller: str = ""

    @property
    def failed(self) -> bool:
        """Always True (a :class:`SimResult` has no such attribute)."""
        return True


# ---------------------------------------------------------------------------- prepare
@dataclass
class _Setup:
    """One run's resolved arguments (mirrors the top of simulate.simulate)."""

    index: int
    controller: Any
    controller_options: dict
    design_params: Any
    plant: VehicleParams
    opts: Any
    road: Any
    speed: float
    duration: float
    x0: np.ndarray
    s_start: float
    control_dt: float | None
    scenario: Any
    n: int
    every: int


def _resolve(index: int, run: Any, cache: dict | None = None) -> _Setup:
    """Check a run's arguments and resolve them against its scenario (no compile).

    ``cache`` keeps scenarios loaded by name and their roads within one call
    (both are deterministic), so a TOML is parsed and a road built once.
    """
    from halfcar_mj.scenario import load_scenario

    cache = {} if cache is None else cache

    if not isinstance(run, Mapping):
        raise ParameterError(f"runs[{index}] must be a dict of simulate's arguments, "
                             f"got {type(run).__name__}")
    unknown = sorted(set(run) - set(RUN_KEYS))
    if unknown:
        raise ParameterError(f"runs[{index}]: unknown argument {unknown[0]!r}; "
                             f"expected one of {list(RUN_KEYS)}")
    try:
        r = {k: run.get(k, p.default) for k, p in inspect.signature(simulate).parameters.items()}
        named = isinstance(r["scenario"], str)
        sc = cache.get(("scenario", r["scenario"])) if named else None
        if sc is None:
            sc = load_scenario(r["scenario"])
            if named:
                cache[("scenario", r["scenario"])] = sc
        plant = sc.vehicle if r["params"] is None else r["params"]
        if not isinstance(plant, VehicleParams):
            raise ParameterError(f"params must be a VehicleParams, got {type(plant).__name__}")
        opts = sc.model if r["model_options"] is None else r["model_options"]
        road = r["road"]
        if road is None:
            road = cache.get(("road", id(sc))) if named else None
            if road is None:
                road = sc.road()
                if named:
                    cache[("road", id(sc))] = road
        speed = sc.speed if r["speed"] is None else float(r["speed"])
        if not (math.isfinite(speed) and speed >= 0):
            raise ParameterError(f"speed must be a finite number >= 0 m/s, got {speed!r}")
        duration = sc.duration if r["duration"] is None else r["duration"]
        if isinstance(duration, bool) or not isinstance(duration, (int, float)) or not (
            math.isfinite(duration) and duration > 0
        ):
            raise ParameterError(f"duration must be a finite number > 0 s, got {duration!r}")
        x0 = np.asarray(sc.x0 if r["x0"] is None else r["x0"], dtype=float)
        if x0.shape != (8,) or not np.all(np.isfinite(x0)):
            raise ParameterError(
                f"x0 must be 8 finite numbers (Table 1 state), found shape {x0.shape}")
        if not isinstance(r["controller"], str) and r["controller_options"]:
            raise ParameterError("controller_options apply to a controller given by name only")
        dt = float(opts.timestep)
        every = _control_every(sc.control_dt if r["control_dt"] is None else r["control_dt"], dt)
        n = int(round(duration / dt))
        if n < 2:
            raise ParameterError(
                f"duration ({duration}) must span at least 2 timesteps of {dt} s")
    except HalfcarError as exc:
        raise type(exc)(f"runs[{index}]: {exc}") from None
    return _Setup(index, r["controller"], r["controller_options"] or {}, r["design_params"],
                  plant, opts, road, speed, duration, x0, sc.s_start, r["control_dt"], sc, n,
                  every)


def _compile(plant: VehicleParams, road, opts) -> mujoco.MjModel:
    """build_model without the display textures (same dynamics, an eighth of the time)."""
    spec = build_spec(plant, road, opts)
    for material in spec.materials:
        material.textures = [""] * len(material.textures)
    for texture in list(spec.textures):
        spec.delete(texture)
    return spec.compile()


@dataclass
class _Plan:
    """Everything simulate.run computes before its loop, for one car."""

    setup: _Setup | None
    car: HalfCar
    ctrl: Any
    t: np.ndarray
    s_cg: np.ndarray
    road_z: np.ndarray
    road_zdot: np.ndarray
    mocap_cols: np.ndarray   # columns of the state row the per-step road writes go to
    mocap_vals: np.ndarray   # (n, len(mocap_cols)) their values
    qfrc_cols: np.ndarray
    qfrc_vals: np.ndarray | None  # (n, len(qfrc_cols)) or None when the tires are undamped
    init_row: np.ndarray     # mjSTATE_INTEGRATION row at t = 0
    obs_map: np.ndarray      # (OBS_SIZE, ns): obs = obs_map @ row
    state_gain: np.ndarray | None  # (nu, ns): u = state_gain @ row (linear controllers)


def _build(setup: _Setup, designs: dict) -> _Plan:
    """Build one run's controller, model and pre-loop plan, as simulate and run do.

    ``designs`` caches controllers built by name within one simulate_many call:
    the design is deterministic, so runs with the same name, design plant and
    options share one (a controller called per car is copied in _run_chunk).
    """
    try:
        if isinstance(setup.controller, str):
            options = dict(setup.scenario.controller_options.get(setup.controller, {}))
            options.update(setup.controller_options)
            design = setup.design_params or setup.plant
            try:
                key = (setup.controller, design, tuple(sorted(options.items())))
                hash(key)
            except TypeError:  # unhashable option values: no sharing
                key = None
            ctrl = designs.get(key) if key is not None else None
            if ctrl is None:
                ctrl = make(setup.controller, design, **options)
                if key is not None:
                    designs[key] = ctrl
        else:
            ctrl = setup.controller
        model = _compile(setup.plant, setup.road, setup.opts)
        car = HalfCar(model, setup.plant)
        plan = _plan(car, setup.n, setup.speed, setup.s_start, setup.x0, ctrl)
        plan.setup = setup
        return plan
    except HalfcarError as exc:
        raise type(exc)(f"runs[{setup.index}]: {exc}") from None


def _plan(car: HalfCar, n: int, speed: float, s_start: float, x0: np.ndarray, ctrl) -> _Plan:
    """The pre-loop part of simulate.run, step for step, for n steps (ctrl may be None)."""
    m, d = car.model, car.data
    dt = float(m.opt.timestep)
    t = np.arange(n) * dt
    s_cg = s_start + speed * t
    axle_s = s_cg[:, None] + car.axle_x[None, :]
    lo, hi = float(axle_s.min()), float(axle_s.max())
    if lo < car.road.s[0] - 1e-9 or hi > car.road.s[-1] + 1e-9:
        raise ParameterError(
            f"the road covers s = {car.road.s[0]:g}..{car.road.s[-1]:g} m but the wheels travel "
            f"s = {lo:g}..{hi:g} m; use a longer road (length), a shorter duration or a lower speed"
        )
    road_z = car.road.height(axle_s)
    road_zdot = speed * car.road.slope(axle_s)

    # Columns of the integration row written every step: carrier x, road points x and z.
    mocap0 = _offsets(m, _INTEGRATION)["mocap_pos"]
    cols = [mocap0 + 3 * car.carrier_mocap]
    cols += [mocap0 + 3 * int(i) for i in car.road_mocap]
    cols += [mocap0 + 3 * int(i) + 2 for i in car.road_mocap]
    mocap_vals = np.empty((n, len(cols)))
    mocap_vals[:, 0] = s_cg
    mocap_vals[:, 1 : 1 + len(car.road_mocap)] = axle_s
    mocap_vals[:, 1 + len(car.road_mocap) :] = road_z
    qfrc0 = _offsets(m, _INTEGRATION)["qfrc_applied"]
    qfrc_cols = qfrc0 + car.dof_adr[2:]
    damped = bool(np.any(car.tire_damping))
    qfrc_vals = car.tire_damping * road_zdot if damped else None

    car.reset(s_start)
    car.place(s_start, road_z[0], road_zdot[0])
    car.set_state(x0, road_z[0])
    mujoco.mj_forward(m, d)
    if ctrl is not None:
        ctrl.reset()
    init_row = np.empty(mujoco.mj_stateSize(m, _INTEGRATION))
    mujoco.mj_getState(m, d, init_row, _INTEGRATION)

    ns = mujoco.mj_stateSize(m, _ROW_SPEC)
    mocap_col = m.nq + m.nv + m.na + m.nu
    obs_map = np.zeros((OBS_SIZE, ns))
    obs_map[0:4, car.qpos_adr] = car.P
    obs_map[4:8, m.nq + car.dof_adr] = car.V
    obs_map[8:10, car.qpos_adr] = car.V[0:2]
    obs_map[2, mocap_col + 3 * car.road_mocap[0] + 2] = -1.0
    obs_map[3, mocap_col + 3 * car.road_mocap[1] + 2] = -1.0
    gain = getattr(ctrl, "obs_gain", None)
    state_gain = None
    if gain is not None:
        state_gain = np.ascontiguousarray(-np.asarray(gain, dtype=float) @ obs_map)
    return _Plan(None, car, ctrl, t, s_cg, road_z, road_zdot, np.array(cols), mocap_vals,
                 qfrc_cols, qfrc_vals, init_row, obs_map, state_gain)


_MODEL_FIELDS = tuple(sorted(mujoco.batch.MODEL_FIELDS))


def _field(m: mujoco.MjModel, name: str) -> np.ndarray:
    return np.asarray(getattr(m.opt, name[4:]) if name.startswith("opt.") else getattr(m, name))


def _expand_models(batch, base: mujoco.MjModel, models: Sequence[mujoco.MjModel],
                   ids: Sequence[int]) -> None:
    """Give simulations ``ids`` every model field in which ``models`` differ from ``base``.

    The models are compiled from one spec, so the fields have one shape; copying
    every differing field (derived constants included) makes simulation i step
    exactly as on models[i]. Per-car fields on one shared model cost no more
    than the shared model itself, where ``Batch.set_models`` with one model per car
    measured 2.3x slower (each step reads its own ~90 kB model).
    The heightfield data is not a batch field: it is display only.
    """
    for name in _MODEL_FIELDS:
        ref = _field(base, name)
        if ref.size == 0:
            continue
        ref_bytes = ref.tobytes()
        values = [_field(m, name) for m in models]
        same = [v.shape == ref.shape and v.tobytes() == ref_bytes for v in values]
        if all(same) and batch.expanded(name) is None:
            continue
        for i, v in zip(ids, values):
            if v.shape != ref.shape:
                raise RuntimeError(f"model field {name} has shape {v.shape} in run {i} "
                                   f"but {ref.shape} in the batch's model")
        per_car = batch.expand(name)
        for i, v in zip(ids, values):
            per_car[i] = v


def _offsets(m: mujoco.MjModel, spec: int) -> dict[str, int]:
    """Column where each state component starts in a row of ``spec`` (MuJoCo's order)."""
    out, col = {}, 0
    for name, bit in mujoco.batch._STATE_FIELDS.items():
        if spec & bit:
            out[name] = col
            col += mujoco.mj_stateSize(m, bit)
    return out


# --------------------------------------------------------------------- fuzzy, all cars
@numba.njit(cache=True, error_model="numpy")
def _fuzzy_forces_many(obs, ctl, fp, ip, out):  # pragma: no cover - compiled
    """fuzzy._controller_forces for many cars: row c of ctl is car c's ``_ctl``."""
    work = np.empty(_work_size(ip))
    for c in range(obs.shape[0]):
        for a in range(2):
            e = obs[c, int(ctl[c, a])] * ctl[c, 6]
            rate = obs[c, int(ctl[c, 2 + a])]
            if ctl[c, 4 + a] >= 0.0:
                rate = rate - obs[c, int(ctl[c, 4 + a])]
            u = _infer(e, rate * ctl[c, 7], fp, ip, work)
            out[c, a] = ctl[c, 8] * u


def _is_fuzzy(ctrl) -> bool:
    return isinstance(ctrl, FuzzyPDController) and (
        type(ctrl).__call__ is FuzzyPDController.__call__)


# -------------------------------------------------------------------------------- run
def simulate_many(
    runs: Sequence[Mapping[str, Any]],
    *,
    threads: int | None = None,
    batch_size: int = 256,
) -> list[SimResult | RunFailure]:
    """Run many simulations together on ``mujoco.batch``; one result per run.

    Parameters
    ----------
    runs : sequence of dict
        Each dict holds keyword arguments of :func:`halfcar_mj.simulate.simulate`
        (``controller``, ``scenario``, ``params``, ``duration``, ``control_dt``,
        ``controller_options``, ``design_params``, ``model_options``, ``road``,
        ``speed``, ``x0``); any mix of them. A controller instance given in
        several runs is deep-copied for each, so state never leaks between runs.
    threads : int, optional
        Worker threads of each :class:`mujoco.batch.Batch` (>= 1); all CPUs when
        omitted. Results do not depend on it.
    batch_size : int, optional
        Most cars stepped by one Batch (>= 1, default 256); larger groups are
        split. It bounds the work arrays, not the results.

    Returns
    -------
    list of SimResult or RunFailure
        In the order of ``runs``; ``result[i]`` equals ``simulate(**runs[i])``,
        or is a :class:`RunFailure` if that run diverged.

    Raises
    ------
    ParameterError
        If a run's arguments are invalid (the message starts with ``runs[i]:``),
        or if the results would need more than :data:`MEMORY_LIMIT` bytes (checked
        before anything is allocated).
    """
    from halfcar_mj._checks import integer

    if isinstance(runs, (str, bytes, Mapping)) or not isinstance(runs, Sequence):
        raise ParameterError(f"runs must be a list of dicts of simulate's arguments, "
                             f"got {type(runs).__name__}")
    nthread = 0 if threads is None else integer("threads", threads, low=1)
    batch_size = integer("batch_size", batch_size, low=1)
    cache: dict = {}
    setups = [_resolve(i, run, cache) for i, run in enumerate(runs)]
    _check_memory(setups, batch_size)

    groups: dict[tuple, list[_Setup]] = {}
    for s in setups:
        groups.setdefault((type(s.plant), s.opts, s.n, s.every), []).append(s)
    results: list[SimResult | RunFailure | None] = [None] * len(setups)
    designs: dict = {}
    for members in groups.values():
        for start in range(0, len(members), batch_size):
            plans = [_build(s, designs) for s in members[start : start + batch_size]]
            for plan, res in zip(plans, _run_chunk(plans, nthread)):
                results[plan.setup.index] = res
    return results  # type: ignore[return-value]


def _check_memory(setups: list[_Setup], batch_size: int) -> None:
    """Refuse, before allocating, runs whose results and work arrays exceed MEMORY_LIMIT."""
    # Per step and run: SimResult (36 numbers for the half car) plus the chunk's work
    # rows (19 state + 13 sensor numbers); 64 float64 bounds both with margin.
    per_step = 64 * 8
    steps = sum(s.n for s in setups)
    work = sorted((s.n for s in setups), reverse=True)[:batch_size]
    need = per_step * (steps + sum(work))
    if need > MEMORY_LIMIT:
        raise ParameterError(
            f"runs: {len(setups)} runs of {steps} steps in all need about {need / 1e9:.1f} GB "
            f"(limit {MEMORY_LIMIT / 1e9:.1f} GB); pass fewer or shorter runs per call")


def _run_chunk(plans: list[_Plan], nthread: int,
               timing: dict | None = None) -> list[SimResult | RunFailure]:
    """Step one chunk of cars (same model structure, length and control period).

    ``timing``, if given, receives the seconds spent in the time loop ("loop").
    """
    m0 = plans[0].car.model
    nc, n, every = len(plans), plans[0].setup.n, plans[0].setup.every
    batch = mujoco.batch.Batch(m0, nc, nthread)
    _expand_models(batch, m0, [p.car.model for p in plans], range(nc))
    state = batch.state
    if state.shape[1] != plans[0].init_row.size:
        raise RuntimeError(f"mujoco.batch state rows have {state.shape[1]} numbers, "
                           f"mj_stateSize(INTEGRATION) is {plans[0].init_row.size}")
    for c, p in enumerate(plans):
        state[c] = p.init_row
    sensordata = batch.bind("sensordata")

    offs = _offsets(m0, _INTEGRATION)
    sel = np.concatenate([
        offs[f] + np.arange(mujoco.mj_stateSize(m0, mujoco.batch._STATE_FIELDS[f]))
        for f in _ROW_FIELDS])
    ctrl_cols = offs["ctrl"] + np.arange(m0.nu)
    ns = sel.size
    mocap_cols = plans[0].mocap_cols
    mocap_vals = np.stack([p.mocap_vals for p in plans], axis=1)  # (n, nc, ncol)
    damped = np.array([p.qfrc_vals is not None for p in plans])
    qfrc_ids = np.flatnonzero(damped)
    qfrc_cols = plans[0].qfrc_cols
    qfrc_vals = (np.stack([plans[c].qfrc_vals for c in qfrc_ids], axis=1)
                 if qfrc_ids.size else None)
    qfrc_rows = slice(None) if qfrc_ids.size == nc else qfrc_ids[:, None]

    # Controllers: linear (one stacked product), fuzzy (one call per rule base), others.
    lin = np.array([c for c, p in enumerate(plans) if p.state_gain is not None])
    gains = np.stack([plans[c].state_gain for c in lin]) if lin.size else None
    lin_rows = slice(None) if lin.size == nc else lin[:, None]
    lin_sel = slice(None) if lin.size == nc else lin
    u_lin = np.empty((lin.size, m0.nu, 1))
    fuzzy: dict[tuple, list[int]] = {}
    others: list[int] = []
    for c, p in enumerate(plans):
        if p.state_gain is not None:
            continue
        if _is_fuzzy(p.ctrl):
            key = (p.ctrl._fpack.tobytes(), p.ctrl._ipack.tobytes())
            fuzzy.setdefault(key, []).append(c)
        else:
            others.append(c)
    seen: set[int] = set()
    for c in others:  # one instance per car: state never leaks between runs
        if id(plans[c].ctrl) in seen:
            plans[c].ctrl = copy.deepcopy(plans[c].ctrl)
        seen.add(id(plans[c].ctrl))
    fuzzy_groups = []
    for ids in fuzzy.values():
        ids = np.array(ids)
        ctrl0 = plans[ids[0]].ctrl
        fuzzy_groups.append((ids, np.stack([plans[c].obs_map for c in ids]),
                             np.stack([plans[c].ctrl._ctl for c in ids]),
                             ctrl0._fpack, ctrl0._ipack, np.empty((ids.size, 2)),
                             np.empty((ids.size, OBS_SIZE, 1))))
    obs_buf = np.zeros(OBS_SIZE)

    rows = np.empty((n + 1, nc, ns))
    sensors = np.empty((n, nc, m0.nsensordata))
    alive = np.ones(nc, dtype=bool)
    errors: dict[int, str] = {}
    ids_arg = None
    previous_handler = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(_count_only)
    t_loop = time.perf_counter()
    try:
        for k in range(n):
            state[:, mocap_cols] = mocap_vals[k]
            if qfrc_vals is not None:
                state[qfrc_rows, qfrc_cols] = qfrc_vals[k]
            row = rows[k]
            np.take(state, sel, axis=1, out=row)
            if k % every == 0:
                if gains is not None:
                    # matmul runs BLAS gemv per car: the same sums as simulate's dot.
                    np.matmul(gains, row[lin_sel, :, None], out=u_lin)
                    state[lin_rows, ctrl_cols] = u_lin[:, :, 0]
                for ids, maps, ctl, fp, ip, out, obs in fuzzy_groups:
                    np.matmul(maps, row[ids, :, None], out=obs)
                    _fuzzy_forces_many(obs[:, :, 0], ctl, fp, ip, out)
                    state[ids[:, None], ctrl_cols[None, :]] = out
                for c in others:
                    plans[c].obs_map.dot(row[c], obs_buf)
                    state[c, ctrl_cols] = plans[c].ctrl(obs_buf)
            try:
                batch.step(ids_arg)
            except mujoco.batch.SimulationError as exc:
                for c in exc.ids:
                    errors[int(c)] = f"the simulation diverged: MuJoCo error {batch.error(int(c))}"
                    alive[int(c)] = False
                ids_arg = np.flatnonzero(alive)
            sensors[k] = sensordata
        np.take(state, sel, axis=1, out=rows[n])
    finally:
        mujoco.set_mju_user_warning(previous_handler)
    if timing is not None:
        timing["loop"] = time.perf_counter() - t_loop

    warning = batch.warning
    out: list[SimResult | RunFailure] = []
    ctrl_col = m0.nq + m0.nv + m0.na
    for c, p in enumerate(plans):
        name = getattr(p.ctrl, "name", type(p.ctrl).__name__)
        message = errors.get(c) or _diverged(warning[c], rows[:, c])
        if message:
            out.append(RunFailure(p.setup.index, message, name))
            continue
        states = np.ascontiguousarray(rows[:, c])
        u_cmd = states[1:, ctrl_col : ctrl_col + m0.nu]
        out.append(_result(p.car, p.ctrl, p.t, p.s_cg, states[:n], sensors[:, c].copy(), u_cmd,
                           every, p.road_z, p.road_zdot, p.setup.speed, p.setup.scenario.name,
                           p.setup.opts, p.setup.road))
    return out


def _diverged(warning: np.ndarray, states: np.ndarray) -> str:
    """simulate's divergence message for one car, or '' (warning: (mjNWARNING, 2) counters)."""
    for w in _DIVERGENCE_WARNINGS:
        lastinfo, number = int(warning[int(w), 0]), int(warning[int(w), 1])
        if number > 0:
            return (f"the simulation diverged: MuJoCo warning {w.name} ({number}x, "
                    f"last info {lastinfo}); check the parameters and the timestep")
    if not np.all(np.isfinite(states)):
        return "the simulation diverged (non-finite state)"
    return ""
