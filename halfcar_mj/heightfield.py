"""The road under a vehicle as MuJoCo holds it: the ``road`` heightfield and its sampler.

:func:`heightfield` lays a road's tracks (one, or left and right) into the
heightfield of a vehicle's scene, columns along x at the road's ``ds``;
:func:`set_heightfield` writes it into a spec and :func:`write_heightfield` into
a compiled model without recompiling. :class:`RoadSampler` reads the heights back
from the compiled model (the one source of truth), interpolated as MuJoCo's
triangles are. :mod:`halfcar_mj.model` re-exports every name.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from halfcar_mj.errors import ParameterError
from halfcar_mj.vehicles import Layout

__all__ = ["ROAD_HALF_WIDTH", "TWO_TRACK_ROWS", "Heightfield", "RoadSampler", "heightfield",
           "road_tracks", "set_heightfield", "write_heightfield"]

#: Half width of the road heightfield (m); widened for wide tracks.
ROAD_HALF_WIDTH = 1.5
#: Rows of a two-track heightfield: rows with y > 0 hold the left track, y < 0 the right.
TWO_TRACK_ROWS = 8


def road_tracks(road) -> tuple[np.ndarray, np.ndarray, float, float]:
    """(z_left, z_right, s0, s_end) of a road profile; a flat 400 m road when None."""
    if road is None:
        z = np.zeros(401)
        return z, z, -200.0, 200.0
    left = np.asarray(getattr(road, "z_left", road.z), dtype=float)
    right = np.asarray(getattr(road, "z_right", road.z), dtype=float)
    s0 = float(road.s0)
    if left.shape != right.shape:
        raise ParameterError(f"road tracks must have the same length, got {left.shape} and "
                             f"{right.shape}")
    return left, right, s0, s0 + float(road.ds) * (len(left) - 1)


@dataclass(frozen=True)
class Heightfield:
    """The road's heightfield as MuJoCo stores it (see :func:`heightfield`).

    Attributes
    ----------
    nrow, ncol : int
        Rows (across the road) and columns (along x).
    size : tuple of float
        MuJoCo's hfield ``size``: (half length, half width, elevation, base), m.
    data : numpy.ndarray, shape (nrow * ncol,)
        Heights normalised to [0, 1] (MuJoCo stores them as float32).
    pos : tuple of float
        Position of the ``road`` geom, m.
    """

    nrow: int
    ncol: int
    size: tuple[float, float, float, float]
    data: np.ndarray
    pos: tuple[float, float, float]


def heightfield(lay: Layout, road) -> Heightfield:
    """The heightfield that carries a road's tracks for a vehicle (columns along x).

    Parameters
    ----------
    lay : Layout
        The vehicle (its track decides one or two tracks, and the road's width).
    road : RoadProfile or None
        The road; a flat 400 m road when None.

    Returns
    -------
    Heightfield

    Raises
    ------
    ParameterError
        If the road has fewer than 2 finite heights or the track is too narrow
        for a two-track road.
    """
    left, right, s0, s_end = road_tracks(road)
    if len(left) < 2 or not (np.all(np.isfinite(left)) and np.all(np.isfinite(right))):
        raise ParameterError(f"road.z must hold >= 2 finite heights, got {len(left)} values")
    two_track = any(c.track == "right" for c in lay.corners) and not np.array_equal(left, right)
    if two_track:
        half = max(ROAD_HALF_WIDTH, float(np.abs(lay.corner_y).max()) + 0.5)
        inner = half / (TWO_TRACK_ROWS - 1)  # |y| of the rows next to the centre line
        narrow = float(np.abs(lay.corner_y).min())
        if narrow <= inner:
            raise ParameterError(
                f"track width {2 * narrow:g} m is too narrow for the two-track road: each "
                f"wheel must sit beyond |y| = {inner:g} m"
            )
        nrow = TWO_TRACK_ROWS
        rows = [right] * (nrow // 2) + [left] * (nrow // 2)
    else:
        half, nrow, rows = ROAD_HALF_WIDTH, 3, [left] * 3
    z = np.concatenate(rows)
    zmin = float(z.min())
    elev = max(float(z.max()) - zmin, 1e-6)
    return Heightfield(nrow, len(left), ((s_end - s0) / 2.0, half, elev, 0.2),
                       (z - zmin) / elev, ((s0 + s_end) / 2.0, 0.0, zmin))


def set_heightfield(spec: mujoco.MjSpec, lay: Layout, road) -> None:
    """Write the road's tracks into the heightfield ``road`` of a spec.

    Parameters
    ----------
    spec : mujoco.MjSpec
        A vehicle's scene (:func:`halfcar_mj.model.build_spec`), edited in place.
    lay : Layout
        The vehicle (one or two tracks, the road's width).
    road : RoadProfile or None
        The road; a flat 400 m road when None.
    """
    h = heightfield(lay, road)
    hfield = spec.hfield("road")
    hfield.nrow, hfield.ncol = h.nrow, h.ncol
    hfield.size = list(h.size)
    hfield.userdata = h.data.tolist()
    spec.geom("road").pos = list(h.pos)


def write_heightfield(model: mujoco.MjModel, h: Heightfield) -> None:
    """Write a heightfield of the same shape into a compiled model (no recompile).

    Parameters
    ----------
    model : mujoco.MjModel
        A model from :func:`build_spec` whose ``road`` hfield has ``h``'s rows and columns.
    h : Heightfield

    Raises
    ------
    ParameterError
        If the model's heightfield has another shape.
    """
    hid = model.hfield("road").id
    nrow, ncol = int(model.hfield_nrow[hid]), int(model.hfield_ncol[hid])
    if (nrow, ncol) != (h.nrow, h.ncol):
        raise ParameterError(f"heightfield must have {nrow} x {ncol} points, got "
                             f"{h.nrow} x {h.ncol}")
    adr = int(model.hfield_adr[hid])
    model.hfield_data[adr : adr + nrow * ncol] = h.data  # float32, as the compiler stores it
    model.hfield_size[hid] = h.size
    model.geom_pos[model.geom("road").id] = h.pos

class RoadSampler:
    """Road height under a point, read from the compiled model's heightfield.

    The heightfield (float32 data in ``model.hfield_data``) is the one source of
    truth: MuJoCo's triangles interpolate linearly between columns, and so does
    this sampler, so it agrees with :func:`mujoco.mj_ray` onto the road. The
    left track is the last row (y > 0), the right track the first; on a
    one-track road every row is the same.
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        hid = model.hfield("road").id
        gid = model.geom("road").id
        nrow, ncol = int(model.hfield_nrow[hid]), int(model.hfield_ncol[hid])
        adr = int(model.hfield_adr[hid])
        data = np.asarray(model.hfield_data[adr : adr + nrow * ncol], dtype=float)
        rx, ry, elev, _ = model.hfield_size[hid]
        cx, _, cz = model.geom_pos[gid]
        rows = data.reshape(nrow, ncol)
        self.s = cx - rx + 2.0 * rx * np.arange(ncol) / (ncol - 1)
        self.tracks = {"left": cz + elev * rows[-1], "right": cz + elev * rows[0]}
        #: |y| beyond which a track's height does not depend on y (m).
        self.track_inner_y = float(ry) / (nrow - 1) if nrow % 2 == 0 else 0.0
        self.half_width = float(ry)
        self.slopes = {k: np.diff(z) / np.diff(self.s) for k, z in self.tracks.items()}

    @property
    def z(self) -> np.ndarray:
        """Heights of the left track at :attr:`s` (m)."""
        return self.tracks["left"]

    def height(self, s, track: str = "left") -> np.ndarray:
        """Road height (m) at distance s (m) on a track; the edge value outside the field."""
        return np.interp(s, self.s, self.tracks[track])

    def slope(self, s, track: str = "left") -> np.ndarray:
        """dz/ds of the segment containing s (right-continuous), 0 outside.

        A distance within 1e-9 cells below a column counts as on it (as in
        :meth:`halfcar_mj.road.RoadProfile.slope`): a wheel that reaches a column
        at ``s_start + speed * k * dt`` with a rounding error below it gets the
        segment it is entering, not the one it has left.
        """
        s = np.asarray(s, dtype=float)
        slopes = self.slopes[track]
        tol = 1e-9 * (self.s[-1] - self.s[0]) / (len(self.s) - 1)
        i = np.searchsorted(self.s, s + tol, side="right") - 1
        inside = (i >= 0) & (i < len(slopes))
        return np.where(inside, slopes[np.clip(i, 0, len(slopes) - 1)], 0.0)

    def under(self, s, tracks) -> tuple[np.ndarray, np.ndarray]:
        """Heights (m) and slopes (1) at distances s (..., n_c) on each corner's track."""
        s = np.asarray(s, dtype=float)
        z = np.empty_like(s)
        dz = np.empty_like(s)
        for j, track in enumerate(tracks):
            z[..., j] = self.height(s[..., j], track)
            dz[..., j] = self.slope(s[..., j], track)
        return z, dz
