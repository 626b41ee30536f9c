"""Benchmarks of halfcar_mj; see scripts/bench. Speed is compared as ratios in one process."""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np

import halfcar_mj  # noqa: F401  (GL backend before mujoco)

SECTIONS = ("loop", "mpc", "fuzzy", "render", "compare", "sweep", "batch", "env")


def _times(fn, repeats: int) -> list[float]:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return times


def _median_time(fn, repeats: int) -> float:
    return statistics.median(_times(fn, repeats))


#: The scenario each vehicle's loop is timed on.
LOOP_SCENARIOS = {"quarter": "quarter-bump", "pitch": "seed", "roll": "seed-roll",
                  "full": "full-bump"}


def _loop_times(scenario: str, names, repeats: int) -> dict:
    """µs per physics step of a raw mj_step loop and of each controller's closed loop."""
    import mujoco

    from halfcar_mj.controllers import make
    from halfcar_mj.model import Vehicle, build_model
    from halfcar_mj.scenario import load_scenario
    from halfcar_mj.simulate import run

    sc = load_scenario(scenario)
    p = sc.vehicle
    model = build_model(p, sc.road(), sc.model)
    car = Vehicle(model, p)
    n = int(round(sc.duration / model.opt.timestep))
    every = 1 if sc.control_dt is None else int(round(sc.control_dt / model.opt.timestep))

    def raw():
        m, d, step = car.model, car.data, mujoco.mj_step
        for _ in range(n):
            step(m, d)

    ctrls = {name: make(name, p, **sc.controller_options.get(name, {})) for name in names}
    car.reset(sc.s_start)
    raw()  # warm up
    timings = {"raw_mj_step": []}
    timings.update({name: [] for name in ctrls})
    for _ in range(repeats):  # interleave so load changes hit every entry alike
        car.reset(sc.s_start)
        timings["raw_mj_step"].append(_median_time(raw, 1))
        for name, ctrl in ctrls.items():
            timings[name].append(_median_time(
                lambda c=ctrl: run(car, c, sc.speed, sc.duration, np.array(sc.x0), sc.s_start,
                                   every), 1))
    raw_us = min(timings["raw_mj_step"]) / n * 1e6
    out = {"scenario": scenario, "steps": n, "raw_mj_step_us": raw_us}
    for name in ctrls:
        us = min(timings[name]) / n * 1e6
        out[f"{name}_us"] = us
        out[f"{name}_ratio"] = us / raw_us
    return out


def bench_loop(repeats: int = 5) -> dict:
    """µs per physics step, raw mj_step vs the closed loops, per vehicle (min over repeats).

    The closed-loop time includes ``run``'s set-up (stability check, road plan)
    and the result; the pitch car adds the H-infinity loop (its controller's
    states stepped in Python) and MPC at 100 Hz on the seed scenario.
    """
    out = {}
    for vehicle, scenario in LOOP_SCENARIOS.items():
        out[vehicle] = _loop_times(scenario, ("passive", "lqr", "skyhook", "fuzzy"), repeats)
    out["pitch_bank"] = _loop_times("seed", ("hinf", "groundhook"), max(1, repeats // 2))
    out["targets"] = {"lqr_ratio": 2.0, "fuzzy_ratio": 6.0, "full_lqr_ratio": 2.0}
    return out


def bench_mpc() -> dict:
    """OSQP solve time per control step of the pitch car's MPC (0.5 s horizon, 100 Hz)."""
    from halfcar_mj.controllers import make
    from halfcar_mj.simulate import simulate

    out = {}
    for precheck in (False, True):
        mpc = make("mpc", control_dt=0.01, precheck=precheck)
        simulate(mpc, "seed", control_dt=0.01)
        st = mpc.settings()
        keys = ("solves", "solve_us_median", "solve_us_max", "step_cpu_us_median",
                "qp_step_cpu_us_median", "iterations_median", "unconstrained_steps",
                "qp_variables", "qp_constraints")
        out[f"precheck_{precheck}"] = {k: st[k] for k in keys}
    out["target_solve_us"] = 200.0
    return out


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


def _min_time(fn, repeats: int) -> float:
    return min(_times(fn, repeats))


def bench_batch(n_cars: int = 256, duration: float = 2.0, repeats: int = 5) -> dict:
    """simulate_many: per-car-step cost of closed-loop LQR vs a bare mj_step loop (min of repeats).

    ``loop_*`` times the batch's time loop alone on prepared cars (not the
    Batch set-up nor the SimResults); the bare loop makes as many mj_step calls;
    ``end_to_end_*`` times simulate_many itself (prepare: controller design,
    model compile, road plan; loop; SimResults).
    """
    import mujoco

    from halfcar_mj.batch import _build, _resolve, _run_chunk, simulate_many
    from halfcar_mj.model import HalfCar, build_model
    from halfcar_mj.scenario import load_scenario

    sc = load_scenario("seed")
    model = build_model(sc.vehicle, sc.road(), sc.model)
    car = HalfCar(model, sc.vehicle)
    n = int(round(duration / model.opt.timestep))

    def raw():
        m, d, step = car.model, car.data, mujoco.mj_step
        for _ in range(n):
            step(m, d)

    runs = [dict(controller="lqr", duration=duration, speed=4.0 + 2.0 * i / n_cars)
            for i in range(n_cars)]
    cache, designs, used = {}, {}, set()
    resolved = [_resolve(i, r, cache) for i, r in enumerate(runs)]
    plans = [_build(i, a, every, designs, used) for i, (a, _, every) in enumerate(resolved)]
    _run_chunk(plans[:4], 1)  # warm up
    raw()
    car.reset(sc.s_start)
    def loop(threads):
        timing: dict = {}
        _run_chunk(plans, threads, timing)
        return timing["loop"]

    def raw_all():  # as many mj_step calls as the batch makes: same exposure to load
        for _ in range(n_cars):
            raw()

    raws, ones, twos = [], [], []
    for _ in range(repeats):  # interleaved, so load changes hit every entry alike
        t0 = time.perf_counter()
        raw_all()
        raws.append((time.perf_counter() - t0) / (n * n_cars))
        ones.append(loop(1) / (n * n_cars))
        twos.append(loop(2) / (n * n_cars))
    raw_s, one, two = min(raws), min(ones), min(twos)
    e2e = _min_time(lambda: simulate_many(runs, threads=1), 2) / (n * n_cars)
    return {
        "cars": n_cars, "steps": n,
        "raw_mj_step_us": raw_s * 1e6,
        "loop_1thread_us_per_car_step": one * 1e6,
        "loop_1thread_ratio": one / raw_s,
        "loop_2thread_us_per_car_step": two * 1e6,
        "loop_2thread_speedup": one / two,
        "end_to_end_1thread_us_per_car_step": e2e * 1e6,
        "end_to_end_1thread_ratio": e2e / raw_s,
        "targets": {"loop_1thread_ratio": 1.1, "loop_2thread_speedup": 1.7},
    }


def bench_env(n_envs: int = 256, n_steps: int = 100, repeats: int = 3) -> dict:
    """Vector env steps/s (10 ms control period) vs the batch's open-loop rate, min of repeats."""
    import mujoco.batch

    from halfcar_mj.envs import ActiveSuspensionVectorEnv

    venv = ActiveSuspensionVectorEnv(n_envs, control_dt=0.01, episode_length=5.0)
    venv.reset(seed=0)
    acts = np.random.default_rng(0).uniform(-1000, 1000, (n_steps, n_envs, 2))

    def env_loop():
        for k in range(n_steps):
            venv.step(acts[k])

    frame_skip = venv.config.frame_skip
    batch = mujoco.batch.Batch(venv._fleet.model, n_envs, 1)

    def open_loop():
        for _ in range(n_steps):
            batch.step(nstep=frame_skip)

    open_loop()
    env_loop()  # warm up
    env_s = _min_time(env_loop, repeats)  # 3 x 100 steps < one 500-step episode: no resets
    open_s = _min_time(open_loop, repeats)
    reset_s = _min_time(lambda: venv.reset(seed=1), 2) / n_envs
    per_step = env_s / (n_envs * n_steps)
    amortised = per_step + reset_s / venv.config.episode_steps
    return {
        "envs": n_envs, "env_steps": n_steps, "frame_skip": frame_skip,
        "env_steps_per_s": 1.0 / per_step,
        "open_loop_steps_per_s": n_envs * n_steps / open_s,
        "ratio": open_s / env_s,
        "reset_ms_per_env": reset_s * 1e3,
        "ratio_with_autoreset_every_5s": open_s / (n_envs * n_steps) / amortised,
        "targets": {"ratio": 0.8},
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


def bench_sweep(n_runs: int = 200, duration: float = 10.0, workers=(1, 2),
          controllers=("passive", "lqr"), out=None) -> dict:
    """Throughput of :func:`halfcar_mj.sweep.run_sweep` on local clusters of 1 and 2 workers.

    Runs ``n_runs`` Monte-Carlo runs (ISO 8608 class C roads at 20 m/s, body
    mass +-20 %, spring and tire stiffness +-15 %, over ``controllers``) of
    ``duration`` s on each cluster size, timed from the first submission to the
    last stored row (the cluster's start-up is timed apart).

    Worker processes are spawned, so a script calling this must do so under
    ``if __name__ == "__main__":``.

    Parameters
    ----------
    n_runs : int
        Number of runs per cluster size (split evenly over ``controllers``).
    duration : float
        Simulated time of each run in s.
    workers : tuple of int
        The cluster sizes (worker counts) to time.
    controllers : tuple of str
        Names of the controllers to run.
    out : str, os.PathLike or None
        Folder for the temporary results files; None means the system's temp folder.

    Returns
    -------
    dict
        ``n_runs``, ``duration``, ``runs_per_s`` and ``startup_s`` per worker
        count, ``speedup`` (runs/s at the largest over the smallest worker
        count), ``projected_1e4_runs_s`` (10^4 runs of 10 s simulated time at the
        largest worker count, start-up included), ``busy`` (fraction of the
        workers' time spent in runs), ``cpu_per_run_s`` and
        ``projected_1e4_runs_cpu_s`` (the projection from CPU time: what an
        otherwise idle machine gives), ``load_average`` (of the machine after
        the bench; other processes competing for the cores lower the rates).
    """
    import math
    import os
    import tempfile

    from halfcar_mj.errors import HalfcarError
    from halfcar_mj.sweep import parse_sweep, read_runs, run_sweep
    from halfcar_mj.sweep.cluster import check_workers, local_cluster

    per_ctrl = max(1, math.ceil(n_runs / len(controllers)))
    data = {
        "name": "bench", "scenario": "seed", "controllers": list(controllers),
        "duration": float(duration),
        "grid": {"speed": [20.0], "road_class": ["C"]},
        "monte_carlo": {"samples": per_ctrl, "seed": 1,
                        "body_mass": {"relative": 0.2},
                        "spring_stiffness": {"relative": 0.15},
                        "tire_stiffness": {"relative": 0.15}},
    }
    sw = parse_sweep(data, source="<bench>")
    result: dict = {"n_runs": sw.n_runs, "duration": float(duration),
                              "runs_per_s": {}, "startup_s": {}, "seconds": {},
                              "busy": {}, "cpu_per_run_s": {}}
    with tempfile.TemporaryDirectory(dir=out) as tmp:
        for w in workers:
            t0 = time.perf_counter()
            cluster, client = local_cluster(w)
            try:
                check_workers(client)
                result["startup_s"][w] = time.perf_counter() - t0
                stats = run_sweep(sw, Path(tmp) / f"bench-{w}.sqlite", client=client)
            finally:
                client.close()
                cluster.close()
            if stats["failed"] or stats["lost"]:
                raise HalfcarError(f"bench: {stats['failed']} runs failed, {stats['lost']} "
                                   f"batches lost on {w} workers")
            rows = read_runs(Path(tmp) / f"bench-{w}.sqlite")
            result["seconds"][w] = stats["seconds"]
            result["runs_per_s"][w] = len(rows) / stats["seconds"]
            # Fraction of the workers' time spent inside runs (the rest: scheduling,
            # transfers, storing) and the CPU time of one run (independent of load).
            result["busy"][w] = sum(r["seconds"] for r in rows) / (w * stats["seconds"])
            result["cpu_per_run_s"][w] = sum(r["cpu_seconds"] for r in rows) / len(rows)
    lo, hi = min(workers), max(workers)
    result["speedup"] = result["runs_per_s"][hi] / result["runs_per_s"][lo]
    scale = 1e4 * (10.0 / duration)
    result["projected_1e4_runs_s"] = scale / result["runs_per_s"][hi] + result["startup_s"][hi]
    # The same on an otherwise idle machine: CPU time per run spread over the workers.
    result["projected_1e4_runs_cpu_s"] = (scale * result["cpu_per_run_s"][hi] / hi
                                          + result["startup_s"][hi])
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--only", default=",".join(SECTIONS), help="comma-separated sections")
    ap.add_argument("--out", default="out/bench.json")
    args = ap.parse_args()
    wanted = [s.strip() for s in args.only.split(",") if s.strip()]
    bad = sorted(set(wanted) - set(SECTIONS))
    if bad:
        raise SystemExit(f"bench: unknown section {bad[0]!r}; expected some of {SECTIONS}")
    results: dict = {}
    for section in wanted:
        t0 = time.perf_counter()
        if section == "loop":
            results[section] = bench_loop()
        elif section == "mpc":
            results[section] = bench_mpc()
        elif section == "fuzzy":
            results[section] = bench_fuzzy()
        elif section == "render":
            results[section] = bench_render()  # 8 s at 30 fps: encoder start-up amortised
        elif section == "compare":
            results[section] = bench_compare()
        elif section == "batch":
            results[section] = bench_batch()
        elif section == "env":
            results[section] = bench_env()
        elif section == "sweep":
            results[section] = bench_sweep()
        print(f"== {section} ({time.perf_counter() - t0:.1f} s)")
        _print(results[section])
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
