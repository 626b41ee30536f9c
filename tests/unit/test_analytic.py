import control
import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings

from halfcar_mj import ParameterError, VehicleParams
from halfcar_mj.analytic import (
    discretize,
    frequency_response,
    joint_maps,
    matrices,
    output_matrices,
    statespace,
)
from tests.conftest import vehicles


def _second_order(p: VehicleParams):
    """Build dx/dt from M q'' + C q' + K q = F in joint coordinates, independently."""
    l1, l2 = p.cg_to_front, p.cg_to_rear
    M = np.diag([p.sprung_mass, p.pitch_inertia, p.front_unsprung_mass, p.rear_unsprung_mass])
    # Suspension deflection rows over q = [z_c, phi, z_uf, z_ur], tire rows.
    Jf = np.array([1.0, -l1, -1.0, 0.0])
    Jr = np.array([1.0, l2, 0.0, -1.0])
    Tf = np.array([0.0, 0.0, 1.0, 0.0])
    Tr = np.array([0.0, 0.0, 0.0, 1.0])
    K = (p.front_spring_stiffness * np.outer(Jf, Jf) + p.rear_spring_stiffness * np.outer(Jr, Jr)
         + p.front_tire_stiffness * np.outer(Tf, Tf) + p.rear_tire_stiffness * np.outer(Tr, Tr))
    C = (p.front_damping * np.outer(Jf, Jf) + p.rear_damping * np.outer(Jr, Jr)
         + p.front_tire_damping * np.outer(Tf, Tf) + p.rear_tire_damping * np.outer(Tr, Tr))
    Bu = np.column_stack([Jf, Jr])  # actuator along the suspension (virtual work)
    P, V = joint_maps(p)
    # x = T s with s = [q; qdot] and the road held at zero.
    T = scipy.linalg.block_diag(P, V)
    As = np.block([[np.zeros((4, 4)), np.eye(4)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    Bs = np.vstack([np.zeros((4, 2)), np.linalg.solve(M, Bu)])
    return T @ As @ np.linalg.inv(T), T @ Bs


@given(vehicles())
@settings(max_examples=40)
def test_matrices_equal_an_independent_second_order_derivation(p):
    A, B, _ = matrices(p)
    A2, B2 = _second_order(p)
    np.testing.assert_allclose(A, A2, rtol=1e-9, atol=1e-9 * np.abs(A).max())
    np.testing.assert_allclose(B, B2, rtol=1e-9, atol=1e-12)


def test_seed_sign_errors_are_corrected():
    """The entries where the seed's eq. (5) is wrong have the corrected sign."""
    p = VehicleParams(front_tire_damping=7020.0, rear_tire_damping=7020.0)
    A, B, B1 = matrices(p)
    a2 = 1 / p.sprung_mass - p.cg_to_front * p.cg_to_rear / p.pitch_inertia
    a3 = 1 / p.sprung_mass + p.cg_to_rear**2 / p.pitch_inertia
    assert A[5, 6] == pytest.approx(+a2 * p.front_damping)
    assert A[5, 7] == pytest.approx(+a3 * p.rear_damping)
    assert A[6, 2] == pytest.approx(-p.front_tire_stiffness / p.front_unsprung_mass)
    assert A[7, 3] == pytest.approx(-p.rear_tire_stiffness / p.rear_unsprung_mass)
    assert A[6, 6] == pytest.approx(-(p.front_damping + 7020.0) / p.front_unsprung_mass)
    assert B1[6, 0] == pytest.approx(7020.0 / p.front_unsprung_mass)
    assert np.all(np.linalg.eigvals(A).real < 0)  # the passive car is stable


def test_statespace_and_direct_frequency_response_agree_with_python_control():
    p = VehicleParams()
    sys = statespace(p)
    C, D, D1, names = output_matrices(p)
    assert sys.ninputs == 4 and sys.noutputs == len(names) == 12 and sys.nstates == 8
    A, B, B1 = matrices(p)
    f = np.array([0.3, 1.0, 5.0, 12.0])
    H = frequency_response(A, np.hstack([B, B1]), C, np.hstack([D, D1]), f)
    ref = np.stack([sys(2j * np.pi * fi) for fi in f])
    np.testing.assert_allclose(H, ref, rtol=1e-9, atol=1e-12 * np.abs(H).max())
    # Dynamic tire load change per unit tire compression is -k_t.
    assert C[names.index("tire_load_front"), 2] == -p.front_tire_stiffness
    # Body acceleration is eq. (3): (F_f + F_r) / m_s; travel is x1.
    assert C[names.index("body_acc"), 0] == pytest.approx(-p.front_spring_stiffness / p.sprung_mass)
    assert D[names.index("body_acc"), 0] == pytest.approx(1.0 / p.sprung_mass)
    np.testing.assert_allclose(C[names.index("travel_rear")], [0, 1, 0, 0, 0, 0, 0, 0],
                               atol=1e-15)


def test_discretize_euler_and_zoh():
    A, B, _ = matrices()
    Ad, Bd = discretize(A, B, 1e-3, "euler")
    Az, Bz = discretize(A, B, 1e-3, "zoh")
    np.testing.assert_allclose(Az, scipy.linalg.expm(A * 1e-3), rtol=1e-12, atol=1e-14)
    dsys = control.c2d(control.ss(A, B, np.eye(8), 0), 1e-3, "zoh")
    np.testing.assert_allclose(Bz, dsys.B, rtol=1e-9, atol=1e-14)
    # Euler is first order: one-step error shrinks ~4x when dt halves.
    e1 = np.abs(Ad - Az).max()
    Ad2, _ = discretize(A, B, 5e-4, "euler")
    e2 = np.abs(Ad2 - scipy.linalg.expm(A * 5e-4)).max()
    assert 3.5 < e1 / e2 < 4.5
    with pytest.raises(ParameterError, match="method must be one of"):
        discretize(A, B, 1e-3, "rk4")
    with pytest.raises(ParameterError, match="dt must be"):
        discretize(A, B, -1.0)
