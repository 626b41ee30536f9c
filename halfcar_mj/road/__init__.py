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
event under one track, the other flat), :func:`iso8608` with a
``track_width`` (two correlated random tracks, :func:`iso8608_coherence`), a
:func:`road_sum` with such a part, and
the road files with two tracks: :func:`read_crg` with a ``track_width`` (the
wheel paths of an OpenCRG surface) and :func:`read_profile` of a table with
``z_left`` and ``z_right`` columns.

Grid and features
-----------------
Every generated road takes the total grid ``length`` (m) and spacing ``ds`` (m); the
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
built from a ``numpy.random.Generator`` rather than an integer seed, and a road
file that has changed since).

Kinds (:data:`ROAD_KINDS`): ``flat``, ``bump`` (:func:`speed_bump`), ``step``,
``sine``, ``chirp``, ``pothole``, ``cleat`` (a short block with straight edges,
:func:`cleat`; its grid needs only :data:`MIN_SAMPLES_PER_CLEAT` cells over it),
``iso8608``, ``sum`` (the heights of several generated roads added on one grid,
:func:`road_sum`), and the measured roads read from
files, ``crg`` (OpenCRG, :func:`read_crg`) and ``profile`` (a CSV or NPZ table
of distance and heights, :func:`read_profile`); see :mod:`halfcar_mj.road.files`.

Modules
-------
:mod:`~halfcar_mj.road.profile` (:class:`RoadProfile`),
:mod:`~halfcar_mj.road.tracks` (the road under each vehicle corner),
:mod:`~halfcar_mj.road._grid` (grid defaults and resolution checks),
:mod:`~halfcar_mj.road.generators` (the deterministic events),
:mod:`~halfcar_mj.road.iso` (ISO 8608 PSD, coherence and synthesis; not named
``iso8608`` so that ``road.iso8608`` stays the function),
:mod:`~halfcar_mj.road.files` (road files) and
:mod:`~halfcar_mj.road.registry` (:func:`make`, :func:`road_options`). Every
public name is available from ``halfcar_mj.road`` itself.
"""

from __future__ import annotations

from halfcar_mj.road._grid import (
    DEFAULT_DS,
    DEFAULT_LENGTH,
    MAX_SAMPLES,
    MIN_SAMPLES_PER_FEATURE,
    MIN_SAMPLES_PER_ISO_WAVELENGTH,
)
from halfcar_mj.road.files import (
    PROFILE_COLUMNS,
    SPACING_TOLERANCE,
    read_crg,
    read_profile,
    write_crg,
    write_profile,
)
from halfcar_mj.road.generators import (
    BUMP_SHAPES,
    CHIRP_SWEEPS,
    CLEAT_DS,
    MIN_SAMPLES_PER_CLEAT,
    SIDES,
    chirp,
    cleat,
    flat,
    pothole,
    sine,
    speed_bump,
    step,
)
from halfcar_mj.road.iso import (
    ISO8608_GD0,
    ISO8608_N0,
    ISO8608_N_UPPER,
    iso8608,
    iso8608_coherence,
    iso8608_psd,
)
from halfcar_mj.road.profile import TRACKS, RoadProfile
from halfcar_mj.road.registry import ROAD_KINDS, SUM_PART_KINDS, make, road_options, road_sum
from halfcar_mj.road.tracks import corner_track, corner_tracks, track_heights, track_slopes

__all__ = [
    "BUMP_SHAPES", "CHIRP_SWEEPS", "CLEAT_DS", "DEFAULT_DS", "DEFAULT_LENGTH",
    "ISO8608_GD0", "ISO8608_N0", "ISO8608_N_UPPER", "MAX_SAMPLES", "MIN_SAMPLES_PER_CLEAT",
    "MIN_SAMPLES_PER_FEATURE", "MIN_SAMPLES_PER_ISO_WAVELENGTH", "PROFILE_COLUMNS",
    "ROAD_KINDS", "SIDES", "SPACING_TOLERANCE", "SUM_PART_KINDS", "TRACKS", "RoadProfile",
    "chirp", "cleat", "corner_track", "corner_tracks", "flat", "iso8608",
    "iso8608_coherence", "iso8608_psd", "make", "pothole", "read_crg", "read_profile",
    "road_options", "road_sum", "sine", "speed_bump", "step", "track_heights",
    "track_slopes", "write_crg", "write_profile",
]
