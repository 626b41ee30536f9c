"""halfcar_mj: a half-car active suspension in MuJoCo, and controllers compared on it."""

from halfcar_mj.errors import HalfcarError, ParameterError, RenderError, ScenarioError
from halfcar_mj.params import VehicleParams

__all__ = [
    "HalfcarError",
    "ParameterError",
    "RenderError",
    "ScenarioError",
    "VehicleParams",
]
__version__ = "0.1.0"
