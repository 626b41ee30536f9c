"""What a Dask worker (or the client, with no workers) does for the league: run specs.

A league run spec is a plain dict (``vehicle``, ``params``, ``controller``,
``controller_options``, ``control_dt``, ``road``, ``speed``, ``duration``,
``s_start``, ``model``, ``cost``, ``version``; labels under ``league``); its
key is the SHA-256 of everything but the labels. Rows have the layout of
:func:`halfcar_mj.sweep.run_batch`, so they go into the sweep machinery's
SQLite store unchanged.
"""

from __future__ import annotations

import hashlib
import time
from collections import OrderedDict
from typing import Any

from halfcar_mj import metrics, road
from halfcar_mj.controllers import make
from halfcar_mj.model import ModelOptions
from halfcar_mj.params import params_class
from halfcar_mj.scenario import Scenario
from halfcar_mj.simulate import simulate
from halfcar_mj.sweep.spec import canonical
from halfcar_mj.sweep.worker import Outcome, one_line, result_row, summarise, worker_name
from halfcar_mj.vehicles import layout

_CONTROLLERS: OrderedDict = OrderedDict()
_LABELS = ("league", "key")


def spec_key(spec: dict) -> str:
    """SHA-256 (hex) of the canonical JSON of what defines a league run.

    Parameters
    ----------
    spec : dict
        A league run spec.
    """
    defining = {k: v for k, v in spec.items() if k not in _LABELS}
    return hashlib.sha256(canonical(defining).encode()).hexdigest()


def _scenario(spec: dict):
    cls: Any = params_class(spec["vehicle"])  # one of the params dataclasses
    params = cls.from_dict(spec["params"])
    lay = layout(params)
    return Scenario(name=f"league-{spec['vehicle']}", vehicle=params,
                    vehicle_name=spec["vehicle"], s_start=spec["s_start"],
                    x0=(0.0,) * lay.n_states, model=ModelOptions(**spec["model"]),
                    x_max=tuple(spec["cost"]["x_max"]), u_max=tuple(spec["cost"]["u_max"]),
                    source="<league>")


#: Samples of simulated results held for one batched summary (about 200 MB at most).
_PENDING_SAMPLES = 250_000


def _simulate(spec: dict):
    """Run one league spec: its SimResult and its metric weights (W, R)."""
    sc = _scenario(spec)
    ckey = canonical([spec["vehicle"], spec["params"], spec["controller"],
                      spec["controller_options"]])
    if ckey in _CONTROLLERS:
        _CONTROLLERS.move_to_end(ckey)
        ctrl = _CONTROLLERS[ckey]
    else:
        ctrl = make(spec["controller"], sc.vehicle, **spec["controller_options"])
        _CONTROLLERS[ckey] = ctrl
        while len(_CONTROLLERS) > 8:
            _CONTROLLERS.popitem(last=False)
    opts = dict(spec["road"])
    profile = road.make(opts.pop("kind"), **opts)
    engine = spec.get("engine", "mujoco")
    extra = {"linear_tolerance": spec.get("linear_tolerance", 1e-9)} if engine == "auto" else {}
    res = simulate(ctrl, sc, road=profile, speed=spec["speed"], duration=spec["duration"],
                   control_dt=spec["control_dt"], engine=engine, **extra)
    return res, sc.weights()


def run_case(spec: dict) -> dict[str, float]:
    """Run one league spec (simulate + metrics.summary); return its metrics.

    Controllers are cached per process (a few), so a batch of one candidate's
    roads designs it once.

    Parameters
    ----------
    spec : dict
        A league run spec.
    """
    res, weights = _simulate(spec)
    return metrics.summary(res, *weights)


def _summarise(pending: list, outcome: dict[int, Outcome]) -> None:
    """Summaries of the pending (index, result, weights, seconds, cpu) runs, into ``outcome``.

    One :func:`halfcar_mj.metrics.summaries` call for all (its time shared
    among them); if it refuses, each run is summarised alone and a run whose
    summary fails gets that one-line error (:func:`halfcar_mj.sweep.worker.summarise`).
    """
    if not pending:
        return
    t0, c0 = time.perf_counter(), time.process_time()
    found = summarise([p[1] for p in pending], [p[2] for p in pending])
    wall = (time.perf_counter() - t0) / len(pending)
    cpu = (time.process_time() - c0) / len(pending)
    for (i, _, _, seconds, cpu_s), (values, error) in zip(pending, found, strict=True):
        outcome[i] = ("ok" if error is None else "failed", values, error, seconds + wall,
                      cpu_s + cpu)
    pending.clear()


def run_batch(specs: list[dict]) -> list[dict]:
    """Run league specs one after the other and summarise them together; one row per spec.

    Each spec is simulated alone (as :func:`run_case`); the results are
    summarised in groups with :func:`halfcar_mj.metrics.summaries` (one ISO
    2631 filter call per group; a group holds at most 250 000 samples of
    results), which equals :func:`run_case`'s metrics. A run that raises is
    returned with ``status = "failed"`` and its one-line error. ``seconds`` and
    ``cpu_seconds`` are the run's simulation plus its share of its group's
    summary; ``engine`` and ``engine_deviation`` say which engine produced it
    (:func:`halfcar_mj.simulate.simulate`'s result).

    Parameters
    ----------
    specs : list of dict
        League run specs (with ``key``).
    """
    worker = worker_name()
    outcome: dict[int, Outcome] = {}
    engines: dict[int, dict] = {}  # the engine that produced each result, and its deviation
    pending: list[tuple] = []
    held = 0
    for i, spec in enumerate(specs):
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            res, weights = _simulate(spec)
        except Exception as exc:  # noqa: BLE001 - every failure is data here
            outcome[i] = ("failed", None, one_line(exc), time.perf_counter() - t0,
                          time.process_time() - c0)
            continue
        engines[i] = {"engine": res.engine, "engine_deviation": res.engine_deviation}
        pending.append((i, res, weights, time.perf_counter() - t0, time.process_time() - c0))
        held += res.t.size
        if held >= _PENDING_SAMPLES:
            _summarise(pending, outcome)
            held = 0
    _summarise(pending, outcome)
    return [result_row(spec, outcome[i], worker, spec.get("league", {}).get("name"), None,
                       **engines.get(i, {})) for i, spec in enumerate(specs)]
