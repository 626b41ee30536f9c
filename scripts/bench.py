"""Benchmarks of halfcar_mj; see scripts/bench. Speed is compared as ratios in one process."""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np

import halfcar_mj  # noqa: F401  (GL backend before mujoco)

SECTIONS = ("simulate", "batch", "env", "import", "mpc", "league", "sweep", "fuzzy",
            "render", "compare", "elements")

#: The scenario each vehicle's single runs are timed on.
LOOP_SCENARIOS = {"quarter": "quarter-bump", "pitch": "seed", "roll": "seed-roll",
                  "full": "full-bump"}
#: Every target of the engine issue: (section, key, comparison, bound, what it is).
TARGETS = (
    ("simulate", "pitch.lqr_ratio", "<=", 1.5,
     'simulate("lqr", "seed") end to end / bare mj_step loop'),
    ("simulate", "pitch.fixed_steps_0.1s", "<=", 1000.0,
     "fixed cost of a 0.1 s run, in bare mj_step steps"),
    ("batch", "end_to_end_ratio", "<=", 1.2,
     "simulate_many 256 LQR cars x 4 s, 1 thread, whole call / bare, per car-step"),
    ("env", "single_ratio", "<=", 2.0, "single env step / its bare physics steps"),
    ("env", "vector_vs_open_loop", ">=", 0.8, "vector env (64) rate / open-loop Batch rate"),
    ("import", "ratio", "<=", 1.5, "import halfcar_mj / import numpy, mujoco"),
    ("import", "help_loads_numpy_or_mujoco", "==", 0.0, "halfcar --help loads numpy or mujoco"),
    ("mpc", "ratio_to_lqr", "<=", 30.0, "MPC on the seed scenario / LQR, same run"),
    ("league", "smoke_s", "<=", 15.0, "smoke league, all controllers, pitch car, s"),
    ("sweep", "pitch.auto_1e4_s", "<=", 150.0,
     "10^4 ISO runs of 10 s, 2 workers, engine auto (from 10^3), s"),
    ("sweep", "pitch.mujoco_1e4_s", "<=", 1200.0,
     "10^4 ISO runs of 10 s, 2 workers, engine mujoco (from 10^3), s"),
    ("elements", "simulate_ratio", "<=", 1.5,
     'simulate("passive", "seed") with all four suspension elements / linear'),
)


def _times(fn, repeats: int) -> list[float]:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return times


def _median_time(fn, repeats: int) -> float:
    return statistics.median(_times(fn, repeats))


def _min_time(fn, repeats: int) -> float:
    return min(_times(fn, repeats))


def _bare(scenario: str, duration: float | None = None):
    """A bare Python loop of mj_step on the scenario's physics model, and its step count."""
    import mujoco

    from halfcar_mj.engine import cache
    from halfcar_mj.model import Vehicle
    from halfcar_mj.scenario import load_scenario

    sc = load_scenario(scenario)
    car = Vehicle(cache.physics_model(sc.vehicle, sc.road(), sc.model), sc.vehicle)
    n = int(round((duration or sc.duration) / sc.model.timestep))
    m, d, step = car.model, car.data, mujoco.mj_step

    def raw():
        for _ in range(n):
            step(m, d)

    car.reset(sc.s_start)
    return raw, n


def _paired(fn, raw, repeats: int) -> tuple[float, float, float]:
    """(min, median) of fn's time over raw's time, each pair timed back to back, and fn's
    least time: on a shared machine whose speed drifts, a ratio of two minima taken at
    different moments measures the drift; a pair sees the same machine."""
    ratios, times = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        raw()
        t1 = time.perf_counter()
        fn()
        t2 = time.perf_counter()
        ratios.append((t2 - t1) / (t1 - t0))
        times.append(t2 - t1)
    return min(ratios), statistics.median(ratios), min(times)


def bench_simulate(repeats: int = 7) -> dict:
    """simulate(name, scenario) end to end against a bare mj_step loop of the same length.

    Per vehicle and controller: the whole ``simulate`` call (arguments, the
    cached model with its road written, the design from the cache, plan, loop,
    result), each timed right after a bare loop of Python ``mj_step`` calls of
    the same length on the same physics model; ``*_ratio`` is the least ratio of
    ``repeats`` such pairs, ``*_median`` their median. ``*_cold_ratio`` clears
    the engine's caches before each call (model compile and controller design
    included). ``fixed_steps_0.1s``: what a 0.1 s run costs beyond its 100 bare
    steps, in bare steps, with warm caches (``..._cold``: cleared caches).
    """
    from halfcar_mj.engine import cache
    from halfcar_mj.simulate import simulate

    out: dict = {}
    for vehicle, scenario in LOOP_SCENARIOS.items():
        raw, n = _bare(scenario)
        raw_short, _ = _bare(scenario, 0.1)
        row: dict = {"scenario": scenario, "steps": n,
                     "bare_step_us": _min_time(raw, 3) / n * 1e6}
        for name in ("passive", "lqr", "fuzzy", "hinf"):
            simulate(name, scenario)  # warm: imports, numba, the design cache

            def warm(c=name, sc=scenario):
                simulate(c, sc)

            def cold(c=name, sc=scenario):
                cache.clear()
                simulate(c, sc)

            row[f"{name}_ratio"], row[f"{name}_median"], _ = _paired(warm, raw, repeats)
            row[f"{name}_cold_ratio"], _, _ = _paired(cold, raw, max(3, repeats // 2))
        step = row["bare_step_us"] * 1e-6

        def short(sc=scenario):
            simulate("lqr", sc, duration=0.1)

        def short_cold(sc=scenario):
            cache.clear()
            simulate("lqr", sc, duration=0.1)

        t_raw = _min_time(raw_short, repeats)
        row["fixed_steps_0.1s"] = (_min_time(short, repeats) - t_raw) / step
        row["fixed_steps_0.1s_cold"] = (_min_time(short_cold, repeats) - t_raw) / step
        out[vehicle] = row
    return out


def bench_batch(n_cars: int = 256, duration: float = 4.0, repeats: int = 3) -> dict:
    """simulate_many(256 LQR cars x 4 s, threads=1), the whole call, against bare mj_step.

    Each repeat times a bare loop of as many ``mj_step`` calls as the call steps
    cars (one car, ``n_cars`` times) and then the call; the ratio per
    car-step is the least of the repeats' paired ratios.
    """
    from halfcar_mj.batch import simulate_many

    raw, n = _bare("seed", duration)
    runs = [dict(controller="lqr", duration=duration, speed=4.0 + 2.0 * i / n_cars)
            for i in range(n_cars)]
    simulate_many(runs[:4], threads=1)  # warm: numba, designs

    def raw_all():
        for _ in range(n_cars):
            raw()

    best, median, t_call = _paired(lambda: simulate_many(runs, threads=1), raw_all, repeats)
    return {"cars": n_cars, "steps": n, "end_to_end_us_per_car_step": t_call / (n * n_cars) * 1e6,
            "end_to_end_ratio": best, "end_to_end_median": median}


def bench_env(n_steps: int = 300, n_envs: int = 64, repeats: int = 5) -> dict:
    """The single env's step against its bare physics steps; the vector env against Batch.

    ``single_ratio``: one ``step`` (10 ms control period, 10 physics steps)
    over 10 bare ``mj_step`` calls on the episode's model. ``vector_vs_open_loop``:
    the vector env's car-steps per second over an open-loop
    ``mujoco.batch.Batch.step(nstep=frame_skip)`` of as many cars.
    """
    import mujoco
    import mujoco.batch

    from halfcar_mj.envs import ActiveSuspensionEnv, ActiveSuspensionVectorEnv

    env = ActiveSuspensionEnv(control_dt=0.01, episode_length=10.0)
    env.reset(seed=0)
    acts = np.random.default_rng(0).uniform(-1000, 1000, (n_steps, 2))
    car = env._car.car
    m, d = car.model, car.data
    fs = env.config.frame_skip

    def single():
        env.reset(seed=0)
        t0 = time.perf_counter()
        for a in acts:
            env.step(a)
        return time.perf_counter() - t0

    def bare():
        for _ in range(n_steps * fs):
            mujoco.mj_step(m, d)

    single()
    pairs = []
    for _ in range(repeats):  # each env run right after its bare loop (see _paired)
        t0 = time.perf_counter()
        bare()
        t_b = time.perf_counter() - t0
        pairs.append((single() / t_b, t_b))
    t_env = min(r * t_b for r, t_b in pairs)
    t_bare = min(t_b for _, t_b in pairs)
    single_ratio = min(r for r, _ in pairs)
    venv = ActiveSuspensionVectorEnv(n_envs, control_dt=0.01, episode_length=5.0)
    venv.reset(seed=0)
    vacts = np.random.default_rng(0).uniform(-1000, 1000, (100, n_envs, 2))

    def vector():
        for a in vacts:
            venv.step(a)

    batch = mujoco.batch.Batch(venv._fleet.model, n_envs, 1)

    def open_loop():
        for _ in range(100):
            batch.step(nstep=fs)

    vector()
    open_loop()
    # 3 x 100 steps < one 500-step episode: no resets; each pair back to back
    best, _, t_vec = _paired(vector, open_loop, 3)
    t_open = t_vec / best
    return {"frame_skip": fs, "single_step_us": t_env / n_steps * 1e6,
            "bare_steps_us": t_bare / n_steps * 1e6, "single_ratio": single_ratio,
            "vector_envs": n_envs, "vector_steps_per_s": 100 * n_envs / t_vec,
            "open_loop_steps_per_s": 100 * n_envs / t_open,
            "vector_vs_open_loop": 1.0 / best}


def _all_elements():
    """The guide's element set (docs/guide/suspension.md) with a spring curve: all four."""
    from halfcar_mj.suspension import Curve, Stop, Suspension

    return Suspension(
        damper=Curve(rebound=((0.1, 300.0), (0.5, 900.0)), bump=((0.1, 150.0), (0.5, 400.0))),
        spring=Curve(rebound=((0.02, 500.0), (0.05, 1600.0))),
        bump_stop=Stop(clearance=0.01, stiffness=4e5, damping=500.0),
        rebound_stop=Stop(clearance=0.01, stiffness=4e5))


class _PythonZero:
    """u = 0 from Python: simulate takes its Python loop (the elements' reference path)."""

    name = "python-zero"

    def __init__(self, n: int) -> None:
        self.u = np.zeros(n)

    def __call__(self, obs):
        return self.u

    def reset(self) -> None:
        pass


def bench_elements(repeats: int = 5, n_cars: int = 16, n_steps: int = 300) -> dict:
    """Nonlinear suspension elements (all four) against the linear suspension.

    ``simulate_ratio``: ``simulate("passive", "seed")`` with the elements over the
    same run linear, each pair back to back (the compiled loop: mj_step1, the
    forces, mj_step2 against mj_step); ``python_loop_s``: the same run through the
    Python loop (a Python controller), the elements' reference path. ``batch``:
    ``simulate_many`` of ``n_cars`` seed runs on 2 threads, per car-step.
    ``env``: the single env's step with the elements over without.
    """
    from halfcar_mj.batch import simulate_many
    from halfcar_mj.envs import ActiveSuspensionEnv
    from halfcar_mj.model import ModelOptions
    from halfcar_mj.simulate import simulate

    el, lin = ModelOptions(suspension=_all_elements()), ModelOptions()

    def run(opts, controller="passive"):
        return lambda: simulate(controller, "seed", model_options=opts)

    run(el)()
    run(lin)()
    best, _, t_el = _paired(run(el), run(lin), repeats)
    t_py = _min_time(run(el, _PythonZero(2)), 2)
    steps = simulate("passive", "seed").t.size
    out = {"steps": steps, "simulate_s": t_el, "linear_s": t_el / best, "simulate_ratio": best,
           "python_loop_s": t_py, "python_vs_compiled": t_py / t_el}
    runs = [dict(controller="lqr", scenario="seed", duration=4.0, model_options=o)
            for o in (el,) * n_cars]
    simulate_many(runs[:2], threads=2)
    t_many = _min_time(lambda: simulate_many(runs, threads=2), 3)
    t_many_lin = _min_time(lambda: simulate_many(
        [{**r, "model_options": lin} for r in runs], threads=2), 3)
    n_many = n_cars * int(round(4.0 / 0.001))
    out["batch"] = {"cars": n_cars, "elements_us_per_car_step": t_many / n_many * 1e6,
                    "linear_us_per_car_step": t_many_lin / n_many * 1e6,
                    "ratio": t_many / t_many_lin}
    acts = np.random.default_rng(0).uniform(-1000, 1000, (n_steps, 2))
    envs = {k: ActiveSuspensionEnv(episode_length=10.0, suspension=s)
            for k, s in (("elements", _all_elements()), ("linear", None))}

    def episode(env):
        def go():
            env.reset(seed=0)
            for a in acts:
                env.step(a)
        return go

    for env in envs.values():
        episode(env)()
    best_env, _, t_env = _paired(episode(envs["elements"]), episode(envs["linear"]), repeats)
    out["env"] = {"single_step_us": t_env / n_steps * 1e6, "ratio": best_env}
    return out


def bench_import(repeats: int = 7) -> dict:
    """Wall time of ``import halfcar_mj`` against ``import numpy, mujoco`` (fresh processes).

    Also whether ``halfcar --help`` loads numpy or mujoco (1 if it does).
    """
    import subprocess
    import sys

    def wall(code: str) -> float:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True)
        return time.perf_counter() - t0

    base, ours = [], []
    for _ in range(repeats):
        base.append(wall("import numpy, mujoco"))
        ours.append(wall("import halfcar_mj"))
    probe = ("import sys, runpy; sys.argv = ['halfcar', '--help']\n"
             "try:\n    runpy.run_module('halfcar_mj', run_name='__main__')\n"
             "except SystemExit:\n    pass\n"
             "print(int('numpy' in sys.modules or 'mujoco' in sys.modules), file=sys.stderr)")
    proc = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                          check=True)
    return {"numpy_mujoco_s": min(base), "halfcar_mj_s": min(ours),
            "ratio": min(ours) / min(base),
            "help_loads_numpy_or_mujoco": float(proc.stderr.strip().splitlines()[-1])}


def bench_mpc(repeats: int = 2) -> dict:
    """MPC on the seed scenario (its own 0.01 s control period in the 1 kHz loop) against LQR.

    Both by name through ``simulate`` (12 s), the least of ``repeats``; also the
    OSQP statistics of MPC's run.
    """
    from halfcar_mj.controllers import make
    from halfcar_mj.simulate import simulate

    simulate("lqr", "seed")
    t_lqr = _min_time(lambda: simulate("lqr", "seed"), repeats)
    t_mpc = _min_time(lambda: simulate("mpc", "seed"), repeats)
    mpc = make("mpc")
    simulate(mpc, "seed")
    st = mpc.settings()
    keys = ("solves", "solve_us_median", "solve_us_max", "unconstrained_steps",
            "qp_variables", "qp_constraints")
    return {"lqr_s": t_lqr, "mpc_s": t_mpc, "ratio_to_lqr": t_mpc / t_lqr,
            **{k: st[k] for k in keys if k in st}}


def bench_league() -> dict:
    """Seconds of the smoke league (every controller, pitch car, budget 3, one optimiser
    seed as when the target was set; the league's default is 3 seeds), in process."""
    import tempfile

    from halfcar_mj.league.run import LeagueOptions, run_league

    opts = LeagueOptions(vehicle="pitch", train="smoke-train", test="smoke-test", budget=3,
                         seeds=1)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run_league(opts, Path(tmp) / "league.sqlite", workers=0)
        return {"controllers": len(opts.controllers), "smoke_s": time.perf_counter() - t0}


def bench_fuzzy(n_calls: int = 300, seed: int = 0) -> dict:
    """Per-call time of FuzzyPD.evaluate vs skfuzzy ControlSystemSimulation.compute()."""
    from skfuzzy import control as ctrl

    from halfcar_mj.controllers.fuzzy import FuzzyPD

    fis = FuzzyPD()
    sim = ctrl.ControlSystemSimulation(fis.to_skfuzzy())
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-1.3, 1.3, size=(n_calls, 2))
    ref = np.empty(n_calls)
    t0 = time.perf_counter()
    for i, (e, de) in enumerate(pts):
        sim.input["e"] = e
        sim.input["de"] = de
        sim.compute()
        ref[i] = sim.output["u"]
    sk_us = (time.perf_counter() - t0) / n_calls * 1e6
    fast = np.array([fis.evaluate(e, de) for e, de in pts])
    reps = 20000
    e, de = float(pts[0, 0]), float(pts[0, 1])
    t0 = time.perf_counter()
    for _ in range(reps):
        fis.evaluate(e, de)
    ev_us = (time.perf_counter() - t0) / reps * 1e6
    pair_e, pair_de = pts[:2, 0].copy(), pts[:2, 1].copy()
    t0 = time.perf_counter()
    for _ in range(reps):
        fis.evaluate(pair_e, pair_de)
    pair_us = (time.perf_counter() - t0) / reps * 1e6
    return {
        "skfuzzy_compute_us": sk_us,
        "evaluate_scalar_us": ev_us,
        "evaluate_pair_us": pair_us,
        "speedup_scalar": sk_us / ev_us,
        "speedup_pair_vs_two_computes": 2 * sk_us / pair_us,
        "max_abs_error": float(np.abs(fast - ref).max()),
        "n_compared": n_calls,
        "targets": {"speedup": 1000.0, "max_abs_error": 1e-9},
    }


def bench_compare(repeats: int = 3) -> dict:
    """Seconds of ``halfcar compare --scenario seed`` (no video), after the imports.

    Returns ``compare_s`` (the first run in this process, with the fuzzy
    controller's numba cache load) and ``compare_warm_s`` (the least of
    ``repeats`` further runs), each including the report folder.
    """
    import tempfile

    import matplotlib.figure  # noqa: F401
    import scipy.integrate  # noqa: F401

    import halfcar_mj.controllers.fuzzy  # noqa: F401
    import halfcar_mj.simulate  # noqa: F401
    from halfcar_mj.compare import compare

    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        compare("seed", out=Path(tmp) / "first")
        out["compare_s"] = time.perf_counter() - t0
        warm = []
        for i in range(repeats):
            t0 = time.perf_counter()
            compare("seed", out=Path(tmp) / f"warm{i}")
            warm.append(time.perf_counter() - t0)
        out["compare_warm_s"] = min(warm)
    out["target_s"] = 3.0
    return out


_BENCH_SCENARIO = """name = "bench-iso-{vehicle}"
speed = 20.0
duration = 10.0
s_start = 5.0
{vehicle_table}
[road]
kind = "iso8608"
road_class = "C"
seed = 1
start = 8.0
fade_in = 10.0
length = 240.0
ds = 0.02

[model]
geometry = "joint"
"""


def bench_sweep(n_runs: int = 1000, duration: float = 10.0, workers: int = 2,
                vehicles=("pitch", "quarter", "roll", "full"),
                controllers=("passive", "lqr", "skyhook")) -> dict:
    """10^3 ISO runs of 10 s on ``workers`` Dask workers, engine auto and mujoco, per vehicle.

    Each run is a class C road with its own seed at 20 m/s on the vehicle with
    ``geometry = "joint"``, for each of ``controllers``; the time from the first
    submission to the last stored row (the cluster started before) is scaled to
    10^4 runs (``*_1e4_s``: measured on ``n_runs``, extrapolated, not run). The
    other vehicles run a tenth as many runs. The full car stays on MuJoCo under
    auto at the default tolerance (its mass matrix depends on roll, 2e-6).

    Worker processes are spawned, so a script calling this must do so under
    ``if __name__ == "__main__":``.
    """
    import os
    import tempfile

    from halfcar_mj.errors import HalfcarError
    from halfcar_mj.sweep import parse_sweep, read_runs, run_sweep
    from halfcar_mj.sweep.cluster import check_workers, local_cluster

    result: dict = {}
    t0 = time.perf_counter()
    cluster, client = local_cluster(workers)
    try:
        check_workers(client)
        result["startup_s"] = time.perf_counter() - t0
        with tempfile.TemporaryDirectory() as tmp:
            for vehicle in vehicles:
                runs = n_runs if vehicle == vehicles[0] else max(30, n_runs // 10)
                per_ctrl = max(1, runs // len(controllers))
                table = "" if vehicle == "pitch" else f'[vehicle]\ntype = "{vehicle}"\n'
                path = Path(tmp) / f"{vehicle}.toml"
                path.write_text(_BENCH_SCENARIO.format(vehicle=vehicle, vehicle_table=table))
                row: dict = {"runs": per_ctrl * len(controllers)}
                for engine in ("auto", "mujoco"):
                    data = {"name": f"bench-{vehicle}-{engine}", "scenario": str(path),
                            "controllers": list(controllers), "duration": float(duration),
                            "grid": {"road_class": ["C"],
                                     "road_seed": {"range": [0, per_ctrl]}},
                            "engine": engine}
                    sw = parse_sweep(data, source="<bench>")
                    db = Path(tmp) / f"{vehicle}-{engine}.sqlite"
                    stats = run_sweep(sw, db, client=client)
                    if stats["failed"] or stats["lost"]:
                        raise HalfcarError(f"bench: {stats['failed']} runs failed, "
                                           f"{stats['lost']} batches lost ({vehicle}, {engine})")
                    stored = read_runs(db)
                    linear = sum(r["engine"] == "linear" for r in stored)
                    row[f"{engine}_s"] = stats["seconds"]
                    row[f"{engine}_1e4_s"] = stats["seconds"] * 1e4 / len(stored)
                    row[f"{engine}_linear_runs"] = linear
                result[vehicle] = row
    finally:
        client.close()
        cluster.close()
    result["load_average"] = os.getloadavg()
    return result


def bench_render(width: int = 640, height: int = 480, n_frames: int = 240,
                 repeats: int = 3) -> dict:
    """ms per frame of the video pipeline, min over repeats, for both qualities.

    ``q_render_ms``: draw + strip chart + read back; ``q_encode_ms``: that plus
    H.264 encoding to an MP4 (ffmpeg start-up included); ``q_setup_s``: display
    model, chart, GL and MuJoCo contexts. The seed scenario with LQR at 30 fps.
    """
    import tempfile

    from halfcar_mj import render
    from halfcar_mj.render import video
    from halfcar_mj.render.compositor import Compositor
    from halfcar_mj.simulate import simulate

    fps = 30.0
    result = simulate("lqr", "seed", duration=n_frames / fps + 0.01)
    out: dict = {"width": width, "height": height, "n_frames": n_frames}
    with tempfile.TemporaryDirectory() as tmp:
        for quality in ("fast", "high"):
            opts = render.VideoOptions(width=width, height=height, fps=fps, quality=quality,
                                       quiet=True)
            plan = video.plan([result], opts, ["lqr"])
            setup, draw, encode = [], [], []
            for _ in range(repeats):
                t0 = time.perf_counter()
                comp = Compositor(plan.results, plan.labels, opts, plan.span)
                setup.append(time.perf_counter() - t0)
                try:
                    comp.frame(0.0)
                    t0 = time.perf_counter()
                    for t in plan.times:
                        comp.frame(float(t))
                    draw.append((time.perf_counter() - t0) / plan.n_frames * 1e3)

                    def gen(comp=comp, plan=plan):
                        for t in plan.times:
                            yield comp.frame(float(t))

                    t0 = time.perf_counter()
                    render.write_video(gen(), Path(tmp) / f"{quality}.mp4", fps,
                                       quality=quality)
                    encode.append((time.perf_counter() - t0) / plan.n_frames * 1e3)
                finally:
                    comp.close()
            out[f"{quality}_setup_s"] = min(setup)
            out[f"{quality}_render_ms"] = min(draw)
            out[f"{quality}_encode_ms"] = min(encode)
    out["targets"] = {"fast_encode_ms": 10.0}
    return out


def _print(section: dict, indent: str = "   ") -> None:
    for key, value in section.items():
        if isinstance(value, dict):
            print(f"{indent}{key}:")
            _print(value, indent + "   ")
        elif isinstance(value, float):
            print(f"{indent}{key:<36} {value:12.4g}")
        else:
            print(f"{indent}{key:<36} {value}")


def _lookup(results: dict, section: str, key: str):
    value = results.get(section, {})
    for part in key.split(".", 1):
        if not isinstance(value, dict) or part not in value:
            return None
        value = value[part]
    return value


def targets(results: dict) -> list[dict]:
    """Every target of :data:`TARGETS` whose section ran, beside its measured value."""
    ops = {"<=": lambda a, b: a <= b, ">=": lambda a, b: a >= b, "==": lambda a, b: a == b}
    rows = []
    for section, key, op, bound, what in TARGETS:
        value = _lookup(results, section, key)
        if value is None:
            continue
        rows.append({"what": what, "measured": float(value), "target": f"{op} {bound:g}",
                     "met": bool(ops[op](float(value), bound))})
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--only", default=",".join(SECTIONS), help="comma-separated sections")
    ap.add_argument("--out", default="out/bench.json")
    args = ap.parse_args()
    wanted = [s.strip() for s in args.only.split(",") if s.strip()]
    bad = sorted(set(wanted) - set(SECTIONS))
    if bad:
        raise SystemExit(f"bench: unknown section {bad[0]!r}; expected some of {SECTIONS}")
    runners = {"simulate": bench_simulate, "batch": bench_batch, "env": bench_env,
               "import": bench_import, "mpc": bench_mpc, "league": bench_league,
               "sweep": bench_sweep, "fuzzy": bench_fuzzy, "compare": bench_compare,
               "render": bench_render,  # 8 s at 30 fps, encoder start-up amortised
               "elements": bench_elements}
    results: dict = {}
    for section in wanted:
        t0 = time.perf_counter()
        results[section] = runners[section]()
        print(f"== {section} ({time.perf_counter() - t0:.1f} s)")
        _print(results[section])
    results["targets"] = targets(results)
    print("== targets (min over repeats; ratios against a bare mj_step loop in this run)")
    for row in results["targets"]:
        mark = "met" if row["met"] else "NOT MET"
        print(f"   {row['what']:<78} {row['measured']:10.4g}  {row['target']:<9} {mark}")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
