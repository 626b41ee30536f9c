"""engine = "mujoco" | "linear" | "auto": refusals, proofs, fallback and re-checks."""

from __future__ import annotations

import pytest

from halfcar_mj.batch import simulate_many
from halfcar_mj.engine import cache, proof
from halfcar_mj.engine.plan import control_every, make_controller, resolve_args
from halfcar_mj.errors import ParameterError
from halfcar_mj.model import ModelOptions
from halfcar_mj.simulate import simulate

JOINT = ModelOptions(geometry="joint")


@pytest.fixture(autouse=True)
def _fresh_caches():
    cache.clear()
    yield
    cache.clear()


def test_linear_engine_equals_mujoco_on_joint_geometry():
    ref = simulate("lqr", "seed", model_options=JOINT, duration=1.5)
    got = simulate("lqr", "seed", model_options=JOINT, duration=1.5, engine="linear")
    assert ref.engine == "mujoco" and got.engine == "linear"
    assert proof.deviation(ref, got) <= 1e-9


def test_auto_proves_the_first_run_then_goes_linear():
    first = simulate("lqr", "seed", model_options=JOINT, duration=1.0, engine="auto")
    assert first.engine == "mujoco" and first.engine_deviation <= 1e-9
    second = simulate("lqr", "seed", model_options=JOINT, duration=1.0, engine="auto",
                      speed=7.0)
    assert second.engine == "linear" and second.engine_deviation == first.engine_deviation


def test_auto_stays_on_mujoco_where_the_geometry_is_not_linear():
    """The spatial tendons turn with pitch (~1e-4 here): auto does not use linear at 1e-9."""
    first = simulate("passive", "seed", duration=1.5, engine="auto")
    assert 1e-6 < first.engine_deviation < 1e-2
    again = simulate("passive", "seed", duration=1.5, engine="auto")
    assert again.engine == "mujoco" and again.engine_deviation == first.engine_deviation
    loose = simulate("passive", "seed", duration=1.5, engine="auto", linear_tolerance=0.05)
    assert loose.engine == "linear"


@pytest.mark.parametrize(("controller", "opts", "needle"), [
    ("fuzzy", JOINT, "Mamdani"),
    ("lqr", ModelOptions(geometry="joint", unilateral_tires=True), "unilateral"),
    ("lqr", ModelOptions(geometry="joint", integrator="RK4"), "Euler"),
])
def test_linear_refuses_what_it_cannot_represent(controller, opts, needle):
    with pytest.raises(ParameterError, match=needle) as info:
        simulate(controller, "seed", model_options=opts, duration=0.2, engine="linear")
    assert "\n" not in str(info.value)
    with pytest.raises(ParameterError, match=r"^runs\[1\]: .*" + needle):
        simulate_many([dict(controller="lqr", model_options=JOINT, duration=0.2),
                       dict(controller=controller, model_options=opts, duration=0.2)],
                      engine="linear")


def test_linear_refuses_a_python_callable():
    def law(obs):
        return [0.0, 0.0]

    with pytest.raises(ParameterError, match="callable"):
        simulate(law, "seed", model_options=JOINT, duration=0.2, engine="linear")


def test_auto_sends_unrepresentable_runs_to_mujoco():
    res = simulate_many([dict(controller="fuzzy", model_options=JOINT, duration=0.3),
                         dict(controller="lqr", model_options=JOINT, duration=0.3),
                         dict(controller="lqr", model_options=JOINT, duration=0.3, speed=6.0)],
                        engine="auto", threads=1)
    assert [r.engine for r in res] == ["mujoco", "mujoco", "linear"]
    assert res[0].engine_deviation is None and res[1].engine_deviation <= 1e-9


def test_many_auto_equals_single_auto_runs():
    runs = [dict(controller=c, model_options=JOINT, duration=0.4, speed=s)
            for c in ("passive", "skyhook") for s in (4.0, 5.0, 6.0)]
    many = simulate_many(runs, engine="auto", threads=1)
    cache.clear()
    for r, got in zip(runs, many):
        single = simulate(**r, engine="linear" if got.engine == "linear" else "mujoco")
        assert proof.deviation(single, got) <= 1e-12  # the batch is bit-identical; linear 1e-12


def test_a_recheck_beyond_the_tolerance_fails_the_call():
    """A configuration whose stored proof is wrong is caught by the seeded re-check."""
    a = resolve_args("passive", "seed", duration=1.5)
    ctrl = make_controller(a)
    key = proof.configuration(a, ctrl, control_every(a.control_dt, a.opts.timestep))
    proof.record(key, 0.0)  # pretend the spatial geometry was proven exact
    with pytest.raises(proof.EngineMismatch, match=r"runs\[\d\]: the linear engine deviates"):
        simulate_many([dict(controller="passive", duration=1.5, speed=5.0 + i)
                       for i in range(3)], engine="auto", recheck=1.0)
    # Without the re-check the same call would have returned linear runs.
    res = simulate_many([dict(controller="passive", duration=1.5)], engine="auto", recheck=0.0)
    assert res[0].engine == "linear"


@pytest.mark.parametrize(("kw", "needle"), [
    (dict(engine="fast"), "engine must be one of"),
    (dict(engine="auto", linear_tolerance=0.0), "linear_tolerance"),
    (dict(engine="auto", linear_tolerance=2.0), "linear_tolerance"),
])
def test_bad_engine_arguments(kw, needle):
    with pytest.raises(ParameterError, match=needle):
        simulate("lqr", "seed", duration=0.1, **kw)


def test_bad_recheck():
    with pytest.raises(ParameterError, match="recheck"):
        simulate_many([dict(controller="lqr", duration=0.1)], engine="auto", recheck=1.5)
