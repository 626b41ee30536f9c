"""Many runs at once: :func:`simulate_many`, a front door of the engine.

Each run is a dict of :func:`halfcar_mj.simulate.simulate`'s keyword arguments,
for any vehicle; the result of run ``i`` equals ``simulate(**runs[i])``:
bit-identical in every case tested (the kernel's compiled loop and
``mujoco.batch`` step each car as ``mj_step`` does, and the batch's stacked
feedback products are the compiled loop's sums); the promise is 1e-12 relative.

How it works
------------
* Every run is resolved and planned by the same functions :func:`simulate` uses
  (:func:`~halfcar_mj.engine.plan.resolve_args`, :func:`~halfcar_mj.engine.plan.plan`:
  stability check, road arrays, initial state, ``prepare(ctx)`` then ``reset``),
  on the engine's cached physics models and designs
  (:mod:`halfcar_mj.engine.cache`).
* Runs of one vehicle type, model options, length and control period form a
  group, stepped in chunks of up to ``batch_size`` cars. On one thread
  (``threads=1``) each car runs in the kernel's compiled single-car loop;
  otherwise a chunk steps on one :class:`mujoco.batch.Batch` (the per-car
  parameters through ``Batch.expand``; linear laws one compiled product per
  control step for all cars, fuzzy PD one compiled call per rule base, H-infinity
  and preview one compiled state-space update, any other controller called per
  car with its own observation).
* Cars with nonlinear suspension elements (``ModelOptions.suspension``) run one
  by one in the kernel's compiled single-car loop (mj_step1, the elements' forces,
  mj_step2), bit-identical to :func:`simulate`.
* ``engine = "linear"`` or ``"auto"`` sends runs to the linear engine
  (:mod:`halfcar_mj.engine.linear`, vectorised over cars), as
  :mod:`halfcar_mj.engine.proof` decides.
* A car that diverges (MuJoCo's bad-value warnings, a non-finite state) or leaves
  the physical bounds comes back as a :class:`RunFailure`; the other cars go on.
"""

from __future__ import annotations

import copy
import inspect
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from halfcar_mj import _checks
from halfcar_mj.engine import cache, kernel, linear, proof
from halfcar_mj.engine.plan import Plan, RunArgs, control_every, make_controller, plan, resolve_args
from halfcar_mj.engine.result import RunFailure, SimResult
from halfcar_mj.errors import HalfcarError, ParameterError, SimulationError
from halfcar_mj.model import Vehicle
from halfcar_mj.tire import road_key
from halfcar_mj.vehicles import layout

__all__ = ["MEMORY_LIMIT", "RunFailure", "simulate_many"]

#: Largest memory (bytes) simulate_many may plan for its results and work arrays.
MEMORY_LIMIT = 8 * 2**30
#: Keyword arguments a run may hold (those of simulate).
RUN_KEYS: tuple[str, ...] = tuple(inspect.signature(resolve_args).parameters)


# ---------------------------------------------------------------------------- prepare
@dataclass
class _Car:
    """One run in a chunk: its index, resolved arguments and plan."""

    index: int
    args: RunArgs
    every: int
    plan: Plan


def _resolve(index: int, run) -> tuple[RunArgs, int, int]:
    """A run's RunArgs, its steps and control period (no compile); errors name runs[i].

    Scenarios and their roads come from the engine's caches
    (:func:`halfcar_mj.engine.cache.scenario`, :func:`~halfcar_mj.engine.cache.road`),
    so a TOML is parsed and a road built once.
    """
    if not isinstance(run, Mapping):
        raise ParameterError(f"runs[{index}] must be a dict of simulate's arguments, "
                             f"got {type(run).__name__}")
    unknown = sorted(set(run) - set(RUN_KEYS))
    if unknown:
        raise ParameterError(f"runs[{index}]: unknown argument {unknown[0]!r}; "
                             f"expected one of {list(RUN_KEYS)}")
    try:
        kw = dict(run)
        a = resolve_args(**kw)
        dt = float(a.opts.timestep)
        every = control_every(a.control_dt, dt)
        n = int(round(a.duration / dt))
    except HalfcarError as exc:
        raise type(exc)(f"runs[{index}]: {exc}") from None
    return a, n, every


def _build(index: int, a: RunArgs, every: int, used: set) -> _Car:
    """Build one run's controller, model and plan, as simulate does.

    Controllers built by name come from the engine's design cache (one design
    per name, parameters and options; each run gets its own copy); a controller
    instance given in several runs is deep-copied for each after the first.
    """
    try:
        ctrl = make_controller(a)
        if id(ctrl) in used:
            ctrl = copy.deepcopy(ctrl)
        used.add(id(ctrl))
        car = Vehicle(cache.physics_model(a.plant, a.road, a.opts), a.plant,
                      suspension=a.opts.suspension)
        p = plan(car, ctrl, a.drive(every), a.road, options=a.opts)
        return _Car(index, a, every, p)
    except HalfcarError as exc:
        raise type(exc)(f"runs[{index}]: {exc}") from None


# -------------------------------------------------------------------------------- run
def simulate_many(
    runs: Sequence[Mapping],
    *,
    threads: int | None = None,
    batch_size: int = 256,
    engine: str = "mujoco",
    linear_tolerance: float = proof.LINEAR_TOLERANCE,
    recheck: float = proof.RECHECK_FRACTION,
    recheck_seed: int = 0,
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
    engine : {"mujoco", "linear", "auto"}, optional
        As :func:`halfcar_mj.simulate.simulate` (default ``"mujoco"``). With
        ``"auto"`` the first run of each configuration not yet proven in this
        process runs on both engines (:mod:`halfcar_mj.engine.proof`).
    linear_tolerance : float, optional
        Largest max |delta| / peak for ``"auto"`` to use the linear engine (1e-9).
    recheck : float, optional
        Fraction (0..1) of the linear runs of ``"auto"`` re-run in MuJoCo (0.01).
    recheck_seed : int, optional
        Seed of the draw of re-checked runs (>= 0).

    Returns
    -------
    list of SimResult or RunFailure
        In the order of ``runs``; ``result[i]`` equals ``simulate(**runs[i])``,
        or is a :class:`RunFailure` where simulate would raise SimulationError
        (divergence, physical bounds) or the controller's first command is bad.
        ``result[i].engine`` names the engine of each run.

    Raises
    ------
    ParameterError
        If a run's arguments are invalid (the message starts with ``runs[i]:``),
        including those simulate refuses before its loop (road coverage, unstable
        Euler step), a run ``engine="linear"`` cannot represent, or if the
        results would need more than :data:`MEMORY_LIMIT` bytes (checked before
        anything is allocated).
    EngineMismatch
        If a re-checked linear run deviates from MuJoCo beyond the tolerance.
    """
    if isinstance(runs, (str, bytes, Mapping)) or not isinstance(runs, Sequence):
        raise ParameterError(f"runs must be a list of dicts of simulate's arguments, "
                             f"got {type(runs).__name__}")
    nthread = 0 if threads is None else _checks.integer("threads", threads, low=1)
    batch_size = _checks.integer("batch_size", batch_size, low=1)
    engine, tol = proof.check_engine(engine, linear_tolerance)
    recheck = _checks.number("recheck", recheck, "", low=0.0)
    if recheck > 1.0:
        raise ParameterError(f"recheck must be a fraction in [0, 1], got {recheck:g}")
    recheck_seed = _checks.integer("recheck_seed", recheck_seed, low=0)
    resolved = [_resolve(i, run) for i, run in enumerate(runs)]
    _check_memory(resolved, batch_size)
    everyone = list(range(len(resolved)))
    if engine == "mujoco":
        done = _on_mujoco(resolved, everyone, nthread, batch_size)
        return [done[i] for i in everyone]
    return _engine_choice(resolved, engine, tol, recheck, recheck_seed, nthread, batch_size)


def _engine_choice(resolved: list, engine: str, tol: float, recheck: float, seed: int,
                   nthread: int, batch_size: int) -> list[SimResult | RunFailure]:
    """simulate_many with ``engine = "linear"`` or ``"auto"`` (see its docstring)."""
    from halfcar_mj.engine import linear  # the linear engine, on demand

    ctrls = _controllers(resolved)
    why = [linear.linear_refusal(a, ctrls[i]) for i, (a, _, _) in enumerate(resolved)]
    everyone = list(range(len(resolved)))
    if engine == "linear":
        for i, reason in enumerate(why):
            if reason is not None:
                raise ParameterError(f"runs[{i}]: engine='linear' refused: {reason}")
        done = _on_linear(resolved, ctrls, everyone, batch_size)
        return [_tagged(done[i], "linear", None) for i in everyone]
    keys = [None if why[i] is not None else proof.configuration(a, ctrls[i], every)
            for i, (a, _, every) in enumerate(resolved)]
    results: dict[int, SimResult | RunFailure] = {}
    first: dict[tuple, int] = {}
    for i, key in enumerate(keys):
        if key is not None and proof.proven(key) is None:
            first.setdefault(key, i)
    if first:  # each unproven configuration's first run goes through both engines
        ids = sorted(first.values())
        ref = _on_mujoco(resolved, ids, nthread, batch_size)
        got = _on_linear(resolved, _controllers(resolved, ids), ids, batch_size)
        for key, i in first.items():
            bad = isinstance(ref[i], RunFailure) or isinstance(got[i], RunFailure)
            dev = float("inf") if bad else proof.deviation(ref[i], got[i])
            proof.record(key, dev)
            results[i] = _tagged(ref[i], "mujoco", dev)
    proven = {i: proof.proven(key) for i, key in enumerate(keys) if key is not None}
    rest = [i for i in everyone if i not in results]
    lin = [i for i in rest if (d := proven.get(i)) is not None and d <= tol]
    mj = [i for i in rest if i not in set(lin)]
    for i, res in _on_linear(resolved, ctrls, lin, batch_size).items():
        results[i] = _tagged(res, "linear", proven[i])
    for i, res in _on_mujoco(resolved, mj, nthread, batch_size).items():
        results[i] = _tagged(res, "mujoco", proven.get(i))
    draws = np.random.default_rng(seed).random(len(resolved))
    picked = [i for i in lin if draws[i] < recheck and isinstance(results[i], SimResult)]
    for i, mujoco_run in _on_mujoco(resolved, picked, nthread, batch_size).items():
        linear_run = results[i]
        dev = (float("inf") if isinstance(mujoco_run, RunFailure)
               or isinstance(linear_run, RunFailure)
               else proof.deviation(mujoco_run, linear_run))
        if dev > tol:
            raise proof.recheck_failed(i, dev, tol)
        results[i] = _tagged(results[i], "linear", dev)
    return [results[i] for i in everyone]


def _tagged(res, engine: str, dev: float | None):
    """A SimResult marked with its engine and deviation (a RunFailure as it is)."""
    return res if isinstance(res, RunFailure) else replace(res, engine=engine,
                                                            engine_deviation=dev)


def _controllers(resolved: list, ids: Sequence[int] | None = None) -> dict:
    """One controller per run of ``ids`` (all runs when None), by run index: by name from
    the design cache, an instance given in several runs deep-copied after its first."""
    ids = range(len(resolved)) if ids is None else ids
    out, used = {}, set()
    for i in ids:
        ctrl = make_controller(resolved[i][0])
        if id(ctrl) in used:
            ctrl = copy.deepcopy(ctrl)
        used.add(id(ctrl))
        out[i] = ctrl
    return out


def _on_linear(resolved: list, ctrls: dict, ids: Sequence[int],
               batch_size: int) -> dict[int, SimResult | RunFailure]:
    """Runs ``ids`` on the linear engine (``ctrls``: run index to its controller),
    vectorised by (vehicle, steps, timestep, control period)."""

    pick = ctrls
    groups: dict[tuple, list[int]] = {}
    for i in ids:
        a, n, every = resolved[i]
        groups.setdefault((type(a.plant), n, float(a.opts.timestep), every), []).append(i)
    out: dict[int, SimResult | RunFailure] = {}
    for members in groups.values():
        for start in range(0, len(members), batch_size):
            chunk = members[start : start + batch_size]
            items = [(resolved[i][0], pick[i], resolved[i][2]) for i in chunk]
            try:
                done = linear.simulate_linear_many(items)
            except HalfcarError as exc:  # "items[k]: ..." names the chunk's k-th run
                raise type(exc)(_renumber(str(exc), chunk)) from None
            for i, res in zip(chunk, done):
                out[i] = (RunFailure(i, res.error, res.controller)
                          if isinstance(res, RunFailure) else res)
    return out


def _renumber(message: str, chunk: list[int]) -> str:
    """'items[k]: ...' of a chunk as 'runs[i]: ...' of the call."""
    if message.startswith("items["):
        k, _, rest = message[len("items["):].partition("]")
        if k.isdigit() and int(k) < len(chunk):
            return f"runs[{chunk[int(k)]}]{rest}"
    return message


def _on_mujoco(resolved: list, ids: Sequence[int], nthread: int,
               batch_size: int) -> dict[int, SimResult | RunFailure]:
    """Runs ``ids`` on mujoco.batch, grouped by vehicle, options, length and period."""
    groups: dict[tuple, list[int]] = {}
    for i in ids:
        a, n, every = resolved[i]
        groups.setdefault((type(a.plant), a.opts, n, every), []).append(i)
    results: dict[int, SimResult | RunFailure] = {}
    used: set = set()
    for members in groups.values():
        for start in range(0, len(members), batch_size):
            cars = [_build(i, resolved[i][0], resolved[i][2], used)
                    for i in members[start : start + batch_size]]
            by_shape: dict[tuple, list[_Car]] = {}  # e.g. an anti-roll bar or not
            for c in cars:  # one Batch per model structure (one thread: no Batch)
                # mujoco.batch steps whole steps (no mj_step1/mj_step2 split): cars with
                # nonlinear suspension elements run one by one, in run_one's compiled loop
                # (a persistent Batch's forward(stage=VEL), the forces, then step is exact
                # too, but measured no faster per car-step: kernel.FleetStepper).
                one_by_one = nthread == 1 or c.plan.car.elements is not None
                # No per-car heightfield in mujoco.batch: contact tires batch per road.
                shape = () if one_by_one else (kernel.model_shape(c.plan.car.model)
                                               + road_key(c.plan.car.model))
                by_shape.setdefault(shape, []).append(c)
            for shape, chunk in by_shape.items():
                threads = 1 if shape == () else nthread
                for c, res in zip(chunk, _run_chunk(chunk, threads)):
                    results[c.index] = res
    return results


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


def _run_chunk(cars: list[_Car], nthread: int) -> list[SimResult | RunFailure]:
    """Step one chunk of cars (same model structure, length and control period).

    On one thread each car runs in the kernel's compiled single-car loop, one
    after the other (its data stays in cache: faster per car-step than a Batch
    on one thread); on more threads the chunk steps on one mujoco.batch.Batch.
    Both give the same numbers (tested bit for bit).
    """
    out: list[SimResult | RunFailure] = []
    if nthread == 1:
        for car in cars:
            p, a = car.plan, car.args
            try:
                states, sensors = kernel.run_one(p)
            except (SimulationError, ParameterError) as exc:
                out.append(RunFailure(car.index, str(exc), getattr(p.ctrl, "name",
                                                                   type(p.ctrl).__name__)))
                continue
            out.append(p.result(states, sensors, a.scenario.name, a.opts, a.road))
        return out
    for car, res in zip(cars, kernel.run_many([c.plan for c in cars], nthread)):
        p, a = car.plan, car.args
        if isinstance(res, str):
            out.append(RunFailure(car.index, res, getattr(p.ctrl, "name",
                                                          type(p.ctrl).__name__)))
        else:
            out.append(p.result(res[0], res[1], a.scenario.name, a.opts, a.road))
    return out
