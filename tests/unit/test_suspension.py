"""Nonlinear suspension elements: curves, stops, and how the engine applies them."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from halfcar_mj import road as roads
from halfcar_mj.batch import simulate_many
from halfcar_mj.errors import ParameterError
from halfcar_mj.model import ModelOptions
from halfcar_mj.params import VEHICLES, default_params
from halfcar_mj.simulate import simulate
from halfcar_mj.suspension import Curve, Stop, Suspension, element_force, per_corner
from halfcar_mj.vehicles import layout

DAMPER = Curve(rebound=((0.1, 300.0), (0.5, 900.0)), bump=((0.1, 150.0), (0.5, 400.0)))
SPRING = Curve(rebound=((0.02, 500.0), (0.05, 1600.0)))
FULL = Suspension(damper=DAMPER, spring=SPRING, bump_stop=Stop(0.01, 8e4, 500.0),
                  rebound_stop=Stop(0.015, 8e4, 500.0))


def test_curve_is_piecewise_linear_through_zero_with_its_end_slopes():
    np.testing.assert_allclose(DAMPER([0.0, 0.05, 0.1, 0.3, 0.9]),
                               [0.0, 150.0, 300.0, 600.0, 1500.0])
    np.testing.assert_allclose(DAMPER([-0.05, -0.1, -0.9]), [-75.0, -150.0, -650.0])
    np.testing.assert_allclose(SPRING(-0.05), -SPRING(0.05))  # no bump branch: mirrored


@pytest.mark.parametrize("kw, needle", [
    ({"rebound": ()}, "at least one"),
    ({"rebound": ((0.0, 1.0),)}, "x must be > 0 and increasing"),
    ({"rebound": ((0.2, 1.0), (0.1, 2.0))}, "x must be > 0 and increasing"),
    ({"rebound": ((0.1, 5.0), (0.2, 4.0))}, "not decreasing"),
    ({"rebound": ((0.1, float("nan")),)}, "finite"),
    ({"rebound": "stiff"}, r"\(x, force\) pairs"),
])
def test_bad_curves_are_refused_in_one_line(kw, needle):
    with pytest.raises(ParameterError, match=needle) as exc:
        Curve(**kw)
    assert "\n" not in str(exc.value)


def test_element_force_signs_and_stops_only_push():
    k, c = 20000.0, 1500.0
    assert element_force(FULL, 0.0, 0.0, k, c) == 0.0  # the static equilibrium stands
    only_damper = Suspension(damper=DAMPER)
    assert element_force(only_damper, 0.0, 0.3, k, c) == pytest.approx(600.0 - c * 0.3)
    rebound = Suspension(rebound_stop=Stop(0.01, 1e5, 1e3))
    assert element_force(rebound, 0.02, 0.0, k, c) == pytest.approx(1000.0)
    assert element_force(rebound, 0.011, -5.0, k, c) == 0.0  # separating fast: no pull
    bump = Suspension(bump_stop=Stop(0.01, 1e5, 1e3))
    assert element_force(bump, -0.02, 0.0, k, c) == pytest.approx(-1000.0)
    assert element_force(bump, -0.005, -1.0, k, c) == 0.0  # inside the clearance


def test_per_corner_refusals_and_linear_is_none():
    assert per_corner(Suspension(), 2) is None
    assert per_corner(FULL, 2) == (FULL, FULL)
    with pytest.raises(ParameterError, match="one Suspension or 4"):
        per_corner((FULL, FULL), 4)
    with pytest.raises(ParameterError, match="RK4"):
        ModelOptions(integrator="RK4", suspension=FULL)


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_elements_keep_the_static_equilibrium(vehicle):
    p = default_params(vehicle)
    opts = ModelOptions(suspension=FULL)
    res = simulate("passive", "quarter-bump", params=p, model_options=opts, duration=0.5,
                   road=roads.flat(length=200.0), x0=np.zeros(layout(p).n_states))
    assert np.abs(res.x).max() < 1e-12


def test_elements_change_the_run_and_the_stops_hold():
    lin = simulate("passive", "quarter-bump")
    stop = Suspension(bump_stop=Stop(0.01, 4e5), rebound_stop=Stop(0.01, 4e5))
    nl = simulate("passive", "quarter-bump", model_options=ModelOptions(suspension=stop))
    assert np.abs(lin.travel).max() > 0.03
    assert np.abs(nl.travel).max() < 0.75 * np.abs(lin.travel).max()


def test_linear_engine_refuses_and_auto_steps_mujoco():
    opts = ModelOptions(suspension=FULL)
    with pytest.raises(ParameterError, match="nonlinear suspension elements"):
        simulate("lqr", "quarter-bump", model_options=opts, engine="linear")
    assert simulate("lqr", "quarter-bump", model_options=opts, engine="auto",
                    duration=0.5).engine == "mujoco"


def test_simulate_many_runs_element_cars_one_by_one_and_equals_simulate():
    opts = ModelOptions(suspension=FULL)
    runs = [dict(controller=c, scenario="quarter-bump", duration=1.0, model_options=opts)
            for c in ("passive", "lqr", "skyhook")]
    for r, res in zip(runs, simulate_many(runs, threads=2)):
        one = simulate(**r)
        np.testing.assert_array_equal(res.qpos, one.qpos)
        np.testing.assert_array_equal(res.u, one.u)


SCENARIO = """
name = "quarter-stops"
speed = 10.0
duration = 2.0
[vehicle]
type = "quarter"
[road]
kind = "bump"
amplitude = 0.08
length = 60.0
[model.suspension]
damper = { rebound = [[0.1, 300.0], [0.5, 900.0]], bump = [[0.1, 150.0], [0.5, 400.0]] }
bump_stop = { clearance = 0.01, stiffness = 4e5, damping = 500.0 }
rebound_stop = { clearance = 0.01, stiffness = 4e5 }
"""


def test_a_scenario_file_sets_the_elements(tmp_path):
    from halfcar_mj.scenario import load_scenario

    path = tmp_path / "stops.toml"
    path.write_text(SCENARIO)
    sc = load_scenario(path)
    s = sc.model.suspension
    assert isinstance(s, Suspension) and s.bump_stop == Stop(0.01, 4e5, 500.0)
    assert s.rebound_stop == Stop(0.01, 4e5) and s.damper == DAMPER and s.spring is None
    res = simulate("passive", path)
    lin = simulate("passive", path, model_options=ModelOptions())
    assert np.abs(res.travel).max() < np.abs(lin.travel).max()
    sc.to_dict()  # the report writes it


@pytest.mark.parametrize("edit, needle", [
    ("clearance = 0.01, stiffness = 4e5, damping", "rebound_stop needs"),
    ("bump_stop = {", "bump_stop = { k = 1.0, "),
    ("[[0.1, 300.0], [0.5, 900.0]]", "[[0.5, 300.0], [0.1, 900.0]]"),
])
def test_bad_suspension_tables_are_refused_in_one_line(tmp_path, edit, needle):
    from halfcar_mj.errors import ScenarioError
    from halfcar_mj.scenario import load_scenario

    text = SCENARIO
    if edit.startswith("clearance"):  # drop the rebound stop's stiffness
        text = text.replace("rebound_stop = { clearance = 0.01, stiffness = 4e5 }",
                            "rebound_stop = { clearance = 0.01 }")
        pattern = "rebound_stop needs stiffness"
    elif edit.startswith("bump_stop"):
        text = text.replace(edit, needle)
        pattern = "unknown .*'k'"
    else:
        text = text.replace(edit, needle)
        pattern = "damper.rebound: x must be > 0 and increasing"
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ScenarioError, match=pattern) as exc:
        load_scenario(path)
    assert "\n" not in str(exc.value)


def test_scenario_with_elements_round_trips_through_to_dict(tmp_path):
    import dataclasses
    import json

    from halfcar_mj.scenario import load_scenario, parse_scenario

    path = tmp_path / "stops.toml"
    path.write_text(SCENARIO)
    sc = load_scenario(path)
    per = dataclasses.replace(sc, model=dataclasses.replace(sc.model, suspension=(FULL,)))
    for s in (sc, per):
        data = json.loads(json.dumps(s.to_dict()))  # as a sweep worker receives it
        data = {k: v for k, v in data.items() if v is not None and k != "source"}
        assert parse_scenario(data, "round trip").model.suspension == s.model.suspension


# ------------------------------------------------------------- the compiled loop
def _packed(s: Suspension, k: float, c: float):
    """One corner's ElementArrays without a car (the force function reads no data)."""
    from halfcar_mj.suspension import ElementArrays, tables

    stops, n_knots, knots = tables([s])
    z, none = np.zeros(1), np.zeros((1, 2), dtype=np.int64)
    return ElementArrays(np.zeros(1, dtype=np.int64), z, np.array([k]), np.array([c]), stops,
                         n_knots, knots, none, np.zeros(0, dtype=np.int64), z, z, z, z)


_branch_pts = st.lists(st.tuples(st.floats(1e-3, 1.0), st.floats(0.0, 5e3)), min_size=1,
                       max_size=4)


def _curve(pts) -> Curve | None:
    """A valid branch from drawn points (x sorted and distinct, F sorted), or None."""
    xs = sorted({round(x, 6) for x, _ in pts})
    fs = sorted(f for _, f in pts)[: len(xs)]
    return Curve(rebound=tuple(zip(xs, fs))) if xs and xs[0] > 0 else None


@settings(max_examples=60, deadline=None)
@given(rebound=_branch_pts, bump=_branch_pts, spring=_branch_pts,
       clearance=st.floats(1e-3, 0.05), stiff=st.floats(1e3, 1e6), damp=st.floats(0.0, 2e3),
       points=st.lists(st.tuples(st.floats(-0.2, 0.2), st.floats(-2.0, 2.0)), min_size=1,
                       max_size=20))
def test_compiled_element_force_equals_element_force(rebound, bump, spring, clearance, stiff,
                                                     damp, points):
    """Every branch (both curves inside and beyond their knots, both stops engaged or not)
    and the knots themselves: the compiled force is the Python one, bit for bit."""
    from halfcar_mj.engine import compiled

    damper = _curve(rebound)
    b = _curve(bump)
    if damper is not None and b is not None:
        damper = Curve(rebound=damper.rebound, bump=b.rebound)
    s = Suspension(damper=damper, spring=_curve(spring),
                   bump_stop=Stop(clearance, stiff, damp),
                   rebound_stop=Stop(1.5 * clearance, 2.0 * stiff, 0.5 * damp))
    k, c = 2e4, 1.5e3
    el = _packed(s, k, c)
    knots = [(x, 0.3) for x in (s.spring.table()[0] if s.spring else ())]
    knots += [(0.01, v) for v in (s.damper.table()[0] if s.damper else ())]
    edges = [(clearance, 0.5), (-clearance, -0.5), (1.5 * clearance, 0.0), (0.0, 0.0)]
    for delta, v in [*points, *knots, *edges]:
        want = float(element_force(s, delta, v, k, c))
        assert compiled.element_force(el, 0, delta, v) == want, (delta, v)


class _PythonZero:
    """u = 0 from Python: the run takes the Python loop (add_element_forces), not the compiled."""

    name = "python-zero"

    def __init__(self, n: int) -> None:
        self.n = n

    def __call__(self, obs):
        return np.zeros(self.n)

    def reset(self) -> None:
        pass


ACTIVE = Suspension(  # scaled so that a 6 cm bump drives every branch of every element
    damper=Curve(rebound=((0.05, 150.0), (0.3, 500.0)), bump=((0.05, 80.0), (0.3, 250.0))),
    spring=Curve(rebound=((0.004, 120.0), (0.02, 900.0)), bump=((0.006, 100.0),)),
    bump_stop=Stop(0.008, 6e4, 300.0), rebound_stop=Stop(0.006, 6e4, 300.0))


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_compiled_loop_equals_the_python_loop_with_every_element_active(vehicle, monkeypatch):
    """The compiled loop (mj_step1, the packed forces, mj_step2) against the Python loop
    (Vehicle.add_element_forces between mujoco.mj_step1 and mj_step2), same car and road."""
    from halfcar_mj.model import Vehicle

    p = default_params(vehicle)
    lay = layout(p)
    kw = dict(params=p, model_options=ModelOptions(suspension=ACTIVE), duration=1.5,
              road=roads.speed_bump(amplitude=0.06, bump_length=2.5, start=10.0, length=60.0))
    fast = simulate("passive", "quarter-bump", **kw)
    seen = []
    add = Vehicle.add_element_forces

    def recording(car, qfrc):
        ids = car.susp_tendon
        seen.append((car.data.ten_length[ids] - car.susp_eq, car.data.ten_velocity[ids].copy()))
        return add(car, qfrc)

    monkeypatch.setattr(Vehicle, "add_element_forces", recording)
    slow = simulate(_PythonZero(lay.n_corners), "quarter-bump", **kw)
    assert len(seen) == slow.qpos.shape[0]  # the Python loop ran, once per step
    delta, v = (np.array(a) for a in zip(*seen))
    # every branch acted at every corner: both curves past their knees, both stops
    assert (v.max(axis=0) > 0.05).all() and (v.min(axis=0) < -0.05).all()
    assert (delta.max(axis=0) > 0.006).all() and (delta.min(axis=0) < -0.008).all()
    scale = np.abs(slow.qpos).max(axis=0) + 1e-300
    assert np.abs(fast.qpos - slow.qpos).max(axis=0).max() <= 1e-12 * scale.max()
    np.testing.assert_allclose(fast.qvel, slow.qvel, rtol=0,
                               atol=1e-12 * np.abs(slow.qvel).max())
    lin = simulate("passive", "quarter-bump", **{**kw, "model_options": ModelOptions()})
    assert np.abs(lin.qpos - fast.qpos).max() > 1e-4  # the elements changed the run


class _Wrapped:
    """A built controller called from Python: the run takes the Python loop."""

    name = "wrapped"

    def __init__(self, inner) -> None:
        self.inner = inner

    def prepare(self, ctx) -> None:
        if hasattr(self.inner, "prepare"):
            self.inner.prepare(ctx)

    def reset(self) -> None:
        self.inner.reset()

    def __call__(self, obs):
        return self.inner(obs)


@pytest.mark.parametrize("name", ["lqr", "fuzzy", "hinf", "preview"])
def test_every_compiled_law_applies_the_elements_as_the_python_loop(name):
    """steps_linear, steps_fuzzy and steps_statespace (H-infinity, preview) with elements
    against the same controller called from the Python loop (add_element_forces)."""
    from halfcar_mj.controllers import make

    p = default_params("pitch")
    kw = dict(params=p, model_options=ModelOptions(suspension=ACTIVE), duration=3.0)
    fast = simulate(make(name, p), "seed", **kw)
    slow = simulate(_Wrapped(make(name, p)), "seed", **kw)
    peak = np.abs(slow.qpos).max()
    assert np.abs(fast.qpos - slow.qpos).max() <= 1e-12 * peak
    assert np.abs(fast.u - slow.u).max() <= 1e-12 * np.abs(slow.u).max()
    lin = simulate(make(name, p), "seed", **{**kw, "model_options": ModelOptions()})
    assert np.abs(lin.qpos - fast.qpos).max() > 0.1 * peak  # the elements acted
