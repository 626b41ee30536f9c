"""halfcar_mj: a half-car active suspension in MuJoCo, and controllers compared on it.

>>> import halfcar_mj
>>> result = halfcar_mj.simulate("lqr", "seed")      # doctest: +SKIP
>>> Q, R = halfcar_mj.load_scenario("seed").weights()                 # doctest: +SKIP
>>> halfcar_mj.metrics.summary(result, Q, R)                           # doctest: +SKIP

``import halfcar_mj`` is light: it loads neither numpy nor MuJoCo, and none of
scipy.signal, python-control, slycot, OSQP, numba or Dask. Each name below is
imported on first use (module ``__getattr__``, PEP 562); ``dir(halfcar_mj)``
lists them all.

Note: ``halfcar_mj.simulate`` is the function; the module of the same name is
``halfcar_mj.simulate`` in ``sys.modules`` (``from halfcar_mj.simulate import SimResult``).
"""

import importlib as _importlib
import sys as _sys
import types as _types

from halfcar_mj import _gl

_gl.select_backend()  # before anything imports mujoco

from halfcar_mj._names import VEHICLES  # noqa: E402 (dependency-free)
from halfcar_mj.errors import (  # noqa: E402 (dependency-free)
    HalfcarError,
    ParameterError,
    RenderError,
    ScenarioError,
)

#: Where each lazily exported name lives. All of them are lazy because their
#: modules import numpy and MuJoCo (and, on use, scipy, python-control, numba):
#: ``import halfcar_mj`` and ``halfcar --help`` must not pay for them.
_LAZY: dict[str, tuple[str, str | None]] = {
    "metrics": ("halfcar_mj.metrics", None),
    "road": ("halfcar_mj.road", None),
    "QuarterCarParams": ("halfcar_mj.params", "QuarterCarParams"),
    "VehicleParams": ("halfcar_mj.params", "VehicleParams"),
    "RollCarParams": ("halfcar_mj.params", "RollCarParams"),
    "FullCarParams": ("halfcar_mj.params", "FullCarParams"),
    "Scenario": ("halfcar_mj.scenario", "Scenario"),
    "load_scenario": ("halfcar_mj.scenario", "load_scenario"),
    "SimResult": ("halfcar_mj.simulate", "SimResult"),
    "simulate": ("halfcar_mj.simulate", "simulate"),
    "make": ("halfcar_mj.controllers", "make"),
    # mujoco.batch and numba (through the fuzzy kernel).
    "simulate_many": ("halfcar_mj.batch", "simulate_many"),
    "RunFailure": ("halfcar_mj.batch", "RunFailure"),
}

__all__ = [  # a test checks that it holds every name of _LAZY
    "VEHICLES",
    "FullCarParams",
    "HalfcarError",
    "ParameterError",
    "QuarterCarParams",
    "RenderError",
    "RollCarParams",
    "RunFailure",
    "Scenario",
    "ScenarioError",
    "SimResult",
    "VehicleParams",
    "load_scenario",
    "make",
    "metrics",
    "road",
    "simulate",
    "simulate_many",
]


def _version() -> str:
    # importlib.metadata costs ~80 ms to import: read on first use of __version__.
    from importlib import metadata

    try:  # the one source of the version is pyproject.toml
        return metadata.version("halfcar-mj")
    except metadata.PackageNotFoundError:  # pragma: no cover (a bare source tree)
        return "0+unknown"


def __getattr__(name: str):
    """Import a lazily exported name on first use (PEP 562).

    Parameters
    ----------
    name : str
        The attribute asked for.
    """
    if name == "__version__":
        globals()[name] = _version()
        return globals()[name]
    try:
        module, attr = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module 'halfcar_mj' has no attribute {name!r}") from None
    value = _importlib.import_module(module)
    if attr is not None:
        value = getattr(value, attr)
    globals()[name] = value  # cached (a dict write: the guard of _Package is not involved)
    return value


def __dir__() -> list[str]:
    """The module's names, the lazy ones included."""
    return sorted(set(globals()) | set(__all__) | {"__version__"})


class _Package(_types.ModuleType):
    """The package's module type: ``halfcar_mj.simulate`` stays the function.

    The import system binds each imported submodule as an attribute of its
    package, so the first ``import halfcar_mj.simulate`` anywhere would replace
    the function ``simulate`` with the module of that name. The submodule stays
    reachable through ``sys.modules`` and ``from halfcar_mj.simulate import ...``.
    """

    def __setattr__(self, name: str, value) -> None:
        if name == "simulate" and isinstance(value, _types.ModuleType):
            return
        super().__setattr__(name, value)


_sys.modules[__name__].__class__ = _Package
