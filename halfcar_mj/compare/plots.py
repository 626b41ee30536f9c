"""The compare report's figures (one style: :mod:`halfcar_mj._figure`).

Each ``*_figure`` function returns a matplotlib Figure (no pyplot, no global
backend); :func:`write_plots` saves the four PNGs.

=====================  ======================================================
file                   content
=====================  ======================================================
``road.png``           road under both wheels vs time (the seed's Fig. 4)
``bounce_pitch.png``   z_c and phi vs time, every run (Fig. 5)
``forces.png``         u_f and u_r vs time (Fig. 6)
``cost.png``           cost integrand x'Qx + u'Ru (dimensionless) and J vs time
=====================  ======================================================

On a nonlinear scenario :func:`plant_figure` draws the linear against the
nonlinear plant (``linear_vs_nonlinear.png``, written by the report).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from halfcar_mj import _figure, cost, metrics
from halfcar_mj.suspension import per_corner

__all__ = ["PLOT_FILES", "PLANT_RUNS", "road_figure", "motion_figure", "forces_figure",
           "cost_figure", "plant_figure", "write_plots"]

#: Plot name -> file name inside the report folder.
PLOT_FILES: dict[str, str] = {"road": "road.png", "bounce_pitch": "bounce_pitch.png",
                              "forces": "forces.png", "cost": "cost.png"}
#: Runs that :func:`plant_figure` draws when the comparison has them (else its first two).
PLANT_RUNS: tuple[str, ...] = ("passive", "lqr")
#: Most samples of a run drawn per curve.
MAX_POINTS: int = 4000


def _every(r, limit: int = MAX_POINTS) -> slice:
    """A stride that keeps at most about ``limit`` samples of a run for plotting."""
    return slice(None, None, max(1, len(r.t) // limit))


def road_figure(results: dict, scenario_name: str):
    """Road height under both wheels vs time (first run), mm.

    Parameters
    ----------
    results : dict of str to SimResult
        The runs (all on the same road).
    scenario_name : str
        Scenario name for the title.
    """
    first = next(iter(results.values()))
    fig, (ax,) = _figure.figure(1, height=3.6)
    k = _every(first)
    for j, corner in enumerate(_corner_labels(first)):
        ax.plot(first.t[k], first.road[k, j] * 1e3, ("-", "--", "-.", ":")[j % 4],
                label=f"{corner} wheel")
    ax.set_ylabel("road height (mm)")
    ax.set_xlabel("time (s)")
    ax.set_title(f"Road under the wheels ({scenario_name}, {first.speed:g} m/s)")
    ax.legend()
    return fig


def motion_figure(results: dict, t_event: float = 0.0):
    """Bounce z_c (mm) and pitch / roll (mrad, where the vehicle has them) of every run.

    Parameters
    ----------
    results : dict of str to SimResult
        The runs, by label.
    t_event : float
        Time of the first road event in s (a dotted line; none at 0).
    """
    first = next(iter(results.values()))
    angles = [(n, lab) for n, lab in (("phi", "pitch phi (mrad, + nose down)"),
                                      ("roll", "roll (mrad, + left side up)"))
              if getattr(first, n, None) is not None]
    fig, axes = _figure.figure(1 + len(angles), height=3.3 * (1 + len(angles)))
    for label, r in results.items():
        k = _every(r)
        axes[0].plot(r.t[k], r.z_c[k] * 1e3, label=label, lw=1.2)
        for ax, (name, _) in zip(axes[1:], angles):
            ax.plot(r.t[k], getattr(r, name)[k] * 1e3, label=label, lw=1.2)
    axes[0].set_ylabel("bounce z_c (mm)")
    for ax, (_, ylabel) in zip(axes[1:], angles):
        ax.set_ylabel(ylabel)
    axes[-1].set_xlabel("time (s)")
    axes[0].set_title("Body bounce" + "".join(f" and {n.split()[0]}" for _, n in angles))
    if t_event > 0:
        for a in axes:
            a.axvline(t_event, color="0.5", lw=0.8, ls=":")
    axes[0].legend()
    return fig


def forces_figure(results: dict):
    """Applied actuator forces (N, one panel per actuator) of every run vs time.

    Parameters
    ----------
    results : dict of str to SimResult
        The runs, by label.
    """
    first = next(iter(results.values()))
    corners = _corner_labels(first)
    fig, axes = _figure.figure(len(corners), height=max(3.3, 3.0 * len(corners)))
    for label, r in results.items():
        k = _every(r)
        for j, ax in enumerate(axes):
            ax.plot(r.t[k], r.u[k, j], label=label, lw=1.2)
    for ax, corner in zip(axes, corners):
        ax.set_ylabel(f"{corner} force (N)")
    axes[-1].set_xlabel("time (s)")
    axes[0].set_title("Actuator forces (applied)")
    axes[0].legend()
    return fig


def _corner_labels(result) -> list[str]:
    """Readable corner names of a result (``front``, ``rear left`` ...; ``the`` for one)."""
    lay = getattr(result, "layout", None)
    names = lay.corner_names if lay is not None else ("front", "rear")
    return [n.replace("_", " ") or "the" for n in names]


def cost_figure(results: dict, Q, R, j_unit: str = "cost units"):
    """Cost integrand x'Qx + u'Ru (dimensionless, log axis) and accumulated J vs time.

    The log axis's limits come from the data (:func:`halfcar_mj._figure.log_limits`):
    every positive sample is shown, down to 24 decades below the peak. Exact
    zeros (a car at rest) cannot be drawn on a log axis and are left out.

    Parameters
    ----------
    results : dict of str to SimResult
        The runs, by label.
    Q : numpy.ndarray
        (8, 8) state weight (1 / state unit squared).
    R : numpy.ndarray
        (2, 2) force weight (1/N^2).
    j_unit : str
        Unit of J for the axis label.
    """
    # scipy.integrate costs ~0.6 s to import; only this figure uses it.
    from scipy import integrate

    fig, (a1, a2) = _figure.figure(2, height=6.5)
    drawn = []
    for label, r in results.items():
        g = metrics.cost_integrand(cost.cost_vector(r), r.u, Q, R)
        k = _every(r)
        acc = integrate.cumulative_trapezoid(g, r.t, initial=0)
        shown = np.where(g[k] > 0, g[k], np.nan)
        drawn.append(shown)
        a1.plot(r.t[k], shown, label=label, lw=1.0)
        a2.plot(r.t[k], acc[k], label=label, lw=1.2)
    a1.set_yscale("log")
    limits = _figure.log_limits(drawn)
    if limits is not None:
        a1.set_ylim(*limits)
    a1.set_ylabel("x'Qx + u'Ru (dimensionless)")
    a2.set_ylabel(f"accumulated J ({j_unit})")
    a2.set_xlabel("time (s)")
    a1.set_title("Cost integrand and accumulated cost")
    a2.legend()
    return fig


def plant_figure(results: dict, linear: dict, suspension=None, t_event: float = 0.0):
    """Body acceleration and suspension travel, linear (dashed) against nonlinear plant.

    One panel for the body's vertical acceleration (m/s^2) and one per corner
    for its suspension travel (mm, + extension), with the runs of
    :data:`PLANT_RUNS` (or the first two): solid on the nonlinear plant, dashed
    on the linear one, one colour per run. Where a corner has stops, their
    clearances are dotted lines.

    Parameters
    ----------
    results : dict of str to SimResult
        The runs on the nonlinear plant, by label.
    linear : dict of str to SimResult
        The same runs on the linear plant, by label.
    suspension : Suspension or tuple of Suspension, optional
        The model's suspension elements (for the stop clearances).
    t_event : float
        Time of the first road event in s (a dotted line; none at 0).
    """
    labels = [k for k in PLANT_RUNS if k in results and k in linear]
    if not labels:
        labels = [k for k in results if k in linear][:2]
    first = results[labels[0]]
    corners = _corner_labels(first)
    fig, axes = _figure.figure(1 + len(corners), height=2.6 * (1 + len(corners)))
    for i, label in enumerate(labels):
        colour = f"C{i}"
        for plant, r, ls in (("nonlinear", results[label], "-"),
                             ("linear", linear[label], "--")):
            k = _every(r)
            axes[0].plot(r.t[k], r.z_c_acc[k], ls, color=colour, lw=1.0,
                         label=f"{label}, {plant} plant")
            for j, ax in enumerate(axes[1:]):
                ax.plot(r.t[k], r.travel[k, j] * 1e3, ls, color=colour, lw=1.0)
    stops = per_corner(suspension, len(corners)) if suspension is not None else None
    for j, (ax, corner) in enumerate(zip(axes[1:], corners)):
        ax.set_ylabel(f"{corner} travel (mm)")
        s = stops[j] if stops is not None else None
        for stop, sign in ((getattr(s, "bump_stop", None), -1.0),
                           (getattr(s, "rebound_stop", None), 1.0)):
            if stop is not None:
                ax.axhline(sign * stop.clearance * 1e3, color="0.3", lw=0.8, ls=":")
    axes[0].set_ylabel("body acceleration (m/s²)")
    axes[-1].set_xlabel("time (s)")
    axes[0].set_title("Linear (dashed) and nonlinear (solid) plant; dotted: stop clearances")
    if t_event > 0:
        for a in axes:
            a.axvline(t_event, color="0.5", lw=0.8, ls=":")
    axes[0].legend(fontsize=8)
    return fig


def write_plots(results: dict, scenario_name: str, Q, R, folder: Path,
                t_event: float = 0.0) -> dict[str, str]:
    """Write the four PNGs of :data:`PLOT_FILES` into ``folder``.

    Parameters
    ----------
    results : dict of str to SimResult
        The runs, by label.
    scenario_name : str
        Scenario name (road plot title).
    Q, R : numpy.ndarray
        Weights of the cost J.
    folder : Path
        Folder to write into.
    t_event : float
        Time of the first road event, s.

    Returns
    -------
    dict of str to str
        :data:`PLOT_FILES`.
    """

    folder = Path(folder)
    figs = {
        "road": road_figure(results, scenario_name),
        "bounce_pitch": motion_figure(results, t_event),
        "forces": forces_figure(results),
        "cost": cost_figure(results, Q, R, "cost units"),
    }
    for name, fig in figs.items():
        _figure.save(fig, folder / PLOT_FILES[name])
    return dict(PLOT_FILES)
