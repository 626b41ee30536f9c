"""Measured roads read from files: OpenCRG (``kind = "crg"``) and distance/height tables.

Profile tables (``kind = "profile"``, :func:`read_profile`)
------------------------------------------------------------
A CSV or NPZ file of the travel distance ``s`` (m) and one or two height columns
(m, positive up):

* CSV (``.csv``): comma-separated, lines starting with ``#`` are comments, the
  first other line is the header ``s,z`` (one track: both tracks equal) or
  ``s,z_left,z_right`` (two tracks, ISO 8855: left is +y).
* NPZ (``.npz``, :func:`numpy.savez`): 1-D arrays ``s`` and ``z``, or ``s``,
  ``z_left`` and ``z_right``, all of one length.

The distances must be finite and strictly increasing and the heights finite.
A :class:`~halfcar_mj.road.RoadProfile` is a uniform grid, so by default the
distances must be uniformly spaced: every ``s_i`` within
:data:`SPACING_TOLERANCE` (0.1 %) of a cell of the grid
``s_0 + i * (s_last - s_0) / (M - 1)``; the heights are then kept as stored.
Other files are refused, unless ``ds`` is given: the tracks are then resampled
onto ``s_0 + k * ds`` (up to ``s_last``) by linear interpolation, the same
piecewise-linear interpolation as the MuJoCo heightfield, so detail finer than
``ds`` is lost. The grid holds at most :data:`~halfcar_mj.road._grid.MAX_SAMPLES`
samples per track.

OpenCRG (``kind = "crg"``, :func:`read_crg`)
--------------------------------------------
An ASAM OpenCRG file (any of its KRBI, KDBI, LRFI and LDFI formats) read with
`pyopencrg <https://pypi.org/project/pyopencrg/>`_ (Apache-2.0). The file's
modifiers are applied as a driving simulator does (OpenCRG's default modifiers
when the file has none: the reference point at ``u_start, v = 0`` is moved to
``z = 0``), but a wheel path that crosses a NaN (missing) cell of the file is
refused rather than filled by OpenCRG's NaN modifiers. The heights are
OpenCRG's surface heights (grid plus reference-line elevation and banking,
bilinear between samples) along the reference line at
``u = u_start + i * u_inc``, so the road's grid is the file's: ``s0 = u_start``
and ``ds = u_inc``. The car's centre line runs at the lateral position
``offset`` (m, ``v`` is positive to the left); with ``track_width`` the left
track is sampled at ``v = offset + track_width / 2`` and the right one at
``v = offset - track_width / 2`` (the wheel paths, as :func:`iso8608`'s
``track_width`` makes two tracks), without it one track at ``v = offset``.
The road is unrolled along the reference line: the travel distance is ``u``
whatever the line's curvature (the models drive straight), and a grade or
banking in the file is part of the heights.

Every refusal is one :class:`~halfcar_mj.errors.ParameterError` line naming the
file, the column or field, the value and what was expected.
"""

from __future__ import annotations

import os
import warnings
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from halfcar_mj import _checks
from halfcar_mj.errors import ParameterError
from halfcar_mj.road._grid import MAX_SAMPLES, _check_samples
from halfcar_mj.road.iso import iso8608
from halfcar_mj.road.profile import RoadProfile

#: Largest distance of a sample from the uniform grid, as a fraction of a cell,
#: that :func:`read_profile` accepts as uniform spacing without ``ds``.
SPACING_TOLERANCE: float = 1e-3
#: Accepted column sets of a profile file: one track, or left and right tracks.
PROFILE_COLUMNS: tuple[tuple[str, ...], ...] = (("s", "z"), ("s", "z_left", "z_right"))
#: Significant digits of the numbers :func:`write_profile` puts in a CSV file.
CSV_DIGITS: int = 9

_EXPECTED = " or ".join(",".join(c) for c in PROFILE_COLUMNS)

#: Folder of the example road files shipped in the wheel (``scripts/make_road_files``).
EXAMPLE_DIR: Path = Path(__file__).resolve().parent.parent / "data" / "roads"
#: The ISO 8608 road the example files hold: class C, seed 8608, 200 m at 5 cm, two
#: tracks 1.5 m apart (the roll car's and the full car's default track).
EXAMPLE_ROAD: dict[str, Any] = {"road_class": "C", "seed": 8608, "length": 200.0, "ds": 0.05,
                                "track_width": 1.5}
#: The example files in :data:`EXAMPLE_DIR`: a profile table and an OpenCRG file
#: (KDBI, float64) of :data:`EXAMPLE_ROAD`.
EXAMPLE_FILES: dict[str, str] = {"profile": "iso8608-C-8608.csv", "crg": "iso8608-C-8608.crg"}


def example_road() -> RoadProfile:
    """The ISO 8608 road of the example files (:data:`EXAMPLE_ROAD`), built afresh."""
    return iso8608(**EXAMPLE_ROAD)


def _existing(path: Any, suffixes: tuple[str, ...] | None = None) -> Path:
    """``path`` (str or os.PathLike) as a Path to an existing file, or raise."""
    if not isinstance(path, (str, os.PathLike)):
        raise ParameterError(f"path must be a file path (str), got {_checks.show(path)}")
    p = Path(path)
    if suffixes is not None and p.suffix.lower() not in suffixes:
        raise ParameterError(f"path must end in {' or '.join(suffixes)}, got {str(p)!r}")
    if not p.is_file():
        raise ParameterError(f"path must name an existing road file, got {str(p)!r} "
                             f"(looked for {str(p.resolve())!r})")
    return p


# --------------------------------------------------------------------------- profile tables


def _csv_columns(path: Path) -> tuple[tuple[str, ...], np.ndarray]:
    """The header names and the (rows, columns) numbers of a profile CSV file."""
    header, skip = None, 0
    try:
        with path.open(encoding="utf-8") as f:
            for number, line in enumerate(f, 1):
                text = line.strip()
                if text and not text.startswith("#"):
                    header, skip = tuple(name.strip() for name in text.split(",")), number
                    break
    except UnicodeDecodeError as exc:
        raise ParameterError(f"{path}: not a UTF-8 text (CSV) file ({exc.reason} at byte "
                             f"{exc.start}), expected a header {_EXPECTED}") from None
    if header is None:
        raise ParameterError(f"{path}: no header line, expected {_EXPECTED}")
    _check_columns(path, header)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # "empty input file"; checked below
            data = np.loadtxt(path, delimiter=",", comments="#", skiprows=skip, ndmin=2,
                              dtype=np.float64)
    except ValueError as exc:
        text = " ".join(str(exc).split())  # numpy counts data rows from 0 here
        raise ParameterError(f"{path}: {text} (expected {len(header)} numbers per row: "
                             f"{','.join(header)})") from None
    if data.size and data.shape[1] != len(header):
        raise ParameterError(f"{path}: rows have {data.shape[1]} numbers, expected "
                             f"{len(header)} ({','.join(header)})")
    return header, data.reshape(-1, len(header))


def _check_columns(path: Path, names: tuple[str, ...]) -> None:
    if names not in PROFILE_COLUMNS:
        raise ParameterError(f"{path}: columns must be {_EXPECTED} (distance and heights "
                             f"in m), got {','.join(names) or 'none'}")


def _npz_columns(path: Path) -> dict[str, np.ndarray]:
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: np.asarray(data[k]) for k in data.files}
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise ParameterError(f"{path}: not a readable .npz file ({exc})") from None
    order = [c for c in ("s", "z", "z_left", "z_right") if c in arrays]
    _check_columns(path, tuple(order + sorted(set(arrays) - set(order))))
    for name, arr in arrays.items():
        if arr.ndim != 1 or not np.issubdtype(arr.dtype, np.number):
            raise ParameterError(f"{path}: array {name} must be 1-D numbers, got dtype "
                                 f"{arr.dtype} and shape {arr.shape}")
        if arr.shape != arrays["s"].shape:
            raise ParameterError(f"{path}: array {name} must have the length of s "
                                 f"({arrays['s'].size}), got {arr.size}")
    return {k: arrays[k].astype(np.float64) for k in order}


def _check_table(path: Path, columns: dict[str, np.ndarray]) -> None:
    """Refuse too few rows, non-finite values and distances that do not increase."""
    s = columns["s"]
    if s.size < 2:
        raise ParameterError(f"{path}: the road has {s.size} rows, expected at least 2")
    if s.size > MAX_SAMPLES:
        raise ParameterError(f"{path}: the road has {s.size} rows, expected at most "
                             f"{MAX_SAMPLES}")
    for name, values in columns.items():
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            i = int(bad[0])
            where = f"data row {i + 1}" if name == "s" else f"s = {s[i]:g} m (data row {i + 1})"
            raise ParameterError(f"{path}: {name} is {_checks.show(values[i])} at {where}, "
                                 f"expected a finite number in m")
    step = np.diff(s)
    if np.any(step <= 0.0):
        i = int(np.flatnonzero(step <= 0.0)[0]) + 1
        raise ParameterError(f"{path}: s must increase from row to row, got s = {s[i]:g} m "
                             f"at data row {i + 1} after {s[i - 1]:g} m")


def _uniform(path: Path, s: np.ndarray) -> float:
    """The spacing of uniformly spaced distances, or raise naming the worst sample."""
    ds = float(s[-1] - s[0]) / (s.size - 1)
    off = np.abs(s - (s[0] + ds * np.arange(s.size)))
    i = int(np.argmax(off))
    if off[i] > SPACING_TOLERANCE * ds:
        raise ParameterError(
            f"{path}: s must be uniformly spaced (within {SPACING_TOLERANCE:g} of a "
            f"{ds:.6g} m cell), got s = {s[i]:.9g} m at data row {i + 1}, {off[i]:.3g} m off "
            f"the grid; set the option ds to resample it linearly"
        )
    return ds


def read_profile(path: str | os.PathLike[str], ds: float | None = None) -> RoadProfile:
    """A road from a CSV or NPZ table of distance and heights (see the module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        The ``.csv`` or ``.npz`` file (a scenario resolves a relative path
        against the scenario file's folder).
    ds : float or None, optional
        Grid spacing in m, > 0. None (default): the file's own spacing, which
        must be uniform within :data:`SPACING_TOLERANCE` of a cell; a number:
        resample the tracks linearly onto ``s_0 + k * ds``.

    Returns
    -------
    RoadProfile
        Named ``"profile:<file name>"``, two tracks when the file has
        ``z_left`` and ``z_right``; ``s0`` is the file's first distance.

    Raises
    ------
    ParameterError
        For a missing file, a wrong suffix or columns, too few rows, a
        non-finite value, distances that do not increase, or non-uniform
        spacing without ``ds``.
    """
    p = _existing(path, (".csv", ".npz"))
    if p.suffix.lower() == ".csv":
        names, data = _csv_columns(p)
        columns = {name: data[:, j] for j, name in enumerate(names)}
    else:
        columns = _npz_columns(p)
    _check_table(p, columns)
    s = columns.pop("s")
    step = None if ds is None else _checks.number("ds", ds, "m", low=0.0, strict=True)
    if step is None:
        spacing = _uniform(p, s)
        _check_samples(s.size, float(s[-1] - s[0]), spacing)
        tracks = list(columns.values())
    else:
        _check_samples((s[-1] - s[0]) / step + 1, float(s[-1] - s[0]), step)
        grid = s[0] + step * np.arange(int(np.floor((s[-1] - s[0]) / step + 1e-9)) + 1)
        if grid.size < 2:
            raise ParameterError(f"ds must be at most the road length {s[-1] - s[0]:g} m "
                                 f"of {p}, got {step:g}")
        spacing, tracks = step, [np.interp(grid, s, z) for z in columns.values()]
    info = {"kind": "profile", "path": str(path), "ds": step}
    return RoadProfile(name=f"profile:{p.name}", z=tracks[0], ds=spacing, s0=float(s[0]),
                       info=info, z_right=tracks[1] if len(tracks) == 2 else None)


def write_profile(profile: RoadProfile, path: str | os.PathLike[str]) -> Path:
    """Write a profile as a CSV (:data:`CSV_DIGITS` significant digits) or NPZ table.

    Parameters
    ----------
    profile : RoadProfile
        The road; a two-track road is written as ``s,z_left,z_right``.
    path : str or os.PathLike
        The file, ending in ``.csv`` or ``.npz`` (overwritten).

    Returns
    -------
    pathlib.Path
        The file written; :func:`read_profile` reads it back to the same grid
        and heights (NPZ exactly, CSV to :data:`CSV_DIGITS` digits).
    """
    p = Path(path)
    if p.suffix.lower() not in (".csv", ".npz"):
        raise ParameterError(f"path must end in .csv or .npz, got {str(p)!r}")
    columns: dict[str, Any] = {"s": profile.s}  # Any: savez's **kwds are typed as its flags
    if profile.is_two_track:
        columns.update(z_left=profile.z_left, z_right=profile.track_z("right"))
    else:
        columns["z"] = profile.z
    if p.suffix.lower() == ".npz":
        with p.open("wb") as f:  # a file object: savez adds no second suffix
            np.savez(f, **columns)
    else:
        with p.open("w", encoding="utf-8") as f:
            f.write(f"# {profile.name}: travel distance s and heights in m\n"
                    f"{','.join(columns)}\n")
            np.savetxt(f, np.column_stack(list(columns.values())), delimiter=",",
                       fmt=f"%.{CSV_DIGITS}g")
    return p


# --------------------------------------------------------------------------- OpenCRG


def read_crg(path: str | os.PathLike[str], track_width: float | None = None,
             offset: float = 0.0) -> RoadProfile:
    """A road from an OpenCRG file, sampled along its reference line (module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        The OpenCRG file (a scenario resolves a relative path against the
        scenario file's folder).
    track_width : float or None, optional
        Distance between the left and right wheel paths in m, > 0, for a
        two-track road (the roll and full cars). None (default): one track.
    offset : float, optional
        Lateral position of the car's centre line on the road in m, ``v``
        positive to the left (default 0, the reference line).

    Returns
    -------
    RoadProfile
        Named ``"crg:<file name>"`` on the file's grid (``s0 = u_start``,
        ``ds = u_inc``).

    Raises
    ------
    ParameterError
        For a missing or unreadable file, a track outside the file's long
        sections, too many cross sections or a height the file leaves
        undefined (NaN).
    """
    # pyopencrg is imported here: only a crg road needs it, and it stays out of
    # `import halfcar_mj` (start-up time).
    import pyopencrg

    p = _existing(path)
    width = _checks.number("track_width", track_width, "m", low=0.0, strict=True,
                           allow_none=True)
    centre = _checks.number("offset", offset, "m")
    try:
        with warnings.catch_warnings():
            # The reader warns of NaN holes and oddities other tools may refuse; the
            # sampled tracks are checked for NaN below, which is what matters here.
            warnings.simplefilter("ignore", pyopencrg.CrgCheckWarning)
            stored = pyopencrg.read(str(p))
            crg = stored.apply_mods()
    except Exception as exc:  # pyopencrg raises ValueError, OSError or its CrgCheckError
        text = " ".join(str(exc).split())
        raise ParameterError(f"{p}: not a readable OpenCRG file ({type(exc).__name__}: "
                             f"{text[:200]})") from None
    _check_samples(crg.nu, float(crg.length), float(crg.u_inc))
    sides = {"left": centre} if width is None else {
        "left": centre + width / 2.0, "right": centre - width / 2.0}
    u = float(crg.u_start) + float(crg.u_inc) * np.arange(crg.nu)
    tracks = [_crg_track(p, stored, crg, u, side, v) for side, v in sides.items()]
    info = {"kind": "crg", "path": str(path), "track_width": width, "offset": centre}
    return RoadProfile(name=f"crg:{p.name}", z=tracks[0], ds=float(crg.u_inc),
                       s0=float(crg.u_start), info=info,
                       z_right=tracks[1] if len(tracks) == 2 else None)


def _crg_track(path: Path, stored: Any, crg: Any, u: np.ndarray, side: str,
               v: float) -> np.ndarray:
    """Heights of one wheel path at lateral position ``v`` of the modified road ``crg``.

    Raises if the wheel path leaves the long sections or crosses a NaN (missing)
    cell of the file as ``stored``: OpenCRG's NaN modifiers would fill it with a
    neighbour's height, which is not a measured road.
    """
    v_min, v_max = float(crg.v_min), float(crg.v_max)
    if not v_min - 1e-9 <= v <= v_max + 1e-9:
        raise ParameterError(f"{path}: the {side} track at v = {v:g} m (offset +- "
                             f"track_width / 2) must lie on the road's long sections "
                             f"v = {v_min:g}..{v_max:g} m")
    at = np.full_like(u, min(max(v, v_min), v_max))
    z = np.asarray(crg.uv_to_z(u, at), dtype=float)
    bad = np.flatnonzero(~np.isfinite(z) | ~np.isfinite(stored.uv_to_z(u, at)))
    if bad.size:
        i = int(bad[0])
        raise ParameterError(f"{path}: the {side} track at v = {v:g} m has no height (NaN) "
                             f"at u = {u[i]:g} m, expected finite heights in m")
    return z


def write_crg(profile: RoadProfile, path: str | os.PathLike[str], track_width: float,
              fmt: str = "KDBI") -> Path:
    """Write a profile as a straight, flat-reference OpenCRG road.

    The file has five long sections at ``v = -w, -w/2, 0, w/2, w``
    (``w = track_width``): the right track at ``v <= -w/2``, the left one at
    ``v >= w/2`` and their mean at ``v = 0``, so :func:`read_crg` with the same
    ``track_width`` samples the two tracks exactly where they were written.

    Parameters
    ----------
    profile : RoadProfile
        The road (``u_start = s0``, ``u_inc = ds``).
    path : str or os.PathLike
        The file (overwritten).
    track_width : float
        Distance between the wheel paths in m, > 0.
    fmt : str, optional
        OpenCRG data format: ``"KDBI"`` (default, binary float64, exact),
        ``"KRBI"`` (float32), ``"LDFI"`` or ``"LRFI"`` (text).

    Returns
    -------
    pathlib.Path
        The file written.
    """
    import pyopencrg  # only the crg road files need it (start-up time)

    w = _checks.number("track_width", track_width, "m", low=0.0, strict=True)
    fmt = _checks.choice("fmt", fmt, ("KDBI", "KRBI", "LDFI", "LRFI"))
    left, right = profile.z_left, profile.track_z("right")
    grid = np.column_stack((right, right, 0.5 * (left + right), left, left))
    crg = pyopencrg.CrgRoad(grid, u_inc=profile.ds, v=np.array([-w, -w / 2, 0.0, w / 2, w]),
                            u_start=profile.s0,
                            comments=[f"{profile.name}: written by halfcar_mj"])
    crg.save(str(path), fmt=fmt)
    return Path(path)
