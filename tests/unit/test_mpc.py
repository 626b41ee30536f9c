"""Constrained MPC: equals the LQ solution when nothing binds; holds constraints in MuJoCo.

Today's simulate does not call prepare(ctx): these runs pass the MPC's own
control period (``control_dt=mpc.control_dt``), and the preview run builds the
run context itself (tests/unit/test_preview.py's helper).
"""

import control
import numpy as np
import pytest

from halfcar_mj import ParameterError
from halfcar_mj.controllers.base import OBS_SIZE, state_to_obs
from halfcar_mj.controllers.mpc import MPC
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
])
def test_bad_options(kwargs, needle):
    with pytest.raises(ParameterError, match=needle):
        MPC(**kwargs)
