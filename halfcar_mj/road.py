"""Road height profiles along the travel distance.

A road is a height profile ``z(s)`` (m, positive up) sampled on a uniform grid of
the travel distance ``s`` (m). The MuJoCo model turns the samples into a
heightfield whose triangles interpolate linearly between columns, so this module
interpolates piecewise linearly too: :meth:`RoadProfile.height` is ``np.interp``
on the grid and :meth:`RoadProfile.slope` is the slope of the linear segment.

Every constructor takes the total grid ``length`` (m) and spacing ``ds`` (m); the
number of cells is ``round(length / ds)``, so the last sample sits at
``s0 + round(length / ds) * ds``. Feature positions (``start``, ``end``) are
distances along the road in m, on the same axis as the grid (``s0`` is the
distance of the first sample, 0 by default). A feature must lie inside the grid.
The grid holds a feature's extreme exactly only where it falls on a sample; the
defaults are chosen so that it does at the default ``ds``.

Each profile carries an ``info`` dict with its kind and every option, so
``make(**profile.info)`` rebuilds the same road (except for an ISO 8608 road
built from a ``numpy.random.Generator`` rather than an integer seed).

Kinds (:data:`ROAD_KINDS`): ``flat``, ``bump`` (:func:`speed_bump`), ``step``,
``sine``, ``chirp``, ``pothole``, ``iso8608``.
"""

from __future__ import annotations

import inspect
import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from halfcar_mj.errors import ParameterError

#: Default grid spacing, m. 2 cm keeps a 0.6 m pothole at 30 cells and the
#: shortest default ISO 8608 wavelength (4 * ds = 8 cm) at 4 cells.
DEFAULT_DS: float = 0.02
#: Default grid length, m.
DEFAULT_LENGTH: float = 100.0
#: Largest number of grid samples a constructor will allocate.
MAX_SAMPLES: int = 50_000_000

#: ISO 8608 reference spatial frequency n0, cycles/m.
ISO8608_N0: float = 0.1
#: ISO 8608 displacement PSD level Gd(n0) of each road class, m^3 (the geometric
#: mean of the class bounds; one-sided PSD in m^2 per cycle/m).
ISO8608_GD0: dict[str, float] = {
    cls: 16e-6 * 4**i for i, cls in enumerate("ABCDEFGH")
}

# A grid position within this many cells of a sample counts as on the sample.
_GRID_TOL: float = 1e-9


# --------------------------------------------------------------------------- checks


def _number(name: str, value: Any, unit: str, *, low: float | None = None,
            low_inclusive: bool = True, allow_none: bool = False) -> float | None:
    """Return ``value`` as a finite float or raise a one-line ParameterError."""
    if value is None and allow_none:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} must be a finite number in {unit}, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ParameterError(f"{name} must be a finite number in {unit}, got {value!r}")
    if low is not None:
        if low_inclusive and v < low:
            raise ParameterError(f"{name} must be >= {low:g} {unit}, got {value!r}")
        if not low_inclusive and v <= low:
            raise ParameterError(f"{name} must be > {low:g} {unit}, got {value!r}")
    return v


def _choice(name: str, value: Any, options: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in options:
        raise ParameterError(f"{name} must be one of {', '.join(options)}, got {value!r}")
    return value


# --------------------------------------------------------------------------- profile


@dataclass(frozen=True, eq=False)
class RoadProfile:
    """A road height profile on a uniform grid of travel distance.

    Parameters
    ----------
    name : str
        Short name used in results and reports (``"bump"``, ``"iso8608-C"``, ...).
    z : array_like, shape (M,)
        Heights in m at ``s_i = s0 + i * ds``, ``M >= 2``, all finite. Stored as
        a read-only float64 copy.
    ds : float
        Grid spacing in m, > 0.
    s0 : float, optional
        Travel distance of the first sample in m (default 0).
    info : dict, optional
        JSON-serialisable description: ``"kind"`` plus every constructor option,
        so that ``make(**info)`` rebuilds the profile.

    Notes
    -----
    Two profiles compare equal when name, grid, heights and info are equal.
    Profiles are immutable and therefore not hashable (they hold an array).
    """

    name: str
    z: np.ndarray
    ds: float
    s0: float = 0.0
    info: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ParameterError(f"name must be a non-empty str, got {self.name!r}")
        try:
            z = np.array(self.z, dtype=np.float64)
        except (TypeError, ValueError):
            raise ParameterError(
                f"z must be a 1-D array of heights in m, got {type(self.z).__name__}"
            ) from None
        if z.ndim != 1 or z.size < 2:
            raise ParameterError(
                f"z must be a 1-D array of at least 2 heights in m, got shape {z.shape}"
            )
        if not np.all(np.isfinite(z)):
            bad = int(np.flatnonzero(~np.isfinite(z))[0])
            raise ParameterError(f"z must be finite, got {float(z[bad])!r} at index {bad}")
        z.setflags(write=False)
        ds = _number("ds", self.ds, "m", low=0.0, low_inclusive=False)
        s0 = _number("s0", self.s0, "m")
        if not isinstance(self.info, dict):
            raise ParameterError(f"info must be a dict, got {type(self.info).__name__}")
        object.__setattr__(self, "z", z)
        object.__setattr__(self, "ds", ds)
        object.__setattr__(self, "s0", s0)
        slopes = np.append(np.diff(z) / ds, 0.0)
        slopes.setflags(write=False)
        object.__setattr__(self, "_slopes", slopes)

    # ---------------------------------------------------------------- grid

    @property
    def s(self) -> np.ndarray:
        """numpy.ndarray, shape (M,): travel distance of every sample, m."""
        return self.s0 + self.ds * np.arange(self.z.size)

    @property
    def s_end(self) -> float:
        """float: travel distance of the last sample, m."""
        return self.s0 + self.ds * (self.z.size - 1)

    @property
    def length(self) -> float:
        """float: grid length ``s_end - s0``, m."""
        return self.ds * (self.z.size - 1)

    # ---------------------------------------------------------------- queries

    def height(self, s: Any) -> np.ndarray:
        """Road height at travel distance ``s``, piecewise linear between samples.

        Parameters
        ----------
        s : array_like
            Travel distance in m, any shape.

        Returns
        -------
        numpy.ndarray
            Height in m, same shape as ``s``. Outside the grid the first or last
            sample's height is held.
        """
        return np.interp(np.asarray(s, dtype=np.float64), self.s, self.z)

    def slope(self, s: Any) -> np.ndarray:
        """Road slope dz/ds at travel distance ``s``.

        Parameters
        ----------
        s : array_like
            Travel distance in m, any shape.

        Returns
        -------
        numpy.ndarray
            Slope (m/m, dimensionless) of the linear segment containing ``s``,
            same shape as ``s``. Right-continuous: on a sample ``s_i`` it is the
            slope of the segment ``[s_i, s_{i+1}]``. Zero for ``s < s0`` and
            ``s >= s_end``, where :meth:`height` holds the edge value.
        """
        s = np.asarray(s, dtype=np.float64)
        cell = np.floor((s - self.s0) / self.ds + _GRID_TOL)
        inside = (cell >= 0) & (cell < self.z.size - 1)
        idx = np.where(inside, cell, self.z.size - 1).astype(np.intp)
        return np.where(inside, self._slopes[idx], 0.0)

    def under_wheels(self, t: Any, speed: float, s_cg0: float, l_front: float,
                     l_rear: float) -> tuple[np.ndarray, np.ndarray]:
        """Road height and road vertical velocity under both wheels.

        The car drives at constant ``speed`` in +s. At time ``t`` its centre of
        gravity is at ``s_cg0 + speed * t``, the front wheel ``l_front`` ahead of
        it and the rear wheel ``l_rear`` behind it, so the rear wheel sees the
        front wheel's road ``(l_front + l_rear) / speed`` later.

        Parameters
        ----------
        t : array_like, shape (N,) or scalar
            Time in s.
        speed : float
            Forward speed in m/s.
        s_cg0 : float
            Travel distance of the centre of gravity at ``t = 0``, m.
        l_front, l_rear : float
            Distance from the centre of gravity to the front / rear axle, m, >= 0.

        Returns
        -------
        z : numpy.ndarray, shape (N, 2)
            Road height under the front (column 0) and rear (column 1) wheel, m.
        zdot : numpy.ndarray, shape (N, 2)
            Road vertical velocity seen by each wheel, ``speed * slope``, m/s.
        """
        t = np.asarray(t, dtype=np.float64)
        if t.ndim > 1:
            raise ParameterError(f"t must be a scalar or 1-D array of times in s, got shape "
                                 f"{t.shape}")
        t = np.atleast_1d(t)
        if not np.all(np.isfinite(t)):
            raise ParameterError("t must be finite, got a non-finite time")
        speed = _number("speed", speed, "m/s")
        s_cg0 = _number("s_cg0", s_cg0, "m")
        l_front = _number("l_front", l_front, "m", low=0.0)
        l_rear = _number("l_rear", l_rear, "m", low=0.0)
        s_cg = s_cg0 + speed * t
        s_w = np.column_stack((s_cg + l_front, s_cg - l_rear))
        return self.height(s_w), speed * self.slope(s_w)

    # ---------------------------------------------------------------- dunder

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, RoadProfile):
            return NotImplemented
        return (self.name == other.name and self.ds == other.ds and self.s0 == other.s0
                and self.info == other.info and np.array_equal(self.z, other.z))

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return (f"RoadProfile(name={self.name!r}, samples={self.z.size}, ds={self.ds:g}, "
                f"s0={self.s0:g}, s_end={self.s_end:g})")


# --------------------------------------------------------------------------- helpers


def _grid(length: Any, ds: Any, s0: Any) -> tuple[np.ndarray, float, float, float]:
    """Validate the grid options and return (s, length, ds, s0)."""
    length = _number("length", length, "m", low=0.0, low_inclusive=False)
    ds = _number("ds", ds, "m", low=0.0, low_inclusive=False)
    s0 = _number("s0", s0, "m")
    cells = round(length / ds)
    if cells < 1:
        raise ParameterError(f"length must be at least ds = {ds:g} m, got {length:g}")
    if cells + 1 > MAX_SAMPLES:
        raise ParameterError(f"length / ds must give at most {MAX_SAMPLES} samples, got "
                             f"{cells + 1} (length {length:g} m, ds {ds:g} m)")
    return s0 + ds * np.arange(cells + 1), length, ds, s0


def _inside(name: str, start: float, end: float, s: np.ndarray) -> None:
    """Raise if the feature interval [start, end] is not inside the grid."""
    if start < s[0] - 1e-9 or end > s[-1] + 1e-9:
        raise ParameterError(
            f"{name} must lie inside the road [{s[0]:g}, {s[-1]:g}] m, got [{start:g}, "
            f"{end:g}] m (move it or increase length)"
        )


def _raised_cosine(x: np.ndarray) -> np.ndarray:
    """0.5 * (1 - cos(2 pi x)) on 0 <= x <= 1, zero elsewhere."""
    inside = (x > 0.0) & (x < 1.0)
    return np.where(inside, 0.5 * (1.0 - np.cos(2.0 * np.pi * np.clip(x, 0.0, 1.0))), 0.0)


def _smooth_ramp(x: np.ndarray) -> np.ndarray:
    """0 for x <= 0, 0.5 * (1 - cos(pi x)) on 0 < x < 1, 1 for x >= 1."""
    xc = np.clip(x, 0.0, 1.0)
    return 0.5 * (1.0 - np.cos(np.pi * xc))


def _profile(name: str, z: np.ndarray, ds: float, s0: float, info: dict) -> RoadProfile:
    return RoadProfile(name=name, z=z, ds=ds, s0=s0, info=info)


# --------------------------------------------------------------------------- kinds


def flat(length: float = DEFAULT_LENGTH, ds: float = DEFAULT_DS, *,
         s0: float = 0.0) -> RoadProfile:
    """A flat road at height 0.

    Parameters
    ----------
    length : float, optional
        Grid length in m (default 100).
    ds : float, optional
        Grid spacing in m (default 0.02).
    s0 : float, optional
        Travel distance of the first sample in m (default 0).

    Returns
    -------
    RoadProfile
        Named ``"flat"``.
    """
    s, length, ds, s0 = _grid(length, ds, s0)
    info = {"kind": "flat", "length": length, "ds": ds, "s0": s0}
    return _profile("flat", np.zeros_like(s), ds, s0, info)


BUMP_SHAPES: tuple[str, ...] = ("cosine", "sine", "trapezoid", "triangle")


def speed_bump(amplitude: float = 0.1, bump_length: float = 3.0, start: float = 20.0,
               shape: str = "cosine", length: float = DEFAULT_LENGTH,
               ds: float = DEFAULT_DS, *, s0: float = 0.0) -> RoadProfile:
    """A single speed bump on an otherwise flat road.

    With ``x = (s - start) / bump_length`` and ``a = amplitude``, zero outside
    ``0 <= x <= 1``:

    ============  ==============================================================
    shape         profile on 0 <= x <= 1
    ============  ==============================================================
    ``cosine``    raised cosine ``a/2 * (1 - cos(2 pi x))`` (default)
    ``sine``      half sine ``a * sin(pi x)``
    ``trapezoid`` linear ramps over the first and last quarter, flat top ``a``
    ``triangle``  linear up to ``a`` at ``x = 1/2``, linear down
    ============  ==============================================================

    The seed paper fixes only the amplitude (0.1 m). The raised cosine is the
    default because it is the usual single-bump test input of the active
    suspension literature and is the smoothest of these shapes: its slope, and
    so the road velocity ``speed * slope`` seen by the wheel, is continuous and
    zero at both ends, so the excitation has no velocity jump. The half sine has
    a slope jump (a velocity step) at both edges; the trapezoid and triangle
    have slope jumps at their corners. The default 3 m length is a typical
    road-hump length (passed in 0.3 s at 10 m/s, about 3 Hz).

    Parameters
    ----------
    amplitude : float, optional
        Peak height in m, >= 0 (default 0.1).
    bump_length : float, optional
        Length of the bump along the road in m, > 0 (default 3).
    start : float, optional
        Travel distance where the bump begins in m (default 20).
    shape : str, optional
        One of :data:`BUMP_SHAPES` (default ``"cosine"``).
    length, ds : float, optional
        Grid length (default 100) and spacing (default 0.02), m.
    s0 : float, optional
        Travel distance of the first sample in m (default 0).

    Returns
    -------
    RoadProfile
        Named ``"bump"``.
    """
    s, length, ds, s0 = _grid(length, ds, s0)
    a = _number("amplitude", amplitude, "m", low=0.0)
    bl = _number("bump_length", bump_length, "m", low=0.0, low_inclusive=False)
    start = _number("start", start, "m")
    shape = _choice("shape", shape, BUMP_SHAPES)
    _inside("the bump", start, start + bl, s)
    x = (s - start) / bl
    inside = (x > 0.0) & (x < 1.0)
    if shape == "cosine":
        z = a * _raised_cosine(x)
    elif shape == "sine":
        z = np.where(inside, a * np.sin(np.pi * np.clip(x, 0.0, 1.0)), 0.0)
    elif shape == "trapezoid":
        z = np.where(inside, a * np.clip(np.minimum(x, 1.0 - x) * 4.0, 0.0, 1.0), 0.0)
    else:  # triangle
        z = np.where(inside, a * np.clip(np.minimum(x, 1.0 - x) * 2.0, 0.0, 1.0), 0.0)
    info = {"kind": "bump", "amplitude": a, "bump_length": bl, "start": start,
            "shape": shape, "length": length, "ds": ds, "s0": s0}
    return _profile("bump", z, ds, s0, info)


def step(height: float = 0.05, start: float = 20.0, rise_length: float | None = None,
         length: float = DEFAULT_LENGTH, ds: float = DEFAULT_DS, *,
         s0: float = 0.0) -> RoadProfile:
    """A step up (or down) in road height.

    The height rises from 0 to ``height`` along a half-cosine ramp
    ``height/2 * (1 - cos(pi (s - start) / rise_length))`` on
    ``[start, start + rise_length]`` and stays at ``height`` after it.

    Parameters
    ----------
    height : float, optional
        Step height in m, negative for a step down (default 0.05).
    start : float, optional
        Travel distance where the rise begins in m (default 20).
    rise_length : float or None, optional
        Length of the rise in m, > 0. ``None`` (default) rises over one grid
        cell ``ds``, the sharpest step the linearly interpolated grid can hold.
    length, ds : float, optional
        Grid length (default 100) and spacing (default 0.02), m.
    s0 : float, optional
        Travel distance of the first sample in m (default 0).

    Returns
    -------
    RoadProfile
        Named ``"step"``.
    """
    s, length, ds, s0 = _grid(length, ds, s0)
    h = _number("height", height, "m")
    start = _number("start", start, "m")
    rise = _number("rise_length", rise_length, "m", low=0.0, low_inclusive=False,
                   allow_none=True)
    rise_used = ds if rise is None else rise
    _inside("the step", start, start + rise_used, s)
    z = h * _smooth_ramp((s - start) / rise_used)
    info = {"kind": "step", "height": h, "start": start, "rise_length": rise,
            "length": length, "ds": ds, "s0": s0}
    return _profile("step", z, ds, s0, info)


def sine(amplitude: float = 0.02, wavelength: float = 5.0, start: float = 10.0,
         cycles: float | None = None, length: float = DEFAULT_LENGTH,
         ds: float = DEFAULT_DS, *, s0: float = 0.0) -> RoadProfile:
    """A sinusoidal road ``amplitude * sin(2 pi (s - start) / wavelength)``.

    Zero before ``start``; the wave starts at height 0 going up (the slope jumps
    from 0 to ``2 pi amplitude / wavelength`` at ``start``). At constant speed
    ``v`` the wheels see a temporal frequency ``v / wavelength`` Hz.

    Parameters
    ----------
    amplitude : float, optional
        Half peak-to-peak height in m, >= 0 (default 0.02).
    wavelength : float, optional
        Wavelength in m, > 0 (default 5: 2 Hz at 10 m/s).
    start : float, optional
        Travel distance where the wave begins in m (default 10).
    cycles : float or None, optional
        Number of wavelengths, > 0; the road is flat again after them (a whole
        number ends at height 0). ``None`` (default) runs to the end of the grid.
    length, ds : float, optional
        Grid length (default 100) and spacing (default 0.02), m.
    s0 : float, optional
        Travel distance of the first sample in m (default 0).

    Returns
    -------
    RoadProfile
        Named ``"sine"``.
    """
    s, length, ds, s0 = _grid(length, ds, s0)
    a = _number("amplitude", amplitude, "m", low=0.0)
    lam = _number("wavelength", wavelength, "m", low=0.0, low_inclusive=False)
    start = _number("start", start, "m")
    n_cyc = _number("cycles", cycles, "cycles", low=0.0, low_inclusive=False,
                    allow_none=True)
    end = s[-1] if n_cyc is None else start + n_cyc * lam
    _inside("the sine section", start, end, s)
    on = (s >= start) & (s <= end)
    z = np.where(on, a * np.sin(2.0 * np.pi * (s - start) / lam), 0.0)
    info = {"kind": "sine", "amplitude": a, "wavelength": lam, "start": start,
            "cycles": n_cyc, "length": length, "ds": ds, "s0": s0}
    return _profile("sine", z, ds, s0, info)


CHIRP_SWEEPS: tuple[str, ...] = ("log", "linear")


def chirp(amplitude: float = 0.02, wavelength_start: float = 10.0,
          wavelength_end: float = 0.5, start: float = 10.0, end: float = 90.0,
          sweep: str = "log", length: float = DEFAULT_LENGTH, ds: float = DEFAULT_DS, *,
          s0: float = 0.0) -> RoadProfile:
    """A sine sweep in spatial frequency, ``amplitude * sin(theta(s))``.

    The spatial frequency ``n(s) = dtheta/ds / (2 pi)`` (cycles/m) goes from
    ``n_a = 1 / wavelength_start`` at ``start`` to ``n_b = 1 / wavelength_end``
    at ``end``. With ``x = s - start`` and ``D = end - start``:

    * ``sweep="log"`` (default): ``n(s) = n_a * (n_b / n_a) ** (x / D)``, equal
      distance per octave, so every octave of the suspension's frequency
      response gets the same road length; ``theta = 2 pi n_a D (r ** (x / D) - 1)
      / ln r`` with ``r = n_b / n_a``.
    * ``sweep="linear"``: ``n(s) = n_a + (n_b - n_a) x / D``,
      ``theta = 2 pi (n_a x + (n_b - n_a) x**2 / (2 D))``.

    At constant speed ``v`` the temporal frequency is ``v * n(s)``. Zero outside
    ``[start, end]``; the sweep begins at height 0.

    Parameters
    ----------
    amplitude : float, optional
        Half peak-to-peak height in m, >= 0 (default 0.02).
    wavelength_start, wavelength_end : float, optional
        Wavelengths in m at ``start`` (default 10) and ``end`` (default 0.5),
        > 0, at least 2 * ds each; at 10 m/s the default sweeps 1 to 20 Hz.
    start, end : float, optional
        Travel distances where the sweep begins (default 10) and ends
        (default 90), m, ``end > start``.
    sweep : str, optional
        ``"log"`` (default) or ``"linear"``.
    length, ds : float, optional
        Grid length (default 100) and spacing (default 0.02), m.
    s0 : float, optional
        Travel distance of the first sample in m (default 0).

    Returns
    -------
    RoadProfile
        Named ``"chirp"``.
    """
    s, length, ds, s0 = _grid(length, ds, s0)
    a = _number("amplitude", amplitude, "m", low=0.0)
    lam_a = _number("wavelength_start", wavelength_start, "m", low=2.0 * ds)
    lam_b = _number("wavelength_end", wavelength_end, "m", low=2.0 * ds)
    start = _number("start", start, "m")
    end = _number("end", end, "m")
    sweep = _choice("sweep", sweep, CHIRP_SWEEPS)
    if end <= start:
        raise ParameterError(f"end must be > start = {start:g} m, got {end:g}")
    _inside("the chirp", start, end, s)
    span = end - start
    n_a, n_b = 1.0 / lam_a, 1.0 / lam_b
    x = np.clip(s - start, 0.0, span)
    if sweep == "linear" or math.isclose(n_a, n_b):
        theta = 2.0 * np.pi * (n_a * x + (n_b - n_a) * x**2 / (2.0 * span))
    else:
        r = n_b / n_a
        theta = 2.0 * np.pi * n_a * span * (r ** (x / span) - 1.0) / math.log(r)
    z = np.where((s >= start) & (s <= end), a * np.sin(theta), 0.0)
    info = {"kind": "chirp", "amplitude": a, "wavelength_start": lam_a,
            "wavelength_end": lam_b, "start": start, "end": end, "sweep": sweep,
            "length": length, "ds": ds, "s0": s0}
    return _profile("chirp", z, ds, s0, info)


def pothole(depth: float = 0.05, pothole_length: float = 0.6, start: float = 20.0,
            length: float = DEFAULT_LENGTH, ds: float = DEFAULT_DS, *,
            s0: float = 0.0) -> RoadProfile:
    """A single pothole: a negative raised cosine.

    ``z = -depth/2 * (1 - cos(2 pi (s - start) / pothole_length))`` on
    ``[start, start + pothole_length]``, zero elsewhere; the deepest point,
    ``-depth``, is in the middle.

    Parameters
    ----------
    depth : float, optional
        Depth in m, >= 0 (default 0.05).
    pothole_length : float, optional
        Length along the road in m, > 0 (default 0.6, a whole even number of
        default cells, so the deepest point falls on a sample).
    start : float, optional
        Travel distance where the pothole begins in m (default 20).
    length, ds : float, optional
        Grid length (default 100) and spacing (default 0.02), m.
    s0 : float, optional
        Travel distance of the first sample in m (default 0).

    Returns
    -------
    RoadProfile
        Named ``"pothole"``.
    """
    s, length, ds, s0 = _grid(length, ds, s0)
    d = _number("depth", depth, "m", low=0.0)
    pl = _number("pothole_length", pothole_length, "m", low=0.0, low_inclusive=False)
    start = _number("start", start, "m")
    _inside("the pothole", start, start + pl, s)
    z = -d * _raised_cosine((s - start) / pl)
    info = {"kind": "pothole", "depth": d, "pothole_length": pl, "start": start,
            "length": length, "ds": ds, "s0": s0}
    return _profile("pothole", z, ds, s0, info)


def iso8608_psd(n: Any, road_class: str) -> np.ndarray:
    """ISO 8608 displacement PSD ``Gd(n) = Gd(n0) * (n / n0) ** -2``.

    Parameters
    ----------
    n : array_like
        Spatial frequency in cycles/m, > 0.
    road_class : str
        ``"A"`` .. ``"H"``.

    Returns
    -------
    numpy.ndarray
        One-sided displacement PSD in m^3 (m^2 per cycle/m), same shape as ``n``.
    """
    cls = _road_class(road_class)
    n = np.asarray(n, dtype=np.float64)
    return ISO8608_GD0[cls] * (n / ISO8608_N0) ** -2.0


def _road_class(road_class: Any) -> str:
    if not isinstance(road_class, str) or road_class.upper() not in ISO8608_GD0:
        raise ParameterError(f"road_class must be one of A..H, got {road_class!r}")
    return road_class.upper()


def iso8608(road_class: str, seed: int | np.random.Generator,
            length: float = DEFAULT_LENGTH, ds: float = DEFAULT_DS, n_min: float = 0.011,
            n_max: float | None = None, start: float = 0.0, fade_in: float = 5.0, *,
            s0: float = 0.0) -> RoadProfile:
    """A random road of an ISO 8608 class, by a sum of cosines.

    The displacement PSD is ``Gd(n) = Gd(n0) (n / n0) ** -2`` with
    ``n0 = 0.1`` cycles/m and ``Gd(n0)`` = 16, 64, 256, 1024, 4096, 16384,
    65536, 262144 x 1e-6 m^3 for classes A..H (:data:`ISO8608_GD0`, the geometric
    mean of each class). The PSD is **one-sided** in cycles/m: the height
    variance is ``integral of Gd(n) dn`` over ``n > 0``, which is what
    ``scipy.signal.welch(z, fs=1/ds)`` estimates.

    The road is ``sum_k A_k cos(2 pi n_k (s - s0) + phi_k)`` over the grid's
    harmonic frequencies ``n_k = k / (M ds)`` (``M`` samples) with
    ``n_min <= n_k <= n_max``, amplitudes ``A_k = sqrt(2 Gd(n_k) dn)``,
    ``dn = 1 / (M ds)``, and phases ``phi_k`` uniform on [0, 2 pi) drawn from the
    seed; it is evaluated with one inverse real FFT, so it is periodic over the
    grid and the lowest frequency present is ``max(n_min, 1 / (M ds))``. The
    amplitudes are deterministic (the usual random-phase method), so every
    seed's spectrum has exactly the class level; only the phases are random.
    Changing ``length`` or ``ds`` changes the frequency set, so it gives a
    different road for the same seed; with the same seed and grid, the classes
    differ only by a height scale (x2 per class).

    The random part is multiplied by a half-cosine fade-in from 0 at ``start``
    to 1 at ``start + fade_in`` and is zero before ``start``, so a car starting
    at rest on a flat section is not kicked by a height or velocity jump.

    Parameters
    ----------
    road_class : str
        ``"A"`` (very good) .. ``"H"`` (very poor); lower case is accepted.
    seed : int or numpy.random.Generator
        Seed (>= 0) or generator for the phases. The same integer seed and
        options give an identical road.
    length, ds : float, optional
        Grid length (default 100) and spacing (default 0.02), m.
    n_min : float, optional
        Lowest spatial frequency in cycles/m, > 0 (default 0.011, the lower end
        of ISO 8608's band, a 91 m wavelength).
    n_max : float or None, optional
        Highest spatial frequency in cycles/m, below the grid's Nyquist
        frequency ``1 / (2 ds)``. ``None`` (default) uses half of it,
        ``1 / (4 ds)`` (12.5 cycles/m at ds = 0.02 m), so the shortest wavelength
        spans at least 4 cells of the linearly interpolated grid. This is above
        ISO 8608's 2.83 cycles/m; pass ``n_max=2.83`` for the standard's band
        (the road velocity ``speed * slope`` grows with n_max).
    start : float, optional
        Travel distance where the random road begins in m (default 0).
    fade_in : float, optional
        Fade-in length in m, >= 0 (default 5; 0 disables it).
    s0 : float, optional
        Travel distance of the first sample in m (default 0).

    Returns
    -------
    RoadProfile
        Named ``"iso8608-<class>"``. ``info["seed"]`` is the integer seed, or
        ``None`` when a Generator was given (the road then cannot be rebuilt
        from ``info``).
    """
    cls = _road_class(road_class)
    if isinstance(seed, np.random.Generator):
        rng, seed_info = seed, None
    elif isinstance(seed, numbers.Integral) and not isinstance(seed, bool) and seed >= 0:
        rng, seed_info = np.random.default_rng(int(seed)), int(seed)
    else:
        raise ParameterError(
            f"seed must be an int >= 0 or a numpy.random.Generator, got {seed!r}"
        )
    s, length, ds, s0 = _grid(length, ds, s0)
    nyquist = 0.5 / ds
    lo = _number("n_min", n_min, "cycles/m", low=0.0, low_inclusive=False)
    hi = _number("n_max", n_max, "cycles/m", low=0.0, low_inclusive=False, allow_none=True)
    if hi is None:
        hi_used = 0.5 * nyquist
    else:
        if hi > nyquist:
            raise ParameterError(f"n_max must be <= the grid's Nyquist frequency 1/(2 ds) = "
                                 f"{nyquist:g} cycles/m, got {hi:g}")
        hi_used = hi
    if lo >= hi_used:
        raise ParameterError(f"n_min must be < n_max = {hi_used:g} cycles/m, got {lo:g}")
    start = _number("start", start, "m")
    fade = _number("fade_in", fade_in, "m", low=0.0)
    _inside("start", start, start, s)

    m = s.size
    dn = 1.0 / (m * ds)
    k = np.arange(m // 2 + 1)
    n_k = k * dn
    use = (n_k >= lo) & (n_k <= hi_used) & (k > 0) & (2 * k < m)  # no DC, no Nyquist bin
    if not np.any(use):
        raise ParameterError(f"length must hold at least one wavelength in [n_min, n_max]; "
                             f"got length {length:g} m for [{lo:g}, {hi_used:g}] cycles/m")
    amp = np.sqrt(2.0 * ISO8608_GD0[cls] * (n_k[use] / ISO8608_N0) ** -2.0 * dn)
    phase = rng.uniform(0.0, 2.0 * np.pi, size=int(np.count_nonzero(use)))
    spec = np.zeros(k.size, dtype=np.complex128)
    spec[use] = 0.5 * m * amp * np.exp(1j * phase)
    z = np.fft.irfft(spec, n=m)
    if fade > 0.0:
        z *= _smooth_ramp((s - start) / fade)
    else:
        z *= s >= start
    info = {"kind": "iso8608", "road_class": cls, "seed": seed_info, "length": length,
            "ds": ds, "n_min": lo, "n_max": hi, "start": start, "fade_in": fade, "s0": s0}
    return _profile(f"iso8608-{cls}", z, ds, s0, info)


# --------------------------------------------------------------------------- by name

_BUILDERS: dict[str, Callable[..., RoadProfile]] = {
    "flat": flat,
    "bump": speed_bump,
    "step": step,
    "sine": sine,
    "chirp": chirp,
    "pothole": pothole,
    "iso8608": iso8608,
}

#: Names accepted by :func:`make`.
ROAD_KINDS: tuple[str, ...] = tuple(_BUILDERS)


def road_options(kind: str) -> tuple[str, ...]:
    """Names of the options :func:`make` accepts for ``kind``, in signature order."""
    if kind not in _BUILDERS:
        raise ParameterError(f"kind must be one of {', '.join(ROAD_KINDS)}, got {kind!r}")
    return tuple(inspect.signature(_BUILDERS[kind]).parameters)


def make(kind: str, **options: Any) -> RoadProfile:
    """Build a road by kind name.

    Parameters
    ----------
    kind : str
        One of :data:`ROAD_KINDS`.
    **options
        Keyword options of the kind's constructor (:func:`flat`,
        :func:`speed_bump`, :func:`step`, :func:`sine`, :func:`chirp`,
        :func:`pothole`, :func:`iso8608`).

    Returns
    -------
    RoadProfile

    Raises
    ------
    ParameterError
        For an unknown kind, an unknown or missing option, or a bad value.

    Examples
    --------
    >>> road = make("bump", amplitude=0.1, start=10.0)
    >>> make(**road.info) == road
    True
    """
    valid = road_options(kind)
    sig = inspect.signature(_BUILDERS[kind])
    for name in options:
        if name not in valid:
            raise ParameterError(
                f"unknown option {name!r} for road kind {kind!r}; valid options: "
                f"{', '.join(valid)}"
            )
    missing = [p.name for p in sig.parameters.values()
               if p.default is inspect.Parameter.empty and p.name not in options]
    if missing:
        raise ParameterError(f"road kind {kind!r} needs option {missing[0]!r}; valid options: "
                             f"{', '.join(valid)}")
    return _BUILDERS[kind](**options)
