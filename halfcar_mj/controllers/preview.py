r"""Discrete LQR with road preview (Tomizuka's optimal preview control).

Plant, sampled at the control period T (the MuJoCo Euler step held over
``control_every`` physics steps, :func:`halfcar_mj.analytic.discretize`):

.. math::
    x_{k+1} = \Phi x_k + \Gamma u_k + E w_k,

with w_k the road velocity under each wheel over [t_k, t_k + T), taken as
(z_r(t_k + T) - z_r(t_k))/T. For the cost :math:`\sum x_k' Q x_k + u_k' R u_k`
(Q, R of :func:`halfcar_mj.controllers.lqr.bryson_weights` unless given) and a
disturbance known over the next N samples and assumed zero beyond, dynamic
programming gives (P the discrete Riccati solution, G = (R + Gamma' P Gamma)^-1,
K = G Gamma' P Phi, A_c = Phi - Gamma K)

.. math::
    u_k = -K x_k - \sum_{j=0}^{N-1} K_j\, w_{k+j}, \qquad
    K_j = G\, \Gamma' (A_c')^{j} P E,

where entry i of w_{k+j} counts only while corner i sees that far ahead:
sample j is known at corner i when j T < tau_i, with

.. math::
    \tau_i = \min\left(\frac{L + \mathrm{rear}\,(x_{front} - x_i)}{V},\ T_{max}\right),

L the look-ahead sensor distance (``lookahead``, m), x_i the corner's
position along the car, ``rear`` the wheelbase preview switch (a rear wheel
meets the road the front wheel has crossed (x_front - x_i)/V earlier), V the
speed and T_max = ``max_preview``. With no preview (N = 0 at every corner)
the law is the plain discrete LQR u = -K x.

The road ahead is read from the loop's run context (:meth:`PreviewLQR.prepare`,
``ctx.road_z`` at every physics step); a controller with preview refuses to run
without it.
"""

from __future__ import annotations

import math

import numpy as np

from halfcar_mj._checks import boolean, integer, number
from halfcar_mj.analytic import discretize, matrices
from halfcar_mj.controllers.lqr import DEFAULT_U_MAX, DEFAULT_X_MAX, bryson_weights, check_weight
from halfcar_mj.errors import ParameterError, SimulationError


def held_euler(A, B, B1, dt: float, every: int):
    """MuJoCo's Euler step of dx/dt = A x + B u + B1 w, with u and w held over ``every`` steps.

    Parameters
    ----------
    A, B, B1 : numpy.ndarray
        Continuous model (positions first, velocities second; B has no entries
        in the position rows).
    dt : float
        Physics step in s.
    every : int
        Steps per control period.

    Returns
    -------
    Phi, Gamma, E : numpy.ndarray
        x[k+1] = Phi x[k] + Gamma u[k] + E w[k] over one control period.
    """
    h = A.shape[0] // 2
    if np.any(B[:h]):
        raise ParameterError("the force must not enter the position rows of B")
    m = B.shape[1]
    Ad, BE = discretize(A, np.hstack([B, B1]), dt, "euler")
    # discretize() takes B's position rows as zero; the road velocity enters the
    # tire deflections there: p+ = p + dt (A_pv v+ + B1_p w).
    BE[:h, m:] += dt * B1[:h]
    Phi = np.linalg.matrix_power(Ad, every)
    GE = sum(np.linalg.matrix_power(Ad, i) for i in range(every)) @ BE
    return Phi, GE[:, :m], GE[:, m:]


def preview_gains(Phi, Gamma, E, Q, R, n_preview: int):
    """Riccati feedback and preview feedforward gains of the discrete LQ problem.

    Parameters
    ----------
    Phi, Gamma, E : numpy.ndarray
        Discrete plant x+ = Phi x + Gamma u + E w.
    Q, R : numpy.ndarray
        State and input weights of sum x'Qx + u'Ru.
    n_preview : int
        Number N of previewed samples (>= 0).

    Returns
    -------
    K : numpy.ndarray, shape (n_u, n)
        Feedback gain (u = -K x - ...).
    Kw : numpy.ndarray, shape (N, n_u, n_w)
        Feedforward gain K_j on w_{k+j}.
    P : numpy.ndarray, shape (n, n)
        Riccati solution.
    """
    import control  # lazy: python-control costs ~1 s to import (only a design needs it)

    K, P, _ = control.dlqr(Phi, Gamma, Q, R)  # the discrete Riccati solution (SLICOT)
    K, P = np.asarray(K, dtype=float), np.asarray(P, dtype=float)
    G = np.linalg.inv(R + Gamma.T @ P @ Gamma)
    Ac = Phi - Gamma @ K
    Kw = np.empty((n_preview, Gamma.shape[1], E.shape[1]))
    M = P @ E
    GB = G @ Gamma.T
    for j in range(n_preview):
        Kw[j] = GB @ M
        M = Ac.T @ M
    return K, Kw, P


class PreviewLQR:
    """LQR with wheelbase and look-ahead road preview (pitch car).

    Parameters
    ----------
    params : VehicleParams, optional
        Plant the gains are designed for (seed Table 2 when omitted).
    lookahead : float
        Look-ahead sensor distance L in m ahead of the front wheel, >= 0 (default 0).
    rear_preview : bool
        Preview the rear wheel with the road the front wheel crossed (default True).
    max_preview : float
        Longest preview time T_max in s, >= 0 (default 0.5).
    x_max, u_max : sequence of floats
        Bryson bounds of the states and forces (as :class:`~halfcar_mj.controllers.LQR`).
    Q, R : numpy.ndarray, optional
        Explicit weights (override x_max / u_max).
    dt : float
        Physics time step in s the design assumes (0.001); :meth:`prepare`
        re-designs for the loop's.
    control_every : int
        Control period in physics steps (1); :meth:`prepare` re-designs for the loop's.

    Attributes
    ----------
    K : numpy.ndarray, shape (2, 8)
        Feedback gain.
    Kw : numpy.ndarray, shape (N, 2, 2)
        Feedforward gains on the previewed road velocities (N s/m).
    """

    name = "preview"

    def __init__(self, params=None, lookahead: float = 0.0, rear_preview: bool = True,
                 max_preview: float = 0.5, x_max=DEFAULT_X_MAX, u_max=DEFAULT_U_MAX,
                 Q=None, R=None, dt: float = 0.001, control_every: int = 1) -> None:
        from halfcar_mj.params import VehicleParams, params_or_default

        self.params = params_or_default(params)
        if not isinstance(self.params, VehicleParams):
            raise ParameterError(
                f"preview supports the pitch car (VehicleParams) only, got "
                f"{type(self.params).__name__}")
        self.lookahead = number("lookahead", lookahead, "m", low=0.0)
        self.rear_preview = boolean("rear_preview", rear_preview)
        self.max_preview = number("max_preview", max_preview, "s", low=0.0)
        Qb, Rb = bryson_weights(x_max, u_max)
        self.Q = check_weight("Q", Qb if Q is None else Q, 8, definite=False)
        self.R = check_weight("R", Rb if R is None else R, 2, definite=True)
        self.A, self.B, self.B1 = matrices(self.params)
        self.corner_x = np.array([self.params.cg_to_front, -self.params.cg_to_rear])
        self._ctx = None
        self._design(number("dt", dt, "s", low=0.0, strict=True),
                     integer("control_every", control_every, low=1))
        self.reset()

    # ------------------------------------------------------------------ design
    def _design(self, dt: float, every: int) -> None:
        self.dt, self.control_every = float(dt), int(every)
        T = dt * every
        self.Phi, self.Gamma, self.E = held_euler(self.A, self.B, self.B1, dt, every)
        Phi = self.Phi
        self.n_max = int(math.floor(self.max_preview / T + 1e-9))
        self.K, self.Kw, self.P = preview_gains(Phi, self.Gamma, self.E, self.Q, self.R,
                                                self.n_max)
        self.control_dt = T

    def preview_samples(self, speed: float) -> np.ndarray:
        """Previewed samples per corner at a speed: floor(tau_i / T), capped by max_preview.

        Parameters
        ----------
        speed : float
            Forward speed in m/s (> 0; at 0 the road under the wheels never changes).
        """
        if speed <= 0.0:
            return np.zeros(2, dtype=int)
        reach = self.lookahead + self.rear_preview * (self.corner_x.max() - self.corner_x)
        tau = np.minimum(reach / speed, self.max_preview)
        return np.floor(tau / self.control_dt + 1e-9).astype(int)

    def prepare(self, ctx) -> None:
        """Read the road ahead from the loop's run context; re-design for its rates.

        Parameters
        ----------
        ctx : RunContext
            Needs ``dt``, ``control_dt``, ``speed`` and ``road_z`` (N_steps, 2) m.
        """
        every = int(round(ctx.control_dt / ctx.dt))
        if abs(ctx.dt - self.dt) > 1e-12 or every != self.control_every:
            self._design(float(ctx.dt), every)
        road_z = np.asarray(ctx.road_z, dtype=float)
        n_ctrl = -(-road_z.shape[0] // every)
        zc = road_z[::every]
        # w_k = (z_r(t_k + T) - z_r(t_k)) / T; the last sample repeats the one before.
        w = np.zeros((n_ctrl + self.n_max, 2))
        if n_ctrl > 1:
            w[: n_ctrl - 1] = np.diff(zc, axis=0) / self.control_dt
            w[n_ctrl - 1] = w[n_ctrl - 2]
        self._w = w
        self.n_preview = self.preview_samples(float(ctx.speed))
        mask = np.arange(self.n_max)[:, None] < self.n_preview[None, :]
        self._Kw_masked = self.Kw * mask[:, None, :]
        self._ctx = ctx

    def reset(self) -> None:
        """Restart the control-step counter."""
        self._k = 0

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """Force in N: -K x minus the preview feedforward.

        Parameters
        ----------
        obs : numpy.ndarray
            The observation (its first 8 entries are the state).
        """
        u = -self.K @ obs[:8]
        if self._ctx is not None:
            k = self._k
            if k + self.n_max > self._w.shape[0]:
                raise SimulationError(f"preview step {k} is past the run context's road "
                                      f"({self._w.shape[0] - self.n_max} control steps)")
            u -= np.einsum("jab,jb->a", self._Kw_masked, self._w[k:k + self.n_max])
        elif self.n_max and (self.lookahead > 0.0 or self.rear_preview):
            raise SimulationError("preview needs the road ahead: the loop must call "
                                  "prepare(ctx) before the run (or set max_preview=0)")
        self._k += 1
        return u

    def feedforward(self) -> np.ndarray:
        """The preview term of every control step of the prepared run, N.

        The law is linear in the state and the previewed road:
        u_k = -K x_k - f_k, with f_k = sum_j K_j w_{k+j} (masked per corner)
        depending on the road only; this returns f for every call the run makes
        (control steps 0 .. ceil(N_steps / control_every) - 1).

        Returns
        -------
        numpy.ndarray, shape (n_calls, 2)
            f_k in N; zeros without preview.

        Raises
        ------
        SimulationError
            If the controller previews but :meth:`prepare` has not been called.
        """
        if self._ctx is None:
            if self.n_max and (self.lookahead > 0.0 or self.rear_preview):
                raise SimulationError("preview needs the road ahead: the loop must call "
                                      "prepare(ctx) before the run (or set max_preview=0)")
            raise SimulationError("feedforward() needs prepare(ctx): the run's length is unknown")
        n_calls = self._w.shape[0] - self.n_max
        if self.n_max == 0:
            return np.zeros((n_calls, 2))
        win = np.lib.stride_tricks.sliding_window_view(self._w, self.n_max, axis=0)[:n_calls]
        return np.einsum("jab,kbj->ka", self._Kw_masked, win)

    def settings(self) -> dict:
        """Gains, weights and the preview window."""
        n = getattr(self, "n_preview", None)
        return {"lookahead": self.lookahead, "rear_preview": self.rear_preview,
                "max_preview": self.max_preview, "control_dt": self.control_dt,
                "K": self.K.tolist(), "window_samples": self.n_max,
                "preview_samples": None if n is None else n.tolist()}
