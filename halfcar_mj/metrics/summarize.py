"""Every scalar metric of one simulation result, for any vehicle (:func:`summary`), or of many.

:func:`summaries` gives :func:`summary` of every result of a batch with one
ISO 2631-1 filter call per weighting and sampling rate over all the results'
signals (stacked), instead of a filter design and call per signal.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from halfcar_mj import _checks
from halfcar_mj.cost import cost_vector, times
from halfcar_mj.errors import ParameterError
from halfcar_mj.metrics import iso2631
from halfcar_mj.metrics._arrays import _array
from halfcar_mj.metrics.registry import (
    PITCH_CORNERS,
    WEIGHTED,
    Signals,
    metric_specs,
    metric_table,
)

#: Corner names by corner count, for a result without a layout (see :func:`summary`).
_DEFAULT_CORNERS = {1: ("",), 4: ("front_left", "front_right", "rear_left", "rear_right")}


def _field(result: Any, name: str) -> Any:
    try:
        return getattr(result, name)
    except AttributeError:
        raise ParameterError(f"result must have attribute {name!r}, found none") from None


def _vehicle(result: Any) -> tuple[tuple[str, ...], bool, bool, bool]:
    """(corners, has_pitch, has_roll, legacy) of a result."""
    layout = getattr(result, "layout", None)
    if layout is None and not hasattr(result, "travel"):
        # A pitch-car SimResult from before the vehicle family: Table 1 state x,
        # front/rear columns, pitch always present, no roll.
        _field(result, "phi")
        return PITCH_CORNERS, True, False, True
    phi, roll = _field(result, "phi"), _field(result, "roll")
    has_pitch, has_roll = phi is not None, roll is not None
    if layout is not None:
        corners = tuple(getattr(layout, "corner_names", None) or _field(layout, "corners"))
        dofs = getattr(layout, "body_dofs", None)
        if dofs is not None:
            for dof, present in (("pitch", has_pitch), ("roll", has_roll)):
                if (dof in dofs) != present:
                    field = "phi" if dof == "pitch" else "roll"
                    raise ParameterError(
                        f"result.{field} must be {'an array' if dof in dofs else 'None'} for "
                        f"a vehicle with body_dofs {tuple(dofs)}, got "
                        f"{'None' if not present else 'an array'}")
        return corners, has_pitch, has_roll, False
    n_c = np.shape(_field(result, "travel"))[-1] if np.ndim(result.travel) == 2 else 0
    if n_c == 2:
        if has_pitch == has_roll:
            raise ParameterError("a two-corner result without a layout must have exactly one "
                                 "of result.phi and result.roll, found "
                                 f"{'both' if has_pitch else 'neither'}")
        return (PITCH_CORNERS if has_pitch else ("left", "right")), has_pitch, has_roll, False
    if n_c not in _DEFAULT_CORNERS:
        raise ParameterError(f"result.travel must have shape (N, 1), (N, 2) or (N, 4), found "
                             f"{np.shape(result.travel)}")
    return _DEFAULT_CORNERS[n_c], has_pitch, has_roll, False


def _roll_rate(result: Any, n: int, corner_v: np.ndarray, has_pitch: bool) -> np.ndarray:
    """Roll rate from ``result.roll_rate``, else from the body-corner velocities.

    The corners of a rigid body move at ``v_i = z_c_dot - x_i theta_dot + y_i roll_dot``
    (small angles); a least-squares solve over the corners gives ``roll_dot``.
    """
    given = getattr(result, "roll_rate", None)
    if given is not None:
        return _array("result.roll_rate", given, "rad/s", shape=(n,))
    layout: Any = getattr(result, "layout", None)
    try:
        x = np.asarray(layout.corner_x, dtype=np.float64)
        y = np.asarray(layout.corner_y, dtype=np.float64)
    except (AttributeError, TypeError, ValueError):
        raise ParameterError("result.layout must have corner_x and corner_y (m) to derive "
                             "the roll rate, or the result must have roll_rate") from None
    n_c = corner_v.shape[1]
    if x.shape != (n_c,) or y.shape != (n_c,):
        raise ParameterError(f"result.layout.corner_x and corner_y must have shape ({n_c},), "
                             f"found {x.shape} and {y.shape}")
    cols = [np.ones(n_c)] + ([-x] if has_pitch else []) + [y]
    geom = np.column_stack(cols)
    if np.linalg.matrix_rank(geom) < geom.shape[1]:
        raise ParameterError("result.layout corner positions do not determine the roll rate "
                             f"(corner_y = {_checks.show(y)})")
    sol, *_ = np.linalg.lstsq(geom, corner_v.T, rcond=None)
    return sol[-1]


def signals(result: Any, W: Any, R: Any) -> tuple[Signals, tuple[str, ...], bool, bool]:
    """The checked :class:`~halfcar_mj.metrics.registry.Signals` of a result.

    Parameters
    ----------
    result : SimResult or any object with the attributes :func:`summary` lists
        The run.
    W : array_like, shape (4 n_c, 4 n_c)
        Weight of the cost vector.
    R : array_like, shape (n_c, n_c)
        Weight of the forces.

    Returns
    -------
    signals : Signals
        The arrays the metric functions read.
    corners : tuple of str
        Corner names.
    has_pitch, has_roll : bool
        Whether the body pitches / rolls.
    """
    from scipy import integrate  # lazy: scipy.integrate costs ~0.5 s to import
    t = times(_field(result, "t"))
    n = t.size
    h = float(t[-1] - t[0]) / (n - 1)
    if np.max(np.abs(np.diff(t) - h)) > 1e-6 * h:
        raise ParameterError("result.t must be uniformly sampled, found a varying time step")
    corners, has_pitch, has_roll, legacy = _vehicle(result)
    n_c = len(corners)

    def get(name: str, unit: str, shape: tuple[int | None, ...]) -> np.ndarray:
        return _array(f"result.{name}", _field(result, name), unit, shape=shape)

    e = cost_vector(result)
    if e.shape != (n, 4 * n_c):
        raise ParameterError(f"the cost vector of result must have shape ({n}, {4 * n_c}) for "
                             f"{n_c} corners, found {e.shape}")
    travel = e[:, :n_c] if legacy else get("travel", "m", (n, n_c))
    u = get("u", "N", (n, n_c))
    load = get("tire_load", "N", (n, n_c))
    static = get("static_tire_load", "N", (n_c,))
    if np.any(static <= 0.0):
        raise ParameterError(f"result.static_tire_load must be > 0 N, found {static.tolist()}")
    off = np.asarray(_field(result, "wheel_off_ground"))
    if off.shape != (n, n_c):
        raise ParameterError(f"result.wheel_off_ground must have shape ({n}, {n_c}), found "
                             f"{off.shape}")
    power = get("actuator_power", "W", (n, n_c))
    roll = roll_acc = roll_rate = None
    if has_roll:
        roll = get("roll", "rad", (n,))
        roll_acc = get("roll_acc", "rad/s^2", (n,))
        roll_rate = _roll_rate(result, n, e[:, 2 * n_c:3 * n_c], has_pitch)
    sig = Signals(
        t=t, h=h, e=e, u=u, W=W, R=R,
        z_c=get("z_c", "m", (n,)), z_c_acc=get("z_c_acc", "m/s^2", (n,)),
        phi=get("phi", "rad", (n,)) if has_pitch else None,
        phi_acc=get("phi_acc", "rad/s^2", (n,)) if has_pitch else None,
        roll=roll, roll_rate=roll_rate, roll_acc=roll_acc,
        travel=travel, dtl=(load - static) / static, off=off.astype(bool),
        energy=integrate.trapezoid(np.abs(power), t, axis=0),
    )
    return sig, corners, has_pitch, has_roll


def summary(result: Any, W: Any, R: Any) -> dict[str, float]:
    """Every scalar metric of one simulation result, for any vehicle.

    Parameters
    ----------
    result : SimResult or any object with the attributes below
        ``t`` (N,) s, uniformly sampled (the interval is taken from ``t``, so a
        record logged below the physics rate is handled); ``layout`` with
        ``corners`` (names, actuator order) and ``body_dofs``; ``travel``,
        ``tire_deflection``, ``corner_velocity``, ``wheel_velocity`` (N, n_c)
        m, m, m/s, m/s (the cost vector, :func:`halfcar_mj.cost.cost_vector`);
        ``u`` (N, n_c) applied forces, N; ``z_c`` (N,) m and ``z_c_acc`` (N,)
        m/s^2 at the CG; ``phi``, ``phi_acc`` (rad, rad/s^2) or None without
        pitch; ``roll``, ``roll_acc`` or None without roll (the roll rate is
        ``roll_rate`` if the result has one, else it is solved from the
        body-corner velocities and ``layout.corner_x``, ``corner_y`` with the
        small-angle rigid-body relation ``v_i = z_c_dot - x_i theta_dot +
        y_i roll_dot``); ``tire_load`` (N, n_c) N; ``static_tire_load``
        (n_c,) N, > 0; ``wheel_off_ground`` (N, n_c) bool; ``actuator_power``
        (N, n_c) W. Without ``layout`` the corners follow from the shape of
        ``travel`` (1: ``""``, 2: front/rear with pitch or left/right with
        roll, 4: the full car's). A pitch-car result from before the vehicle
        family (no ``layout``, no ``travel``) is read from its Table 1 state
        ``x`` (N, 8) and front/rear columns.
    W : array_like, shape (4 n_c, 4 n_c)
        Weight of the cost vector (the Table 1 state weight Q for the pitch
        car), :func:`halfcar_mj.cost.bryson_weights`.
    R : array_like, shape (n_c, n_c)
        Weight of the forces, 1/N^2.

    Returns
    -------
    dict[str, float]
        Keys in registry order (:func:`~halfcar_mj.metrics.metric_specs`;
        :data:`~halfcar_mj.metrics.METRIC_UNITS` for the pitch car), plain
        Python floats. A per-corner family gives one key per corner,
        ``<name>_<corner>`` (``peak_travel_front``; the quarter car's one
        corner is unnamed: ``peak_travel``):

        {table}

        The comfort metrics use the acceleration at the CG: no seat or driver
        position is modelled. Actuator energy counts absorbed power as spent
        too (``|power|``): an actuator without energy recovery pays for
        pushing and for braking alike, so this is the energy the actuators
        handle, not their net work. A settling time is measured on the record
        alone: ``inf`` when the signal is still outside its band at the last
        sample (``json.dumps`` writes it as ``Infinity``), and 0 when the
        signal never leaves the absolute floor
        :data:`~halfcar_mj.metrics.SETTLING_ATOL` (a car left at rest on a
        flat road: otherwise its 2 % band would be 2 % of rounding noise).

    Raises
    ------
    ParameterError
        For a missing attribute, a wrong shape, non-uniform ``t``, a pitch or
        roll signal that contradicts ``layout.body_dofs``, or a sample rate
        below 50 Hz (the Wk weighting needs it).
    """
    checked = signals(result, W, R)
    return _evaluate(_weigh([checked[0]])[0], *checked[1:])


def _evaluate(sig: Signals, corners: tuple[str, ...], has_pitch: bool,
              has_roll: bool) -> dict[str, float]:
    """Every metric of one run's signals, in registry order; nan is refused."""
    out: dict[str, float] = {}
    for metric in metric_specs(corners, has_pitch, has_roll):
        value = float(metric.function(sig))
        if math.isnan(value):
            raise ParameterError(f"metric {metric.name} evaluated to nan")
        out[metric.name] = value
    return out


def _weigh(sigs: list[Signals]) -> list[Signals]:
    """The signals with their ISO 2631-1 weighted accelerations filled in.

    One :func:`~halfcar_mj.metrics.iso2631.filter_batch` call per (weighting,
    sampling rate) over every run's signal: the pitch and roll accelerations
    share the We call.
    """
    jobs: dict[tuple[str, float], list[tuple[int, str]]] = {}
    for i, sig in enumerate(sigs):
        for field, (source, name) in WEIGHTED.items():
            if getattr(sig, source) is not None:
                jobs.setdefault((name, sig.fs), []).append((i, field))
    filled: list[dict[str, Any]] = [{} for _ in sigs]  # Signals field -> weighted array
    for (name, fs), members in jobs.items():
        src = [getattr(sigs[i], WEIGHTED[field][0]) for i, field in members]
        for (i, field), w in zip(members, iso2631.filter_batch(name, fs, src), strict=True):
            filled[i][field] = w
    return [dataclasses.replace(sig, **f) for sig, f in zip(sigs, filled, strict=True)]


def summaries(results: Sequence[Any], weights: Sequence[tuple[Any, Any]]) -> list[dict[str, float]]:
    """:func:`summary` of every result of a batch, with the comfort filters run once for all.

    Every result is checked and read as :func:`summary` does; the ISO 2631-1
    Wk and We weightings are then applied with one ``sosfilt`` call per
    weighting and sampling rate over all the results' accelerations, stacked
    (:func:`~halfcar_mj.metrics.iso2631.filter_batch`), not one design and
    call per signal. The results may be of different vehicles, lengths and
    sampling rates. Entry i equals ``summary(results[i], *weights[i])`` (the
    same operations on each signal: equal to the last bit with scipy 1.17).

    Parameters
    ----------
    results : sequence of SimResult (or objects as :func:`summary` reads)
        The runs.
    weights : sequence of (W, R) pairs
        One pair per result: ``W`` (4 n_c, 4 n_c) the cost-vector weight and
        ``R`` (n_c, n_c) the force weight in 1/N^2 of that result's vehicle
        (``Scenario.weights()``, :func:`halfcar_mj.cost.bryson_weights`).

    Returns
    -------
    list of dict[str, float]
        One :func:`summary` dict per result, in order.

    Raises
    ------
    ParameterError
        If ``weights`` does not hold one (W, R) pair per result, or for any
        result :func:`summary` refuses (the message starts ``results[i]:``).
    """
    if isinstance(results, (str, bytes)) or not isinstance(results, Sequence):
        raise ParameterError(f"results must be a sequence of simulation results, got "
                             f"{type(results).__name__}")
    if isinstance(weights, (str, bytes)) or not isinstance(weights, Sequence) or \
            len(weights) != len(results):
        got = len(weights) if isinstance(weights, Sequence) else type(weights).__name__
        raise ParameterError(f"weights must be a sequence of {len(results)} (W, R) pairs, one "
                             f"per result, got {got}")
    checked = []
    for i, (res, pair) in enumerate(zip(results, weights, strict=True)):
        try:
            W, R = pair
        except (TypeError, ValueError):
            raise ParameterError(f"weights[{i}] must be a (W, R) pair, got "
                                 f"{_checks.show(pair)}") from None
        try:
            checked.append(signals(res, W, R))
        except ParameterError as exc:
            raise ParameterError(f"results[{i}]: {exc}") from None
    sigs = _weigh([c[0] for c in checked])
    out = []
    for i, (sig, c) in enumerate(zip(sigs, checked, strict=True)):
        try:
            out.append(_evaluate(sig, *c[1:]))
        except ParameterError as exc:
            raise ParameterError(f"results[{i}]: {exc}") from None
    return out


if summary.__doc__:  # None under python -OO
    summary.__doc__ = summary.__doc__.replace(
        "{table}", metric_table().replace("\n", "\n" + " " * 8))
