r"""LQR full-state feedback designed on the analytic model (seed eqs. 16-19).

The gain comes from :func:`control.lqr` on the analytic (A, B) with Bryson's
weights (eq. 17): Q = diag(1/x_max^2), R = diag(1/u_max^2). The seed's eq. (16)
has a terminal weight H; over an infinite horizon it drops out and the
algebraic Riccati equation (19) gives the stationary gain, which is what the
seed solves with MATLAB's ``care``.

Default bounds (Bryson's "largest acceptable value" of each state):

=====  ========  =====  ==============================================
state  x_max     unit   why
=====  ========  =====  ==============================================
x1,x2  0.05      m      suspension travel of a passenger car, +-5 cm
x3,x4  0.01      m      tire deflection, 1 cm keeps the load variation
x5,x6  0.1       m/s    body-corner velocity: the comfort target
x7,x8  1.0       m/s    wheel velocity: only loosely penalised
u      3000      N      actuator force limit (= the ctrlrange)
=====  ========  =====  ==============================================
"""

from __future__ import annotations

import control
import numpy as np

from halfcar_mj.analytic import matrices
from halfcar_mj.controllers.base import OBS_SIZE, LinearFeedback
from halfcar_mj.errors import ParameterError
from halfcar_mj.params import VehicleParams

#: Default Bryson bounds on the Table 1 states (m, m, m, m, m/s, m/s, m/s, m/s).
DEFAULT_X_MAX: tuple[float, ...] = (0.05, 0.05, 0.01, 0.01, 0.1, 0.1, 1.0, 1.0)
#: Default Bryson bounds on the forces (N).
DEFAULT_U_MAX: tuple[float, float] = (3000.0, 3000.0)


def _bounds(name: str, value, n: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ParameterError(f"{name} must have shape ({n},), found {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ParameterError(f"{name} must be finite and > 0 in every entry, got {arr.tolist()}")
    return arr


def bryson_weights(
    x_max=DEFAULT_X_MAX, u_max=DEFAULT_U_MAX
) -> tuple[np.ndarray, np.ndarray]:
    """Q = diag(1/x_max^2) (8x8) and R = diag(1/u_max^2) (2x2), the seed's eq. (17).

    Parameters
    ----------
    x_max : float or sequence of 8 floats
        Largest acceptable value of each Table 1 state (m, m/s).
    u_max : float or sequence of 2 floats
        Largest acceptable force of each actuator (N).

    Raises
    ------
    ParameterError
        If a bound is not finite and > 0, or the shapes are wrong.
    """
    xm = _bounds("x_max", x_max, 8)
    um = _bounds("u_max", u_max, 2)
    return np.diag(1.0 / xm**2), np.diag(1.0 / um**2)


class LQR(LinearFeedback):
    """Infinite-horizon LQR on the analytic half-car, u = -K x.

    Parameters
    ----------
    params : VehicleParams, optional
        Plant the gain is designed for (seed Table 2 when omitted).
    x_max : sequence of 8 floats, optional
        Bryson bounds of the Table 1 states (see the module table).
    u_max : sequence of 2 floats, optional
        Bryson bounds of the forces in N.
    Q, R : numpy.ndarray, optional
        Explicit weights; override ``x_max`` / ``u_max``. Q must be symmetric
        positive semi-definite (8x8), R symmetric positive definite (2x2).

    Attributes
    ----------
    K : numpy.ndarray, shape (2, 8)
        State feedback gain (N/m, N s/m).
    Q, R : numpy.ndarray
        The weights used.
    S : numpy.ndarray, shape (8, 8)
        Riccati solution; the optimal cost from x0 is x0' S x0.
    poles : numpy.ndarray, shape (8,)
        Closed-loop eigenvalues of A - B K (1/s).
    """

    name = "lqr"

    def __init__(
        self,
        params: VehicleParams | None = None,
        x_max=DEFAULT_X_MAX,
        u_max=DEFAULT_U_MAX,
        Q: np.ndarray | None = None,
        R: np.ndarray | None = None,
    ) -> None:
        self.params = VehicleParams() if params is None else params
        Qb, Rb = bryson_weights(x_max, u_max)
        self.x_max = tuple(float(v) for v in _bounds("x_max", x_max, 8))
        self.u_max = tuple(float(v) for v in _bounds("u_max", u_max, 2))
        self.Q = _check_weight("Q", Qb if Q is None else Q, 8, definite=False)
        self.R = _check_weight("R", Rb if R is None else R, 2, definite=True)
        A, B, _ = matrices(self.params)
        self.A, self.B = A, B
        if np.linalg.matrix_rank(control.ctrb(A, B)) < 8:
            # Uncontrollable modes must at least be stable (stabilisable pair).
            eig = np.linalg.eigvals(A)
            if np.any(eig.real >= 0):
                raise ParameterError("(A, B) is not stabilisable for these parameters")
        try:
            K, S, poles = control.lqr(A, B, self.Q, self.R)
        except (ValueError, np.linalg.LinAlgError, control.ControlArgument) as exc:
            raise ParameterError(f"LQR design failed: {str(exc).splitlines()[0]}") from None
        self.K = np.asarray(K, dtype=float)
        self.S = np.asarray(S, dtype=float)
        self.poles = np.asarray(poles)
        gain = np.zeros((2, OBS_SIZE))
        gain[:, :8] = self.K
        self._set_gain(gain)

    def settings(self) -> dict:
        return {
            "x_max": list(self.x_max),
            "u_max": list(self.u_max),
            "K": self.K.tolist(),
            "poles_real": self.poles.real.tolist(),
            "poles_imag": self.poles.imag.tolist(),
        }


def _check_weight(name: str, W, n: int, definite: bool) -> np.ndarray:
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
