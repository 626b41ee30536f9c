"""``halfcar compare``: run controllers on a scenario, check the seed paper's claims, report.

:func:`compare` runs every controller on one scenario in MuJoCo, scores each run
with :func:`halfcar_mj.metrics.summary` (the cost J with the scenario's Q, R)
and evaluates the seed paper's claims (:func:`seed_claims`) from those numbers.
With ``out`` it writes a folder:

=====================  ======================================================
file                   content
=====================  ======================================================
``metrics.json``       per run: metrics, extra metrics, controller settings;
                       the scenario, the vehicle, the modal analysis, the claims
``<run>.csv``          one per run (columns :data:`CSV_COLUMNS`, SI units)
``road.png``           road under both wheels vs time (the seed's Fig. 4)
``bounce_pitch.png``   z_c and phi vs time, every run (Fig. 5)
``forces.png``         u_f and u_r vs time (Fig. 6)
``cost.png``           cost integrand and accumulated J vs time
``report.md``          the claims table, assumptions, modes, metric table, plots
=====================  ======================================================

Every file is first written into a hidden staging folder inside ``out`` and
moved into place only once all of them exist, ``report.md`` last, so a failure
leaves the previous report (or none) rather than a half-written one.
``metrics.json`` lists every file of the report (``files``); a rerun into the
same folder removes the files of the previous report that the new one does not
write again (a ``skyhook.csv`` or ``compare.mp4`` of an earlier run), and only
those: a file this tool did not write is never touched.

The seed's claims
-----------------
The paper gives J = 4.46e7 (passive), 2.90e7 (fuzzy) and 1.92e7 (LQR) but not
the Q, R behind them, so its absolute J cannot be reproduced; the ratios are
compared first. Each verdict is computed from our numbers with the rule stated
in the table (:data:`RATIO_TOL`, :data:`REDUCTION_BAND`, :data:`SETTLING_BAND`).
A claim is "n/a" (not evaluated) when a run it needs is missing or when the
scenario hardly excites the car (passive J at most :data:`NEGLIGIBLE_J`, e.g. a
car at rest on a flat road): ratios of rounding errors prove nothing.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from halfcar_mj.errors import HalfcarError, ParameterError
from halfcar_mj.road import make as road_make

#: Controllers of ``halfcar compare`` by default.
DEFAULT_CONTROLLERS: tuple[str, ...] = ("passive", "fuzzy", "lqr", "skyhook")
#: Columns of the per-run CSV files.
CSV_COLUMNS: tuple[str, ...] = (
    "t", "x1", "x2", "x3", "x4", "x5", "x6", "x7", "x8", "u_f", "u_r", "z_rf", "z_rr",
    "z_c", "phi", "z_c_acc", "phi_acc", "tire_load_f", "tire_load_r",
)
#: Units of the CSV columns.
CSV_UNITS: dict[str, str] = {
    "t": "s", "x1": "m", "x2": "m", "x3": "m", "x4": "m", "x5": "m/s", "x6": "m/s",
    "x7": "m/s", "x8": "m/s", "u_f": "N", "u_r": "N", "z_rf": "m", "z_rr": "m", "z_c": "m",
    "phi": "rad", "z_c_acc": "m/s^2", "phi_acc": "rad/s^2", "tire_load_f": "N",
    "tire_load_r": "N",
}
#: Label of the tuned fuzzy run added by ``tuned=True``.
TUNED_LABEL = "fuzzy-tuned"

#: The seed paper's cost integrals (section 4), its eq. (16) with the 1/2 factor.
SEED_J: dict[str, float] = {"passive": 4.46e7, "fuzzy": 2.90e7, "lqr": 1.92e7}
#: A ratio of costs "holds" within this relative tolerance of the paper's.
RATIO_TOL: float = 0.20
#: "Up to 25 % lower" holds in magnitude if the largest reduction lies in this band.
REDUCTION_BAND: tuple[float, float] = (0.15, 0.35)
#: "Settles after about 50 s" holds if the settling time lies in this band, s.
SETTLING_BAND: tuple[float, float] = (25.0, 100.0)
#: Seconds after t = 0 over which the initial force is taken ("initial |u|").
INITIAL_WINDOW: float = 0.1
#: Bounce/pitch measures compared for the "up to 25 % lower" claim.
MOTION_MEASURES: tuple[str, ...] = ("rms_z_c", "rms_phi", "peak_z_c_after", "peak_phi_after")
#: Force measures compared for the "initial |u| up to 25 % lower" claim.
FORCE_MEASURES: tuple[str, ...] = ("u_abs_t0", "u_abs_max_initial")
#: The claims are "n/a" when the passive J is at or below this, cost units: the
#: scenario does not excite the car. A car at rest on a flat road gives J ~ 1e-29
#: (rounding noise); with the seed's Bryson weights 1e-12 is a body offset of
#: about 50 nm held for 1 s, far below any ride motion.
NEGLIGIBLE_J: float = 1e-12
#: Verdict of a claim that is not evaluated.
NOT_EVALUATED = "n/a"
#: Fixed file names a report may hold besides the per-run ``<run>.csv``.
PLOT_FILES: tuple[str, ...] = ("road.png", "bounce_pitch.png", "forces.png", "cost.png")
REPORT_FILES: tuple[str, ...] = (*PLOT_FILES, "compare.mp4", "metrics.json", "report.md")

#: Units and meanings of the extra per-run metrics (``extra`` in metrics.json).
EXTRA_UNITS: dict[str, str] = {
    "t_event": "s", "J_before_event": "cost units", "J_after_event": "cost units",
    "u_abs_t0": "N", "u_abs_max_initial": "N", "peak_z_c_after": "m", "rms_z_c_after": "m",
    "peak_phi_after": "rad", "rms_phi_after": "rad", "settling_time_z_c_after": "s",
    "settling_time_phi_after": "s",
}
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
    "settling_time_z_c_after": "2 % settling time of z_c after t_event (band: 2 % of the "
                               "post-event peak, at least 1e-6 m), measured from t_event",
    "settling_time_phi_after": "2 % settling time of phi after t_event (band at least "
                               "1e-6 rad), measured from t_event",
}


# --------------------------------------------------------------------------- analysis


def _event_time(result) -> float:
    """First time the road under the front wheel leaves its starting height (> 1 um)."""
    zf = result.road[:, 0]
    moved = np.flatnonzero(np.abs(zf - zf[0]) > 1e-6)
    return float(result.t[max(int(moved[0]) - 1, 0)]) if moved.size else 0.0


def extra_metrics(result, Q, R) -> dict[str, float]:
    """Per-run numbers the claims need beyond :func:`halfcar_mj.metrics.summary`.

    Parameters
    ----------
    result : SimResult
        The run.
    Q : numpy.ndarray
        (8, 8) state weight of the cost J = integral (x'Qx + u'Ru) dt.
    R : numpy.ndarray
        (2, 2) control weight of the cost (on u_f, u_r in N).

    Returns
    -------
    dict of str to float
        Event time (s), J before / after the road event, peak and RMS bounce (m)
        and pitch (rad) after it, settling times (s) and actuator forces (N).
    """
    from scipy import integrate

    from halfcar_mj import metrics

    t = result.t
    t_ev = _event_time(result)
    k = int(np.searchsorted(t, t_ev))
    integrand = metrics.cost_integrand(result.x, result.u, Q, R)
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
        "peak_phi_after": float(np.max(np.abs(result.phi[after]))),
        "rms_phi_after": float(np.sqrt(np.mean(result.phi[after] ** 2))),
        "settling_time_z_c_after": metrics.settling_time(
            ta, result.z_c[after], atol=metrics.SETTLING_ATOL["z_c"])
        if len(ta) > 1 else math.inf,
        "settling_time_phi_after": metrics.settling_time(
            ta, result.phi[after], atol=metrics.SETTLING_ATOL["phi"])
        if len(ta) > 1 else math.inf,
    }
    return out


def modal_analysis(params) -> list[dict]:
    """Modes of the passive car from the eigenvalues of the analytic A.

    Parameters
    ----------
    params : VehicleParams
        Vehicle parameters (masses in kg, stiffnesses in N/m, damping in N s/m).

    Returns
    -------
    list of dict
        One per mode (complex pairs once), slowest decay first: ``kind``
        ("bounce", "pitch", "front wheel hop", "rear wheel hop" or "real"),
        ``freq_hz`` (undamped natural frequency), ``damped_freq_hz``,
        ``damping_ratio``, ``decay_rate`` (1/s) and ``settling_2pct_s`` =
        ln(50) / decay rate, the 2 % settling time of that mode alone.
    """
    from halfcar_mj.analytic import matrices

    A, _, _ = matrices(params)
    lam, vec = np.linalg.eig(A)
    l1, l2 = params.cg_to_front, params.cg_to_rear
    modes = []
    for i, ev in enumerate(lam):
        if ev.imag < -1e-12:
            continue
        v = vec[:, i]
        body = abs(v[4]) ** 2 + abs(v[5]) ** 2
        wheel = abs(v[6]) ** 2 + abs(v[7]) ** 2
        if abs(ev.imag) <= 1e-12:
            kind = "real"
        elif body >= wheel:
            zdot = (l2 * v[4] + l1 * v[5]) / (l1 + l2)
            phidot = (v[5] - v[4]) / (l1 + l2)
            bounce = params.body_mass * abs(zdot) ** 2
            pitch = params.pitch_inertia * abs(phidot) ** 2
            kind = "bounce" if bounce >= pitch else "pitch"
        else:
            kind = "front wheel hop" if abs(v[6]) >= abs(v[7]) else "rear wheel hop"
        wn = abs(ev)
        sigma = -ev.real
        modes.append({
            "kind": kind,
            "eigenvalue_real": float(ev.real),
            "eigenvalue_imag": float(abs(ev.imag)),
            "freq_hz": float(wn / (2 * math.pi)),
            "damped_freq_hz": float(abs(ev.imag) / (2 * math.pi)),
            "damping_ratio": float(sigma / wn) if wn > 0 else 1.0,
            "decay_rate": float(sigma),
            "settling_2pct_s": float(math.log(50.0) / sigma) if sigma > 0 else math.inf,
        })
    modes.sort(key=lambda m: m["decay_rate"])
    return modes


def _verdict(ok: bool) -> str:
    return "holds" if ok else "does not hold"


def _claim_texts() -> dict[str, tuple[str, str, str]]:
    """Claim id -> (claim, paper's value, rule of the verdict)."""
    lo, hi = REDUCTION_BAND
    slo, shi = SETTLING_BAND
    tol = f"{100 * RATIO_TOL:.0f} %"

    def ratio(what: str, a: str, b: str) -> str:
        return f"{what} within {tol} of {SEED_J[a] / SEED_J[b]:.3f}"

    lower = "LQR below fuzzy in every measure (reduction = 1 - LQR / fuzzy > 0)"
    size = f"largest reduction in [{100 * lo:.0f}, {100 * hi:.0f}] %"
    return {
        "C1": ("J ranks LQR < fuzzy < passive", "1.92e7 < 2.90e7 < 4.46e7",
               "J_lqr < J_fuzzy < J_passive"),
        "C2": ("J fuzzy / passive = 0.650", f"{SEED_J['fuzzy'] / SEED_J['passive']:.3f}",
               ratio("J_fuzzy / J_passive", "fuzzy", "passive")),
        "C3": ("J LQR / passive = 0.430", f"{SEED_J['lqr'] / SEED_J['passive']:.3f}",
               ratio("J_lqr / J_passive", "lqr", "passive")),
        "C4": ("J LQR / fuzzy = 0.662", f"{SEED_J['lqr'] / SEED_J['fuzzy']:.3f}",
               ratio("J_lqr / J_fuzzy", "lqr", "fuzzy")),
        "C5": ("J = 4.46e7 / 2.90e7 / 1.92e7 (passive / fuzzy / LQR)",
               "4.46e7 / 2.90e7 / 1.92e7",
               f"our J / 2 (the paper's 1/2 factor) within {tol} of each; depends entirely "
               "on the unpublished Q, R"),
        "C6": ("LQR bounce and pitch lower than fuzzy", "lower", lower),
        "C7": ("largest LQR-vs-fuzzy reduction of bounce / pitch about 25 % "
               "(\"up to 25 % lower\")", "up to 25 %", size),
        "C8": ("LQR initial |u| lower than fuzzy", "lower", lower),
        "C9": ("largest LQR-vs-fuzzy reduction of the initial |u| about 25 % "
               "(\"up to 25 % lower\")", "up to 25 %", size),
        "C10": ("passive car settles after about 50 s", "about 50 s",
                f"2 % settling time of the passive bounce after the bump in "
                f"[{slo:g}, {shi:g}] s"),
    }


def _claim_row(cid: str, ours: str, ok: bool | None, values: dict) -> dict:
    """One claim; ``ok`` None means not evaluated (verdict :data:`NOT_EVALUATED`)."""
    claim, paper, rule = _claim_texts()[cid]
    return {"id": cid, "claim": claim, "paper": paper, "ours": ours, "rule": rule,
            "verdict": NOT_EVALUATED if ok is None else _verdict(ok), "values": values}


def _ratio_row(cid: str, paper: float, num: float, den: float) -> dict:
    if not den > 0.0:
        return _claim_row(cid, "n/a: zero denominator", None, {"paper": paper, "ours": None})
    ours = num / den
    return _claim_row(cid, f"{ours:.3f}", abs(ours / paper - 1.0) <= RATIO_TOL,
                      {"paper": paper, "ours": ours})


def seed_claims(runs: dict, fuzzy: str = "fuzzy", modes: list | None = None) -> list[dict]:
    """Evaluate the seed paper's claims from per-run numbers.

    Parameters
    ----------
    runs : dict
        Label -> ``{"metrics": summary dict, "extra": extra_metrics dict}``;
        the claims need ``passive``, ``lqr`` and ``fuzzy``.
    fuzzy : str
        Label of the fuzzy run to use (``"fuzzy"`` or ``"fuzzy-tuned"``).
    modes : list, optional
        :func:`modal_analysis` of the passive car (quoted in the settling claim).

    Returns
    -------
    list of dict
        ``id``, ``claim``, ``paper``, ``ours``, ``rule``, ``verdict`` ("holds",
        "does not hold" or "n/a") and ``values`` (the numbers behind the
        verdict). Every claim is "n/a", with the reason in ``ours``, when a run
        it needs is missing or when the passive J is at most
        :data:`NEGLIGIBLE_J` (the scenario does not excite the car, so the
        ratios would be ratios of rounding errors).
    """
    missing = [k for k in ("passive", "lqr", fuzzy) if k not in runs]
    reason = f"n/a: run {missing[0]!r} missing" if missing else ""
    if not missing and runs["passive"]["metrics"]["J"] <= NEGLIGIBLE_J:
        reason = (f"n/a: passive J = {runs['passive']['metrics']['J']:.3g} <= "
                  f"{NEGLIGIBLE_J:g}, no excitation")
    if reason:
        return [_claim_row(cid, reason, None, {}) for cid in _claim_texts()]
    J = {k: runs[k]["metrics"]["J"] for k in ("passive", "lqr")}
    J["fuzzy"] = runs[fuzzy]["metrics"]["J"]
    rows = [_claim_row("C1", f"{J['lqr']:.4g} / {J['fuzzy']:.4g} / {J['passive']:.4g}",
                       J["lqr"] < J["fuzzy"] < J["passive"], dict(J))]
    for cid, a, b in (("C2", "fuzzy", "passive"), ("C3", "lqr", "passive"),
                      ("C4", "lqr", "fuzzy")):
        rows.append(_ratio_row(cid, SEED_J[a] / SEED_J[b], J[a], J[b]))
    half = {k: v / 2.0 for k, v in J.items()}
    absolute = all(abs(half[k] / SEED_J[k] - 1.0) <= RATIO_TOL for k in SEED_J)
    rows.append(_claim_row("C5", " / ".join(f"{half[k]:.3g}" for k in ("passive", "fuzzy", "lqr")),
                           absolute, {k: half[k] for k in SEED_J}))

    def reductions(measures):
        return {m: 1.0 - _get(runs["lqr"], m) / _get(runs[fuzzy], m)
                if _get(runs[fuzzy], m) > 0 else 0.0 for m in measures}

    lo, hi = REDUCTION_BAND
    for cid, measures in (("C6", MOTION_MEASURES), ("C8", FORCE_MEASURES)):
        red = reductions(measures)
        rows.append(_claim_row(cid, ", ".join(f"{m} {100 * r:+.1f} %" for m, r in red.items()),
                               all(r > 0 for r in red.values()), red))
        top = max(red.values())
        rows.append(_claim_row(f"C{int(cid[1:]) + 1}", f"largest reduction {100 * top:+.1f} %",
                               lo <= top <= hi, {"largest_reduction": top}))
    ts = runs["passive"]["extra"]["settling_time_z_c_after"]
    lo, hi = SETTLING_BAND
    body = [m for m in (modes or []) if m["kind"] in ("bounce", "pitch")]
    why = ""
    if body:
        slow = body[0]
        why = (f"; slowest body mode ({slow['kind']}) {slow['damped_freq_hz']:.2f} Hz, "
               f"damping ratio {slow['damping_ratio']:.3f}, ln(50)/sigma = "
               f"{slow['settling_2pct_s']:.1f} s")
    rows.append(_claim_row(
        "C10", (f"{ts:.2f} s" if math.isfinite(ts) else "not settled in the record") + why,
        math.isfinite(ts) and lo <= ts <= hi, {"settling_time": ts}))
    return rows


def _get(run: dict, key: str) -> float:
    return float(run["metrics"][key] if key in run["metrics"] else run["extra"][key])


def assumptions(sc, results: dict) -> list[tuple[str, str]]:
    """What the paper leaves open and the value this run used, as (topic, value) rows.

    Parameters
    ----------
    sc : Scenario
        The scenario that was run.
    results : dict of str to SimResult
        The runs, by label (the first gives the road event time).

    Returns
    -------
    list of (str, str)
    """
    from halfcar_mj.params import VehicleParams

    rows: list[tuple[str, str]] = []
    road = dict(sc.road_spec)
    kind = road.pop("kind")
    first = next(iter(results.values()))
    t_ev = _event_time(first)
    if kind == "bump":
        rows.append(("speed bump", (
            f"{road.get('shape', 'cosine')} bump, height {road.get('amplitude', 0.1):g} m, "
            f"length {road.get('bump_length', 3.0):g} m, starting {road.get('start', 20.0):g} m "
            f"along the road; the front wheel meets it at t = {t_ev:.2f} s"
        )))
    else:
        opts = ", ".join(f"{k} = {v}" for k, v in road.items())
        rows.append(("road", f"{kind} ({opts}); first feature under the front wheel at "
                             f"t = {t_ev:.2f} s"))
    rows.append(("speed", f"{sc.speed:g} m/s ({3.6 * sc.speed:g} km/h), constant"))
    x0 = np.asarray(sc.x0)
    l1, l2 = sc.vehicle.cg_to_front, sc.vehicle.cg_to_rear
    # z_sf = x1 + x3 (road at 0 height), z_sr = x2 + x4 at t = 0.
    zsf, zsr = x0[0] + x0[2], x0[1] + x0[3]
    z_c0 = (l2 * zsf + l1 * zsr) / (l1 + l2)
    phi0 = (zsr - zsf) / (l1 + l2)
    rows.append(("initial error", f"x0 = {x0.tolist()} (Table 1 state): z_c = {z_c0:.4g} m, "
                                  f"phi = {phi0:.4g} rad, at rest"))
    rows.append(("duration", f"{sc.duration:g} s from t = 0"))
    rows.append(("cost weights Q, R", (
        f"Q = diag(1 / x_max^2), x_max = {list(sc.x_max)}; R = diag(1 / u_max^2), "
        f"u_max = {list(sc.u_max)} N (Bryson's rule, eq. 17; the paper gives no values)"
    )))
    rows.append(("cost convention", "J = integral (x'Qx + u'Ru) dt without eq. (16)'s 1/2 and "
                                    "without the terminal term (our J / 2 is the paper's)"))
    for label, r in results.items():
        s = r.controller_settings
        if label == "lqr" or (r.controller == "lqr"):
            same = list(s.get("x_max", [])) == list(sc.x_max) and \
                list(s.get("u_max", [])) == list(sc.u_max)
            rows.append((f"{label}: weights", (
                f"x_max = {s.get('x_max')}, u_max = {s.get('u_max')} N "
                f"({'the same as' if same else 'different from'} the cost's); infinite-horizon "
                "gain from the algebraic Riccati equation (19)"
            )))
        elif label.startswith("fuzzy"):
            fis = s.get("fis", {})
            what = ("the body-corner displacement z_sf / z_sr and velocity x5 / x6"
                    if s.get("error") == "corner" else
                    "the suspension deflection x1 / x2 and its rate")
            rows.append((f"{label}: what e is", f"error = {s.get('error')!r}: e, de are {what}"))
            rows.append((f"{label}: scaling gains", (
                f"e_scale = {s.get('e_scale'):.4g} m, de_scale = {s.get('de_scale'):.4g} m/s, "
                f"force_scale = {s.get('force_scale'):.4g} N"
            )))
            if fis:
                rows.append((f"{label}: membership functions", (
                    f"Gaussian, inputs centred {_short(fis.get('input_centers'))} with sigma "
                    f"{_short(fis.get('input_sigma'))}; output centred "
                    f"{_short(fis.get('output_centers'))} with sigma "
                    f"{_short(fis.get('output_sigma'))} (normalised units); "
                    f"{fis.get('n_input')} / {fis.get('n_output')} universe points; rules "
                    "u = -(i + j) (Table 1 of section 3.1), min / max, centroid"
                )))
        elif label == "skyhook":
            rows.append(("skyhook (not in the paper)", f"c_sky = {s.get('c_sky'):g} N s/m"))
    dt = sc.model.timestep
    rate = sc.control_dt if sc.control_dt is not None else dt
    rows.append(("control rate", f"every {rate * 1e3:g} ms ({1.0 / rate:g} Hz), zero-order hold"))
    rows.append(("integrator / timestep", f"MuJoCo {sc.model.integrator}, {dt * 1e3:g} ms"))
    rows.append(("actuators", f"ideal force, saturation at {list(sc.model.u_max)} N, lag "
                              f"{sc.model.actuator_lag:g} s"))
    v = sc.vehicle
    rows.append(("tire damping", (
        f"{v.front_tire_damping:g} / {v.rear_tire_damping:g} N s/m (front / rear); Table 2 lists "
        "b2 = 7020 N s/m but the paper's equations (2)-(5) omit it"
    )))
    rows.append(("tires", "unilateral (can lift off)" if sc.model.unilateral_tires
                 else "bilateral linear springs (never lift off), as in the paper's equations"))
    ref = VehicleParams().to_dict()
    diff = {k: val for k, val in v.to_dict().items() if ref[k] != val}
    rows.append(("vehicle", "Table 2 values" + (f", except {diff}" if diff else "")))
    return rows


def _short(values) -> str:
    if values is None:
        return "?"
    vals = [float(x) for x in values]
    if len(set(np.round(vals, 9))) == 1:
        return f"{vals[0]:.4g} (all)"
    return "[" + ", ".join(f"{x:.3g}" for x in vals) + "]"


# --------------------------------------------------------------------------- compare


def compare(scenario="seed", controllers=DEFAULT_CONTROLLERS, out=None, tuned=False, *,
            tune_maxiter: int = 40, video_args: argparse.Namespace | None = None,
            quiet: bool = True) -> dict:
    """Run controllers on one scenario; optionally write the report folder.

    Parameters
    ----------
    scenario : str, path or Scenario
    controllers : sequence of str
        Controller names (:data:`halfcar_mj.controllers.CONTROLLERS`).
    out : str or Path, optional
        Folder for the report (nothing is written when omitted).
    tuned : bool
        Also tune the fuzzy gains (:func:`halfcar_mj.tune.tune_fuzzy`) and add a
        ``fuzzy-tuned`` run.
    tune_maxiter : int
        Optimiser iterations of the tuning.
    video_args : argparse.Namespace, optional
        Video flags; when given (and ``out``), ``compare.mp4`` is rendered too.
    quiet : bool
        No progress bar while rendering the video.

    Returns
    -------
    dict
        ``scenario`` (Scenario), ``results`` (label -> SimResult), ``metrics``
        (label -> summary dict), ``extra`` (label -> :func:`extra_metrics`),
        ``modes`` (:func:`modal_analysis`), ``claims`` (:func:`seed_claims`, or
        [] without passive, fuzzy and LQR), ``claims_tuned`` (with the tuned
        fuzzy run), ``tuning`` (or None), ``lqr_x0_cost`` (x0' S x0, or None),
        ``files`` (label -> path, when written), ``seconds``.
    """
    from halfcar_mj import metrics
    from halfcar_mj.controllers import CONTROLLERS, make
    from halfcar_mj.scenario import load_scenario
    from halfcar_mj.simulate import simulate

    t_start = time.perf_counter()
    names = [c.strip() for c in controllers] if not isinstance(controllers, str) else \
        [c.strip() for c in controllers.split(",")]
    names = [c for c in names if c]
    if not names:
        raise ParameterError("controllers must name at least one controller")
    for c in names:
        if c not in CONTROLLERS:
            raise ParameterError(f"unknown controller {c!r}; expected one of {list(CONTROLLERS)}")
    if len(set(names)) != len(names):
        raise ParameterError(f"controllers must not repeat a name, got {names}")
    sc = load_scenario(scenario)
    Q, R = sc.weights()
    results = {name: simulate(name, sc) for name in names}
    tuning = None
    if tuned:
        from halfcar_mj.tune import tune_fuzzy

        tuning = tune_fuzzy(sc, maxiter=tune_maxiter)
        r = simulate("fuzzy", sc, controller_options=tuning["tuned"]["options"])
        results[TUNED_LABEL] = dataclasses.replace(r, controller=TUNED_LABEL)
    summaries = {k: metrics.summary(r, Q, R) for k, r in results.items()}
    # A passive run that has not settled after a discrete road event is extended for
    # the settling claim (a random road never settles: no extension there).
    extra = {k: extra_metrics(r, Q, R) for k, r in results.items()}
    discrete = sc.road_spec.get("kind") in ("bump", "pothole", "step")
    if discrete and "passive" in results and not math.isfinite(
            extra["passive"]["settling_time_z_c_after"]):
        t_ev = extra["passive"]["t_event"]
        duration = max(sc.duration, t_ev + 150.0)
        # The same road, lengthened so the wheels stay on it for the longer run.
        need = sc.s_start + sc.vehicle.cg_to_front + sc.speed * duration + 1.0
        spec = dict(sc.road_spec)
        spec["length"] = max(float(spec.get("length", 0.0)), need - float(spec.get("s0", 0.0)))
        long = simulate("passive", sc, duration=duration, road=road_make(**spec))
        extra["passive"]["settling_time_z_c_after"] = extra_metrics(long, Q, R)[
            "settling_time_z_c_after"]
        extra["passive"]["settling_extended_duration"] = long.duration
    modes = modal_analysis(sc.vehicle)
    runs = {k: {"metrics": summaries[k], "extra": extra[k]} for k in results}
    have = all(k in results for k in ("passive", "fuzzy", "lqr"))
    claims = seed_claims(runs, "fuzzy", modes) if have else []
    claims_tuned = seed_claims(runs, TUNED_LABEL, modes) if have and tuned else []
    lqr_x0 = None
    if "lqr" in results:
        lqr = make("lqr", sc.vehicle, **sc.controller_options.get("lqr", {}))
        x0 = np.asarray(sc.x0)
        lqr_x0 = float(x0 @ lqr.S @ x0)
    data = {
        "scenario": sc, "results": results, "metrics": summaries, "extra": extra,
        "modes": modes, "claims": claims, "claims_tuned": claims_tuned, "tuning": tuning,
        "lqr_x0_cost": lqr_x0, "Q": Q, "R": R, "files": {},
    }
    if out is not None:
        data["files"] = write_report(data, Path(out), video_args=video_args, quiet=quiet)
    data["seconds"] = time.perf_counter() - t_start
    return data


# --------------------------------------------------------------------------- writing


def _jsonable(obj):
    """Replace non-finite floats by None and numpy types by Python ones."""
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def metrics_json(data: dict, files: list[str] | None = None) -> dict:
    """The JSON document of ``metrics.json`` (non-finite numbers become null).

    ``files`` (names inside the report folder) is stored as ``files``: the files
    this report wrote, which a rerun into the same folder may remove.

    Parameters
    ----------
    data : dict
        The result of :func:`compare`.
    files : list of str, optional
        Names of the files written into the report folder.

    Returns
    -------
    dict
    """
    sc = data["scenario"]
    runs = {}
    for label, r in data["results"].items():
        runs[label] = {
            "controller": "fuzzy" if label == TUNED_LABEL else r.controller,
            "settings": r.controller_settings,
            "metrics": data["metrics"][label],
            "extra": data["extra"][label],
            "csv": f"{label}.csv",
            "samples": len(r.t), "dt": r.dt, "control_dt": r.control_dt,
        }
    doc = {
        "scenario": sc.to_dict(),
        "params": sc.vehicle.to_dict(),
        "cost": {"Q_diag": np.diag(data["Q"]).tolist(), "R_diag": np.diag(data["R"]).tolist(),
                 "convention": "J = integral (x'Qx + u'Ru) dt by the trapezoid rule over the "
                               "samples of the CSV (states x1..x8, applied forces u_f, u_r); "
                               "no 1/2 factor"},
        "units": {"metrics": _metric_units(), "extra": EXTRA_UNITS, "csv": CSV_UNITS},
        "null_means": "a non-finite value (a settling time of inf: not settled in the record)",
        "runs": runs,
        "modes_passive": data["modes"],
        "lqr_x0_cost": data["lqr_x0_cost"],
        "seed": {"J": SEED_J, "ratio_tol": RATIO_TOL, "reduction_band": list(REDUCTION_BAND),
                 "settling_band": list(SETTLING_BAND), "initial_window": INITIAL_WINDOW,
                 "motion_measures": list(MOTION_MEASURES),
                 "force_measures": list(FORCE_MEASURES)},
        "claims": data["claims"],
        "claims_tuned": data["claims_tuned"],
        "tuning": data["tuning"],
        "negligible_J": NEGLIGIBLE_J,
        "files": list(files) if files is not None else [],
    }
    return _jsonable(doc)


def _metric_units() -> dict:
    from halfcar_mj.metrics import METRIC_UNITS

    return dict(METRIC_UNITS)


def write_csv(result, path: Path) -> None:
    """One run as CSV (:data:`CSV_COLUMNS`), 10 significant digits.

    Parameters
    ----------
    result : SimResult
        The run to write.
    path : Path
        CSV file to write.
    """
    cols = np.column_stack([
        result.t, result.x, result.u, result.road, result.z_c, result.phi, result.z_c_acc,
        result.phi_acc, result.tire_load,
    ])
    np.savetxt(path, cols, fmt="%.10g", delimiter=",", header=",".join(CSV_COLUMNS),
               comments="")


def _figure(rows: int, height: float):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, height))
    # Fixed margins: constrained layout costs more than the drawing itself.
    fig.subplots_adjust(left=0.09, right=0.98, bottom=0.75 / height, top=1 - 0.45 / height,
                        hspace=0.12)
    axes = fig.subplots(rows, 1, sharex=True, squeeze=False)[:, 0]
    return fig, axes


def _every(r, limit: int = 4000) -> slice:
    """A stride that keeps at most about ``limit`` samples of a run for plotting."""
    return slice(None, None, max(1, len(r.t) // limit))


def _plots(data: dict, folder: Path) -> dict[str, str]:
    """Write the four PNGs (object-oriented matplotlib: no pyplot, no global backend)."""
    from scipy import integrate

    from halfcar_mj import metrics

    results = data["results"]
    first = next(iter(results.values()))
    files = {}
    t_ev = data["extra"][next(iter(results))]["t_event"]

    fig, (ax,) = _figure(1, 3.6)
    k = _every(first)
    ax.plot(first.t[k], first.road[k, 0] * 1e3, label="front wheel z_rf")
    ax.plot(first.t[k], first.road[k, 1] * 1e3, "--", label="rear wheel z_rr")
    ax.set_ylabel("road height (mm)")
    ax.set_xlabel("time (s)")
    ax.set_title(f"Road under the wheels ({data['scenario'].name}, {first.speed:g} m/s)")
    ax.grid(alpha=0.3)
    ax.legend()
    files["road"] = "road.png"
    fig.savefig(folder / files["road"], dpi=100, format="png")

    fig, (a1, a2) = _figure(2, 6.5)
    for label, r in results.items():
        k = _every(r)
        a1.plot(r.t[k], r.z_c[k] * 1e3, label=label, lw=1.2)
        a2.plot(r.t[k], r.phi[k] * 1e3, label=label, lw=1.2)
    a1.set_ylabel("bounce z_c (mm)")
    a2.set_ylabel("pitch phi (mrad, + nose down)")
    a2.set_xlabel("time (s)")
    a1.set_title("Body bounce and pitch")
    for a in (a1, a2):
        a.grid(alpha=0.3)
        if t_ev > 0:
            a.axvline(t_ev, color="0.5", lw=0.8, ls=":")
    a1.legend()
    files["bounce_pitch"] = "bounce_pitch.png"
    fig.savefig(folder / files["bounce_pitch"], dpi=100, format="png")

    fig, (a1, a2) = _figure(2, 6.5)
    for label, r in results.items():
        k = _every(r)
        a1.plot(r.t[k], r.u[k, 0], label=label, lw=1.2)
        a2.plot(r.t[k], r.u[k, 1], label=label, lw=1.2)
    a1.set_ylabel("front force u_f (N)")
    a2.set_ylabel("rear force u_r (N)")
    a2.set_xlabel("time (s)")
    a1.set_title("Actuator forces (applied)")
    for a in (a1, a2):
        a.grid(alpha=0.3)
    a1.legend()
    files["forces"] = "forces.png"
    fig.savefig(folder / files["forces"], dpi=100, format="png")

    fig, (a1, a2) = _figure(2, 6.5)
    Q, R = data["Q"], data["R"]
    for label, r in results.items():
        g = metrics.cost_integrand(r.x, r.u, Q, R)
        k = _every(r)
        acc = integrate.cumulative_trapezoid(g, r.t, initial=0.0)
        a1.semilogy(r.t[k], np.maximum(g[k], 1e-12), label=label, lw=1.0)
        a2.plot(r.t[k], acc[k], label=label, lw=1.2)
    a1.set_ylabel("x'Qx + u'Ru (1/s)")
    a1.set_ylim(bottom=1e-6)
    a2.set_ylabel("accumulated J")
    a2.set_xlabel("time (s)")
    a1.set_title("Cost integrand and accumulated cost")
    for a in (a1, a2):
        a.grid(alpha=0.3)
    a2.legend()
    files["cost"] = "cost.png"
    fig.savefig(folder / files["cost"], dpi=100, format="png")
    return files


def _fmt(v: float) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "inf"
    return f"{v:.4g}"


def _row(*cells) -> str:
    """One markdown table row; a "|" inside a cell (as in |u|) is escaped."""
    return "| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |"


def _claims_table(claims: list[dict], tuned: list[dict]) -> list[str]:
    if tuned:
        lines = ["| id | claim | paper | ours | verdict | ours, fuzzy-tuned | verdict, fuzzy-tuned "
                 "| rule |", "|---|---|---|---|---|---|---|---|"]
        for c, t in zip(claims, tuned):
            lines.append(_row(c["id"], c["claim"], c["paper"], c["ours"], f"**{c['verdict']}**",
                              t["ours"], f"**{t['verdict']}**", c["rule"]))
    else:
        lines = ["| id | claim | paper | ours | verdict | rule |", "|---|---|---|---|---|---|"]
        for c in claims:
            lines.append(_row(c["id"], c["claim"], c["paper"], c["ours"], f"**{c['verdict']}**",
                              c["rule"]))
    return lines


def report_md(data: dict, files: dict[str, str], video: str | None = None) -> str:
    """The markdown report.

    Parameters
    ----------
    data : dict
        The result of :func:`compare`.
    files : dict of str to str
        Plot files inside the report folder, by plot name.
    video : str, optional
        Name of the comparison video in the folder (none when omitted).

    Returns
    -------
    str
    """
    from halfcar_mj.metrics import METRIC_DESCRIPTIONS, METRIC_UNITS

    sc = data["scenario"]
    labels = list(data["results"])
    m = data["metrics"]
    L = [f"# Controller comparison: scenario `{sc.name}`", "", sc.description or "", "",
         f"Runs: {', '.join(labels)}. Every number below is computed from these MuJoCo runs; "
         "the per-run time series are in the CSV files and every metric in `metrics.json`.", ""]
    if data["claims"]:
        L += ["## The seed paper's claims", "",
              "The paper reports J = 4.46e7 (passive), 2.90e7 (fuzzy) and 1.92e7 (LQR) but "
              "never gives the Q and R behind them, so **the absolute J depends entirely on "
              "Q, R and cannot be reproduced**; compare the ratios (C2-C4) first. Verdicts are "
              "computed from our numbers by the rule in the last column.", ""]
        if sc.name != "seed":
            L += [f"The claims concern the paper's own bump scenario; on `{sc.name}` they are "
                  "our extrapolation of them.", ""]
        L += _claims_table(data["claims"], data["claims_tuned"])
        na = [c for c in [*data["claims"], *data["claims_tuned"]]
              if c["verdict"] == NOT_EVALUATED]
        if na:
            L += ["", f"**n/a**: not evaluated ({na[0]['ours'][len('n/a: '):]}). A claim "
                  f"needs the passive, fuzzy and LQR runs and a scenario that excites the car "
                  f"(passive J > {NEGLIGIBLE_J:g}); below that the ratios of J and the "
                  "settling times are ratios of rounding errors."]
        L += ["", "Reductions are 1 - LQR / fuzzy (positive: LQR lower). Measures: "
              "`rms_z_c`, `rms_phi` over the whole record; `peak_z_c_after`, `peak_phi_after` "
              "from the bump on (the whole-record peak of z_c is the initial error for every "
              f"controller); `u_abs_t0` = max |u| at t = 0; `u_abs_max_initial` = max |u| over "
              f"the first {INITIAL_WINDOW:g} s.", ""]
        if data["lqr_x0_cost"] is not None:
            ex = data["extra"]["lqr"]
            L += [f"Check: the LQR's optimal cost of the initial error alone is x0' S x0 = "
                  f"{data['lqr_x0_cost']:.4g}; its MuJoCo run accumulated "
                  f"{ex['J_before_event']:.4g} before the bump (t < {ex['t_event']:.2f} s) and "
                  f"{ex['J_after_event']:.4g} after. The LQR is optimal for the initial error, "
                  "not for an unannounced bump, which is why another controller can beat it on "
                  "J over the whole run.", ""]
    body = [md for md in data["modes"] if md["kind"] in ("bounce", "pitch")]
    why = ""
    if body:
        slow = body[0]
        why = ("The body modes are damped at " + ", ".join(
            f"{md['damping_ratio']:.3f} ({md['kind']}, {md['damped_freq_hz']:.2f} Hz)"
            for md in body) + f" of critical, so the slowest decays to 2 % in ln(50) / sigma = "
            f"{slow['settling_2pct_s']:.1f} s. ")
        ts = data["extra"].get("passive", {}).get("settling_time_z_c_after", math.nan)
        if math.isfinite(ts):
            why += (f"The passive run settles {ts:.1f} s after the first road event "
                    "(paper: about 50 s). ")
    L += ["## Passive modes (analytic A)", "", why + "Eigenvalues of the passive A with the "
          "scenario's vehicle; kind from the eigenvector (body vs wheel velocities, bounce vs "
          "pitch kinetic energy).", "",
          "| mode | natural frequency (Hz) | damped frequency (Hz) | damping ratio | "
          "decay rate (1/s) | 2 % settling ln(50)/sigma (s) |", "|---|---|---|---|---|---|"]
    for md in data["modes"]:
        L.append(f"| {md['kind']} | {md['freq_hz']:.3f} | {md['damped_freq_hz']:.3f} | "
                 f"{md['damping_ratio']:.3f} | {md['decay_rate']:.3f} | "
                 f"{md['settling_2pct_s']:.2f} |")
    L += ["", "## Assumptions (what the paper leaves open, and what this run used)", "",
          "| topic | value |", "|---|---|"]
    L += [_row(topic, value) for topic, value in assumptions(sc, data["results"])]
    if data["tuning"]:
        tu = data["tuning"]
        L += ["", "## Fuzzy gains tuned for J", "",
              f"{tu['method']} on the log of the gains, {tu['n_runs']} runs "
              f"({tu['seconds']:.1f} s), bounds {tu['bounds']}.", "",
              "| run | e_scale (m) | de_scale (m/s) | force_scale (N) | J |",
              "|---|---|---|---|---|"]
        for key in ("default", "tuned"):
            o = tu[key]["options"]
            L.append(f"| {key} | {o['e_scale']:.4g} | {o['de_scale']:.4g} | "
                     f"{o['force_scale']:.4g} | {tu[key]['J']:.4g} |")
        cmp = ""
        if "lqr" in m:
            jt, jl = tu["tuned"]["J"], m["lqr"]["J"]
            cmp = (f" The tuned fuzzy J ({jt:.4g}) is {'below' if jt < jl else 'above'} the "
                   f"LQR's ({jl:.4g}).")
        L += ["", f"Tuned / default J = {tu['ratio']:.3f}.{cmp} The claims table shows the "
              "verdicts with both fuzzy runs: how much the paper's conclusion depends on gains "
              "it does not publish.", ""]
    L += ["", "## Metrics", "", "| metric | unit | " + " | ".join(labels) + " | meaning |",
          "|---|---|" + "---|" * len(labels) + "---|"]
    for key, unit in METRIC_UNITS.items():
        L.append(_row(f"`{key}`", unit, *(_fmt(m[lab][key]) for lab in labels),
                      METRIC_DESCRIPTIONS.get(key, "")))
    for key, unit in EXTRA_UNITS.items():
        L.append(_row(f"`{key}`", unit, *(_fmt(data["extra"][lab][key]) for lab in labels),
                      EXTRA_DESCRIPTIONS[key]))
    L += ["", "## Plots", "",
          f"![road under the wheels]({files['road']})", "",
          f"![bounce and pitch]({files['bounce_pitch']})", "",
          f"![actuator forces]({files['forces']})", "",
          f"![cost]({files['cost']})", ""]
    if video:
        L += [f"Video: [{video}]({video})", ""]
    L += ["## Files", "", "- `metrics.json`: everything above, machine-readable",
          *[f"- `{lab}.csv`: columns {', '.join(CSV_COLUMNS)} (SI units)" for lab in labels], ""]
    return "\n".join(L)


def _written_by_us(name) -> bool:
    """Whether ``name`` is a plain file name of a kind :func:`write_report` writes."""
    return (isinstance(name, str) and name == Path(name).name and not name.startswith(".")
            and (name in REPORT_FILES or name.endswith(".csv")))


def previous_files(out: Path) -> set[str]:
    """Names of the files the report already in ``out`` wrote (empty if there is none).

    Read from that report's ``metrics.json``: its ``files`` list, or for a report
    written before the list existed, its runs' CSV files, the plots and a
    ``compare.mp4`` its ``report.md`` links. Only plain names of the kinds this
    tool writes (``*.csv`` and :data:`REPORT_FILES`) are returned, so an edited
    or foreign ``metrics.json`` cannot point outside the folder.
    """
    out = Path(out)
    try:
        doc = json.loads((out / "metrics.json").read_text())
    except (OSError, UnicodeDecodeError, ValueError):
        return set()
    if not isinstance(doc, dict) or not isinstance(doc.get("runs"), dict) or "seed" not in doc:
        return set()  # not a metrics.json of ours
    files = doc.get("files")
    if isinstance(files, list):
        names = [n for n in files if isinstance(n, str)]
    else:
        names = [r.get("csv") for r in doc["runs"].values() if isinstance(r, dict)]
        names += [*PLOT_FILES, "metrics.json", "report.md"]
        try:
            if "](compare.mp4)" in (out / "report.md").read_text():
                names.append("compare.mp4")
        except (OSError, UnicodeDecodeError):
            pass
    return {n for n in names if _written_by_us(n)}


def write_report(data: dict, out: Path, *, video_args=None, quiet: bool = True) -> dict:
    """Write the report folder (see the module docstring); returns name -> path.

    Files of a previous report in ``out`` (:func:`previous_files`) that this one
    does not write again are removed, once the new files are all staged.

    Parameters
    ----------
    data : dict
        The result of :func:`compare`.
    out : Path
        Report folder (created if needed).
    video_args : argparse.Namespace, optional
        Video flags; when given, ``compare.mp4`` is rendered too.
    quiet : bool
        No progress bar while rendering the video.

    Returns
    -------
    dict of str to Path
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise HalfcarError(f"--out {out} exists and is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
        stage = Path(tempfile.mkdtemp(prefix=".compare-", dir=out))
    except OSError as exc:
        raise HalfcarError(f"cannot create {out}: {exc.strerror}") from None
    try:
        names: list[str] = []
        for label, r in data["results"].items():
            write_csv(r, stage / f"{label}.csv")
            names.append(f"{label}.csv")
        files = _plots(data, stage)
        names += list(files.values())
        video = None
        if video_args is not None:
            from halfcar_mj.render import compare_video

            vpath = stage / "compare.mp4"
            compare_video(list(data["results"].values()), vpath, video_args)
            video = "compare.mp4"
            names.append(video)
        written = [*names, "metrics.json", "report.md"]
        (stage / "metrics.json").write_text(
            json.dumps(metrics_json(data, written), indent=2, allow_nan=False) + "\n")
        (stage / "report.md").write_text(report_md(data, files, video))
        # Move into place: report.md out first, stale files of the previous report
        # removed, data next, metrics.json and report.md last.
        stale = previous_files(out) - set(written)
        (out / "report.md").unlink(missing_ok=True)
        for name in sorted(stale):
            old = out / name
            if old.is_symlink() or old.is_file():
                old.unlink()
        for name in written:
            (stage / name).replace(out / name)
    except OSError as exc:
        raise HalfcarError(f"cannot write the report into {out}: {exc.strerror or exc}") from None
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    return {name: out / name for name in written}


# --------------------------------------------------------------------------- CLI, bench


def cli_compare(args: argparse.Namespace) -> int:
    """``halfcar compare --scenario S --controllers a,b --out DIR [--tuned] [--video ...]``."""
    data = compare(args.scenario, args.controllers, out=args.out, tuned=args.tuned,
                   video_args=args if args.video else None,
                   quiet=getattr(args, "quiet", True))
    print(f"{'run':<12} {'J':>12}")
    for label, m in data["metrics"].items():
        print(f"{label:<12} {m['J']:>12.5g}")
    for c in data["claims"]:
        print(f"{c['id']:<4} {c['claim']:<46} {c['verdict']}")
    print(f"wrote {Path(args.out) / 'report.md'}")
    return 0


def bench_compare() -> dict:
    """Seconds of ``halfcar compare --scenario seed`` (no video), after the imports.

    Returns
    -------
    dict
        ``compare_s`` (first run in this process, with the fuzzy controller's
        numba cache load), ``compare_warm_s`` (a second run).
    """
    import matplotlib.figure  # noqa: F401
    import scipy.integrate  # noqa: F401

    import halfcar_mj.controllers.fuzzy  # noqa: F401
    import halfcar_mj.simulate  # noqa: F401

    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for key in ("compare_s", "compare_warm_s"):
            t0 = time.perf_counter()
            compare("seed", out=Path(tmp) / key)
            out[key] = time.perf_counter() - t0
    return out
