"""Deterministic road events: flat, speed bump, step, sine, chirp, pothole and cleat.

Every constructor takes the total grid ``length`` (m) and spacing ``ds`` (m) (see
:mod:`halfcar_mj.road._grid`) and refuses a ``ds`` that gives fewer than
:data:`~halfcar_mj.road._grid.MIN_SAMPLES_PER_FEATURE` samples over the feature.
A cleat, being short and sharp, has its own looser rule
(:data:`MIN_SAMPLES_PER_CLEAT`). Each profile's ``info`` holds its kind and every option, so
``make(**profile.info)`` rebuilds it.
"""

from __future__ import annotations

import math

import numpy as np

from halfcar_mj import _checks
from halfcar_mj.errors import ParameterError
from halfcar_mj.road._grid import DEFAULT_DS, DEFAULT_LENGTH, _grid, _inside, _resolves
from halfcar_mj.road.profile import RoadProfile

#: Fewest grid cells over a cleat's length (:func:`cleat`): its edges are single
#: cells at the default ``edge_length``, so 5 cells leave at least 3 on its top.
MIN_SAMPLES_PER_CLEAT: int = 5
#: Default grid spacing of :func:`cleat`, m: 10 cells over the default 10 cm.
CLEAT_DS: float = 0.01

#: Sides a one-sided event can sit under (:func:`speed_bump`, :func:`pothole`).
SIDES: tuple[str, ...] = ("both", "left", "right")


def _raised_cosine(x: np.ndarray) -> np.ndarray:
    """0.5 * (1 - cos(2 pi x)) on 0 <= x <= 1, zero elsewhere."""
    inside = (x > 0.0) & (x < 1.0)
    return np.where(inside, 0.5 * (1.0 - np.cos(2.0 * np.pi * np.clip(x, 0.0, 1.0))), 0.0)


def smooth_ramp(x: np.ndarray) -> np.ndarray:
    """0 for x <= 0, 0.5 * (1 - cos(pi x)) on 0 < x < 1, 1 for x >= 1.

    Parameters
    ----------
    x : numpy.ndarray
        Position along the ramp, as a fraction of its length.
    """
    xc = np.clip(x, 0.0, 1.0)
    return 0.5 * (1.0 - np.cos(np.pi * xc))


def profile_from(name: str, z: np.ndarray, ds: float, s0: float, info: dict,
                 z_right: np.ndarray | None = None) -> RoadProfile:
    """The :class:`RoadProfile` a generator returns (its fields, by keyword).

    Parameters
    ----------
    name : str
        Road name.
    z : numpy.ndarray
        Heights of the left (or only) track, m.
    ds : float
        Grid spacing, m.
    s0 : float
        Distance of the first sample, m.
    info : dict
        The generator's options, recorded.
    z_right : numpy.ndarray, optional
        Heights of the right track, m (None: one track).
    """
    return RoadProfile(name=name, z=z, ds=ds, s0=s0, info=info, z_right=z_right)


def _sided(name: str, event: np.ndarray, side: str, ds: float, s0: float,
           info: dict) -> RoadProfile:
    """A profile with ``event`` under both tracks, or under one and the other flat."""
    if side == "both":
        return profile_from(name, event, ds, s0, info)
    flat_track = np.zeros_like(event)
    left, right = (event, flat_track) if side == "left" else (flat_track, event)
    return profile_from(name, left, ds, s0, info, z_right=right)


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
    return profile_from("flat", np.zeros_like(s), ds, s0, info)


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
    a = _checks.number("amplitude", amplitude, "m", low=0.0)
    bl = _checks.number("bump_length", bump_length, "m", low=0.0, strict=True)
    start = _checks.number("start", start, "m")
    shape = _checks.choice("shape", shape, BUMP_SHAPES)
    side = _checks.choice("side", side, SIDES)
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
    h = _checks.number("height", height, "m")
    start = _checks.number("start", start, "m")
    rise = _checks.number("rise_length", rise_length, "m", low=0.0, strict=True,
                          allow_none=True)
    if rise is not None:
        _resolves("the step rise", rise, ds)
    rise_used = ds if rise is None else rise
    _inside("the step", start, start + rise_used, s)
    z = h * smooth_ramp((s - start) / rise_used)
    info = {"kind": "step", "height": h, "start": start, "rise_length": rise,
            "length": length, "ds": ds, "s0": s0}
    return profile_from("step", z, ds, s0, info)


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
    a = _checks.number("amplitude", amplitude, "m", low=0.0)
    lam = _checks.number("wavelength", wavelength, "m", low=0.0, strict=True)
    _resolves("the sine wavelength", lam, ds)
    start = _checks.number("start", start, "m")
    n_cyc = _checks.number("cycles", cycles, "cycles", low=0.0, strict=True,
                           allow_none=True)
    end = s[-1] if n_cyc is None else start + n_cyc * lam
    _inside("the sine section", start, end, s)
    on = (s >= start) & (s <= end)
    z = np.where(on, a * np.sin(2.0 * np.pi * (s - start) / lam), 0.0)
    info = {"kind": "sine", "amplitude": a, "wavelength": lam, "start": start,
            "cycles": n_cyc, "length": length, "ds": ds, "s0": s0}
    return profile_from("sine", z, ds, s0, info)


CHIRP_SWEEPS: tuple[str, ...] = ("log", "linear")


def chirp(amplitude: float = 0.02, wavelength_start: float = 10.0,  # noqa: PLR0913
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

    Its keyword options mirror the scenario's ``[road]`` table (``kind =
    "chirp"``), which is why it takes more than eight parameters.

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
    a = _checks.number("amplitude", amplitude, "m", low=0.0)
    lam_a = _checks.number("wavelength_start", wavelength_start, "m", low=0.0, strict=True)
    lam_b = _checks.number("wavelength_end", wavelength_end, "m", low=0.0, strict=True)
    _resolves("the shortest chirp wavelength", min(lam_a, lam_b), ds)
    start = _checks.number("start", start, "m")
    end = _checks.number("end", end, "m")
    sweep = _checks.choice("sweep", sweep, CHIRP_SWEEPS)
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
    return profile_from("chirp", z, ds, s0, info)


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
    d = _checks.number("depth", depth, "m", low=0.0)
    pl = _checks.number("pothole_length", pothole_length, "m", low=0.0, strict=True)
    start = _checks.number("start", start, "m")
    side = _checks.choice("side", side, SIDES)
    _resolves("the pothole length", pl, ds)
    _inside("the pothole", start, start + pl, s)
    z = -d * _raised_cosine((s - start) / pl)
    info = {"kind": "pothole", "depth": d, "pothole_length": pl, "start": start,
            "length": length, "ds": ds, "s0": s0, "side": side}
    return _sided("pothole", z, side, ds, s0, info)



def cleat(height: float = 0.05, cleat_length: float = 0.10, start: float = 20.0,
          edge_length: float | None = None, length: float = DEFAULT_LENGTH,
          ds: float = CLEAT_DS, *, s0: float = 0.0) -> RoadProfile:
    """A cleat: a short raised block with straight edges, on a flat road.

    The block stands on ``[start, start + cleat_length]`` and nowhere else. Its
    edges are linear ramps of ``edge_length`` inside that span: the height
    rises from 0 at ``start`` to ``height`` at ``start + edge_length``, stays
    there, and falls back to 0 at ``start + cleat_length``. The default edge is
    one grid cell, the sharpest edge the linearly interpolated heightfield can
    hold, so the road is a rectangle as far as the grid can show one and the
    same at every ``ds`` where the edges fall on samples. The area under it is
    ``height * (cleat_length - edge_length)``.

    Parameters
    ----------
    height : float, optional
        Height of the block in m, >= 0 (default 0.05).
    cleat_length : float, optional
        Length of the block along the road in m, > 0 (default 0.10).
    start : float, optional
        Travel distance where the block begins in m (default 20).
    edge_length : float or None, optional
        Length of each edge ramp in m, from ``ds`` to ``cleat_length / 2``.
        ``None`` (default): one cell, ``ds``.
    length : float, optional
        Grid length in m (default 100).
    ds : float, optional
        Grid spacing in m (default 0.01); at most ``cleat_length / 5``
        (:data:`MIN_SAMPLES_PER_CLEAT`), otherwise refused.
    s0 : float, optional
        Travel distance of the first sample in m (default 0).

    Returns
    -------
    RoadProfile
        Named ``"cleat"``.

    Raises
    ------
    ParameterError
        For a bad value, a ``ds`` above ``cleat_length / 5``, an edge outside
        ``[ds, cleat_length / 2]``, or a block outside the grid.
    """
    s, length, ds, s0 = _grid(length, ds, s0)
    h = _checks.number("height", height, "m", low=0.0)
    cl = _checks.number("cleat_length", cleat_length, "m", low=0.0, strict=True)
    start = _checks.number("start", start, "m")
    edge = _checks.number("edge_length", edge_length, "m", low=0.0, strict=True,
                          allow_none=True)
    _resolves("the cleat length", cl, ds, MIN_SAMPLES_PER_CLEAT)
    ramp = ds if edge is None else edge
    if not ds * (1.0 - 1e-9) <= ramp <= cl / 2.0 * (1.0 + 1e-9):
        raise ParameterError(f"edge_length must be between ds = {ds:g} m and cleat_length / 2 "
                             f"= {cl / 2.0:g} m, got {ramp:g}")
    _inside("the cleat", start, start + cl, s)
    x = np.minimum(s - start, start + cl - s) / ramp
    z = h * np.clip(x, 0.0, 1.0)
    info = {"kind": "cleat", "height": h, "cleat_length": cl, "start": start,
            "edge_length": edge, "length": length, "ds": ds, "s0": s0}
    return profile_from("cleat", z, ds, s0, info)
