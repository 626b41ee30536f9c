"""Preview LQR and MPC on every vehicle (quarter, pitch, roll, full): sizes from the Layout.

Each vehicle drives its own bump scenario, cut short after the bump: the
quarter car's (1 s), the seed's pitch car with its 5 cm start (6 s), the roll
car's (6 s) and the full car's (3 s). MPC runs at its default control period
(0.01 s, held over the loop's 1 kHz).
"""

from __future__ import annotations

import control
import numpy as np
import pytest

from halfcar_mj.analytic import state_transform
from halfcar_mj.controllers import make
from halfcar_mj.controllers.base import observation_matrices
from halfcar_mj.controllers.mpc import MPC
from halfcar_mj.controllers.preview import PreviewLQR, held_euler
from halfcar_mj.params import VEHICLES, default_params
from halfcar_mj.scenario import load_scenario
from halfcar_mj.simulate import simulate
from halfcar_mj.vehicles import layout

#: Each vehicle's bump scenario and a duration that covers the bump.
SCENARIOS: dict[str, tuple[str, float]] = {
    "quarter": ("quarter-bump", 1.0), "pitch": ("seed", 6.0), "roll": ("seed-roll", 6.0),
    "full": ("full-bump", 3.0)}


def _obs(p, x_dev: np.ndarray, z_r: np.ndarray) -> np.ndarray:
    """The observation of the state E z_r + x_dev on road heights z_r (any vehicle)."""
    from halfcar_mj.analytic import equilibrium_map

    x = x_dev + equilibrium_map(p) @ z_r
    T, Rz = state_transform(p)
    X = np.linalg.solve(T, x + Rz @ z_r)  # joint coordinates [q, q']
    Oq, Ov, Or = observation_matrices(p)
    return np.hstack([Oq, Ov]) @ X - Or @ z_r


def _random_state(p, rng, size: float) -> tuple[np.ndarray, np.ndarray]:
    """A small deviation state (by Bryson bounds) and small road heights."""
    mpc_scale = MPC(p, travel_limit=None, lift_off=False)._scale
    lay = layout(p)
    return (rng.normal(size=lay.n_states) * mpc_scale * size,
            rng.normal(size=lay.n_corners) * 0.01)


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_preview_and_mpc_run_in_simulate(vehicle):
    scenario, duration = SCENARIOS[vehicle]
    nc = layout(load_scenario(scenario).vehicle).n_corners
    for name, opts in (("preview", {"lookahead": 1.0}), ("mpc", {"travel_limit": 0.06})):
        res = simulate(name, scenario, duration=duration, controller_options=opts)
        assert res.u.shape == (res.t.size, nc), name
        assert np.all(np.isfinite(res.u)) and np.abs(res.u).max() > 1.0, name
        assert res.controller_settings["control_dt"] == pytest.approx(
            0.01 if name == "mpc" else 0.001)
    assert make("mpc", default_params(vehicle)).vehicles == VEHICLES


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_mpc_with_inactive_limit_is_the_discrete_lqr_at_its_own_period(vehicle):
    """Pre-check: exactly -K (x - E z_r) (1e-12); the QP: the same to 1e-6 (OSQP at 1e-10)."""
    p = default_params(vehicle)
    mpc = MPC(p, travel_limit=0.05)
    qp = MPC(p, travel_limit=0.05, precheck=False, eps_abs=1e-10, eps_rel=1e-10,
             max_iter=20000)
    assert mpc.control_dt == pytest.approx(0.01) and mpc.control_every == 10
    Phi, Gam, _ = held_euler(mpc.A, mpc.B, mpc.B1, 0.001, 10)
    K, _, _ = control.dlqr(Phi, Gam, mpc.Q, mpc.R)
    np.testing.assert_allclose(mpc.K, K, rtol=1e-12, atol=1e-12 * np.abs(K).max())
    rng = np.random.default_rng(3)
    for _ in range(3):
        x_dev, z_r = _random_state(p, rng, 0.05)
        obs = _obs(p, x_dev, z_r)
        ref = -K @ x_dev
        np.testing.assert_allclose(mpc(obs), ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max())
        assert np.abs(qp(obs) - ref).max() <= 1e-6 * np.abs(ref).max()
    assert mpc.settings()["unconstrained_steps"] == 3 and qp.settings()["solves"] == 3
    assert qp.settings()["max_violation"] == 0.0


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_mpc_holds_an_active_travel_limit_within_one_percent(vehicle):
    scenario, duration = SCENARIOS[vehicle]
    lqr = simulate("lqr", scenario, duration=duration, control_dt=0.01)
    peak = float(np.abs(lqr.travel).max())
    limit = 0.9 * peak
    res = simulate("mpc", scenario, duration=duration, controller_options={"travel_limit": limit})
    s = res.controller_settings
    assert s["solves"] > 0  # the limit is active: the pre-check's LQ plan breaks it
    assert np.abs(res.travel).max() <= 1.01 * limit < peak
    assert np.all(res.tire_load >= -0.01 * res.static_tire_load)


def test_mpc_takes_a_travel_limit_per_corner():
    p = default_params("full")
    limits = [0.04, 0.05, 0.06, 0.07]
    mpc = MPC(p, travel_limit=limits)
    assert mpc.settings()["travel_limit"] == limits
    np.testing.assert_array_equal(mpc.rows.norm[:4], limits)
    assert mpc.rows.names == ("travel",) * 4 + ("tire",) * 4
    with pytest.raises(Exception, match=r"travel_limit must be 4 numbers"):
        MPC(p, travel_limit=[0.05, 0.05])


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_preview_delay_per_corner(vehicle):
    p = default_params(vehicle)
    c = PreviewLQR(p, lookahead=1.0, max_preview=2.0)
    lay = layout(p)
    x = lay.corner_x
    # front corners see the look-ahead; a wheel behind them also the wheelbase
    expected = np.floor((1.0 + (x.max() - x)) / 5.0 / 0.001 + 1e-9).astype(int)
    np.testing.assert_array_equal(c.preview_samples(5.0), expected)
    assert c.K.shape == (lay.n_corners, lay.n_states)
    assert c.Kw.shape == (2000, lay.n_corners, lay.n_corners)
    if vehicle in ("quarter", "roll"):
        assert np.all(c.preview_samples(5.0) == 200)  # every wheel at x = 0: its own track
    if vehicle == "full":
        n = c.preview_samples(5.0)
        assert n[0] == n[1] == 200 and n[2] == n[3] > 200  # rear: a wheelbase later


class _PythonPreview(PreviewLQR):
    """The same law called from Python each step (the engine's linear law skipped)."""

    def __call__(self, obs):
        return super().__call__(obs)


@pytest.mark.parametrize("vehicle", ["roll", "full"])
def test_preview_feedforward_is_the_law_called_each_step(vehicle):
    # The engine runs PreviewLQR as u = -K x - f_k (feedforward()); the full car's f_k
    # carries the equilibrium term -K E z_r. Both paths give the same forces.
    scenario, _ = SCENARIOS[vehicle]
    p = load_scenario(scenario).vehicle
    a = simulate(PreviewLQR(p, lookahead=1.0), scenario, duration=3.0, control_dt=0.005)
    b = simulate(_PythonPreview(p, lookahead=1.0), scenario, duration=3.0, control_dt=0.005)
    assert np.abs(a.u).max() > 100.0
    np.testing.assert_allclose(a.u_cmd, b.u_cmd, rtol=0, atol=1e-9 * np.abs(a.u).max())
