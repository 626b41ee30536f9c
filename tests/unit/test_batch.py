"""simulate_many: input checks, divergence of one car, per-car controllers, memory refusal."""

from __future__ import annotations

import numpy as np
import pytest

from halfcar_mj import VehicleParams, simulate
from halfcar_mj.batch import MEMORY_LIMIT, RunFailure, simulate_many
from halfcar_mj.errors import ParameterError, SimulationError


class _Integrator:
    """A stateful controller the batch must call per car (no obs_gain)."""

    name = "integrator"

    def __init__(self):
        self.total = np.zeros(2)

    def reset(self):
        self.total = np.zeros(2)

    def __call__(self, obs):
        self.total = self.total + obs[0:2]
        return -50.0 * self.total

    def settings(self):
        return {}


def test_one_car_leaving_its_bounds_fails_alone():
    wild = dict(controller="passive", duration=0.5, x0=[0, 0, 0, 0, 200.0, 0, 0, 0])
    runs = [dict(controller="passive", duration=0.5), wild, dict(controller="lqr", duration=0.5)]
    res = simulate_many(runs, threads=1)
    assert isinstance(res[1], RunFailure) and res[1].failed and res[1].index == 1
    with pytest.raises(SimulationError) as err:
        simulate(**wild)
    assert res[1].error == str(err.value)
    for i in (0, 2):
        assert not isinstance(res[i], RunFailure)
        np.testing.assert_array_equal(res[i].x, simulate(**runs[i]).x)


def test_an_unstable_euler_step_is_refused_as_simulate_does():
    tiny = VehicleParams(front_unsprung_mass=0.001, rear_unsprung_mass=0.001)
    with pytest.raises(ParameterError, match=r"runs\[1\]: the Euler step"):
        simulate_many([dict(duration=0.5), dict(duration=0.5, params=tiny)])


def test_a_shared_stateful_controller_is_copied_per_run():
    ctrl = _Integrator()
    runs = [dict(controller=ctrl, duration=0.3, x0=[0.01, 0, 0, 0, 0, 0, 0, 0]),
            dict(controller=ctrl, duration=0.3, x0=[-0.02, 0, 0, 0, 0, 0, 0, 0])]
    res = simulate_many(runs, threads=1)
    for r, run in zip(res, runs):
        np.testing.assert_array_equal(r.u_cmd, simulate(**run).u_cmd)
    assert np.any(res[0].u_cmd != 0.0)


def test_chunks_and_threads_do_not_change_results():
    runs = [dict(controller="lqr", duration=0.2, speed=v) for v in (2.0, 4.0, 6.0)]
    a = simulate_many(runs, threads=1, batch_size=2)
    b = simulate_many(runs, threads=2)
    for ra, rb in zip(a, b):
        np.testing.assert_array_equal(ra.x, rb.x)


@pytest.mark.parametrize(
    ("runs", "match"),
    [
        ({"controller": "lqr"}, r"runs must be a list of dicts"),
        ([{"controler": "lqr"}], r"runs\[0\]: unknown argument 'controler'"),
        ([{}, 3], r"runs\[1\] must be a dict"),
        ([{"speed": -1.0}], r"runs\[0\]: speed must be >= 0 m/s, got -1.0"),
        ([{"duration": 0.0005}], r"runs\[0\]: duration \(0.0005\) must span at least 2"),
        ([{"controller": "nope"}], r"runs\[0\]: unknown controller 'nope'"),
        ([{"duration": 30.0}], r"runs\[0\]: the road covers"),
    ],
)
def test_bad_runs_are_one_line_errors(runs, match):
    with pytest.raises(ParameterError, match=match):
        simulate_many(runs, threads=1)


def test_bad_threads():
    with pytest.raises(ParameterError, match="threads"):
        simulate_many([{}], threads=0)


def test_too_much_memory_is_refused_before_allocating():
    steps = MEMORY_LIMIT // (64 * 8)
    runs = [dict(duration=float(steps) * 0.001 / 4)] * 8
    with pytest.raises(ParameterError, match=r"need about .* GB \(limit"):
        simulate_many(runs, threads=1)


def test_every_parameter_is_documented():
    from tests.unit.test_docs import _undocumented

    assert _undocumented("halfcar_mj.batch") == []
