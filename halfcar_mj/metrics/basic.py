"""Basic signal metrics: RMS, peak and settling time."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from halfcar_mj import _checks
from halfcar_mj.cost import times
from halfcar_mj.metrics._arrays import _array, _positive


def rms(y: Any, axis: int = 0) -> Any:
    """Root mean square over samples, ``sqrt(mean(y^2))``.

    Parameters
    ----------
    y : array_like
        Uniformly sampled signal, any unit.
    axis : int, optional
        Sample axis (default 0).

    Returns
    -------
    float or numpy.ndarray
        RMS in the unit of ``y``; a float for 1-D input, one value per column
        for (N, k) input.
    """
    return _over_samples(y, lambda ya: np.sqrt(np.mean(ya**2, axis=axis)))


def peak(y: Any, axis: int = 0) -> Any:
    """Largest absolute value, ``max |y|``.

    Parameters
    ----------
    y : array_like
        Signal, any unit.
    axis : int, optional
        Sample axis (default 0).

    Returns
    -------
    float or numpy.ndarray
        Peak in the unit of ``y``; a float for 1-D input, one value per column
        for (N, k) input.
    """
    return _over_samples(y, lambda ya: np.max(np.abs(ya), axis=axis))


def _over_samples(y: Any, reduce: Callable[[np.ndarray], Any]) -> Any:
    """``reduce`` of the checked signal: a float for a scalar result, else the array."""
    out = reduce(_array("y", y, "signal units"))
    return float(out) if np.ndim(out) == 0 else out


def settling_time(t: Any, y: Any, band: float = 0.02, reference: float | None = None,
                  atol: float = 0.0) -> float:
    """Time after which ``|y|`` stays within ``band * reference`` to the end of the record.

    ``y`` is a deviation from its target (the package's displacements are
    measured from equilibrium, so the target is 0); subtract the target first
    otherwise. The threshold is ``band * |reference|``, by default
    ``band * max|y|`` (the 2 % settling time). The crossing out of the last
    excursion is placed by linear interpolation between the last sample outside
    the band and the next one, so the result is not quantised to the sampling.
    Only the record given is read: a signal still outside the band at its last
    sample is ``inf``, never extrapolated.

    ``atol`` is an absolute floor under the band: the threshold is
    ``max(band * |reference|, atol)``. Without it a signal that is only
    rounding noise (a car at rest on a flat road, ``|y| ~ 1e-16``) has a
    relative band of the same noise and is reported as never settling; with it,
    a signal that never leaves the floor settles at 0.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times in s, increasing.
    y : array_like, shape (N,)
        Signal, any unit.
    band : float, optional
        Band as a fraction of the reference, > 0 (default 0.02).
    reference : float or None, optional
        Reference amplitude in the unit of ``y``; ``None`` uses ``max|y|``.
    atol : float, optional
        Absolute floor of the threshold in the unit of ``y``, >= 0 (default 0:
        purely relative band). :func:`~halfcar_mj.metrics.summary` uses
        :data:`~halfcar_mj.metrics.SETTLING_ATOL`.

    Returns
    -------
    float
        Settling time in s, measured from ``t[0]``. 0 if ``|y|`` never leaves
        the band (including an all-zero signal, and any signal within
        ``atol``); ``inf`` if the last sample is still outside it (not settled
        within the record).
    """
    ta = times(t)
    ya = _array("y", y, "signal units", shape=(ta.size,))
    band = _positive("band", band, "fraction of the reference")
    if reference is None:
        ref = float(np.max(np.abs(ya)))
    else:
        ref = abs(_checks.number("reference", reference, "in the unit of y"))
    floor = _checks.number("atol", atol, "in the unit of y", low=0.0)
    threshold = max(band * ref, floor)
    mag = np.abs(ya)
    outside = np.flatnonzero(mag > threshold)
    if outside.size == 0:
        return 0.0
    last = int(outside[-1])
    if last == ta.size - 1:
        return math.inf
    y0, y1 = mag[last], mag[last + 1]
    frac = (y0 - threshold) / (y0 - y1)  # y0 > threshold >= y1
    return float(ta[last] + frac * (ta[last + 1] - ta[last]) - ta[0])
