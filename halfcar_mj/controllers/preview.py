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

Every vehicle of :mod:`halfcar_mj.params` is supported; the sizes come from
its :class:`~halfcar_mj.vehicles.Layout` (n states, n_c actuators, n_c road
inputs). The delays follow the corners: on the pitch car the rear wheel sees
the front wheel's road (x_front - x_rear)/V later; on the roll car both wheels
are at x = 0 and each sees its own track at once (lookahead only); on the full
car the rear left/right wheels see the front left/right tracks a wheelbase
later. The full car's state is absolute ([q, q']); the design regulates the
deviation x - E z_r from the static equilibrium on the road under the wheels
(:func:`halfcar_mj.analytic.equilibrium_map`), whose road input is the road
velocity only (:func:`road_velocity_model`).

The road ahead is read from the loop's run context (:meth:`PreviewLQR.prepare`,
``ctx.road_z`` at every physics step); a controller with preview refuses to run
without it.
"""

from __future__ import annotations

import math

import numpy as np

from halfcar_mj import cost
from halfcar_mj._checks import boolean, integer, number
from halfcar_mj._names import VEHICLES
from halfcar_mj.analytic import cost_matrix, discretize, equilibrium_map, matrices
from halfcar_mj.controllers.base import obs_layout
from halfcar_mj.controllers.lqr import check_weight
from halfcar_mj.errors import ParameterError, SimulationError
from halfcar_mj.params import params_or_default
from halfcar_mj.vehicles import Layout, layout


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


def road_velocity_model(lay: Layout) -> tuple[np.ndarray, ...]:
    r"""Continuous model of any vehicle with the road velocity as its only road input.

    With E the static equilibrium map (:func:`~halfcar_mj.analytic.equilibrium_map`)
    the deviation :math:`\tilde x = x - E z_r` obeys
    :math:`\dot{\tilde x} = A \tilde x + B u + B_w \dot z_r`: the road-height
    term vanishes because :math:`A E + B_z = 0` (a car standing on a raised road is
    in equilibrium). For the quarter, pitch and roll cars E = 0 and B_w is
    :func:`~halfcar_mj.analytic.matrices`' B1; for the full car
    (B1 = [B_z, B_v]) B_w = B_v - E.

    Parameters
    ----------
    lay : Layout
        The vehicle.

    Returns
    -------
    A, B, Bw, E : numpy.ndarray
        Shapes (n, n), (n, n_c), (n, n_c) (road velocities in m/s) and (n, n_c)
        (x_eq = E z_r, z_r in m).
    """
    A, B, B1 = matrices(lay.params)
    nc = lay.n_corners
    if lay.relative_state:
        return A, B, B1, np.zeros((lay.n_states, nc))
    E = np.asarray(equilibrium_map(lay.params), dtype=float)
    Bz, Bv = B1[:, :nc], B1[:, nc:]
    if np.abs(A @ E + Bz).max() > 1e-9 * max(1.0, np.abs(Bz).max()):  # pragma: no cover
        raise AssertionError("the equilibrium map does not cancel the road height")
    return A, B, Bv - E, E


def lq_weights(lay: Layout, x_max, u_max, Q=None, R=None) -> tuple[np.ndarray, np.ndarray]:
    """Bryson's Q (on the cost vector e, as :class:`~halfcar_mj.controllers.LQR`) and R.

    Parameters
    ----------
    lay : Layout
        The vehicle.
    x_max : sequence of 4 or 4 n_c floats
        Bounds of the cost vector e (:func:`halfcar_mj.cost.bryson_weights`).
    u_max : float or sequence of n_c floats
        Force bounds, N.
    Q, R : numpy.ndarray, optional
        Explicit weights (checked), overriding the bounds.
    """
    W, Rb = cost.bryson_weights(lay.n_corners, x_max, u_max)
    Qb = cost.state_weights(cost_matrix(lay.params), W)
    Qb = 0.5 * (Qb + Qb.T)  # exactly symmetric (rounding in the products)
    return (check_weight("Q", Qb if Q is None else Q, lay.n_states, definite=False),
            check_weight("R", Rb if R is None else R, lay.n_corners, definite=True))


def road_velocities(road_z: np.ndarray, every: int, T: float, pad: int) -> np.ndarray:
    """w_k = (z_r(t_k + T) - z_r(t_k)) / T at every control instant, then ``pad`` zero rows.

    Parameters
    ----------
    road_z : numpy.ndarray, shape (N_steps, n_c)
        Road height under each wheel at every physics step, m.
    every : int
        Physics steps per control period.
    T : float
        Control period, s.
    pad : int
        Zero rows appended (the road beyond the run is taken as flat).

    Returns
    -------
    numpy.ndarray, shape (ceil(N_steps / every) + pad, n_c)
        m/s; the last control instant repeats the one before.
    """
    zc = road_z[::every]
    n_ctrl = zc.shape[0]
    w = np.zeros((n_ctrl + pad, road_z.shape[1]))
    if n_ctrl > 1:
        w[: n_ctrl - 1] = np.diff(zc, axis=0) / T
        w[n_ctrl - 1] = w[n_ctrl - 2]
    return w


def preview_reach(corner_x: np.ndarray, lookahead: float, rear: bool) -> np.ndarray:
    """Distance each corner sees ahead, m: L + rear (x_front - x_i).

    Corners on the front axle (and the quarter and roll cars' wheels, all at
    x = 0) see the look-ahead distance; a wheel behind them also sees the road
    the front wheel of its track has crossed.

    Parameters
    ----------
    corner_x : numpy.ndarray
        Corner positions ahead of the CG, m.
    lookahead : float
        Look-ahead sensor distance, m.
    rear : bool
        Add the wheelbase preview.
    """
    return lookahead + float(rear) * (corner_x.max() - corner_x)


class PreviewLQR:
    """LQR with wheelbase and look-ahead road preview, on any vehicle.

    The keyword options mirror a scenario's ``[controllers.preview]`` table
    (every key of that table is one of them, checked against this signature).

    Parameters
    ----------
    params : vehicle parameters, optional
        Plant the gains are designed for (the seed's pitch car, Table 2, when
        omitted): any class of :mod:`halfcar_mj.params`.
    lookahead : float
        Look-ahead sensor distance L in m ahead of the front wheels, >= 0 (default 0).
    rear_preview : bool
        Preview the rear wheels with the road the front wheels crossed (default True).
    max_preview : float
        Longest preview time T_max in s, >= 0 (default 0.5).
    x_max : sequence of 4 or 4 n_c floats
        Bryson bounds of the cost vector (m, m, m/s, m/s; as
        :class:`~halfcar_mj.controllers.LQR`).
    u_max : float or sequence of n_c floats
        Bryson bounds of the forces, N.
    Q, R : numpy.ndarray, optional
        Explicit weights (n x n, n_c x n_c; override x_max / u_max).
    dt : float
        Physics time step in s the design assumes (0.001); :meth:`prepare`
        re-designs for the loop's.
    control_every : int
        Control period in physics steps (1); :meth:`prepare` re-designs for the loop's.

    Attributes
    ----------
    K : numpy.ndarray, shape (n_c, n)
        Feedback gain on x - E z_r.
    Kw : numpy.ndarray, shape (N, n_c, n_c)
        Feedforward gains on the previewed road velocities (N s/m).
    """

    name = "preview"
    #: Vehicles the controller is designed for (every one: sizes from the Layout).
    vehicles: tuple[str, ...] = VEHICLES

    def __init__(  # noqa: PLR0913
        self, params=None, lookahead: float = 0.0, rear_preview: bool = True,
        max_preview: float = 0.5, x_max=cost.DEFAULT_X_MAX, u_max=cost.DEFAULT_U_MAX,
        Q=None, R=None, dt: float = 0.001, control_every: int = 1,
    ) -> None:
        self.params = params_or_default(params)
        self.layout = lay = layout(self.params)
        self.n, self.nc = lay.n_states, lay.n_corners
        self.lookahead = number("lookahead", lookahead, "m", low=0.0)
        self.rear_preview = boolean("rear_preview", rear_preview)
        self.max_preview = number("max_preview", max_preview, "s", low=0.0)
        self.Q, self.R = lq_weights(lay, x_max, u_max, Q, R)
        self.A, self.B, self.B1, self.E_eq = road_velocity_model(lay)
        # the full car regulates x - E z_r: it reads the road heights of the observation
        self._road = None if lay.relative_state else obs_layout(self.params).road_z
        self.corner_x = np.asarray(lay.corner_x, dtype=float)
        self._ctx = None
        self._design(number("dt", dt, "s", low=0.0, strict=True),
                     integer("control_every", control_every, low=1))
        self.reset()

    # ------------------------------------------------------------------ design
    def _design(self, dt: float, every: int) -> None:
        self.dt, self.control_every = float(dt), int(every)
        T = dt * every
        self.Phi, self.Gamma, self.E = held_euler(self.A, self.B, self.B1, dt, every)
        self.n_max = int(math.floor(self.max_preview / T + 1e-9))
        self.K, self.Kw, self.P = preview_gains(self.Phi, self.Gamma, self.E, self.Q, self.R,
                                                self.n_max)
        self.KE = self.K @ self.E_eq  # u = -K (x - E z_r): +K E z_r on the road heights
        self.control_dt = T

    def preview_samples(self, speed: float) -> np.ndarray:
        """Previewed samples per corner at a speed: floor(tau_i / T), capped by max_preview.

        Parameters
        ----------
        speed : float
            Forward speed in m/s (> 0; at 0 the road under the wheels never changes).
        """
        if speed <= 0.0:
            return np.zeros(self.nc, dtype=int)
        reach = preview_reach(self.corner_x, self.lookahead, self.rear_preview)
        tau = np.minimum(reach / speed, self.max_preview)
        return np.floor(tau / self.control_dt + 1e-9).astype(int)

    def prepare(self, ctx) -> None:
        """Read the road ahead from the loop's run context; re-design for its rates.

        Parameters
        ----------
        ctx : RunContext
            Needs ``dt``, ``control_dt``, ``speed`` and ``road_z`` (N_steps, n_c) m.
        """
        every = int(round(ctx.control_dt / ctx.dt))
        if abs(ctx.dt - self.dt) > 1e-12 or every != self.control_every:
            self._design(float(ctx.dt), every)
        road_z = np.asarray(ctx.road_z, dtype=float)
        if road_z.ndim != 2 or road_z.shape[1] != self.nc:
            raise ParameterError(f"ctx.road_z must have shape (N_steps, {self.nc}), found "
                                 f"{road_z.shape}")
        self._w = road_velocities(road_z, every, self.control_dt, self.n_max)
        self._z = road_z[::every]  # road heights at the control instants (the E z_r term)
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
            The observation (:mod:`halfcar_mj.controllers.base`: the state,
            then per-corner blocks, the road heights last).
        """
        u = -self.K @ obs[:self.n]
        if self._road is not None:  # full car: regulate x - E z_r
            u += self.KE @ obs[self._road]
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
        - K E z_r(t_k) depending on the road only (E = 0 except for the full
        car); this returns f for every call the run makes (control steps
        0 .. ceil(N_steps / control_every) - 1).

        Returns
        -------
        numpy.ndarray, shape (n_calls, n_c)
            f_k in N; zeros without preview (and, but for the full car, on any road).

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
        f = np.zeros((n_calls, self.nc))
        if self.n_max:
            # f[k, a] = sum_j sum_b Kw[j, a, b] w[k + j, b]: one correlation per gain
            # column (numpy's direct sum, a few ms on a 5 s road; an einsum over a sliding
            # window view of the same sum took 0.2 s per corner pair).
            for a in range(self.nc):
                for b in range(self._w.shape[1]):
                    kern = self._Kw_masked[:, a, b]
                    if np.any(kern):
                        f[:, a] += np.correlate(self._w[:, b], kern, mode="valid")[:n_calls]
        if self._road is not None:
            f -= self._z[:n_calls] @ self.KE.T
        return f

    def settings(self) -> dict:
        """Gains, weights and the preview window."""
        n = getattr(self, "n_preview", None)
        return {"lookahead": self.lookahead, "rear_preview": self.rear_preview,
                "max_preview": self.max_preview, "control_dt": self.control_dt,
                "K": self.K.tolist(), "window_samples": self.n_max,
                "preview_samples": None if n is None else n.tolist()}
