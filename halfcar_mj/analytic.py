r"""The analytic 8-state half-car model, derived from the seed's eqs. (1)-(3).

States (the seed's Table 1), inputs and disturbance:

=====  ===================  ==========================================  ======
state  expression           meaning                                     unit
=====  ===================  ==========================================  ======
x1     z_sf - z_uf          front suspension deflection                 m
x2     z_sr - z_ur          rear suspension deflection                  m
x3     z_uf - z_rf          front tire deflection                       m
x4     z_ur - z_rr          rear tire deflection                        m
x5     dz_sf/dt             front body-corner vertical velocity         m/s
x6     dz_sr/dt             rear body-corner vertical velocity          m/s
x7     dz_uf/dt             front wheel vertical velocity               m/s
x8     dz_ur/dt             rear wheel vertical velocity                m/s
u_f    front actuator force, + pushes body up and wheel down            N
u_r    rear actuator force                                              N
w1     dz_rf/dt, road velocity under the front wheel                    m/s
w2     dz_rr/dt, road velocity under the rear wheel                     m/s
=====  ===================  ==========================================  ======

All displacements are measured from static equilibrium, positive up. The pitch
angle phi is positive nose down: z_sf = z_c - l1 phi, z_sr = z_c + l2 phi
(eq. 1).

Derivation
----------
With the suspension forces on the body (positive up)

.. math::
    F_f = -k_{sf} x_1 - c_{sf}(x_5 - x_7) + u_f, \qquad
    F_r = -k_{sr} x_2 - c_{sr}(x_6 - x_8) + u_r,

eq. (3) is :math:`m_s \ddot z_c = F_f + F_r` and
:math:`I \ddot\phi = -l_1 F_f + l_2 F_r`, so the corner accelerations are

.. math::
    \ddot z_{sf} = a_1 F_f + a_2 F_r, \qquad \ddot z_{sr} = a_2 F_f + a_3 F_r,

with :math:`a_1 = 1/m_s + l_1^2/I`, :math:`a_2 = 1/m_s - l_1 l_2/I`,
:math:`a_3 = 1/m_s + l_2^2/I` (the seed uses a1..a3 without defining them).
The wheels obey
:math:`m_{uf}\ddot z_{uf} = -F_f - k_{tf} x_3 - c_{tf}(x_7 - w_1)` (and the
same at the rear).

Where the seed's eq. (5) differs
--------------------------------
Entries written (row, column), 1-based, of A:

* (6, 7) and (6, 8): the seed has ``-a2 c_sf`` and ``-a3 c_sr``; the damper
  force depends on x5 - x7, so they are ``+a2 c_sf`` and ``+a3 c_sr`` (row 5
  has them right).
* (7, 3) and (8, 4): the seed has ``+k_t/m_u`` (and writes k_fr); a
  compressed tire pushes the wheel up, so ``-k_tf/m_uf`` and ``-k_tr/m_ur``.
* (7, 7) and (8, 8): the seed has ``+c_s/m_u``; the damper resists the wheel
  velocity, so ``-(c_sf + c_tf)/m_uf`` and ``-(c_sr + c_tr)/m_ur``.
* With tire damping (Table 2's b2, which the seed's equations omit), B1 gains
  ``c_tf/m_uf`` at (7, 1) and ``c_tr/m_ur`` at (8, 2).

B and B1 of the seed are otherwise right. These signs are confirmed by the
finite-difference linearisation of the MuJoCo model (:mod:`halfcar_mj.validate`).
"""

from __future__ import annotations

import control
import numpy as np
import scipy.linalg

from halfcar_mj.errors import ParameterError
from halfcar_mj.params import VehicleParams

#: Names of the Table 1 states, in order.
STATE_NAMES: tuple[str, ...] = ("x1", "x2", "x3", "x4", "x5", "x6", "x7", "x8")
#: Names of the control inputs.
INPUT_NAMES: tuple[str, ...] = ("u_f", "u_r")
#: Names of the road-velocity disturbances.
DISTURBANCE_NAMES: tuple[str, ...] = ("w_f", "w_r")
#: Outputs of :func:`statespace`, with units.
OUTPUT_NAMES: tuple[str, ...] = (
    "z_c_acc",
    "phi_acc",
    "travel_f",
    "travel_r",
    "tire_defl_f",
    "tire_defl_r",
    "dyn_tire_load_f",
    "dyn_tire_load_r",
)
OUTPUT_UNITS: dict[str, str] = {
    "z_c_acc": "m/s^2",
    "phi_acc": "rad/s^2",
    "travel_f": "m",
    "travel_r": "m",
    "tire_defl_f": "m",
    "tire_defl_r": "m",
    "dyn_tire_load_f": "N",
    "dyn_tire_load_r": "N",
}


def _coefficients(p: VehicleParams) -> tuple[float, float, float]:
    a1 = 1.0 / p.body_mass + p.cg_to_front**2 / p.pitch_inertia
    a2 = 1.0 / p.body_mass - p.cg_to_front * p.cg_to_rear / p.pitch_inertia
    a3 = 1.0 / p.body_mass + p.cg_to_rear**2 / p.pitch_inertia
    return a1, a2, a3


def matrices(params: VehicleParams | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Continuous-time state-space matrices of the half-car.

    Parameters
    ----------
    params : VehicleParams, optional
        Vehicle parameters; the seed's Table 2 when omitted.

    Returns
    -------
    A : numpy.ndarray, shape (8, 8)
        State matrix (1/s, 1/s^2 and N-free mixes as the states dictate).
    B : numpy.ndarray, shape (8, 2)
        Input matrix for u = [u_f, u_r] in N.
    B1 : numpy.ndarray, shape (8, 2)
        Disturbance matrix for w = [dz_rf/dt, dz_rr/dt] in m/s.

    Notes
    -----
    dx/dt = A x + B u + B1 w, states in the order of the seed's Table 1 (see
    the module docstring for the derivation and the entries where the seed's
    eq. (5) is wrong).
    """
    p = VehicleParams() if params is None else params
    a1, a2, a3 = _coefficients(p)
    ksf, ksr = p.front_spring_stiffness, p.rear_spring_stiffness
    csf, csr = p.front_damping, p.rear_damping
    ktf, ktr = p.front_tire_stiffness, p.rear_tire_stiffness
    ctf, ctr = p.front_tire_damping, p.rear_tire_damping
    muf, mur = p.front_unsprung_mass, p.rear_unsprung_mass

    A = np.zeros((8, 8))
    # Kinematics: x1' = x5 - x7, x2' = x6 - x8, x3' = x7 - w1, x4' = x8 - w2.
    A[0, 4], A[0, 6] = 1.0, -1.0
    A[1, 5], A[1, 7] = 1.0, -1.0
    A[2, 6] = 1.0
    A[3, 7] = 1.0
    # Body corners: z_sf'' = a1 F_f + a2 F_r, z_sr'' = a2 F_f + a3 F_r.
    for row, (gf, gr) in ((4, (a1, a2)), (5, (a2, a3))):
        A[row, 0] = -gf * ksf
        A[row, 1] = -gr * ksr
        A[row, 4] = -gf * csf
        A[row, 5] = -gr * csr
        A[row, 6] = gf * csf
        A[row, 7] = gr * csr
    # Wheels: m_u z_u'' = k_s x_s + c_s (z_s' - z_u') - k_t x_t - c_t (z_u' - w) - u.
    A[6, 0] = ksf / muf
    A[6, 2] = -ktf / muf
    A[6, 4] = csf / muf
    A[6, 6] = -(csf + ctf) / muf
    A[7, 1] = ksr / mur
    A[7, 3] = -ktr / mur
    A[7, 5] = csr / mur
    A[7, 7] = -(csr + ctr) / mur

    B = np.zeros((8, 2))
    B[4] = (a1, a2)
    B[5] = (a2, a3)
    B[6, 0] = -1.0 / muf
    B[7, 1] = -1.0 / mur

    B1 = np.zeros((8, 2))
    B1[2, 0] = -1.0
    B1[3, 1] = -1.0
    B1[6, 0] = ctf / muf
    B1[7, 1] = ctr / mur
    return A, B, B1


def joint_maps(params: VehicleParams | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Linear maps from joint coordinates to the Table 1 states.

    With q = [z_c, phi, z_uf, z_ur] (the MuJoCo joints ``body_z``,
    ``body_pitch``, ``front_wheel_z``, ``rear_wheel_z``) and road heights
    r = [z_rf, z_rr]:

    x[0:4] = P q - [0, 0, z_rf, z_rr],   x[4:8] = V dq/dt.

    Parameters
    ----------
    params : VehicleParams, optional
        Vehicle parameters (only l1, l2 enter); the seed's Table 2 when omitted.

    Returns
    -------
    P, V : numpy.ndarray, shape (4, 4)
        Position and velocity maps (eq. 1).
    """
    p = VehicleParams() if params is None else params
    l1, l2 = p.cg_to_front, p.cg_to_rear
    P = np.array(
        [[1.0, -l1, -1.0, 0.0], [1.0, l2, 0.0, -1.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
    )
    V = np.array(
        [[1.0, -l1, 0.0, 0.0], [1.0, l2, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
    )
    return P, V


def output_matrices(
    params: VehicleParams | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Output equations y = C x + D [u; w] for :data:`OUTPUT_NAMES`.

    Parameters
    ----------
    params : VehicleParams, optional
        Vehicle parameters; the seed's Table 2 when omitted.

    Returns
    -------
    C : numpy.ndarray, shape (8, 8)
    D : numpy.ndarray, shape (8, 4)
        Columns: u_f, u_r, w_f, w_r.

    Notes
    -----
    Body and pitch accelerations follow eq. (3); travel is x1, x2; tire
    deflection x3, x4; the dynamic tire load (compression positive) is
    -k_t x3 - c_t (x7 - w).
    """
    p = VehicleParams() if params is None else params
    ms, inertia = p.body_mass, p.pitch_inertia
    l1, l2 = p.cg_to_front, p.cg_to_rear
    # Suspension forces on the body as rows over [x | u].
    ff = np.zeros(10)
    fr = np.zeros(10)
    ff[[0, 4, 6, 8]] = (-p.front_spring_stiffness, -p.front_damping, p.front_damping, 1.0)
    fr[[1, 5, 7, 9]] = (-p.rear_spring_stiffness, -p.rear_damping, p.rear_damping, 1.0)
    C = np.zeros((8, 8))
    D = np.zeros((8, 4))
    zacc = (ff + fr) / ms
    pacc = (-l1 * ff + l2 * fr) / inertia
    C[0], D[0, :2] = zacc[:8], zacc[8:]
    C[1], D[1, :2] = pacc[:8], pacc[8:]
    C[2, 0] = C[3, 1] = C[4, 2] = C[5, 3] = 1.0
    C[6, 2], C[6, 6], D[6, 2] = -p.front_tire_stiffness, -p.front_tire_damping, p.front_tire_damping
    C[7, 3], C[7, 7], D[7, 3] = -p.rear_tire_stiffness, -p.rear_tire_damping, p.rear_tire_damping
    return C, D


def statespace(params: VehicleParams | None = None) -> control.StateSpace:
    """The model as a :class:`control.StateSpace` with named signals.

    Inputs are ``u_f, u_r`` (N) and ``w_f, w_r`` (road velocity, m/s); outputs
    are :data:`OUTPUT_NAMES` (units in :data:`OUTPUT_UNITS`).

    Parameters
    ----------
    params : VehicleParams, optional
        Vehicle parameters; the seed's Table 2 when omitted.
    """
    A, B, B1 = matrices(params)
    C, D = output_matrices(params)
    return control.ss(
        A,
        np.hstack([B, B1]),
        C,
        D,
        inputs=list(INPUT_NAMES + DISTURBANCE_NAMES),
        outputs=list(OUTPUT_NAMES),
        states=list(STATE_NAMES),
        name="halfcar",
    )


def frequency_response(
    A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, freqs_hz: np.ndarray
) -> np.ndarray:
    """Complex response C (j w I - A)^-1 B + D evaluated directly (no polynomials).

    Parameters
    ----------
    freqs_hz : numpy.ndarray, shape (F,)
        Frequencies in Hz.

    Returns
    -------
    numpy.ndarray, shape (F, n_outputs, n_inputs), complex
    """
    n = A.shape[0]
    out = np.empty((len(freqs_hz), C.shape[0], B.shape[1]), dtype=complex)
    for i, f in enumerate(np.asarray(freqs_hz, dtype=float)):
        out[i] = C @ np.linalg.solve(2j * np.pi * f * np.eye(n) - A, B) + D
    return out


#: Discretisations known to :func:`discretize`.
DISCRETIZATIONS: tuple[str, ...] = ("euler", "zoh")


def discretize(
    A: np.ndarray, B: np.ndarray, dt: float, method: str = "euler"
) -> tuple[np.ndarray, np.ndarray]:
    """Discretise dx/dt = A x + B u the way a MuJoCo integrator steps it.

    The states must be ordered positions first (x1..x4), velocities second
    (x5..x8), with position rates depending on velocities only (true for the
    half-car: rows 1-4 of A have no position entries).

    Parameters
    ----------
    A : numpy.ndarray, shape (8, 8)
    B : numpy.ndarray, shape (8, m)
    dt : float
        Time step (s), > 0.
    method : {"euler", "zoh"}
        ``"euler"``: MuJoCo's Euler integrator, semi-implicit (the model has no
        joint damping, the only term MuJoCo's Euler treats implicitly):
        v+ = v + dt a(x, u), q+ = q + dt v+.
        ``"zoh"``: the exact zero-order-hold map expm(A dt).

    Returns
    -------
    Ad, Bd : numpy.ndarray
        x[k+1] = Ad x[k] + Bd u[k].
    """
    if method not in DISCRETIZATIONS:
        raise ParameterError(f"method must be one of {DISCRETIZATIONS}, got {method!r}")
    if not (np.isfinite(dt) and dt > 0):
        raise ParameterError(f"dt must be a finite number > 0 s, got {dt!r}")
    n = A.shape[0]
    m = B.shape[1]
    if method == "zoh":
        big = np.zeros((n + m, n + m))
        big[:n, :n], big[:n, n:] = A, B
        e = scipy.linalg.expm(big * dt)
        return e[:n, :n], e[:n, n:]
    h = n // 2
    if np.any(A[:h, :h]):
        raise ParameterError("A must have no position-to-position-rate entries (rows 1-4)")
    a_pv = A[:h, h:]
    # Velocity update: dv = dt * (A_v x + B_v u)
    dv_x = dt * A[h:, :]
    dv_u = dt * B[h:, :]
    Ad = np.zeros((n, n))
    Bd = np.zeros((n, m))
    Ad[h:] = dv_x
    Ad[h:, h:] += np.eye(h)
    Bd[h:] = dv_u
    # Position update with the new velocity: p+ = p + dt A_pv v+
    Ad[:h] = dt * a_pv @ Ad[h:]
    Ad[:h, :h] += np.eye(h)
    Bd[:h] = dt * a_pv @ Bd[h:]
    return Ad, Bd
