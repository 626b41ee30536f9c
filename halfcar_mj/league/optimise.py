"""The one optimiser of the league: a seeded (1+1) evolution strategy in the unit cube.

Every controller is tuned by the same search with the same budget of
objective evaluations. The search works on the unit cube of the controller's
free parameters (log-scaled where the bounds say so, :mod:`.space`):

* evaluation 1 is the controller's default point;
* every later candidate is the incumbent plus a Gaussian step of size sigma
  per coordinate (reflected into [0, 1]), drawn from
  ``numpy.random.default_rng([seed, crc32(controller)])``, so a controller's
  candidates do not depend on which other controllers are in the league;
* sigma starts at 0.2, grows by 1.5 after a success and shrinks by
  1.5^(-1/4) after a failure (the 1/5 success rule), within [0.01, 0.5].

Candidates are compared by feasibility first (Deb's rule, no penalty weight):
a feasible candidate beats an infeasible one; two feasible ones compare by
the objective; two infeasible ones by their total constraint violation; a
failed run (diverged, refused design) loses to everything. The sequence of
candidates depends only on the seed and the results, not on the budget, so a
larger budget extends a shorter search.

Stopping (:func:`converged_at`): a search ends at evaluation ``k >=``
:data:`MIN_EVALUATIONS` (8) once its best feasible objective improved by at
most :data:`TOLERANCE` (1 %) over the last 25 % of its evaluations,
``best(k) >= 0.99 best(ceil(0.75 k))``, or at the budget cap; an infeasible
best never counts as converged. Because the candidates do not depend on the
budget, the stopping point does not either (below the cap).
"""

from __future__ import annotations

import math
import zlib

import numpy as np

SIGMA0: float = 0.2
SIGMA_RANGE: tuple[float, float] = (0.01, 0.5)
_UP, _DOWN = 1.5, 1.5 ** -0.25


def rank_key(result: dict) -> tuple:
    """Sort key of an evaluated candidate (smaller is better).

    Parameters
    ----------
    result : dict
        ``status`` (``"ok"`` or ``"failed"``), ``feasible`` (bool),
        ``objective`` (float) and ``violation`` (float >= 0).
    """
    if result.get("status") != "ok":
        return (2, 0.0)
    if result["feasible"]:
        return (0, float(result["objective"]))
    return (1, float(result["violation"]))


def reflect(z: np.ndarray) -> np.ndarray:
    """Reflect coordinates into [0, 1] (a step past a bound comes back inside).

    Parameters
    ----------
    z : numpy.ndarray
        Coordinates.
    """
    z = np.mod(z, 2.0)
    return np.where(z > 1.0, 2.0 - z, z)


class OnePlusOne:
    """Seeded (1+1)-ES with the 1/5 success rule on the unit cube.

    Parameters
    ----------
    start : array_like
        Unit coordinates of the first candidate (the controller's default).
    seed : int
        League seed (>= 0).
    name : str
        Controller name (mixed into the seed).
    """

    def __init__(self, start, seed: int, name: str) -> None:
        self.dim = int(np.size(start))
        self.best_z = np.asarray(start, dtype=float).reshape(-1)
        self.best: dict | None = None
        self.sigma = SIGMA0
        self.rng = np.random.default_rng([int(seed), zlib.crc32(name.encode())])
        self.count = 0
        self._pending: np.ndarray | None = None

    def ask(self) -> np.ndarray:
        """The next candidate's unit coordinates."""
        if self.count == 0 or self.dim == 0:
            z = self.best_z.copy()
        else:
            z = reflect(self.best_z + self.sigma * self.rng.standard_normal(self.dim))
        self._pending = z
        return z

    def tell(self, result: dict) -> bool:
        """Record the result of the last :meth:`ask`; True when it is the new incumbent.

        Parameters
        ----------
        result : dict
            As for :func:`rank_key`.
        """
        if self._pending is None:
            raise RuntimeError("tell() without ask()")
        z, self._pending = self._pending, None
        first = self.count == 0
        self.count += 1
        better = self.best is None or rank_key(result) < rank_key(self.best)
        if better:
            self.best_z, self.best = z, result
        if not first:
            self.sigma = float(np.clip(self.sigma * (_UP if better else _DOWN), *SIGMA_RANGE))
        return better


#: Fewest evaluations before the convergence rule may stop a search.
MIN_EVALUATIONS: int = 8
#: Largest relative improvement of the best feasible objective over the last
#: :data:`WINDOW` of the evaluations for a search to count as converged (1 %).
TOLERANCE: float = 0.01
#: Share of the evaluations that make the convergence window (the last 25 %).
WINDOW: float = 0.25


def best_so_far(history: list[dict]) -> list[float | None]:
    """The best feasible objective after each evaluation (None while none is feasible).

    Parameters
    ----------
    history : list of dict
        Evaluated candidates in order, as for :func:`rank_key`.

    Returns
    -------
    list of float or None
        Entry ``k - 1`` is the smallest objective among the feasible
        candidates of evaluations 1 .. k, in the objective's unit.
    """
    out: list[float | None] = []
    best: float | None = None
    for h in history:
        if rank_key(h)[0] == 0 and (best is None or float(h["objective"]) < best):
            best = float(h["objective"])
        out.append(best)
    return out


def window_start(k: int) -> int:
    """The evaluation ``ceil((1 - WINDOW) k)`` the convergence rule compares evaluation k with.

    Parameters
    ----------
    k : int
        Evaluations done (>= 1).
    """
    return max(1, math.ceil((1.0 - WINDOW) * k))


def improvement(bests: list[float | None], k: int) -> float | None:
    """Relative improvement of the best feasible objective over the last 25 % of k evaluations.

    Parameters
    ----------
    bests : list of float or None
        :func:`best_so_far` of the history.
    k : int
        Evaluations done (1 .. len(bests)).

    Returns
    -------
    float or None
        ``1 - best(k) / best(ceil(0.75 k))`` (>= 0; 0.01 is 1 %); None when
        best(k) is not feasible, inf when only best(k) is (the search became
        feasible inside the window).
    """
    now, then = bests[k - 1], bests[window_start(k) - 1]
    if now is None:
        return None
    if then is None:
        return math.inf
    return 1.0 - now / then if then > 0.0 else 0.0


def converged_at(history: list[dict], minimum: int = MIN_EVALUATIONS,
                 tolerance: float = TOLERANCE) -> int | None:
    """The first evaluation at which the convergence rule stops the search (None: never).

    The rule: stop at evaluation ``k >= minimum`` when the best feasible
    objective has improved by at most ``tolerance`` over the last 25 %, i.e.
    ``best(k) >= (1 - tolerance) best(ceil(0.75 k))``; an infeasible best never
    counts as converged (nor one that became feasible inside the window).

    Parameters
    ----------
    history : list of dict
        Evaluated candidates in order, as for :func:`rank_key`.
    minimum : int
        Fewest evaluations (default :data:`MIN_EVALUATIONS`).
    tolerance : float
        Largest relative improvement (default :data:`TOLERANCE`, 1 %).
    """
    bests = best_so_far(history)
    for k in range(max(1, minimum), len(bests) + 1):
        d = improvement(bests, k)
        if d is not None and d <= tolerance:
            return k
    return None


def convergence(history: list[dict], cap: int, fixed: bool = False) -> dict:
    """The verdict on one search: converged (and where), capped, or nothing to tune.

    Parameters
    ----------
    history : list of dict
        The search's evaluated candidates in order (it stopped at the rule or at ``cap``).
    cap : int
        The budget cap (evaluations).
    fixed : bool
        The controller has no free parameter (one evaluation, nothing to converge).

    Returns
    -------
    dict
        ``verdict`` (``"converged"``, ``"capped"`` or ``"fixed"``), ``converged``
        (bool), ``at`` (the stopping evaluation, None unless converged),
        ``evaluations`` (done), ``cap``, ``improvement`` (over the last 25 %
        of the evaluations done, relative; None for an infeasible best) and
        ``window`` (the evaluation it is measured from).
    """
    k = len(history)
    at = None if fixed else converged_at(history)
    verdict = "fixed" if fixed else "converged" if at is not None else "capped"
    d = improvement(best_so_far(history), k) if k else None
    return {"verdict": verdict, "converged": at is not None, "at": at, "evaluations": k,
            "cap": int(cap), "improvement": d, "window": window_start(k) if k else None}


def spread(values: list[float | None]) -> dict:
    """Spread of the tuned training objective over the optimiser seeds.

    Parameters
    ----------
    values : list of float or None
        Each seed's best feasible objective (None: that seed found no feasible point).

    Returns
    -------
    dict
        ``n`` (seeds), ``feasible`` (seeds with a feasible best), ``min``, ``max``
        (over those, in the objective's unit; None if none) and ``relative``
        (``(max - min) / min``; None unless at least one is feasible).
    """
    ok = [float(v) for v in values if v is not None]
    if not ok:
        return {"n": len(values), "feasible": 0, "min": None, "max": None, "relative": None}
    lo, hi = min(ok), max(ok)
    return {"n": len(values), "feasible": len(ok), "min": lo, "max": hi,
            "relative": (hi - lo) / lo if lo > 0.0 else 0.0}
