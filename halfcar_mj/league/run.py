"""Run a league: passive reference, tuning of every controller, test, trade-off sweeps.

Every simulation is a league run spec (:mod:`.worker`) stored in a SQLite file
of the sweep machinery (:mod:`halfcar_mj.sweep.store`, one writer lock, one
committed row per run). Before a generation is run, the keys already stored are
skipped; since the search is deterministic given the seed and the results, an
interrupted league run again with the same command replays its stored runs
and goes on where it stopped.

One generation asks every controller still tuning for its next candidate and
runs all their training cases together (on Dask workers, or in this process
with ``workers = 0``), one batch per candidate (its design is made once).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import time
from dataclasses import asdict, dataclass
from types import SimpleNamespace

import numpy as np

import halfcar_mj
from halfcar_mj import _checks
from halfcar_mj.cost import DEFAULT_U_MAX, DEFAULT_X_MAX
from halfcar_mj.engine.proof import check_engine
from halfcar_mj.errors import HalfcarError, ParameterError
from halfcar_mj.league import evaluate, optimise, ranking, roadsets, space
from halfcar_mj.league.worker import run_batch, spec_key
from halfcar_mj.params import VEHICLES, default_params
from halfcar_mj.sweep import cluster as cl
from halfcar_mj.sweep import store
from halfcar_mj.sweep.spec import MAX_RUNS, canonical
from halfcar_mj.vehicles import layout

#: Largest budget (objective evaluations per controller).
MAX_BUDGET: int = 1000
#: Largest number of points of a trade-off sweep.
MAX_SWEEP_POINTS: int = 50
#: Largest number of optimiser seeds per controller.
MAX_SEEDS: int = 20


@dataclass(frozen=True)
class LeagueOptions:
    """What defines a league.

    Attributes
    ----------
    vehicle : str
        ``"quarter"``, ``"pitch"``, ``"roll"`` or ``"full"`` (default parameters).
    controllers : tuple of str
        Controllers to rank (passive is always run as the reference); empty (the
        default): every controller of :data:`~halfcar_mj.league.space.LEAGUE_CONTROLLERS`
        that supports the vehicle (``learned`` only where a policy is shipped).
    train, test : str
        Road-set names (:data:`halfcar_mj.league.roadsets.ROADSETS`).
    budget : int
        Cap on the objective evaluations of each search (1 .. :data:`MAX_BUDGET`);
        one evaluation runs every training case once. A search stops earlier
        when it has converged (:func:`halfcar_mj.league.optimise.converged_at`:
        at most 1 % better over the last ceil(budget / 4) evaluations, at k >= 8).
    seed : int
        First seed of the optimiser (>= 0).
    seeds : int
        Optimiser seeds per controller, ``seed, seed + 1, ...`` (1 ..
        :data:`MAX_SEEDS`, default 3): each controller is tuned once per seed,
        and the test set ranks the best seed's tuned point (the seed with the
        best training score, feasible first) after its refinement onto the
        constraint that bounds it (:class:`halfcar_mj.league.optimise.Bisection`).
    travel_limit : float
        Largest peak suspension travel, m (default 0.1).
    force_budget : float
        Largest RMS actuator force per corner, N (default 1000).
    duration : float or None
        Simulated time of every case, s (None: the road sets').
    sweep_points : int
        Points of the LQR and H-infinity trade-off curves (0: none; default 5).
    geometry : str
        Suspension geometry of the model, ``"spatial"`` (default) or ``"joint"``
        (:class:`halfcar_mj.model.ModelOptions`).
    engine : str
        ``"mujoco"`` (default), ``"linear"`` or ``"auto"`` (:mod:`halfcar_mj.engine.proof`).
    linear_tolerance : float
        Largest max |delta| / peak for ``"auto"`` to use the linear engine (1e-9).
    """

    vehicle: str = "pitch"
    controllers: tuple[str, ...] = ()
    train: str = "iso-train"
    test: str = "iso-test"
    budget: int = 10
    seed: int = 0
    seeds: int = 3
    travel_limit: float = 0.1
    force_budget: float = 1000.0
    duration: float | None = None
    sweep_points: int = 5
    geometry: str = "spatial"
    engine: str = "mujoco"
    linear_tolerance: float = 1e-9

    def __post_init__(self) -> None:
        _checks.choice("--vehicle", self.vehicle, VEHICLES)
        if not self.controllers:
            object.__setattr__(self, "controllers", tuple(
                c for c in space.LEAGUE_CONTROLLERS if self.vehicle in space.VEHICLES[c]))
        for c in self.controllers:
            space.check_supported(c, self.vehicle)
        if len(set(self.controllers)) != len(self.controllers):
            raise ParameterError(f"--controllers names a controller twice: "
                                 f"{','.join(self.controllers)}")
        _checks.choice("--train", self.train, roadsets.ROADSETS)
        _checks.choice("--test", self.test, roadsets.ROADSETS)
        _checks.integer("--budget", self.budget, low=1, high=MAX_BUDGET)
        _checks.integer("--seed", self.seed, low=0)
        _checks.integer("--seeds", self.seeds, low=1, high=MAX_SEEDS)
        _checks.number("--travel-limit", self.travel_limit, "m", low=0.0, strict=True)
        _checks.number("--force-budget", self.force_budget, "N", low=0.0, strict=True)
        _checks.number("--duration", self.duration, "s", low=0.0, strict=True, allow_none=True)
        _checks.integer("--sweep-points", self.sweep_points, low=0, high=MAX_SWEEP_POINTS)
        _checks.choice("--geometry", self.geometry, ("spatial", "joint"))
        check_engine(self.engine, self.linear_tolerance)


#: Named league settings: the LeagueOptions fields each sets (its one source; the CLI's
#: ``--preset`` and :func:`preset` read it). ``"paper"``: every controller on the
#: paper road sets (:mod:`.roadsets`), joint geometry so that ``engine="auto"`` can prove
#: the linear engine exact (1e-9) where it is, a cap of 40 evaluations that the
#: convergence rule stops earlier, 3 optimiser seeds (docs/guide/league-paper.md).
PRESETS: dict[str, dict] = {
    "paper": {"train": "paper-train", "test": "paper-test", "budget": 40, "seed": 0,
              "seeds": 3, "travel_limit": 0.1, "force_budget": 1000.0, "duration": None,
              "sweep_points": 5, "geometry": "joint", "engine": "auto",
              "linear_tolerance": 1e-9},
}
#: Vehicles a preset runs (every one).
PRESET_VEHICLES: tuple[str, ...] = VEHICLES


def preset(name: str, vehicle: str, **changes) -> LeagueOptions:
    """The league of a named setting for one vehicle.

    Parameters
    ----------
    name : str
        A key of :data:`PRESETS`.
    vehicle : str
        ``"quarter"``, ``"pitch"``, ``"roll"`` or ``"full"``.
    **changes
        LeagueOptions fields that replace the preset's (``seed=1``).

    Returns
    -------
    LeagueOptions
    """
    _checks.choice("--preset", name, tuple(PRESETS))
    return LeagueOptions(vehicle=vehicle, **{**PRESETS[name], **changes})


def _vehicle(vehicle: str):
    p = default_params(vehicle)
    return p, layout(p)


def count_runs(opts: LeagueOptions, n_train: int, n_test: int) -> int:
    """Most simulations a league can need (checked before anything runs).

    Parameters
    ----------
    opts : LeagueOptions
        The league.
    n_train, n_test : int
        Cases of the training and test sets.
    """
    tuned = [c for c in opts.controllers if c != "passive"]
    sweeps = sum(opts.sweep_points for c in ("lqr", "hinf") if c in opts.controllers)
    return (n_train * (1 + opts.budget * len(tuned) * opts.seeds)
            + n_test * (1 + len(tuned) + sweeps))


class _Runner:
    """Runs specs not stored yet, on Dask or in process, and reads stored measures."""

    def __init__(self, con, definition_hash: str, connect, corners, quiet: bool) -> None:
        self.con, self.h, self.corners = con, definition_hash, corners
        self._connect, self.cluster, self.client, self.where = connect, None, None, "none needed"
        self._started = False
        self.quiet = quiet
        self.counts = {"new": 0, "stored": 0, "failed": 0}
        self.seconds = 0.0

    def run(self, batches: list[list[dict]]) -> None:
        seen: set[str] = set()  # a run asked twice (the same point of two seeds) runs once
        unique = []
        for b in batches:
            unique.append([s for s in b if s["key"] not in seen])
            seen.update(s["key"] for s in b)
        batches = unique
        keys = [s["key"] for b in batches for s in b]
        done = self._stored(keys)
        todo = [[s for s in b if s["key"] not in done] for b in batches]
        todo = [b for b in todo if b]
        self.counts["stored"] += len(done)
        store.link(self.con, self.h, [k for k in keys if k in done])
        if not todo:
            return
        t0 = time.perf_counter()
        if not self._started:  # the cluster starts when the first run is needed
            self._started = True
            self.cluster, self.client, self.where = self._connect()
        if self.client is None:
            for b in todo:
                self._store(run_batch(b))
        else:
            # distributed (Dask) costs ~1 s to import: only a league on a cluster needs it.
            from distributed import as_completed

            futures = [self.client.submit(run_batch, b, pure=False) for b in todo]
            for fut in as_completed(futures):
                self._store(fut.result())
                fut.release()
        self.seconds += time.perf_counter() - t0

    def _store(self, rows: list[dict]) -> None:
        for r in store.store_rows(self.con, rows, self.h):
            self.counts["new"] += 1
            self.counts["failed"] += r["status"] != "ok"

    def _stored(self, keys: list[str]) -> set[str]:
        out: set[str] = set()
        for i in range(0, len(keys), 500):
            chunk = keys[i:i + 500]
            q = f"SELECT key FROM runs WHERE key IN ({','.join('?' * len(chunk))})"
            out |= {k for (k,) in self.con.execute(q, chunk)}
        return out

    def rows(self, keys: list[str]) -> dict[str, dict]:
        out = {}
        for i in range(0, len(keys), 500):
            chunk = keys[i:i + 500]
            q = (f"SELECT key, status, metrics, error FROM runs WHERE key IN "
                 f"({','.join('?' * len(chunk))})")
            for k, status, metrics, error in self.con.execute(q, chunk):
                out[k] = {"status": status, "error": error,
                          "metrics": json.loads(metrics) if metrics else None}
        missing = [k for k in keys if k not in out]
        if missing:
            raise HalfcarError(f"{len(missing)} league runs did not come back (a worker died?); "
                               f"run the same command again to finish")
        return out

    def measures(self, keys: list[str]) -> list[dict | None]:
        rows = self.rows(keys)
        return [evaluate.measures(rows[k]["metrics"], self.corners)
                if rows[k]["status"] == "ok" else None for k in keys]

    def training_cases(self, keys: list[str], cases) -> list[dict | None]:
        """The measures of training runs with their case's ``seed`` and ``group`` (None: failed)."""
        return [None if m is None else {**m, "seed": c.seed, "group": c.group}
                for m, c in zip(self.measures(keys), cases, strict=True)]

    def errors(self, keys: list[str]) -> list[str]:
        rows = self.rows(keys)
        return [rows[k]["error"] for k in keys if rows[k]["status"] != "ok"]


def _specs(opts, params, lay, name: str, ctrl_opts: dict, cases, role: str) -> list[dict]:
    nc = lay.n_corners
    base = {
        "vehicle": opts.vehicle, "params": params.to_dict(), "controller": name,
        "controller_options": ctrl_opts, "control_dt": space.CONTROL_DT[name],
        "s_start": roadsets.S_START,
        "model": {"u_max": [3000.0] * nc, "actuator_lag": 0.0, "unilateral_tires": False,
                  "timestep": 0.001, "integrator": "Euler"},
        "cost": {"x_max": [b for b in DEFAULT_X_MAX for _ in range(nc)],
                 "u_max": [DEFAULT_U_MAX] * nc},
        "version": halfcar_mj.__version__,
    }
    geometry = getattr(opts, "geometry", "spatial")
    engine = getattr(opts, "engine", "mujoco")
    if geometry != "spatial":  # spatial leagues keep the keys they had before
        base["model"]["geometry"] = geometry
    if engine != "mujoco":
        base["engine"] = engine
        if engine == "auto":
            base["linear_tolerance"] = opts.linear_tolerance
    out = []
    for c in cases:
        s = {**base, "road": dict(c.road), "speed": c.speed, "duration": c.duration,
             "league": {"role": role, "case": c.name}}
        s["key"] = spec_key(s)
        out.append(s)
    return out


def definition(opts: LeagueOptions) -> SimpleNamespace:
    """The league's definition for the store (canonical JSON and its SHA-256).

    Parameters
    ----------
    opts : LeagueOptions
        The league.
    """
    text = canonical({"league": asdict(opts), "version": halfcar_mj.__version__})
    return SimpleNamespace(definition=text, text=text, name=f"league-{opts.vehicle}",
                           source="<halfcar league>",
                           definition_hash=hashlib.sha256(text.encode()).hexdigest())


def _client(workers: int | None, scheduler: str | None, quiet: bool = True):
    """(cluster, client, description); client None runs in this process."""
    if scheduler:
        client = cl._remote_client(scheduler)
        cl.check_workers(client)
        return None, client, scheduler
    n = workers if workers is not None else (os.cpu_count() or 1)
    if n == 0:
        return None, None, "in-process"
    n, _warning = cl.cap_workers(n)
    cluster, client = cl.local_cluster(n, quiet)
    try:
        cl.check_workers(client)
    except BaseException:
        cl.close_quietly(client, cluster)
        raise
    return cluster, client, f"{n} local Dask workers"


def run_league(opts: LeagueOptions, db, *, workers: int | None = None,
               scheduler: str | None = None, quiet: bool = True, log=None) -> dict:
    """Run (or resume) a league into the SQLite file ``db``; return its results.

    Parameters
    ----------
    opts : LeagueOptions
        The league.
    db : str or os.PathLike
        The SQLite results file (created if missing; a league's stored runs are reused).
    workers : int or None
        Local Dask worker processes (default: the CPU count); 0 runs in this process.
    scheduler : str or None
        Address ``tcp://HOST:PORT`` of a running Dask scheduler.
    quiet : bool
        No progress messages.
    log : callable or None
        Called with one line of progress text per generation (default: none).

    Returns
    -------
    dict
        The JSON-able league results (see :func:`halfcar_mj.league.report.write`).
    """
    if workers is not None:
        _checks.integer("--workers", workers, low=0)
    params, lay = _vehicle(opts.vehicle)
    train = roadsets.roadset(opts.train, params, opts.duration)
    test = roadsets.roadset(opts.test, params, opts.duration)
    held = roadsets.held_out(train, test)
    total = count_runs(opts, len(train.cases), len(test.cases))
    if total > MAX_RUNS:
        raise ParameterError(f"--budget {opts.budget} needs up to {total} runs, above the limit "
                             f"{MAX_RUNS}; lower --budget")
    corners = tuple(lay.corner_names)
    defn = definition(opts)
    t_start = time.perf_counter()
    with store.writer_lock(db, "halfcar league"):
        con = store.connect(db)
        try:
            store.record_sweep(con, defn, add=True)
            runner = _Runner(con, defn.definition_hash, lambda: _client(workers, scheduler, quiet),
                             corners, quiet)
            try:
                out = _league(opts, params, lay, train, test, runner, log or (lambda s: None))
            finally:
                cl.close_quietly(runner.client, runner.cluster)
            cost = _cost(con, defn.definition_hash)
        finally:
            con.close()
    out["held_out"] = held
    out["runs"] = {**runner.counts, "total_keys": runner.counts["new"] + runner.counts["stored"],
                   "run_seconds": runner.seconds,
                   "wall_seconds": time.perf_counter() - t_start,
                   "workers": runner.where, "cost": cost}
    return out


def _cost(con, definition_hash: str) -> dict[str, dict]:
    """Per controller: stored runs of the league, their CPU and wall seconds, engines used.

    The seconds are those each run took when it ran (a resumed league's stored
    runs keep theirs); ``engines`` counts the runs per engine (``None``: a run
    that failed or was stored before engines were recorded).
    """
    q = ("SELECT r.controller, r.engine, count(*), sum(r.cpu_seconds), sum(r.seconds) "
         "FROM runs r JOIN sweep_runs l ON l.key = r.key WHERE l.sweep_hash = ? "
         "GROUP BY r.controller, r.engine")
    out: dict[str, dict] = {}
    for ctrl, engine, n, cpu, wall in con.execute(q, (definition_hash,)):
        c = out.setdefault(ctrl, {"runs": 0, "cpu_seconds": 0.0, "seconds": 0.0,
                                  "engines": {}})
        c["runs"] += n
        c["cpu_seconds"] += cpu or 0.0
        c["seconds"] += wall or 0.0
        c["engines"][str(engine)] = n
    return out


def _league(opts, params, lay, train, test, runner, log) -> dict:
    nc = lay.n_corners
    spec = lambda name, o, cases, role: _specs(opts, params, lay, name, o, cases, role)  # noqa: E731
    # Passive reference on both sets.
    ref_tr = spec("passive", {}, train.cases, "reference")
    ref_te = spec("passive", {}, test.cases, "test")
    runner.run([ref_tr, ref_te])
    ref_cases = runner.training_cases([s["key"] for s in ref_tr], train.cases)
    if any(m is None for m in ref_cases):
        raise HalfcarError(f"the passive reference failed on the training set: "
                           f"{runner.errors([s['key'] for s in ref_tr])[0]}")
    ref = evaluate.training_score(ref_cases, None, opts.travel_limit, opts.force_budget)
    tuned = [c for c in opts.controllers if c != "passive"]
    tuning = _tune(opts, tuned, train, runner, log, spec, ref_cases, nc)
    _refine(opts, tuning, train, runner, log, spec, ref_cases, nc)
    best = {c: tuning[c]["best"] for c in tuned}
    # Test: tuned points and the trade-off sweeps.
    test_specs = {c: spec(c, best[c]["options"], test.cases, "test") for c in tuned}
    sweeps = _sweep_specs(opts, best, nc, test, spec)
    runner.run([ref_te, *test_specs.values(), *[s for pts in sweeps.values()
                                                  for _, s in pts]])
    tests = {"passive": _test_result(runner, ref_te, test)}
    for c in tuned:
        tests[c] = _test_result(runner, test_specs[c], test)
    curves = {c: [{"parameter": p, **_test_result(runner, s, test)} for p, s in pts]
              for c, pts in sweeps.items()}
    ranking = _rank(opts, tests, ["passive", *tuned])
    log(f"test: {len(tests)} controllers, {runner.counts['new']} runs new")
    return {
        "options": asdict(opts), "vehicle": opts.vehicle, "corners": list(lay.corner_names),
        "train": _set_json(train), "test": _set_json(test),
        "reference": {"train": ref, "test_dtl": tests["passive"]["score"]["iso"].get(
            "dtl", {}).get("mean")},
        "spaces": {c: [asdict(f) for f in space.SPACES[c]] for c in tuned},
        "control_dt": {c: space.CONTROL_DT[c] for c in ["passive", *tuned]},
        "history": {c: tuning[c]["histories"][str(tuning[c]["best_seed"])] for c in tuned},
        "histories": {c: tuning[c]["histories"] for c in tuned},
        "convergence": {c: tuning[c]["convergence"] for c in tuned},
        "seed_spread": {c: tuning[c]["spread"] for c in tuned},
        "refinement": {c: tuning[c]["refinement"] for c in tuned},
        "tuned": {c: {"seed": tuning[c]["best_seed"], **{k: best[c][k] for k in (
            "evaluation", "values", "options", "status", "feasible", "objective", "dtl",
            "dtl_ratio", "travel", "force", "violation")}} for c in tuned},
        "results": tests, "sweeps": curves, "ranking": ranking,
    }


def _tune(opts, tuned, train, runner, log, spec, ref_cases, nc) -> dict[str, dict]:
    """Tune every controller once per optimiser seed until converged or capped.

    One generation asks every search still going for its next candidate; a
    search stops when :func:`optimise.converged_at` says so or at the cap
    (``opts.budget``); a controller without free parameters is evaluated once.
    Returns per controller its histories and convergence verdicts (keyed by
    the seed as text), the best seed (feasible first, then the training
    objective; the lower seed on a tie), its best point and the seed spread.
    """
    seeds = [opts.seed + i for i in range(opts.seeds)]
    searches = {(c, s): optimise.OnePlusOne(space.start(c), s, c) for c in tuned for s in seeds}
    history: dict[tuple[str, int], list[dict]] = {k: [] for k in searches}
    going = set(searches)
    for gen in range(opts.budget):
        asked = _evaluate(opts, {key: (key[0], searches[key].ask()) for key in sorted(going)},
                          train, runner, spec, ref_cases, nc)
        if not asked:
            break
        for key, (vals, o, keys, score) in asked.items():
            better = searches[key].tell(score)
            errs = runner.errors(keys)
            h = history[key]
            h.append({"evaluation": gen + 1, "values": vals, "options": o, **score,
                      "incumbent": better, "sigma": searches[key].sigma,
                      "error": errs[0] if errs else None})
            if not space.SPACES[key[0]] or optimise.converged_at(h, opts.budget) is not None:
                going.discard(key)
        log(f"generation {gen + 1}/{opts.budget}: {len(asked)} candidates "
            f"({len(going)} searches going), {runner.counts['new']} runs new, "
            f"{runner.counts['stored']} stored")
    out = {}
    for c in tuned:
        bests = {s: min(history[(c, s)], key=optimise.rank_key) for s in seeds}
        top = min(seeds, key=lambda s: (optimise.rank_key(bests[s]), s))
        fixed = not space.SPACES[c]
        out[c] = {
            "histories": {str(s): history[(c, s)] for s in seeds},
            "convergence": {str(s): optimise.convergence(history[(c, s)], opts.budget, fixed)
                            for s in seeds},
            "best_seed": top, "best": bests[top],
            "spread": optimise.spread([b["objective"] if optimise.rank_key(b)[0] == 0 else None
                                       for b in bests.values()])}
    return out


def _evaluate(opts, points: dict, train, runner, spec, ref_cases, nc) -> dict:
    """Run candidates on the training roads in one batch and score them.

    ``points`` maps a search's key to (controller, unit point); returns the same
    keys to (values, options, run keys, :func:`evaluate.training_score`).
    """
    asked = {}
    for key, (c, z) in points.items():
        vals = space.values(c, z)
        o = space.options(c, vals, nc, opts.travel_limit)
        asked[key] = (vals, o, spec(c, o, train.cases, "tune"))
    if asked:
        runner.run([a[2] for a in asked.values()])
    out = {}
    for key, (vals, o, specs) in asked.items():
        keys = [x["key"] for x in specs]
        out[key] = (vals, o, keys, evaluate.training_score(
            runner.training_cases(keys, train.cases), ref_cases, opts.travel_limit,
            opts.force_budget))
    return out


def _refine(opts, tuning, train, runner, log, spec, ref_cases, nc) -> None:
    """Bisect each controller's best point towards the constraint that bounds it (in place).

    The bracket (:func:`optimise.nearest_better_infeasible`) runs from the best
    feasible point of every seed to the nearest candidate of any seed that was
    better but infeasible; :class:`optimise.Bisection` takes
    :data:`optimise.REFINE_STEPS` steps on it, all controllers' steps batched
    together. ``tuning[c]["best"]`` becomes the refined point and
    ``tuning[c]["refinement"]`` records the bracket and every step (None where
    nothing bounds the search: no such candidate, or no feasible best).
    """
    work = {}
    for c, t in tuning.items():
        t["refinement"] = None
        if not space.SPACES[c]:
            continue
        best = t["best"]
        cand = [(space.coords(c, h["values"]), h) for hist in t["histories"].values()
                for h in hist]
        far = optimise.nearest_better_infeasible(best, space.coords(c, best["values"]), cand)
        if far is not None:
            work[c] = optimise.Bisection(space.coords(c, best["values"]), far, best)
            t["refinement"] = {"start": {k: best[k] for k in ("values", "objective",
                                                             "dtl_ratio", "travel", "force")},
                               "far": space.values(c, far), "first_gap": work[c].gap,
                               "steps": []}
    for step in range(optimise.REFINE_STEPS):
        asked = _evaluate(opts, {c: (c, b.ask()) for c, b in work.items()}, train, runner,
                          spec, ref_cases, nc)
        if not asked:
            return
        for c, (vals, o, _keys, score) in asked.items():
            n = len(tuning[c]["histories"][str(tuning[c]["best_seed"])])
            entry = {"evaluation": n + step + 1, "values": vals, "options": o, **score,
                     "refined": True}
            accepted = work[c].tell(entry)
            tuning[c]["refinement"]["steps"].append(
                {**entry, "accepted": accepted, "gap": work[c].gap})
            if accepted:
                tuning[c]["best"] = entry
        log(f"refinement {step + 1}/{optimise.REFINE_STEPS}: {len(asked)} controllers, "
            f"{runner.counts['new']} runs new")
    for c, b in work.items():
        r = tuning[c]["refinement"]
        r["gap"] = b.gap
        r["improvement"] = 1.0 - float(b.best["objective"]) / float(r["start"]["objective"])


def _sweep_specs(opts, best, nc, test, spec) -> dict[str, list]:
    k = opts.sweep_points
    out: dict[str, list] = {}
    if k == 0:
        return out
    if "lqr" in best:
        vals = dict(best["lqr"]["values"])
        pts = []
        for f in np.geomspace(0.1, 10.0, k) if k > 1 else [1.0]:
            v = {**vals, "body_velocity_factor": float(vals["body_velocity_factor"] * f)}
            pts.append((float(f), spec("lqr", space.options("lqr", v, nc, opts.travel_limit),
                                       test.cases, "sweep")))
        out["lqr"] = pts
    if "hinf" in best:
        betas = np.linspace(0.05, 0.95, k) if k > 1 else [0.5]
        vals = dict(best["hinf"]["values"])  # the tuned weights, beta swept
        out["hinf"] = [(float(b), spec("hinf", space.options("hinf", {**vals, "beta": float(b)},
                                                             nc, opts.travel_limit),
                                       test.cases, "sweep")) for b in betas]
    return out


def _test_result(runner, specs, test) -> dict:
    keys = [s["key"] for s in specs]
    ms = runner.measures(keys)
    errs = runner.errors(keys)
    if errs:
        return {"status": "failed", "error": errs[0], "cases": None, "score": None}
    cases = [{"name": c.name, "seed": c.seed, "group": c.group, **m}
             for c, m in zip(test.cases, ms, strict=True)]
    return {"status": "ok", "error": None, "cases": cases, "score": evaluate.test_score(cases)}


def _rank(opts, tests, names) -> list[dict]:
    """The test ranking by the league rule (:mod:`halfcar_mj.league.ranking`)."""
    ref = tests["passive"]["score"]["iso"]
    rows, entries = [], []
    for c in names:
        t = tests[c]
        if t["status"] != "ok":
            rows.append({"controller": c, "status": "failed", "error": t["error"]})
            continue
        iso = t["score"]["iso"]
        travel = max(x["travel"] for x in t["cases"])
        force = max(x["force"] for x in t["cases"])
        cons = [ranking.limit_constraint("travel", travel, opts.travel_limit, "m")]
        if c != "passive":  # the reference meets its own tire-load bound; it has no force
            cons.insert(0, ranking.relative_constraint("dtl", iso["dtl"]["per_seed"],
                                                       ref["dtl"]["per_seed"]))
            cons.append(ranking.limit_constraint("force", force, opts.force_budget, "N"))
        entries.append({"controller": c, "comfort_per_seed": iso["comfort"]["per_seed"],
                        "constraints": cons})
        rows.append({"controller": c, "status": "ok", "comfort": iso["comfort"],
                     "dtl": iso["dtl"], "travel_max": travel, "force_max": force,
                     "comfort_vs_passive": iso["comfort"]["mean"] / ref["comfort"]["mean"]})
    by_name = {r["controller"]: r for r in rows}
    ok = []
    ranked = ranking.rank(entries) if entries else []
    lead = ranked[0]["comfort_per_seed"] if ranked else {}
    for e in ranked:
        r = by_name[e["controller"]]
        checks = {k.name: k.ok for k in e["constraints"]}
        r.update({"test_constraints": {k: checks.get(k, True) for k in ("dtl", "travel", "force")},
                  "constraints": [k.to_dict() for k in e["constraints"]],
                  "feasible": e["feasible"], "rank": e["rank"], "rank_text": e["rank_text"],
                  "tied_with_previous": e["tied_with_previous"],
                  "vs_previous": e["vs_previous"], "decided_by": e["decided_by"],
                  "marginal_overlap": e["marginal_overlap"]})
        d = evaluate.paired_difference(e["comfort_per_seed"], lead)
        r["vs_leader"] = d
        r["tied_with_leader"] = e is ranked[0] or (d["half_width"] is not None
                                                   and d["low"] <= 0.0 <= d["high"])
        ok.append(r)
    return ok + [r for r in rows if r["status"] != "ok"]


def _set_json(rs) -> dict:
    return {"name": rs.name, "seeds": list(rs.seeds), "speeds": list(rs.speeds),
            "cases": [asdict(c) for c in rs.cases]}


def finite(x) -> bool:
    """True for a finite real number.

    Parameters
    ----------
    x : Any
        The value.
    """
    return isinstance(x, (int, float)) and math.isfinite(x)
