"""Policy adapter: scaling, checks, and a run through the loop."""

import numpy as np
import pytest

from halfcar_mj.controllers import LQR, Policy
from halfcar_mj.controllers.base import OBS_SIZE
from halfcar_mj.errors import ParameterError, SimulationError
from halfcar_mj.simulate import simulate


def test_normalised_and_newton_actions():
    obs = np.zeros(OBS_SIZE)
    p = Policy(lambda o: np.array([0.5, -1.0]), u_max=(2000.0, 1000.0))
    np.testing.assert_allclose(p(obs), [1000.0, -1000.0])
    np.testing.assert_allclose(Policy(lambda o: [120.0, -7.0], units="N")(obs), [120.0, -7.0])


def test_checks_shape_finite_and_range():
    obs = np.zeros(OBS_SIZE)
    with pytest.raises(SimulationError, match=r"shape \(3,\); expected \(2,\)"):
        Policy(lambda o: np.zeros(3))(obs)
    with pytest.raises(SimulationError, match="non-finite"):
        Policy(lambda o: [np.nan, 0.0])(obs)
    with pytest.raises(SimulationError, match=r"outside \[-1, 1\]"):
        Policy(lambda o: [1.5, 0.0])(obs)
    p = Policy(lambda o: [1.5, 0.0], clip=True)
    np.testing.assert_allclose(p(obs), [3000.0, 0.0])
    assert p.settings()["clipped_calls"] == 1
    with pytest.raises(ParameterError, match="policy must be a callable"):
        Policy(3)
    with pytest.raises(ParameterError, match="units must be one of"):
        Policy(lambda o: o, units="kN")


def test_policy_wrapping_lqr_reproduces_lqr_in_mujoco():
    lqr = LQR()
    pol = Policy(lambda o: -lqr.K @ o[:8], units="N", name="lqr-policy")
    a = simulate(pol, "pothole", duration=2.0)
    b = simulate(lqr, "pothole", duration=2.0)
    np.testing.assert_allclose(a.u, b.u, rtol=1e-9, atol=1e-6)
    assert a.controller == "lqr-policy" and a.controller_settings["calls"] == len(a.t)
