"""H-infinity: reproduce MathWorks' "Robust Control of an Active Suspension" designs.

The quarter car is built here from the example's numbers (300/60 kg, 16 kN/m,
1000 N s/m, 190 kN/m) in our state layout [z_s - z_u, z_u - z_r, dz_s/dt,
dz_u/dt] driven by road velocity, then re-expressed with road height as input
(the example's qcar). The example prints gamma = 0.94, 0.67, 0.89 for
beta = 0.01, 0.5, 0.99.
"""

import multiprocessing as mp

import control
import numpy as np
import pytest

from halfcar_mj.controllers.hinf import MATHWORKS_GAMMA, mathworks_quarter_car, road_height_plant

MB, MW, KS, BS, KT = 300.0, 60.0, 16000.0, 1000.0, 190000.0
TIME_LIMIT = 120.0  # s: a rank-deficient problem once ran for 10 CPU minutes


def quarter_car() -> control.StateSpace:
    """qcar: inputs [r (m), f_s (N)], outputs [x_b (m), x_b - x_w (m), body acc (m/s^2)]."""
    A = np.array([[0.0, 0.0, 1.0, -1.0],
                  [0.0, 0.0, 0.0, 1.0],
                  [-KS / MB, 0.0, -BS / MB, BS / MB],
                  [KS / MW, -KT / MW, BS / MW, -BS / MW]])
    B = np.array([[0.0], [0.0], [1.0 / MB], [-1.0 / MW]])
    B1 = np.array([[0.0], [-1.0], [0.0], [0.0]])  # dz_r/dt enters the tire deflection
    C = np.vstack([[1.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], A[2]])
    D = np.vstack([[0.0], [0.0], B[2]])
    A, Br, B, C, Dr, D = road_height_plant(A, B, B1, C, D)
    Dr = Dr + np.array([[1.0], [0.0], [0.0]])  # x_b = (z_s - z_u) + (z_u - z_r) + z_r
    return control.ss(A, np.hstack([Br, B]), C, np.hstack([Dr, D]))


def _designs(queue):
    res = mathworks_quarter_car(quarter_car())
    out = []
    for d in res["designs"]:
        norm = float(control.linfnorm(d.P.lft(d.K_scaled, 1, 2))[0])
        poles = np.linalg.eigvals(d.P.lft(d.K_scaled, 1, 2).A)
        out.append((d.beta, d.gamma, norm, float(poles.real.max()), d.iterations))
    bump = {k: v for k, v in res["bump"].items() if isinstance(v, dict)}
    queue.put((out, bump))


@pytest.fixture(scope="module")
def designs():
    ctx = mp.get_context("fork")
    q = ctx.Queue()
    proc = ctx.Process(target=_designs, args=(q,))
    proc.start()
    proc.join(TIME_LIMIT)
    if proc.is_alive():
        proc.kill()
        pytest.fail(f"the three H-infinity designs took longer than {TIME_LIMIT:g} s")
    assert proc.exitcode == 0
    return q.get(timeout=5)


def test_absolute_and_relative_coordinates_agree():
    """Our re-expressed plant equals the example's absolute-coordinate qcar."""
    A = np.array([[0, 1, 0, 0], [-KS / MB, -BS / MB, KS / MB, BS / MB], [0, 0, 0, 1],
                  [KS / MW, BS / MW, -(KS + KT) / MW, -BS / MW]])
    B = np.array([[0, 0], [0, 1 / MB], [0, 0], [KT / MW, -1 / MW]])
    C = np.array([[1, 0, 0, 0], [1, 0, -1, 0], A[1]])
    D = np.array([[0, 0], [0, 0], B[1]])
    ref, ours = control.ss(A, B, C, D), quarter_car()
    for w in (0.1, 1.0, 10.0, 60.0, 300.0):
        np.testing.assert_allclose(ours(1j * w), ref(1j * w), rtol=1e-9, atol=1e-12)


@pytest.mark.slow
def test_gamma_matches_the_published_designs(designs):
    out, _ = designs
    for beta, gamma, norm, pole, _calls in out:
        # The verified gamma is python-control's own linfnorm of the closed loop.
        assert gamma == pytest.approx(norm, rel=1e-9)
        assert pole < 0.0
        # Published to two digits.
        assert abs(gamma - MATHWORKS_GAMMA[beta]) < 0.01, (beta, gamma)


@pytest.mark.slow
def test_bump_response_trade_off(designs):
    _, bump = designs
    passive = bump["passive"]
    comfort, handling = bump["beta=0.01"], bump["beta=0.99"]
    # beta = 0.01 favours comfort: less body acceleration than passive and than beta = 0.99.
    assert comfort["body_acc_peak"] < passive["body_acc_peak"]
    assert comfort["body_acc_peak"] < handling["body_acc_peak"]
    # beta = 0.99 favours handling: less suspension deflection than passive.
    assert handling["deflection_peak"] < passive["deflection_peak"]
    assert handling["deflection_peak"] < comfort["deflection_peak"]
