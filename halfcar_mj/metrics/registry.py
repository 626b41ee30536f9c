"""The metric registry: every scalar metric once, with its unit, meaning and function.

:func:`metric_specs` expands the families below for one vehicle (its corner
names and whether its body pitches and rolls) into :class:`Metric` entries;
:func:`~halfcar_mj.metrics.summary`, :data:`METRIC_UNITS`,
:data:`METRIC_DESCRIPTIONS`, :func:`metric_units` and the table in the
``summary`` docstring all come from them. A per-corner metric's key is the
family name plus ``_<corner>`` (``peak_travel_front``,
``rms_dtl_rear_left``), or the bare family name for the quarter car, whose one
corner is named ``""`` (``peak_travel``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from halfcar_mj import _checks
from halfcar_mj.cost import cost
from halfcar_mj.errors import ParameterError
from halfcar_mj.metrics import iso2631
from halfcar_mj.metrics.basic import peak, rms, settling_time

#: Absolute floors of the summary's settling times: 1 um of bounce z_c (m), 1 urad of
#: pitch phi and of roll (rad). Far below any motion that matters for ride (the 2 %
#: band of a 1 cm bounce is 200 um) and far above floating-point noise (~1e-16), so
#: a body that never moves more than this settles at 0 instead of ``inf``.
SETTLING_ATOL: dict[str, float] = {"z_c": 1e-6, "phi": 1e-6, "roll": 1e-6}

#: Corner names of the pitch car, whose keys :data:`METRIC_UNITS` lists.
PITCH_CORNERS: tuple[str, ...] = ("front", "rear")


@dataclass(frozen=True)
class Signals:
    """The checked arrays of one run that the metric functions read.

    Parameters
    ----------
    t : numpy.ndarray, shape (N,)
        Sample times, s, uniform.
    h : float
        Sample interval, s.
    e : numpy.ndarray, shape (N, 4 n_c)
        Cost vector (:func:`halfcar_mj.cost.cost_vector`).
    u : numpy.ndarray, shape (N, n_c)
        Applied actuator forces, N.
    W, R : numpy.ndarray
        Cost weights of ``e`` and ``u``.
    z_c, z_c_acc : numpy.ndarray, shape (N,)
        Bounce at the CG (m) and its acceleration (m/s^2).
    phi, phi_acc : numpy.ndarray or None
        Pitch (rad) and pitch acceleration (rad/s^2); None without pitch.
    roll, roll_rate, roll_acc : numpy.ndarray or None
        Roll (rad), roll rate (rad/s), roll acceleration (rad/s^2); None without roll.
    travel : numpy.ndarray, shape (N, n_c)
        Suspension deflection per corner, m.
    dtl : numpy.ndarray, shape (N, n_c)
        Dynamic tire load over static load, 1.
    off : numpy.ndarray, shape (N, n_c)
        Wheel off the ground, bool.
    energy : numpy.ndarray, shape (n_c,)
        Actuator energy ``integral |power| dt`` per corner, J.
    wk_z_c_acc : numpy.ndarray or None
        ``z_c_acc`` with the ISO 2631-1 Wk weighting, m/s^2 (None: not filtered
        yet; the metrics then filter it themselves, see :func:`weighted`).
    we_phi_acc, we_roll_acc : numpy.ndarray or None
        ``phi_acc`` and ``roll_acc`` with the We weighting, rad/s^2 (None: not
        filtered yet, or no pitch / roll).
    """

    t: np.ndarray
    h: float
    e: np.ndarray
    u: np.ndarray
    W: np.ndarray
    R: np.ndarray
    z_c: np.ndarray
    z_c_acc: np.ndarray
    phi: np.ndarray | None
    phi_acc: np.ndarray | None
    roll: np.ndarray | None
    roll_rate: np.ndarray | None
    roll_acc: np.ndarray | None
    travel: np.ndarray
    dtl: np.ndarray
    off: np.ndarray
    energy: np.ndarray
    wk_z_c_acc: np.ndarray | None = None
    we_phi_acc: np.ndarray | None = None
    we_roll_acc: np.ndarray | None = None

    @property
    def fs(self) -> float:
        """Sampling rate 1/h, Hz."""
        return 1.0 / self.h

    @property
    def duration(self) -> float:
        """Record length t[-1] - t[0], s."""
        return float(self.t[-1] - self.t[0])


@dataclass(frozen=True)
class Metric:
    """One scalar metric of a run.

    Parameters
    ----------
    name : str
        Key in the summary dict.
    unit : str
        Unit of the value.
    description : str
        One-line meaning.
    function : callable
        ``function(signals) -> float`` on a :class:`Signals`.
    """

    name: str
    unit: str
    description: str
    function: Callable[[Signals], float]


@dataclass(frozen=True)
class _Family:
    name: str
    unit: str
    description: str  # "{corner}" is replaced by "front " / "" / "rear left "
    table: str  # the docstring table's formula column
    function: Callable[..., float]  # (signals) or (signals, corner index)
    per_corner: bool = False
    needs: str | None = None  # "pitch" or "roll"


#: The weighted signals of :class:`Signals`: field -> (source field, ISO 2631-1 weighting).
WEIGHTED: dict[str, tuple[str, str]] = {"wk_z_c_acc": ("z_c_acc", "Wk"),
                                        "we_phi_acc": ("phi_acc", "We"),
                                        "we_roll_acc": ("roll_acc", "We")}


def weighted(s: Signals, field: str) -> np.ndarray:
    """A frequency-weighted signal of a run: the filtered one it carries, else filtered here.

    Parameters
    ----------
    s : Signals
        The run's signals.
    field : str
        One of :data:`WEIGHTED` (``"wk_z_c_acc"``, ``"we_phi_acc"``, ``"we_roll_acc"``).

    Returns
    -------
    numpy.ndarray, shape (N,)
        The weighted acceleration, m/s^2 (Wk) or rad/s^2 (We).
    """
    given = getattr(s, field)
    if given is not None:
        return given
    source, name = WEIGHTED[field]
    return iso2631.filter_batch(name, s.fs, [getattr(s, source)])[0]


def _awv(s: Signals) -> float:
    return iso2631.point_vibration_total(
        rms(weighted(s, "wk_z_c_acc")),
        None if s.phi_acc is None else rms(weighted(s, "we_phi_acc")),
        None if s.roll_acc is None else rms(weighted(s, "we_roll_acc")))


_FAMILIES: tuple[_Family, ...] = (
    _Family("J", "cost units", "LQ cost integral of e'We + u'Ru dt (no 1/2 factor)",
            "``integral (e'We + u'Ru) dt``, trapezoidal, no 1/2",
            lambda s: cost(s.t, s.e, s.u, s.W, s.R)),
    _Family("peak_z_c", "m", "peak |body bounce z_c| at the CG", "peak ``|z_c|``",
            lambda s: peak(s.z_c)),
    _Family("rms_z_c", "m", "RMS body bounce z_c at the CG", "RMS of ``z_c``",
            lambda s: rms(s.z_c)),
    _Family("peak_phi", "rad", "peak |body pitch phi|", "peak ``|phi|``",
            lambda s: peak(s.phi), needs="pitch"),
    _Family("rms_phi", "rad", "RMS body pitch phi", "RMS of ``phi``",
            lambda s: rms(s.phi), needs="pitch"),
    _Family("peak_roll", "rad", "peak |body roll| (+ left side up)", "peak ``|roll|``",
            lambda s: peak(s.roll), needs="roll"),
    _Family("rms_roll", "rad", "RMS body roll", "RMS of ``roll``",
            lambda s: rms(s.roll), needs="roll"),
    _Family("rms_z_c_acc", "m/s^2", "RMS body vertical acceleration at the CG (unweighted)",
            "RMS of ``z_c_acc``", lambda s: rms(s.z_c_acc)),
    _Family("rms_phi_acc", "rad/s^2", "RMS body pitch acceleration", "RMS of ``phi_acc``",
            lambda s: rms(s.phi_acc), needs="pitch"),
    _Family("rms_roll_rate", "rad/s", "RMS body roll rate", "RMS of the roll rate",
            lambda s: rms(s.roll_rate), needs="roll"),
    _Family("rms_roll_acc", "rad/s^2", "RMS body roll acceleration", "RMS of ``roll_acc``",
            lambda s: rms(s.roll_acc), needs="roll"),
    _Family("iso2631_awk", "m/s^2", "ISO 2631-1 Wk-weighted RMS vertical acceleration at the CG",
            "Wk-weighted RMS of ``z_c_acc``", lambda s: rms(weighted(s, "wk_z_c_acc"))),
    _Family("iso2631_vdv", "m/s^1.75",
            "ISO 2631-1 vibration dose value of the Wk-weighted CG acceleration",
            "VDV of the Wk-weighted ``z_c_acc``",
            lambda s: iso2631._vdv_of(weighted(s, "wk_z_c_acc"), s.fs)),
    _Family("iso2631_awe_pitch", "rad/s^2",
            "ISO 2631-1 We-weighted RMS pitch acceleration", "We-weighted RMS of ``phi_acc``",
            lambda s: rms(weighted(s, "we_phi_acc")), needs="pitch"),
    _Family("iso2631_awe_roll", "rad/s^2",
            "ISO 2631-1 We-weighted RMS roll acceleration", "We-weighted RMS of ``roll_acc``",
            lambda s: rms(weighted(s, "we_roll_acc")), needs="roll"),
    _Family("iso2631_av", "m/s^2",
            "ISO 2631-1 point vibration total value at the CG over z, pitch and roll "
            "(k = 1, 0.40, 0.63 m/rad)",
            "``sqrt(awk^2 + (0.40 awe_pitch)^2 + (0.63 awe_roll)^2)``", _awv),
    _Family("peak_travel", "m", "peak |{corner}suspension deflection|",
            "``max |travel|`` per corner", lambda s, i: peak(s.travel[:, i]), per_corner=True),
    _Family("rms_dtl", "1", "RMS {corner}dynamic tire load over static load",
            "RMS of ``(tire_load - static) / static``", lambda s, i: rms(s.dtl[:, i]),
            per_corner=True),
    _Family("time_off_ground", "s", "time the {corner}wheel is off the ground",
            "off-ground samples x sample interval",
            lambda s, i: np.count_nonzero(s.off[:, i]) * s.h, per_corner=True),
    _Family("peak_u", "N", "peak |{corner}actuator force|", "``max |u|`` per actuator",
            lambda s, i: peak(s.u[:, i]), per_corner=True),
    _Family("rms_u", "N", "RMS {corner}actuator force", "RMS force per actuator",
            lambda s, i: rms(s.u[:, i]), per_corner=True),
    _Family("energy", "J", "{corner}actuator energy, integral of |power| dt",
            "``integral |power| dt``, trapezoidal", lambda s, i: s.energy[i], per_corner=True),
    _Family("mean_power", "W", "mean total actuator power, sum of the energies / duration",
            "sum of the energies / duration", lambda s: float(np.sum(s.energy)) / s.duration),
    _Family("settling_time_z_c", "s", "2 % settling time of z_c from the start, band at least "
            "1e-6 m (inf if not settled in the record)",
            "2 % settling time of ``z_c`` from ``t[0]``",
            lambda s: settling_time(s.t, s.z_c, atol=SETTLING_ATOL["z_c"])),
    _Family("settling_time_phi", "s", "2 % settling time of phi from the start, band at least "
            "1e-6 rad (inf if not settled in the record)",
            "2 % settling time of ``phi`` from ``t[0]``",
            lambda s: settling_time(s.t, s.phi, atol=SETTLING_ATOL["phi"]), needs="pitch"),
    _Family("settling_time_roll", "s", "2 % settling time of roll from the start, band at "
            "least 1e-6 rad (inf if not settled in the record)",
            "2 % settling time of ``roll`` from ``t[0]``",
            lambda s: settling_time(s.t, s.roll, atol=SETTLING_ATOL["roll"]), needs="roll"),
)


def corner_key(name: str, corner: str) -> str:
    """Key of a per-corner metric: ``name_corner``, or ``name`` for the corner ``""``.

    Parameters
    ----------
    name : str
        Family name (``"peak_travel"``).
    corner : str
        Corner name (``"front_left"``; ``""`` for the quarter car).

    Returns
    -------
    str
        The summary key.
    """
    return f"{name}_{corner}" if corner else name


def _corners(corners: Any) -> tuple[str, ...]:
    if isinstance(corners, str) or not isinstance(corners, Sequence) or not corners or \
            not all(isinstance(c, str) for c in corners) or len(set(corners)) != len(corners):
        raise ParameterError(f"corners must be a non-empty sequence of distinct corner "
                             f"names, got {_checks.show(corners)}")
    if len(corners) > 1 and "" in corners:
        raise ParameterError(f"corners may be unnamed ('') only for a one-corner vehicle, "
                             f"got {_checks.show(tuple(corners))}")
    return tuple(corners)


def _bind(fam: _Family, i: int) -> Callable[[Signals], float]:
    return lambda s: fam.function(s, i)


def metric_specs(corners: Sequence[str], has_pitch: bool, has_roll: bool) -> tuple[Metric, ...]:
    """The metrics of one vehicle, in summary order.

    Parameters
    ----------
    corners : sequence of str
        Corner names in actuator order (``("front", "rear")``; ``("",)`` for
        the quarter car).
    has_pitch : bool
        The body pitches (adds the ``phi`` metrics and ``iso2631_awe_pitch``).
    has_roll : bool
        The body rolls (adds the roll metrics and ``iso2631_awe_roll``).

    Returns
    -------
    tuple of Metric
        One entry per summary key.
    """
    names = _corners(corners)
    pitch = _checks.boolean("has_pitch", has_pitch)
    roll = _checks.boolean("has_roll", has_roll)
    out: list[Metric] = []
    for fam in _FAMILIES:
        if (fam.needs == "pitch" and not pitch) or (fam.needs == "roll" and not roll):
            continue
        if not fam.per_corner:
            out.append(Metric(fam.name, fam.unit, fam.description, fam.function))
            continue
        for i, c in enumerate(names):
            text = fam.description.format(corner=c.replace("_", " ") + " " if c else "")
            out.append(Metric(corner_key(fam.name, c), fam.unit, text, _bind(fam, i)))
    return tuple(out)


def metrics_for(layout: Any) -> tuple[Metric, ...]:
    """The metrics of the vehicle a layout describes (:func:`metric_specs`).

    Parameters
    ----------
    layout : halfcar_mj.vehicles.Layout or any object with ``corners`` and ``body_dofs``
        ``corners`` the corner names, ``body_dofs`` a subset of
        ("z", "pitch", "roll").

    Returns
    -------
    tuple of Metric
        One entry per summary key.
    """
    try:
        corners = getattr(layout, "corner_names", None) or layout.corners
        dofs = tuple(layout.body_dofs)
    except (AttributeError, TypeError):
        raise ParameterError(f"layout must have 'corners' and 'body_dofs', got "
                             f"{_checks.show(layout)}") from None
    return metric_specs(corners, "pitch" in dofs, "roll" in dofs)


def metric_units(layout: Any) -> dict[str, str]:
    """Unit of every summary key of the vehicle a layout describes, in summary order.

    Parameters
    ----------
    layout : halfcar_mj.vehicles.Layout or any object with ``corners`` and ``body_dofs``
        The vehicle (see :func:`metrics_for`).

    Returns
    -------
    dict of str to str
        Key -> unit.
    """
    return {m.name: m.unit for m in metrics_for(layout)}


def metric_descriptions(layout: Any) -> dict[str, str]:
    """One-line meaning of every summary key of the vehicle a layout describes.

    Parameters
    ----------
    layout : halfcar_mj.vehicles.Layout or any object with ``corners`` and ``body_dofs``
        The vehicle (see :func:`metrics_for`).

    Returns
    -------
    dict of str to str
        Key -> description.
    """
    return {m.name: m.description for m in metrics_for(layout)}


_PITCH = metric_specs(PITCH_CORNERS, True, False)
#: Unit of every summary key of the pitch car, in output order (backwards compatible).
METRIC_UNITS: dict[str, str] = {m.name: m.unit for m in _PITCH}
#: One-line meaning of every summary key of the pitch car.
METRIC_DESCRIPTIONS: dict[str, str] = {m.name: m.description for m in _PITCH}


def metric_table() -> str:
    """The family table of the ``summary`` docstring (reStructuredText), from the registry.

    Returns
    -------
    str
        One row per metric family: key (``_<corner>`` marks a per-corner key),
        unit, formula, and the vehicles it applies to.
    """
    rows = [("key", "unit", "meaning")]
    for fam in _FAMILIES:
        key = fam.name + ("_<corner>" if fam.per_corner else "")
        when = {"pitch": " (pitch)", "roll": " (roll)"}.get(fam.needs or "", "")
        rows.append((key, "cost" if fam.unit == "cost units" else fam.unit, fam.table + when))
    widths = [max(len(r[k]) for r in rows) for k in range(3)]
    rule = "  ".join("=" * w for w in widths)
    lines = [rule, "  ".join(c.ljust(w) for c, w in zip(rows[0], widths)).rstrip(), rule]
    lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows[1:]]
    lines.append(rule)
    return "\n".join(lines)
