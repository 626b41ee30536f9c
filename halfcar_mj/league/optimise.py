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
"""

from __future__ import annotations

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
