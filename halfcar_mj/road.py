"""Road height profiles along the travel distance, with a left and a right track.

A road is a height profile ``z(s)`` (m, positive up) sampled on a uniform grid of
the travel distance ``s`` (m). The MuJoCo model turns the samples into a
heightfield whose triangles interpolate linearly between columns, so this module
interpolates piecewise linearly too: :meth:`RoadProfile.height` is ``np.interp``
on the grid and :meth:`RoadProfile.slope` is the slope of the linear segment.

Tracks
------
A road has a **left** and a **right** track (the wheel paths; ISO 8855 axes,
y to the left). A one-track profile (``z`` only) has both tracks equal; a
two-track profile also holds ``z_right`` and :attr:`RoadProfile.is_two_track`
is True. ``RoadProfile.z`` is always the left track, so one-track code keeps
working. The quarter car and the pitch-plane half car drive on the left track;
the roll car and the full car use both (:func:`corner_track` maps a corner name
to its track; :func:`track_heights` and :func:`track_slopes` sample every
corner at once). Every constructor builds a one-track road except
:func:`speed_bump` / :func:`pothole` with ``side="left"`` or ``"right"`` (the
event under one track, the other flat) and :func:`iso8608` with a
``track_width`` (two correlated random tracks, :func:`iso8608_coherence`).

Grid and features
-----------------
Every constructor takes the total grid ``length`` (m) and spacing ``ds`` (m); the
number of cells is ``round(length / ds)``, so the last sample sits at
``s0 + round(length / ds) * ds``. At most :data:`MAX_SAMPLES` samples per track
are allocated; a larger request is refused before any array is made. Feature
positions (``start``, ``end``) are distances along the road in m, on the same
axis as the grid (``s0`` is the distance of the first sample, 0 by default). A
feature must lie inside the grid.

A grid coarser than a feature would silently change the road (a 3 m bump at
``ds = 5`` m is flat), so ``ds`` is refused unless it gives at least
:data:`MIN_SAMPLES_PER_FEATURE` (16) samples per bump length, pothole length,
step rise, sine wavelength and shortest chirp wavelength. At 16 samples a raised
cosine's peak is held within 1 % wherever it falls between samples (a sine's
within 2 %), and a half-cosine ramp's steepest slope within 0.2 %. An ISO 8608
road needs :data:`MIN_SAMPLES_PER_ISO_WAVELENGTH` (4) samples per shortest
wavelength ``1 / n_max``; with the default ``n_max`` the road must reach the
standard's upper band edge :data:`ISO8608_N_UPPER` (2.83 cycles/m), so
``ds <= 1 / (4 * 2.83) = 0.088`` m. The grid holds a feature's extreme exactly
only where it falls on a sample; the defaults are chosen so that it does at the
default ``ds``.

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
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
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

#: ISO 8608 reference spatial frequency n0, cycles/m.
ISO8608_N0: float = 0.1
#: Upper edge of ISO 8608's spatial-frequency band, cycles/m (a 35 cm wavelength).
ISO8608_N_UPPER: float = 2.83
#: ISO 8608 displacement PSD level Gd(n0) of each road class, m^3 (the geometric
#: mean of the class bounds; one-sided PSD in m^2 per cycle/m).
ISO8608_GD0: dict[str, float] = {
    cls: 16e-6 * 4**i for i, cls in enumerate("ABCDEFGH")
}

#: Track names accepted by :meth:`RoadProfile.height` and :func:`track_heights`:
#: the two wheel paths and their mean (``"center"``).
TRACKS: tuple[str, ...] = ("left", "right", "center")
#: Sides a one-sided event can sit under (:func:`speed_bump`, :func:`pothole`).
SIDES: tuple[str, ...] = ("both", "left", "right")

# A grid position within this many cells of a sample counts as on the sample.
_GRID_TOL: float = 1e-9
_TRACK_WEIGHTS: dict[str, tuple[float, float]] = {
    "left": (1.0, 0.0), "right": (0.0, 1.0), "center": (0.5, 0.5),
}


# --------------------------------------------------------------------------- checks


def _number(name: str, value: Any, unit: str, *, low: float | None = None,
            low_inclusive: bool = True, allow_none: bool = False) -> float | None:
    """Return ``value`` as a finite float or raise a one-line ParameterError.

    Python and numpy real scalars are accepted, booleans refused.
    """
    if value is None and allow_none:
        return None
    if not _checks.is_number(value) or not math.isfinite(float(value)):
        raise ParameterError(f"{name} must be a finite number in {unit}, got "
                             f"{_checks.show(value)}")
    v = float(value)
    if low is not None:
        if low_inclusive and v < low:
            raise ParameterError(f"{name} must be >= {low:g} {unit}, got {_checks.show(value)}")
        if not low_inclusive and v <= low:
            raise ParameterError(f"{name} must be > {low:g} {unit}, got {_checks.show(value)}")
    return v


def _choice(name: str, value: Any, options: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in options:
        raise ParameterError(f"{name} must be one of {', '.join(options)}, got "
                             f"{_checks.show(value)}")
    return value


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


def _heights(name: str, value: Any) -> np.ndarray:
    """A read-only float64 copy of a 1-D array of >= 2 finite heights, or raise."""
    try:
        z = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError(
            f"{name} must be a 1-D array of heights in m, got {type(value).__name__}"
        ) from None
    if z.ndim != 1 or z.size < 2:
        raise ParameterError(
            f"{name} must be a 1-D array of at least 2 heights in m, got shape {z.shape}"
        )
    if not np.all(np.isfinite(z)):
        bad = int(np.flatnonzero(~np.isfinite(z))[0])
        raise ParameterError(f"{name} must be finite, got {float(z[bad])!r} at index {bad}")
    z.setflags(write=False)
    return z


def _track(track: Any) -> str:
    return _choice("track", track, TRACKS)


# --------------------------------------------------------------------------- profile


@dataclass(frozen=True, eq=False)
class RoadProfile:
    """A road height profile on a uniform grid of travel distance, one or two tracks.

    Parameters
    ----------
    name : str
        Short name used in results and reports (``"bump"``, ``"iso8608-C"``, ...).
    z : array_like, shape (M,)
        Heights in m of the left track (and of the right one unless ``z_right``
        is given) at ``s_i = s0 + i * ds``, ``M >= 2``, all finite. Stored as a
        read-only float64 copy.
    ds : float
        Grid spacing in m, > 0.
    s0 : float, optional
        Travel distance of the first sample in m (default 0).
    info : dict, optional
        JSON-serialisable description: ``"kind"`` plus every constructor option,
        so that ``make(**info)`` rebuilds the profile.
    z_right : array_like, shape (M,), optional
        Heights in m of the right track on the same grid. None (default) makes a
        one-track road (right = left). After construction ``z_right`` is always
        an array (the same object as ``z`` for a one-track road).

    Notes
    -----
    Two profiles compare equal when name, grid, heights of both tracks and info
    are equal. Profiles are immutable and therefore not hashable (they hold an
    array). :meth:`two_track` builds a profile from ``z_left`` and ``z_right``.
    """

    name: str
    z: np.ndarray
    ds: float
    s0: float = 0.0
    info: dict = field(default_factory=dict)
    z_right: np.ndarray | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ParameterError(f"name must be a non-empty str, got {_checks.show(self.name)}")
        z = _heights("z", self.z)
        if self.z_right is None:
            zr, two = z, False
        else:
            zr, two = _heights("z_right", self.z_right), True
            if zr.shape != z.shape:
                raise ParameterError(f"z_right must have the shape of z {z.shape}, got "
                                     f"{zr.shape}")
        ds = _number("ds", self.ds, "m", low=0.0, low_inclusive=False)
        s0 = _number("s0", self.s0, "m")
        if not isinstance(self.info, dict):
            raise ParameterError(f"info must be a dict, got {type(self.info).__name__}")
        object.__setattr__(self, "z", z)
        object.__setattr__(self, "z_right", zr)
        object.__setattr__(self, "ds", ds)
        object.__setattr__(self, "s0", s0)
        object.__setattr__(self, "_two", two)
        slopes = []
        for track in (z, zr) if two else (z,):
            sl = np.append(np.diff(track) / ds, 0.0)
            sl.setflags(write=False)
            slopes.append(sl)
        object.__setattr__(self, "_slopes", slopes[0])
        object.__setattr__(self, "_slopes_right", slopes[-1])

    @classmethod
    def two_track(cls, name: str, z_left: Any, z_right: Any, ds: float, s0: float = 0.0,
                  info: dict | None = None) -> RoadProfile:
        """A two-track profile from the heights of each track.

        Parameters
        ----------
        name : str
            Short name used in results and reports.
        z_left, z_right : array_like, shape (M,)
            Heights of the left and right track in m on the same grid.
        ds : float
            Grid spacing in m, > 0.
        s0 : float, optional
            Travel distance of the first sample in m (default 0).
        info : dict, optional
            JSON-serialisable description (see the class).

        Returns
        -------
        RoadProfile
            With ``is_two_track`` True.
        """
        return cls(name=name, z=z_left, ds=ds, s0=s0, info={} if info is None else info,
                   z_right=z_right)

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

    @property
    def z_left(self) -> np.ndarray:
        """numpy.ndarray, shape (M,): heights of the left track, m (the same as ``z``)."""
        return self.z

    @property
    def is_two_track(self) -> bool:
        """bool: True if the right track was given apart from the left one."""
        return self._two

    def track_z(self, track: str = "left") -> np.ndarray:
        """Heights of one track at the grid samples.

        Parameters
        ----------
        track : str, optional
            ``"left"`` (default), ``"right"`` or ``"center"`` (their mean).

        Returns
        -------
        numpy.ndarray, shape (M,)
            Heights in m (read-only for ``"left"`` and ``"right"``).
        """
        track = _track(track)
        if track == "left" or not self._two:
            return self.z
        if track == "right":
            return self.z_right
        return 0.5 * (self.z + self.z_right)

    # ---------------------------------------------------------------- queries

    def height(self, s: Any, track: str = "left") -> np.ndarray:
        """Road height at travel distance ``s``, piecewise linear between samples.

        Parameters
        ----------
        s : array_like
            Travel distance in m, any shape.
        track : str, optional
            ``"left"`` (default), ``"right"`` or ``"center"`` (mean of the two).

        Returns
        -------
        numpy.ndarray
            Height in m, same shape as ``s``. Outside the grid the first or last
            sample's height is held.
        """
        track = _track(track)
        s = np.asarray(s, dtype=np.float64)
        if track == "left" or not self._two:
            return np.interp(s, self.s, self.z)
        if track == "right":
            return np.interp(s, self.s, self.z_right)
        return 0.5 * (np.interp(s, self.s, self.z) + np.interp(s, self.s, self.z_right))

    def _cell(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        cell = np.floor((s - self.s0) / self.ds + _GRID_TOL)
        inside = (cell >= 0) & (cell < self.z.size - 1)
        return np.where(inside, cell, self.z.size - 1).astype(np.intp), inside

    def slope(self, s: Any, track: str = "left") -> np.ndarray:
        """Road slope dz/ds at travel distance ``s``.

        Parameters
        ----------
        s : array_like
            Travel distance in m, any shape.
        track : str, optional
            ``"left"`` (default), ``"right"`` or ``"center"`` (mean of the two).

        Returns
        -------
        numpy.ndarray
            Slope (m/m, dimensionless) of the linear segment containing ``s``,
            same shape as ``s``. Right-continuous: on a sample ``s_i`` it is the
            slope of the segment ``[s_i, s_{i+1}]``. Zero for ``s < s0`` and
            ``s >= s_end``, where :meth:`height` holds the edge value.
        """
        track = _track(track)
        idx, inside = self._cell(np.asarray(s, dtype=np.float64))
        if track == "left" or not self._two:
            table = self._slopes
        elif track == "right":
            table = self._slopes_right
        else:
            table = 0.5 * (self._slopes + self._slopes_right)
        return np.where(inside, table[idx], 0.0)

    def under_wheels(self, t: Any, speed: float, s_cg0: float, l_front: float,
                     l_rear: float, track: str = "left") -> tuple[np.ndarray, np.ndarray]:
        """Road height and road vertical velocity under both wheels of one track.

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
        track : str, optional
            Track both wheels run on (default ``"left"``, the pitch car's).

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
        track = _track(track)
        s_cg = s_cg0 + speed * t
        s_w = np.column_stack((s_cg + l_front, s_cg - l_rear))
        return self.height(s_w, track), speed * self.slope(s_w, track)

    # ---------------------------------------------------------------- dunder

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, RoadProfile):
            return NotImplemented
        return (self.name == other.name and self.ds == other.ds and self.s0 == other.s0
                and self.info == other.info and self._two == other._two
                and np.array_equal(self.z, other.z)
                and np.array_equal(self.z_right, other.z_right))

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        tracks = ", tracks=2" if self._two else ""
        return (f"RoadProfile(name={self.name!r}, samples={self.z.size}, ds={self.ds:g}, "
                f"s0={self.s0:g}, s_end={self.s_end:g}{tracks})")


# --------------------------------------------------------------------------- corners


def corner_track(corner: str) -> str:
    """The track a vehicle corner runs on.

    Parameters
    ----------
    corner : str
        A corner name of :attr:`halfcar_mj.vehicles.Layout.corners`: ``""``
        (quarter car), ``"front"``/``"rear"`` (pitch car), ``"left"``/``"right"``
        (roll car), ``"front_left"``, ... (full car).

    Returns
    -------
    str
        ``"right"`` for a corner whose name ends in ``right``, else ``"left"``:
        the one-track vehicles (quarter, pitch) drive on the left track.
    """
    if not isinstance(corner, str):
        raise ParameterError(f"corner must be a str, got {_checks.show(corner)}")
    return "right" if corner.endswith("right") else "left"


def corner_tracks(corners: Sequence[str]) -> tuple[str, ...]:
    """:func:`corner_track` of every corner name, in order.

    Parameters
    ----------
    corners : sequence of str
        Corner names (see :func:`corner_track`).

    Returns
    -------
    tuple of str
        One track name per corner.
    """
    return tuple(corner_track(c) for c in corners)


def _track_weights(tracks: Any, n: int) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(tracks, str):
        tracks = [tracks] * n
    tracks = list(tracks)
    if len(tracks) != n:
        raise ParameterError(f"tracks must name one track per column of s ({n}), got "
                             f"{len(tracks)}: {_checks.show(tracks)}")
    w = np.array([_TRACK_WEIGHTS[_track(t)] for t in tracks], dtype=np.float64)
    return w[:, 0], w[:, 1]


def _track_sample(profile: RoadProfile, s: Any, tracks: Any, what: str) -> np.ndarray:
    if not isinstance(profile, RoadProfile):
        raise ParameterError(f"profile must be a RoadProfile, got {type(profile).__name__}")
    s = np.asarray(s, dtype=np.float64)
    if s.ndim == 0:
        raise ParameterError("s must have one column per corner, got a scalar")
    sample = profile.height if what == "height" else profile.slope
    left = sample(s, "left")
    if not profile.is_two_track:
        _track_weights(tracks, s.shape[-1])  # still check the names
        return left
    wl, wr = _track_weights(tracks, s.shape[-1])
    return wl * left + wr * sample(s, "right")


def track_heights(profile: RoadProfile, s: Any, tracks: Any) -> np.ndarray:
    """Road height under every corner at once.

    Parameters
    ----------
    profile : RoadProfile
        The road.
    s : array_like, shape (..., n_c)
        Travel distance of each corner in m (one column per corner, e.g. one row
        per physics step).
    tracks : str or sequence of str
        The track of each column (``"left"``, ``"right"``, ``"center"``), or one
        name for all; :func:`corner_tracks` gives them for a vehicle layout.

    Returns
    -------
    numpy.ndarray, shape (..., n_c)
        Height in m; column ``j`` equals ``profile.height(s[..., j], tracks[j])``.
    """
    return _track_sample(profile, s, tracks, "height")


def track_slopes(profile: RoadProfile, s: Any, tracks: Any) -> np.ndarray:
    """Road slope dz/ds under every corner at once (see :func:`track_heights`).

    Parameters
    ----------
    profile : RoadProfile
        The road.
    s : array_like, shape (..., n_c)
        Travel distance of each corner in m.
    tracks : str or sequence of str
        The track of each column, or one name for all.

    Returns
    -------
    numpy.ndarray, shape (..., n_c)
        Slope (m/m); the road velocity under a corner driven at ``speed`` is
        ``speed * slope`` (m/s).
    """
    return _track_sample(profile, s, tracks, "slope")


# --------------------------------------------------------------------------- helpers


def _grid(length: Any, ds: Any, s0: Any) -> tuple[np.ndarray, float, float, float]:
    """Validate the grid options and return (s, length, ds, s0).

    The sample count is checked against :data:`MAX_SAMPLES` before anything is
    allocated.
    """
    length = _number("length", length, "m", low=0.0, low_inclusive=False)
    ds = _number("ds", ds, "m", low=0.0, low_inclusive=False)
    s0 = _number("s0", s0, "m")
    cells = length / ds
    if cells + 1 > MAX_SAMPLES:
        raise ParameterError(
            f"length / ds must give at most {MAX_SAMPLES} samples per track, got "
            f"{cells + 1:.4g} (length {length:g} m, ds {ds:g} m)"
        )
    cells = round(cells)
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


def _raised_cosine(x: np.ndarray) -> np.ndarray:
    """0.5 * (1 - cos(2 pi x)) on 0 <= x <= 1, zero elsewhere."""
    inside = (x > 0.0) & (x < 1.0)
    return np.where(inside, 0.5 * (1.0 - np.cos(2.0 * np.pi * np.clip(x, 0.0, 1.0))), 0.0)


def _smooth_ramp(x: np.ndarray) -> np.ndarray:
    """0 for x <= 0, 0.5 * (1 - cos(pi x)) on 0 < x < 1, 1 for x >= 1."""
    xc = np.clip(x, 0.0, 1.0)
    return 0.5 * (1.0 - np.cos(np.pi * xc))


def _profile(name: str, z: np.ndarray, ds: float, s0: float, info: dict,
             z_right: np.ndarray | None = None) -> RoadProfile:
    return RoadProfile(name=name, z=z, ds=ds, s0=s0, info=info, z_right=z_right)


def _sided(name: str, event: np.ndarray, side: str, ds: float, s0: float,
           info: dict) -> RoadProfile:
    """A profile with ``event`` under both tracks, or under one and the other flat."""
    if side == "both":
        return _profile(name, event, ds, s0, info)
    flat_track = np.zeros_like(event)
    left, right = (event, flat_track) if side == "left" else (flat_track, event)
    return _profile(name, left, ds, s0, info, z_right=right)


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
               ds: float = DEFAULT_DS, *, s0: float = 0.0, side: str = "both") -> RoadProfile:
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
        Grid length (default 100) and spacing (default 0.02), m; ``ds`` at most
        ``bump_length / 16`` (:data:`MIN_SAMPLES_PER_FEATURE`).
    s0 : float, optional
        Travel distance of the first sample in m (default 0).
    side : str, optional
        ``"both"`` (default, a one-track road), ``"left"`` or ``"right"``: the
        bump under that track only, the other track flat (the input that
        excites roll).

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
    side = _choice("side", side, SIDES)
    _resolves("the bump length", bl, ds)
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
            "shape": shape, "length": length, "ds": ds, "s0": s0, "side": side}
    return _sided("bump", z, side, ds, s0, info)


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
        Length of the rise in m, > 0 and at least 16 cells
        (:data:`MIN_SAMPLES_PER_FEATURE`). ``None`` (default) rises over one grid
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
    if rise is not None:
        _resolves("the step rise", rise, ds)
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
        Wavelength in m, > 0 and at least 16 cells (default 5: 2 Hz at 10 m/s).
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
    _resolves("the sine wavelength", lam, ds)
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
        > 0, at least 16 cells each (:data:`MIN_SAMPLES_PER_FEATURE`); at 10 m/s
        the default sweeps 1 to 20 Hz.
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
    lam_a = _number("wavelength_start", wavelength_start, "m", low=0.0, low_inclusive=False)
    lam_b = _number("wavelength_end", wavelength_end, "m", low=0.0, low_inclusive=False)
    _resolves("the shortest chirp wavelength", min(lam_a, lam_b), ds)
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
            s0: float = 0.0, side: str = "both") -> RoadProfile:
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
        Grid length (default 100) and spacing (default 0.02), m; ``ds`` at most
        ``pothole_length / 16`` (:data:`MIN_SAMPLES_PER_FEATURE`).
    s0 : float, optional
        Travel distance of the first sample in m (default 0).
    side : str, optional
        ``"both"`` (default, a one-track road), ``"left"`` or ``"right"``: the
        pothole under that track only, the other track flat.

    Returns
    -------
    RoadProfile
        Named ``"pothole"``.
    """
    s, length, ds, s0 = _grid(length, ds, s0)
    d = _number("depth", depth, "m", low=0.0)
    pl = _number("pothole_length", pothole_length, "m", low=0.0, low_inclusive=False)
    start = _number("start", start, "m")
    side = _choice("side", side, SIDES)
    _resolves("the pothole length", pl, ds)
    _inside("the pothole", start, start + pl, s)
    z = -d * _raised_cosine((s - start) / pl)
    info = {"kind": "pothole", "depth": d, "pothole_length": pl, "start": start,
            "length": length, "ds": ds, "s0": s0, "side": side}
    return _sided("pothole", z, side, ds, s0, info)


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


def iso8608_coherence(n: Any, track_width: float) -> np.ndarray:
    """Left/right coherence of an isotropic ISO 8608 road, waviness w = 2.

    A road surface whose roughness is homogeneous and isotropic in the plane,
    with the ISO 8608 single-track PSD ``Gd(n) ~ n ** -w``, has between two
    parallel tracks a distance ``B`` apart the real cross-spectrum
    ``Gd(n) rho(n)`` with (Kamash & Robson 1978; Bogsjö 2007, eq. 6; Ammon 1992)

    ``rho(n) = 2 / Gamma(w/2) * (pi n B) ** (w/2) * K_{w/2}(2 pi n B)``,

    ``K_nu`` the modified Bessel function of the second kind. For ISO 8608's
    ``w = 2`` this is the closed form ``rho(n) = x K_1(x)``, ``x = 2 pi n B``:
    1 at long wavelengths (both wheels ride the same swell), 0.63 at
    ``n = 0.1`` cycles/m and 0.14 at 0.3 cycles/m for ``B = 1.5`` m. The
    returned coherence is the magnitude-squared one, ``gamma2 = rho ** 2``,
    which is what ``scipy.signal.coherence`` estimates.

    References: K. M. A. Kamash, J. D. Robson, "The application of isotropy in
    road surface modelling", J. Sound Vib. 57(1):89-100, 1978. D. Bogsjö,
    "Coherence of road roughness in left and right wheel-path", Vehicle System
    Dynamics 46(S1):599-609, 2008. D. Ammon, "Problems in road surface
    modelling", Vehicle System Dynamics 20(sup1):28-41, 1992.

    Parameters
    ----------
    n : array_like
        Spatial frequency in cycles/m, >= 0.
    track_width : float
        Distance between the two tracks (wheel paths) in m, > 0.

    Returns
    -------
    numpy.ndarray
        Magnitude-squared coherence ``gamma2(n)`` in [0, 1] (dimensionless),
        same shape as ``n``.
    """
    from scipy.special import k1

    b = _number("track_width", track_width, "m", low=0.0, low_inclusive=False)
    n = np.asarray(n, dtype=np.float64)
    x = 2.0 * np.pi * np.abs(n) * b
    with np.errstate(divide="ignore", invalid="ignore"):
        rho = np.where(x > 0.0, x * k1(np.where(x > 0.0, x, 1.0)), 1.0)
    return rho**2


def _road_class(road_class: Any) -> str:
    if not isinstance(road_class, str) or road_class.upper() not in ISO8608_GD0:
        raise ParameterError(f"road_class must be one of A..H, got {road_class!r}")
    return road_class.upper()


def iso8608(road_class: str, seed: int | np.random.Generator,
            length: float = DEFAULT_LENGTH, ds: float = DEFAULT_DS, n_min: float = 0.011,
            n_max: float | None = None, start: float = 0.0, fade_in: float = 5.0, *,
            s0: float = 0.0, track_width: float | None = None) -> RoadProfile:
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

    With ``track_width`` the road has two tracks: the left one is the road
    above (the same heights as without ``track_width``, for the same seed and
    grid) and the right one mixes it, per frequency line, with an independent
    random-phase road of the same spectrum drawn next from the seed:
    ``Z_R(n_k) = rho_k Z_L(n_k) + sqrt(1 - rho_k ** 2) Z_I(n_k)`` with
    ``rho_k = sqrt(iso8608_coherence(n_k, track_width))``. The right track's
    expected PSD is again ``Gd(n)`` and the left/right coherence is the
    isotropic-surface model of :func:`iso8608_coherence`.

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
        Grid length (default 100) and spacing (default 0.02), m. With the
        default ``n_max``, ``ds <= 1 / (4 * 2.83)`` m = 0.088 m so that the road
        reaches ISO 8608's upper band edge.
    n_min : float, optional
        Lowest spatial frequency in cycles/m, > 0 (default 0.011, the lower end
        of ISO 8608's band, a 91 m wavelength).
    n_max : float or None, optional
        Highest spatial frequency in cycles/m, at most ``1 / (4 ds)`` (half the
        grid's Nyquist frequency), so the shortest wavelength spans at least 4
        cells (:data:`MIN_SAMPLES_PER_ISO_WAVELENGTH`) of the linearly
        interpolated grid. ``None`` (default) uses ``1 / (4 ds)`` (12.5
        cycles/m at ds = 0.02 m). This is above ISO 8608's 2.83 cycles/m; pass
        ``n_max=2.83`` for the standard's band (the road velocity
        ``speed * slope`` grows with n_max).
    start : float, optional
        Travel distance where the random road begins in m (default 0).
    fade_in : float, optional
        Fade-in length in m, >= 0 (default 5; 0 disables it).
    s0 : float, optional
        Travel distance of the first sample in m (default 0).
    track_width : float or None, optional
        Distance between the left and right tracks in m, > 0, for a two-track
        road with the coherence of :func:`iso8608_coherence`. ``None`` (default)
        gives a one-track road (both tracks equal).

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
    lo = _number("n_min", n_min, "cycles/m", low=0.0, low_inclusive=False)
    hi = _number("n_max", n_max, "cycles/m", low=0.0, low_inclusive=False, allow_none=True)
    width = _number("track_width", track_width, "m", low=0.0, low_inclusive=False,
                    allow_none=True)
    if hi is None:
        hi_used = 1.0 / (MIN_SAMPLES_PER_ISO_WAVELENGTH * ds)
        _resolves(f"the shortest ISO 8608 wavelength 1 / {ISO8608_N_UPPER:g} cycles/m",
                  1.0 / ISO8608_N_UPPER, ds, MIN_SAMPLES_PER_ISO_WAVELENGTH,
                  hint=", or set n_max below 2.83 cycles/m")
    else:
        _resolves("the shortest wavelength 1 / n_max", 1.0 / hi, ds,
                  MIN_SAMPLES_PER_ISO_WAVELENGTH)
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
    tracks = [np.fft.irfft(spec, n=m)]
    if width is not None:
        rho = np.sqrt(iso8608_coherence(n_k[use], width))
        own = rng.uniform(0.0, 2.0 * np.pi, size=phase.size)
        spec[use] = rho * spec[use] + np.sqrt(1.0 - rho**2) * 0.5 * m * amp * np.exp(1j * own)
        tracks.append(np.fft.irfft(spec, n=m))
    del spec
    weight = _smooth_ramp((s - start) / fade) if fade > 0.0 else (s >= start)
    for z in tracks:
        z *= weight
    info = {"kind": "iso8608", "road_class": cls, "seed": seed_info, "length": length,
            "ds": ds, "n_min": lo, "n_max": hi, "start": start, "fade_in": fade, "s0": s0,
            "track_width": width}
    return _profile(f"iso8608-{cls}", tracks[0], ds, s0, info,
                    z_right=tracks[1] if width is not None else None)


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
    if not isinstance(kind, str) or kind not in _BUILDERS:
        raise ParameterError(f"kind must be one of {', '.join(ROAD_KINDS)}, got "
                             f"{_checks.show(kind)}")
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
