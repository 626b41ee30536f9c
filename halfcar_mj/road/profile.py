"""The road profile: heights of a left and a right track on a uniform grid.

A road is a height profile ``z(s)`` (m, positive up) sampled on a uniform grid of
the travel distance ``s`` (m). The MuJoCo model turns the samples into a
heightfield whose triangles interpolate linearly between columns, so
:meth:`RoadProfile.height` is ``np.interp`` on the grid and
:meth:`RoadProfile.slope` is the slope of the linear segment.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from halfcar_mj import _checks
from halfcar_mj.errors import ParameterError

#: Track names accepted by :meth:`RoadProfile.height` and :func:`track_heights`:
#: the two wheel paths and their mean (``"center"``).
TRACKS: tuple[str, ...] = ("left", "right", "center")
# A grid position within this many cells of a sample counts as on the sample.
_GRID_TOL: float = 1e-9
TRACK_WEIGHTS: dict[str, tuple[float, float]] = {
    "left": (1.0, 0.0), "right": (0.0, 1.0), "center": (0.5, 0.5),
}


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


def track_name(track: Any) -> str:
    """``track`` checked against :data:`TRACKS`.

    Parameters
    ----------
    track : str
        ``"left"``, ``"right"`` or ``"center"``.
    """
    return _checks.choice("track", track, TRACKS)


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
    # Set in __post_init__: the right track as an array, whether it was given, and the
    # slope of every grid segment of each track (m/m; 0 after the last sample).
    _zr: np.ndarray = field(init=False, repr=False)
    _two: bool = field(init=False, repr=False)
    _slopes: np.ndarray = field(init=False, repr=False)
    _slopes_right: np.ndarray = field(init=False, repr=False)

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
        ds = _checks.number("ds", self.ds, "m", low=0.0, strict=True)
        s0 = _checks.number("s0", self.s0, "m")
        if not isinstance(self.info, dict):
            raise ParameterError(f"info must be a dict, got {type(self.info).__name__}")
        object.__setattr__(self, "z", z)
        object.__setattr__(self, "z_right", zr)
        object.__setattr__(self, "_zr", zr)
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

    def _mix(self, track: Any, sample: Callable[[np.ndarray], np.ndarray],
             left: np.ndarray, right: np.ndarray) -> np.ndarray:
        """``sample`` of the left or right table, or their mean for ``"center"``."""
        w_left, w_right = TRACK_WEIGHTS[track_name(track)] if self._two else (1.0, 0.0)
        if w_right == 0.0:
            return sample(left)
        if w_left == 0.0:
            return sample(right)
        return w_left * sample(left) + w_right * sample(right)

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
        return self._mix(track, lambda z: z, self.z, self._zr)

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
        grid, at = self.s, np.asarray(s, dtype=np.float64)
        return self._mix(track, lambda z: np.interp(at, grid, z), self.z, self._zr)

    def _cell(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        cell = np.floor((s - self.s0) / self.ds + _GRID_TOL)
        inside = (cell >= 0) & (cell < self.z.size - 1)
        return np.where(inside, cell, self.z.size - 1).astype(np.intp), inside

    def slope(self, s: Any, track: str = "left") -> np.ndarray:
        """Road slope dz/ds at travel distance ``s`` (arguments as :meth:`height`).

        Returns
        -------
        numpy.ndarray
            Slope (m/m, dimensionless) of the linear segment containing ``s``,
            same shape as ``s``. Right-continuous: on a sample ``s_i`` it is the
            slope of the segment ``[s_i, s_{i+1}]``. Zero for ``s < s0`` and
            ``s >= s_end``, where :meth:`height` holds the edge value.
        """
        idx, inside = self._cell(np.asarray(s, dtype=np.float64))
        return self._mix(track, lambda table: np.where(inside, table[idx], 0.0),
                         self._slopes, self._slopes_right)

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
        speed = _checks.number("speed", speed, "m/s")
        s_cg0 = _checks.number("s_cg0", s_cg0, "m")
        l_front = _checks.number("l_front", l_front, "m", low=0.0)
        l_rear = _checks.number("l_rear", l_rear, "m", low=0.0)
        track = track_name(track)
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
                and np.array_equal(self._zr, other._zr))

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        tracks = ", tracks=2" if self._two else ""
        return (f"RoadProfile(name={self.name!r}, samples={self.z.size}, ds={self.ds:g}, "
                f"s0={self.s0:g}, s_end={self.s_end:g}{tracks})")

