"""Reports on a results file: percentiles and box plots per sweep, and the per-run CSV."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from halfcar_mj._io import atomic_path
from halfcar_mj.errors import HalfcarError
from halfcar_mj.sweep.store import read_runs, read_sweeps

#: Metric families the report shows, in this order: each is one key (``J``) or one key
#: per corner (``peak_travel_front``, ``peak_travel`` on the quarter car, ...).
MAIN_METRICS: tuple[str, ...] = ("J", "iso2631_awk", "peak_travel", "rms_dtl", "peak_u")
#: Unit of each family.
_UNITS = {"J": "", "iso2631_awk": "m/s^2", "peak_travel": "m", "rms_dtl": "", "peak_u": "N"}


def _family(key: str) -> str | None:
    """The :data:`MAIN_METRICS` family of a metric key, or None."""
    for fam in MAIN_METRICS:
        if key == fam or (fam not in ("J", "iso2631_awk") and key.startswith(fam + "_")):
            return fam
    return None


def _main_keys(rows: list[dict]) -> list[str]:
    """The metric keys of the rows' vehicle that the report shows, family by family."""
    keys: list[str] = []
    for r in rows:
        for k in r["metrics"] or {}:
            if _family(k) and k not in keys:
                keys.append(k)
    return sorted(keys, key=lambda k: MAIN_METRICS.index(_family(k)))
_UNLINKED = "runs without a recorded sweep definition"


def _percentiles(values: list[float]) -> dict[str, float]:
    a = np.asarray(values, dtype=float)
    p5, p50, p95 = np.percentile(a, [5, 50, 95])
    return {"n": int(a.size), "p5": float(p5), "p50": float(p50), "p95": float(p95),
            "mean": float(a.mean())}


def _fmt(v) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def _mkdir(folder: Path) -> None:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise HalfcarError(f"cannot create {folder}: {exc.strerror}") from None


def _sections(db) -> list[dict]:
    """The runs of each stored sweep definition, then the runs linked to none."""
    runs = read_runs(db)
    sections, linked = [], set()
    for s in read_sweeps(db):
        rows = [r for r in runs if r["key"] in s["keys"]]
        sections.append({"name": s["name"], "hash": s["hash"], "rows": rows})
        linked |= s["keys"]
    rest = [r for r in runs if r["key"] not in linked]
    if rest or not sections:
        names = sorted({r["sweep"] or "" for r in rest})
        sections.append({"name": ", ".join(names) if not linked else _UNLINKED, "hash": None,
                         "rows": rest})
    return sections


def _tabulate(rows: list[dict]) -> dict:
    controllers: list[str] = []
    for r in rows:
        if r["controller"] not in controllers:
            controllers.append(r["controller"])
    counts = {c: {"ok": 0, "failed": 0} for c in controllers}
    keys = _main_keys(rows)
    values: dict[str, dict[str, list[float]]] = {c: {m: [] for m in keys} for c in controllers}
    for r in rows:
        counts[r["controller"]][r["status"]] = counts[r["controller"]].get(r["status"], 0) + 1
        if r["status"] == "ok" and r["metrics"]:
            for m in keys:
                v = r["metrics"].get(m)
                if v is not None and math.isfinite(v):
                    values[r["controller"]][m].append(float(v))
    table = {c: {m: _percentiles(v) for m, v in values[c].items() if v} for c in controllers}
    return {"controllers": controllers, "counts": counts, "values": values, "table": table,
            "keys": keys}


def _boxplots(path: Path, title: str, tab: dict) -> bool:
    """Write the box plots of one section; False when there is nothing to plot."""
    # matplotlib costs ~0.5 s to import: only a report with runs to plot loads it.
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    controllers, values = tab["controllers"], tab["values"]
    if not any(tab["table"][c] for c in controllers):
        return False
    ncol = 4
    keys = tab["keys"]
    nrow = math.ceil(len(keys) / ncol)
    fig = Figure(figsize=(4 * ncol, 3.4 * nrow))
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrow, ncol, squeeze=False)
    for ax, m in zip(axes.flat, keys):
        present = [(c, values[c][m]) for c in controllers if values[c][m]]
        if present:
            ax.boxplot([d for _, d in present], tick_labels=[c for c, _ in present],
                       showmeans=True)
        family = _family(m)
        unit = _UNITS[family] if family is not None else ""
        ax.set_title(f"{m} ({unit})" if unit else m)
        ax.grid(True, axis="y", alpha=0.3)
    for ax in list(axes.flat)[len(keys):]:
        ax.set_visible(False)
    fig.suptitle(title)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=100, format="png")
    return True


def _section_lines(sec: dict, tab: dict, level: str, png: Path | None) -> list[str]:
    rows = sec["rows"]
    lines = [f"{len(rows)} runs: " + ", ".join(
        f"{c} {n['ok']} ok / {n['failed']} failed" for c, n in tab["counts"].items()), ""]
    swept_keys: list[str] = []
    ranges: dict[str, list] = {}
    for r in rows:
        for k, v in (r["spec"].get("swept") or {}).items():
            if k not in swept_keys:
                swept_keys.append(k)
            ranges.setdefault(k, []).append(v)
    if swept_keys:
        lines += [f"{level} Swept values", "", "| name | min | max | distinct |",
                  "|---|---|---|---|"]
        for k in swept_keys:
            vs = ranges[k]
            lo, hi = (min(vs), max(vs)) if all(isinstance(v, (int, float)) for v in vs) \
                else (sorted(map(str, vs))[0], sorted(map(str, vs))[-1])
            lines.append(f"| {k} | {_fmt(lo)} | {_fmt(hi)} | {len(set(vs))} |")
        lines.append("")
    lines += [f"{level} Percentiles of the main metrics (successful runs)", "",
              "| controller | metric | n | p5 | p50 | p95 | mean |",
              "|---|---|---|---|---|---|---|"]
    for c in tab["controllers"]:
        for m, s in tab["table"][c].items():
            lines.append(f"| {c} | {m} | {s['n']} | {_fmt(s['p5'])} | {_fmt(s['p50'])} | "
                         f"{_fmt(s['p95'])} | {_fmt(s['mean'])} |")
    if png is not None:
        lines += ["", f"![box plots]({png.name})"]
    errors: dict[str, int] = {}
    for r in rows:
        if r["status"] != "ok":
            errors[r["error"] or "?"] = errors.get(r["error"] or "?", 0) + 1
    if errors:
        lines += ["", f"{level} Failures", "", "| runs | error |", "|---|---|"]
        for msg, n in sorted(errors.items(), key=lambda kv: -kv[1]):
            lines.append(f"| {n} | {msg.replace('|', '/')} |")
    return lines


def report(db, out, csv_path=None) -> dict:
    """Write ``out/report.md``, ``out/percentiles.csv`` and box plots of a results file.

    Per sweep stored in the file (one section each: sweeps with different
    definitions are never pooled), per controller and main metric
    (the families of :data:`MAIN_METRICS`): p5, p50, p95 and mean over the successful runs
    (non-finite values left out). Runs linked to no stored definition (a file
    written before definitions were recorded) form their own section. Each file
    is written under a temporary name in its folder and renamed when complete.
    The plots use matplotlib's object-oriented API (no pyplot, the global
    backend is left alone): ``boxplots.png``, or ``boxplots-N.png`` for section
    N when there are several.

    Parameters
    ----------
    db : str or os.PathLike
        The SQLite results file to report on.
    out : str or os.PathLike
        Output folder (created if missing).
    csv_path : str, os.PathLike or None
        If given, also export every run to this CSV file (see :func:`export_csv`).

    Returns
    -------
    dict
        ``files`` (written paths), ``runs`` (number of runs), ``sections`` (per
        section: ``name``, ``hash`` (None for unlinked runs), ``runs``,
        ``percentiles`` ({controller: {metric: {n, p5, p50, p95, mean}}}) and
        ``failed`` ({controller: n})); ``percentiles`` and ``failed`` are also
        given at the top level for the first section.
    """
    sections = _sections(db)
    out = Path(out)
    _mkdir(out)
    several = len(sections) > 1
    pct = out / "percentiles.csv"
    tabs = [_tabulate(sec["rows"]) for sec in sections]
    with atomic_path(pct) as tmp, tmp.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["controller", "metric", "n", "p5", "p50", "p95", "mean", "sweep",
                    "definition"])
        for sec, tab in zip(sections, tabs):
            for c in tab["controllers"]:
                for m, s in tab["table"][c].items():
                    w.writerow([c, m, s["n"], repr(s["p5"]), repr(s["p50"]), repr(s["p95"]),
                                repr(s["mean"]), sec["name"], sec["hash"] or ""])
    files = [pct]
    n_runs = sum(len(sec["rows"]) for sec in sections)
    lines = [f"# Sweep report: {Path(db).name}", ""]
    if several:
        lines += [f"{n_runs} runs in {len(sections)} sweeps with different definitions, "
                  f"reported apart.", ""]
    result_sections = []
    for i, (sec, tab) in enumerate(zip(sections, tabs), start=1):
        label = sec["name"] + (f" (definition {sec['hash'][:12]})" if sec["hash"] else "")
        png = out / (f"boxplots-{i}.png" if several else "boxplots.png")
        if _boxplots(png, f"sweep {label}: {len(sec['rows'])} runs", tab):
            files.append(png)
        else:
            png = None
        if several:
            lines += [f"## Sweep {label}", ""]
        lines += _section_lines(sec, tab, "###" if several else "##", png)
        lines.append("")
        result_sections.append({
            "name": sec["name"], "hash": sec["hash"], "runs": len(sec["rows"]),
            "percentiles": tab["table"],
            "failed": {c: n["failed"] for c, n in tab["counts"].items()}})
    md = out / "report.md"
    with atomic_path(md) as tmp:
        tmp.write_text("\n".join(lines).rstrip("\n") + "\n")
    files.insert(0, md)
    if csv_path:
        files.append(export_csv(db, csv_path))
    return {"files": files, "runs": n_runs, "sections": result_sections,
            "percentiles": result_sections[0]["percentiles"],
            "failed": result_sections[0]["failed"]}


def export_csv(runs, path) -> Path:
    """One row per run: key, status, controller, swept values, metrics, error, seconds.

    The file is written under a temporary name in its folder and renamed when complete.

    Parameters
    ----------
    runs : str, os.PathLike or list of dict
        A results file, or the list of :func:`halfcar_mj.sweep.read_runs`.
    path : str or os.PathLike
        The CSV file to write (its folder is created if missing).
    """
    if not isinstance(runs, list):
        runs = read_runs(runs)
    swept: list[str] = []
    metrics: list[str] = []
    for r in runs:
        for k in r["spec"].get("swept") or {}:
            if k not in swept:
                swept.append(k)
        for k in r["metrics"] or {}:
            if k not in metrics:
                metrics.append(k)
    path = Path(path)
    _mkdir(path.parent)
    with atomic_path(path) as tmp, tmp.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["key", "status", "controller", "sweep", "case", *swept, *metrics,
                    "error", "seconds"])
        for r in runs:
            sv = r["spec"].get("swept") or {}
            mv = r["metrics"] or {}
            w.writerow([r["key"], r["status"], r["controller"], r["sweep"], r["case_id"],
                        *(sv.get(k, "") for k in swept),
                        *(repr(mv[k]) if k in mv else "" for k in metrics),
                        r["error"] or "", r["seconds"]])
    return path
