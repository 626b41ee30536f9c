"""Proof-carrying engine choice: ``engine = "mujoco" | "linear" | "auto"``.

``"linear"`` steps the analytic model's exact Euler map
(:mod:`halfcar_mj.engine.linear`) and refuses, in one line, what it cannot
represent. ``"auto"`` uses it only where it has been shown equal to MuJoCo:

* a **configuration** is the vehicle class, the controller (its name and
  options, or its type and settings), the model options (geometry included)
  and the control period; the parameters, road and speed are not part of it;
* the first run of a configuration in a process goes through both engines;
  their :func:`deviation` (max |delta| / peak over every state, force,
  acceleration and load column) is stored, and the MuJoCo result is returned;
* later runs of a configuration whose deviation is within ``linear_tolerance``
  run on the linear engine, every other run on MuJoCo;
* :func:`halfcar_mj.batch.simulate_many` re-checks a seeded fraction of the
  linear runs in MuJoCo and raises :class:`EngineMismatch` when one exceeds
  the tolerance (a sweep then fails instead of storing unproven numbers).

Every result says which engine produced it (``SimResult.engine``) and the
deviation measured for it or its configuration (``SimResult.engine_deviation``).
"""

from __future__ import annotations

import numpy as np

from halfcar_mj import _checks
from halfcar_mj.engine import cache, linear
from halfcar_mj.errors import HalfcarError, ParameterError, SimulationError

#: The engines a run may ask for.
ENGINES: tuple[str, ...] = ("mujoco", "linear", "auto")
#: Default largest max |delta| / peak for ``engine = "auto"`` to use the linear engine.
LINEAR_TOLERANCE: float = 1e-9
#: Default fraction of linear runs that ``simulate_many`` re-checks in MuJoCo.
RECHECK_FRACTION: float = 0.01
#: The SimResult fields compared, column by column.
FIELDS: tuple[str, ...] = (
    "x", "u", "u_cmd", "z_c", "phi", "roll", "z_c_acc", "phi_acc", "roll_acc", "tire_load",
    "travel", "tire_deflection", "corner_velocity", "wheel_velocity", "qpos", "qvel")


class EngineMismatch(HalfcarError, RuntimeError):
    """A linear run re-checked in MuJoCo deviated by more than the tolerance."""


def check_engine(engine, linear_tolerance) -> tuple[str, float]:
    """The engine name and tolerance, checked.

    Parameters
    ----------
    engine : str
        One of :data:`ENGINES`.
    linear_tolerance : float
        > 0 and < 1, relative.

    Raises
    ------
    ParameterError
    """
    _checks.choice("engine", engine, ENGINES)
    tol = _checks.number("linear_tolerance", linear_tolerance, "", low=0.0, strict=True)
    if tol >= 1.0:
        raise ParameterError(f"linear_tolerance must be < 1 (relative), got {tol:g}")
    return engine, float(tol)


def deviation(ref, got) -> float:
    """max |delta| / peak over every column of :data:`FIELDS` between two results.

    A column whose reference is identically zero counts as 0 if ``got`` is zero
    too and as infinite otherwise (conservative: auto then stays on MuJoCo).

    Parameters
    ----------
    ref : SimResult
        The MuJoCo run.
    got : SimResult
        The linear run of the same arguments.

    Returns
    -------
    float
    """
    worst = 0.0
    for name in FIELDS:
        a, b = getattr(ref, name), getattr(got, name)
        if a is None and b is None:
            continue
        if a is None or b is None or a.shape != b.shape:
            return float("inf")
        a = a.reshape(len(a), -1)
        b = b.reshape(len(b), -1)
        err = np.abs(a - b).max(axis=0)
        peak = np.abs(a).max(axis=0)
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = np.where(peak > 0, err / np.where(peak > 0, peak, 1.0),
                           np.where(err > 0, np.inf, 0.0))
        if not np.all(np.isfinite(err)):
            return float("inf")
        worst = max(worst, float(rel.max()))
    return worst


def compare_engines(ref, args, ctrl, every: int) -> float:
    """:func:`deviation` of the linear engine's run of ``args`` from MuJoCo's ``ref``.

    A linear run that fails (non-finite, out of bounds) counts as infinitely far.

    Parameters
    ----------
    ref : SimResult
        MuJoCo's run of ``args``.
    args : RunArgs
    ctrl : Controller
        A controller of its own for the linear run.
    every : int
        Physics steps per control period.
    """

    try:
        got = linear.simulate_linear(args, ctrl, every)
    except SimulationError:
        return float("inf")
    return deviation(ref, got)


def configuration(args, ctrl, every: int) -> tuple:
    """The configuration a proof covers: vehicle class, controller, model options, period.

    Parameters
    ----------
    args : RunArgs
    ctrl : Controller
        The built controller.
    every : int
        Physics steps per control period.
    """
    try:
        if isinstance(args.controller, str):
            who: tuple = ("by-name", args.controller, cache.freeze(args.options))
        else:
            settings = ctrl.settings() if hasattr(ctrl, "settings") else {}
            who = ("instance", type(ctrl).__name__, cache.freeze(settings))
    except TypeError:  # options that cannot be compared: a configuration of its own
        who = ("unique", id(ctrl))
    return (type(args.plant).__name__, who, args.opts, int(every))


def proven(key: tuple) -> float | None:
    """The deviation measured for a configuration in this thread, or None.

    Parameters
    ----------
    key : tuple
        From :func:`configuration`.
    """
    return cache.proof(key)


def record(key: tuple, value: float) -> None:
    """Store the deviation measured for a configuration.

    Parameters
    ----------
    key : tuple
        From :func:`configuration`.
    value : float
        max |delta| / peak.
    """
    cache.set_proof(key, value)


def recheck_failed(index: int, measured: float, tol: float) -> EngineMismatch:
    """The error of a re-checked linear run beyond the tolerance.

    Parameters
    ----------
    index : int
        The run.
    measured : float
        Its deviation.
    tol : float
        The tolerance.
    """
    return EngineMismatch(
        f"runs[{index}]: the linear engine deviates from MuJoCo by {measured:.3g} (max |delta| "
        f"/ peak) on a re-check, above linear_tolerance {tol:g}; use engine='mujoco' or a "
        "larger, stated linear_tolerance")
