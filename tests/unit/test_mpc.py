"""Constrained MPC: equals the LQ solution when nothing binds; holds constraints in MuJoCo.

MPC runs at its own control period (``control_dt``, default 0.01 s) and holds
its force between re-solves whatever the loop's rate; some runs here still
pass the loop ``control_dt=mpc.control_dt`` (one call per re-solve).
"""

import subprocess
import sys
import time
from pathlib import Path

import control
import numpy as np
import pytest

from halfcar_mj import ParameterError
from halfcar_mj.controllers.base import OBS_SIZE, state_to_obs
from halfcar_mj.controllers.mpc import MPC
from halfcar_mj.controllers.preview import held_euler
from halfcar_mj.simulate import simulate
from tests.unit.test_preview import run_context

SCALE = np.r_[0.01, 0.01, 0.002, 0.002, 0.05, 0.05, 0.2, 0.2]


def test_without_active_constraints_it_is_the_lq_solution():
    rng = np.random.default_rng(4)
    qp = MPC(travel_limit=None, lift_off=False, precheck=False, eps_abs=1e-10, eps_rel=1e-10,
             max_iter=20000)
    K, _, _ = control.dlqr(qp.Phi, qp.Gamma, qp.Q, qp.R)
    np.testing.assert_allclose(qp.K, K, rtol=1e-12)
    fast = MPC()  # default constraints, far from binding for these states
    for _ in range(5):
        x = rng.normal(size=8) * SCALE * 0.3
        obs = state_to_obs() @ x
        ref = -K @ x
        u = qp(obs)
        assert np.abs(u - ref).max() <= 1e-6 * np.abs(ref).max()
        np.testing.assert_allclose(fast(obs), ref, rtol=1e-12)
    assert qp.settings()["solves"] == 5 and fast.settings()["unconstrained_steps"] == 5


@pytest.mark.slow
def test_holds_the_travel_limit_lqr_exceeds_in_mujoco():
    limit = 0.06
    lqr = simulate("lqr", "seed", control_dt=0.01)
    assert np.abs(lqr.x[:, :2]).max() > 1.3 * limit
    mpc = MPC(travel_limit=limit)
    res = simulate(mpc, "seed", control_dt=mpc.control_dt)
    s = res.controller_settings
    assert np.abs(res.x[:, :2]).max() <= 1.01 * limit
    # No lift-off: dynamic load >= -static load, i.e. total load >= 0, within 1 %.
    assert np.all(res.tire_load >= -0.01 * res.static_tire_load)
    assert np.abs(res.u).max() <= 3000.0
    assert s["solves"] > 0 and s["solve_us_median"] > 0.0
    assert s["max_violation"] < 0.01


@pytest.mark.slow
def test_infeasible_limit_is_soft_and_reported():
    mpc = MPC(travel_limit=0.03)  # the seed starts at 5 cm travel: infeasible at once
    res = simulate(mpc, "seed", duration=3.0, control_dt=mpc.control_dt)
    s = res.controller_settings
    assert s["violation_steps"] > 0 and s["max_violation"] > 0.3  # > 30 % of the limit
    assert np.all(np.isfinite(res.u))


@pytest.mark.slow
def test_preview_mpc_reads_the_run_context():
    mpc = MPC(travel_limit=0.05, preview=True)
    mpc.prepare(run_context(control_every=10))
    res = simulate(mpc, "seed", control_dt=mpc.control_dt)
    assert np.abs(res.x[:, :2]).max() <= 1.01 * 0.05
    with pytest.raises(Exception, match="prepare"):
        MPC(preview=True)(np.zeros(OBS_SIZE))


@pytest.mark.parametrize(("kwargs", "needle"), [
    ({"horizon": 0.0}, "horizon must be > 0"),
    ({"travel_limit": -0.1}, "travel_limit must be > 0"),
    ({"lift_margin": 2.0}, "lift_margin must be <= 1"),
    ({"u_max": [1.0, 2.0, 3.0]}, "u_max must be 2 numbers"),
    ({"control_dt": 0.0}, "control_dt must be > 0"),
    ({"control_dt": 0.0015},
     r"control_dt \(0.0015 s\) must be an integer multiple of dt \(0.001 s\)"),
    ({"control_dt": 0.0005}, r"control_dt \(0.0005 s\) must be an integer multiple"),
])
def test_bad_options(kwargs, needle):
    with pytest.raises(ParameterError, match=needle):
        MPC(**kwargs)


# ------------------------------------------------------------ its own control period


def test_unconstrained_mpc_is_the_discrete_lqr_at_its_own_period():
    # 50 Hz: the model, the QP and the pre-check's LQR are all at 0.02 s
    rng = np.random.default_rng(7)
    qp = MPC(control_dt=0.02, travel_limit=None, lift_off=False, precheck=False,
             eps_abs=1e-10, eps_rel=1e-10, max_iter=20000)
    assert qp.N == 25 and qp.control_every == 20
    Phi, Gam, _ = held_euler(qp.A, qp.B, qp.B1, 0.001, 20)
    np.testing.assert_allclose(qp.Phi, Phi, rtol=0, atol=0)
    K, _, _ = control.dlqr(Phi, Gam, qp.Q, qp.R)
    np.testing.assert_allclose(qp.K, K, rtol=1e-12)
    K100, _, _ = control.dlqr(*held_euler(qp.A, qp.B, qp.B1, 0.001, 10)[:2], qp.Q, qp.R)
    assert np.abs(K - K100).max() > 1e-3 * np.abs(K).max()  # another period, another gain
    fast = MPC(control_dt=0.02)  # default constraints, far from binding here
    for _ in range(4):
        x = rng.normal(size=8) * SCALE * 0.3
        obs = state_to_obs() @ x
        ref = -K @ x
        assert np.abs(qp(obs) - ref).max() <= 1e-6 * np.abs(ref).max()
        np.testing.assert_allclose(fast(obs), ref, rtol=1e-12)
    assert fast.settings()["unconstrained_steps"] == 4


def test_held_force_is_held_between_resolves():
    mpc = MPC(travel_limit=0.06)  # 100 Hz on a loop at every 1 kHz physics step
    res = simulate(mpc, "seed", duration=1.0)
    s = res.controller_settings
    assert res.control_dt == pytest.approx(0.001) and s["control_dt"] == pytest.approx(0.01)
    assert s["hold"] == 10
    n = res.t.size
    blocks = res.u_cmd[: n // 10 * 10].reshape(-1, 10, 2)
    # every 10-step block is one constant force ...
    np.testing.assert_array_equal(blocks, np.repeat(blocks[:, :1], 10, axis=1))
    # ... and the force moves from block to block (it is re-solved, not frozen)
    assert np.count_nonzero(np.abs(np.diff(blocks[:, 0], axis=0)).max(axis=1) > 1.0) > 50
    assert len(mpc.qp_used) == -(-n // 10)  # one re-solve per 10 loop calls
    # the same run with the loop at MPC's own period gives the same forces
    same = simulate(MPC(travel_limit=0.06), "seed", duration=1.0, control_dt=0.01)
    np.testing.assert_allclose(same.u_cmd, res.u_cmd, rtol=1e-9, atol=1e-6)


def test_period_comes_from_its_options_not_the_scenario():
    # the loop at 200 Hz (the run's control_dt) leaves MPC at its 100 Hz: hold 2
    res = simulate("mpc", "seed", duration=0.2, control_dt=0.005)
    assert res.controller_settings["control_dt"] == pytest.approx(0.01)
    assert res.controller_settings["hold"] == 2
    # its own option ([controllers.mpc] control_dt) sets it
    res = simulate("mpc", "seed", duration=0.2, controller_options={"control_dt": 0.02})
    s = res.controller_settings
    assert s["control_dt"] == pytest.approx(0.02) and s["hold"] == 20 and s["steps"] == 25


def test_loop_period_that_does_not_divide_its_own_is_refused():
    mpc = MPC()
    with pytest.raises(ParameterError, match=r"^mpc control_dt \(0.01 s\) must be an integer "
                       r"multiple of the loop's control period \(0.003 s\)$"):
        mpc.prepare(run_context(duration=0.1, control_every=3))
    with pytest.raises(ParameterError, match=r"the loop's control period \(0.02 s\)"):
        mpc.prepare(run_context(duration=0.1, control_every=20))  # the loop slower than MPC
    with pytest.raises(ParameterError, match=r"mpc control_dt \(0.01 s\) must be an integer"):
        simulate("mpc", "seed", duration=0.1, control_dt=0.004)
    mpc.prepare(run_context(duration=0.1, control_every=5))
    assert mpc.hold == 2


def test_prepare_rebuilds_for_another_physics_step():
    mpc = MPC()
    mpc.prepare(run_context(duration=0.1, dt=0.0005, control_every=1))
    assert mpc.dt == 0.0005 and mpc.control_every == 20 and mpc.hold == 20
    assert mpc.control_dt == pytest.approx(0.01) and mpc.N == 50
    Phi, _, _ = held_euler(mpc.A, mpc.B, mpc.B1, 0.0005, 20)
    np.testing.assert_array_equal(mpc.Phi, Phi)


@pytest.mark.slow
def test_osqp_is_imported_on_first_use():
    code = ("import sys, halfcar_mj, halfcar_mj.controllers.mpc as m; "
            "assert 'osqp' not in sys.modules, 'import'; m.MPC(); "
            "assert 'osqp' in sys.modules, 'build'")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr


@pytest.mark.slow
def test_seed_run_within_30x_of_lqr():
    # the seed scenario's loop runs every 1 kHz physics step; MPC re-solves at 100 Hz
    simulate("lqr", "seed", duration=0.1)
    simulate("mpc", "seed", duration=0.1)

    def best(name):
        times = []
        for _ in range(2):
            t0 = time.perf_counter()
            res = simulate(name, "seed")
            times.append(time.perf_counter() - t0)
        return min(times), res

    t_lqr, lqr = best("lqr")
    t_mpc, mpc = best("mpc")
    assert mpc.t.size == lqr.t.size == 12000 and mpc.controller_settings["hold"] == 10
    assert t_mpc <= 30.0 * t_lqr, (t_mpc, t_lqr)


# ------------------------------------------------------------ other vehicles (every one:
# tests/unit/test_vehicle_controllers.py)


def _plants():
    from halfcar_mj.params import QuarterCarParams, RollCarParams

    return {"quarter": QuarterCarParams(), "roll": RollCarParams()}


@pytest.mark.parametrize("vehicle", ["quarter", "roll"])
def test_sizes_come_from_the_layout_and_unconstrained_is_lqr(vehicle):
    from halfcar_mj.analytic import matrices
    from halfcar_mj.controllers.base import obs_layout
    from halfcar_mj.vehicles import layout

    p = _plants()[vehicle]
    lay = layout(p)
    n, nc = lay.n_states, lay.n_corners
    mpc = MPC(p)
    assert (mpc.n, mpc.nc) == (n, nc) and mpc.K.shape == (nc, n)
    A, B, B1 = matrices(p)
    Phi, Gam, _ = held_euler(A, B, B1, 0.001, 10)
    K, _, _ = control.dlqr(Phi, Gam, mpc.Q, mpc.R)
    np.testing.assert_allclose(mpc.K, K, rtol=1e-12)
    qp = MPC(p, travel_limit=None, lift_off=False, precheck=False, eps_abs=1e-10,
             eps_rel=1e-10, max_iter=20000)
    rng = np.random.default_rng(9)
    scale = np.repeat([0.01, 0.002, 0.05, 0.2], nc)
    Ox = state_to_obs(p)
    assert Ox.shape == (obs_layout(p).size, n)
    for _ in range(3):
        x = rng.normal(size=n) * scale * 0.3
        ref = -K @ x
        u = mpc(Ox @ x)
        assert u.shape == (nc,)
        np.testing.assert_allclose(u, ref, rtol=1e-12)  # the pre-check's LQ optimum
        assert np.abs(qp(Ox @ x) - ref).max() <= 1e-6 * np.abs(ref).max()  # the QP's
    assert qp.settings()["solves"] == 3


@pytest.mark.slow
@pytest.mark.parametrize("scenario", ["quarter-bump", "seed-roll"])
def test_holds_the_travel_limit_on_other_vehicles(scenario):
    lqr = simulate("lqr", scenario)
    limit = 0.8 * float(np.abs(lqr.travel).max())
    res = simulate("mpc", scenario, controller_options={"travel_limit": limit})
    assert res.controller_settings["solves"] > 0 and res.controller_settings["hold"] == 10
    assert np.abs(res.travel).max() <= 1.02 * limit < np.abs(lqr.travel).max()
    assert np.all(res.tire_load >= -0.01 * res.static_tire_load)
    assert np.abs(res.u).max() <= 3000.0


def test_wrong_sizes_are_refused():
    with pytest.raises(ParameterError, match=r"x_max must be 4 or 8 numbers .* got 3"):
        MPC(x_max=[0.1, 0.1, 0.1])
    with pytest.raises(ParameterError, match=r"u_max must be 1 number"):
        MPC(_plants()["quarter"], u_max=[1.0, 2.0])
    with pytest.raises(ParameterError, match=r"Q must have shape \(4, 4\)"):
        MPC(_plants()["quarter"], Q=np.eye(8))


@pytest.mark.slow
def test_preview_on_the_quarter_car():
    res = simulate("mpc", "quarter-bump", duration=2.0,
                   controller_options={"preview": True, "lookahead": 1.0, "travel_limit": 0.04})
    assert res.controller_settings["preview"] and res.controller_settings["solves"] > 0
    assert np.abs(res.travel).max() <= 1.02 * 0.04


def test_scenario_file_sets_the_loop_and_mpc_periods_apart(tmp_path):
    from halfcar_mj.errors import ScenarioError

    seed = (Path(__file__).parents[2] / "halfcar_mj" / "scenarios" / "seed.toml").read_text()
    # 5 s: the front wheel meets the seed's bump at 4.8 s (a file whose car never meets its
    # road's event is refused).
    text = seed.replace("duration = 12.0", "duration = 5.0\ncontrol_dt = 0.005")
    path = tmp_path / "two-rates.toml"
    path.write_text(text + "\n[controllers.mpc]\ncontrol_dt = 0.02\n")
    res = simulate("mpc", path)
    s = res.controller_settings
    assert res.control_dt == pytest.approx(0.005)  # the loop: the top-level control_dt
    assert s["control_dt"] == pytest.approx(0.02) and s["hold"] == 4  # MPC: its own option
    # an MPC period the file's physics step does not divide is refused at load, in one line
    path.write_text(text + "\n[controllers.mpc]\ncontrol_dt = 0.0125\n")
    with pytest.raises(ScenarioError, match=r"\[controllers\.mpc\] control_dt \(0\.0125 s\) "
                                            r"must be an integer multiple of dt \(0\.001 s\)$"):
        simulate("mpc", path)
    # one the file's loop period does not divide is refused when the run is planned
    path.write_text(text + "\n[controllers.mpc]\ncontrol_dt = 0.012\n")
    with pytest.raises(ParameterError, match=r"mpc control_dt \(0\.012 s\) must be an integer "
                                             r"multiple of the loop's control period \(0\.005 s\)"):
        simulate("mpc", path)
