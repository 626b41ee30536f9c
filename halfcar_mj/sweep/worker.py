"""What a Dask worker does: run one spec, or one batch of specs, with per-process caches."""

from __future__ import annotations

import os
import socket
import time
from collections import OrderedDict
from datetime import UTC, datetime

from halfcar_mj.params import VehicleParams
from halfcar_mj.sweep.spec import canonical

_SCENARIOS: OrderedDict = OrderedDict()
_ROADS: OrderedDict = OrderedDict()
# Controllers designed on the same parameters are reused (simulate resets them):
# with design = "nominal" a worker solves each controller's design once.
_CONTROLLERS: OrderedDict = OrderedDict()


def make_vehicle(fields: dict) -> VehicleParams:
    """The vehicle of a run spec from its ``params`` (or ``design_params``) fields.

    The one place a sweep builds a vehicle from stored fields.

    Parameters
    ----------
    fields : dict
        VehicleParams field names (SI units) to values.
    """
    return VehicleParams(**fields)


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
    from halfcar_mj.scenario import parse_scenario

    data = {k: v for k, v in sd.items() if v is not None and k != "source"}
    sc = parse_scenario(data, source=f"<sweep scenario {sd.get('name', '')}>")
    return sc, sc.weights()


def _road_from_spec(spec: dict):
    from halfcar_mj import road

    opts = dict(spec)
    return road.make(opts.pop("kind"), **opts)


def _make_controller(spec: dict):
    from halfcar_mj.controllers import make

    return make(spec["controller"], make_vehicle(spec["design_params"]),
                **spec["controller_options"])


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
    from halfcar_mj.metrics import summary
    from halfcar_mj.simulate import simulate

    sd = spec["scenario"]
    sc_key = spec.get("scenario_hash") or canonical(sd)
    sc, weights = _cached(_SCENARIOS, sc_key, lambda: _scenario_entry(sd))
    road = _cached(_ROADS, canonical(spec["road"]), lambda: _road_from_spec(spec["road"]))
    params = make_vehicle(spec["params"])
    ctrl = _cached(_CONTROLLERS, canonical([spec["controller"], spec["controller_options"],
                                           spec["design_params"]]),
                   lambda: _make_controller(spec))
    result = simulate(ctrl, sc, params=params, duration=spec["duration"], road=road,
                      speed=spec["speed"])
    return summary(result, *weights)


def one_line(exc: BaseException) -> str:
    """``"TypeName: first line of the message"`` of an exception.

    Parameters
    ----------
    exc : BaseException
        The exception to describe.
    """
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__


def run_batch(specs: list[dict]) -> list[dict]:
    """Run specs one after the other; return one row per spec (the worker task).

    A run that raises is returned with ``status = "failed"`` and its one-line
    error; the others still run.

    Parameters
    ----------
    specs : list of dict
        Run specs (see :func:`halfcar_mj.sweep.expand`).
    """
    rows = []
    worker = f"{socket.gethostname()}:{os.getpid()}"
    for spec in specs:
        t0, c0 = time.perf_counter(), time.process_time()
        metrics, error = None, None
        try:
            metrics = run_spec(spec)
            status = "ok"
        except Exception as exc:  # noqa: BLE001 - every failure is data here
            status, error = "failed", one_line(exc)
        rows.append({
            "key": spec["key"], "status": status, "controller": spec["controller"],
            "spec": spec, "metrics": metrics, "error": error,
            "seconds": time.perf_counter() - t0, "cpu_seconds": time.process_time() - c0,
            "finished_at": datetime.now(UTC).isoformat(timespec="milliseconds"),
            "sweep": spec.get("sweep"), "case_id": spec.get("case"), "worker": worker,
        })
    return rows


def warm() -> str:
    """Import the simulation stack on a worker; return the package version."""
    import halfcar_mj
    import halfcar_mj.metrics  # noqa: F401
    import halfcar_mj.simulate  # noqa: F401

    return halfcar_mj.__version__
