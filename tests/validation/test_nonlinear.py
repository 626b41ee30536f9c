"""Check 9: nonlinear suspension elements in MuJoCo against solve_ivp of the same ODE."""

from __future__ import annotations

import re

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from halfcar_mj import validate
from halfcar_mj.params import VEHICLES, default_params
from halfcar_mj.suspension import Curve, Stop, Suspension


@pytest.mark.slow
@pytest.mark.parametrize("vehicle", VEHICLES)
def test_validate_nonlinear_passes_and_drives_every_branch(vehicle):
    res = validate.validate(default_params(vehicle), time_domain=False, nonlinear=True)
    check = next(c for c in res.checks if c.number == 9)
    assert check.passed, (check.error, check.detail)
    shares = dict(re.findall(r"(damper knee|spring knee|bump stop|rebound stop) ([0-9.]+) %",
                             check.detail))
    assert set(shares) == {"damper knee", "spring knee", "bump stop", "rebound stop"}
    assert all(float(v) > 0.0 for v in shares.values()), shares


@pytest.mark.slow
@settings(max_examples=3, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(knee=st.floats(0.2, 0.6), asym=st.floats(1.0, 4.0), prog=st.floats(1.2, 4.0),
       bump_clear=st.floats(0.3, 0.7), rebound_clear=st.floats(0.4, 0.8),
       stop_k=st.floats(5e4, 4e5))
def test_drawn_curves_match_solve_ivp_on_the_quarter_car(knee, asym, prog, bump_clear,
                                                        rebound_clear, stop_k):
    def elements(peak_travel: float, peak_rate: float) -> Suspension:
        v1, d1 = knee * peak_rate, knee * peak_travel
        c = 1000.0
        return Suspension(
            damper=Curve(rebound=((v1, asym * c * v1), (3 * v1, asym * c * 1.5 * v1)),
                         bump=((v1, c * v1), (3 * v1, c * 1.5 * v1))),
            spring=Curve(rebound=((d1, 16000.0 * d1), (2 * d1, 16000.0 * d1 * (1 + prog)))),
            bump_stop=Stop(bump_clear * peak_travel, stop_k, 500.0),
            rebound_stop=Stop(rebound_clear * peak_travel, stop_k, 500.0))

    err, detail = validate.nonlinear_elements(default_params("quarter"), elements=elements)
    assert err <= validate.NONLINEAR_BOUND, detail
