"""Per-run numbers the seed claims need beyond :func:`halfcar_mj.metrics.summary`.

TODO(metrics registry): these belong in :mod:`halfcar_mj.metrics` (name ->
unit, description, function) once its rewrite lands; until then they live
here, with their units and descriptions beside the function.

Every number comes from the record itself. A settling time is finite only when
the record shows the signal inside its band for at least :data:`SETTLING_DWELL`
before the record ends; otherwise it is ``inf`` ("not settled in the record").
No run is extended behind the reader's back.
"""

from __future__ import annotations

import math

import numpy as np

from halfcar_mj import cost, metrics

__all__ = ["extra_metrics", "event_time", "EXTRA_UNITS", "EXTRA_DESCRIPTIONS",
           "INITIAL_WINDOW", "SETTLING_DWELL", "SETTLING_FLOOR"]

#: Seconds after t = 0 over which the initial force is taken ("initial |u|").
INITIAL_WINDOW: float = 0.1
#: A settling time counts only if the record then stays in the band at least this
#: long, s: longer than half the period of the body modes (about 0.55-0.7 s), so
#: a zero crossing of an oscillation at the end of the record is not "settled".
SETTLING_DWELL: float = 1.0
#: Absolute floor of the settling bands: 1 um of bounce (m), 1 urad of pitch (rad).
SETTLING_FLOOR: dict[str, float] = {"z_c": 1e-6, "phi": 1e-6, "roll": 1e-6}
#: Body angles of a result: pitch ``phi`` and roll ``roll`` (each where the vehicle has it).
ANGLES: tuple[str, ...] = ("phi", "roll")
#: Threshold on the front-wheel road height that marks the first road event, m.
EVENT_HEIGHT: float = 1e-6

#: Units of the extra per-run metrics (``extra`` in metrics.json).
EXTRA_UNITS: dict[str, str] = {
    "t_event": "s", "J_before_event": "cost units", "J_after_event": "cost units",
    "u_abs_t0": "N", "u_abs_max_initial": "N", "peak_z_c_after": "m", "rms_z_c_after": "m",
    "peak_phi_after": "rad", "rms_phi_after": "rad", "settling_time_z_c_after": "s",
    "settling_time_phi_after": "s",
}
#: Meaning of each extra metric.
EXTRA_DESCRIPTIONS: dict[str, str] = {
    "t_event": "time the front wheel meets the first road feature (0 if the road starts at once)",
    "J_before_event": "J accumulated before t_event (the initial-error response)",
    "J_after_event": "J accumulated from t_event on (the road response)",
    "u_abs_t0": "max(|u_f|, |u_r|) at t = 0",
    "u_abs_max_initial": f"max(|u_f|, |u_r|) over the first {INITIAL_WINDOW:g} s",
    "peak_z_c_after": "peak |z_c| from t_event on",
    "rms_z_c_after": "RMS z_c from t_event on",
    "peak_phi_after": "peak |phi| from t_event on",
    "rms_phi_after": "RMS phi from t_event on",
    "settling_time_z_c_after": "2 % settling time of z_c after t_event, from this record only "
                               "(band: 2 % of the post-event peak, at least 1e-6 m; inf: not "
                               f"inside it for {SETTLING_DWELL:g} s before the record ends)",
    "settling_time_phi_after": "2 % settling time of phi after t_event, from this record only "
                               f"(band at least 1e-6 rad; inf: not inside it for "
                               f"{SETTLING_DWELL:g} s before the record ends)",
}
# The roll car's (and full car's) roll angle gets the same three measures as pitch.
for _key in [k for k in EXTRA_UNITS if "phi" in k]:
    EXTRA_UNITS[_key.replace("phi", "roll")] = EXTRA_UNITS[_key]
    EXTRA_DESCRIPTIONS[_key.replace("phi", "roll")] = EXTRA_DESCRIPTIONS[_key].replace(
        "phi", "roll").replace("urad of pitch", "urad of roll")


def event_time(result) -> float:
    """First time the road under the front wheel leaves its starting height, s.

    Parameters
    ----------
    result : SimResult
        The run.

    Returns
    -------
    float
        The sample time just before the front road height first moves more than
        :data:`EVENT_HEIGHT` from its starting value; 0 if it never does.
    """
    zf = result.road[:, 0]
    moved = np.flatnonzero(np.abs(zf - zf[0]) > EVENT_HEIGHT)
    return float(result.t[max(int(moved[0]) - 1, 0)]) if moved.size else 0.0


def _settling(t: np.ndarray, y: np.ndarray, floor: float) -> float:
    """Record-only 2 % settling time with the dwell rule (inf if not shown settled)."""
    if len(t) < 2:
        return math.inf
    ts = metrics.settling_time(t, y, atol=floor)
    if math.isfinite(ts) and ts > 0.0 and (t[-1] - t[0]) - ts < SETTLING_DWELL:
        return math.inf
    return float(ts)


def extra_metrics(result, Q, R) -> dict[str, float]:
    """Per-run numbers the claims need beyond :func:`halfcar_mj.metrics.summary`.

    Parameters
    ----------
    result : SimResult
        The run.
    Q : numpy.ndarray
        Weight W of the cost vector e (:func:`halfcar_mj.cost.cost_vector`) in
        J = integral (e'We + u'Ru) dt; for the pitch car e is the Table 1 state.
    R : numpy.ndarray
        Weight of the actuator forces (1/N^2).

    Returns
    -------
    dict of str to float
        The keys of :data:`EXTRA_UNITS`: event time (s), J before / after the
        road event, peak and RMS bounce (m) and pitch and/or roll (rad) after it, settling
        times (s, from this record; inf when it does not show them) and
        actuator forces (N).
    """
    # scipy.integrate costs ~0.6 s to import; only compare's extra metrics use it.
    from scipy import integrate

    t = result.t
    t_ev = event_time(result)
    k = int(np.searchsorted(t, t_ev))
    integrand = metrics.cost_integrand(cost.cost_vector(result), result.u, Q, R)
    j_before = float(integrate.trapezoid(integrand[: k + 1], t[: k + 1])) if k > 0 else 0.0
    j_after = float(integrate.trapezoid(integrand[k:], t[k:])) if k < len(t) - 1 else 0.0
    u_abs = np.max(np.abs(result.u), axis=1)
    first = t < INITIAL_WINDOW + 0.5 * result.dt
    after = slice(k, None)
    ta = t[after] - t[k]
    out = {
        "t_event": t_ev,
        "J_before_event": j_before,
        "J_after_event": j_after,
        "u_abs_t0": float(u_abs[0]),
        "u_abs_max_initial": float(np.max(u_abs[first])),
        "peak_z_c_after": float(np.max(np.abs(result.z_c[after]))),
        "rms_z_c_after": float(np.sqrt(np.mean(result.z_c[after] ** 2))),
        "settling_time_z_c_after": _settling(ta, result.z_c[after], SETTLING_FLOOR["z_c"]),
    }
    for name in ANGLES:
        angle = getattr(result, name, None)
        if angle is None:  # the vehicle has no such angle
            continue
        out[f"peak_{name}_after"] = float(np.max(np.abs(angle[after])))
        out[f"rms_{name}_after"] = float(np.sqrt(np.mean(angle[after] ** 2)))
        out[f"settling_time_{name}_after"] = _settling(ta, angle[after], SETTLING_FLOOR[name])
    return out
