"""ISO 8608 random roads: the class PSD, the left/right coherence and the synthesis."""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

from halfcar_mj import _checks
from halfcar_mj.errors import ParameterError
from halfcar_mj.road._grid import (
    DEFAULT_DS,
    DEFAULT_LENGTH,
    MIN_SAMPLES_PER_ISO_WAVELENGTH,
    _grid,
    _inside,
    _resolves,
)
from halfcar_mj.road.generators import profile_from, smooth_ramp
from halfcar_mj.road.profile import RoadProfile

#: ISO 8608 reference spatial frequency n0, cycles/m.
ISO8608_N0: float = 0.1
#: Upper edge of ISO 8608's spatial-frequency band, cycles/m (a 35 cm wavelength).
ISO8608_N_UPPER: float = 2.83
#: ISO 8608 displacement PSD level Gd(n0) of each road class, m^3 (the geometric
#: mean of the class bounds; one-sided PSD in m^2 per cycle/m).
ISO8608_GD0: dict[str, float] = {
    cls: 16e-6 * 4**i for i, cls in enumerate("ABCDEFGH")
}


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
    # lazy: scipy.special only for the coherence function
    from scipy.special import k1

    b = _checks.number("track_width", track_width, "m", low=0.0, strict=True)
    n = np.asarray(n, dtype=np.float64)
    x = 2.0 * np.pi * np.abs(n) * b
    with np.errstate(divide="ignore", invalid="ignore"):
        rho = np.where(x > 0.0, x * k1(np.where(x > 0.0, x, 1.0)), 1.0)
    return rho**2


def _road_class(road_class: Any) -> str:
    if not isinstance(road_class, str) or road_class.upper() not in ISO8608_GD0:
        raise ParameterError(f"road_class must be one of A..H, got {road_class!r}")
    return road_class.upper()


def iso8608(road_class: str, seed: int | np.random.Generator,  # noqa: PLR0913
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

    Its keyword options mirror the scenario's ``[road]`` table (``kind =
    "iso8608"``), which is why it takes more than eight parameters.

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
    lo = _checks.number("n_min", n_min, "cycles/m", low=0.0, strict=True)
    hi = _checks.number("n_max", n_max, "cycles/m", low=0.0, strict=True, allow_none=True)
    width = _checks.number("track_width", track_width, "m", low=0.0, strict=True,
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
    start = _checks.number("start", start, "m")
    fade = _checks.number("fade_in", fade_in, "m", low=0.0)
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
    weight = smooth_ramp((s - start) / fade) if fade > 0.0 else (s >= start)
    for z in tracks:
        z *= weight
    info = {"kind": "iso8608", "road_class": cls, "seed": seed_info, "length": length,
            "ds": ds, "n_min": lo, "n_max": hi, "start": start, "fade_in": fade, "s0": s0,
            "track_width": width}
    return profile_from(f"iso8608-{cls}", tracks[0], ds, s0, info,
                    z_right=tracks[1] if width is not None else None)

