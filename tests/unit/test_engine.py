"""The engine: one kernel for every path, caches with honest keys, the compiled loop."""

from __future__ import annotations

import ast
import dataclasses
from pathlib import Path

import mujoco
import numpy as np
import pytest

from halfcar_mj import road as roads
from halfcar_mj.batch import simulate_many
from halfcar_mj.engine import cache, kernel
from halfcar_mj.engine.plan import STATE_SPEC
from halfcar_mj.model import ModelOptions, Vehicle, build_model
from halfcar_mj.params import QuarterCarParams, VehicleParams
from halfcar_mj.simulate import Drive, run, simulate

PACKAGE = Path(__file__).resolve().parents[2] / "halfcar_mj"


def _fields(result) -> dict:
    return {f.name: getattr(result, f.name) for f in dataclasses.fields(result)
            if isinstance(getattr(result, f.name), np.ndarray)}


def _assert_identical(a, b) -> None:
    fa, fb = _fields(a), _fields(b)
    assert fa.keys() == fb.keys()
    for name in fa:
        assert np.array_equal(fa[name], fb[name]), name


@pytest.mark.parametrize("controller", ["lqr", "fuzzy", "passive", "skyhook"])
def test_cached_physics_model_equals_full_compile(controller):
    """A run on the cached physics model (road written in) is the run on build_model's."""
    cache.clear()
    bump = roads.speed_bump(amplitude=0.05, start=20.0, length=80.0)
    other = roads.speed_bump(amplitude=0.02, start=25.0, length=80.0)
    simulate(controller, "seed", duration=0.6, road=other)  # fills the cache, other road
    cached = simulate(controller, "seed", duration=0.6, road=bump, speed=20.0)
    assert cache.stats()["models"][1] >= 1  # a hit: the road was written, not compiled
    p = VehicleParams()
    car = Vehicle(build_model(p, bump, ModelOptions()), p)
    from halfcar_mj.controllers import make
    from halfcar_mj.scenario import load_scenario

    fresh = run(car, make(controller, p), Drive(20.0, 0.6, np.array(load_scenario("seed").x0), 5.0),
                scenario="seed", model_options=ModelOptions(), road_profile=bump)
    _assert_identical(cached, fresh)


def test_written_heightfield_equals_compiled():
    """write_heightfield stores what the compiler stores (float32 data, size, position)."""
    from halfcar_mj.model import heightfield, physics_spec, write_heightfield
    from halfcar_mj.vehicles import layout

    p = VehicleParams()
    a = roads.iso8608("C", seed=1, length=100.0)
    b = roads.iso8608("D", seed=2, length=100.0)
    m = physics_spec(p, a).compile()
    write_heightfield(m, heightfield(layout(p), b))
    ref = physics_spec(p, b).compile()
    assert np.array_equal(m.hfield_data, ref.hfield_data)
    assert np.array_equal(m.hfield_size, ref.hfield_size)
    assert np.array_equal(m.geom_pos, ref.geom_pos)


def test_model_cache_key_has_every_input():
    """A changed parameter or option compiles a new model; the same ones reuse it."""
    cache.clear()
    p = VehicleParams()
    road = roads.flat(length=60.0)
    m1 = cache.physics_model(p, road, ModelOptions())
    assert cache.physics_model(p, road, ModelOptions()) is m1
    stiffer = dataclasses.replace(p, front_spring_stiffness=p.front_spring_stiffness * 1.1)
    m2 = cache.physics_model(stiffer, road, ModelOptions())
    assert m2 is not m1
    assert m2.tendon_stiffness[m2.tendon("front_suspension").id] == pytest.approx(
        1.1 * m1.tendon_stiffness[m1.tendon("front_suspension").id])
    m3 = cache.physics_model(p, road, ModelOptions(timestep=0.0005))
    assert m3 is not m1 and m3.opt.timestep == 0.0005
    longer = cache.physics_model(p, roads.flat(length=90.0), ModelOptions())
    assert longer is not m1  # another heightfield shape


def test_design_cache_changes_with_one_field():
    """A changed design parameter or option gives a new design; a run gets its own copy."""
    cache.clear()
    a = simulate("lqr", "seed", duration=0.05)
    b = simulate("lqr", "seed", duration=0.05)
    assert a.controller_settings == b.controller_settings
    p = VehicleParams()
    heavier = dataclasses.replace(p, sprung_mass=p.sprung_mass * 1.3)
    c = simulate("lqr", "seed", duration=0.05, design_params=heavier)
    assert not np.array_equal(a.u_cmd, c.u_cmd)
    entries, hits, misses = cache.stats()["designs"]
    assert entries == 2 and hits == 1 and misses == 2
    from halfcar_mj.engine.plan import make_controller, resolve_args

    args = resolve_args("lqr", "seed")
    k1, k2 = make_controller(args), make_controller(args)
    assert k1 is not k2 and np.array_equal(k1.obs_gain, k2.obs_gain)
    k1.obs_gain = np.zeros_like(k1.obs_gain)  # one run's copy changed ...
    assert np.any(make_controller(args).obs_gain)  # ... the cached design is untouched


def test_hinf_design_cached_per_parameters():
    """H-infinity by name: the second run reuses the design; another car designs anew."""
    cache.clear()
    q = QuarterCarParams()
    r1 = simulate("hinf", "quarter-bump", duration=0.1)
    r2 = simulate("hinf", "quarter-bump", duration=0.1)
    _assert_identical(r1, r2)
    soft = dataclasses.replace(q, spring_stiffness=q.spring_stiffness * 0.8)
    simulate("hinf", "quarter-bump", duration=0.1, params=soft)
    entries, hits, _ = cache.stats()["designs"]
    assert entries == 2 and hits == 1


def test_scenario_cache_rereads_an_edited_file(tmp_path):
    """A scenario file is keyed by its content's stamp: an edit is read again."""
    import os

    src = tmp_path / "s.toml"
    src.write_text('name = "a"\nspeed = 5.0\nduration = 1.0\n[road]\nkind = "flat"\n'
                   'length = 60.0\n')
    first = cache.scenario(str(src))
    assert first.speed == 5.0
    src.write_text('name = "a"\nspeed = 7.0\nduration = 1.0\n[road]\nkind = "flat"\n'
                   'length = 60.0\n')
    st = src.stat()
    os.utime(src, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))
    assert cache.scenario(str(src)).speed == 7.0


@pytest.mark.parametrize("controller", ["lqr", "fuzzy", "groundhook"])
def test_compiled_loop_records_what_mj_getstate_records(controller):
    """The compiled loop's rows are mj_getState(STATE_SPEC) rows, its steps mj_step's."""
    res = simulate(controller, "seed", duration=0.3)
    p = VehicleParams()
    # Replay in Python with the recorded commands: the same rows and sensors.
    from halfcar_mj.engine.plan import resolve_args

    a = resolve_args(controller, "seed", duration=0.3)
    car = Vehicle(build_model(p, a.road, a.opts), p)
    car.start(a.scenario.s_start, res.road[0], res.road_velocity[0], a.x0)
    m, d = car.model, car.data
    row = np.empty(mujoco.mj_stateSize(m, STATE_SPEC))
    qpos = np.empty_like(res.qpos)
    for k in range(len(res.t)):
        d.mocap_pos[car.road_mocap, 2] = res.road[k]
        d.mocap_pos[car.road_mocap, 0] = res.s_cg[k] + car.axle_x
        d.mocap_pos[car.carrier_mocap, 0] = res.s_cg[k]
        mujoco.mj_getState(m, d, row, STATE_SPEC)
        qpos[k] = row[car.qpos_adr]
        d.ctrl[:] = res.u_cmd[k]
        mujoco.mj_step(m, d)
    assert np.array_equal(qpos, res.qpos)


def test_batch_bit_identical_to_single_for_compiled_controllers():
    """simulate_many (Batch + compiled sums) equals simulate (compiled loop) bit for bit."""
    runs = [dict(controller=c, scenario="seed", duration=0.4, control_dt=dt)
            for c in ("lqr", "fuzzy", "passive") for dt in (None, 0.002)]
    for r, res in zip(runs, simulate_many(runs, threads=1)):
        _assert_identical(res, simulate(**r))


def test_no_private_imports_across_modules():
    """No module imports another module's _private names (except from _-prefixed modules)."""
    offenders = []
    for path in PACKAGE.rglob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module:
                if node.module.split(".")[-1].startswith("_"):
                    continue
                folder = PACKAGE.parent.joinpath(*node.module.split("."))
                for alias in node.names:
                    helper_module = (folder / f"{alias.name}.py").is_file()
                    dunder = alias.name.startswith("__")
                    if alias.name.startswith("_") and not (helper_module or dunder):
                        offenders.append(f"{path.name}: from {node.module} import {alias.name}")
    assert offenders == []


def test_one_place_steps_time():
    """mj_step and Batch.step are called in the engine's kernel only (and render's replay)."""
    callers = set()
    for path in PACKAGE.rglob("*.py"):
        text = path.read_text()
        if "mj_step(" in text.replace("mj_step(m, d, nstep", "") or "batch.step(" in text:
            callers.add(str(path.relative_to(PACKAGE)))
    assert callers == {"engine/kernel.py", "engine/compiled.py"}, callers


def test_offsets_match_mujoco_state_layout():
    """The engine's state-field table follows MuJoCo's state order (mj_stateSize)."""
    m = build_model()
    offs = kernel.offsets(m, kernel.INTEGRATION)
    total = mujoco.mj_stateSize(m, kernel.INTEGRATION)
    assert max(offs.values()) <= total
    d = mujoco.MjData(m)
    d.qpos[:] = np.arange(m.nq) + 1.0
    d.ctrl[:] = [7.0, 8.0]
    state = np.empty(total)
    mujoco.mj_getState(m, d, state, kernel.INTEGRATION)
    assert np.array_equal(state[offs["qpos"]: offs["qpos"] + m.nq], d.qpos)
    assert np.array_equal(state[offs["ctrl"]: offs["ctrl"] + m.nu], d.ctrl)
    sel = kernel.row_columns(m)
    row = np.empty(mujoco.mj_stateSize(m, STATE_SPEC))
    mujoco.mj_getState(m, d, row, STATE_SPEC)
    assert np.array_equal(state[sel], row)


@pytest.mark.parametrize(("controller", "scenario"), [("hinf", "seed"), ("preview", "seed"),
                                                      ("hinf", "quarter-bump")])
def test_compiled_statespace_law_equals_the_controllers_call(controller, scenario):
    """H-infinity and preview in the compiled loop give what their __call__ gives.

    The compiled law multiplies the products out in another order (Dk Cm on the
    row instead of Dk (Cm x)), so the runs agree to rounding, accumulated over
    the run by the controller's own state: measured 1.2e-11 on the seed run.
    """
    from halfcar_mj.controllers import make
    from halfcar_mj.engine.plan import resolve_args

    a = resolve_args(controller, scenario, duration=1.0)
    ctrl = make(controller, a.plant, **a.options)

    class Called(type(ctrl)):  # overrides __call__: the kernel calls it from Python
        def __call__(self, obs):
            return super().__call__(obs)

    called = Called.__new__(Called)
    called.__dict__.update(ctrl.__dict__)
    fast = simulate(controller, scenario, duration=1.0)
    slow = simulate(called, scenario, duration=1.0)
    for name in ("x", "u_cmd", "u", "z_c_acc"):
        ref = getattr(slow, name)
        err = np.abs(getattr(fast, name) - ref).max() / np.abs(ref).max()
        assert err <= 1e-10, (name, err)


def test_batch_bit_identical_for_statespace_laws():
    runs = [dict(controller=c, scenario=s, duration=0.5, control_dt=dt)
            for c, s in (("hinf", "seed"), ("preview", "seed"), ("hinf", "quarter-bump"))
            for dt in (None, 0.002)]
    for r, res in zip(runs, simulate_many(runs, threads=1)):
        _assert_identical(res, simulate(**r))
