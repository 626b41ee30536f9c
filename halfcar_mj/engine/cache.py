"""Caches of the engine, within one process (and so within one sweep task).

Every key holds every input its value depends on, so a changed input never
reuses a stale value:

* :func:`physics_model`: compiled physics models (no display textures) keyed
  by the vehicle's parameters, the model options and the heightfield's shape;
  a run writes its own road into the cached model instead of recompiling.
* :func:`controller`: controllers designed by name, keyed by the name, the
  design parameters and the options (H-infinity designs included); each call
  returns its own deep copy, so runs never share state. The design runs with
  BLAS capped at one thread (threadpoolctl): on two cores, BLAS threads left
  spinning after a Riccati solve compete with the compile and the loop.
* :func:`stability`: the Euler-step stability verdict of a (model, feedback
  gain, control period).
* :func:`scenario` and :func:`road`: scenarios loaded from a file (keyed by its
  path, size and modification time) and roads built from their definition.

The caches are per thread (a sweep worker's threads never see another's model
while it writes a road into it) and bounded (least recently used first out).
:func:`clear` empties them.
"""

from __future__ import annotations

import copy
import hashlib
import json
import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from pathlib import Path
from typing import Any

import mujoco

from halfcar_mj.heightfield import heightfield, write_heightfield
from halfcar_mj.model import physics_spec
from halfcar_mj.scenario import Scenario, load_scenario, shipped_scenarios
from halfcar_mj.vehicles import layout

#: Most entries each cache keeps (least recently used go first).
MAX_MODELS: int = 64
MAX_DESIGNS: int = 256
MAX_ROADS: int = 64
MAX_SCENARIOS: int = 64
MAX_STABILITY: int = 1024
MAX_PROOFS: int = 1024

_local = threading.local()


class _LRU:
    """A small least-recently-used map."""

    def __init__(self, size: int) -> None:
        self.size = size
        self.data: OrderedDict = OrderedDict()
        self.hits = 0
        self.misses = 0

    def get(self, key: Hashable) -> Any:
        value = self.data.get(key)
        if value is None:
            self.misses += 1
            return None
        self.hits += 1
        self.data.move_to_end(key)
        return value

    def put(self, key: Hashable, value: Any) -> None:
        self.data[key] = value
        self.data.move_to_end(key)
        while len(self.data) > self.size:
            self.data.popitem(last=False)


def _caches() -> dict[str, _LRU]:
    caches = getattr(_local, "caches", None)
    if caches is None:
        caches = {"models": _LRU(MAX_MODELS), "designs": _LRU(MAX_DESIGNS),
                  "roads": _LRU(MAX_ROADS), "scenarios": _LRU(MAX_SCENARIOS),
                  "stability": _LRU(MAX_STABILITY), "proofs": _LRU(MAX_PROOFS)}
        _local.caches = caches
    return caches


def clear() -> None:
    """Empty every cache of this thread."""
    _local.caches = None


def stats() -> dict[str, tuple[int, int, int]]:
    """(entries, hits, misses) of each cache of this thread, by name."""
    return {name: (len(c.data), c.hits, c.misses) for name, c in _caches().items()}


# ------------------------------------------------------------------------ models
def model_key(plant, options) -> tuple:
    """The part of a physics model's key that is not the road: parameters and options.

    Parameters
    ----------
    plant : vehicle parameters (a frozen dataclass of :mod:`halfcar_mj.params`)
    options : halfcar_mj.model.ModelOptions
    """
    return (type(plant).__name__, plant, options)


def physics_model(plant, road, options) -> mujoco.MjModel:
    """A compiled physics model (no display textures) of a vehicle, carrying ``road``.

    The first call for a (parameters, options, heightfield shape) compiles
    :func:`halfcar_mj.model.physics_spec`; later calls write the road's
    heightfield into the cached model (the dynamics never read it: the engine
    samples the road from it before the loop); a contact tire's model collides
    with it, so each road gets its own model. The returned model is shared
    by later calls of this thread: read its road before the next call.

    Parameters
    ----------
    plant : vehicle parameters
    road : RoadProfile or None
    options : halfcar_mj.model.ModelOptions

    Returns
    -------
    mujoco.MjModel
    """

    h = heightfield(layout(plant), road)
    key: tuple = (*model_key(plant, options), h.nrow, h.ncol)
    if getattr(options, "tire", "point") == "contact":  # its contact reads the heightfield
        key += (hashlib.sha256(h.data.tobytes()).hexdigest(), h.size, h.pos)
    models = _caches()["models"]
    model = models.get(key)
    if model is None:
        model = physics_spec(plant, road, options).compile()
        models.put(key, model)
    else:
        write_heightfield(model, h)
    return model


# ----------------------------------------------------------------------- designs
def freeze(value: Any) -> Hashable:
    """A hashable, order-independent form of controller options (TypeError if impossible).

    Parameters
    ----------
    value : object
        Options: dicts, lists, tuples and hashable values.
    """
    if isinstance(value, dict):
        return tuple(sorted((k, freeze(v)) for k, v in value.items()))
    if isinstance(value, (list, tuple)):
        return (type(value).__name__, tuple(freeze(v) for v in value))
    hash(value)
    return (type(value).__name__, value)


def controller(name: str, params, options: dict, build: Callable[[], Any]) -> Any:
    """A controller designed by name: a deep copy of the cached design, or a new one.

    Parameters
    ----------
    name : str
        Controller name.
    params : vehicle parameters
        The parameters it is designed on.
    options : dict
        Its options (part of the key; unhashable values disable caching).
    build : callable
        Designs it (called at most once per key, with BLAS on one thread).

    Returns
    -------
    Controller
    """
    try:
        key = (name, type(params).__name__, params, freeze(options))
    except TypeError:  # an option that cannot be compared reliably: no caching
        return _design(build)
    designs = _caches()["designs"]
    ctrl = designs.get(key)
    if ctrl is _UNCOPYABLE:
        return _design(build)
    if ctrl is None:
        ctrl = _design(build)
        try:
            fresh = copy.deepcopy(ctrl)
        except (TypeError, copy.Error):  # holds a solver handle or a module: not cached
            designs.put(key, _UNCOPYABLE)
            return ctrl
        designs.put(key, ctrl)
        return fresh
    return copy.deepcopy(ctrl)


#: Marks a design that cannot be deep-copied (built anew for every run).
_UNCOPYABLE = object()


def _design(build: Callable[[], Any]) -> Any:
    from threadpoolctl import threadpool_limits  # light; only when designing

    with threadpool_limits(limits=1, user_api="blas"):
        return build()


def stability(key: Hashable, check: Callable[[], None]) -> None:
    """Run ``check`` once per key; a check that raised is run again next time.

    Parameters
    ----------
    key : hashable
        Everything the verdict depends on.
    check : callable
        Raises when unstable; returns None when stable.
    """
    verdicts = _caches()["stability"]
    if verdicts.get(key) is None:
        check()
        verdicts.put(key, True)


def proof(key: Hashable) -> float | None:
    """The engine deviation measured for a configuration (see :mod:`~halfcar_mj.engine.proof`).

    Parameters
    ----------
    key : hashable
    """
    return _caches()["proofs"].get(key)


def set_proof(key: Hashable, value: float) -> None:
    """Store the engine deviation measured for a configuration.

    Parameters
    ----------
    key : hashable
    value : float
    """
    _caches()["proofs"].put(key, float(value))


# ------------------------------------------------------------ scenarios and roads
def scenario(name):
    """:func:`halfcar_mj.scenario.load_scenario`, cached for names and paths.

    A file is keyed by its resolved path, size and modification time, so an
    edited file is read again.

    Parameters
    ----------
    name : str, os.PathLike or Scenario
    """

    if isinstance(name, Scenario):
        return name
    shipped = shipped_scenarios()
    path = shipped.get(name) if isinstance(name, str) else None
    try:
        path = Path(name) if path is None else path
        st = path.stat()
    except (TypeError, OSError):
        return load_scenario(name)  # its own error message
    key = (str(path.resolve()), st.st_size, st.st_mtime_ns)
    scenarios = _caches()["scenarios"]
    sc = scenarios.get(key)
    if sc is None:
        sc = load_scenario(name)
        scenarios.put(key, sc)
    return sc


def road(sc):
    """``sc.road()``, cached by the road's definition (kind and options).

    Parameters
    ----------
    sc : Scenario
    """
    try:
        key = json.dumps(sc.road_spec, sort_keys=True), sc.source
    except (TypeError, ValueError):
        return sc.road()
    roads = _caches()["roads"]
    profile = roads.get(key)
    if profile is None:
        profile = sc.road()
        roads.put(key, profile)
    return profile
