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

Stopping (:func:`converged_at`): a search ends at evaluation ``k`` once its
best feasible objective improved by at most :data:`TOLERANCE` (1 %) over the
last 25 % of the budget, ``w = ceil(0.25 cap)`` evaluations:
``best(k) >= 0.99 best(k - w)``, with ``k >= max(`` :data:`MIN_EVALUATIONS`
``, w + 1)``; or at the cap. An infeasible best never counts as converged.
The window is a share of the cap, not of the evaluations done: a window of
25 % of k would be 2 evaluations at k = 8, and the (1+1)-ES, whose success
rate is held near 1/5, fails twice in a row about two times in three while it
is still improving (a stall, not convergence); ten evaluations at the paper
cap of 40 fail together about once in ten.

Refinement (:class:`Bisection`): a search that converged next to a
constraint stops at a feasible point some way inside the bound, and where
exactly depends on the seed. After the searches, the best feasible point of
all seeds is bisected towards the nearest evaluated candidate that was
better but infeasible, :data:`REFINE_STEPS` times, keeping the feasible end:
each step halves the distance to the bound, deterministically.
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
#: :data:`WINDOW` of the budget for a search to count as converged (1 %).
TOLERANCE: float = 0.01
#: Share of the budget cap that makes the convergence window (the last 25 %).
WINDOW: float = 0.25
#: Bisection steps of the constraint-boundary refinement (each halves the bracket).
REFINE_STEPS: int = 5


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


def window_length(cap: int) -> int:
    """Evaluations in the convergence window: ``ceil(WINDOW cap)``, at least 1.

    Parameters
    ----------
    cap : int
        The budget cap (evaluations, >= 1).
    """
    return max(1, math.ceil(WINDOW * int(cap)))


def window_start(k: int, cap: int) -> int:
    """The evaluation ``k - window_length(cap)`` (at least 1) that evaluation k is compared with.

    Parameters
    ----------
    k : int
        Evaluations done (>= 1).
    cap : int
        The budget cap (evaluations).
    """
    return max(1, k - window_length(cap))


def improvement(bests: list[float | None], k: int, cap: int) -> float | None:
    """Relative improvement of the best feasible objective over the last 25 % of the budget.

    Parameters
    ----------
    bests : list of float or None
        :func:`best_so_far` of the history.
    k : int
        Evaluations done (1 .. len(bests)).
    cap : int
        The budget cap (evaluations): the window is :func:`window_length` of it.

    Returns
    -------
    float or None
        ``1 - best(k) / best(k - w)`` (>= 0; 0.01 is 1 %); None when best(k)
        is not feasible, inf when only best(k) is (the search became feasible
        inside the window).
    """
    now, then = bests[k - 1], bests[window_start(k, cap) - 1]
    if now is None:
        return None
    if then is None:
        return math.inf
    return 1.0 - now / then if then > 0.0 else 0.0


def converged_at(history: list[dict], cap: int, minimum: int = MIN_EVALUATIONS,
                 tolerance: float = TOLERANCE) -> int | None:
    """The first evaluation at which the convergence rule stops the search (None: never).

    The rule: stop at evaluation ``k >= max(minimum, w + 1)``, ``w`` =
    :func:`window_length` (cap), when the best feasible objective has improved
    by at most ``tolerance`` over the last ``w`` evaluations, i.e.
    ``best(k) >= (1 - tolerance) best(k - w)``; an infeasible best never counts
    as converged (nor one that became feasible inside the window).

    Parameters
    ----------
    history : list of dict
        Evaluated candidates in order, as for :func:`rank_key`.
    cap : int
        The budget cap (evaluations); the window is 25 % of it.
    minimum : int
        Fewest evaluations (default :data:`MIN_EVALUATIONS`).
    tolerance : float
        Largest relative improvement (default :data:`TOLERANCE`, 1 %).
    """
    bests = best_so_far(history)
    for k in range(max(1, minimum, window_length(cap) + 1), len(bests) + 1):
        d = improvement(bests, k, cap)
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
        of the cap, relative; None for an infeasible best, and for a best
        that only became feasible inside the window, which
        ``became_feasible_in_window`` then says) and
        ``window`` (the evaluation it is measured from).
    """
    k = len(history)
    at = None if fixed else converged_at(history, cap)
    verdict = "fixed" if fixed else "converged" if at is not None else "capped"
    d = improvement(best_so_far(history), k, cap) if k else None
    entered = d is not None and math.isinf(d)  # JSON has no infinity: said apart
    return {"verdict": verdict, "converged": at is not None, "at": at, "evaluations": k,
            "cap": int(cap), "improvement": None if entered else d,
            "became_feasible_in_window": entered,
            "window": window_start(k, cap) if k else None}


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


def nearest_better_infeasible(best: dict, best_z, candidates: list[tuple[np.ndarray, dict]]):
    """The unit point of the nearest candidate that beat ``best``'s objective but was infeasible.

    Parameters
    ----------
    best : dict
        The best feasible result, as for :func:`rank_key`.
    best_z : array_like
        Its unit coordinates.
    candidates : list of (numpy.ndarray, dict)
        Every evaluated candidate's unit coordinates and result (every seed's).

    Returns
    -------
    numpy.ndarray or None
        The unit point (Euclidean distance; the first of equals), or None when
        no run that completed was both better and infeasible (no constraint
        bounds the search, or ``best`` is not feasible).
    """
    if rank_key(best)[0] != 0:
        return None
    z0 = np.asarray(best_z, dtype=float)
    out, gap = None, math.inf
    for z, r in candidates:
        if r.get("status") != "ok" or r["feasible"] or r["objective"] is None:
            continue
        if float(r["objective"]) >= float(best["objective"]):
            continue
        d = float(np.linalg.norm(np.asarray(z, dtype=float) - z0))
        if 0.0 < d < gap:
            out, gap = np.asarray(z, dtype=float), d
    return out


class Bisection:
    """Bisect from the best feasible point towards a better infeasible one (a bound optimum).

    Each :meth:`ask` is the midpoint of the bracket; a feasible midpoint that
    beats the feasible end becomes the feasible end, anything else (infeasible,
    feasible but no better, failed) the far end. After ``steps`` steps the
    bracket is ``2**-steps`` of its first length, and the feasible end is the
    refined point. No randomness: the same bracket gives the same points.

    Parameters
    ----------
    feasible_z, infeasible_z : array_like
        Unit coordinates of the bracket's ends.
    feasible : dict
        The result at ``feasible_z`` (feasible), as for :func:`rank_key`.
    steps : int
        Bisection steps (default :data:`REFINE_STEPS`).
    """

    def __init__(self, feasible_z, infeasible_z, feasible: dict,
                 steps: int = REFINE_STEPS) -> None:
        self.best_z = np.asarray(feasible_z, dtype=float)
        self.far_z = np.asarray(infeasible_z, dtype=float)
        self.best = feasible
        self.first_gap = self.gap
        self.left = int(steps)
        self._pending: np.ndarray | None = None

    @property
    def gap(self) -> float:
        """The bracket's length in unit coordinates."""
        return float(np.linalg.norm(self.far_z - self.best_z))

    @property
    def done(self) -> bool:
        """True once every step is taken."""
        return self.left <= 0

    def ask(self) -> np.ndarray:
        """The midpoint of the bracket."""
        if self.done:
            raise RuntimeError("the bisection has taken its steps")
        self._pending = 0.5 * (self.best_z + self.far_z)
        return self._pending.copy()

    def tell(self, result: dict) -> bool:
        """Record the midpoint's result; True when it became the feasible end.

        Parameters
        ----------
        result : dict
            As for :func:`rank_key`.
        """
        if self._pending is None:
            raise RuntimeError("tell() without ask()")
        z, self._pending = self._pending, None
        self.left -= 1
        better = rank_key(result)[0] == 0 and rank_key(result) < rank_key(self.best)
        if better:
            self.best_z, self.best = z, result
        else:
            self.far_z = z
        return better
