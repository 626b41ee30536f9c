"""The league's ranking rule: constraints with stated tolerances, margins tested over seeds, ties.

A league ranks controllers by comfort (the mean over the test seeds of ISO
2631-1 Wk RMS acceleration, smaller is better) among those that meet the
constraints. This module is the one place that decides what "meets" and
"better" mean, so that a rank never rests on rounding noise.

Constraints
-----------
``dtl`` (against the passive car)
    Mean RMS dynamic tire load / static load at most ``(1 + tolerance)`` times
    the passive car's on the same roads; ``tolerance`` =
    :data:`DTL_TOLERANCE` (1 %) unless given. The test is on the paired
    per-seed margin ``m_s = dtl_s / dtl_passive,s - 1 - tolerance`` (the same
    roads for both): with the Student-t interval of the mean margin at level
    :data:`LEVEL`, the constraint is

    * ``"met"`` when the interval lies below 0 (``high < 0``);
    * ``"violated"`` when it lies above 0 (``low > 0``): only an excess that
      the seeds show counts against a controller;
    * ``"unresolved"`` when it contains 0: the seeds cannot tell. It is
      reported as such and does not demote the controller.

    With one seed there is no interval; the point margin decides
    (``"met"`` at ``m <= 0``), and the report says that no spread was measured.
    The passive car meets its own constraint by definition.
``travel``, ``force`` (against fixed limits)
    The largest peak travel (m) and RMS force (N) over the test roads, worst
    corner, at most the league's ``travel_limit`` and ``force_budget``. They
    are deterministic numbers against limits the user set, compared with a
    relative rounding tolerance of :data:`ROUNDING` only (no seed spread:
    the worst road decides). The passive car has no actuator force.

Order
-----
Controllers that meet every constraint (``met`` or ``unresolved``) come first,
by mean comfort; then those that violate at least one, by mean comfort. Within
each group, neighbours are compared by the paired per-seed difference in
comfort (the seeds are common to all controllers, so the paired interval is
the one that measures their difference; the marginal intervals of two
controllers overlap far more often than their difference is unresolved). When
its interval at :data:`LEVEL` contains 0, the two are **tied** and share the
better one's rank number (competition ranking: 1, 2=, 2=, 4). A tie is always
with its best member: a controller joins a tie only if its paired interval to
the tie's first controller contains 0, so no chain of small steps ties
controllers that differ. Each row says
which rule put the controller where it stands (``decided_by``).

This paired rule is the stronger form of "a rank is a number only where the
neighbours' t-intervals do not overlap": with the same seeds and the same
Student-t quantile, the sample standard deviation of the differences is at
most the sum of the two controllers' (triangle inequality), so two marginal
intervals that do not overlap always give a paired interval that excludes 0;
the paired rule in addition resolves neighbours whose marginal intervals
overlap but whose per-seed differences keep one sign. Each row also records
whether its marginal interval overlaps the previous row's
(``marginal_overlap``), so a report can show where the two rules part.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from halfcar_mj import _checks
from halfcar_mj.errors import ParameterError
from halfcar_mj.league.evaluate import DTL_TOLERANCE, t_interval

__all__ = ["DTL_TOLERANCE", "LEVEL", "ROUNDING", "Constraint", "relative_constraint",
           "limit_constraint", "rank"]

#: Confidence level of the margin tests and of the ties.
LEVEL: float = 0.95
#: Relative tolerance of a comparison against a fixed limit (floating-point rounding only).
ROUNDING: float = 1e-9

_STATUSES = ("met", "unresolved", "violated")


@dataclass(frozen=True)
class Constraint:
    """The verdict on one constraint of one controller.

    Attributes
    ----------
    name : str
        ``"dtl"``, ``"travel"`` or ``"force"``.
    status : str
        ``"met"``, ``"unresolved"`` (the seeds cannot tell) or ``"violated"``.
    value : float
        The controller's value (dtl: mean ratio to passive over the seeds, 1;
        travel: m; force: N).
    limit : float
        What it is compared with (dtl: ``1 + tolerance``; travel: m; force: N).
    low, high : float or None
        The interval of the margin ``value / limit - 1`` at :data:`LEVEL` (None
        when there is no spread: one seed, or a fixed limit).
    text : str
        The verdict in words, for the report.
    """

    name: str
    status: str
    value: float
    limit: float
    low: float | None
    high: float | None
    text: str

    @property
    def ok(self) -> bool:
        """True unless the constraint is shown to be violated."""
        return self.status != "violated"

    def to_dict(self) -> dict:
        """A JSON-able dict of the verdict."""
        return asdict(self)


def relative_constraint(name: str, values: dict, reference: dict,
                        tolerance: float = DTL_TOLERANCE, level: float = LEVEL) -> Constraint:
    """A ``<= (1 + tolerance) x reference`` constraint tested on paired per-seed margins.

    Parameters
    ----------
    name : str
        Name of the measure (``"dtl"``).
    values : dict of int to float
        The controller's measure per test seed (> 0; dtl is dimensionless).
    reference : dict of int to float
        The reference's (passive car's) measure on the same seeds (> 0).
    tolerance : float
        Relative tolerance (>= 0, < 1); default :data:`DTL_TOLERANCE`.
    level : float
        Confidence level in [0.5, 0.9999]; default :data:`LEVEL`.

    Returns
    -------
    Constraint
        ``value`` is the mean ratio to the reference, ``limit`` = ``1 + tolerance``.

    Raises
    ------
    ParameterError
        If the seeds differ, a reference value is not > 0, or tolerance/level
        are out of range.
    """
    tolerance = _checks.number("tolerance", tolerance, low=0.0, high=0.5)
    level = _level(level)
    if set(values) != set(reference) or not values:
        raise ParameterError(
            f"{name} seeds must be those of the reference, got {sorted(values)} against "
            f"{sorted(reference)}")
    for s, v in reference.items():
        _checks.number(f"reference {name} of seed {s}", v, low=0.0, strict=True)
    for s, v in values.items():
        _checks.number(f"{name} of seed {s}", v, low=0.0)
    ratios = {s: float(values[s]) / float(reference[s]) for s in sorted(values)}
    limit = 1.0 + tolerance
    margins = [r / limit - 1.0 for r in ratios.values()]
    ci = t_interval(margins, level)
    mean_ratio = sum(ratios.values()) / len(ratios)
    pct = f"{100.0 * (mean_ratio - 1.0):+.2f} % against passive"
    tol = f"tolerance {100.0 * tolerance:g} %"
    if ci["half_width"] is None:
        status = "met" if ci["mean"] <= 0.0 else "violated"
        text = f"{pct}, {tol}; one seed: no spread measured, the point value decides"
        return Constraint(name, status, mean_ratio, limit, None, None, text)
    low, high = ci["low"], ci["high"]
    status = "met" if high < 0.0 else "violated" if low > 0.0 else "unresolved"
    band = (f"margin {100.0 * low:+.2f} .. {100.0 * high:+.2f} % of the limit "
            f"({100.0 * level:g} % t-interval over {ci['n']} seeds)")
    word = {"met": "met", "violated": "exceeded",
            "unresolved": "not resolved by the seeds (counted as met)"}[status]
    return Constraint(name, status, mean_ratio, limit, low, high,
                      f"{word}: {pct}, {tol}; {band}")


def limit_constraint(name: str, value: float, limit: float, unit: str) -> Constraint:
    """A ``value <= limit`` constraint against a fixed limit (rounding tolerance only).

    Parameters
    ----------
    name : str
        Name of the measure (``"travel"``, ``"force"``).
    value : float
        The controller's largest value over the roads, in ``unit``.
    limit : float
        The limit, in ``unit`` (> 0).
    unit : str
        Unit of both (``"m"``, ``"N"``), for the text.

    Returns
    -------
    Constraint
    """
    value = _checks.number(name, value, unit, low=0.0)
    limit = _checks.number(f"{name} limit", limit, unit, low=0.0, strict=True)
    margin = value / limit - 1.0
    status = "met" if margin <= ROUNDING else "violated"
    word = "met" if status == "met" else "exceeded"
    return Constraint(name, status, value, limit, None, None,
                      f"{word}: {value:.4g} {unit} against {limit:.4g} {unit} "
                      f"({100.0 * margin:+.2f} %; worst road)")


def _level(level) -> float:
    return _checks.number("level", level, low=0.5, high=0.9999)


def _tied(a: dict, b: dict, level: float) -> tuple[bool, dict]:
    """(tied, interval) of the paired per-seed comfort difference b - a, m/s^2."""
    sa, sb = a["comfort_per_seed"], b["comfort_per_seed"]
    if set(sa) != set(sb):
        raise ParameterError(f"comfort seeds must be the same for every controller, got "
                             f"{sorted(sa)} ({a['controller']}) and {sorted(sb)} "
                             f"({b['controller']})")
    ci = t_interval([sb[s] - sa[s] for s in sorted(sa)], level)
    if ci["half_width"] is None:  # one seed: only an exact equality is a tie
        return ci["mean"] == 0.0, ci
    return bool(ci["low"] <= 0.0 <= ci["high"]), ci


def _overlap(a: dict, b: dict, level: float) -> bool | None:
    """Whether the marginal t-intervals of a's and b's mean comfort overlap (None: one seed)."""
    ia = t_interval(list(a["comfort_per_seed"].values()), level)
    ib = t_interval(list(b["comfort_per_seed"].values()), level)
    if ia["half_width"] is None or ib["half_width"] is None:
        return None
    return bool(ia["low"] <= ib["high"] and ib["low"] <= ia["high"])


def rank(entries: list[dict], level: float = LEVEL) -> list[dict]:
    """Order controllers by the league rule, with ranks, ties and the reason for each place.

    Parameters
    ----------
    entries : list of dict
        One per controller: ``controller`` (str), ``comfort_per_seed`` (dict
        of seed to mean a_wk in m/s^2; the same seeds for all) and
        ``constraints`` (list of :class:`Constraint`).
    level : float
        Confidence level of the ties, in [0.5, 0.9999]; default :data:`LEVEL`.

    Returns
    -------
    list of dict
        The entries in ranked order, each with ``feasible`` (no constraint
        violated), ``rank`` (int; tied controllers share the better rank),
        ``tied_with_previous`` (bool: in the same tie as the controller above),
        ``rank_text`` (``"2"`` or ``"2="``),
        ``vs_previous`` (the paired comfort interval to the one above, m/s^2,
        None for the first of its group), ``marginal_overlap`` (whether its
        marginal comfort interval overlaps the one above's; None for the first
        row or with one seed) and ``decided_by`` (one sentence: the
        rule that put it there).
    """
    level = _level(level)
    rows = []
    for e in entries:
        cons = list(e["constraints"])
        bad = [c for c in cons if not c.ok]
        for s, v in e["comfort_per_seed"].items():
            _checks.number(f"comfort of {e['controller']} on seed {s}", v, "m/s^2", low=0.0)
        comfort = sum(e["comfort_per_seed"].values()) / len(e["comfort_per_seed"])
        rows.append({**e, "feasible": not bad, "comfort_mean": comfort, "_bad": bad})
    rows.sort(key=lambda r: (not r["feasible"], r["comfort_mean"]))
    n_feasible = sum(r["feasible"] for r in rows)
    out: list[dict] = []
    head = rows[0] if rows else {}  # the first (best) member of the current tie
    for i, r in enumerate(rows):
        prev = rows[i - 1] if i else r
        same_group = i > 0 and prev["feasible"] == r["feasible"]
        tied = same_group and _tied(head, r, level)[0]
        d = _tied(prev, r, level)[1] if same_group else None
        above = head
        if not tied:
            head = r
        r["rank"] = head["rank"] if tied else i + 1
        r["tied_with_previous"] = tied
        r["vs_previous"] = d
        r["marginal_overlap"] = _overlap(prev, r, level) if i else None
        unresolved = [c.name for c in r["constraints"] if c.status == "unresolved"]
        if r["feasible"]:
            why = ("meets every constraint"
                   + (f" ({', '.join(unresolved)} not resolved by the seeds, counted as met)"
                      if unresolved else "")
                   + "; placed by a_wk among the " + f"{n_feasible} that do")
        else:
            why = ("below every controller that meets the constraints: "
                   + "; ".join(f"{c.name} {c.text}" for c in r["_bad"])
                   + "; placed by a_wk among those that do not")
        if tied:
            why += (f"; tied with {head['controller']} (their paired a_wk difference has an "
                    "interval containing 0)")
        elif d is not None:  # same group, not tied
            why += (f"; not tied with {above['controller']} (a_wk {d['mean']:+.3g} m/s² to "
                    f"{prev['controller']}; the paired interval to {above['controller']} "
                    "excludes 0)")
        r["decided_by"] = why
        out.append(r)
    # Ties: every member of a tie shows "=" (the first one too, once its follower is tied).
    for i, r in enumerate(out):
        nxt = out[i + 1] if i + 1 < len(out) else None
        shared = r["tied_with_previous"] or (nxt is not None and nxt["tied_with_previous"])
        r["rank_text"] = f"{r['rank']}=" if shared else str(r["rank"])
        r.pop("_bad")
    return out
