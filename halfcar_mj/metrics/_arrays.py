"""Array checks shared by the metric modules (one message format, see halfcar_mj._checks)."""

from __future__ import annotations

from typing import Any

import numpy as np

from halfcar_mj import _checks
from halfcar_mj.errors import ParameterError


def _array(name: str, value: Any, unit: str, ndim: int | None = None,
           shape: tuple[int | None, ...] | None = None) -> np.ndarray:
    """``value`` as a finite float64 array of the given rank / shape, else ParameterError."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError(
            f"{name} must be an array of numbers in {unit}, got {_checks.show(value)}"
        ) from None
    if shape is not None:
        ok = arr.ndim == len(shape) and all(
            want is None or want == got for want, got in zip(shape, arr.shape, strict=True)
        )
        if not ok:
            want_txt = "(" + ", ".join("N" if d is None else str(d) for d in shape)
            want_txt += ",)" if len(shape) == 1 else ")"
            raise ParameterError(f"{name} must have shape {want_txt}, found {arr.shape}")
    elif ndim is not None and arr.ndim != ndim:
        raise ParameterError(f"{name} must be a {ndim}-D array in {unit}, found shape "
                             f"{arr.shape}")
    if arr.size == 0:
        raise ParameterError(f"{name} must not be empty, found shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be finite, found a nan or inf value")
    return arr


def _positive(name: str, value: Any, unit: str) -> float:
    return _checks.number(name, value, unit, low=0.0, strict=True)
