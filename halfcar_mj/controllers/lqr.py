r"""LQR full-state feedback designed on the analytic model (seed eqs. 16-19), any vehicle.

The gain comes from :func:`control.lqr` on the analytic (A, B) with Bryson's
weights (eq. 17) on the cost vector e (:func:`halfcar_mj.analytic.cost_matrix`):
Q = C_e' diag(1/e_max^2) C_e, R = diag(1/u_max^2). For the quarter, pitch and
roll cars e is the state, so Q = diag(1/x_max^2). The seed's eq. (16) has a
terminal weight H; over an infinite horizon it drops out and the algebraic
Riccati equation (19) gives the stationary gain, which is what the seed solves
with MATLAB's ``care``.

Default bounds (Bryson's "largest acceptable value"), the same at every corner:

=====================  ========  =====  ==============================================
block of e             e_max     unit   why
=====================  ========  =====  ==============================================
suspension travel      0.05      m      suspension travel of a passenger car, +-5 cm
tire deflection        0.01      m      tire deflection, 1 cm keeps the load variation
body-corner velocity   0.1       m/s    the comfort target
wheel velocity         1.0       m/s    only loosely penalised
u                      3000      N      actuator force limit (= the ctrlrange)
=====================  ========  =====  ==============================================

For the pitch car these are the Table 1 bounds (0.05, 0.05, 0.01, 0.01, 0.1,
0.1, 1, 1).
"""

from __future__ import annotations

import numpy as np

from halfcar_mj import cost
from halfcar_mj._names import VEHICLES
from halfcar_mj.analytic import cost_matrix, equilibrium_map, matrices
from halfcar_mj.controllers.base import LinearFeedback, obs_layout
from halfcar_mj.errors import ParameterError
from halfcar_mj.params import params_or_default
from halfcar_mj.vehicles import layout

#: Default Bryson bounds on the pitch car's Table 1 states (m, m, m, m, m/s, m/s, m/s, m/s).
DEFAULT_X_MAX: tuple[float, ...] = tuple(np.repeat(cost.DEFAULT_X_MAX, 2))
#: Default Bryson bounds on the pitch car's two forces (N).
DEFAULT_U_MAX: tuple[float, float] = (cost.DEFAULT_U_MAX, cost.DEFAULT_U_MAX)


def bryson_weights(x_max=DEFAULT_X_MAX, u_max=DEFAULT_U_MAX) -> tuple[np.ndarray, np.ndarray]:
    """The pitch car's Q = diag(1/x_max^2) (8x8) and R = diag(1/u_max^2) (2x2), eq. (17).

    A shortcut for :func:`halfcar_mj.cost.bryson_weights` with two corners.

    Parameters
    ----------
    x_max : sequence of 4 or 8 floats
        Largest acceptable value of each Table 1 state (m, m/s).
    u_max : float or sequence of 2 floats
        Largest acceptable force of each actuator (N).
    """
    return cost.bryson_weights(2, x_max, u_max)


class LQR(LinearFeedback):
    """Infinite-horizon LQR on the analytic model of any vehicle, u = -K (x - E z_r).

    E z_r is the static equilibrium state on the road heights under the wheels
    (:func:`~halfcar_mj.analytic.equilibrium_map`): zero for the quarter, pitch
    and roll cars, the road-following pose for the full car.

    Parameters
    ----------
    params : vehicle parameters, optional
        Plant the gain is designed for (the seed's pitch car when omitted).
    x_max : sequence, optional
        Bryson bounds of the cost vector: 4 numbers (one per block, every
        corner; module table) or one per entry (:func:`halfcar_mj.cost.bryson_weights`).
    u_max : float or sequence, optional
        Bryson bounds of the forces in N (one, or one per actuator).
    Q, R : numpy.ndarray, optional
        Explicit weights on the state (n x n) and the forces; override
        ``x_max`` / ``u_max``. Q must be symmetric positive semi-definite, R
        symmetric positive definite.

    Attributes
    ----------
    K : numpy.ndarray, shape (n_c, n)
        State feedback gain (N/m, N s/m).
    Q, R : numpy.ndarray
        The weights used.
    S : numpy.ndarray, shape (n, n)
        Riccati solution; the optimal cost from x0 is x0' S x0.
    poles : numpy.ndarray, shape (n,)
        Closed-loop eigenvalues of A - B K (1/s).
    """

    name = "lqr"
    #: Vehicles the controller is designed for (every one: sizes from the Layout).
    vehicles: tuple[str, ...] = VEHICLES

    def __init__(
        self,
        params=None,
        x_max=cost.DEFAULT_X_MAX,
        u_max=cost.DEFAULT_U_MAX,
        Q: np.ndarray | None = None,
        R: np.ndarray | None = None,
    ) -> None:
        self.params = params_or_default(params)
        lay = layout(self.params)
        n, nc = lay.n_states, lay.n_corners
        W, Rb = cost.bryson_weights(nc, x_max, u_max)
        self.x_max = tuple(float(v) for v in 1.0 / np.sqrt(np.diag(W)))
        self.u_max = tuple(float(v) for v in 1.0 / np.sqrt(np.diag(Rb)))
        Qb = cost.state_weights(cost_matrix(self.params), W)
        Qb = 0.5 * (Qb + Qb.T)  # exactly symmetric (rounding in the products)
        self.Q = check_weight("Q", Qb if Q is None else Q, n, definite=False)
        self.R = check_weight("R", Rb if R is None else R, nc, definite=True)
        import control  # lazy: python-control costs ~1 s to import (only a design needs it)

        A, B, _ = matrices(self.params)
        self.A, self.B = A, B
        if np.linalg.matrix_rank(control.ctrb(A, B)) < n:
            # Uncontrollable modes must at least be stable (stabilisable pair).
            eig = np.linalg.eigvals(A)
            if np.any(eig.real >= 0):
                raise ParameterError("(A, B) is not stabilisable for these parameters")
        try:
            K, S, _ = control.lqr(A, B, self.Q, self.R)
        except (ValueError, np.linalg.LinAlgError, control.ControlArgument) as exc:
            raise ParameterError(f"LQR design failed: {str(exc).splitlines()[0]}") from None
        self.K = np.asarray(K, dtype=float)
        self.S = np.asarray(S, dtype=float)
        # Double precision (with slycot, control.lqr returns complex64 poles).
        self.poles = np.linalg.eigvals(A - B @ self.K)
        ol = obs_layout(self.params)
        gain = np.zeros((nc, ol.size))
        gain[:, ol.x] = self.K
        # u = -K (x - E z_r): regulate about the static equilibrium on the current road
        # (E = 0 except for the full car, whose state holds absolute positions).
        gain[:, ol.road_z] = -self.K @ equilibrium_map(self.params)
        self._set_gain(gain, self.params)

    def settings(self) -> dict:
        return {
            "x_max": list(self.x_max),
            "u_max": list(self.u_max),
            "K": self.K.tolist(),
            "poles_real": self.poles.real.tolist(),
            "poles_imag": self.poles.imag.tolist(),
        }


def check_weight(name: str, W, n: int, definite: bool) -> np.ndarray:
    """A weight matrix checked: shape (n, n), finite, symmetric, (semi-)definite.

    Parameters
    ----------
    name : str
        Its name in messages (``"Q"``, ``"R"``).
    W : array_like
        The matrix.
    n : int
        Expected size.
    definite : bool
        Positive definite (True) or semi-definite (False).

    Raises
    ------
    ParameterError
        Naming the shape or the smallest eigenvalue found.
    """
    W = np.asarray(W, dtype=float)
    if W.shape != (n, n):
        raise ParameterError(f"{name} must have shape ({n}, {n}), found {W.shape}")
    if not np.all(np.isfinite(W)) or not np.allclose(W, W.T):
        raise ParameterError(f"{name} must be finite and symmetric")
    eig = np.linalg.eigvalsh(W)
    if (definite and eig.min() <= 0) or (not definite and eig.min() < -1e-12 * max(1, eig.max())):
        rule = "positive definite" if definite else "positive semi-definite"
        raise ParameterError(f"{name} must be {rule}, smallest eigenvalue {eig.min():.3g}")
    return W
