"""Matched-information comparison: each learned policy against the classical controller
that sees what it sees, on the held-out ISO 8608 class C roads.

The pairs (issue 20 item 2):

=============================  ================================  ==========================
information                    classical                         learned (shipped policy)
=============================  ================================  ==========================
full state                     ``lqr``                           ``ppo-<vehicle>``
state + road preview           ``preview`` (lookahead 2.5 m)     ``ppo-<vehicle>-preview``
measured outputs only          ``hinf``                          ``ppo-<vehicle>-outputs``
=============================  ================================  ==========================

plus ``passive``, and ``preview`` at its default (lookahead 0: the wheelbase preview
only) for reference. The preview policy sees 11 heights 0..2.5 m ahead of each wheel:
the road from the rear wheel to 2.5 m ahead of the front one, which is what
PreviewLQR(lookahead=2.5) previews (within its 0.5 s horizon). The outputs policy and
H-infinity both measure the suspension travels and body-corner accelerations only.

The roads, speed and scenario are those of the shipped policies' held-out score
(``scripts/train.py``: ``held_out_roads``; seeds 90000-90009, ``iso-c`` at 20 m/s).
Each cell is the mean +- the sample standard deviation over the roads of a_wk
(ISO 2631-1 Wk-weighted RMS vertical acceleration at the CG, m/s^2), the RMS
suspension travel (mm, mean of the corners) and the RMS dynamic tire load (% of the
static load, mean of the corners).

Usage: scripts/matched [--vehicle pitch] [--roads N] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

import halfcar_mj  # noqa: F401  (GL backend before mujoco)
from halfcar_mj import metrics
from halfcar_mj.controllers import make
from halfcar_mj.controllers.learned import shipped_policies
from halfcar_mj.cost import bryson_weights
from halfcar_mj.simulate import simulate
from halfcar_mj.vehicles import layout

sys.path.insert(0, str(Path(__file__).resolve().parent))
from train import PREVIEW, held_out_roads  # noqa: E402  (a sibling script, not a package)

#: (row label, what it observes, controller name, options, policy kind or None).
ROWS = (
    ("passive", "nothing", "passive", {}, None),
    ("lqr", "full state", "lqr", {}, None),
    ("learned (state)", "full state", "learned", {}, "state"),
    (f"preview (lookahead {PREVIEW['preview_distance']:g} m)", "state + road preview",
     "preview", {"lookahead": PREVIEW["preview_distance"]}, None),
    ("learned (preview)", "state + road preview", "learned", {}, "preview"),
    ("hinf", "outputs only", "hinf", {}, None),
    ("learned (outputs)", "outputs only", "learned", {}, "outputs"),
    ("preview (default, lookahead 0)", "state + wheelbase preview", "preview", {}, None),
)
#: Columns of the table: (key, header, scale from SI).
COLUMNS = (("awk", "a_wk (m/s²)", 1.0), ("travel", "RMS travel (mm)", 1e3),
           ("tire_load", "RMS dyn. tire load (% static)", 1e2))


def run_metrics(result, W, R) -> dict[str, float]:
    """a_wk (m/s^2), RMS travel (m, mean of the corners) and RMS dynamic tire load (1)."""
    s = metrics.summary(result, W, R)
    dtl = [v for k, v in s.items() if k.startswith("rms_dtl")]
    travel = np.sqrt(np.mean(np.asarray(result.travel) ** 2, axis=0))
    return {"awk": float(s["iso2631_awk"]), "travel": float(travel.mean()),
            "tire_load": float(np.mean(dtl))}


def compare(vehicle: str = "pitch", n_roads: int | None = None) -> dict:
    """Run every row of :data:`ROWS` on the held-out roads; the per-road metrics by row."""
    p, sc, roads = held_out_roads(vehicle)
    roads = roads[:n_roads]
    W, R = bryson_weights(layout(p).n_corners)  # the metrics used do not depend on them
    out: dict = {"vehicle": vehicle, "scenario": sc.name, "speed": sc.speed,
                 "seeds": [s for s, _ in roads], "rows": {}}
    for label, sees, name, options, kind in ROWS:
        policy = None
        if kind is not None:
            policy = f"ppo-{vehicle}" + ("" if kind == "state" else f"-{kind}")
            if policy not in shipped_policies():
                print(f"matched: {policy} is not shipped; row {label!r} skipped",
                      file=sys.stderr)
                continue
            options = {"policy": policy}
        ctrl = make(name, p, **options)
        runs = [run_metrics(simulate(ctrl, sc, params=p, road=road), W, R) for _, road in roads]
        out["rows"][label] = {"observes": sees, "controller": name, "policy": policy,
                              **{k: [r[k] for r in runs] for k, _, _ in COLUMNS}}
    return out


def table(result: dict) -> str:
    """The comparison as a Markdown table: mean +- sample standard deviation over the roads."""
    head = "| controller | observes | " + " | ".join(h for _, h, _ in COLUMNS) + " |"
    lines = [head, "|" + "---|" * (2 + len(COLUMNS))]
    for label, row in result["rows"].items():
        cells = []
        for key, _, scale in COLUMNS:
            v = np.asarray(row[key]) * scale
            spread = v.std(ddof=1) if v.size > 1 else 0.0
            cells.append(f"{v.mean():.3g} ± {spread:.2g}")
        lines.append(f"| {label} | {row['observes']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vehicle", choices=("quarter", "pitch", "roll", "full"), default="pitch")
    ap.add_argument("--roads", type=int, default=None,
                    help="use only the first N held-out roads (default all ten)")
    ap.add_argument("--json", type=Path, default=None, help="also write the per-road numbers")
    args = ap.parse_args(argv)
    if args.roads is not None and args.roads < 1:
        print(f"matched: --roads must be >= 1, got {args.roads}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    result = compare(args.vehicle, args.roads)
    result["seconds"] = round(time.perf_counter() - t0, 1)
    seeds = result["seeds"]
    print(f"{args.vehicle} car, scenario {result['scenario']} ({result['speed']:g} m/s), "
          f"{len(seeds)} held-out ISO C roads (seeds {seeds[0]}-{seeds[-1]}), "
          f"{result['seconds']:g} s")
    print(table(result))
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
