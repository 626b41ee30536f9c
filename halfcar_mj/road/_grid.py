"""The road grid: its defaults, size limit and resolution checks.

Every road is sampled on a uniform grid ``s_i = s0 + i * ds`` (m). This module
holds the grid's defaults, the largest grid a constructor allocates
(:data:`MAX_SAMPLES`), and the checks that a grid resolves a feature
(:data:`MIN_SAMPLES_PER_FEATURE`) and contains it.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from halfcar_mj import _checks
from halfcar_mj.errors import ParameterError

#: Default grid spacing, m. 2 cm keeps a 0.6 m pothole at 30 cells and the
#: shortest default ISO 8608 wavelength (4 * ds = 8 cm) at 4 cells.
DEFAULT_DS: float = 0.02
#: Default grid length, m.
DEFAULT_LENGTH: float = 100.0
#: Largest number of grid samples (per track) a constructor will allocate:
#: 400 km at the default 2 cm; an ISO 8608 road of this size peaks near 1.3 GB.
MAX_SAMPLES: int = 20_000_000
#: Fewest grid samples per bump length, pothole length, step rise, sine
#: wavelength or shortest chirp wavelength (see the module docstring).
MIN_SAMPLES_PER_FEATURE: int = 16
#: Fewest grid samples per shortest ISO 8608 wavelength ``1 / n_max``.
MIN_SAMPLES_PER_ISO_WAVELENGTH: int = 4


def _floor_sig(x: float, digits: int = 4) -> float:
    """``x`` > 0 rounded down to ``digits`` significant digits."""
    scale = 10.0 ** (digits - 1 - math.floor(math.log10(x)))
    return math.floor(x * scale * (1.0 + 1e-12)) / scale


def _resolves(feature: str, size: float, ds: float,
              minimum: int = MIN_SAMPLES_PER_FEATURE, hint: str = "") -> None:
    """Refuse a grid spacing that gives fewer than ``minimum`` samples over ``size``."""
    if size < minimum * ds * (1.0 - 1e-9):
        raise ParameterError(
            f"ds = {ds:g} m under-samples {feature} ({size:.4g} m is {size / ds:.3g} samples, "
            f"at least {minimum} needed): use ds <= {_floor_sig(size / minimum):g} m{hint}"
        )


def _check_samples(samples: float, length: float, ds: float) -> None:
    """Refuse a grid of more than :data:`MAX_SAMPLES` samples per track."""
    if samples > MAX_SAMPLES:
        raise ParameterError(
            f"length / ds must give at most {MAX_SAMPLES} samples per track, got "
            f"{samples:.4g} (length {length:g} m, ds {ds:g} m)"
        )


def _grid(length: Any, ds: Any, s0: Any) -> tuple[np.ndarray, float, float, float]:
    """Validate the grid options and return (s, length, ds, s0).

    The sample count is checked against :data:`MAX_SAMPLES` before anything is
    allocated.
    """
    length = _checks.number("length", length, "m", low=0.0, strict=True)
    ds = _checks.number("ds", ds, "m", low=0.0, strict=True)
    s0 = _checks.number("s0", s0, "m")
    _check_samples(length / ds + 1, length, ds)
    cells = round(length / ds)
    if cells < 1:
        raise ParameterError(f"length must be at least ds = {ds:g} m, got {length:g}")
    return s0 + ds * np.arange(cells + 1), length, ds, s0


def _inside(name: str, start: float, end: float, s: np.ndarray) -> None:
    """Raise if the feature interval [start, end] is not inside the grid."""
    if start < s[0] - 1e-9 or end > s[-1] + 1e-9:
        raise ParameterError(
            f"{name} must lie inside the road [{s[0]:g}, {s[-1]:g}] m, got [{start:g}, "
            f"{end:g}] m (move it or increase length)"
        )

