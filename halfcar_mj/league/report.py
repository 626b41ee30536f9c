"""League outputs: ranking table, Pareto plot, tuning histories (plot + CSV), league.json.

Everything is written into a staging folder and moved into ``out`` when
complete (:func:`halfcar_mj._io.staged_dir`).
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

from halfcar_mj import _figure, _io
from halfcar_mj._table import num, table
from halfcar_mj.controllers.learned import LearnedPolicy
from halfcar_mj.league import optimise, ranking
from halfcar_mj.params import default_params

#: Files :func:`write` makes in the output folder.
FILES: tuple[str, ...] = ("report.md", "league.json", "pareto.png", "tuning.png", "tuning.csv")


_MARKERS = ("o", "s", "^", "v", "D", "P", "X", "*", "h", "<", ">")


def _ci(d: dict, digits: int = 4) -> str:
    if d.get("half_width") is None:
        return num(d["mean"], digits)
    return f"{num(d['mean'], digits)} ± {num(d['half_width'], 2)}"


def ranking_lines(res: dict) -> list[str]:
    """The ranking table (markdown lines).

    Parameters
    ----------
    res : dict
        League results from :func:`halfcar_mj.league.run_league`.
    """
    rows = []
    first = next((r for r in res["ranking"] if r["status"] == "ok"), None)
    for r in res["ranking"]:
        if r["status"] != "ok":
            rows.append(["-", r["controller"], f"failed: {r['error']}", "", "", "", "", "", ""])
            continue
        bad = [k for k, ok in r["test_constraints"].items() if not ok]
        unresolved = [k["name"] for k in r.get("constraints", ()) if k["status"] == "unresolved"]
        met = "no: " + ", ".join(bad) if bad else (
            "yes (" + ", ".join(unresolved) + " unresolved)" if unresolved else "yes")
        tied = "leader" if r is first else ("yes" if r["tied_with_leader"] else "no")
        rows.append([r.get("rank_text", r["rank"]), r["controller"], _ci(r["comfort"]),
                     num(r["comfort_vs_passive"], 3), _ci(r["dtl"]), num(r["travel_max"], 3),
                     num(r["force_max"]), met, tied])
    return table(["rank", "controller", "a_wk m/s² (95 % CI)", "vs passive", "RMS dtl / static",
                  "peak travel m", "RMS force N", "constraints met", "≈ leader"], rows)


def decided_by_lines(res: dict) -> list[str]:
    """Per controller, the constraint or comparison that put it where it stands (markdown).

    Parameters
    ----------
    res : dict
        League results from :func:`halfcar_mj.league.run_league`.
    """
    rows = []
    for r in res["ranking"]:
        if r["status"] != "ok":
            rows.append(["-", r["controller"], f"failed on the test set: {r['error']}"])
            continue
        cons = "; ".join(f"{k['name']}: {k['text']}" for k in r.get("constraints", ()))
        rows.append([r.get("rank_text", r["rank"]), r["controller"],
                     r.get("decided_by", "") + (f". Constraints: {cons}" if cons else "")])
    return table(["rank", "controller", "why it stands there"], rows)


def _histories(res: dict) -> dict[str, dict[str, list[dict]]]:
    """Per controller, per optimiser seed (as text), the tuning history."""
    if "histories" in res:
        return res["histories"]
    return {c: {str(res["options"]["seed"]): h} for c, h in res["history"].items()}


def _tuning_csv(res: dict) -> str:
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["controller", "seed", "evaluation", "parameters", "status", "feasible",
                "objective", "dtl", "travel", "force", "violation", "incumbent", "sigma",
                "error"])
    for c, per_seed in _histories(res).items():
        for seed, hist in per_seed.items():
            for h in hist:
                w.writerow([c, seed, h["evaluation"], json.dumps(h["values"], sort_keys=True),
                            h["status"], h["feasible"], h["objective"], h["dtl"], h["travel"],
                            h["force"], h["violation"], h["incumbent"], h["sigma"],
                            h["error"] or ""])
    return buf.getvalue()


def _pct(x) -> str:
    if x is None:
        return "-"
    return "∞ (became feasible)" if x == float("inf") else f"{100.0 * x:.2f} %"


def convergence_lines(res: dict) -> list[str]:
    """Per controller and optimiser seed: converged or capped, where, final improvement.

    Parameters
    ----------
    res : dict
        League results from :func:`halfcar_mj.league.run_league`.
    """
    rows = []
    best_seed = {c: t.get("seed") for c, t in res["tuned"].items()}
    for c, per_seed in res.get("convergence", {}).items():
        for seed, v in per_seed.items():
            verdict = {"converged": f"converged at {v['at']}",
                       "capped": f"capped at {v['cap']}",
                       "fixed": "nothing to tune (one evaluation)"}[v["verdict"]]
            rows.append([c, seed + (" (best)" if int(seed) == best_seed[c] else ""), verdict,
                         v["evaluations"], v["window"] or "-",
                         _pct(math.inf if v.get("became_feasible_in_window")
                              else v["improvement"])])
    return table(["controller", "optimiser seed", "verdict", "evaluations",
                  "window from evaluation", "improvement over last 25 %"], rows)


def spread_lines(res: dict) -> list[str]:
    """Per controller: the tuned training a_wk over the optimiser seeds (min, max, spread).

    Parameters
    ----------
    res : dict
        League results from :func:`halfcar_mj.league.run_league`.
    """
    rows = []
    for c, sp in res.get("seed_spread", {}).items():
        rel = "-" if sp["relative"] is None else f"{100.0 * sp['relative']:.2f} %"
        rows.append([c, f"{sp['feasible']} of {sp['n']}",
                     "-" if sp["min"] is None else num(sp["min"]),
                     "-" if sp["max"] is None else num(sp["max"]), rel,
                     res["tuned"][c].get("seed", "-")])
    return table(["controller", "seeds feasible", "min train a_wk", "max train a_wk",
                  "(max - min) / min", "seed used for the test"], rows)


def refinement_lines(res: dict) -> list[str]:
    """Per controller: the bisection onto its bound (start, end, bracket, improvement).

    Parameters
    ----------
    res : dict
        League results from :func:`halfcar_mj.league.run_league`.
    """
    rows = []
    for c, r in res.get("refinement", {}).items():
        if r is None:
            rows.append([c, "-", "-", "-", "-", "-"])
            continue
        took = sum(st["accepted"] for st in r["steps"])
        ratio = res["tuned"][c].get("dtl_ratio")
        rows.append([c, num(r["start"]["objective"]), num(res["tuned"][c]["objective"]),
                     f"{took} of {len(r['steps'])}",
                     f"{num(r['first_gap'], 3)} → {num(r['gap'], 3)}",
                     "-" if ratio is None else num(ratio, 4)])
    return table(["controller", "train a_wk before", "after", "steps kept",
                  "bracket (unit cube)", "train dtl / passive"], rows)


def pareto_front(res: dict) -> list[str]:
    """Controllers whose tuned test point no other one beats in a_wk, dtl and travel at once.

    A point is dominated when another controller's is no worse in all three of
    mean a_wk, mean RMS dynamic tire load and mean peak travel over the test
    seeds (the axes of ``pareto.png``), and better in one; the front is the
    rest, in ranking order.

    Parameters
    ----------
    res : dict
        League results from :func:`halfcar_mj.league.run_league`.
    """
    iso = {r["controller"]: res["results"][r["controller"]]["score"]["iso"]
           for r in res["ranking"] if r["status"] == "ok"}
    pts = {c: (s["comfort"]["mean"], s["dtl"]["mean"], s["travel"]["mean"])
           for c, s in iso.items()}

    def dominated(a):
        return any(all(y <= x for x, y in zip(a, b, strict=True)) and b != a
                   for b in pts.values())

    return [c for c, p in pts.items() if not dominated(p)]


def _pareto(res: dict, path: Path) -> None:
    fig, axes = _figure.figure(1, 2, height=4.4, sharex=False)
    front = pareto_front(res)
    for ax, (m, label) in zip(axes, (("dtl", "RMS dynamic tire load / static (mean)"),
                                     ("travel", "peak suspension travel, m (mean over seeds)")),
                              strict=True):
        for c, curve in res["sweeps"].items():
            pts = [p for p in curve if p["status"] == "ok"]
            if pts:
                ax.plot([p["score"]["iso"][m]["mean"] for p in pts],
                        [p["score"]["iso"]["comfort"]["mean"] for p in pts], ".-",
                        alpha=0.5, label=f"{c} sweep")
        for i, r in enumerate(res["ranking"]):
            if r["status"] != "ok":
                continue
            iso = res["results"][r["controller"]]["score"]["iso"]
            hw = iso["comfort"]["half_width"]
            star = " (front)" if r["controller"] in front else ""
            ax.errorbar(iso[m]["mean"], iso["comfort"]["mean"], yerr=hw,
                        fmt=_MARKERS[i % len(_MARKERS)], capsize=3,
                        label=r["controller"] + star)
        ax.set_xlabel(label)
        ax.set_ylabel("a_wk, m/s² (ISO 2631-1 Wk RMS)")
    axes[0].legend(fontsize=7, ncol=2)
    fig.suptitle(f"League on the {res['vehicle']} car, test set {res['test']['name']}: "
                 f"tuned points (95 % CI; front: not dominated in a_wk, dtl, travel), "
                 f"LQR / H∞ sweeps", fontsize=9)
    _figure.save(fig, path)


def _tuning_plot(res: dict, path: Path) -> None:
    """One panel per controller: best feasible a_wk so far per evaluation, one line per seed.

    The stop point of each search is marked: a filled circle where the
    convergence rule stopped it, a cross where it reached the cap; a star is
    the refined point, where the refinement kept a step.
    """
    hists = _histories(res)
    n = max(1, len(hists))
    cols = min(3, n)
    rows = -(-n // cols)
    height = 2.4 * rows + 0.8
    fig, axes = _figure.figure(rows, cols, height=height, sharex=False)
    fig.subplots_adjust(top=1 - 0.7 / height, hspace=0.6)  # room for the panel titles
    conv = res.get("convergence", {})
    for ax, (c, per_seed) in zip(axes, hists.items(), strict=False):
        for seed, hist in per_seed.items():
            bests = optimise.best_so_far(hist)
            xs = [h["evaluation"] for h, b in zip(hist, bests, strict=True) if b is not None]
            ys = [b for b in bests if b is not None]
            if not xs:
                continue
            line, = ax.plot(xs, ys, "-", lw=1.2, label=f"seed {seed}")
            v = conv.get(c, {}).get(seed, {})
            done = v.get("verdict") == "converged"
            ax.plot(xs[-1], ys[-1], "o" if done else "x", color=line.get_color(), ms=6,
                    mfc=line.get_color() if done else "none")
        ref = res.get("refinement", {}).get(c)
        kept = [st for st in (ref or {}).get("steps", []) if st["accepted"]]
        if kept:  # the refined point, after the best seed's evaluations
            ax.plot(kept[-1]["evaluation"], kept[-1]["objective"], "*", color="k", ms=8,
                    label="refined")
        ax.set_title(c, fontsize=8)
        ax.set_xlabel("evaluation", fontsize=7)
        ax.set_ylabel("best feasible a_wk, m/s²", fontsize=7)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=6)
        else:  # every seed's best is infeasible (or nothing was tuned): nothing to draw
            ax.text(0.5, 0.5, "no feasible point", ha="center", va="center",
                    transform=ax.transAxes, fontsize=8)
    for ax in list(axes)[n:]:
        ax.set_visible(False)
    fig.suptitle(f"Tuning on {res['train']['name']}: best-so-far per evaluation (o: converged, "
                 f"x: capped at {res['options']['budget']}, *: refined onto the bound)",
                 fontsize=9)
    _figure.save(fig, path)


def _tuning_lines(res: dict) -> list[str]:
    """The report's convergence, seed-spread and refinement sections (none without tuning)."""
    lines: list[str] = []
    if res.get("convergence"):
        lines += ["", "## Convergence of the tuning", "",
                  "Per search: converged (the rule above stopped it) or capped (it reached "
                  "the budget without meeting the rule), and the final relative improvement "
                  "of its best feasible training a_wk over the last 25 % of the budget "
                  "(from the window's first evaluation to the last). tuning.png shows every "
                  "curve and its stop point.", "", *convergence_lines(res), "",
                  "## Spread over the optimiser seeds", "",
                  "The tuned training a_wk (mean over the training roads, m/s²) of each "
                  "seed's best feasible point. The test set uses the best seed's, refined "
                  "(below).", "",
                  *spread_lines(res), "", "## Refinement onto the bound", "",
                  "From the best seed's point, bisection towards the nearest candidate of any "
                  "seed that had a better training a_wk but missed a constraint; a feasible "
                  "midpoint that is better becomes the point, any other midpoint the far end. "
                  "The final bracket is the distance (unit cube of the free parameters) "
                  "left to the bound. \"-\": no candidate was better and infeasible (no "
                  "constraint bounds the search).", "", *refinement_lines(res)]
    return lines


def markdown(res: dict) -> str:
    """The report text.

    Parameters
    ----------
    res : dict
        League results.
    """
    o = res["options"]
    ref = res["reference"]["train"]
    lines = [f"# League: {res['vehicle']} car", "",
             f"Trained on `{res['train']['name']}` ({len(res['train']['cases'])} roads), "
             f"tested on `{res['test']['name']}` ({len(res['test']['cases'])} roads; held-out "
             f"seeds: {res['held_out']['seeds']}, held-out speeds: {res['held_out']['speeds']}). "
             f"Every controller tuned by the same seeded (1+1)-ES, once per optimiser seed "
             f"({_seed_text(o)}), each search until it converged (best(k) ≥ (1 − "
             f"{optimise.TOLERANCE:g}) best(k − {optimise.window_length(o['budget'])}): at "
             f"most {100 * optimise.TOLERANCE:g} % better over the last 25 % of the budget, "
             f"k ≥ {max(optimise.MIN_EVALUATIONS, optimise.window_length(o['budget']) + 1)}, "
             f"with a feasible best) or reached the cap of {o['budget']} evaluations, "
             f"each one run per training road. The best seed's point (the best training "
             f"score, feasible first) is then refined onto the constraint that bounds it "
             f"({optimise.REFINE_STEPS} bisection steps, below), and the test set ranks the "
             f"refined point.", "",
             f"Objective: mean ISO 2631-1 Wk-weighted RMS CG acceleration a_wk. Constraints: "
             f"RMS dynamic tire load on the ISO roads ≤ passive's + "
             f"{100 * ranking.DTL_TOLERANCE:g} % (each seed's mean over its cells against "
             f"passive's, as on the test set; passive's mean over every training road is "
             f"{num(ref['dtl'])}), peak travel ≤ {num(o['travel_limit'])} m, RMS force ≤ "
             f"{num(o['force_budget'])} N (worst corner; largest over the roads for travel "
             f"and force).", "",
             f"On the test set the tire-load bound has a stated tolerance of "
             f"{100 * ranking.DTL_TOLERANCE:g} %: a controller exceeds it only when the "
             f"{100 * ranking.LEVEL:g} % t-interval of its paired per-seed margin against "
             f"passive lies above the tolerance; an interval that contains it is "
             f"\"unresolved\" and counted as met. Travel and force are compared with the "
             f"fixed limits (worst road). Ranks: by a_wk among the controllers that meet "
             f"every constraint, then the others; neighbours whose paired a_wk difference has "
             f"an interval containing 0 are tied (\"2=\"). A rank is printed as a number "
             f"only where that paired interval excludes 0: this is the paired, stronger form "
             f"of \"the neighbours' intervals do not overlap\" (the seeds are common to all "
             f"controllers; non-overlapping marginal intervals always imply a paired "
             f"interval that excludes 0, and the paired test also resolves differences the "
             f"marginal intervals hide{_overlap_text(res)}). "
             f"(`halfcar_mj.league.ranking`.)", "",
             "## Ranking on the test set", "",
             "a_wk and dtl: mean over the ISO seeds of each seed's mean over the (class, speed) "
             "cells, ± the 95 % Student-t half-width over seeds. "
             "\"≈ leader\": the paired per-seed difference in a_wk to rank 1 has a 95 % CI "
             "that contains 0.", "",
             *ranking_lines(res), "", "## Why each controller stands where it does", "",
             *decided_by_lines(res), "", "## Pareto front", "",
             "Not dominated in (mean a_wk, mean RMS dtl, mean peak travel) on the test "
             "set by any other tuned controller (pareto.png): "
             + ", ".join(pareto_front(res)) + ".", "", "## Tuned parameters", ""]
    rows = []
    for c, t in res["tuned"].items():
        vals = ", ".join(f"{k} = {num(v)}" for k, v in t["values"].items()) or "-"
        rows.append([c, vals, t["evaluation"], num(t["objective"]) if t["objective"] else "-",
                     "yes" if t["feasible"] else "no"])
    lines += table(["controller", "tuned values", "found at evaluation", "train a_wk",
                    "train feasible"], rows)
    lines += _tuning_lines(res)
    lines += _learned_lines(res)
    lines += ["", "## Events (test set, single runs)", ""]
    ev_rows = []
    for r in res["ranking"]:
        if r["status"] != "ok":
            continue
        for name, m in res["results"][r["controller"]]["score"]["events"].items():
            ev_rows.append([r["controller"], name, num(m["comfort"]), num(m["dtl"]),
                            num(m["travel"], 3), num(m["force"])])
    lines += table(["controller", "event", "a_wk m/s²", "RMS dtl", "peak travel m",
                    "RMS force N"], ev_rows)
    runs = res["runs"]
    lines += ["", f"Runs: {runs['new']} new, {runs['stored']} already stored "
              f"({runs['failed']} failed), workers: {runs['workers']}. Files: pareto.png, "
              f"tuning.png, tuning.csv, league.json.", ""]
    return "\n".join(lines)


def _seed_text(o: dict) -> str:
    n = o.get("seeds", 1)
    seeds = [o["seed"] + i for i in range(n)]
    return f"seed{'s' if n > 1 else ''} {', '.join(map(str, seeds))}"


def _overlap_text(res: dict) -> str:
    parted = [r["controller"] for r in res["ranking"]
              if r["status"] == "ok" and r.get("marginal_overlap")
              and r.get("vs_previous") is not None and not r["tied_with_previous"]]
    if not parted:
        return "; here the two rules agree"
    return (f"; here the marginal intervals overlap but the paired one excludes 0 for "
            f"{', '.join(parted)} against the controller above")


def _learned_lines(res: dict) -> list[str]:
    """The learned policy's training budget, from its file (it is not tuned here)."""
    if "learned" not in res["tuned"]:
        return []

    pol = LearnedPolicy(default_params(res["vehicle"]))
    m = pol.metadata
    return ["", "## The learned policy", "",
            f"`learned` is the shipped policy `{pol.policy}`: {m['algorithm']} "
            f"(stable-baselines3 {m.get('stable_baselines3', '?')}), seed {m['seed']}, "
            f"{m['timesteps']} environment steps, {num(m['train_seconds'])} s of training "
            f"on {m.get('torch_threads', 1)} thread (`scripts/train --export`). It observes "
            f"the vehicle's state ({', '.join(m['observation'])}; no road preview), acts every "
            f"{num(m['control_dt'])} s, and was trained on ISO 8608 classes "
            f"{', '.join(m['road_classes'])} at {m['speed_range'][0]:g}-"
            f"{m['speed_range'][1]:g} m/s; the league does not tune it."]


def write(res: dict, out) -> list[Path]:
    """Write the league outputs into ``out`` atomically.

    Parameters
    ----------
    res : dict
        League results from :func:`halfcar_mj.league.run_league`.
    out : str or os.PathLike
        Output folder.
    """
    out = Path(out)
    with _io.staged_dir(out) as stage:
        (stage / "report.md").write_text(markdown(res))
        (stage / "tuning.csv").write_text(_tuning_csv(res))
        (stage / "league.json").write_text(_io.json_text(res))
        _pareto(res, stage / "pareto.png")
        _tuning_plot(res, stage / "tuning.png")
    return [out / f for f in FILES]
