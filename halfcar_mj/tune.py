"""Tune the fuzzy PD controller's scaling gains to minimise the cost J.

The seed paper does not give its fuzzy controller's scaling gains, and they
decide how well it does. :func:`tune_fuzzy` searches ``e_scale`` (m),
``de_scale`` (m/s) and ``force_scale`` (N) for the lowest
``J = integral (x'Qx + u'Ru) dt`` (:func:`halfcar_mj.metrics.cost`, with the
scenario's [cost] Q, R) of a MuJoCo run of the scenario. Everything else of the
controller (its rule base, membership functions, what the error is) stays as the
scenario sets it.

Search
------
Nelder-Mead (``scipy.optimize.minimize``) in the logarithm of the three gains,
inside the bounds :data:`BOUNDS` (``force_scale`` at most the actuator limit
``u_max``), starting from the scenario's (default) gains with a simplex that
doubles or halves each gain (whichever stays inside the bounds). The starting
point is a vertex of the simplex, so the result is never worse than the default.
Nelder-Mead is deterministic; ``method="differential-evolution"`` is the
global alternative (seeded by ``seed``; it costs ``15 x 3`` runs a generation).
A fuzzy run of the 12 s seed scenario costs about 0.3 s here, so the default
40 iterations take 10-25 s.
"""

from __future__ import annotations

import math
import time

import numpy as np

from halfcar_mj import _checks
from halfcar_mj._progress import progress
from halfcar_mj.errors import ParameterError, SimulationError
from halfcar_mj.metrics import cost
from halfcar_mj.scenario import load_scenario
from halfcar_mj.simulate import simulate

#: Searched gains and their bounds (low, high); force_scale's high end is min(u_max).
BOUNDS: dict[str, tuple[float, float]] = {
    "e_scale": (0.005, 0.5),
    "de_scale": (0.02, 5.0),
    "force_scale": (100.0, math.inf),
}
#: Gains of :class:`~halfcar_mj.controllers.fuzzy.FuzzyPDController` when not set.
DEFAULT_GAINS: dict[str, float] = {"e_scale": 0.05, "de_scale": 0.5, "force_scale": 3000.0}
#: Search methods of :func:`tune_fuzzy`.
METHODS: tuple[str, ...] = ("nelder-mead", "differential-evolution")
_NAMES = tuple(BOUNDS)
#: Cost given to a run that diverges or fails.
_FAILED = 1e30


def _bounds(scenario) -> np.ndarray:
    u_max = float(min(scenario.model.u_max))
    b = np.array([BOUNDS[k] for k in _NAMES], dtype=float)
    b[2, 1] = u_max
    if b[2, 1] <= b[2, 0]:
        raise ParameterError(
            f"actuator u_max ({u_max:g} N) must exceed the lowest force_scale {b[2, 0]:g} N"
        )
    return b


def fuzzy_cost(scenario, gains: dict, base_options: dict | None = None) -> float:
    """J of one fuzzy run of ``scenario`` with the given gains (``_FAILED`` if it diverges).

    Parameters
    ----------
    scenario : Scenario
        The loaded scenario to run.
    gains : dict of str to float
        Fuzzy scaling gains: ``e_scale`` (m), ``de_scale`` (m/s), ``force_scale`` (N).
    base_options : dict, optional
        Other fuzzy controller options; ``gains`` override them.

    Returns
    -------
    float
        J = integral (x'Qx + u'Ru) dt of the run.
    """

    Q, R = scenario.weights()
    opts = dict(base_options or {})
    opts.update(gains)
    try:
        r = simulate("fuzzy", scenario, controller_options=opts)
    except SimulationError:
        return _FAILED
    j = cost(r.t, r.x, r.u, Q, R)
    return j if math.isfinite(j) else _FAILED


def tune_fuzzy(scenario="seed", maxiter: int = 40, seed: int = 0,
               method: str = "nelder-mead") -> dict:
    """Search the fuzzy scaling gains that minimise J on a scenario.

    Parameters
    ----------
    scenario : str, path or Scenario
        Shipped name, TOML path or Scenario.
    maxiter : int
        Optimiser iterations (Nelder-Mead: also at most ``2 maxiter + 4`` runs;
        differential evolution: generations), >= 1.
    seed : int
        Seed of differential evolution (Nelder-Mead is deterministic).
    method : {"nelder-mead", "differential-evolution"}

    Returns
    -------
    dict
        ``scenario`` (name), ``method``, ``seed``, ``maxiter``, ``bounds``
        (gain -> [low, high]), ``default`` and ``tuned`` (each ``{"options":
        controller options, "J": cost}``), ``ratio`` (tuned J / default J),
        ``n_runs``, ``seconds`` and ``history`` (one ``[e_scale, de_scale,
        force_scale, J]`` per run, in order).
    """

    maxiter = _checks.integer("maxiter", maxiter, low=1)
    seed = _checks.integer("seed", seed, low=0)
    method = _checks.choice("method", method, METHODS)
    sc = load_scenario(scenario)
    bounds = _bounds(sc)
    base = dict(sc.controller_options.get("fuzzy", {}))
    start = np.array([float(base.get(k, DEFAULT_GAINS[k])) for k in _NAMES])
    start = np.clip(start, bounds[:, 0], bounds[:, 1])
    logb = np.log(bounds)
    history: list[list[float]] = []
    cache: dict[tuple, float] = {}
    # At most this many runs: the start, then the optimiser's evaluations.
    most = 2 * maxiter + 5 if method == "nelder-mead" else 1 + 15 * 3 * (maxiter + 1)
    t0 = time.perf_counter()
    with progress(most, f"tune fuzzy on {sc.name}", "run") as bar:

        def objective(z: np.ndarray) -> float:
            gains = np.exp(np.clip(z, logb[:, 0], logb[:, 1]))
            key = tuple(np.round(gains, 12))
            if key not in cache:
                cache[key] = fuzzy_cost(sc, dict(zip(_NAMES, gains.tolist())), base)
                history.append([*gains.tolist(), cache[key]])
                bar.update(1)
                bar.set_postfix(J=f"{min(r[3] for r in history):.4g}", refresh=False)
            return cache[key]

        res = _search(objective, method, maxiter, seed, start, logb)
    j_default = history[0][3]
    # The best run seen (the optimiser's answer is the best vertex, but be explicit).
    best = min(history, key=lambda row: row[3])
    if best[3] > j_default:  # pragma: no cover - the start is always evaluated
        best = [*start.tolist(), j_default]
    tuned_opts = {**base, **dict(zip(_NAMES, best[:3]))}
    return {
        "scenario": sc.name,
        "method": method,
        "seed": seed,
        "maxiter": maxiter,
        "bounds": {k: bounds[i].tolist() for i, k in enumerate(_NAMES)},
        "default": {"options": {**base, **dict(zip(_NAMES, start.tolist()))}, "J": j_default},
        "tuned": {"options": tuned_opts, "J": best[3]},
        "ratio": best[3] / j_default,
        "n_runs": len(history),
        "seconds": time.perf_counter() - t0,
        "optimizer_message": str(getattr(res, "message", "")),
        "history": history,
    }


def _search(objective, method: str, maxiter: int, seed: int, start: np.ndarray,
            logb: np.ndarray):
    """Run the optimiser on log-gains from ``start``; the start is evaluated first."""
    from scipy import optimize  # lazy: scipy.optimize is heavy and only tuning needs it

    z0 = np.log(start)
    objective(z0)
    if method == "nelder-mead":
        simplex = [z0]
        for i in range(3):
            z = z0.copy()
            up = z0[i] + math.log(2.0)
            z[i] = up if up <= logb[i, 1] else z0[i] - math.log(2.0)
            z[i] = float(np.clip(z[i], logb[i, 0], logb[i, 1]))
            simplex.append(z)
        return optimize.minimize(
            objective, z0, method="Nelder-Mead", bounds=logb.tolist(),
            options={"maxiter": maxiter, "maxfev": 2 * maxiter + 4,
                     "initial_simplex": np.array(simplex), "xatol": 1e-3, "fatol": 1e-6},
        )
    return optimize.differential_evolution(
        objective, logb.tolist(), maxiter=maxiter, popsize=15, seed=seed, polish=False,
        x0=z0, tol=1e-6,
    )


def describe(result: dict) -> str:
    """A few lines for the terminal: default and tuned gains and J.

    Parameters
    ----------
    result : dict
        The result of :func:`tune_fuzzy`.

    Returns
    -------
    str
    """
    lines = [f"tune fuzzy on {result['scenario']} ({result['method']}, "
             f"{result['n_runs']} runs, {result['seconds']:.1f} s)"]
    for key in ("default", "tuned"):
        o = result[key]["options"]
        lines.append(
            f"  {key:<8} J = {result[key]['J']:.6g}   e_scale = {o['e_scale']:.4g} m, "
            f"de_scale = {o['de_scale']:.4g} m/s, force_scale = {o['force_scale']:.4g} N"
        )
    lines.append(f"  tuned / default J = {result['ratio']:.4f}")
    return "\n".join(lines)
