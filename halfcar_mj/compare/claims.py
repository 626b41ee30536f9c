"""The seed paper's claims, judged from our runs.

The paper gives J = 4.46e7 (passive), 2.90e7 (fuzzy) and 1.92e7 (LQR) but not
the Q, R behind them, so its absolute J cannot be reproduced; the ratios are
compared first. Each verdict is computed from our numbers with the rule stated
in the table (:data:`RATIO_TOL`, :data:`REDUCTION_BAND`, :data:`SETTLING_BAND`).

When the claims are judged
--------------------------
The claims are about the paper's own experiment: an initial error, then a
bump. :func:`applicability` decides from the scenario: it must start with an
initial error (``x0`` not all zero) and its road must be a ``bump`` of non-zero
height. For any other scenario (a random road, a pothole, a car at rest) no
claims are judged and the report says why.

Noise floors
------------
Even on a scenario with the seed's events, a quantity a claim compares can be
rounding noise (an LQR force of 1e-20 N at t = 0 when the initial error is in a
velocity only, say). Every compared quantity is checked against
:data:`NOISE_FLOOR` by its unit; a claim whose quantities include one below
its floor gets the verdict ``"n/a (below noise floor X)"`` instead of a
verdict from noise.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

from halfcar_mj import _table

__all__ = ["Claim", "seed_claims", "applicability", "claim_texts", "SEED_J", "RATIO_TOL",
           "REDUCTION_BAND", "SETTLING_BAND", "MOTION_MEASURES", "FORCE_MEASURES",
           "NOISE_FLOOR", "MEASURE_UNITS", "HOLDS", "FAILS", "NOT_EVALUATED"]

#: The seed paper's cost integrals (section 4), its eq. (16) with the 1/2 factor.
SEED_J: dict[str, float] = {"passive": 4.46e7, "fuzzy": 2.90e7, "lqr": 1.92e7}
#: A ratio of costs "holds" within this relative tolerance of the paper's.
RATIO_TOL: float = 0.20
#: "Up to 25 % lower" holds in magnitude if the largest reduction lies in this band.
REDUCTION_BAND: tuple[float, float] = (0.15, 0.35)
#: "Settles after about 50 s" holds if the settling time lies in this band, s.
SETTLING_BAND: tuple[float, float] = (25.0, 100.0)
#: Bounce/pitch measures compared for the "up to 25 % lower" claim.
MOTION_MEASURES: tuple[str, ...] = ("rms_z_c", "rms_phi", "peak_z_c_after", "peak_phi_after")
#: Force measures compared for the "initial |u| up to 25 % lower" claim.
FORCE_MEASURES: tuple[str, ...] = ("u_abs_t0", "u_abs_max_initial")
#: Unit of each compared measure (picks its noise floor).
MEASURE_UNITS: dict[str, str] = {
    "rms_z_c": "m", "rms_phi": "rad", "peak_z_c_after": "m", "peak_phi_after": "rad",
    "u_abs_t0": "N", "u_abs_max_initial": "N", "J": "cost units",
    "rms_roll": "rad", "peak_roll_after": "rad",
}
#: Noise floor of a compared quantity, by unit. A quantity at or below its floor
#: is not compared. J: with the seed's Bryson weights 1e-12 is a body offset of
#: about 50 nm held for 1 s (a car at rest on a flat road gives J ~ 1e-29).
#: 1 um and 1 urad: far below ride motion (the 2 % band of a 1 cm bounce is
#: 200 um), far above rounding (~1e-16). 1 mN: 3e-7 of the 3000 N actuators;
#: rounding noise of the forces in the runs is ~1e-12 N.
NOISE_FLOOR: dict[str, float] = {"cost units": 1e-12, "m": 1e-6, "rad": 1e-6, "N": 1e-3}
#: Verdicts.
HOLDS = "holds"
FAILS = "does not hold"
NOT_EVALUATED = "n/a"
#: Label of the tuned fuzzy run that ``compare(tuned=True)`` adds (its claims are judged
#: apart); also :data:`halfcar_mj.compare.run.TUNED_LABEL`.
TUNED_LABEL = "fuzzy-tuned"


@dataclass(frozen=True)
class Claim:
    """One claim of the seed paper and its verdict from our runs.

    Attributes
    ----------
    id : str
        ``"C1"`` ... ``"C10"``.
    claim : str
        The claim, in words.
    paper : str
        The paper's value.
    ours : str
        Our value (or why there is none).
    rule : str
        How the verdict follows from the numbers.
    verdict : str
        ``"holds"``, ``"does not hold"`` or a text starting ``"n/a"`` with the reason
        (``"n/a (below noise floor 0.001 N)"``).
    values : dict
        The numbers behind the verdict.
    """

    id: str
    claim: str
    paper: str
    ours: str
    rule: str
    verdict: str
    values: dict = field(default_factory=dict)

    @property
    def evaluated(self) -> bool:
        """True when the verdict is "holds" or "does not hold"."""
        return self.verdict in (HOLDS, FAILS)

    def to_dict(self) -> dict:
        """The claim as a plain dict (for JSON)."""
        return dataclasses.asdict(self)


def claim_texts() -> dict[str, tuple[str, str, str]]:
    """Claim id -> (claim, paper's value, rule of the verdict)."""
    lo, hi = REDUCTION_BAND
    slo, shi = SETTLING_BAND
    tol = f"{100 * RATIO_TOL:.0f} %"

    def ratio(what: str, a: str, b: str) -> str:
        return f"{what} within {tol} of {SEED_J[a] / SEED_J[b]:.3f}"

    lower = "LQR below fuzzy in every measure (reduction = 1 - LQR / fuzzy > 0)"
    size = f"largest reduction in [{100 * lo:.0f}, {100 * hi:.0f}] %"
    return {
        "C1": ("J ranks LQR < fuzzy < passive", "1.92e7 < 2.90e7 < 4.46e7",
               "J_lqr < J_fuzzy < J_passive"),
        "C2": ("J fuzzy / passive = 0.650", f"{SEED_J['fuzzy'] / SEED_J['passive']:.3f}",
               ratio("J_fuzzy / J_passive", "fuzzy", "passive")),
        "C3": ("J LQR / passive = 0.430", f"{SEED_J['lqr'] / SEED_J['passive']:.3f}",
               ratio("J_lqr / J_passive", "lqr", "passive")),
        "C4": ("J LQR / fuzzy = 0.662", f"{SEED_J['lqr'] / SEED_J['fuzzy']:.3f}",
               ratio("J_lqr / J_fuzzy", "lqr", "fuzzy")),
        "C5": ("J = 4.46e7 / 2.90e7 / 1.92e7 (passive / fuzzy / LQR)",
               "4.46e7 / 2.90e7 / 1.92e7",
               f"our J / 2 (the paper's 1/2 factor) within {tol} of each; depends entirely "
               "on the unpublished Q, R"),
        "C6": ("LQR bounce and pitch (roll on the roll car) lower than fuzzy", "lower", lower),
        "C7": ("largest LQR-vs-fuzzy reduction of bounce / pitch (roll) about 25 % "
               "(\"up to 25 % lower\")", "up to 25 %", size),
        "C8": ("LQR initial |u| lower than fuzzy", "lower", lower),
        "C9": ("largest LQR-vs-fuzzy reduction of the initial |u| about 25 % "
               "(\"up to 25 % lower\")", "up to 25 %", size),
        "C10": ("passive car settles after about 50 s", "about 50 s",
                f"2 % settling time of the passive bounce after the bump, from the record, "
                f"in [{slo:g}, {shi:g}] s"),
    }


def applicability(scenario) -> str:
    """Why the seed's claims do not apply to ``scenario``; "" when they do.

    Parameters
    ----------
    scenario : Scenario
        The scenario that was run.

    Returns
    -------
    str
        Empty when the scenario carries the seed's events (an initial error,
        ``x0`` not all zero, and a ``bump`` road of non-zero height); otherwise
        the reason, one sentence.
    """
    missing = []
    if not any(float(v) != 0.0 for v in scenario.x0):
        missing.append("no initial error (x0 = 0)")
    road = dict(scenario.road_spec)
    kind = road.get("kind")
    if kind == "sum" and any(isinstance(p, dict) and p.get("kind") == "bump"
                             for p in road.get("parts", ())):
        missing.append("more road events than the bump (road kind 'sum')")
    elif kind != "bump":
        missing.append(f"no bump (road kind {kind!r})")
    elif float(road.get("amplitude", 0.1)) == 0.0:
        missing.append("a bump of zero height")
    if not missing:
        return ""
    return (f"scenario {scenario.name!r} has {' and '.join(missing)}; the seed's claims "
            "concern an initial error followed by a bump")


def _floor(key: str) -> float:
    return NOISE_FLOOR[MEASURE_UNITS[key]]


def _below_floor(values: dict[str, float], key: str) -> str:
    """``"n/a (below noise floor X UNIT)"`` if any value is at or below key's floor, else ""."""
    floor = _floor(key)
    if any(not (abs(v) > floor) for v in values.values()):
        return f"{NOT_EVALUATED} (below noise floor {floor:g} {MEASURE_UNITS[key]})"
    return ""


def _row(cid: str, ours: str, verdict: bool | str, values: dict) -> Claim:
    """One claim; ``verdict`` True/False, or a text starting with "n/a"."""
    claim, paper, rule = claim_texts()[cid]
    if isinstance(verdict, bool):
        verdict = HOLDS if verdict else FAILS
    return Claim(cid, claim, paper, ours, rule, verdict, dict(values))


def _values(run: dict, key: str) -> float:
    return float(run["metrics"][key] if key in run["metrics"] else run["extra"][key])


def seed_claims(runs: dict, fuzzy: str = "fuzzy", modes: list | None = None,
                duration: float | None = None) -> list[Claim]:
    """Evaluate the seed paper's claims from per-run numbers.

    Parameters
    ----------
    runs : dict
        Label -> ``{"metrics": summary dict, "extra": extra_metrics dict}``;
        the claims need ``passive``, ``lqr`` and ``fuzzy``.
    fuzzy : str
        Label of the fuzzy run to use (``"fuzzy"`` or ``"fuzzy-tuned"``).
    modes : list, optional
        :func:`halfcar_mj.modal.modal_analysis` of the passive car (quoted in
        the settling claim).
    duration : float, optional
        Length of the passive record in s. A passive run that has not settled
        in its record gives C10 "does not hold" only when the record reaches the
        band's upper end after the bump; otherwise C10 is "n/a".

    Returns
    -------
    list of Claim
        C1 to C10. A claim is "n/a" with the reason when a run it needs is
        missing or a quantity it compares is at or below :data:`NOISE_FLOOR`.
        This function does not check :func:`applicability`; the caller does.
    """
    missing = [k for k in ("passive", "lqr", fuzzy) if k not in runs]
    if missing:
        why = f"{NOT_EVALUATED} (run {missing[0]!r} missing)"
        return [_row(cid, "-", why, {}) for cid in claim_texts()]
    J = {k: runs[k]["metrics"]["J"] for k in ("passive", "lqr")}
    J["fuzzy"] = runs[fuzzy]["metrics"]["J"]
    noise = _below_floor(J, "J")
    fmt = _table.num
    rows = [_row("C1", f"{fmt(J['lqr'])} / {fmt(J['fuzzy'])} / {fmt(J['passive'])}",
                 noise or J["lqr"] < J["fuzzy"] < J["passive"], J)]
    for cid, a, b in (("C2", "fuzzy", "passive"), ("C3", "lqr", "passive"),
                      ("C4", "lqr", "fuzzy")):
        paper = SEED_J[a] / SEED_J[b]
        if noise:
            rows.append(_row(cid, "-", noise, {"paper": paper, a: J[a], b: J[b]}))
            continue
        ours = J[a] / J[b]
        rows.append(_row(cid, f"{ours:.3f}", abs(ours / paper - 1.0) <= RATIO_TOL,
                         {"paper": paper, "ours": ours}))
    half = {k: J[k] / 2.0 for k in ("passive", "fuzzy", "lqr")}
    rows.append(_row("C5", " / ".join(f"{half[k]:.3g}" for k in half),
                     noise or all(abs(half[k] / SEED_J[k] - 1.0) <= RATIO_TOL for k in SEED_J),
                     half))

    lo, hi = REDUCTION_BAND
    # The paper's title promises bounce and roll: on the roll car pitch becomes roll.
    motion = MOTION_MEASURES if "rms_phi" in runs["lqr"]["metrics"] else tuple(
        m.replace("phi", "roll") for m in MOTION_MEASURES)
    for cid, measures in (("C6", motion), ("C8", FORCE_MEASURES)):
        pairs = {m: (_values(runs["lqr"], m), _values(runs[fuzzy], m)) for m in measures}
        noisy = ""
        for m, (lqr_v, fuzzy_v) in pairs.items():
            noisy = noisy or _below_floor({"lqr": lqr_v, "fuzzy": fuzzy_v}, m)
        nxt = f"C{int(cid[1:]) + 1}"
        if noisy:
            ours = ", ".join(f"{m} {fmt(a)} vs {fmt(b)}" for m, (a, b) in pairs.items())
            vals = {m: {"lqr": a, "fuzzy": b} for m, (a, b) in pairs.items()}
            rows += [_row(cid, ours, noisy, vals), _row(nxt, "-", noisy, vals)]
            continue
        red = {m: 1.0 - a / b for m, (a, b) in pairs.items()}
        rows.append(_row(cid, ", ".join(f"{m} {100 * r:+.1f} %" for m, r in red.items()),
                         all(r > 0 for r in red.values()), red))
        top = max(red.values())
        rows.append(_row(nxt, f"largest reduction {100 * top:+.1f} %", lo <= top <= hi,
                         {"largest_reduction": top}))
    rows.append(_settling_row(runs["passive"], modes, duration))
    return rows


def _settling_row(passive: dict, modes: list | None, duration: float | None) -> Claim:
    ex = passive["extra"]
    ts = ex["settling_time_z_c_after"]
    lo, hi = SETTLING_BAND
    body = [m for m in (modes or []) if m["kind"] in ("bounce", "pitch")]
    why = ""
    if body:
        slow = body[0]
        why = (f"; slowest body mode ({slow['kind']}) {slow['damped_freq_hz']:.2f} Hz, "
               f"damping ratio {slow['damping_ratio']:.3f}, ln(50)/sigma = "
               f"{slow['settling_2pct_s']:.1f} s")
    values = {"settling_time": ts, "peak_z_c_after": ex["peak_z_c_after"]}
    noisy = _below_floor({"passive": ex["peak_z_c_after"]}, "peak_z_c_after")
    if noisy:
        return _row("C10", "-", noisy, values)
    if math.isfinite(ts):
        return _row("C10", f"{ts:.2f} s after the bump" + why, lo <= ts <= hi, values)
    after = None if duration is None else duration - ex["t_event"]
    values["record_after_event"] = after
    shown = "not settled in the record" + (f" ({after:.1f} s after the bump)" if after else "")
    if after is not None and after >= hi:
        return _row("C10", shown + why, False, values)
    return _row("C10", shown + why, f"{NOT_EVALUATED} (record ends before {hi:g} s after the "
                                     "bump)", values)

