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

import functools
from typing import TYPE_CHECKING

import numpy as np

from halfcar_mj.errors import ParameterError
from halfcar_mj.params import params_or_default
from halfcar_mj.vehicles import Layout, layout, suffixed

if TYPE_CHECKING:  # python-control is imported where it is used (~1 s to import)
    import control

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


def _layout(params) -> Layout:
    if isinstance(params, Layout):  # already made (the linear engine plans many cars)
        return params
    return layout(params_or_default(params))


def joint_model(params=None) -> tuple[np.ndarray, ...]:
    """The linear model in joint coordinates, X = [q, q'] (see :mod:`halfcar_mj.vehicles`).

    Parameters
    ----------
    params : vehicle parameters, optional
        Any of :mod:`halfcar_mj.params`' classes (the seed's pitch car when omitted).

    Returns
    -------
    Aq (2nq x 2nq), Bq (2nq x n_c), Ez (2nq x n_c), Ev (2nq x n_c)
        dX/dt = Aq X + Bq u + Ez z_r + Ev z_r' (road height and velocity under
        each wheel).
    """
    L = _layout(params)
    nq, n = L.nq, L.n_corners
    M_inv = np.linalg.inv(L.mass_matrix())
    K, C = L.stiffness_damping()
    kt = np.diag([c.tire_stiffness for c in L.corners])
    ct = np.diag([c.tire_damping for c in L.corners])
    Aq = np.zeros((2 * nq, 2 * nq))
    Aq[:nq, nq:] = np.eye(nq)
    Aq[nq:, :nq] = -M_inv @ K
    Aq[nq:, nq:] = -M_inv @ C
    Bq = np.zeros((2 * nq, n))
    Bq[nq:] = M_inv @ L.S.T
    Ez = np.zeros((2 * nq, n))
    Ez[nq:] = M_inv @ L.W.T @ kt
    Ev = np.zeros((2 * nq, n))
    Ev[nq:] = M_inv @ L.W.T @ ct
    return Aq, Bq, Ez, Ev


def state_transform(params=None) -> tuple[np.ndarray, np.ndarray]:
    """T, Rz with the state x = T X - Rz z_r (X = [q, q'], z_r the road heights).

    Parameters
    ----------
    params : vehicle parameters, optional
    """
    import scipy.linalg  # lazy: scipy.linalg is heavy and few callers need it

    L = _layout(params)
    P, V = L.state_maps()
    T = scipy.linalg.block_diag(P, V)
    Rz = np.vstack([L.road_map(), np.zeros((L.nq, L.n_corners))])
    return T, Rz


def matrices(params=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Continuous-time state-space matrices of any vehicle: dx/dt = A x + B u + B1 w.

    Parameters
    ----------
    params : vehicle parameters, optional
        :class:`~halfcar_mj.params.QuarterCarParams`, :class:`VehicleParams`
        (the pitch car; the seed's Table 2 when omitted),
        :class:`~halfcar_mj.params.RollCarParams` or
        :class:`~halfcar_mj.params.FullCarParams`.

    Returns
    -------
    A : numpy.ndarray, shape (n, n)
        State matrix (n = 4, 8, 8, 14).
    B : numpy.ndarray, shape (n, n_c)
        Input matrix for the actuator forces in N (one per corner).
    B1 : numpy.ndarray
        Disturbance matrix: (n, n_c) for the road velocities under the wheels
        (m/s) for the quarter, pitch and roll cars; (n, 2 n_c) for
        w = [z_r, z_r'] (m, m/s) for the full car.

    Notes
    -----
    States: quarter car [z_s - z_u, z_u - z_r, z_s', z_u']; pitch car the seed's
    Table 1 (module docstring, where eq. (5)'s sign errors are listed); roll car
    the same layout with left/right for front/rear; full car [q, q'] with
    q = (z_c, pitch, roll, z_FL, z_FR, z_RL, z_RR). Every vehicle is one
    mechanism (:mod:`halfcar_mj.vehicles`), mapped to its state by
    :func:`state_transform`; the road-height term of the relative states
    cancels exactly (a car on a raised road is in equilibrium), which is
    checked here to rounding.
    """
    L = _layout(params)
    Aq, Bq, Ez, Ev = joint_model(L.params)
    T, Rz = state_transform(L.params)
    T_inv = np.linalg.inv(T)
    A = T @ Aq @ T_inv
    B = T @ Bq
    if not L.relative_state:
        return A, B, np.hstack([Ez, Ev])
    height = A @ Rz + T @ Ez
    scale = max(np.abs(T @ Ez).max(), 1.0)
    if np.abs(height).max() > 1e-9 * scale:  # pragma: no cover (a derivation error)
        raise AssertionError(f"road height does not cancel: {np.abs(height).max():.3g}")
    return A, B, T @ Ev - Rz


def joint_maps(params=None) -> tuple[np.ndarray, np.ndarray]:
    """Linear maps from joint coordinates to the state.

    With q the MuJoCo joints in :attr:`Layout.joints` order (pitch car:
    ``body_z``, ``body_pitch``, ``front_wheel_z``, ``rear_wheel_z``) and road
    heights r under the wheels: x[:nq] = P q - R r, x[nq:] = V dq/dt
    (R = :meth:`Layout.road_map`; zero for the full car, whose state is [q, q']).

    Parameters
    ----------
    params : vehicle parameters, optional
        The seed's Table 2 when omitted.

    Returns
    -------
    P, V : numpy.ndarray, shape (nq, nq)
        Position and velocity maps (for the pitch car, eq. 1).
    """
    return _layout(params).state_maps()


def output_names(params=None) -> tuple[str, ...]:
    """Names of :func:`output_matrices`' outputs for a vehicle (units in :func:`output_unit`).

    Parameters
    ----------
    params : vehicle parameters, optional
    """
    L = _layout(params)
    names = ["body_acc"]
    if L.has_pitch:
        names.append("pitch_acc")
    if L.has_roll:
        names.append("roll_acc")
    for block in ("travel", "tire_deflection", "tire_load", "body_vel", "wheel_vel"):
        names += [suffixed(block, c.name) for c in L.corners]
    return tuple(names)


def output_unit(name: str) -> str:
    """Unit of an output of :func:`output_names`.

    Parameters
    ----------
    name : str
        An output name.
    """
    if name == "body_acc":
        return "m/s^2"
    if name in ("pitch_acc", "roll_acc"):
        return "rad/s^2"
    if "tire_load" in name:
        return "N"
    return "m/s" if "vel" in name else "m"


def output_matrices(params=None) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[str, ...]]:
    """Named outputs y = C x + D u + D1 w of any vehicle.

    Outputs (:func:`output_names`): body vertical acceleration at the CG
    (m/s^2), pitch and roll acceleration where the vehicle has them (rad/s^2),
    then per corner the suspension travel z_s - z_u (m), tire deflection
    z_u - z_r (m), dynamic tire load (N, compression positive, static load
    excluded: -k_t (z_u - z_r) - c_t (z_u' - z_r')), body-corner velocity and
    wheel velocity (m/s).

    Parameters
    ----------
    params : vehicle parameters, optional
        The seed's Table 2 when omitted.

    Returns
    -------
    C, D, D1 : numpy.ndarray
        Shapes (ny, n), (ny, n_c) and (ny, n_w), n_w the columns of B1.
    names : tuple of str
    """
    L = _layout(params)
    nq, n, nb = L.nq, L.n_corners, L.n_body
    Aq, Bq, Ez, Ev = joint_model(L.params)
    kt = np.diag([c.tire_stiffness for c in L.corners])
    ct = np.diag([c.tire_damping for c in L.corners])
    Z = np.zeros
    # Every output as rows over X = [q, q'], u, z_r, z_r' (joint coordinates).
    qp = np.hstack([np.eye(nq), Z((nq, nq))])   # q from X
    qv = np.hstack([Z((nq, nq)), np.eye(nq)])   # q' from X
    blocks = [
        (Aq[nq:nq + nb], Bq[nq:nq + nb], Ez[nq:nq + nb], Ev[nq:nq + nb]),  # body accelerations
        (L.S @ qp, Z((n, n)), Z((n, n)), Z((n, n))),                      # travel
        (L.W @ qp, Z((n, n)), -np.eye(n), Z((n, n))),                      # tire deflection
        (-kt @ L.W @ qp - ct @ L.W @ qv, Z((n, n)), kt, ct),              # dynamic tire load
        (L.G @ qv[:nb], Z((n, n)), Z((n, n)), Z((n, n))),                  # body-corner velocity
        (L.W @ qv, Z((n, n)), Z((n, n)), Z((n, n))),                       # wheel velocity
    ]
    Ox, Ou, Oz, Ov = (np.vstack(col) for col in zip(*blocks))
    T, Rz = state_transform(L.params)
    T_inv = np.linalg.inv(T)
    C = Ox @ T_inv
    height = C @ Rz + Oz
    if not L.relative_state:
        return C, Ou, np.hstack([height, Ov]), output_names(L.params)
    if np.abs(height).max() > 1e-9 * max(np.abs(Oz).max(), 1.0):  # pragma: no cover
        raise AssertionError("road height does not cancel in the outputs")
    return C, Ou, Ov, output_names(L.params)


def equilibrium_map(params=None) -> np.ndarray:
    """E (n x n_c): the static equilibrium state on road heights z_r is x_eq = E z_r.

    Zero for the quarter, pitch and roll cars (statically determinate: their
    relative state is 0 on any road); for the full car (four supports, three
    body dofs) the equilibrium pose follows the road, q_eq = K^-1 W' K_t z_r.
    A regulator of the full car regulates x - E z_r. The result is cached per
    parameters and read-only.

    Parameters
    ----------
    params : vehicle parameters, optional
    """
    return _equilibrium_map(_layout(params).params)


@functools.lru_cache(maxsize=256)
def _equilibrium_map(params) -> np.ndarray:
    L = _layout(params)
    K, _ = L.stiffness_damping()
    kt = np.diag([c.tire_stiffness for c in L.corners])
    q_eq = np.linalg.solve(K, L.W.T @ kt)
    T, Rz = state_transform(L.params)
    E = T[:, :L.nq] @ q_eq - Rz
    if L.relative_state:
        if np.abs(E).max() > 1e-9:  # pragma: no cover (a derivation error)
            raise AssertionError("a statically determinate vehicle must have E = 0")
        E = np.zeros_like(E)
    E.flags.writeable = False
    return E


def cost_matrix(params=None) -> np.ndarray:
    """C_e: the cost vector e (:data:`halfcar_mj.cost.COST_BLOCKS`) from the state.

    e = [travel, tire deflection, corner velocity, wheel velocity], each block
    one entry per corner, with the road at zero (the regulator's reference).

    For the quarter, pitch and roll cars e is the state itself (C_e = I); the
    full car's state is [q, q'] (14) and e has 16 entries.

    Parameters
    ----------
    params : vehicle parameters, optional
    """
    L = _layout(params)
    if L.relative_state:
        return np.eye(L.n_states)
    nq = L.nq
    Z = np.zeros((L.n_corners, nq))
    return np.vstack([
        np.hstack([L.S, Z]), np.hstack([L.W, Z]),
        np.hstack([Z, np.hstack([L.G, np.zeros((L.n_corners, L.n_corners))])]),
        np.hstack([Z, L.W]),
    ])


def statespace(params=None) -> control.StateSpace:
    """The model as a :class:`control.StateSpace` with named signals.

    Inputs are the actuator forces (N, named after the MuJoCo actuators) and
    the road inputs (``w_<corner>`` road velocity in m/s; for the full car
    ``zr_<corner>`` height in m then ``w_<corner>``); outputs are
    :func:`output_names` (units from :func:`output_unit`).

    Parameters
    ----------
    params : vehicle parameters, optional
        The seed's Table 2 when omitted.
    """
    import control  # lazy: python-control costs ~1 s to import

    L = _layout(params)
    A, B, B1 = matrices(L.params)
    C, D, D1, names = output_matrices(L.params)
    road = [f"w_{c.name}" if c.name else "w" for c in L.corners]
    if not L.relative_state:
        road = [f"zr_{c.name}" for c in L.corners] + road
    return control.ss(A, np.hstack([B, B1]), C, np.hstack([D, D1]),
                      inputs=list(L.actuator_names) + road, outputs=list(names),
                      states=list(L.state_names), name=L.vehicle)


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
        import scipy.linalg  # lazy: scipy.linalg is heavy and few callers need it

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


def euler_map(params=None, dt: float = 0.001,
              actuator_lag: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    r"""MuJoCo's Euler step of the joint model (:func:`joint_model`), exactly.

    MuJoCo's Euler integrator is semi-implicit (the model has no joint
    damping, the only term it treats implicitly): with the accelerations
    :math:`a_k = A_v X_k + B_v f_k + E_z z_k + E_v \dot z_k` (``Aq``, ``Bq``,
    ``Ez``, ``Ev`` rows nq..2nq of :func:`joint_model`, f_k the actuator force)

    .. math::
        v_{k+1} = v_k + h\, a_k, \qquad q_{k+1} = q_k + h\, v_{k+1}.

    Without lag the force is the (clipped) command, f_k = c_k. With a lag tau
    (``dyntype`` ``filterexact``) the force is the actuator state,
    f_k = s_k, and :math:`s_{k+1} = e^{-h/\tau} s_k + (1 - e^{-h/\tau}) c_k`.
    The state is X = [q, v] (joints in :attr:`Layout.joints` order), plus s when
    tau > 0: this is the map ``mujoco.mjd_transitionFD`` returns for the
    joint-geometry model (:class:`halfcar_mj.model.ModelOptions`), with the
    tangent coordinates permuted to that joint order.

    Parameters
    ----------
    params : vehicle parameters, optional
        Any class of :mod:`halfcar_mj.params` (the seed's pitch car when omitted).
    dt : float
        Physics step h in s, > 0.
    actuator_lag : float
        Actuator time constant tau in s, >= 0 (0: no actuator state).

    Returns
    -------
    Ad : numpy.ndarray, shape (nx, nx)
        nx = 2 nq (+ n_c with a lag).
    Bc, Bz, Bv : numpy.ndarray, shape (nx, n_c)
        Inputs: the command c in N, the road height z_r in m and its rate in m/s
        under each wheel; X_{k+1} = Ad X_k + Bc c_k + Bz z_k + Bv z'_k.
    """
    if not (np.isfinite(dt) and dt > 0):
        raise ParameterError(f"dt must be a finite number > 0 s, got {dt!r}")
    if not (np.isfinite(actuator_lag) and actuator_lag >= 0):
        raise ParameterError(f"actuator_lag must be a finite number >= 0 s, got {actuator_lag!r}")
    L = _layout(params)
    nq, n = L.nq, L.n_corners
    Aq, Bq, Ez, Ev = joint_model(L.params)
    lag = actuator_lag > 0
    nx = 2 * nq + (n if lag else 0)
    # rows of the accelerations over [X (, s)] and the inputs
    acc = np.zeros((nq, nx))
    acc[:, :2 * nq] = Aq[nq:]
    Ac = np.zeros((nq, n)) if lag else Bq[nq:].copy()
    if lag:
        acc[:, 2 * nq:] = Bq[nq:]
    Ad = np.zeros((nx, nx))
    Bc, Bz, Bv = (np.zeros((nx, n)) for _ in range(3))
    Ad[nq:2 * nq] = dt * acc
    Ad[nq:2 * nq, nq:2 * nq] += np.eye(nq)
    Bc[nq:2 * nq], Bz[nq:2 * nq], Bv[nq:2 * nq] = dt * Ac, dt * Ez[nq:], dt * Ev[nq:]
    Ad[:nq] = dt * Ad[nq:2 * nq]
    Ad[:nq, :nq] += np.eye(nq)
    Bc[:nq], Bz[:nq], Bv[:nq] = dt * Bc[nq:2 * nq], dt * Bz[nq:2 * nq], dt * Bv[nq:2 * nq]
    if lag:
        decay = float(np.exp(-dt / actuator_lag))
        Ad[2 * nq:, 2 * nq:] = decay * np.eye(n)
        Bc[2 * nq:] = (1.0 - decay) * np.eye(n)
    return Ad, Bc, Bz, Bv
