"""Scores of a league: per-case measures, training objective and constraints, test CIs.

Per case (one run) four measures, the worst corner where there are several:
``comfort`` = ISO 2631-1 Wk-weighted RMS CG acceleration ``iso2631_awk``
(m/s^2), ``dtl`` = RMS dynamic tire load / static load (1), ``travel`` = peak
suspension travel (m), ``force`` = RMS actuator force (N).

Training objective: the mean comfort over the training set. Constraints (the
same for every controller): the tire load ``dtl`` on the ISO roads at most
``1 +`` :data:`DTL_TOLERANCE` times the passive car's, measured as the test
set measures it (each seed's mean over its (class, speed) cells over
passive's, averaged over the seeds; events do not enter it, as they do not on
the test set); the largest ``travel`` <= ``travel_limit``; the largest
``force`` <= ``force_budget`` (every road, events included). The violation is
the sum of the relative excesses.

Why the tire-load bound leaves the events out: the test set ranks tire load on
its ISO seeds only. A training mean over every road let an event's lower tire
load pay for an ISO excess: on the quarter car's smoke set, skyhook, H∞ and
LQR tuned onto that bound were 1.7-5.8 % above passive on both ISO training
roads and 9-26 % below on the bump, and 2.0-3.8 % above passive on the
held-out ISO seeds, so a tuned point's test verdict hung on the events.

Test: over the ISO cases, each seed's mean over the (class, speed) cells, then
the mean over the seeds with a Student-t interval ``mean +- t(0.975, n-1)
s / sqrt(n)`` (n seeds); events are single deterministic runs, reported apart.
"""

from __future__ import annotations

import math

import numpy as np

from halfcar_mj.errors import HalfcarError
from halfcar_mj.metrics import corner_key

#: Stated tolerance of the tire-load constraint against passive (relative, 1 %); also
#: :data:`halfcar_mj.league.ranking.DTL_TOLERANCE` (defined here, where training uses it,
#: because the ranking imports this module).
DTL_TOLERANCE: float = 0.01
#: The four measures of a case, with units.
MEASURES: dict[str, str] = {"comfort": "m/s^2", "dtl": "1", "travel": "m", "force": "N"}


def measures(metrics: dict, corners) -> dict[str, float]:
    """The four measures of one run from its :func:`halfcar_mj.metrics.summary`.

    Parameters
    ----------
    metrics : dict
        The run's metrics.
    corners : sequence of str
        The vehicle's corner names (``("",)`` for the quarter car).
    """
    def worst(name):
        return max(float(metrics[corner_key(name, c)]) for c in corners)

    return {"comfort": float(metrics["iso2631_awk"]), "dtl": worst("rms_dtl"),
            "travel": worst("peak_travel"), "force": worst("rms_u")}


def training_score(cases: list[dict | None], reference: list[dict] | None,
                   travel_limit: float, force_budget: float) -> dict:
    """Objective, constraint values, feasibility and violation of one candidate.

    Parameters
    ----------
    cases : list of dict
        Measures of every training case (from :func:`measures`) with the
        case's ``seed`` (None for an event) and ``group``; a None entry means
        a failed run.
    reference : list of dict or None
        The passive car's cases on the same roads, in the same order (None:
        no tire-load constraint, for the passive reference itself). A
        candidate may exceed its tire load by :data:`DTL_TOLERANCE`, the
        ranking's tolerance.
    travel_limit : float
        Largest peak travel, m.
    force_budget : float
        Largest RMS force, N.

    Returns
    -------
    dict
        ``status``, ``feasible``, ``objective`` (mean a_wk, m/s^2),
        ``violation`` (sum of relative excesses), ``dtl`` (mean over every
        case), ``dtl_ratio`` (the constrained ratio to passive; None without a
        reference), ``travel`` (m) and ``force`` (N), the largest over the cases.
    """
    done = [c for c in cases if c is not None]
    if len(done) != len(cases):
        return {"status": "failed", "feasible": False, "objective": None, "violation": None,
                "dtl": None, "dtl_ratio": None, "travel": None, "force": None}
    comfort = float(np.mean([c["comfort"] for c in done]))
    dtl = float(np.mean([c["dtl"] for c in done]))
    travel = float(max(c["travel"] for c in done))
    force = float(max(c["force"] for c in done))
    excess = [max(0.0, travel / travel_limit - 1.0), max(0.0, force / force_budget - 1.0)]
    ratio = None
    if reference is not None:  # the ranking's rule: passive's tire load plus its tolerance
        ratio = dtl_ratio(done, reference)
        excess.append(max(0.0, ratio / (1.0 + DTL_TOLERANCE) - 1.0))
    violation = float(sum(excess))
    return {"status": "ok", "feasible": violation == 0.0, "objective": comfort,
            "violation": violation, "dtl": dtl, "dtl_ratio": ratio, "travel": travel,
            "force": force}


def dtl_ratio(cases: list[dict], reference: list[dict]) -> float:
    """Tire load against passive's, as the test set's constraint takes it.

    The mean over the ISO seeds of each seed's mean ``dtl`` over its (class,
    speed) cells divided by passive's (:func:`per_seed`); events are left out.
    A set without ISO roads compares the means over every case.

    Parameters
    ----------
    cases, reference : list of dict
        The candidate's and the passive car's cases on the same roads, each
        with ``seed`` (None for an event), ``group`` and ``dtl``.
    """
    if len(cases) != len(reference):
        raise HalfcarError(f"tire load against passive needs the same roads, got "
                           f"{len(cases)} and {len(reference)} cases")
    iso = [(c, r) for c, r in zip(cases, reference, strict=True) if c.get("seed") is not None]
    if not iso:
        return float(np.mean([c["dtl"] for c in cases]) / np.mean([r["dtl"] for r in reference]))
    mine = per_seed([c for c, _ in iso], "dtl")
    ref = per_seed([r for _, r in iso], "dtl")
    return float(np.mean([mine[k] / ref[k] for k in mine]))


def t_interval(values, level: float = 0.95) -> dict:
    """Mean and Student-t confidence interval of independent samples.

    Parameters
    ----------
    values : array_like
        The samples (one per seed).
    level : float
        Confidence level in (0, 1).

    Returns
    -------
    dict
        ``mean``, ``half_width`` (None for fewer than 2 samples), ``low``,
        ``high``, ``n``, ``std`` (sample standard deviation, ddof = 1).
    """
    # scipy.stats costs ~0.5 s (with scipy.integrate ~1 s) to import: loaded on first use.
    from scipy import stats

    x = np.asarray(values, dtype=float)
    if x.size == 0 or not np.all(np.isfinite(x)):
        raise HalfcarError(f"a confidence interval needs finite samples, got {x.tolist()}")
    mean = float(x.mean())
    if x.size < 2:
        return {"mean": mean, "half_width": None, "low": None, "high": None, "n": 1,
                "std": None}
    s = float(x.std(ddof=1))
    hw = float(stats.t.ppf(0.5 + level / 2.0, x.size - 1) * s / math.sqrt(x.size))
    return {"mean": mean, "half_width": hw, "low": mean - hw, "high": mean + hw,
            "n": int(x.size), "std": s}


def per_seed(cases: list[dict], measure: str) -> dict[int, float]:
    """Each seed's mean of a measure over its (class, speed) cells.

    Parameters
    ----------
    cases : list of dict
        ``seed``, ``group`` and the measures of each ISO test case.
    measure : str
        One of :data:`MEASURES`.
    """
    out: dict[int, list[float]] = {}
    for c in cases:
        out.setdefault(int(c["seed"]), []).append(float(c[measure]))
    groups = {frozenset(c["group"] for c in cases if c["seed"] == s) for s in out}
    if len(groups) != 1:
        raise HalfcarError("the test seeds do not all cover the same (class, speed) cells")
    return {s: float(np.mean(v)) for s, v in sorted(out.items())}


def test_score(cases: list[dict]) -> dict:
    """Test-set summary: per measure the seed CI over the ISO cases, and the events.

    Parameters
    ----------
    cases : list of dict
        ``name``, ``seed`` (None for an event), ``group`` and the measures of
        every test case.
    """
    iso = [c for c in cases if c["seed"] is not None]
    out: dict = {"iso": {}, "events": {c["name"]: {m: c[m] for m in MEASURES}
                                       for c in cases if c["seed"] is None}}
    if iso:
        for m in MEASURES:
            seeds = per_seed(iso, m)
            out["iso"][m] = {**t_interval(list(seeds.values())), "per_seed": seeds}
    return out


def paired_difference(a: dict[int, float], b: dict[int, float]) -> dict:
    """CI of the per-seed difference a - b (the same seeds in both).

    Parameters
    ----------
    a, b : dict
        Seed to value.
    """
    if set(a) != set(b):
        raise HalfcarError("paired difference over different seeds")
    return t_interval([a[s] - b[s] for s in sorted(a)])
