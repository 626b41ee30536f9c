r"""ISO 2631-1 whole-body vibration: the Wk and We frequency weightings, a_w, VDV, a_v.

Both weightings are the standard's (Annex A) products of

* band limiting: 2nd-order Butterworth high pass at f1 = 0.4 Hz and low pass
  at f2 = 100 Hz (Q1 = Q2 = 1/sqrt(2));
* acceleration-velocity transition: ``(1 + p/w3) / (1 + p/(Q4 w4) + p^2/w4^2)``;
* upward step (Wk only): ``(1 + p/(Q5 w5) + p^2/w5^2) / (1 + p/(Q6 w6) +
  p^2/w6^2) * w5^2/w6^2``.

==========  =================  ============================================  ========
weighting   axis               transition and step                           gain K
==========  =================  ============================================  ========
``Wk``      vertical z         f3 = f4 = 12.5 Hz, Q4 = 0.63; f5 = 2.37 Hz,   1
                               Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91
``We``      rotational rx, ry  f3 = f4 = 1 Hz, Q4 = 0.63; no upward step     1
==========  =================  ============================================  ========

The parameters are those of ISO 2631-1:1997 Table A.2 as restated in ISO
8041 (reproduced, for instance, in Table 3.1 of the Larson Davis HVM200
reference manual). ``Wk`` has gain 0.482 at 1 Hz, 1.054 at 6.31 Hz and
0.636 at 20 Hz (ISO 2631-1 Table 3). ``We`` weights an angular acceleration
in rad/s^2 and gives a weighted angular acceleration in rad/s^2.

Point vibration total value
---------------------------
ISO 2631-1 (clause 8, comfort) combines the axes at one point as
``a_v = sqrt(sum (k_i a_w,i)^2)``. For the seat surface the factors are
k = 1 for the translational axes and k = 0.63 m/rad (roll, rx),
0.40 m/rad (pitch, ry), 0.20 m/rad (yaw, rz) for the rotational ones
(:data:`ROTATIONAL_AXIS_FACTORS`). :func:`point_vibration_total` uses the axes
this package models: vertical z at the CG, pitch and roll of the body. No seat
or occupant position is modelled (the comfort numbers are those of the body at
its CG), and the fore-aft, lateral and yaw axes, the backrest and the feet are
not included.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np

from halfcar_mj import _checks
from halfcar_mj.errors import ParameterError
from halfcar_mj.metrics._arrays import _array, _positive
from halfcar_mj.metrics.basic import rms

_Q_BUTTER = 1.0 / math.sqrt(2.0)

#: ISO 2631-1 Wk parameters (frequencies in Hz).
WK_PARAMS: dict[str, float] = {
    "f1": 0.4, "f2": 100.0, "q1": _Q_BUTTER, "q2": _Q_BUTTER,
    "f3": 12.5, "f4": 12.5, "q4": 0.63, "f5": 2.37, "q5": 0.91, "f6": 3.35, "q6": 0.91,
}
#: ISO 2631-1 We parameters (frequencies in Hz): no upward step.
WE_PARAMS: dict[str, float] = {
    "f1": 0.4, "f2": 100.0, "q1": _Q_BUTTER, "q2": _Q_BUTTER,
    "f3": 1.0, "f4": 1.0, "q4": 0.63,
}
#: Lowest sampling rate :func:`wk_filter` accepts, Hz (4 x f4 = 12.5 Hz).
WK_MIN_FS: float = 50.0
#: Lowest sampling rate :func:`we_filter` accepts, Hz (4 x f4 = 1 Hz).
WE_MIN_FS: float = 4.0
#: Sampling rates at or below this (2 x f2, Hz) drop the 100 Hz band-limit low pass.
WK_LOWPASS_MIN_FS: float = 2.0 * WK_PARAMS["f2"]
#: ISO 2631-1 multiplying factors of the seat-surface rotational axes for comfort, m/rad.
ROTATIONAL_AXIS_FACTORS: dict[str, float] = {"roll": 0.63, "pitch": 0.40, "yaw": 0.20}

_WEIGHTINGS = {"Wk": (WK_PARAMS, WK_MIN_FS), "We": (WE_PARAMS, WE_MIN_FS)}


def _zpk(params: dict[str, float], lowpass: bool) -> tuple[np.ndarray, np.ndarray, float]:
    """Analog zeros, poles (rad/s) and gain from corner frequencies in Hz."""
    w = {key: 2.0 * math.pi * val for key, val in params.items() if key.startswith("f")}

    def quad(omega: float, q: float) -> np.ndarray:
        return np.roots([1.0, omega / q, omega * omega])

    zeros = [np.zeros(2), np.array([-w["f3"]])]
    poles = [quad(w["f1"], params["q1"]), quad(w["f4"], params["q4"])]
    gain = w["f4"] ** 2 / w["f3"]
    if "f5" in params:  # upward step, unity gain at high frequency times w5^2/w6^2
        zeros.append(quad(w["f5"], params["q5"]))
        poles.append(quad(w["f6"], params["q6"]))
    if lowpass:
        poles.append(quad(w["f2"], params["q2"]))
        gain *= w["f2"] ** 2
    return np.concatenate(zeros), np.concatenate(poles), gain


def _analog(name: str) -> tuple[np.ndarray, np.ndarray]:
    from scipy import signal  # scipy.signal costs ~1 s to import: loaded on first use

    z, p, k = _zpk(_WEIGHTINGS[name][0], lowpass=True)
    b, a = signal.zpk2tf(z, p, k)
    return np.real(b), np.real(a)


def _gain(name: str, f: Any) -> np.ndarray | float:
    from scipy import signal  # lazy (~1 s import), as in _analog

    fa = _array("f", f, "Hz")
    if np.any(fa < 0.0):
        raise ParameterError("f must be >= 0 Hz, found a negative frequency")
    b, a = _analog(name)
    _, h = signal.freqs(b, a, worN=2.0 * np.pi * np.atleast_1d(fa).ravel())
    gain = np.abs(h).reshape(fa.shape)
    return float(gain) if gain.ndim == 0 else gain


def _sos(name: str, fs: float) -> np.ndarray:
    """The checked, cached design of weighting ``name`` at ``fs`` (read-only array)."""
    params, min_fs = _WEIGHTINGS[name]
    fs = _positive("fs", fs, "Hz")
    if fs < min_fs:
        raise ParameterError(f"fs must be >= {min_fs:g} Hz for the ISO 2631-1 {name} "
                             f"weighting, got {fs:g}")
    return _design(name, fs)


@functools.lru_cache(maxsize=64)
def _design(name: str, fs: float) -> np.ndarray:
    """Second-order sections of weighting ``name`` at ``fs`` Hz, designed once per (name, fs).

    A pure function of its arguments (``fs`` already checked by :func:`_sos`),
    so its result is cached; the array is read-only, as every caller shares it.
    The design depends on the sampling rate alone: a sweep or league whose runs
    share a timestep designs each weighting once per process.

    Parameters
    ----------
    name : str
        ``"Wk"`` or ``"We"``.
    fs : float
        Sampling rate, Hz (>= the weighting's minimum).

    Returns
    -------
    numpy.ndarray, shape (n_sections, 6)
        ``scipy.signal.sosfilt`` sections, read-only.
    """
    from scipy import signal  # lazy (~1 s import), as in _analog

    params = _WEIGHTINGS[name][0]
    lowpass = fs > WK_LOWPASS_MIN_FS
    warped = dict(params)
    for key in params:
        if key.startswith("f") and (key != "f2" or lowpass):
            # f2 is unused (and may be >= fs/2) without the low pass
            warped[key] = fs / math.pi * math.tan(math.pi * params[key] / fs)
    z, p, k = _zpk(warped, lowpass=lowpass)
    zd, pd, kd = signal.bilinear_zpk(z, p, k, fs)
    sos = signal.zpk2sos(zd, pd, kd)
    sos.setflags(write=False)
    return sos


def _sosfilt(sos: np.ndarray, x: np.ndarray, axis: int = 0) -> np.ndarray:
    """``scipy.signal.sosfilt`` from rest along ``axis`` (scipy.signal loaded on first use).

    sosfilt's Cython kernel refuses a read-only ``sos``: it gets a copy of the
    cached design (a few dozen numbers).
    """
    from scipy import signal  # lazy (~1 s import), as in _analog

    return signal.sosfilt(np.array(sos), x, axis=axis)


#: Largest stack (signals x samples) :func:`filter_batch` filters in one call (64 MiB).
_BATCH_ELEMENTS = 1 << 23


def filter_batch(name: str, fs: float, signals: list) -> list[np.ndarray]:
    """Apply one ISO 2631-1 weighting to many signals with one ``sosfilt`` call.

    The signals (of any lengths) are stacked as the rows of one array,
    zero-padded at the end to the longest, and filtered along the sample axis
    with the cached design of ``name`` at ``fs``; row i is cut back to its
    length. The filter is causal and starts from rest, so the padding never
    reaches a kept sample, and each row equals :func:`wk_filter` /
    :func:`we_filter` of that signal alone (bit for bit with scipy 1.17). The
    stack is split into pieces of at most 2^23 elements (64 MiB).

    Parameters
    ----------
    name : str
        ``"Wk"`` (vertical, m/s^2) or ``"We"`` (rotational, rad/s^2).
    fs : float
        Common sampling rate of the signals, Hz (>= 50 for Wk, >= 4 for We).
    signals : list of array_like, each shape (N_i,)
        Uniformly sampled accelerations, in m/s^2 (Wk) or rad/s^2 (We).

    Returns
    -------
    list of numpy.ndarray, each shape (N_i,)
        The weighted signals, in the unit of the input, in input order.
    """
    if name not in _WEIGHTINGS:
        raise ParameterError(f"name must be one of {sorted(_WEIGHTINGS)}, got {name!r}")
    sos = _sos(name, fs)
    unit = "m/s^2" if name == "Wk" else "rad/s^2"
    arrays = [_array(f"signals[{i}]", a, unit, shape=(None,)) for i, a in enumerate(signals)]
    out: list[np.ndarray] = []
    start = 0
    while start < len(arrays):
        stop = start + 1
        longest = arrays[start].size
        while stop < len(arrays) and (stop - start + 1) * max(longest, arrays[stop].size) \
                <= _BATCH_ELEMENTS:
            longest = max(longest, arrays[stop].size)
            stop += 1
        stack = np.zeros((stop - start, longest))
        for row, a in enumerate(arrays[start:stop]):
            stack[row, :a.size] = a
        weighted = _sosfilt(sos, stack, axis=-1)
        out.extend(weighted[row, :a.size] for row, a in enumerate(arrays[start:stop]))
        start = stop
    return out


def _vdv_of(aw: np.ndarray, fs: float) -> float:
    """``(integral aw^4 dt) ** (1/4)`` by the trapezoidal rule, of an already weighted signal."""
    from scipy import integrate  # lazy: scipy.integrate costs ~0.6 s to import

    return float(integrate.trapezoid(aw**4, dx=1.0 / fs) ** 0.25)


# --------------------------------------------------------------------------- Wk


def wk_analog() -> tuple[np.ndarray, np.ndarray]:
    """ISO 2631-1 Wk weighting as an analog transfer function in s (rad/s).

    Returns
    -------
    b, a : numpy.ndarray
        Numerator and denominator polynomial coefficients in ``s``, highest
        power first (``scipy.signal.freqs`` convention). The weighting is
        dimensionless (weighted acceleration over acceleration).
    """
    return _analog("Wk")


def wk_gain(f: Any) -> np.ndarray | float:
    """Gain ``|Wk(j 2 pi f)|`` of the analog ISO 2631-1 Wk weighting.

    Parameters
    ----------
    f : float or array_like
        Frequency in Hz, >= 0.

    Returns
    -------
    float or numpy.ndarray
        Dimensionless gain, same shape as ``f`` (0.482 at 1 Hz, 1.054 at
        6.31 Hz, 0.636 at 20 Hz).
    """
    return _gain("Wk", f)


def wk_sos(fs: float) -> np.ndarray:
    """Digital ISO 2631-1 Wk weighting for sampling rate ``fs``, as second-order sections.

    Every analog corner frequency ``f`` is prewarped to
    ``fs / pi * tan(pi f / fs)`` and the filter is then mapped with the
    bilinear transform (``scipy.signal.bilinear_zpk``), so each corner lands at
    its true frequency; between corners the gain still deviates as the
    frequency approaches the Nyquist frequency ``fs / 2``. Measured against the
    analog gain: at ``fs = 1000`` Hz within 0.1 % up to 20 Hz, 0.8 % at 63 Hz
    and 1.4 % at 80 Hz; at 500 Hz within 0.3 % up to 20 Hz and 3 % at 63 Hz; at
    200 Hz within 2 % up to 20 Hz. Use ``fs >= 500`` Hz for an accurate
    weighting over the whole 0.5-80 Hz band.

    For ``fs <= 200`` Hz (twice the 100 Hz band limit) the 100 Hz low pass is
    left out: it cannot be placed below the Nyquist frequency, and a signal
    sampled that slowly has no content above ``fs / 2 <= 100`` Hz for it to
    remove. For ``fs < 50`` Hz the 12.5 Hz transition cannot be represented
    and a ParameterError is raised.

    Parameters
    ----------
    fs : float
        Sampling rate in Hz, >= 50.

    Returns
    -------
    numpy.ndarray, shape (n_sections, 6)
        ``scipy.signal.sosfilt`` sections: a writable copy of the design, which
        is computed once per sampling rate and cached.
    """
    return np.array(_sos("Wk", fs))


def wk_filter(a: Any, fs: float) -> np.ndarray:
    """Apply the digital ISO 2631-1 Wk weighting (:func:`wk_sos`) to a signal.

    Parameters
    ----------
    a : array_like, shape (N,)
        Vertical acceleration in m/s^2, uniformly sampled.
    fs : float
        Sampling rate in Hz, >= 50.

    Returns
    -------
    numpy.ndarray, shape (N,)
        Weighted acceleration ``a_w`` in m/s^2. The filter starts from rest
        (zero initial state), as a vehicle starting from equilibrium does.
    """
    return _weighted("Wk", a, fs, "m/s^2")


def weighted_rms(a: Any, fs: float) -> float:
    """Frequency-weighted RMS acceleration ``a_w`` of ISO 2631-1 (Wk weighting).

    Parameters
    ----------
    a : array_like, shape (N,)
        Vertical acceleration in m/s^2, uniformly sampled.
    fs : float
        Sampling rate in Hz, >= 50.

    Returns
    -------
    float
        ``sqrt(mean(a_w^2))`` over the record, m/s^2.
    """
    return rms(wk_filter(a, fs))


def vdv(a: Any, fs: float, weighted: bool = True) -> float:
    """Vibration dose value ``(integral of a_w^4 dt) ** (1/4)`` of ISO 2631-1.

    Parameters
    ----------
    a : array_like, shape (N,)
        Vertical acceleration in m/s^2, uniformly sampled.
    fs : float
        Sampling rate in Hz (>= 50 when ``weighted``).
    weighted : bool, optional
        Apply the Wk weighting first (default True, as the standard does);
        False gives the VDV of ``a`` itself.

    Returns
    -------
    float
        VDV in m/s^1.75; the integral is the trapezoidal rule over the record.
    """
    fs = _positive("fs", fs, "Hz")
    weighted = _checks.boolean("weighted", weighted)
    aw = wk_filter(a, fs) if weighted else _array("a", a, "m/s^2", shape=(None,))
    return _vdv_of(aw, fs)


# --------------------------------------------------------------------------- We


def we_analog() -> tuple[np.ndarray, np.ndarray]:
    """ISO 2631-1 We (rotational) weighting as an analog transfer function in s (rad/s).

    Returns
    -------
    b, a : numpy.ndarray
        Numerator and denominator coefficients in ``s``, highest power first
        (``scipy.signal.freqs`` convention); dimensionless (weighted angular
        acceleration over angular acceleration).
    """
    return _analog("We")


def we_gain(f: Any) -> np.ndarray | float:
    """Gain ``|We(j 2 pi f)|`` of the analog ISO 2631-1 We weighting.

    Parameters
    ----------
    f : float or array_like
        Frequency in Hz, >= 0.

    Returns
    -------
    float or numpy.ndarray
        Dimensionless gain, same shape as ``f`` (about 0.88 at 1 Hz, where the
        transition alone gives ``sqrt(2) Q4 = 0.891``).
    """
    return _gain("We", f)


def we_sos(fs: float) -> np.ndarray:
    """Digital ISO 2631-1 We weighting for sampling rate ``fs``, as second-order sections.

    Built as :func:`wk_sos` is (prewarped corners, bilinear transform, the
    100 Hz low pass left out for ``fs <= 200`` Hz). Measured against the
    analog gain: at ``fs = 1000`` Hz within 0.13 % up to 20 Hz, 0.8 % at
    63 Hz and 1.4 % at 80 Hz; at 500 Hz within 0.5 % up to 20 Hz and 3.2 % at
    63 Hz.

    Parameters
    ----------
    fs : float
        Sampling rate in Hz, >= 4 (four times the 1 Hz transition).

    Returns
    -------
    numpy.ndarray, shape (n_sections, 6)
        ``scipy.signal.sosfilt`` sections: a writable copy of the cached design.
    """
    return np.array(_sos("We", fs))


def we_filter(a: Any, fs: float) -> np.ndarray:
    """Apply the digital ISO 2631-1 We weighting (:func:`we_sos`) to an angular acceleration.

    Parameters
    ----------
    a : array_like, shape (N,)
        Angular acceleration (pitch or roll) in rad/s^2, uniformly sampled.
    fs : float
        Sampling rate in Hz, >= 4.

    Returns
    -------
    numpy.ndarray, shape (N,)
        Weighted angular acceleration in rad/s^2, the filter starting from rest.
    """
    return _weighted("We", a, fs, "rad/s^2")


def _weighted(name: str, a: Any, fs: float, unit: str) -> np.ndarray:
    """Signal ``a`` (in ``unit``) through the cached digital weighting ``name`` at ``fs``."""
    sos = _sos(name, fs)  # checks fs first, as before
    return _sosfilt(sos, _array("a", a, unit, shape=(None,)))


def iso2631_awe_pitch(pitch_acc: Any, fs: float) -> float:
    """We-weighted RMS pitch acceleration of ISO 2631-1 (axis ry).

    Parameters
    ----------
    pitch_acc : array_like, shape (N,)
        Pitch acceleration in rad/s^2, uniformly sampled.
    fs : float
        Sampling rate in Hz, >= 4.

    Returns
    -------
    float
        ``sqrt(mean(a_we^2))`` over the record, rad/s^2.
    """
    return rms(we_filter(pitch_acc, fs))


def iso2631_awe_roll(roll_acc: Any, fs: float) -> float:
    """We-weighted RMS roll acceleration of ISO 2631-1 (axis rx).

    Parameters
    ----------
    roll_acc : array_like, shape (N,)
        Roll acceleration in rad/s^2, uniformly sampled.
    fs : float
        Sampling rate in Hz, >= 4.

    Returns
    -------
    float
        ``sqrt(mean(a_we^2))`` over the record, rad/s^2.
    """
    return rms(we_filter(roll_acc, fs))


def point_vibration_total(awz: float, awe_pitch: float | None = None,
                          awe_roll: float | None = None) -> float:
    """ISO 2631-1 point vibration total value over the modelled axes, m/s^2.

    ``a_v = sqrt(awz^2 + (0.40 awe_pitch)^2 + (0.63 awe_roll)^2)`` with the
    seat-surface factors :data:`ROTATIONAL_AXIS_FACTORS` (m/rad). The
    fore-aft, lateral and yaw axes are not modelled and not included; the
    point is the body's CG, not a seat.

    Parameters
    ----------
    awz : float
        Wk-weighted RMS vertical acceleration, m/s^2, >= 0.
    awe_pitch : float or None, optional
        We-weighted RMS pitch acceleration, rad/s^2, >= 0 (None: no pitch).
    awe_roll : float or None, optional
        We-weighted RMS roll acceleration, rad/s^2, >= 0 (None: no roll).

    Returns
    -------
    float
        The combined value in m/s^2.
    """
    total = _checks.number("awz", awz, "m/s^2", low=0.0) ** 2
    for name, value, axis in (("awe_pitch", awe_pitch, "pitch"), ("awe_roll", awe_roll, "roll")):
        v = _checks.number(name, value, "rad/s^2", low=0.0, allow_none=True)
        if v is not None:
            total += (ROTATIONAL_AXIS_FACTORS[axis] * v) ** 2
    return math.sqrt(total)
