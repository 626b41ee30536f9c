"""Writers of the compare report: per-run CSV, ``metrics.json``, ``report.md``, the folder.

============================  ===============================================
file                          content
============================  ===============================================
``metrics.json``              per run: metrics, extra metrics, controller
                              settings; the scenario, the vehicle, the modal
                              analysis, the claims
``<run>.csv``                 one per run (columns :data:`CSV_COLUMNS`, SI
                              units)
``*.png``                     the plots (:mod:`halfcar_mj.compare.plots`)
``compare.mp4``               with a video only (``halfcar compare --video``)
``poster.png``                with the video: the frame of the first road
                              event
``report.md``                 the claims table, assumptions, modes, metric
                              table, plots
``<run>-linear.csv``          nonlinear scenarios only: the run on the linear
                              plant
``linear_vs_nonlinear.png``   nonlinear scenarios only: body acceleration and
                              travel, linear against nonlinear plant
============================  ===============================================

On a scenario whose model has nonlinear options ``metrics.json`` has a
``plant_change`` entry (None otherwise): what is nonlinear (``nonlinear``), the
linear plant it is compared with (``linear_plant``), the controllers designed
on the linearisation (``model_based``), the linear runs' metrics
(``linear_runs``) and, per run and metric, ``{linear, nonlinear, change,
relative}`` (``runs``; :func:`halfcar_mj.compare.plant.change`).

:func:`write_report` stages the CSVs, plots and video in a hidden folder
(:func:`halfcar_mj._io.staged_dir`) and moves them into place only when all of
them exist; ``metrics.json`` and ``report.md`` are written last, each
atomically. A failure while staging leaves the previous report untouched.
``metrics.json`` lists the files of the report (``files``); a rerun into the
same folder removes the files of the previous report that the new one does not
write again (a ``skyhook.csv`` of an earlier run), and only those: a file this
tool did not write is never touched, and an earlier ``compare.mp4`` is kept
when the new run renders no video (the report says it is from an earlier run).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np

from halfcar_mj import _figure, _io, _table
from halfcar_mj.compare import claims as C
from halfcar_mj.compare.claims import TUNED_LABEL
from halfcar_mj.compare.extra import (
    EXTRA_DESCRIPTIONS,
    EXTRA_UNITS,
    INITIAL_WINDOW,
    SETTLING_DWELL,
    event_time,
)
from halfcar_mj.compare.plant import MODEL_BASED, PLANT_FIGURE, nonlinear_features, section
from halfcar_mj.compare.plots import PLOT_FILES, plant_figure, write_plots
from halfcar_mj.errors import HalfcarError
from halfcar_mj.metrics import metric_descriptions, metric_units
from halfcar_mj.scenario import first_event
from halfcar_mj.vehicles import layout

__all__ = ["CSV_COLUMNS", "CSV_UNITS", "VIDEO_FILE", "REPORT_FILES", "write_csv",
           "metrics_json", "report_md", "assumptions", "previous_files", "write_report"]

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
#: The comparison video's file name.
VIDEO_FILE = "compare.mp4"
#: The still of the first road event, written with the video.
POSTER_FILE = "poster.png"
#: Fixed file names a report may hold besides the per-run ``<run>.csv``.
REPORT_FILES: tuple[str, ...] = (*PLOT_FILES.values(), PLANT_FIGURE, VIDEO_FILE, POSTER_FILE,
                                 "metrics.json", "report.md")


# --------------------------------------------------------------------------- CSV, JSON


def csv_columns(result) -> tuple[tuple[str, str, np.ndarray], ...]:
    """(name, unit, values) of each CSV column of a run; the pitch car's are :data:`CSV_COLUMNS`.

    Parameters
    ----------
    result : SimResult
        The run.
    """
    lay = result.layout
    if lay.vehicle == "pitch":
        arrays = [result.t, *result.x.T, *result.u.T, *result.road.T, result.z_c, result.phi,
                  result.z_c_acc, result.phi_acc, *result.tire_load.T]
        return tuple((n, CSV_UNITS[n], a) for n, a in zip(CSV_COLUMNS, arrays))
    cols = [("t", "s", result.t)]
    cols += [(n, "m" if i < lay.nq else "m/s", result.x[:, i])
             for i, n in enumerate(lay.state_names)]
    cols += [(a, "N", result.u[:, j]) for j, a in enumerate(lay.actuator_names)]
    cols += [(c.element("road_z"), "m", result.road[:, j]) for j, c in enumerate(lay.corners)]
    cols.append(("z_c", "m", result.z_c))
    for name, unit in (("phi", "rad"), ("roll", "rad")):
        if getattr(result, name) is not None:
            cols.append((name, unit, getattr(result, name)))
    cols.append(("z_c_acc", "m/s^2", result.z_c_acc))
    for name in ("phi_acc", "roll_acc"):
        if getattr(result, name) is not None:
            cols.append((name, "rad/s^2", getattr(result, name)))
    cols += [(c.element("tire_load"), "N", result.tire_load[:, j])
             for j, c in enumerate(lay.corners)]
    return tuple(cols)


def write_csv(result, path: Path) -> None:
    """One run as CSV (:func:`csv_columns`; pitch car :data:`CSV_COLUMNS`), 10 digits.

    Parameters
    ----------
    result : SimResult
        The run to write.
    path : Path
        CSV file to write.
    """
    cols = csv_columns(result)
    np.savetxt(path, np.column_stack([c[2] for c in cols]), fmt="%.10g", delimiter=",",
               header=",".join(c[0] for c in cols), comments="")


def _jsonable(obj):
    """Replace non-finite floats by None and numpy types by Python ones."""
    if isinstance(obj, C.Claim):
        return _jsonable(obj.to_dict())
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


def metrics_json(data, files: list[str] | None = None) -> dict:
    """The JSON document of ``metrics.json`` (non-finite numbers become null).

    Parameters
    ----------
    data : Comparison
        The result of :func:`halfcar_mj.compare.compare`.
    files : list of str, optional
        Names of the files this report writes into its folder (``files``), which
        a rerun into the same folder may remove.

    Returns
    -------
    dict
    """
    sc = data.scenario
    first = next(iter(data.results.values()))
    runs = {}
    for label, r in data.results.items():
        runs[label] = {
            "controller": "fuzzy" if label == TUNED_LABEL else r.controller,
            "settings": r.controller_settings,
            "metrics": data.metrics[label],
            "extra": data.extra[label],
            "csv": f"{label}.csv",
            "samples": len(r.t), "dt": r.dt, "control_dt": r.control_dt,
        }
    doc = {
        "scenario": sc.to_dict(),
        "params": sc.vehicle.to_dict(),
        "cost": {"Q_diag": np.diag(data.Q).tolist(), "R_diag": np.diag(data.R).tolist(),
                 "convention": "J = integral (x'Qx + u'Ru) dt by the trapezoid rule over the "
                               "samples of the CSV (states x1..x8, applied forces u_f, u_r); "
                               "no 1/2 factor"},
        "units": {"metrics": metric_units(first.layout), "extra": EXTRA_UNITS,
                  "csv": {n: u for n, u, _ in csv_columns(first)}},
        "null_means": "a non-finite value (a settling time of inf: not settled in the record)",
        "runs": runs,
        "modes_passive": data.modes,
        "lqr_x0_cost": data.lqr_x0_cost,
        "seed": {"J": C.SEED_J, "ratio_tol": C.RATIO_TOL,
                 "reduction_band": list(C.REDUCTION_BAND),
                 "settling_band": list(C.SETTLING_BAND), "initial_window": INITIAL_WINDOW,
                 "settling_dwell": SETTLING_DWELL,
                 "motion_measures": list(C.MOTION_MEASURES),
                 "force_measures": list(C.FORCE_MEASURES),
                 "noise_floor": C.NOISE_FLOOR, "measure_units": C.MEASURE_UNITS},
        "claims": list(data.claims),
        "claims_tuned": list(data.claims_tuned),
        "claims_note": data.claims_note,
        "tuning": data.tuning,
        "plant_change": _plant_json(data),
        "files": list(files) if files is not None else [],
    }
    return _jsonable(doc)


def _plant_json(data) -> dict | None:
    """``metrics.json``'s ``plant_change``: the linear against the nonlinear plant, or None."""
    if not data.plant_change:
        return None
    return {
        "nonlinear": list(data.nonlinear),
        "linear_plant": "the same scenario with suspension = None (the linear spring and "
                        "damper) and tire = 'point'",
        "model_based": list(MODEL_BASED),
        "design": "the model-based controllers are designed on the linearisation at "
                  "equilibrium, for both plants",
        "change": "nonlinear - linear, in the metric's unit; relative = change / |linear|, "
                  "null where the linear value is about 0 or a value is not finite",
        "linear_runs": {label: {"metrics": data.linear_metrics[label],
                                "extra": data.linear_extra[label],
                                "csv": f"{label}-linear.csv"}
                        for label in data.linear_results},
        "runs": data.plant_change,
    }


# --------------------------------------------------------------------------- markdown


def _short(values) -> str:
    if values is None:
        return "?"
    vals = [float(x) for x in values]
    if len(set(np.round(vals, 9))) == 1:
        return f"{vals[0]:.4g} (all)"
    return "[" + ", ".join(f"{x:.3g}" for x in vals) + "]"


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
    rows = _road_rows(sc, results)
    rows.append(("speed", f"{sc.speed:g} m/s ({3.6 * sc.speed:g} km/h), constant"))
    rows.append(("vehicle type", f"{sc.vehicle_name} car ({type(sc.vehicle).__name__})"))
    rows.append(("initial error", _initial_error(sc)))
    for note in getattr(sc, "notes", ()):
        rows.append(("note", note))
    rows.append(("duration", f"{sc.duration:g} s from t = 0"))
    rows.append(("cost weights Q, R", (
        f"Q = diag(1 / x_max^2), x_max = {list(sc.x_max)}; R = diag(1 / u_max^2), "
        f"u_max = {list(sc.u_max)} N (Bryson's rule, eq. 17; the paper gives no values)"
    )))
    rows.append(("cost convention", "J = integral (x'Qx + u'Ru) dt without eq. (16)'s 1/2 and "
                                    "without the terminal term (our J / 2 is the paper's)"))
    for label, r in results.items():
        rows += _controller_rows(sc, label, r)
    dt = sc.model.timestep
    rate = sc.control_dt if sc.control_dt is not None else dt
    rows.append(("control rate", f"every {rate * 1e3:g} ms ({1.0 / rate:g} Hz), zero-order hold"))
    rows.append(("integrator / timestep", f"MuJoCo {sc.model.integrator}, {dt * 1e3:g} ms"))
    rows.append(("actuators", f"ideal force, saturation at {list(sc.model.u_max)} N, lag "
                              f"{sc.model.actuator_lag:g} s"))
    v = sc.vehicle
    lay = layout(v)
    damping = " / ".join(f"{c.tire_damping:g}" for c in lay.corners)
    rows.append(("tire damping", (
        f"{damping} N s/m ({' / '.join(n or 'the corner' for n in lay.corner_names)}); "
        "Table 2 lists b2 = 7020 N s/m but the paper's equations (2)-(5) omit it"
    )))
    rows.append(("tires", "unilateral (can lift off)" if sc.model.unilateral_tires
                 else "bilateral linear springs (never lift off), as in the paper's equations"))
    plant = _plant_row(sc)
    if plant:
        rows.append(("nonlinear plant", plant))
    ref = type(v)().to_dict()
    diff = {k: val for k, val in v.to_dict().items() if ref[k] != val}
    rows.append(("vehicle", "the defaults of " + type(v).__name__ + " (see its docstring)"
                 + (f", except {diff}" if diff else "")))
    return rows


def _plant_row(sc) -> str:
    """The nonlinear options of the model in words ("" for the linear plant)."""
    features = nonlinear_features(sc.model)
    if not features:
        return ""
    return ("; ".join(features) + " (`[model]`); the model-based controllers are designed on "
            "the linearisation at equilibrium")


def _road_rows(sc, results: dict) -> list[tuple[str, str]]:
    """The road row of :func:`assumptions`: the road and when the front wheel meets it."""
    rows: list[tuple[str, str]] = []
    road = dict(sc.road_spec)
    kind = road.pop("kind")
    t_ev = event_time(next(iter(results.values())))
    meets = f"the front wheel meets it at t = {t_ev:.2f} s"
    first = f"first feature under the front wheel at t = {t_ev:.2f} s"
    if kind == "flat":
        meets = first = "no road event (a flat road, as the scenario asks)"
    elif not _event_in_run(sc):
        ev = first_event(sc)
        when = (f"at t = {ev.time:.2f} s" if math.isfinite(ev.time) else
                "never (speed 0)" if math.isfinite(ev.distance) else "never")
        meets = first = (f"the run ends at {sc.duration:g} s before any wheel meets it "
                         f"(the first would {when}): this run shows no road response")
    if kind == "bump":
        rows.append(("speed bump", (
            f"{road.get('shape', 'cosine')} bump, height {road.get('amplitude', 0.1):g} m, "
            f"length {road.get('bump_length', 3.0):g} m, starting {road.get('start', 20.0):g} m "
            f"along the road; {meets}"
        )))
    else:
        opts = ", ".join(f"{k} = {v}" for k, v in road.items())
        rows.append(("road", f"{kind} ({opts}); {first}" if opts else f"{kind}; {first}"))
    return rows


def _controller_rows(sc, label: str, r) -> list[tuple[str, str]]:
    """The rows of :func:`assumptions` on one run's controller (its weights, gains, MFs)."""
    rows: list[tuple[str, str]] = []
    s = r.controller_settings
    if label == "lqr" or r.controller == "lqr":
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
    return rows


def _initial_error(sc) -> str:
    """The scenario's initial error in words (bounce and body angles at t = 0)."""
    x0 = np.asarray(sc.x0, dtype=float)
    lay = layout(sc.vehicle)
    P, V = lay.state_maps()
    q = np.linalg.solve(P, x0[:lay.nq])  # road at 0 height
    parts = [f"z_c = {q[0]:.4g} m"]
    for i, dof in enumerate(lay.body_dofs[1:], start=1):
        parts.append(f"{'phi' if dof == 'pitch' else dof} = {q[i]:.4g} rad")
    rest = "at rest" if not np.any(x0[lay.nq:]) else "moving"
    return f"x0 = {x0.tolist()} (the state): {', '.join(parts)}, {rest}"


def _claims_section(data) -> list[str]:
    L = ["## The seed paper's claims", ""]
    if data.claims_note:
        return L + [f"Not judged: {data.claims_note}.", ""]
    sc = data.scenario
    L += ["The paper reports J = 4.46e7 (passive), 2.90e7 (fuzzy) and 1.92e7 (LQR) but "
          "never gives the Q and R behind them, so **the absolute J depends entirely on "
          "Q, R and cannot be reproduced**; compare the ratios (C2-C4) first. Verdicts are "
          "computed from our numbers by the rule in the last column.", ""]
    if sc.name != "seed":
        L += [f"The claims concern the paper's own bump scenario; on `{sc.name}` they are "
              "our extrapolation of them.", ""]

    def bold(c) -> str:
        return f"**{c.verdict}**"

    if data.claims_tuned:
        L += _table.table(
            ["id", "claim", "paper", "ours", "verdict", "ours, fuzzy-tuned",
             "verdict, fuzzy-tuned", "rule"],
            [[c.id, c.claim, c.paper, c.ours, bold(c), t.ours, bold(t), c.rule]
             for c, t in zip(data.claims, data.claims_tuned)])
    else:
        L += _table.table(["id", "claim", "paper", "ours", "verdict", "rule"],
                          [[c.id, c.claim, c.paper, c.ours, bold(c), c.rule]
                           for c in data.claims])
    floors = ", ".join(f"{v:g} {u}" for u, v in C.NOISE_FLOOR.items())
    L += ["", f"A verdict is **n/a** when a quantity the claim compares is at or below its "
          f"noise floor ({floors}): a verdict from rounding noise proves nothing.",
          "", "Reductions are 1 - LQR / fuzzy (positive: LQR lower). Measures: "
          "`rms_z_c`, `rms_phi` over the whole record; `peak_z_c_after`, `peak_phi_after` "
          "from the bump on (the whole-record peak of z_c is the initial error for every "
          f"controller); `u_abs_t0` = max |u| at t = 0; `u_abs_max_initial` = max |u| over "
          f"the first {INITIAL_WINDOW:g} s. Settling times come from the record only.", ""]
    if data.lqr_x0_cost is not None:
        ex = data.extra["lqr"]
        L += [f"Check: the LQR's optimal cost of the initial error alone is x0' S x0 = "
              f"{data.lqr_x0_cost:.4g}; its MuJoCo run accumulated "
              f"{ex['J_before_event']:.4g} before the bump (t < {ex['t_event']:.2f} s) and "
              f"{ex['J_after_event']:.4g} after. The LQR is optimal for the initial error, "
              "not for an unannounced bump, which is why another controller can beat it on "
              "J over the whole run.", ""]
    return L


def _event_in_run(sc) -> bool:
    """True when a wheel meets a road event within the run (never on a flat road)."""
    if sc.road_spec.get("kind") == "flat":
        return False
    return first_event(sc).time <= sc.duration


def _modes_section(data) -> list[str]:
    body = [md for md in data.modes if md["kind"] in ("bounce", "pitch")]
    why = ""
    if body:
        slow = body[0]
        why = ("The body modes are damped at " + ", ".join(
            f"{md['damping_ratio']:.3f} ({md['kind']}, {md['damped_freq_hz']:.2f} Hz)"
            for md in body) + f" of critical, so the slowest decays to 2 % in ln(50) / sigma = "
            f"{slow['settling_2pct_s']:.1f} s. ")
        ts = data.extra.get("passive", {}).get("settling_time_z_c_after", math.nan)
        if math.isfinite(ts) and not _event_in_run(data.scenario):
            why += (f"The passive run settles {ts:.1f} s after t = 0 (no road event in this "
                    "run; paper: about 50 s). ")
        elif math.isfinite(ts):
            why += (f"The passive run settles {ts:.1f} s after the first road event "
                    "(paper: about 50 s). ")
        elif "passive" in data.extra:
            why += "The passive run has not settled by the end of its record. "
    L = ["## Passive modes (analytic A)", "", why + "Eigenvalues of the passive A with the "
         "scenario's vehicle; kind from the eigenvector (body vs wheel velocities, bounce vs "
         "pitch kinetic energy).", ""]
    L += _table.table(
        ["mode", "natural frequency (Hz)", "damped frequency (Hz)", "damping ratio",
         "decay rate (1/s)", "2 % settling ln(50)/sigma (s)"],
        [[md["kind"], f"{md['freq_hz']:.3f}", f"{md['damped_freq_hz']:.3f}",
          f"{md['damping_ratio']:.3f}", f"{md['decay_rate']:.3f}",
          f"{md['settling_2pct_s']:.2f}"] for md in data.modes])
    return L


def _tuning_section(data) -> list[str]:
    tu = data.tuning
    if not tu:
        return []
    L = ["", "## Fuzzy gains tuned for J", "",
         f"{tu['method']} on the log of the gains, {tu['n_runs']} runs "
         f"({tu['seconds']:.1f} s), bounds {tu['bounds']}.", ""]
    L += _table.table(["run", "e_scale (m)", "de_scale (m/s)", "force_scale (N)", "J"],
                      [[key, tu[key]["options"]["e_scale"], tu[key]["options"]["de_scale"],
                        tu[key]["options"]["force_scale"], tu[key]["J"]]
                       for key in ("default", "tuned")])
    cmp = ""
    if "lqr" in data.metrics:
        jt, jl = tu["tuned"]["J"], data.metrics["lqr"]["J"]
        cmp = (f" The tuned fuzzy J ({jt:.4g}) is {'below' if jt < jl else 'above'} the "
               f"LQR's ({jl:.4g}).")
    L += ["", f"Tuned / default J = {tu['ratio']:.3f}.{cmp} The claims table shows the "
          "verdicts with both fuzzy runs: how much the paper's conclusion depends on gains "
          "it does not publish.", ""]
    return L


def report_md(data, files: dict[str, str], video: str | None = None,
              kept_video: str | None = None) -> str:
    """The markdown report.

    Parameters
    ----------
    data : Comparison
        The result of :func:`halfcar_mj.compare.compare`.
    files : dict of str to str
        Plot files inside the report folder, by plot name (:data:`PLOT_FILES`).
    video : str, optional
        Name of the comparison video this run rendered (none when omitted).
    kept_video : str, optional
        Name of a video in the folder from an earlier run, kept but not re-rendered.

    Returns
    -------
    str
    """
    sc = data.scenario
    lay = next(iter(data.results.values())).layout
    units, descriptions = metric_units(lay), metric_descriptions(lay)
    labels = list(data.results)
    m = data.metrics
    L = [f"# Controller comparison: scenario `{sc.name}`", "", sc.description or "", "",
         f"Runs: {', '.join(labels)}. Every number below is computed from these MuJoCo runs; "
         "the per-run time series are in the CSV files and every metric in `metrics.json`.", ""]
    L += _claims_section(data)
    L += _modes_section(data)
    L += ["", "## Assumptions (what the paper leaves open, and what this run used)", ""]
    L += _table.table(["topic", "value"], assumptions(sc, data.results))
    L += _tuning_section(data)
    L += ["", "## Metrics", ""]
    rows = [[f"`{key}`", unit, *(m[lab][key] for lab in labels),
             descriptions.get(key, "")] for key, unit in units.items()]
    rows += [[f"`{key}`", unit, *(data.extra[lab][key] for lab in labels),
              EXTRA_DESCRIPTIONS[key]] for key, unit in EXTRA_UNITS.items()
             if key in data.extra[labels[0]]]
    L += _table.table(["metric", "unit", *labels, "meaning"], rows)
    if data.plant_change:
        L += ["", *section(data.nonlinear, data.plant_change, {**units, **EXTRA_UNITS},
                           PLANT_FIGURE)]
    L += ["", "## Plots", "",
          f"![road under the wheels]({files['road']})", "",
          f"![bounce and pitch]({files['bounce_pitch']})", "",
          f"![actuator forces]({files['forces']})", "",
          f"![cost]({files['cost']})", ""]
    if video:
        L += [f"Video: [{video}]({video})", "", f"![the first road event]({POSTER_FILE})", ""]
    elif kept_video:
        L += [f"`{kept_video}` in this folder is from an earlier compare; this run rendered "
              "no video (use `--video`).", ""]
    L += ["## Files", "", "- `metrics.json`: everything above, machine-readable",
          *[f"- `{lab}.csv`: columns {', '.join(CSV_COLUMNS)} (SI units)" for lab in labels],
          *[f"- `{lab}-linear.csv`: the same run on the linear plant"
            for lab in data.linear_results], ""]
    return "\n".join(L)


# --------------------------------------------------------------------------- the folder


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

    Parameters
    ----------
    out : Path
        The report folder.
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
        names = [r["csv"] for r in doc["runs"].values()
                 if isinstance(r, dict) and isinstance(r.get("csv"), str)]
        names += [*PLOT_FILES.values(), "metrics.json", "report.md"]
        try:
            if f"]({VIDEO_FILE})" in (out / "report.md").read_text():
                names += [VIDEO_FILE, POSTER_FILE]  # the poster is written with the video
        except (OSError, UnicodeDecodeError):
            pass
    return {n for n in names if _written_by_us(n)}


def write_report(data, out: Path, video: Callable[[Path], object] | None = None
                 ) -> dict[str, Path]:
    """Write the report folder (see the module docstring); returns name -> path.

    Parameters
    ----------
    data : Comparison
        The result of :func:`halfcar_mj.compare.compare`.
    out : Path
        Report folder (created if needed).
    video : callable, optional
        ``video(path)`` renders the comparison video to ``path``; when given,
        ``compare.mp4`` is part of the report. Without it an earlier
        ``compare.mp4`` in ``out`` is left as it was.

    Returns
    -------
    dict of str to Path
        Every file of this report, by name.
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise HalfcarError(f"--out {out} exists and is not a folder")
    labels = list(data.results)
    names = [f"{label}.csv" for label in labels] + list(PLOT_FILES.values())
    if data.linear_results:
        names += [f"{label}-linear.csv" for label in data.linear_results] + [PLANT_FIGURE]
    if video is not None:
        names += [VIDEO_FILE, POSTER_FILE]
    written = [*names, "metrics.json", "report.md"]
    kept = VIDEO_FILE if video is None and (out / VIDEO_FILE).is_file() else None
    doc = metrics_json(data, written)
    text = report_md(data, dict(PLOT_FILES), VIDEO_FILE if video is not None else None, kept)
    old = previous_files(out)
    t_event = data.extra[labels[0]]["t_event"]
    with _io.staged_dir(out) as stage:
        for label, r in data.results.items():
            write_csv(r, stage / f"{label}.csv")
        write_plots(data.results, data.scenario.name, data.Q, data.R, stage, t_event)
        if data.linear_results:
            for label, r in data.linear_results.items():
                write_csv(r, stage / f"{label}-linear.csv")
            _figure.save(plant_figure(data.results, data.linear_results,
                                      data.scenario.model.suspension, t_event),
                         stage / PLANT_FIGURE)
        if video is not None:
            video(stage / VIDEO_FILE)
        # Everything is staged: take the previous report out of service (its
        # report.md first) before the new files move in; keep an earlier video (and
        # its poster).
        stale = (old - set(written) - {VIDEO_FILE, POSTER_FILE}) | {"report.md",
                                                                    "metrics.json"}
        for name in ["report.md", *sorted(stale - {"report.md"})]:
            old_path = out / name
            if old_path.is_symlink() or old_path.is_file():
                old_path.unlink()
    _io.write_json(out / "metrics.json", doc)
    _io.write_text(out / "report.md", text)
    return {name: out / name for name in written}
