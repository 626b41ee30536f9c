"""Preview LQR: reduces to discrete LQR without preview; preview helps on a bump.

Today's simulate does not call prepare(ctx) yet, so these tests build the run
context the loop will hand over (the road under each wheel at every physics
step) and call prepare themselves before simulate.
"""

from types import SimpleNamespace

import control
import numpy as np
import pytest

from halfcar_mj import VehicleParams, metrics
from halfcar_mj.analytic import discretize, matrices
from halfcar_mj.controllers.base import OBS_SIZE, LinearFeedback
from halfcar_mj.controllers.lqr import bryson_weights
from halfcar_mj.controllers.preview import PreviewLQR, preview_gains
from halfcar_mj.errors import SimulationError
from halfcar_mj.scenario import load_scenario
from halfcar_mj.simulate import simulate


def run_context(scenario="seed", duration=None, control_every=1, dt=0.001, road=None,
                speed=None):
    """The RunContext fields simulate will pass (issue 11 interface), computed here."""
    sc = load_scenario(scenario)
    road = sc.road() if road is None else road
    speed = sc.speed if speed is None else speed
    duration = sc.duration if duration is None else duration
    p = sc.vehicle
    n = int(round(duration / dt))
    t = np.arange(n) * dt
    corner_x = np.array([p.cg_to_front, -p.cg_to_rear])
    s = sc.s_start + speed * t[:, None] + corner_x[None, :]
    return SimpleNamespace(dt=dt, control_dt=dt * control_every, speed=speed,
                           s_start=sc.s_start, road_profile=road, corner_x=corner_x,
                           corner_track=("center", "center"), road_z=road.height(s),
                           road_v=speed * road.slope(s))


class Gain(LinearFeedback):
    def __init__(self, K):
        g = np.zeros((2, OBS_SIZE))
        g[:, :8] = K
        self._set_gain(g)


def test_no_preview_is_discrete_lqr():
    p = VehicleParams()
    A, B, _ = matrices(p)
    Q, R = bryson_weights()
    Ad, Bd = discretize(A, B, 0.001, "euler")
    K_ref, _, _ = control.dlqr(Ad, Bd, Q, R)
    for opts in ({"max_preview": 0.0}, {"rear_preview": False, "lookahead": 0.0}):
        c = PreviewLQR(p, **opts)
        np.testing.assert_allclose(c.K, K_ref, rtol=1e-12)
        c.prepare(run_context(duration=6.0))
        assert np.all(c.n_preview == 0)
        a = simulate(c, "seed", duration=6.0)
        b = simulate(Gain(K_ref), "seed", duration=6.0)
        np.testing.assert_allclose(a.u_cmd, b.u_cmd, rtol=1e-9, atol=1e-9 * np.abs(b.u).max())


def test_feedforward_gains_solve_the_finite_preview_problem():
    """The preview law is the exact minimiser of the LQ cost with the known w (batch QP)."""
    rng = np.random.default_rng(1)
    n, m, nw, N = 3, 1, 1, 6
    Phi = rng.normal(size=(n, n)) * 0.4
    G = rng.normal(size=(n, m))
    E = rng.normal(size=(n, nw))
    Q, R = np.eye(n), np.eye(m) * 0.5
    K, Kw, P = preview_gains(Phi, G, E, Q, R, N)
    x0 = rng.normal(size=n)
    w = rng.normal(size=(N, nw))
    # Finite-horizon problem over N steps with terminal cost x'Px (= the infinite problem
    # with w = 0 beyond): minimise over u_0..u_{N-1} by least squares.
    H = N
    Sx = np.vstack([np.linalg.matrix_power(Phi, i + 1) for i in range(H)])
    Su = np.zeros((H * n, H * m))
    Sw = np.zeros((H * n, H * nw))
    for i in range(H):
        for j in range(i + 1):
            Su[i * n:(i + 1) * n, j * m:(j + 1) * m] = np.linalg.matrix_power(Phi, i - j) @ G
            Sw[i * n:(i + 1) * n, j * nw:(j + 1) * nw] = np.linalg.matrix_power(Phi, i - j) @ E
    Qb = np.kron(np.eye(H), Q)
    Qb[-n:, -n:] = P
    Rb = np.kron(np.eye(H), R)
    free = Sx @ x0 + Sw @ w.ravel()
    u = -np.linalg.solve(Su.T @ Qb @ Su + Rb, Su.T @ Qb @ free)
    u0 = -K @ x0 - sum(Kw[j] @ w[j] for j in range(N))
    np.testing.assert_allclose(u0, u[:m], rtol=1e-9)


def test_preview_needs_the_run_context():
    c = PreviewLQR()
    with pytest.raises(SimulationError, match="prepare"):
        c(np.zeros(OBS_SIZE))
    assert np.all(PreviewLQR(max_preview=0.0)(np.zeros(OBS_SIZE)) == 0.0)


def test_preview_windows():
    c = PreviewLQR(lookahead=2.0, max_preview=1.0)
    # At 5 m/s: front 2/5 = 0.4 s, rear (2 + 2.5)/5 = 0.9 s.
    np.testing.assert_array_equal(c.preview_samples(5.0), [400, 900])
    np.testing.assert_array_equal(c.preview_samples(2.0), [1000, 1000])
    c2 = PreviewLQR(control_every=10)
    np.testing.assert_array_equal(c2.preview_samples(5.0), [0, 50])


@pytest.mark.slow
def test_preview_lowers_the_lq_cost_on_the_bump():
    Q, R = bryson_weights()
    costs = {}
    for name, opts in (("lqr", {"max_preview": 0.0}), ("wheelbase", {}),
                       ("lookahead", {"lookahead": 2.0, "max_preview": 1.0})):
        c = PreviewLQR(**opts)
        c.prepare(run_context(duration=10.0))
        res = simulate(c, "seed", duration=10.0)
        costs[name] = metrics.cost(res.t, res.x, res.u, Q, R)
    assert costs["wheelbase"] < costs["lqr"]
    assert costs["lookahead"] < costs["wheelbase"]


@pytest.mark.parametrize("vehicle, scenario", [("pitch", "seed"), ("roll", "seed-roll"),
                                               ("full", "full-bump"),
                                               ("quarter", "quarter-bump")])
def test_feedforward_equals_the_double_sum_over_window_and_tracks(vehicle, scenario):
    """f_k = sum_j sum_b Kw[j, a, b] w[k + j, b], computed by correlation, against the sum."""
    p = load_scenario(scenario).vehicle
    c = PreviewLQR(p, lookahead=3.0)
    simulate(c, scenario)  # prepares the road (the whole scenario: the bump is in it)
    n = c._w.shape[0] - c.n_max
    win = np.lib.stride_tricks.sliding_window_view(c._w, c.n_max, axis=0)[:n]
    ref = np.einsum("jab,kbj->ka", c._Kw_masked, win)
    if c._road is not None:
        ref -= c._z[:n] @ c.KE.T
    f = c.feedforward()
    assert f.shape == ref.shape and np.abs(ref).max() > 0.0
    np.testing.assert_allclose(f, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
