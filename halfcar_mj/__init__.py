"""halfcar_mj: a half-car active suspension in MuJoCo, and controllers compared on it.

>>> import halfcar_mj
>>> result = halfcar_mj.simulate("lqr", "seed")      # doctest: +SKIP
>>> Q, R = halfcar_mj.load_scenario("seed").weights()                 # doctest: +SKIP
>>> halfcar_mj.metrics.summary(result, Q, R)                           # doctest: +SKIP

Note: ``halfcar_mj.simulate`` is the function; the module of the same name is
``halfcar_mj.simulate`` in ``sys.modules`` (``from halfcar_mj.simulate import SimResult``).
"""

from importlib import metadata as _metadata

from halfcar_mj import _gl

_gl.select_backend()  # before anything imports mujoco

from halfcar_mj import metrics, road  # noqa: E402
from halfcar_mj.errors import (  # noqa: E402
    HalfcarError,
    ParameterError,
    RenderError,
    ScenarioError,
)
from halfcar_mj.params import VehicleParams  # noqa: E402
from halfcar_mj.scenario import Scenario, load_scenario  # noqa: E402
from halfcar_mj.simulate import SimResult, simulate  # noqa: E402

__all__ = [
    "HalfcarError",
    "ParameterError",
    "RenderError",
    "RunFailure",
    "Scenario",
    "ScenarioError",
    "SimResult",
    "VehicleParams",
    "load_scenario",
    "metrics",
    "road",
    "simulate",
    "simulate_many",
]
try:  # the one source of the version is pyproject.toml
    __version__ = _metadata.version("halfcar-mj")
except _metadata.PackageNotFoundError:  # pragma: no cover (running from a bare source tree)
    __version__ = "0+unknown"


def __getattr__(name: str):
    # simulate_many and RunFailure live in halfcar_mj.batch (mujoco.batch, numba):
    # imported on first use, so ``import halfcar_mj`` stays light.
    if name in ("simulate_many", "RunFailure"):
        from halfcar_mj import batch

        return getattr(batch, name)
    raise AttributeError(f"module 'halfcar_mj' has no attribute {name!r}")
