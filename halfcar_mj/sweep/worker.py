"""What a Dask worker does: run one spec, or one batch of specs, with per-process caches."""

from __future__ import annotations

import os
import socket
import time
from collections import OrderedDict
from collections.abc import Sequence
from datetime import UTC, datetime
from typing import Any

import halfcar_mj
from halfcar_mj import metrics, road
from halfcar_mj.batch import RunFailure, simulate_many
from halfcar_mj.controllers import make
from halfcar_mj.engine.proof import EngineMismatch
from halfcar_mj.errors import HalfcarError
from halfcar_mj.params import params_class
from halfcar_mj.scenario import parse_scenario
from halfcar_mj.simulate import SimResult, simulate
from halfcar_mj.sweep.spec import canonical

#: A run's outcome: (status, metrics or None, one-line error or None, seconds, CPU seconds).
Outcome = tuple[str, dict[str, float] | None, str | None, float, float]

_SCENARIOS: OrderedDict = OrderedDict()
_ROADS: OrderedDict = OrderedDict()
# Controllers designed on the same parameters are reused (simulate resets them):
# with design = "nominal" a worker solves each controller's design once.
_CONTROLLERS: OrderedDict = OrderedDict()


def make_vehicle(fields: dict, vehicle: str = "pitch"):
    """The vehicle of a run spec from its ``params`` (or ``design_params``) fields.

    The one place a sweep builds a vehicle from stored fields.

    Parameters
    ----------
    fields : dict
        Parameter field names (SI units) to values.
    vehicle : str
        The vehicle (its parameter class, :func:`halfcar_mj.params.params_class`).
    """
    return params_class(vehicle)(**fields)


def spec_vehicle(spec: dict) -> str:
    """The vehicle of a run spec: its base scenario's (pitch when the table has no type)."""
    return spec["scenario"].get("vehicle", {}).get("type", "pitch")


def _cached(cache: OrderedDict, key: str, build, size: int = 8):
    if key in cache:
        cache.move_to_end(key)
        return cache[key]
    value = build()
    cache[key] = value
    while len(cache) > size:
        cache.popitem(last=False)
    return value


def _scenario_entry(sd: dict):
    data = {k: v for k, v in sd.items() if v is not None and k != "source"}
    sc = parse_scenario(data, source=f"<sweep scenario {sd.get('name', '')}>")
    return sc, sc.weights()


def _road_from_spec(spec: dict):
    opts = dict(spec)
    return road.make(opts.pop("kind"), **opts)


def _make_controller(spec: dict):
    return make(spec["controller"], make_vehicle(spec["design_params"], spec_vehicle(spec)),
                **spec["controller_options"])


def _prepare(spec: dict) -> tuple[dict, tuple]:
    """A spec's simulate arguments and its metric weights (from the per-process caches)."""
    sd = spec["scenario"]
    sc_key = spec.get("scenario_hash") or canonical(sd)
    sc, weights = _cached(_SCENARIOS, sc_key, lambda: _scenario_entry(sd))
    road = _cached(_ROADS, canonical(spec["road"]), lambda: _road_from_spec(spec["road"]))
    params = make_vehicle(spec["params"], spec_vehicle(spec))
    ctrl = _cached(_CONTROLLERS, canonical([spec["controller"], spec["controller_options"],
                                           spec["design_params"]]),
                   lambda: _make_controller(spec))
    run = dict(controller=ctrl, scenario=sc, params=params, duration=spec["duration"],
               road=road, speed=spec["speed"])
    return run, weights


def run_spec(spec: dict) -> dict[str, float]:
    """Run one spec (simulate + metrics.summary) and return its metrics.

    The scenario, the road and the controller are cached per process (a few
    of each), so a worker parses a scenario once, builds a road once for all
    the controllers of a case and designs a controller once per set of design
    parameters; the result is the same as ``simulate(name, ...)`` with the
    spec's fields.

    Parameters
    ----------
    spec : dict
        A run spec (see :func:`halfcar_mj.sweep.expand`).
    """
    run, weights = _prepare(spec)
    return metrics.summary(simulate(**run, **_engine(spec)), *weights)


def _engine(spec: dict) -> dict:
    """The engine arguments of a spec (specs from before engines existed: MuJoCo)."""
    engine = spec.get("engine", "mujoco")
    out: dict = {"engine": engine}
    if engine == "auto":
        out["linear_tolerance"] = spec.get("linear_tolerance", 1e-9)
    return out


def one_line(exc: BaseException) -> str:
    """``"TypeName: first line of the message"`` of an exception.

    Parameters
    ----------
    exc : BaseException
        The exception to describe.
    """
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__


def summarise(results: Sequence[SimResult], weights: Sequence[tuple]
              ) -> list[tuple[dict[str, float] | None, str | None]]:
    """``(metrics, error)`` of each result: one :func:`halfcar_mj.metrics.summaries` call.

    If the batched call refuses, each result is summarised alone
    (:func:`halfcar_mj.metrics.summary`); one whose summary fails gets ``None``
    and its one-line error. Shared by the sweep's and the league's workers.

    Parameters
    ----------
    results : sequence of SimResult
        The runs.
    weights : sequence of tuple
        The ``(W, R)`` metric weights of each run.
    """
    try:
        return [(m, None) for m in metrics.summaries(list(results), list(weights))]
    except Exception:  # noqa: BLE001 - a result summary refuses: find it below
        found: list[tuple[dict[str, float] | None, str | None]] = []
        for res, w in zip(results, weights, strict=True):
            try:
                found.append((metrics.summary(res, *w), None))
            except Exception as exc:  # noqa: BLE001 - every failure is data here
                found.append((None, one_line(exc)))
        return found


def result_row(spec: dict, outcome: Outcome, worker: str, sweep: str | None,
               case_id: int | None, **extra: Any) -> dict:
    """One stored row (:data:`halfcar_mj.sweep.store.COLUMNS`) of a run, finished now.

    Parameters
    ----------
    spec : dict
        The run spec (with ``key`` and ``controller``).
    outcome : tuple
        ``(status, metrics, error, seconds, cpu_seconds)`` of the run.
    worker : str
        ``host:pid`` of the process that ran it.
    sweep : str or None
        The sweep (or league) name.
    case_id : int or None
        The case of the sweep.
    **extra
        Further columns (``engine``, ``engine_deviation``).
    """
    status, values, error, seconds, cpu = outcome
    return {
        "key": spec["key"], "status": status, "controller": spec["controller"],
        "spec": spec, "metrics": values, "error": error,
        "seconds": seconds, "cpu_seconds": cpu,
        "finished_at": datetime.now(UTC).isoformat(timespec="milliseconds"),
        "sweep": sweep, "case_id": case_id, "worker": worker, **extra,
    }


def worker_name() -> str:
    """``host:pid`` of this process, the ``worker`` column of its rows."""
    return f"{socket.gethostname()}:{os.getpid()}"


def _simulate_prepared(specs: list[dict], outcome: dict[int, Outcome | None]
                       ) -> list[tuple[int, SimResult, tuple, tuple[float, float]]]:
    """Prepare and run ``specs`` on one simulate_many; ``(index, result, weights, time)``.

    A spec that cannot be prepared, or whose run fails, gets ``outcome[i] = None``
    (it is run alone later). The time is the run's own preparation plus its share
    of the batch, ``(seconds, cpu_seconds)``.
    """
    prepared: list[tuple[int, dict, tuple]] = []
    spent: dict[int, tuple[float, float]] = {}
    for i, spec in enumerate(specs):
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            run, weights = _prepare(spec)
            prepared.append((i, run, weights))
        except Exception:  # noqa: BLE001 - its error comes from run_spec below
            outcome[i] = None
        spent[i] = (time.perf_counter() - t0, time.process_time() - c0)
    t0, c0 = time.perf_counter(), time.process_time()
    engine = _engine(specs[0]) if specs else {}
    # The re-checked runs of engine "auto" are drawn with a seed of the task's first key.
    seed = int(specs[0]["key"][:8], 16) if specs else 0
    results: list[SimResult | RunFailure | None]
    try:
        results = list(simulate_many([run for _, run, _ in prepared], threads=1, **engine,
                                     recheck_seed=seed))
    except EngineMismatch:  # an unproven linear number: the sweep fails, nothing is stored
        raise
    except HalfcarError:  # a run simulate refuses before its loop: every run alone
        results = [None] * len(prepared)
    n = max(1, len(prepared))
    share = ((time.perf_counter() - t0) / n, (time.process_time() - c0) / n)
    done = []  # the runs simulate_many finished
    for (i, _, weights), res in zip(prepared, results):
        if res is None or isinstance(res, RunFailure):
            outcome[i] = None
        else:
            done.append((i, res, weights, (spent[i][0] + share[0], spent[i][1] + share[1])))
    return done


def run_batch(specs: list[dict]) -> list[dict]:
    """Run specs together on :func:`halfcar_mj.batch.simulate_many`; one row per spec.

    The runs of a task are stepped as one batch (a model compile per run without
    the display textures, one Batch per group of like runs) and summarised as one
    (:func:`halfcar_mj.metrics.summaries`: one ISO 2631 filter call for all);
    each run's metrics equal :func:`run_spec`'s (simulate_many equals simulate,
    summaries equals summary). A run that fails
    (bad input, divergence, physical bounds) is run again alone by
    :func:`run_spec` and returned with ``status = "failed"`` and simulate's
    one-line error; the others are unaffected. ``seconds`` and ``cpu_seconds``
    of a batched run are its share of the batch (its own preparation plus the
    batch's simulation and summary time over its runs).

    Parameters
    ----------
    specs : list of dict
        Run specs (see :func:`halfcar_mj.sweep.expand`).
    """
    worker = worker_name()
    outcome: dict[int, Outcome | None] = {}
    ran_on: dict[int, tuple[str, float | None]] = {}  # index -> (engine, deviation)
    done = _simulate_prepared(specs, outcome)
    t1, c1 = time.perf_counter(), time.process_time()
    found = summarise([d[1] for d in done], [d[2] for d in done])
    summed = ((time.perf_counter() - t1) / max(1, len(done)),
              (time.process_time() - c1) / max(1, len(done)))
    for (i, res, _, (seconds, cpu)), (values, _) in zip(done, found, strict=True):
        if values is None:  # its summary refuses: run alone for simulate's own error
            outcome[i] = None
            continue
        outcome[i] = ("ok", values, None, seconds + summed[0], cpu + summed[1])
        ran_on[i] = (res.engine, res.engine_deviation)
    rows = []
    for i, spec in enumerate(specs):
        got = outcome.get(i)
        if got is None:  # failed (or not batchable): run it alone, as before
            t0, c0 = time.perf_counter(), time.process_time()
            values, error = None, None
            try:
                values = run_spec(spec)
                status = "ok"
            except Exception as exc:  # noqa: BLE001 - every failure is data here
                status, error = "failed", one_line(exc)
            got = (status, values, error, time.perf_counter() - t0, time.process_time() - c0)
        engine, deviation = ran_on.get(i, (None, None))
        rows.append(result_row(spec, got, worker, spec.get("sweep"), spec.get("case"),
                               engine=engine, engine_deviation=deviation))
    return rows


def warm() -> str:
    """The package version of a worker (running it there imports this module's simulation stack)."""
    return halfcar_mj.__version__
