"""Many runs at once: :func:`simulate_many` steps them together on ``mujoco.batch``.

Each run is a dict of :func:`halfcar_mj.simulate.simulate`'s keyword arguments,
for any vehicle; the result of run ``i`` equals ``simulate(**runs[i])``:
bit-identical in every case tested (mujoco.batch steps each car as mj_step does,
and the stacked feedback products run the same BLAS gemv per car as simulate's
``ndarray.dot``); the promise is 1e-12 relative.

How it works
------------
* Every run is resolved and planned by the same functions :func:`simulate` uses
  (:func:`~halfcar_mj.simulate.resolve_args`, :func:`~halfcar_mj.simulate.plan`:
  stability check, road arrays, initial state, ``prepare(ctx)`` then ``reset``).
  Its model is compiled from :func:`halfcar_mj.model.build_spec` without the
  display textures (sky, asphalt): they take most of a compile and no part of
  the dynamics reads them.
* Runs of one vehicle type, model options, length and control period form a
  group; a group is stepped in chunks of up to ``batch_size`` cars by one
  :class:`mujoco.batch.Batch` on one model, the per-car parameters through
  ``Batch.expand``. Roads go in through the cars' mocap positions and the tire
  damping through ``qfrc_applied``, both precomputed for every step.
* Linear controllers (an ``obs_gain``) are one stacked product per control step
  for all of them; the fuzzy PD controllers are one compiled call per rule base;
  any other controller is called per car with its own observation (its first
  command checked as simulate checks it).
* A car that diverges (MuJoCo's bad-value warnings, a non-finite state) or leaves
  the physical bounds comes back as a :class:`RunFailure`; the other cars go on.
"""

from __future__ import annotations

import copy
import inspect
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import mujoco
import mujoco.batch
import numpy as np

from halfcar_mj import _checks
from halfcar_mj.controllers.fuzzy import FuzzyPDController, _controller_forces_many
from halfcar_mj.errors import HalfcarError, ParameterError, SimulationError
from halfcar_mj.model import Vehicle, build_spec
from halfcar_mj.simulate import (
    _DIVERGENCE_WARNINGS,
    CHECK_EVERY,
    STATE_SPEC,
    Plan,
    RunArgs,
    SimResult,
    _Bounds,
    _check_command,
    _control_every,
    _count_only,
    make_controller,
    plan,
    resolve_args,
    simulate,
)
from halfcar_mj.vehicles import layout

__all__ = ["MEMORY_LIMIT", "RunFailure", "simulate_many"]

#: Largest memory (bytes) simulate_many may plan for its results and work arrays.
MEMORY_LIMIT = 8 * 2**30
#: Keyword arguments a run may hold (those of simulate).
RUN_KEYS: tuple[str, ...] = tuple(inspect.signature(simulate).parameters)

_ROW_FIELDS = ("qpos", "qvel", "act", "ctrl", "mocap_pos")
_INTEGRATION = mujoco.mjtState.mjSTATE_INTEGRATION


@dataclass(frozen=True)
class RunFailure:
    """A run of :func:`simulate_many` that failed; it stands in place of its SimResult.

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
class _Car:
    """One run in a chunk: its index, resolved arguments and plan."""

    index: int
    args: RunArgs
    every: int
    plan: Plan


def _resolve(index: int, run, cache: dict) -> tuple[RunArgs, int, int]:
    """A run's RunArgs, its steps and control period (no compile); errors name runs[i].

    ``cache`` keeps scenarios loaded by name and their roads within one call (both
    are deterministic), so a TOML is parsed and a road built once.
    """
    from halfcar_mj.scenario import load_scenario

    if not isinstance(run, Mapping):
        raise ParameterError(f"runs[{index}] must be a dict of simulate's arguments, "
                             f"got {type(run).__name__}")
    unknown = sorted(set(run) - set(RUN_KEYS))
    if unknown:
        raise ParameterError(f"runs[{index}]: unknown argument {unknown[0]!r}; "
                             f"expected one of {list(RUN_KEYS)}")
    try:
        kw = dict(run)
        name = kw.get("scenario", "seed")
        if isinstance(name, str):
            if ("scenario", name) not in cache:
                sc = load_scenario(name)
                cache[("scenario", name)] = (sc, sc.road())
            kw["scenario"], road = cache[("scenario", name)]
            if kw.get("road") is None:
                kw["road"] = road
        a = resolve_args(**kw)
        dt = float(a.opts.timestep)
        every = _control_every(a.control_dt, dt)
        n = int(round(a.duration / dt))
    except HalfcarError as exc:
        raise type(exc)(f"runs[{index}]: {exc}") from None
    return a, n, every


def _compile(plant, road, opts) -> mujoco.MjModel:
    """build_model without the display textures (same dynamics, a fraction of the time)."""
    spec = build_spec(plant, road, opts)
    for material in spec.materials:
        material.textures = [""] * len(material.textures)
    for texture in list(spec.textures):
        spec.delete(texture)
    return spec.compile()


def _is_fuzzy(ctrl) -> bool:
    return isinstance(ctrl, FuzzyPDController) and (
        type(ctrl).__call__ is FuzzyPDController.__call__)


def _build(index: int, a: RunArgs, every: int, designs: dict, used: set) -> _Car:
    """Build one run's controller, model and plan, as simulate does.

    ``designs`` caches controllers built by name within one call (the design is
    deterministic); a controller with state or a ``prepare`` that is already
    used by another run is deep-copied, so runs never share state.
    """
    try:
        ctrl = None
        key = None
        if isinstance(a.controller, str):
            try:
                key = (a.controller, a.design, tuple(sorted(a.options.items())))
                hash(key)
            except TypeError:  # unhashable option values: no sharing
                key = None
            ctrl = designs.get(key) if key is not None else None
        if ctrl is None:
            ctrl = make_controller(a)
            if key is not None:
                designs[key] = ctrl
        shared_ok = getattr(ctrl, "obs_gain", None) is not None or _is_fuzzy(ctrl)
        if id(ctrl) in used and not shared_ok:
            ctrl = copy.deepcopy(ctrl)
        used.add(id(ctrl))
        car = Vehicle(_compile(a.plant, a.road, a.opts), a.plant)
        p = plan(car, ctrl, a.speed, a.duration, a.x0, a.scenario.s_start, every, a.road)
        return _Car(index, a, every, p)
    except HalfcarError as exc:
        raise type(exc)(f"runs[{index}]: {exc}") from None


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


# -------------------------------------------------------------------------------- run
def simulate_many(
    runs: Sequence[Mapping],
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
        ``speed``, ``x0``); any mix of them and of vehicles. A controller
        instance with state given in several runs is deep-copied for each.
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
        or is a :class:`RunFailure` where simulate would raise SimulationError
        (divergence, physical bounds) or the controller's first command is bad.

    Raises
    ------
    ParameterError
        If a run's arguments are invalid (the message starts with ``runs[i]:``),
        including those simulate refuses before its loop (road coverage, unstable
        Euler step), or if the results would need more than :data:`MEMORY_LIMIT`
        bytes (checked before anything is allocated).
    """
    if isinstance(runs, (str, bytes, Mapping)) or not isinstance(runs, Sequence):
        raise ParameterError(f"runs must be a list of dicts of simulate's arguments, "
                             f"got {type(runs).__name__}")
    nthread = 0 if threads is None else _checks.integer("threads", threads, low=1)
    batch_size = _checks.integer("batch_size", batch_size, low=1)
    cache: dict = {}
    resolved = [_resolve(i, run, cache) for i, run in enumerate(runs)]
    _check_memory(resolved, batch_size)

    groups: dict[tuple, list[int]] = {}
    for i, (a, n, every) in enumerate(resolved):
        groups.setdefault((type(a.plant), a.opts, n, every), []).append(i)
    results: list[SimResult | RunFailure | None] = [None] * len(resolved)
    designs: dict = {}
    used: set = set()
    for members in groups.values():
        for start in range(0, len(members), batch_size):
            cars = [_build(i, resolved[i][0], resolved[i][2], designs, used)
                    for i in members[start : start + batch_size]]
            by_shape: dict[tuple, list[_Car]] = {}  # e.g. an anti-roll bar or not
            for c in cars:
                by_shape.setdefault(_shape(c.plan.car.model), []).append(c)
            for chunk in by_shape.values():
                for c, res in zip(chunk, _run_chunk(chunk, nthread)):
                    results[c.index] = res
    return results  # type: ignore[return-value]


def _shape(m: mujoco.MjModel) -> tuple:
    return tuple(_field(m, name).shape for name in _MODEL_FIELDS)


def _check_memory(resolved: list, batch_size: int) -> None:
    """Refuse, before allocating, runs whose results and work arrays exceed MEMORY_LIMIT."""
    steps, work = 0, []
    for a, n, _ in resolved:
        lay = layout(a.plant)
        # Results (about 3 copies of the joint and per-corner columns) and the plan's and
        # chunk's work rows (state row, sensors, mocap, applied forces): float64 each.
        per_step = 8 * (3 * (2 * lay.nq + 14 * lay.n_corners)
                        + 3 * (2 * lay.nq + 2 * lay.n_corners + 6 * (lay.n_corners + 1)))
        steps += n
        work.append(per_step * n)
    need = sum(work) + sum(sorted(work, reverse=True)[:batch_size])
    if need > MEMORY_LIMIT:
        raise ParameterError(
            f"runs: {len(resolved)} runs of {steps} steps in all need about {need / 1e9:.1f} GB "
            f"(limit {MEMORY_LIMIT / 1e9:.1f} GB); pass fewer or shorter runs per call")


def _run_chunk(cars: list[_Car], nthread: int,
               timing: dict | None = None) -> list[SimResult | RunFailure]:
    """Step one chunk of cars (same model structure, length and control period).

    ``timing``, if given, receives the seconds spent in the time loop ("loop").
    """
    plans = [c.plan for c in cars]
    m0 = plans[0].car.model
    nc, n, every = len(plans), plans[0].n, cars[0].every
    batch = mujoco.batch.Batch(m0, nc, nthread)
    _expand_models(batch, m0, [p.car.model for p in plans], range(nc))
    state = batch.state
    init = np.empty(mujoco.mj_stateSize(m0, _INTEGRATION))
    if state.shape[1] != init.size:
        raise RuntimeError(f"mujoco.batch state rows have {state.shape[1]} numbers, "
                           f"mj_stateSize(INTEGRATION) is {init.size}")
    for c, p in enumerate(plans):  # each plan left its car at the initial state
        mujoco.mj_getState(p.car.model, p.car.data, init, _INTEGRATION)
        state[c] = init
    sensordata = batch.bind("sensordata")

    offs = _offsets(m0, _INTEGRATION)
    sel = np.concatenate([
        offs[f] + np.arange(mujoco.mj_stateSize(m0, mujoco.batch._STATE_FIELDS[f]))
        for f in _ROW_FIELDS])
    ctrl_cols = offs["ctrl"] + np.arange(m0.nu)
    ns = sel.size
    # Road writes per step: simulate writes every mocap (and applied-force) column; step
    # k = 0 does so here, later steps only the columns that change (mj_step keeps them).
    mocap_cols, mocap_vals = _varying(offs["mocap_pos"] + np.arange(3 * m0.nmocap),
                                      [p.mocap.reshape(n, -1) for p in plans], state,
                                      slice(None))
    qfrc_ids = np.array([c for c, p in enumerate(plans) if p.qfrc is not None], dtype=int)
    qfrc_rows = slice(None) if qfrc_ids.size == nc else qfrc_ids[:, None]
    qfrc_cols, qfrc_vals = (_varying(offs["qfrc_applied"] + np.arange(m0.nv),
                                     [plans[c].qfrc for c in qfrc_ids], state, qfrc_rows)
                            if qfrc_ids.size else (None, None))

    # Controllers: linear (one stacked product), fuzzy (one call per rule base), others.
    lin = np.array([c for c, p in enumerate(plans) if p.state_gain is not None], dtype=int)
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
            fuzzy.setdefault((p.ctrl._fpack.tobytes(), p.ctrl._ipack.tobytes()), []).append(c)
        else:
            others.append(c)
    fuzzy_groups = []
    for ids in fuzzy.values():
        ids = np.array(ids)
        ctrls = [plans[c].ctrl for c in ids]
        fuzzy_groups.append((
            ids, np.stack([plans[c].obs_map for c in ids]),
            np.stack([f._e_idx for f in ctrls]), np.stack([f._de_idx for f in ctrls]),
            np.stack([f._scales for f in ctrls]), ctrls[0]._fpack, ctrls[0]._ipack,
            np.empty((ids.size, m0.nu)), np.empty((ids.size, plans[ids[0]].obs.size, 1))))

    rows = np.zeros((n + 1, nc, ns))
    sensors = np.zeros((n, nc, m0.nsensordata))
    alive = np.ones(nc, dtype=bool)
    errors: dict[int, str] = {}
    bounds = [_Bounds(p.car, p.car.model, STATE_SPEC) for p in plans]
    t = plans[0].t
    ids_arg = None

    def fail(c: int, message: str) -> None:
        nonlocal ids_arg
        errors[c] = message
        alive[c] = False
        ids_arg = np.flatnonzero(alive)
        if c in others:
            others.remove(c)

    previous_handler = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(_count_only)
    t_loop = time.perf_counter()
    try:
        for k0 in range(0, n, CHECK_EVERY):
            for k in range(k0, min(k0 + CHECK_EVERY, n)):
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
                    for ids, maps, e_idx, de_idx, scales, fp, ip, out, obs in fuzzy_groups:
                        np.matmul(maps, row[ids, :, None], out=obs)
                        _controller_forces_many(obs[:, :, 0], e_idx, de_idx, scales, fp, ip,
                                                out)
                        state[ids[:, None], ctrl_cols[None, :]] = out
                    for c in list(others):
                        p = plans[c]
                        p.obs_map.dot(row[c], p.obs)
                        if k == 0:
                            try:
                                state[c, ctrl_cols] = _check_command(p.ctrl, p.ctrl(p.obs),
                                                                     m0.nu)
                            except ParameterError as exc:
                                fail(c, str(exc))
                        else:
                            state[c, ctrl_cols] = p.ctrl(p.obs)
                if ids_arg is not None and ids_arg.size == 0:
                    break
                try:
                    batch.step(ids_arg)
                except mujoco.batch.SimulationError as exc:
                    for c in exc.ids:
                        fail(int(c), "the simulation diverged: MuJoCo error "
                             f"{batch.error(int(c))}")
                sensors[k] = sensordata
            k1 = k + 1
            warning = batch.warning
            for c in np.flatnonzero(alive):
                message = _diverged(warning[c], rows[k0:k1, c])
                if not message:
                    try:
                        bounds[c].check(rows[:, c], k0, k1, t)
                    except SimulationError as exc:
                        message = str(exc)
                if message:
                    fail(int(c), message)
            if not alive.any():
                break
        np.take(state, sel, axis=1, out=rows[n])
    finally:
        mujoco.set_mju_user_warning(previous_handler)
    if timing is not None:
        timing["loop"] = time.perf_counter() - t_loop

    warning = batch.warning
    out: list[SimResult | RunFailure] = []
    for c, (car, p) in enumerate(zip(cars, plans)):
        message = errors.get(c) or _diverged(warning[c], rows[:, c])
        if message:
            out.append(RunFailure(car.index, message, getattr(p.ctrl, "name",
                                                              type(p.ctrl).__name__)))
            continue
        a = car.args
        out.append(p.result(np.ascontiguousarray(rows[:, c]), sensors[:, c].copy(),
                            a.scenario.name, a.opts, a.road))
    return out


def _varying(cols: np.ndarray, per_car: list[np.ndarray], state: np.ndarray,
             rows) -> tuple[np.ndarray, np.ndarray]:
    """Write step 0 of per-car (n, len(cols)) values into state[rows, cols]; return the
    columns that change later and their values (n, cars, changing)."""
    vals = np.stack(per_car, axis=1)
    state[rows, cols] = vals[0]
    changing = np.flatnonzero((vals != vals[:1]).any(axis=(0, 1)))
    return cols[changing], np.ascontiguousarray(vals[:, :, changing])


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
