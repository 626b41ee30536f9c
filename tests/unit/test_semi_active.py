"""Semi-active wrapper: the force is always dissipative and inside the damper range."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from halfcar_mj import ParameterError
from halfcar_mj.controllers import LQR, SemiActive, make, semi_active
from halfcar_mj.controllers.base import state_to_obs
from halfcar_mj.simulate import simulate


@given(st.lists(st.floats(-2.0, 2.0), min_size=8, max_size=8),
       st.floats(0.0, 3000.0), st.floats(0.0, 8000.0))
def test_force_is_dissipative_and_reachable(x, c_min, span):
    x = np.array(x)
    obs = state_to_obs() @ x
    c = semi_active(LQR(), c_min=c_min, c_max=c_min + span)
    u = c(obs)
    from halfcar_mj.controllers.base import obs_layout

    v = obs[obs_layout().travel_rate]  # x[4:6] - x[6:8], as the controller sees it
    assert np.all(u * v <= 0.0)
    # Reachable: u = -c v with c in [c_min, c_max] (u = 0 when v = 0).
    a, b = -c_min * v, -(c_min + span) * v
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    assert np.all(u >= lo) and np.all(u <= hi)


def test_inner_force_passes_when_reachable():
    x = np.zeros(8)
    x[4], x[6] = 0.2, -0.1  # v = 0.3 m/s on the front
    obs = state_to_obs() @ x
    sky = make("skyhook", c_sky=1000.0)  # -200 N front: c = 667 N s/m, reachable
    np.testing.assert_allclose(semi_active(sky, 0.0, 6000.0)(obs), [-200.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(semi_active(sky, 1000.0, 6000.0)(obs), [-300.0, 0.0], atol=1e-9)


def test_dissipative_in_mujoco():
    res = simulate(SemiActive(inner="lqr", c_max=5000.0), "seed", duration=8.0)
    assert np.abs(res.u).max() > 100.0  # the damper does work
    assert np.all(res.actuator_power <= 1e-9)
    assert res.controller == "semi_active"
    assert res.controller_settings["inner"] == "lqr"


def test_bad_range():
    with pytest.raises(ParameterError, match="c_max must be >= c_min"):
        SemiActive(c_min=2000.0, c_max=1000.0)
    with pytest.raises(ParameterError, match="c_min must be >= 0"):
        SemiActive(c_min=-1.0)
    with pytest.raises(ParameterError, match="inner_options apply"):
        SemiActive(inner=LQR(), inner_options={"u_max": 1.0})
