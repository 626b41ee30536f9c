"""``league.md`` of a named setting (:data:`~halfcar_mj.league.run.PRESETS`): every choice.

:func:`write` reads each vehicle's ``league.json`` under ``OUT/VEHICLE/``
(written by ``halfcar league --preset NAME``) and writes ``OUT/league.md``:
the setting (road sets, budget and stop rule, constraints, optimiser seeds,
engine and geometry, durations), then per vehicle the ranking with intervals,
the constraint or comparison that decided each rank, the Pareto front, the
convergence of the tuning and the measured cost (runs, CPU and wall seconds,
the engine each run used). A vehicle without results is listed as not run.
"""

from __future__ import annotations

import json
from pathlib import Path

from halfcar_mj import _io
from halfcar_mj._table import num, table
from halfcar_mj.league import optimise, ranking, report, roadsets
from halfcar_mj.league.run import PRESET_VEHICLES, PRESETS

#: The command that runs a preset (OUT and the worker count are the caller's).
COMMAND: str = "halfcar league --preset {name} --workers 2 --out {out}"


def _set_lines(name: str) -> list[str]:
    d = roadsets.DEFINITIONS[name]
    iso = len(d["classes"]) * len(d["speeds"]) * len(d["seeds"])
    seeds = d["seeds"]
    seed_text = (f"{seeds[0]}..{seeds[-1]}" if seeds == tuple(range(seeds[0], seeds[-1] + 1))
                 and len(seeds) > 2 else ", ".join(map(str, seeds)))
    return [f"`{name}`", ", ".join(d["classes"]), ", ".join(f"{v:g}" for v in d["speeds"]),
            f"{seed_text} ({len(seeds)})", f"{iso}",
            ", ".join(d["events"]) + f" at {d['event_speed']:g} m/s (+ bump-left: roll, full)",
            f"{d['duration']:g}"]


def setting_lines(name: str) -> list[str]:
    """Every choice of a preset (markdown), from :data:`PRESETS` and the road-set definitions.

    Parameters
    ----------
    name : str
        A key of :data:`~halfcar_mj.league.run.PRESETS`.
    """
    p = PRESETS[name]
    dur = "the road sets'" if p["duration"] is None else f"{p['duration']:g} s"
    return [
        *table(["road set", "ISO 8608 classes", "speeds m/s", "seeds", "ISO roads",
                "events", "duration s"], [_set_lines(p["train"]), _set_lines(p["test"])]),
        "",
        f"- Held out: the test set shares no ISO seed and no speed with the training set "
        f"(checked before anything runs). Simulated time: {dur} (every road starts flat; "
        f"the random profile fades in over 5 m).",
        f"- Controllers: every one the league ranks on the vehicle (passive is the "
        f"reference). Each tuned by the same seeded (1+1)-ES from its default point, "
        f"once per optimiser seed: {p['seeds']} seeds ({p['seed']}..{p['seed'] + p['seeds'] - 1}); "
        f"the test set ranks the best seed's point (best training score, feasible first).",
        f"- Budget: at most {p['budget']} evaluations per search (one evaluation = every "
        f"training road once); a search stops earlier at evaluation k ≥ "
        f"{max(optimise.MIN_EVALUATIONS, optimise.window_length(p['budget']) + 1)} once its "
        f"best feasible training a_wk improved by at most {100 * optimise.TOLERANCE:g} % "
        f"over the last 25 % of the budget ({optimise.window_length(p['budget'])} "
        f"evaluations). The best seed's point is then refined onto the constraint that "
        f"bounds it: {optimise.REFINE_STEPS} bisection steps towards the nearest better, "
        f"infeasible candidate.",
        f"- Objective: mean ISO 2631-1 Wk-weighted RMS CG acceleration a_wk over the "
        f"training roads. Constraints: RMS dynamic tire load on the ISO roads ≤ passive's "
        f"+ {100 * ranking.DTL_TOLERANCE:g} % (each seed's mean over its cells against "
        f"passive's, on training as on test), peak suspension travel ≤ "
        f"{p['travel_limit']:g} m, RMS actuator force ≤ {p['force_budget']:g} N (worst "
        f"corner, worst road).",
        f"- Ranking: by test a_wk among the controllers meeting every constraint, then "
        f"the rest; ranks printed as numbers only where the paired "
        f"{100 * ranking.LEVEL:g} % t-interval over the held-out seeds excludes 0, "
        f"ties (\"2=\") elsewhere.",
        f"- Model: geometry `{p['geometry']}` (each suspension a fixed tendon in joint "
        f"coordinates: MuJoCo integrates the analytic model). Engine `{p['engine']}`: "
        f"each configuration's first run goes through MuJoCo and the exact linear map, "
        f"and the linear engine runs the rest only where they agree within "
        f"{p['linear_tolerance']:g} (max |Δ| / peak); nonlinear controllers (fuzzy, "
        f"semi-active, MPC, learned) and the full car (its mass matrix depends on roll) "
        f"stay on MuJoCo. Designs (LQR, H∞, MPC) are made once per candidate and cached.",
        f"- Trade-off sweeps: {p['sweep_points']} points each for LQR (body-velocity "
        f"bound × 0.1..10 from the tuned point) and H∞ (beta 0.05..0.95 with the tuned "
        f"weights) on the test set.",
    ]


def _cost_lines(res: dict) -> list[str]:
    runs = res["runs"]
    cost = runs.get("cost", {})
    rows = []
    for c, v in sorted(cost.items(), key=lambda kv: -kv[1]["cpu_seconds"]):
        eng = ", ".join(f"{k} {n}" for k, n in sorted(v["engines"].items()))
        rows.append([c, v["runs"], num(v["cpu_seconds"]), num(v["seconds"]),
                     num(1000.0 * v["cpu_seconds"] / max(v["runs"], 1), 3), eng])
    total_cpu = sum(v["cpu_seconds"] for v in cost.values())
    total = sum(v["runs"] for v in cost.values())
    return [f"Runs: {total} ({runs['new']} run by this command, {runs['stored']} found "
            f"stored), {num(total_cpu)} CPU s in the runs as they were measured when they ran; "
            f"this command's wall time {num(runs['wall_seconds'])} s on {runs['workers']}.", "",
            *table(["controller", "runs", "CPU s", "run wall s", "CPU ms / run",
                    "engine (runs)"], rows)]


def vehicle_lines(res: dict) -> list[str]:
    """One vehicle's section of ``league.md`` (markdown).

    Parameters
    ----------
    res : dict
        The vehicle's league results (``league.json``).
    """
    conv = [v["verdict"] for per in res.get("convergence", {}).values() for v in per.values()]
    counts = ", ".join(f"{conv.count(k)} {k}" for k in ("converged", "capped", "fixed")
                       if conv.count(k))
    v = res["vehicle"]
    return [f"## {v} car", "",
            f"{len(res['train']['cases'])} training roads, {len(res['test']['cases'])} test "
            f"roads. Report: [{v}/report.md]({v}/report.md); Pareto plot "
            f"[{v}/pareto.png]({v}/pareto.png); tuning curves [{v}/tuning.png]({v}/tuning.png).",
            "", *report.ranking_lines(res), "", *report.decided_by_lines(res), "",
            "Pareto front (not dominated in mean a_wk, mean RMS dtl and mean peak travel "
            "at once): " + ", ".join(report.pareto_front(res)) + ".", "",
            f"Searches: {counts}.", "", *_cost_lines(res), ""]


def markdown(name: str, results: dict[str, dict | None], out: str = "OUT") -> str:
    """The text of ``league.md``.

    Parameters
    ----------
    name : str
        The preset.
    results : dict
        Vehicle -> its league results, or None where it has not run.
    out : str
        The output folder named in the command.
    """
    lines = [f"# League: the `{name}` setting", "",
             f"Command: `{COMMAND.format(name=name, out=out)}` (resumable: the same command "
             f"again reuses every stored run). Every value below comes from "
             f"`halfcar_mj.league.run.PRESETS[{name!r}]` and the road-set definitions.", "",
             "## The setting", "", *setting_lines(name), ""]
    missing = [v for v, r in results.items() if r is None]
    if missing:
        lines += [f"Not run (no {', '.join(f'{v}/league.json' for v in missing)}): "
                  f"{', '.join(missing)}.", ""]
    for r in results.values():
        if r is not None:
            lines += vehicle_lines(r)
    return "\n".join(lines)


def write(name: str, out) -> Path:
    """Write ``OUT/league.md`` from the vehicles' ``OUT/VEHICLE/league.json``.

    Parameters
    ----------
    name : str
        The preset (a key of :data:`~halfcar_mj.league.run.PRESETS`).
    out : str or os.PathLike
        The preset's output folder.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    out = Path(out)
    results: dict[str, dict | None] = {}
    for v in PRESET_VEHICLES:
        f = out / v / "league.json"
        results[v] = json.loads(f.read_text()) if f.is_file() else None
    return _io.write_text(out / "league.md", markdown(name, results, str(out)))
