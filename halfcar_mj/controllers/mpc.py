r"""Constrained linear MPC of the quarter, pitch and roll cars, solved by OSQP every control_dt.

Prediction model: MuJoCo's Euler step held over the control period
(:func:`halfcar_mj.controllers.preview.held_euler`),
x[k+1] = Phi x[k] + Gamma u[k] + E w[k], w the road velocity under each wheel
(zero over the horizon unless preview is enabled, then as in
:class:`~halfcar_mj.controllers.preview.PreviewLQR`).

MPC runs at its own control period ``control_dt`` (default 0.01 s), whatever
the loop's: the loop calls it at its control period (``ctx.control_dt`` in
:meth:`MPC.prepare`), of which ``control_dt`` must be an integer multiple; MPC
re-solves on every ``control_dt / ctx.control_dt``-th call and returns the
force it holds in between. The horizon stays in seconds, so a 1 kHz loop does
not make the QP ten times longer than at 100 Hz. A scenario's top-level
``control_dt`` sets the loop's period only; MPC's own is the ``control_dt`` of
its ``[controllers.mpc]`` options.

Problem solved at each re-solve, over N = horizon / control_dt steps:

.. math::
    \min \sum_{k=0}^{N-1} (x_k' Q x_k + u_k' R u_k) + x_N' P x_N
    + \rho \sum s + \rho_2 \sum s^2

subject to the model, x_0 = the measured state, and for k = 1..N

* force: ``|u_k,i| <= u_max_i`` (hard, always feasible);
* travel: ``|x_k,travel_i| <= travel_limit + s_travel,i``;
* no lift-off: dynamic tire load ``-k_t x_tire - c_t (x_wheel_v - w) >=
  -(1 - lift_margin) F_static,i - s_tire,i`` (F_static the static tire load).

P is the discrete Riccati solution, so with no constraint active the first
move equals the infinite-horizon discrete LQR, u = -K x. The slacks s >= 0
(one per constraint, corner and stage) make the problem always feasible; a
positive slack is a violation, counted and reported in :meth:`MPC.settings`.

The QP is built once, sparse, in variables scaled by the Bryson bounds; each
step only updates the bounds (initial state, and the previewed road) and
solves warm-started from the previous solution (or, after a step that did not
need the QP, from the LQ rollout).

Pre-check (``precheck=True``): the unconstrained optimum of this QP is the
discrete LQR with the horizon's preview feedforward; its rollout is linear in
(x_0, w) and is checked against every constraint first. When it satisfies them
all it is the QP's exact solution and OSQP is not called. Wall and thread-CPU
time per call, OSQP's ``solve_time`` and iterations, and which calls needed
the QP are recorded (:meth:`MPC.settings` summarises them).
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp

from halfcar_mj import cost
from halfcar_mj._checks import boolean, integer, number
from halfcar_mj.analytic import matrices
from halfcar_mj.controllers.lqr import check_weight
from halfcar_mj.controllers.preview import held_euler
from halfcar_mj.errors import ParameterError, SimulationError


def _constraint_rows(lay):
    """Travel rows Ct and tire-load rows (Cl over x, Dl over w) and the static loads.

    The relative state is [travel, tire deflection, corner velocity, wheel
    velocity], one entry per corner in each block (the pitch car's Table 1).
    """
    nc = lay.n_corners
    e = np.eye(lay.n_states)
    Ct = e[:nc]
    kt = np.array([c.tire_stiffness for c in lay.corners])
    ct = np.array([c.tire_damping for c in lay.corners])
    Cl = -kt[:, None] * e[nc:2 * nc] - ct[:, None] * e[3 * nc:4 * nc]
    Dl = np.diag(ct)
    return Ct, Cl, Dl, np.asarray(lay.static_tire_load, dtype=float)


def _multiple(name: str, value: float, base_name: str, base: float) -> int:
    """``value / base`` as an integer >= 1, else a ParameterError naming both periods."""
    ratio = value / base
    k = round(ratio)
    if k < 1 or abs(ratio - k) > 1e-9 * max(1.0, ratio):
        raise ParameterError(f"{name} ({value:g} s) must be an integer multiple of "
                             f"{base_name} ({base:g} s)")
    return int(k)


class MPC:
    """Constrained linear MPC of the quarter, pitch or roll car (OSQP, warm-started).

    Sizes come from the vehicle's :class:`~halfcar_mj.vehicles.Layout`: n
    states (its relative state [travel, tire deflection, corner velocity,
    wheel velocity], one entry per corner in each block) and n_c actuators.
    The full car (absolute state, 14 entries) is refused.

    Parameters
    ----------
    params : vehicle parameters, optional
        Plant the controller is designed for (the seed's pitch car, Table 2,
        when omitted): QuarterCarParams, VehicleParams or RollCarParams.
    horizon : float
        Prediction horizon in s (default 0.5).
    travel_limit : float or None
        Suspension travel limit in m (default 0.05); None drops the constraint.
    lift_off : bool
        Enforce the no-lift-off constraint (default True).
    lift_margin : float
        Fraction of the static tire load kept as margin, 0..1 (default 0).
    u_max : float or sequence of n_c floats
        Force limit in N (default 3000, the actuators' ctrlrange); also the
        Bryson bound of R unless ``R`` is given.
    x_max : sequence of 4 or n floats
        Bryson bounds of the states (Q) and the scaling of the QP variables:
        one per block (m, m, m/s, m/s; every corner) or one per state entry
        (:func:`halfcar_mj.cost.bryson_weights`). Default the LQR's.
    Q, R : numpy.ndarray, optional
        Explicit weights.
    soft_weight : float
        Linear penalty rho per unit slack (default 1e4; the quadratic penalty
        is rho / 10). Slacks are fractions of the travel limit or of the
        static tire load.
    preview : bool
        Use the road ahead over the horizon (wheelbase preview for the rear,
        ``lookahead`` for the front; needs :meth:`prepare`). Default False.
    lookahead : float
        Look-ahead distance in m for ``preview`` (default 0).
    dt : float
        Physics step in s the model assumes (0.001); :meth:`prepare` re-builds
        for the loop's if it differs.
    control_dt : float
        MPC's own control period in s (default 0.01: 100 Hz), an integer
        multiple of ``dt``: the period of its discrete model, of its QP stages
        and of its re-solves. It is independent of the loop's control period,
        which must divide it (:meth:`prepare`); the force is held in between.
        Until :meth:`prepare` is called every call is a re-solve.
    eps_abs, eps_rel : float
        OSQP tolerances on the scaled problem (1e-3, 1e-3: constraint rows are
        normalised by their limit, so 0.1 % of the travel limit or static load).
    max_iter : int
        OSQP iteration limit per solve (1000). A solve that stops there is
        used (its force clipped to u_max) and counted in ``inaccurate_steps``.
    polish : bool
        Let OSQP polish each solution (default True).
    precheck : bool
        Before calling OSQP, roll out the unconstrained optimum (the discrete
        LQR with the horizon's feedforward) and skip the QP when it satisfies
        every constraint: it is then the QP's exact solution (default True).
        ``False`` solves every step with OSQP.

    Attributes
    ----------
    K : numpy.ndarray, shape (n_c, n)
        The discrete LQR gain (at ``control_dt``, force held over the period)
        the unconstrained MPC reduces to.
    hold : int
        Loop calls per re-solve, ``control_dt / ctx.control_dt`` (1 until
        :meth:`prepare`).
    solve_times : list of float
        OSQP solve time per QP, s.
    step_times, step_cpu_times : list of float
        Wall and thread-CPU time of one re-solve (pre-check, bound update,
        solve), s; the calls that return the held force are not timed.
    qp_used : list of bool
        Per re-solve, whether OSQP was called (False: the pre-check's LQ optimum).
    """

    name = "mpc"

    def __init__(self, params=None, horizon: float = 0.5, travel_limit: float | None = 0.05,
                 lift_off: bool = True, lift_margin: float = 0.0, u_max=cost.DEFAULT_U_MAX,
                 x_max=cost.DEFAULT_X_MAX, Q=None, R=None, soft_weight: float = 1e4,
                 preview: bool = False, lookahead: float = 0.0, dt: float = 0.001,
                 control_dt: float = 0.01, eps_abs: float = 1e-3, eps_rel: float = 1e-3,
                 max_iter: int = 1000, polish: bool = True, precheck: bool = True) -> None:
        from halfcar_mj.params import params_or_default
        from halfcar_mj.vehicles import layout

        self.params = params_or_default(params)
        lay = layout(self.params)
        if not lay.relative_state:
            raise ParameterError(
                f"mpc supports the quarter, pitch and roll cars (relative state), got the "
                f"{lay.vehicle} car ({type(self.params).__name__})")
        self.layout = lay
        self.n, self.nc = n, nc = lay.n_states, lay.n_corners
        self.horizon = number("horizon", horizon, "s", low=0.0, strict=True)
        self.travel_limit = number("travel_limit", travel_limit, "m", low=0.0, strict=True,
                                   allow_none=True)
        self.lift_off = boolean("lift_off", lift_off)
        self.lift_margin = number("lift_margin", lift_margin, low=0.0, high=1.0)
        Qb, Rb = cost.bryson_weights(nc, x_max, u_max)  # checks both; e = x, so Q = W
        xm = np.asarray(x_max, dtype=float).ravel()
        self.x_max = np.repeat(xm, nc) if xm.size == len(cost.COST_BLOCKS) else xm
        self.u_max = np.broadcast_to(np.asarray(u_max, dtype=float).ravel(), (nc,)).copy()
        self.Q = check_weight("Q", Qb if Q is None else Q, n, definite=False)
        self.R = check_weight("R", Rb if R is None else R, nc, definite=True)
        self.soft_weight = number("soft_weight", soft_weight, low=0.0, strict=True)
        self.preview = boolean("preview", preview)
        self.lookahead = number("lookahead", lookahead, "m", low=0.0)
        self.eps_abs = number("eps_abs", eps_abs, low=0.0, strict=True)
        self.eps_rel = number("eps_rel", eps_rel, low=0.0, strict=True)
        self.max_iter = integer("max_iter", max_iter, low=1)
        self.polish = boolean("polish", polish)
        self.precheck = boolean("precheck", precheck)
        self.A, self.B, self.B1 = matrices(self.params)
        self.corner_x = np.asarray(lay.corner_x, dtype=float)
        self._ctx = None
        self._w = None
        self.hold = 1
        dt = number("dt", dt, "s", low=0.0, strict=True)
        control_dt = number("control_dt", control_dt, "s", low=0.0, strict=True)
        self._build(dt, _multiple("control_dt", control_dt, "dt", dt))
        self.reset()

    # ------------------------------------------------------------------ the QP
    def _build(self, dt: float, every: int) -> None:
        import control
        import osqp

        self.dt, self.control_every = float(dt), int(every)
        T = dt * every
        self.control_dt = T
        N = max(1, int(round(self.horizon / T)))
        self.N = N
        Phi, Gam, E = held_euler(self.A, self.B, self.B1, dt, every)
        self.Phi, self.Gamma, self.E = Phi, Gam, E
        K, P, _ = control.dlqr(Phi, Gam, self.Q, self.R)
        self.K, self.P = np.asarray(K), np.asarray(P)
        n, m = self.n, self.nc
        Dx, Du = np.diag(self.x_max), np.diag(self.u_max)
        iDx = np.diag(1.0 / self.x_max)
        Phs, Gas, Es = iDx @ Phi @ Dx, iDx @ Gam @ Du, iDx @ E
        self._Es = Es
        Qs, Rs, Ps = Dx @ self.Q @ Dx, Du @ self.R @ Du, Dx @ self.P @ Dx
        Ct, Cl, Dl, f_static = _constraint_rows(self.layout)
        self._Dl, self._f_static = Dl, f_static
        groups = []  # (row matrix over x, lower, upper) per stage, soft
        # Rows are normalised by their limit, so a slack is a violation as a fraction
        # of the travel limit or of the static tire load.
        if self.travel_limit is not None:
            groups.append(("travel", Ct @ Dx / self.travel_limit, -1.0, 1.0))
        if self.lift_off:
            groups.append(("tire", (Cl / f_static[:, None]) @ Dx, -(1.0 - self.lift_margin),
                           np.inf))
        self._groups = [g[0] for g in groups]
        nc = sum(g[1].shape[0] for g in groups)
        nx, nu, ns = n * (N + 1), m * N, nc * N
        self._nx, self._nu, self._ns = nx, nu, ns
        nz = nx + nu + ns
        # Cost: 1/2 z' H z + q' z with H = 2 blockdiag(Q.., P, R.., rho2 I).
        H = sp.block_diag([sp.kron(sp.eye(N), Qs), Ps, sp.kron(sp.eye(N), Rs),
                           sp.eye(ns) * (self.soft_weight / 10.0)], format="csc") * 2.0
        q = np.zeros(nz)
        q[nx + nu:] = self.soft_weight
        # Equalities: x_0 = x_init; x_{k+1} - Phi x_k - Gamma u_k = E w_k.
        Ax = sp.kron(sp.eye(N + 1), -sp.eye(n)) + sp.kron(sp.eye(N + 1, k=-1), Phs)
        Bu = sp.kron(sp.vstack([sp.csc_matrix((1, N)), sp.eye(N)]), Gas)
        Aeq = sp.hstack([-Ax, -Bu, sp.csc_matrix((nx, ns))])
        # Force bounds on the scaled u: |u~| <= 1.
        Ain = sp.hstack([sp.csc_matrix((nu, nx)), sp.eye(nu), sp.csc_matrix((nu, ns))])
        rows = [Aeq, Ain]
        lo = [np.zeros(nx), -np.ones(nu)]
        hi = [np.zeros(nx), np.ones(nu)]
        # Soft state constraints for k = 1..N: lower <= C x_k + s and C x_k - s <= upper.
        sel = sp.hstack([sp.csc_matrix((N, 1)), sp.eye(N)])  # picks stages 1..N
        col = 0
        self._tire_rows = None
        for name, Cg, lower, upper in groups:
            r = Cg.shape[0]
            Cx = sp.kron(sel, Cg)
            # stage-major slacks: row k r + i is slack k nc + col + i
            S = sp.kron(sp.eye(N), sp.hstack([sp.csc_matrix((r, col)), sp.eye(r),
                                              sp.csc_matrix((r, nc - col - r))]), format="csc")
            low_b = np.tile(np.broadcast_to(lower, (r,)), N)
            up_b = np.tile(np.broadcast_to(upper, (r,)), N)
            if np.any(np.isfinite(low_b)):
                rows.append(sp.hstack([Cx, sp.csc_matrix((N * r, nu)), S]))
                lo.append(low_b)
                hi.append(np.full(N * r, np.inf))
                if name == "tire":
                    self._tire_rows = (sum(len(v) for v in lo[:-1]), N * r, low_b.copy())
            if np.any(np.isfinite(up_b)):
                rows.append(sp.hstack([Cx, sp.csc_matrix((N * r, nu)), -S]))
                lo.append(np.full(N * r, -np.inf))
                hi.append(up_b)
            col += r
        rows.append(sp.hstack([sp.csc_matrix((ns, nx + nu)), sp.eye(ns)]))
        lo.append(np.zeros(ns))
        hi.append(np.full(ns, np.inf))
        Aqp = sp.vstack(rows, format="csc")
        self._l, self._u = np.concatenate(lo), np.concatenate(hi)
        self._solver = osqp.OSQP()
        self._solver.setup(H, q, Aqp, self._l.copy(), self._u.copy(), verbose=False,
                           eps_abs=self.eps_abs, eps_rel=self.eps_rel, polishing=self.polish,
                           warm_starting=True, max_iter=self.max_iter)
        self._SOLVED = {"solved", "solved inaccurate"}
        # Unconstrained optimum: u_k = -K x_k - sum_{j>=k} K_{j-k} w_j (terminal P, w = 0
        # beyond the horizon). Its rollout X = Tx x0 + Tw w, U = Ux x0 + Uw w is linear.
        from halfcar_mj.controllers.preview import preview_gains

        _, Kw, _ = preview_gains(Phi, Gam, E, self.Q, self.R, N)
        Tx = np.zeros((n * (N + 1), n))
        nw = E.shape[1]  # road velocities, one per corner
        Tw = np.zeros((n * (N + 1), nw * N))
        Ux = np.zeros((m * N, n))
        Uw = np.zeros((m * N, nw * N))
        Tx[:n] = np.eye(n)
        Ac = Phi - Gam @ self.K
        for k in range(N):
            ff = np.zeros((m, nw * N))
            for j in range(k, N):
                ff[:, nw * j:nw * (j + 1)] = Kw[j - k]
            Ux[k * m:(k + 1) * m] = -self.K @ Tx[k * n:(k + 1) * n]
            Uw[k * m:(k + 1) * m] = -self.K @ Tw[k * n:(k + 1) * n] - ff
            Tx[(k + 1) * n:(k + 2) * n] = Ac @ Tx[k * n:(k + 1) * n]
            Ew = np.zeros((n, nw * N))
            Ew[:, nw * k:nw * (k + 1)] = E
            Tw[(k + 1) * n:(k + 2) * n] = Ac @ Tw[k * n:(k + 1) * n] - Gam @ ff + Ew
        self._Ux0, self._Uw0 = Ux[:m], Uw[:m]
        # Constraint values at stages 1..N, and the force at every stage.
        rows_c, lo_c, hi_c = [], [], []
        for _name, Cg, lower, upper in groups:
            Cphys = Cg @ iDx  # rows over the physical state
            r = Cphys.shape[0]
            rows_c.append(np.kron(np.eye(N), Cphys) @ np.eye(n * (N + 1))[n:])
            lo_c.append(np.tile(np.broadcast_to(lower, (r,)), N))
            hi_c.append(np.tile(np.broadcast_to(upper, (r,)), N))
        Sel = np.vstack(rows_c) if rows_c else np.zeros((0, n * (N + 1)))
        self._Gx, self._Gw = Sel @ Tx, Sel @ Tw
        self._glo = np.concatenate(lo_c) if lo_c else np.zeros(0)
        self._ghi = np.concatenate(hi_c) if hi_c else np.zeros(0)
        self._Fx, self._Fw = Ux, Uw
        self._Tx, self._Tw = Tx, Tw
        umax = np.tile(self.u_max, N)
        self._umax_all = umax
        # Scaled warm start z = [x~, u~, 0] from a rollout.
        self._Zx = np.vstack([np.kron(np.eye(N + 1), iDx) @ Tx, (Ux / umax[:, None])])
        self._Zw = np.vstack([np.kron(np.eye(N + 1), iDx) @ Tw, (Uw / umax[:, None])])
        self._warm_ok = False
        self.n_variables, self.n_constraints = nz, Aqp.shape[0]

    def _preview_table(self, ctx) -> None:
        every = self.control_every
        road_z = np.asarray(ctx.road_z, dtype=float)
        zc = road_z[::every]
        n_ctrl = zc.shape[0]
        w = np.zeros((n_ctrl + self.N, self.nc))
        if n_ctrl > 1:
            w[: n_ctrl - 1] = np.diff(zc, axis=0) / self.control_dt
            w[n_ctrl - 1] = w[n_ctrl - 2]
        speed = float(ctx.speed)
        if speed > 0:
            reach = self.lookahead + (self.corner_x.max() - self.corner_x)
            n_prev = np.floor(reach / speed / self.control_dt + 1e-9).astype(int)
        else:
            n_prev = np.zeros(self.nc, dtype=int)
        self.n_preview = np.minimum(n_prev, self.N + 1)
        w = np.vstack([w, np.zeros((1, self.nc))])
        self._w, self._mask = w, np.arange(self.N + 1)[:, None] < self.n_preview[None, :]

    def prepare(self, ctx) -> None:
        """Fit the loop: hold between re-solves, re-build for its physics step, read the road.

        MPC keeps its own ``control_dt``; the loop calls it every
        ``ctx.control_dt``, so it re-solves on every ``hold = control_dt /
        ctx.control_dt``-th call and holds its force in between. The model and
        the QP are re-built only if the loop's physics step ``ctx.dt`` differs
        from ``dt``. With ``preview`` on, the road ahead is read from ``ctx``.

        Parameters
        ----------
        ctx : RunContext
            The loop's run context (``dt``, ``control_dt`` in s, ``speed`` in
            m/s, ``road_z`` in m).

        Raises
        ------
        ParameterError
            If ``control_dt`` is not an integer multiple of the loop's control
            period ``ctx.control_dt`` (the message names both).
        """
        loop_dt = number("ctx.dt", ctx.dt, "s", low=0.0, strict=True)
        loop_cdt = number("ctx.control_dt", ctx.control_dt, "s", low=0.0, strict=True)
        hold = _multiple("mpc control_dt", self.control_dt, "the loop's control period",
                         loop_cdt)
        if abs(loop_dt - self.dt) > 1e-12 * self.dt:
            self._build(loop_dt, _multiple("mpc control_dt", self.control_dt,
                                           "the physics timestep", loop_dt))
        self.hold = hold
        if self.preview:
            self._preview_table(ctx)
        self._ctx = ctx

    def reset(self) -> None:
        """Clear the step counters, held force, timings and violations (the warm start stays)."""
        self._k = 0  # re-solves so far
        self._calls = 0  # loop calls so far
        self._u_held = np.zeros(self.nc)
        self.solve_times: list[float] = []
        self.step_times: list[float] = []
        self.step_cpu_times: list[float] = []
        self.qp_used: list[bool] = []
        self.iterations: list[int] = []
        self.max_violation = 0.0
        self.violation_steps = 0
        self.inaccurate_steps = 0
        self.skipped_steps = 0

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """First move of the constrained plan, in N, re-solved every ``control_dt``.

        On the calls between re-solves (``hold > 1``) the force of the last
        re-solve is returned unchanged.

        Parameters
        ----------
        obs : numpy.ndarray
            The observation (its first n entries are the state).

        Raises
        ------
        SimulationError
            If OSQP does not solve the problem (the soft constraints keep it
            feasible, so this means a numerical failure), or ``preview`` is on
            without :meth:`prepare`.
        """
        call = self._calls
        self._calls += 1
        if call % self.hold:
            return self._u_held.copy()
        u = self._solve(obs)
        self._u_held = u
        return u.copy()

    def _solve(self, obs: np.ndarray) -> np.ndarray:
        """One re-solve: the constrained plan's first move from this observation, N."""
        t0 = time.perf_counter()
        c0 = time.thread_time()
        n = self.n
        lo, hi = self._l, self._u
        w = None
        xs = obs[:n] / self.x_max
        lo[:n] = xs
        hi[:n] = xs
        if self.preview:
            if self._w is None:
                raise SimulationError("MPC preview needs the road ahead: the loop must call "
                                      "prepare(ctx) before the run")
            k = self._k
            if k + self.N + 1 > self._w.shape[0]:
                raise SimulationError(f"MPC step {k} is past the run context's road "
                                      f"({self._w.shape[0] - self.N - 1} control steps)")
            w = self._w[k:k + self.N + 1] * self._mask
            d = (w[:-1] @ self._Es.T).ravel()  # x_{j+1} - Phi x_j - Gamma u_j = E w_j
            lo[n:n * (self.N + 1)] = d
            hi[n:n * (self.N + 1)] = d
            if self._tire_rows is not None and np.any(self._Dl):
                start, cnt, base = self._tire_rows  # dynamic load at x_j uses w_j, j >= 1
                lo[start:start + cnt] = base - (w[1:] @ (self._Dl / self._f_static[:, None]).T
                                               ).ravel()
        x0 = obs[:n]
        wf = w[:-1].ravel() if self.preview else None
        if self.precheck:
            g = self._Gx @ x0
            uu = self._Fx @ x0
            if wf is not None:
                g += self._Gw @ wf
                uu += self._Fw @ wf
            tol = 1e-9
            if (np.all(g >= self._glo - tol * np.abs(self._glo))
                    and np.all(g <= self._ghi + tol * np.abs(self._ghi))
                    and np.all(np.abs(uu) <= self._umax_all)):
                self.step_times.append(time.perf_counter() - t0)
                self.step_cpu_times.append(time.thread_time() - c0)
                self.qp_used.append(False)
                self.skipped_steps += 1
                self._warm_ok = False
                self._k += 1
                return np.array(uu[:self.nc])
        self._solver.update(l=lo, u=hi)
        if not self._warm_ok:  # previous step skipped the QP: start from the LQ rollout
            z0 = self._Zx @ x0 + (self._Zw @ wf if wf is not None else 0.0)
            self._solver.warm_start(x=np.concatenate([z0, np.zeros(self._ns)]))
        res = self._solver.solve(raise_error=False)  # the status is checked below
        self._warm_ok = True
        self.step_times.append(time.perf_counter() - t0)
        self.step_cpu_times.append(time.thread_time() - c0)
        self.qp_used.append(True)
        self.solve_times.append(float(res.info.solve_time))
        self.iterations.append(int(res.info.iter))
        status = res.info.status
        if status not in self._SOLVED:
            if status == "maximum iterations reached" and res.x is not None and np.all(
                    np.isfinite(res.x)):
                self.inaccurate_steps += 1
            else:
                raise SimulationError(f"MPC step {self._k}: OSQP returned {status!r}")
        elif status != "solved":
            self.inaccurate_steps += 1
        z = res.x
        slack = z[self._nx + self._nu:]
        if slack.size:
            smax = float(slack.max())
            if smax > 1e-6:
                self.violation_steps += 1
                self.max_violation = max(self.max_violation, smax)
        self._k += 1
        return np.clip(self.u_max * z[self._nx:self._nx + self.nc], -self.u_max, self.u_max)

    def settings(self) -> dict:
        """Horizon, weights, constraints and the measured solve times."""
        st = np.asarray(self.solve_times) * 1e6
        wt = np.asarray(self.step_times) * 1e6
        ct = np.asarray(self.step_cpu_times) * 1e6
        used = np.asarray(self.qp_used, dtype=bool)

        def q(a, p):
            return float(np.percentile(a, p)) if a.size else None

        return {
            "horizon": self.horizon, "steps": self.N, "control_dt": self.control_dt,
            "hold": self.hold,
            "travel_limit": self.travel_limit, "lift_off": self.lift_off,
            "lift_margin": self.lift_margin, "u_max": self.u_max.tolist(),
            "x_max": self.x_max.tolist(), "soft_weight": self.soft_weight,
            "preview": self.preview, "lookahead": self.lookahead,
            "qp_variables": self.n_variables, "qp_constraints": self.n_constraints,
            "solves": int(st.size), "solve_us_median": q(st, 50), "solve_us_max": q(st, 100),
            "step_us_median": q(wt, 50), "step_us_p95": q(wt, 95),
            "step_cpu_us_median": q(ct, 50),
            "qp_step_cpu_us_median": q(ct[used], 50) if used.size else None,
            "lq_step_cpu_us_median": q(ct[~used], 50) if used.size else None,
            "iterations_median": q(np.asarray(self.iterations), 50),
            "violation_steps": self.violation_steps,
            "max_violation": self.max_violation,
            "inaccurate_steps": self.inaccurate_steps,
            "unconstrained_steps": self.skipped_steps, "precheck": self.precheck,
            "osqp": {"eps_abs": self.eps_abs, "eps_rel": self.eps_rel,
                     "max_iter": self.max_iter, "polish": self.polish},
        }

