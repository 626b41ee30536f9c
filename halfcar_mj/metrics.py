"""Performance metrics of a half-car run: LQ cost, ISO 2631-1 comfort, travel, tire load.

The functions work on plain arrays (units in each docstring); :func:`summary`
gathers them over one simulation result into a flat dict of floats whose keys,
units and meanings are listed in :data:`METRIC_UNITS` and
:data:`METRIC_DESCRIPTIONS`.

Cost convention
---------------
The seed paper's eq. (16) writes ``J = 1/2 integral (x'Qx + u'Ru) dt``; this
package follows the project issue and drops the 1/2:
``J = integral (x'Qx + u'Ru) dt``. The factor does not change the LQR gain or
any comparison between controllers, only the printed number (half of ours for
the paper's convention).

ISO 2631-1 weighting
--------------------
:func:`wk_analog` is the standard's (Annex A) frequency weighting ``Wk`` for
vertical whole-body vibration, the product of

* band limiting: 2nd-order Butterworth high pass at f1 = 0.4 Hz and low pass
  at f2 = 100 Hz (Q = 1/sqrt(2));
* acceleration-velocity transition: ``(1 + p/w3) / (1 + p/(Q4 w4) + p^2/w4^2)``,
  f3 = f4 = 12.5 Hz, Q4 = 0.63;
* upward step: ``(1 + p/(Q5 w5) + p^2/w5^2) / (1 + p/(Q6 w6) + p^2/w6^2) *
  w5^2/w6^2``, f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91.

Its gain is 0.482 at 1 Hz, 1.054 at 6.31 Hz and 0.636 at 20 Hz.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy import integrate, signal

from halfcar_mj.errors import ParameterError

#: Number of Table-1 states and of actuators.
N_STATES: int = 8
N_INPUTS: int = 2

#: ISO 2631-1 Wk parameters (frequencies in Hz).
WK_PARAMS: dict[str, float] = {
    "f1": 0.4, "f2": 100.0, "q1": 1.0 / math.sqrt(2.0), "q2": 1.0 / math.sqrt(2.0),
    "f3": 12.5, "f4": 12.5, "q4": 0.63, "f5": 2.37, "q5": 0.91, "f6": 3.35, "q6": 0.91,
}
#: Lowest sampling rate :func:`wk_filter` accepts, Hz (4 x f4 = 12.5 Hz).
WK_MIN_FS: float = 50.0
#: Sampling rates at or below this (2 x f2, Hz) drop the 100 Hz band-limit low pass.
WK_LOWPASS_MIN_FS: float = 2.0 * WK_PARAMS["f2"]


# --------------------------------------------------------------------------- checks


def _array(name: str, value: Any, unit: str, ndim: int | None = None,
           shape: tuple[int | None, ...] | None = None) -> np.ndarray:
    """``value`` as a finite float64 array of the given rank / shape, else ParameterError."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError(
            f"{name} must be an array of numbers in {unit}, got {type(value).__name__}"
        ) from None
    if shape is not None:
        ok = arr.ndim == len(shape) and all(
            want is None or want == got for want, got in zip(shape, arr.shape, strict=True)
        )
        if not ok:
            want_txt = "(" + ", ".join("N" if d is None else str(d) for d in shape)
            want_txt += ",)" if len(shape) == 1 else ")"
            raise ParameterError(f"{name} must have shape {want_txt}, found {arr.shape}")
    elif ndim is not None and arr.ndim != ndim:
        raise ParameterError(f"{name} must be a {ndim}-D array in {unit}, found shape "
                             f"{arr.shape}")
    if arr.size == 0:
        raise ParameterError(f"{name} must not be empty, found shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be finite, found a nan or inf value")
    return arr


def _positive(name: str, value: Any, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(f"{name} must be a number > 0 in {unit}, got {value!r}")
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise ParameterError(f"{name} must be a finite number > 0 in {unit}, got {value!r}")
    return v


def _weights(Q: Any, R: Any) -> tuple[np.ndarray, np.ndarray]:
    q_mat = _array("Q", Q, "weight units", shape=(N_STATES, N_STATES))
    r_mat = _array("R", R, "1/N^2", shape=(N_INPUTS, N_INPUTS))
    return q_mat, r_mat


# --------------------------------------------------------------------------- cost


def cost_integrand(x: Any, u: Any, Q: Any, R: Any) -> np.ndarray:
    """The LQ cost integrand ``x'Qx + u'Ru`` at every sample.

    Parameters
    ----------
    x : array_like, shape (N, 8)
        Table-1 states (m, m/s).
    u : array_like, shape (N, 2)
        Actuator forces, N.
    Q : array_like, shape (8, 8)
        State weight (units so that ``x'Qx`` matches ``u'Ru``).
    R : array_like, shape (2, 2)
        Input weight, 1/N^2 per cost unit.

    Returns
    -------
    numpy.ndarray, shape (N,)
        Integrand in cost units per s (the cost ``J`` is its time integral).
    """
    q_mat, r_mat = _weights(Q, R)
    xa = _array("x", x, "m, m/s", shape=(None, N_STATES))
    ua = _array("u", u, "N", shape=(xa.shape[0], N_INPUTS))
    return (np.einsum("ni,ij,nj->n", xa, q_mat, xa) + np.einsum("ni,ij,nj->n", ua, r_mat, ua))


def cost(t: Any, x: Any, u: Any, Q: Any, R: Any) -> float:
    """LQ cost ``J = integral of (x'Qx + u'Ru) dt`` by the trapezoidal rule.

    No 1/2 factor (see the module notes): the seed paper's eq. (16) value is
    half of this.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times in s, N >= 2, increasing.
    x : array_like, shape (N, 8)
        Table-1 states (m, m/s).
    u : array_like, shape (N, 2)
        Actuator forces, N.
    Q : array_like, shape (8, 8)
        State weight.
    R : array_like, shape (2, 2)
        Input weight.

    Returns
    -------
    float
        The cost over ``[t[0], t[-1]]``, cost units (integrand units x s).
    """
    ta = _times(t)
    xa = _array("x", x, "m, m/s", shape=(ta.size, N_STATES))
    return float(integrate.trapezoid(cost_integrand(xa, u, Q, R), ta))


def _times(t: Any) -> np.ndarray:
    ta = _array("t", t, "s", shape=(None,))
    if ta.size < 2:
        raise ParameterError(f"t must hold at least 2 samples, found {ta.size}")
    if np.any(np.diff(ta) <= 0.0):
        raise ParameterError("t must be strictly increasing, found a non-increasing step")
    return ta


# --------------------------------------------------------------------------- ISO 2631-1


def _wk_zpk(params: dict[str, float], lowpass: bool) -> tuple[np.ndarray, np.ndarray, float]:
    """Analog Wk zeros, poles (rad/s) and gain from corner frequencies in Hz."""
    w = {key: 2.0 * math.pi * val for key, val in params.items() if key.startswith("f")}

    def quad(omega: float, q: float) -> np.ndarray:
        return np.roots([1.0, omega / q, omega * omega])

    zeros = [np.zeros(2), np.array([-w["f3"]]), quad(w["f5"], params["q5"])]
    poles = [quad(w["f1"], params["q1"]), quad(w["f4"], params["q4"]),
             quad(w["f6"], params["q6"])]
    gain = w["f4"] ** 2 / w["f3"]
    if lowpass:
        poles.append(quad(w["f2"], params["q2"]))
        gain *= w["f2"] ** 2
    return np.concatenate(zeros), np.concatenate(poles), gain


def wk_analog() -> tuple[np.ndarray, np.ndarray]:
    """ISO 2631-1 Wk weighting as an analog transfer function in s (rad/s).

    Returns
    -------
    b, a : numpy.ndarray
        Numerator and denominator polynomial coefficients in ``s``, highest
        power first (``scipy.signal.freqs`` convention). The weighting is
        dimensionless (weighted acceleration over acceleration).
    """
    z, p, k = _wk_zpk(WK_PARAMS, lowpass=True)
    b, a = signal.zpk2tf(z, p, k)
    return np.real(b), np.real(a)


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
    fa = _array("f", f, "Hz")
    if np.any(fa < 0.0):
        raise ParameterError("f must be >= 0 Hz, found a negative frequency")
    b, a = wk_analog()
    _, h = signal.freqs(b, a, worN=2.0 * np.pi * np.atleast_1d(fa).ravel())
    gain = np.abs(h).reshape(fa.shape)
    return float(gain) if gain.ndim == 0 else gain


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
        ``scipy.signal.sosfilt`` sections.
    """
    fs = _positive("fs", fs, "Hz")
    if fs < WK_MIN_FS:
        raise ParameterError(f"fs must be >= {WK_MIN_FS:g} Hz for the ISO 2631-1 Wk "
                             f"weighting, got {fs:g}")
    lowpass = fs > WK_LOWPASS_MIN_FS
    warped = dict(WK_PARAMS)
    for key in ("f1", "f2", "f3", "f4", "f5", "f6"):
        if key != "f2" or lowpass:  # f2 is unused (and may be >= fs/2) without the low pass
            warped[key] = fs / math.pi * math.tan(math.pi * WK_PARAMS[key] / fs)
    z, p, k = _wk_zpk(warped, lowpass=lowpass)
    zd, pd, kd = signal.bilinear_zpk(z, p, k, fs)
    return signal.zpk2sos(zd, pd, kd)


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
    sos = wk_sos(fs)
    aa = _array("a", a, "m/s^2", shape=(None,))
    return signal.sosfilt(sos, aa)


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
    aw = wk_filter(a, fs) if weighted else _array("a", a, "m/s^2", shape=(None,))
    return float(integrate.trapezoid(aw**4, dx=1.0 / fs) ** 0.25)


# --------------------------------------------------------------------------- basic


def rms(y: Any, axis: int = 0) -> Any:
    """Root mean square over samples, ``sqrt(mean(y^2))``.

    Parameters
    ----------
    y : array_like
        Uniformly sampled signal, any unit.
    axis : int, optional
        Sample axis (default 0).

    Returns
    -------
    float or numpy.ndarray
        RMS in the unit of ``y``; a float for 1-D input, one value per column
        for (N, k) input.
    """
    ya = _array("y", y, "signal units")
    out = np.sqrt(np.mean(ya**2, axis=axis))
    return float(out) if np.ndim(out) == 0 else out


def peak(y: Any, axis: int = 0) -> Any:
    """Largest absolute value, ``max |y|``.

    Parameters
    ----------
    y : array_like
        Signal, any unit.
    axis : int, optional
        Sample axis (default 0).

    Returns
    -------
    float or numpy.ndarray
        Peak in the unit of ``y``; a float for 1-D input, one value per column
        for (N, k) input.
    """
    ya = _array("y", y, "signal units")
    out = np.max(np.abs(ya), axis=axis)
    return float(out) if np.ndim(out) == 0 else out


def settling_time(t: Any, y: Any, band: float = 0.02, reference: float | None = None,
                  atol: float = 0.0) -> float:
    """Time after which ``|y|`` stays within ``band * reference`` to the end of the record.

    ``y`` is a deviation from its target (the package's displacements are
    measured from equilibrium, so the target is 0); subtract the target first
    otherwise. The threshold is ``band * |reference|``, by default
    ``band * max|y|`` (the 2 % settling time). The crossing out of the last
    excursion is placed by linear interpolation between the last sample outside
    the band and the next one, so the result is not quantised to the sampling.

    ``atol`` is an absolute floor under the band: the threshold is
    ``max(band * |reference|, atol)``. Without it a signal that is only
    rounding noise (a car at rest on a flat road, ``|y| ~ 1e-16``) has a
    relative band of the same noise and is reported as never settling; with it,
    a signal that never leaves the floor settles at 0.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times in s, increasing.
    y : array_like, shape (N,)
        Signal, any unit.
    band : float, optional
        Band as a fraction of the reference, > 0 (default 0.02).
    reference : float or None, optional
        Reference amplitude in the unit of ``y``; ``None`` uses ``max|y|``.
    atol : float, optional
        Absolute floor of the threshold in the unit of ``y``, >= 0 (default 0:
        purely relative band). :func:`summary` uses :data:`SETTLING_ATOL`.

    Returns
    -------
    float
        Settling time in s, measured from ``t[0]``. 0 if ``|y|`` never leaves
        the band (including an all-zero signal, and any signal within
        ``atol``); ``inf`` if the last sample is still outside it (not settled
        within the record).
    """
    ta = _times(t)
    ya = _array("y", y, "signal units", shape=(ta.size,))
    band = _positive("band", band, "fraction of the reference")
    if reference is None:
        ref = float(np.max(np.abs(ya)))
    else:
        if isinstance(reference, bool) or not isinstance(
            reference, (int, float, np.integer, np.floating)
        ) or not math.isfinite(float(reference)):
            raise ParameterError(f"reference must be a finite number or None, got {reference!r}")
        ref = abs(float(reference))
    if isinstance(atol, bool) or not isinstance(atol, (int, float, np.integer, np.floating)) \
            or not (math.isfinite(float(atol)) and float(atol) >= 0.0):
        raise ParameterError(f"atol must be a finite number >= 0 in the unit of y, got {atol!r}")
    threshold = max(band * ref, float(atol))
    mag = np.abs(ya)
    outside = np.flatnonzero(mag > threshold)
    if outside.size == 0:
        return 0.0
    last = int(outside[-1])
    if last == ta.size - 1:
        return math.inf
    y0, y1 = mag[last], mag[last + 1]
    frac = (y0 - threshold) / (y0 - y1)  # y0 > threshold >= y1
    return float(ta[last] + frac * (ta[last + 1] - ta[last]) - ta[0])


# --------------------------------------------------------------------------- summary

#: Absolute floors of the :func:`summary` settling times: 1 um of bounce z_c (m) and
#: 1 urad of pitch phi (rad). Far below any motion that matters for ride (the 2 %
#: band of a 1 cm bounce is 200 um) and far above floating-point noise (~1e-16), so
#: a body that never moves more than this settles at 0 instead of ``inf``.
SETTLING_ATOL: dict[str, float] = {"z_c": 1e-6, "phi": 1e-6}

#: Unit of every :func:`summary` key, in output order.
METRIC_UNITS: dict[str, str] = {
    "J": "cost units",
    "peak_z_c": "m",
    "rms_z_c": "m",
    "peak_phi": "rad",
    "rms_phi": "rad",
    "rms_z_c_acc": "m/s^2",
    "rms_phi_acc": "rad/s^2",
    "iso2631_awk": "m/s^2",
    "iso2631_vdv": "m/s^1.75",
    "peak_travel_front": "m",
    "peak_travel_rear": "m",
    "rms_dtl_front": "1",
    "rms_dtl_rear": "1",
    "time_off_ground_front": "s",
    "time_off_ground_rear": "s",
    "peak_u_front": "N",
    "peak_u_rear": "N",
    "rms_u_front": "N",
    "rms_u_rear": "N",
    "energy_front": "J",
    "energy_rear": "J",
    "mean_power": "W",
    "settling_time_z_c": "s",
    "settling_time_phi": "s",
}

#: One-line meaning of every :func:`summary` key.
METRIC_DESCRIPTIONS: dict[str, str] = {
    "J": "LQ cost integral of x'Qx + u'Ru dt (no 1/2 factor)",
    "peak_z_c": "peak |body bounce z_c| at the CG",
    "rms_z_c": "RMS body bounce z_c at the CG",
    "peak_phi": "peak |body pitch phi|",
    "rms_phi": "RMS body pitch phi",
    "rms_z_c_acc": "RMS body vertical acceleration at the CG (unweighted)",
    "rms_phi_acc": "RMS body pitch acceleration",
    "iso2631_awk": "ISO 2631-1 Wk-weighted RMS vertical acceleration at the CG",
    "iso2631_vdv": "ISO 2631-1 vibration dose value of the Wk-weighted CG acceleration",
    "peak_travel_front": "peak |front suspension deflection x1|",
    "peak_travel_rear": "peak |rear suspension deflection x2|",
    "rms_dtl_front": "RMS front dynamic tire load over static load",
    "rms_dtl_rear": "RMS rear dynamic tire load over static load",
    "time_off_ground_front": "time the front wheel is off the ground",
    "time_off_ground_rear": "time the rear wheel is off the ground",
    "peak_u_front": "peak |front actuator force|",
    "peak_u_rear": "peak |rear actuator force|",
    "rms_u_front": "RMS front actuator force",
    "rms_u_rear": "RMS rear actuator force",
    "energy_front": "front actuator energy, integral of |power| dt",
    "energy_rear": "rear actuator energy, integral of |power| dt",
    "mean_power": "mean total actuator power, (energy_front + energy_rear) / duration",
    "settling_time_z_c": "2 % settling time of z_c from the start, band at least "
                         "1e-6 m (inf if not settled)",
    "settling_time_phi": "2 % settling time of phi from the start, band at least "
                         "1e-6 rad (inf if not settled)",
}


def _field(result: Any, name: str) -> Any:
    try:
        return getattr(result, name)
    except AttributeError:
        raise ParameterError(f"result must have attribute {name!r}, found none") from None


def summary(result: Any, Q: Any, R: Any) -> dict[str, float]:
    """Every scalar metric of one simulation result.

    Parameters
    ----------
    result : SimResult or any object with the attributes below
        ``t`` (N,) s, uniformly sampled; ``x`` (N, 8) Table-1 states (m, m/s);
        ``u`` (N, 2) applied actuator forces, N; ``z_c``, ``phi`` (N,) body
        bounce (m) and pitch (rad); ``z_c_acc`` (N,) body vertical acceleration
        at the CG, m/s^2; ``phi_acc`` (N,) pitch acceleration, rad/s^2;
        ``tire_load`` (N, 2) total tire normal load, N; ``static_tire_load``
        (2,) N, > 0; ``wheel_off_ground`` (N, 2) bool; ``actuator_power``
        (N, 2) W. Column 0 is front, column 1 rear. The sample interval is
        taken from ``t`` (checked uniform), so a record logged at a lower rate
        than the physics step ``dt`` is still handled correctly.
    Q : array_like, shape (8, 8)
        State weight of the cost.
    R : array_like, shape (2, 2)
        Input weight of the cost.

    Returns
    -------
    dict[str, float]
        Keys in this order (plain Python floats):

        =====================  ========  ===============================================
        key                    unit      meaning
        =====================  ========  ===============================================
        J                      cost      ``integral (x'Qx + u'Ru) dt``, trapezoidal, no 1/2
        peak_z_c, rms_z_c      m         peak ``|z_c|`` and RMS of body bounce at the CG
        peak_phi, rms_phi      rad       peak ``|phi|`` and RMS of body pitch
        rms_z_c_acc            m/s^2     RMS of ``z_c_acc`` (unweighted)
        rms_phi_acc            rad/s^2   RMS of ``phi_acc``
        iso2631_awk            m/s^2     Wk-weighted RMS of ``z_c_acc`` (ISO 2631-1)
        iso2631_vdv            m/s^1.75  VDV of the Wk-weighted ``z_c_acc``
        peak_travel_front      m         ``max |x1|``, front suspension deflection
        peak_travel_rear       m         ``max |x2|``, rear suspension deflection
        rms_dtl_front / _rear  1         RMS of ``(tire_load - static) / static``
        time_off_ground_*      s         off-ground samples x sample interval
        peak_u_front / _rear   N         ``max |u|`` per actuator
        rms_u_front / _rear    N         RMS force per actuator
        energy_front / _rear   J         ``integral |power| dt``, trapezoidal
        mean_power             W         ``(energy_front + energy_rear) / duration``
        settling_time_z_c      s         2 % settling time of ``z_c`` from ``t[0]``,
                                         band at least 1e-6 m (:data:`SETTLING_ATOL`)
        settling_time_phi      s         2 % settling time of ``phi`` from ``t[0]``,
                                         band at least 1e-6 rad
        =====================  ========  ===============================================

        The comfort metrics use the acceleration at the CG: no seat or driver
        position is modelled. Actuator energy counts absorbed power as spent
        too (``|power|``): an actuator without energy recovery pays for
        pushing and for braking alike, so this is the energy the actuators
        handle, not their net work. A settling time is ``inf`` when the signal
        is still outside its band at the end of the record (``json.dumps``
        writes it as ``Infinity``), and 0 when the signal never leaves the
        absolute floor :data:`SETTLING_ATOL` (a car left at rest on a flat
        road: otherwise its 2 % band would be 2 % of rounding noise).

    Raises
    ------
    ParameterError
        For a missing attribute, a wrong shape, non-uniform ``t``, or a sample
        rate below 50 Hz (the Wk weighting needs it).
    """
    t = _times(_field(result, "t"))
    n = t.size
    duration = float(t[-1] - t[0])
    h = duration / (n - 1)
    if np.max(np.abs(np.diff(t) - h)) > 1e-6 * h:
        raise ParameterError("result.t must be uniformly sampled, found a varying time step")
    fs = 1.0 / h

    def get(name: str, unit: str, shape: tuple[int | None, ...]) -> np.ndarray:
        return _array(f"result.{name}", _field(result, name), unit, shape=shape)

    x = get("x", "m, m/s", (n, N_STATES))
    u = get("u", "N", (n, N_INPUTS))
    z_c = get("z_c", "m", (n,))
    phi = get("phi", "rad", (n,))
    z_acc = get("z_c_acc", "m/s^2", (n,))
    phi_acc = get("phi_acc", "rad/s^2", (n,))
    load = get("tire_load", "N", (n, 2))
    static = get("static_tire_load", "N", (2,))
    if np.any(static <= 0.0):
        raise ParameterError(f"result.static_tire_load must be > 0 N, found {static.tolist()}")
    off = np.asarray(_field(result, "wheel_off_ground"))
    if off.shape != (n, 2):
        raise ParameterError(f"result.wheel_off_ground must have shape ({n}, 2), found "
                             f"{off.shape}")
    power = get("actuator_power", "W", (n, 2))

    dtl = (load - static) / static
    off_time = np.count_nonzero(off.astype(bool), axis=0) * h
    energy = integrate.trapezoid(np.abs(power), t, axis=0)
    out = {
        "J": cost(t, x, u, Q, R),
        "peak_z_c": peak(z_c),
        "rms_z_c": rms(z_c),
        "peak_phi": peak(phi),
        "rms_phi": rms(phi),
        "rms_z_c_acc": rms(z_acc),
        "rms_phi_acc": rms(phi_acc),
        "iso2631_awk": weighted_rms(z_acc, fs),
        "iso2631_vdv": vdv(z_acc, fs),
        "peak_travel_front": peak(x[:, 0]),
        "peak_travel_rear": peak(x[:, 1]),
        "rms_dtl_front": rms(dtl[:, 0]),
        "rms_dtl_rear": rms(dtl[:, 1]),
        "time_off_ground_front": off_time[0],
        "time_off_ground_rear": off_time[1],
        "peak_u_front": peak(u[:, 0]),
        "peak_u_rear": peak(u[:, 1]),
        "rms_u_front": rms(u[:, 0]),
        "rms_u_rear": rms(u[:, 1]),
        "energy_front": energy[0],
        "energy_rear": energy[1],
        "mean_power": (energy[0] + energy[1]) / duration,
        "settling_time_z_c": settling_time(t, z_c, atol=SETTLING_ATOL["z_c"]),
        "settling_time_phi": settling_time(t, phi, atol=SETTLING_ATOL["phi"]),
    }
    return {key: float(out[key]) for key in METRIC_UNITS}
