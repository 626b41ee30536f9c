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
import os
import socket
import time
from collections import OrderedDict
from datetime import UTC, datetime

from halfcar_mj.sweep.spec import canonical
from halfcar_mj.sweep.worker import one_line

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
    from halfcar_mj.model import ModelOptions
    from halfcar_mj.params import params_class
    from halfcar_mj.scenario import Scenario
    from halfcar_mj.vehicles import layout

    params = params_class(spec["vehicle"]).from_dict(spec["params"])
    lay = layout(params)
    return Scenario(name=f"league-{spec['vehicle']}", vehicle=params,
                    vehicle_name=spec["vehicle"], s_start=spec["s_start"],
                    x0=(0.0,) * lay.n_states, model=ModelOptions(**spec["model"]),
                    x_max=tuple(spec["cost"]["x_max"]), u_max=tuple(spec["cost"]["u_max"]),
                    source="<league>")


def run_case(spec: dict) -> dict[str, float]:
    """Run one league spec (simulate + metrics.summary); return its metrics.

    Controllers are cached per process (a few), so a batch of one candidate's
    roads designs it once.

    Parameters
    ----------
    spec : dict
        A league run spec.
    """
    from halfcar_mj import road
    from halfcar_mj.controllers import make
    from halfcar_mj.metrics import summary
    from halfcar_mj.simulate import simulate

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
    res = simulate(ctrl, sc, road=profile, speed=spec["speed"], duration=spec["duration"],
                   control_dt=spec["control_dt"])
    return summary(res, *sc.weights())


def run_batch(specs: list[dict]) -> list[dict]:
    """Run league specs one after the other; one store row per spec.

    A run that raises is returned with ``status = "failed"`` and its one-line error.

    Parameters
    ----------
    specs : list of dict
        League run specs (with ``key``).
    """
    rows = []
    worker = f"{socket.gethostname()}:{os.getpid()}"
    for spec in specs:
        t0, c0 = time.perf_counter(), time.process_time()
        metrics, error = None, None
        try:
            metrics = run_case(spec)
            status = "ok"
        except Exception as exc:  # noqa: BLE001 - every failure is data here
            status, error = "failed", one_line(exc)
        rows.append({
            "key": spec["key"], "status": status, "controller": spec["controller"],
            "spec": spec, "metrics": metrics, "error": error,
            "seconds": time.perf_counter() - t0, "cpu_seconds": time.process_time() - c0,
            "finished_at": datetime.now(UTC).isoformat(timespec="milliseconds"),
            "sweep": spec.get("league", {}).get("name"), "case_id": None, "worker": worker,
        })
    return rows
