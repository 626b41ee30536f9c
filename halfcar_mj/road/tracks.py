"""Which track each vehicle corner runs on, and the road under every corner at once.

The quarter car and the pitch-plane half car drive on the left track; the roll
car and the full car use both. :func:`corner_track` maps a corner name to its
track; :func:`track_heights` and :func:`track_slopes` sample every corner at once.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from halfcar_mj import _checks
from halfcar_mj.errors import ParameterError
from halfcar_mj.road.profile import TRACK_WEIGHTS, RoadProfile, track_name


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
    w = np.array([TRACK_WEIGHTS[track_name(t)] for t in tracks], dtype=np.float64)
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

