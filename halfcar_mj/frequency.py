r"""Frequency responses of the half-car: analytic curves and MuJoCo sine sweeps.

What is plotted
---------------
The magnitude, per unit road **displacement**, of six outputs (the analytic
model's outputs (:func:`~halfcar_mj.analytic.output_matrices`) without the tire
deflections): body vertical acceleration at the CG, pitch acceleration, front
and rear suspension travel x1, x2 and front and rear dynamic tire load, for the
passive car and the LQR closed loop.

The model's disturbance is the road *velocity* w = dz_r/dt, so a transfer from
road displacement is ``G_z(jw) = jw G_w(jw)``. Two inputs are shown:

* ``front``: the road displacement under the front wheel alone, ``jw G_wf``
  (dotted curves);
* ``road``: a road profile driven over at speed ``v``; the rear wheel sees the
  front wheel's input ``tau = (l1 + l2) / v`` later, so
  ``G_road = jw (G_wf + G_wr e^{-jw tau})`` (solid curves). This is the
  transfer the MuJoCo sine sweep measures: a road profile always feeds both
  wheels.

The analytic responses are ``C (jwI - A)^-1 B + D`` evaluated directly
(:func:`halfcar_mj.analytic.frequency_response`), never through polynomials.
For the LQR, ``u = -K x`` is folded in: ``A_cl = A - B K`` and the outputs'
direct force terms become ``C_cl = C - D_u K``.

MuJoCo sine sweep
-----------------
At each sine frequency the MuJoCo model drives at ``speed`` over a sine road of
small amplitude (default 1 mm; bilateral tires, no actuator saturation, so the
model is linear) starting under the front wheel at t = 0. After the slowest
closed-loop mode has decayed to ``transient_tol`` of its initial amplitude
(plus the wheelbase delay) a sinusoid at the known frequency, plus a constant,
is fitted by least squares over a whole number of periods, to each output and
to the road height under the front wheel; the ratio of the two complex
amplitudes is the measured ``G_road``. Dividing by the *measured* road
fundamental removes the small attenuation of the road's piecewise-linear
heightfield (about 0.1 % at 50 samples per wavelength).

The physics timestep of a sine run is ``min(timestep, 1 / (steps_per_period
f))``: the semi-implicit Euler integrator's error grows with ``w dt``, and for
the LQR closed loop (stiff gains on the tire deflection and corner velocity) the
body acceleration is a near cancellation of the actuator and suspension forces,
and at 20 Hz (at 20 m/s a bounce notch of the wheelbase filter: front and rear
inputs arrive in anti-phase) a 1 ms step misses the analytic LQR body
acceleration by about 19 %, 0.25 ms by 4 %; 1000 steps per period keeps every
point within 1 % (0.9 % worst, that same point).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from halfcar_mj import _checks, _figure, _io, _table, analytic
from halfcar_mj import road as roadmod
from halfcar_mj._progress import progress
from halfcar_mj.controllers import make
from halfcar_mj.errors import ParameterError
from halfcar_mj.model import ModelOptions
from halfcar_mj.params import VehicleParams, params_or_default
from halfcar_mj.scenario import Scenario
from halfcar_mj.simulate import simulate

#: Outputs of the Bode plots (pitch car).
BODE_OUTPUTS: tuple[str, ...] = (
    "z_c_acc", "phi_acc", "travel_f", "travel_r", "dyn_tire_load_f", "dyn_tire_load_r",
)
#: Unit of each output per unit road displacement.
BODE_UNITS: dict[str, str] = {
    "z_c_acc": "(m/s^2)/m",
    "phi_acc": "(rad/s^2)/m",
    "travel_f": "m/m",
    "travel_r": "m/m",
    "dyn_tire_load_f": "N/m",
    "dyn_tire_load_r": "N/m",
}
#: Plot titles of the outputs.
BODE_TITLES: dict[str, str] = {
    "z_c_acc": "body acceleration at the CG",
    "phi_acc": "pitch acceleration",
    "travel_f": "front suspension travel x1",
    "travel_r": "rear suspension travel x2",
    "dyn_tire_load_f": "front dynamic tire load",
    "dyn_tire_load_r": "rear dynamic tire load",
}
#: Default frequencies of the MuJoCo sine runs, Hz.
DEFAULT_SINE_HZ: tuple[float, ...] = tuple(float(f) for f in np.geomspace(0.5, 20.0, 10))
#: Controllers of the Bode plots.
BODE_CONTROLLERS: tuple[str, ...] = ("passive", "lqr")

#: The analytic output (:func:`halfcar_mj.analytic.output_names`) of each Bode output.
_ANALYTIC_NAME: dict[str, str] = {
    "z_c_acc": "body_acc", "phi_acc": "pitch_acc", "travel_f": "travel_front",
    "travel_r": "travel_rear", "dyn_tire_load_f": "tire_load_front",
    "dyn_tire_load_r": "tire_load_rear",
}


# --------------------------------------------------------------------------- analytic


def closed_loop(params: VehicleParams, K: np.ndarray | None = None):
    """State-space (A, B_w, C, D_w) of the car under ``u = -K x`` (K = 0: passive).

    Parameters
    ----------
    params : VehicleParams
        Vehicle parameters.
    K : array (2, 8), optional
        State-feedback gain, N per state unit (None: passive).

    Returns
    -------
    A_cl (8, 8), B1 (8, 2), C_cl (6, 8), D_w (6, 2)
        For the outputs :data:`BODE_OUTPUTS` and the road-velocity inputs.
    """
    A, B, B1 = analytic.matrices(params)
    C, D, D1, names = analytic.output_matrices(params)
    idx = [names.index(_ANALYTIC_NAME[name]) for name in BODE_OUTPUTS]
    K = np.zeros((2, 8)) if K is None else np.asarray(K, dtype=float)
    C_cl = C - D @ K
    return A - B @ K, B1, C_cl[idx], D1[idx]


def analytic_response(params: VehicleParams, K, freqs_hz, speed: float) -> dict:
    """Complex responses per unit road displacement.

    Parameters
    ----------
    params : VehicleParams
    K : array (2, 8) or None
        State-feedback gain (None: passive).
    freqs_hz : array_like
        Frequencies in Hz, > 0.
    speed : float
        Forward speed in m/s, > 0 (sets the front-to-rear delay).

    Returns
    -------
    dict
        ``"front"``: (F, 6) response to the front-wheel road displacement alone;
        ``"road"``: (F, 6) response to a road profile at ``speed``.
    """
    f = np.asarray(freqs_hz, dtype=float)
    A, B1, C, D = closed_loop(params, K)
    G = analytic.frequency_response(A, B1, C, D, f)  # per unit road velocity
    jw = 2j * np.pi * f
    tau = params.wheelbase / speed
    front = jw[:, None] * G[:, :, 0]
    road = jw[:, None] * (G[:, :, 0] + G[:, :, 1] * np.exp(-jw * tau)[:, None])
    return {"front": front, "road": road}


# --------------------------------------------------------------------------- MuJoCo


def _fit(t: np.ndarray, y: np.ndarray, omega: float) -> np.ndarray:
    """Complex amplitude(s) c with y ~ Im(c e^{jwt}) + const, by least squares."""
    X = np.column_stack([np.sin(omega * t), np.cos(omega * t), np.ones_like(t)])
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    return coef[0] + 1j * coef[1]


@dataclass(frozen=True)
class SineRun:
    """How a sine run of :func:`sine_point` is driven and fitted.

    Attributes
    ----------
    amplitude : float
        Road sine amplitude, m.
    speed : float
        Forward speed, m/s.
    timestep : float
        Largest simulation time step, s.
    steps_per_period : int
        Least number of time steps per sine period (sets a smaller time step if needed).
    transient_tol : float
        Fraction the slowest closed-loop transient must decay to before fitting.
    fit_seconds : float
        Least length of the steady-state window fitted, s (at least 4 periods).
    """

    amplitude: float = 1e-3
    speed: float = 20.0
    timestep: float = 1e-3
    steps_per_period: int = 1000
    transient_tol: float = 1e-3
    fit_seconds: float = 1.0


def sine_point(params: VehicleParams, controller, freq_hz: float,
               run: SineRun | None = None) -> dict:
    """Measure G_road at one frequency in MuJoCo (see the module notes).

    Parameters
    ----------
    params : VehicleParams
        Vehicle parameters.
    controller : str or Controller
        Controller name or instance (a linear state feedback for a valid Bode point).
    freq_hz : float
        Sine frequency in Hz, > 0.
    run : SineRun, optional
        Amplitude, speed, time step and fit window (the defaults of :class:`SineRun`).

    Returns
    -------
    dict
        ``response``: (6,) complex, per unit road displacement; ``timestep``,
        ``duration`` (s), ``peak_u`` (N, largest commanded force: the run is
        linear only if it stays below the actuator limit).
    """

    ctrl = make(controller, params) if isinstance(controller, str) else controller
    K = np.asarray(getattr(ctrl, "K", np.zeros((2, 8))), dtype=float)
    A_cl = closed_loop(params, K)[0]
    sigma = float(np.min(-np.linalg.eigvals(A_cl).real))
    if sigma <= 0:
        raise ParameterError(f"the {controller} closed loop is not stable; no steady state")
    run = SineRun() if run is None else run
    speed, amplitude = run.speed, run.amplitude
    f = float(freq_hz)
    period = 1.0 / f
    dt = min(run.timestep, period / run.steps_per_period)
    t_settle = params.wheelbase / speed + math.log(1.0 / run.transient_tol) / sigma
    n_per = max(4, math.ceil(run.fit_seconds / period))
    duration = t_settle + n_per * period + 2 * dt
    s_start = 5.0 + params.cg_to_rear
    front0 = s_start + params.cg_to_front  # the sine starts under the front wheel at t = 0
    length = front0 + speed * duration + 5.0
    road = roadmod.sine(amplitude=amplitude, wavelength=speed / f, start=front0,
                        length=length, ds=0.02)
    sc = Scenario(name=f"sine-{f:g}Hz", speed=speed, duration=duration, s_start=s_start,
                  model=ModelOptions(timestep=dt, unilateral_tires=False))
    r = simulate(ctrl, sc, params=params, road=road, speed=speed)
    t = r.t
    window = (t >= t_settle) & (t < t_settle + n_per * period - 0.5 * dt)
    dyn = r.tire_load - r.static_tire_load
    if r.phi_acc is None:
        raise ParameterError(f"sine_point needs a car with pitch, got the {r.vehicle} car")
    ys = np.column_stack([r.z_c_acc, r.phi_acc, r.x[:, 0], r.x[:, 1], dyn[:, 0], dyn[:, 1]])
    tw = t[window]
    z_in = _fit(tw, r.road[window, 0], 2 * np.pi * f)
    y_out = _fit(tw, ys[window], 2 * np.pi * f)
    return {"response": y_out / z_in, "timestep": dt, "duration": duration,
            "peak_u": float(np.max(np.abs(r.u_cmd)))}


# --------------------------------------------------------------------------- driver


def bode(params: VehicleParams | None = None, controllers=BODE_CONTROLLERS,  # noqa: PLR0913
         sine_hz=DEFAULT_SINE_HZ, *, amplitude: float = 1e-3, speed: float = 20.0,
         curve_hz=None, mujoco: bool = True, steps_per_period: int = 1000,
         timestep: float = 1e-3) -> dict:
    """Analytic frequency responses and (optionally) the MuJoCo sine-run points.

    Its keyword options are those of ``halfcar bode``, one to one (the CLI passes
    them through), so they stay separate keywords; :class:`SineRun` groups them
    for each sine run.

    Parameters
    ----------
    params : VehicleParams, optional
        Vehicle (seed Table 2 when omitted).
    controllers : sequence of {"passive", "lqr"}
        Each is a linear state feedback; the LQR uses its default Bryson weights.
    sine_hz : sequence of float
        Frequencies of the MuJoCo sine runs, Hz.
    amplitude : float
        Road sine amplitude in m (small: the check is in the linear regime).
    speed : float
        Forward speed in m/s.
    curve_hz : array_like, optional
        Frequencies of the analytic curves (default 300 log-spaced, 0.1-30 Hz).
    mujoco : bool
        Run the MuJoCo sine runs (False: analytic curves only).
    steps_per_period : int
        Least number of MuJoCo time steps per sine period of a sine point.
    timestep : float
        Largest physics step of a sine run, s (smaller at high frequency, see
        :func:`sine_point`).

    Returns
    -------
    dict
        JSON-ready except for complex arrays under ``"curves"`` / ``"points"``
        (see :func:`to_json`). ``max_rel_error`` is the largest
        ``| |G_mujoco| / |G_analytic| - 1 |`` over every point and output.
    """

    p = params_or_default(params)
    speed = _checks.number("speed", speed, "m/s", low=0.0, strict=True)
    amplitude = _checks.number("amplitude", amplitude, "m", low=0.0, strict=True)
    curve_hz = np.geomspace(0.1, 30.0, 300) if curve_hz is None else np.asarray(curve_hz, float)
    sine = np.asarray(sine_hz, dtype=float)
    out: dict = {"params": p.to_dict(), "speed": speed, "amplitude": amplitude,
                 "outputs": list(BODE_OUTPUTS), "units": BODE_UNITS, "curve_hz": curve_hz,
                 "sine_hz": sine, "controllers": {}}
    timestep = _checks.number("timestep", timestep, "s", low=0.0, strict=True)
    run = SineRun(amplitude=amplitude, speed=speed, timestep=timestep,
                  steps_per_period=steps_per_period)
    worst = 0.0
    controllers = list(controllers)
    n_runs = len(controllers) * len(sine) if mujoco else 0
    with progress(n_runs or None, "bode sine runs", "run", quiet=not n_runs) as bar:
        for name in controllers:
            entry = _bode_entry(p, make(name, p), curve_hz, sine, run, mujoco, bar)
            if mujoco:
                worst = max(worst, float(np.max(np.abs(entry["rel_error"]))))
            out["controllers"][name] = entry
    out["max_rel_error"] = worst if mujoco else None
    return out


def _bode_entry(p, ctrl, curve_hz, sine, run: SineRun, mujoco: bool, bar) -> dict:
    """One controller's curves and (with ``mujoco``) its sine points; ``bar`` counts runs."""
    K = getattr(ctrl, "K", None)
    entry: dict = {"curves": analytic_response(p, K, curve_hz, run.speed)}
    entry["analytic_at_sine"] = analytic_response(p, K, sine, run.speed)["road"]
    if mujoco:
        pts = []
        for f in sine:
            pts.append(sine_point(p, ctrl, f, run))
            bar.update(1)
        meas = np.array([pt["response"] for pt in pts])
        rel = np.abs(meas) / np.abs(entry["analytic_at_sine"]) - 1.0
        entry.update(mujoco=meas, rel_error=rel, timestep=[pt["timestep"] for pt in pts],
                     peak_u=max(pt["peak_u"] for pt in pts))
    return entry


def _mag_phase(z: np.ndarray) -> dict:
    return {"mag": np.abs(z).tolist(), "phase_deg": np.degrees(np.angle(z)).tolist()}


def to_json(result: dict) -> dict:
    """The :func:`bode` result as plain JSON (magnitudes and phases in degrees)."""
    out = {k: result[k] for k in ("params", "speed", "amplitude", "outputs", "units",
                                  "max_rel_error")}
    out["curve_hz"] = np.asarray(result["curve_hz"]).tolist()
    out["sine_hz"] = np.asarray(result["sine_hz"]).tolist()
    out["input"] = ("road displacement (m); 'front': front wheel only, 'road': road profile "
                    "at speed (rear delayed by wheelbase/speed)")
    ctrls = {}
    for name, e in result["controllers"].items():
        c: dict = {}
        for i, o in enumerate(BODE_OUTPUTS):
            d = {"front": _mag_phase(e["curves"]["front"][:, i]),
                 "road": _mag_phase(e["curves"]["road"][:, i]),
                 "analytic_at_sine": _mag_phase(e["analytic_at_sine"][:, i])}
            if "mujoco" in e:
                d["mujoco"] = _mag_phase(e["mujoco"][:, i])
                d["rel_error"] = e["rel_error"][:, i].tolist()
            c[o] = d
        if "timestep" in e:
            c["sine_timestep"] = e["timestep"]
            c["peak_u"] = e["peak_u"]
        ctrls[name] = c
    out["controllers"] = ctrls
    return out


def table_md(result: dict) -> str:
    """Markdown tables of analytic vs MuJoCo magnitudes at the sine frequencies.

    Parameters
    ----------
    result : dict
        The result of :func:`bode`.

    Returns
    -------
    str
    """
    lines = [
        "# Frequency response: analytic model vs MuJoCo sine runs",
        "",
        f"Input: road displacement driven over at {result['speed']:g} m/s (rear wheel "
        f"delayed by wheelbase / speed), sine amplitude {result['amplitude'] * 1e3:g} mm, "
        "bilateral tires. Magnitudes per metre of road; the error is "
        "|G_mujoco| / |G_analytic| - 1.",
        "",
    ]
    if result.get("max_rel_error") is not None:
        lines += [f"Largest deviation over all points: {100 * result['max_rel_error']:.3f} %.", ""]
    header = ["f (Hz)", *(f"{o} [{BODE_UNITS[o]}]" for o in BODE_OUTPUTS)]
    for name, e in result["controllers"].items():
        rows = []
        for k, f in enumerate(result["sine_hz"]):
            cells = [_table.num(f, 3)]
            for i in range(len(BODE_OUTPUTS)):
                a = _table.num(abs(e["analytic_at_sine"][k, i]))
                if "mujoco" in e:
                    m = _table.num(abs(e["mujoco"][k, i]))
                    cells.append(f"{a} / {m} ({100 * e['rel_error'][k, i]:+.2f} %)")
                else:
                    cells.append(a)
            rows.append(cells)
        lines += [f"## {name}", "", *_table.table(header, rows), ""]
    lines += ["Cells: analytic / MuJoCo (deviation).", ""]
    return "\n".join(lines)


def plot_figure(result: dict):
    """Six log-log magnitude panels (x in Hz) with the MuJoCo points; returns the Figure.

    Parameters
    ----------
    result : dict
        The result of :func:`bode`.
    """
    fig, axes = _figure.figure(3, 2, height=10.0, width=11.0, sharex=False)
    colors = {"passive": "tab:blue", "lqr": "tab:orange"}
    fh = np.asarray(result["curve_hz"])
    for i, (ax, o) in enumerate(zip(axes, BODE_OUTPUTS)):
        for name, e in result["controllers"].items():
            col = colors.get(name, None)
            ax.loglog(fh, np.abs(e["curves"]["road"][:, i]), color=col, lw=1.6,
                      label=f"{name}: road at {result['speed']:g} m/s")
            ax.loglog(fh, np.abs(e["curves"]["front"][:, i]), color=col, lw=1.0, ls=":",
                      label=f"{name}: front wheel only")
            if "mujoco" in e:
                ax.loglog(result["sine_hz"], np.abs(e["mujoco"][:, i]), "o", color=col,
                          mfc="none", ms=6, label=f"{name}: MuJoCo sine runs")
        ax.set_title(BODE_TITLES[o])
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel(f"|G| {BODE_UNITS[o]}")
    axes[0].legend(fontsize=7)
    return fig


def write_bode(result: dict, out: Path) -> dict[str, Path]:
    """Write ``bode.png``, ``bode.json`` and ``bode.md`` into ``out`` (all or none).

    Parameters
    ----------
    result : dict
        The result of :func:`bode`.
    out : Path
        Folder to write into (created if needed).

    Returns
    -------
    dict of str to Path
        ``png``, ``json`` and ``md`` paths.
    """

    out = Path(out)
    names = {"png": "bode.png", "json": "bode.json", "md": "bode.md"}
    doc = _io.json_text(to_json(result))
    text = table_md(result)
    with _io.staged_dir(out) as stage:
        _figure.save(plot_figure(result), stage / names["png"], dpi=110)
        (stage / names["json"]).write_text(doc)
        (stage / names["md"]).write_text(text)
    return {k: out / v for k, v in names.items()}
