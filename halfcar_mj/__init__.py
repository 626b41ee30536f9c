"""halfcar_mj: a half-car active suspension in MuJoCo, and controllers compared on it."""

from halfcar_mj import _gl

_gl.select_backend()  # before anything imports mujoco


from halfcar_mj.errors import HalfcarError, ParameterError, RenderError, ScenarioError  # noqa: E402
from halfcar_mj.params import VehicleParams  # noqa: E402

__all__ = [
    "HalfcarError",
    "ParameterError",
    "RenderError",
    "ScenarioError",
    "VehicleParams",
]
__version__ = "0.1.0"
