"""Linear against nonlinear plant: every controller on the scenario and on its linear twin.

A scenario whose model has nonlinear options (suspension elements,
:attr:`~halfcar_mj.model.ModelOptions.linear_suspension` False, or a tire other
than the point tire) is also run on its **linear plant**: the same scenario
with ``suspension = None`` and ``tire = "point"`` (:func:`linear_plant`). The
controllers are the same objects on both plants: the model-based ones
(:data:`MODEL_BASED`) are designed on the linearisation at equilibrium
whichever plant they drive. :func:`plant_change` gives, per run and per metric
of the report's table, the linear value, the nonlinear value and the change;
:func:`section` is the report's part on it.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from halfcar_mj import _table
from halfcar_mj.compare.claims import NOISE_FLOOR
from halfcar_mj.compare.extra import EXTRA_UNITS

__all__ = ["MODEL_BASED", "PLANT_FIGURE", "nonlinear_features", "linear_plant", "change",
           "plant_change", "section"]

#: Controllers designed on a model (the linearisation at equilibrium), by name.
MODEL_BASED: tuple[str, ...] = ("lqr", "hinf", "mpc", "preview")
#: File of the linear-against-nonlinear figure in the report folder.
PLANT_FIGURE: str = "linear_vs_nonlinear.png"
#: A linear value at or below this fraction of the nonlinear one counts as 0 (no relative
#: change is given then, only the absolute one).
_RELATIVE_FLOOR: float = 1e-6
#: Noise floor of a value of a unit that :data:`~halfcar_mj.compare.claims.NOISE_FLOOR`
#: does not list (m/s^2, s, W, ...).
_DEFAULT_FLOOR: float = 1e-9


def nonlinear_features(model: Any) -> tuple[str, ...]:
    """What makes a model nonlinear, in words; empty for the linear plant.

    Parameters
    ----------
    model : ModelOptions
        The scenario's model options.

    Returns
    -------
    tuple of str
        ``"suspension elements: damper, bump_stop, ..."`` when
        ``model.linear_suspension`` is False, ``"tire = 'contact'"`` when the
        model has a ``tire`` other than ``"point"``.
    """
    what = []
    if not model.linear_suspension:
        s = model.suspension
        items = [s] if not isinstance(s, tuple) else list(s)
        names = sorted({n for x in items for n in x.names()},
                       key=("damper", "spring", "bump_stop", "rebound_stop").index)
        what.append("suspension elements: " + ", ".join(names))
    tire = getattr(model, "tire", "point")  # the tire field comes with the contact tire
    if tire != "point":
        what.append(f"tire = {tire!r}")
    return tuple(what)


def linear_plant(scenario: Any) -> Any:
    """The same scenario on the linear plant: ``suspension = None``, ``tire = "point"``.

    Parameters
    ----------
    scenario : Scenario
        A scenario (linear or not).

    Returns
    -------
    Scenario
        Equal to ``scenario`` in everything but its model's suspension (None)
        and tire (``"point"``, when the model has the field).
    """
    changes: dict[str, Any] = {"suspension": None}
    if hasattr(scenario.model, "tire"):
        changes["tire"] = "point"
    return dataclasses.replace(scenario, model=dataclasses.replace(scenario.model, **changes))


def change(linear: float, nonlinear: float, unit: str = "") -> dict:
    """The linear value, the nonlinear value and how far it moved.

    Parameters
    ----------
    linear, nonlinear : float
        The metric on the linear and on the nonlinear plant.
    unit : str
        The metric's unit (it sets the value below which the linear value counts as 0).

    Returns
    -------
    dict
        ``linear``, ``nonlinear``, ``change`` (nonlinear - linear, in the
        metric's unit; None when either is not finite) and ``relative``
        ((nonlinear - linear) / |linear|; None when either is not finite or the
        linear value is about 0: at or below the unit's noise floor, or
        1e-6 of the nonlinear value).
    """
    lin, nl = float(linear), float(nonlinear)
    if not (math.isfinite(lin) and math.isfinite(nl)):
        return {"linear": lin, "nonlinear": nl, "change": None, "relative": None}
    floor = max(NOISE_FLOOR.get(unit, _DEFAULT_FLOOR), _RELATIVE_FLOOR * abs(nl))
    rel = None if abs(lin) <= floor else (nl - lin) / abs(lin)
    return {"linear": lin, "nonlinear": nl, "change": nl - lin, "relative": rel}


def plant_change(metrics: dict, extra: dict, linear_metrics: dict, linear_extra: dict,
                 units: dict) -> dict:
    """:func:`change` of every metric of every run, by run label then metric name.

    Parameters
    ----------
    metrics, extra : dict of str to dict
        The runs on the nonlinear plant (``metrics.summary``, ``extra_metrics``).
    linear_metrics, linear_extra : dict of str to dict
        The same runs on the linear plant.
    units : dict of str to str
        Unit of each ``metrics.summary`` key (:func:`halfcar_mj.metrics.metric_units`).

    Returns
    -------
    dict of str to dict of str to dict
    """
    out: dict = {}
    for label in metrics:
        row = {k: change(linear_metrics[label][k], metrics[label][k], u)
               for k, u in units.items() if k in metrics[label]}
        row.update({k: change(linear_extra[label][k], extra[label][k], u)
                    for k, u in EXTRA_UNITS.items() if k in extra[label]})
        out[label] = row
    return out


def _cell(c: dict) -> str:
    """``linear -> nonlinear (+x %)``, or the absolute change where the linear value is ~0."""
    text = f"{c['linear']:.4g} → {c['nonlinear']:.4g}"
    if c["change"] is None:
        return text
    if c["relative"] is None:
        return f"{text} (Δ {c['change']:+.3g})"
    return f"{text} ({100.0 * c['relative']:+.1f} %)"


def section(features: tuple[str, ...], changes: dict, units: dict, figure: str | None
            ) -> list[str]:
    """The report's lines on the linear against the nonlinear plant.

    Parameters
    ----------
    features : tuple of str
        :func:`nonlinear_features` of the scenario's model.
    changes : dict
        :func:`plant_change` of the runs.
    units : dict of str to str
        Unit of every metric in ``changes`` (the report's table).
    figure : str, optional
        File of the linear-against-nonlinear figure.

    Returns
    -------
    list of str
    """
    labels = list(changes)
    model_based = [lab for lab in labels if lab in MODEL_BASED]
    L = ["## Linear and nonlinear plant", "",
         f"The scenario's model is nonlinear ({'; '.join(features)}). Every controller also "
         "ran on the **linear plant**: the same scenario with the linear suspension "
         "(`suspension = None`) and the point tire (`tire = \"point\"`). The controllers are "
         "the same on both plants: **LQR, H∞, MPC and preview are designed on the "
         "linearisation at equilibrium** (the linear model), whichever plant they drive"
         + (f" (here: {', '.join(model_based)})" if model_based else "")
         + "; passive, skyhook, groundhook, hybrid, semi-active and fuzzy use no plant "
         "model.", "",
         "Each cell is linear → nonlinear, with the relative change (or the absolute change "
         "Δ, in the metric's unit, where the linear value is about 0). The numbers are in "
         "`metrics.json` under `plant_change`; the linear runs' time series are in "
         "`<run>-linear.csv`.", ""]
    keys = [k for k in units if k in changes[labels[0]]]
    rows = [[f"`{k}`", units[k], *(_cell(changes[lab][k]) for lab in labels)] for k in keys]
    L += _table.table(["metric", "unit", *labels], rows)
    if figure:
        L += ["", f"![linear and nonlinear plant]({figure})"]
    return [*L, ""]
