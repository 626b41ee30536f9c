r"""Constrained linear MPC of every vehicle, solved by OSQP every control_dt.

Prediction model: MuJoCo's Euler step held over the control period
(:func:`halfcar_mj.controllers.preview.held_euler`),
x[k+1] = Phi x[k] + Gamma u[k] + E w[k], w the road velocity under each wheel
(zero over the horizon unless preview is enabled, then as in
:class:`~halfcar_mj.controllers.preview.PreviewLQR`). The sizes come from the
vehicle's :class:`~halfcar_mj.vehicles.Layout` (n states, n_c actuators, n_c
road inputs). For the full car, whose state is absolute ([q, q']), x is the
deviation from the static equilibrium on the road under the wheels, x - E z_r
(:func:`~halfcar_mj.controllers.preview.road_velocity_model`); the road
heights over the horizon are z_r + T (sum of the previewed w), and enter the
travel and tire-load rows (a warped road deflects the springs statically).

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
* travel, per corner: ``|travel_k,i| <= travel_limit_i + s_travel,i``;
* no lift-off, per wheel: dynamic tire load ``-k_t (z_u - z_r) - c_t (z_u' - w) >=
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

from halfcar_mj import cost
from halfcar_mj._checks import boolean, integer, number, vector
from halfcar_mj._names import VEHICLES
from halfcar_mj.analytic import cost_matrix
from halfcar_mj.controllers.base import obs_layout
from halfcar_mj.controllers.mpc_qp import (
    ScaledPlant,
    build_qp,
    lq_rollout,
    road_offsets,
    stage_rows,
)
from halfcar_mj.controllers.preview import (
    held_euler,
    lq_weights,
    preview_gains,
    preview_reach,
    road_velocities,
    road_velocity_model,
)
from halfcar_mj.errors import ParameterError, SimulationError
from halfcar_mj.params import params_or_default
from halfcar_mj.vehicles import layout


def _multiple(name: str, value: float, base_name: str, base: float) -> int:
    """``value / base`` as an integer >= 1, else a ParameterError naming both periods."""
    ratio = value / base
    k = round(ratio)
    if k < 1 or abs(ratio - k) > 1e-9 * max(1.0, ratio):
        raise ParameterError(f"{name} ({value:g} s) must be an integer multiple of "
                             f"{base_name} ({base:g} s)")
    return int(k)


def _travel_limit(value, nc: int) -> float | list[float] | None:
    """The travel limit checked: None, one number > 0 (m), or n_c of them."""
    if value is None:
        return None
    if np.ndim(value) == 0:
        return number("travel_limit", value, "m", low=0.0, strict=True)
    return vector("travel_limit", value, nc, "m", low=0.0, strict=True).tolist()


class MPC:
    """Constrained linear MPC of any vehicle (OSQP, warm-started).

    Sizes come from the vehicle's :class:`~halfcar_mj.vehicles.Layout`: n
    states and n_c actuators and road inputs (quarter 4/1, pitch and roll 8/2,
    full car 14/4, whose absolute state is regulated about its road
    equilibrium, x - E z_r). The keyword options mirror a scenario's
    ``[controllers.mpc]`` table (every key of that table is one of them,
    checked against this signature).

    Parameters
    ----------
    params : vehicle parameters, optional
        Plant the controller is designed for (the seed's pitch car, Table 2,
        when omitted): any class of :mod:`halfcar_mj.params`.
    horizon : float
        Prediction horizon in s (default 0.5).
    travel_limit : float, sequence of n_c floats, or None
        Suspension travel limit in m, one for every corner or one per corner
        (default 0.05); None drops the constraint.
    lift_off : bool
        Enforce the no-lift-off constraint at every wheel (default True).
    lift_margin : float
        Fraction of the static tire load kept as margin, 0..1 (default 0).
    u_max : float or sequence of n_c floats
        Force limit in N (default 3000, the actuators' ctrlrange); also the
        Bryson bound of R unless ``R`` is given.
    x_max : sequence of 4 or 4 n_c floats
        Bryson bounds of the cost vector (Q, as :class:`~halfcar_mj.controllers.LQR`)
        and the scaling of the QP variables: one per block (m, m, m/s, m/s;
        every corner) or one per entry (:func:`halfcar_mj.cost.bryson_weights`).
        Default the LQR's.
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
    #: Vehicles the controller is designed for (every one: sizes from the Layout).
    vehicles: tuple[str, ...] = VEHICLES
    _SOLVED = frozenset({"solved", "solved inaccurate"})

    def __init__(self, params=None, horizon: float = 0.5, travel_limit=0.05,  # noqa: PLR0913
                 lift_off: bool = True, lift_margin: float = 0.0, u_max=cost.DEFAULT_U_MAX,
                 x_max=cost.DEFAULT_X_MAX, Q=None, R=None, soft_weight: float = 1e4,
                 preview: bool = False, lookahead: float = 0.0, dt: float = 0.001,
                 control_dt: float = 0.01, eps_abs: float = 1e-3, eps_rel: float = 1e-3,
                 max_iter: int = 1000, polish: bool = True, precheck: bool = True) -> None:
        self.params = params_or_default(params)
        self.layout = lay = layout(self.params)
        self.n, self.nc = lay.n_states, lay.n_corners
        nc = self.nc
        self.horizon = number("horizon", horizon, "s", low=0.0, strict=True)
        self.travel_limit = _travel_limit(travel_limit, nc)
        self.lift_off = boolean("lift_off", lift_off)
        self.lift_margin = number("lift_margin", lift_margin, low=0.0, high=1.0)
        W, _ = cost.bryson_weights(nc, x_max, u_max)  # checks both
        self.x_max = 1.0 / np.sqrt(np.diag(W))  # bounds of the cost vector, every entry
        self.u_max = np.broadcast_to(np.asarray(u_max, dtype=float).ravel(), (nc,)).copy()
        self.Q, self.R = lq_weights(lay, x_max, u_max, Q, R)
        # QP scaling of the state: the Bryson bound of each state entry (the x_max
        # entries themselves for the relative states, whose cost vector is the state)
        self._scale = 1.0 / np.sqrt(np.diag(cost.state_weights(cost_matrix(self.params), W)))
        self.soft_weight = number("soft_weight", soft_weight, low=0.0, strict=True)
        self.preview = boolean("preview", preview)
        self.lookahead = number("lookahead", lookahead, "m", low=0.0)
        self.eps_abs = number("eps_abs", eps_abs, low=0.0, strict=True)
        self.eps_rel = number("eps_rel", eps_rel, low=0.0, strict=True)
        self.max_iter = integer("max_iter", max_iter, low=1)
        self.polish = boolean("polish", polish)
        self.precheck = boolean("precheck", precheck)
        self.A, self.B, self.B1, self.E_eq = road_velocity_model(lay)
        # the full car regulates x - E z_r: it reads the road heights of the observation
        self._road = None if lay.relative_state else obs_layout(self.params).road_z
        self.rows = stage_rows(lay, self.E_eq, self._travel, self.lift_off, self.lift_margin)
        self.corner_x = np.asarray(lay.corner_x, dtype=float)
        self._ctx = None
        self._w: np.ndarray | None = None
        self.hold = 1
        dt = number("dt", dt, "s", low=0.0, strict=True)
        control_dt = number("control_dt", control_dt, "s", low=0.0, strict=True)
        self._build(dt, _multiple("control_dt", control_dt, "dt", dt))
        self.reset()

    @property
    def _travel(self) -> np.ndarray | None:
        if self.travel_limit is None:
            return None
        return np.broadcast_to(np.asarray(self.travel_limit, dtype=float), (self.nc,))

    # ------------------------------------------------------------------ the QP
    def _build(self, dt: float, every: int) -> None:
        """Model, gains, QP and pre-check maps at physics step ``dt``, ``every`` steps a stage."""
        import osqp  # lazy: OSQP is needed only once an MPC is built

        self.dt, self.control_every = float(dt), int(every)
        T = dt * every
        self.control_dt = T
        self.N = N = max(1, int(round(self.horizon / T)))
        plant = held_euler(self.A, self.B, self.B1, dt, every)
        self.Phi, self.Gamma, self.E = plant
        self.K, Kw, self.P = preview_gains(self.Phi, self.Gamma, self.E, self.Q, self.R, N)
        scaled = ScaledPlant.of(plant, (self.Q, self.R, self.P), self._scale, self.u_max)
        self._Es = scaled.E
        qp = self._qp = build_qp(scaled, self.rows, self._scale, N, self.soft_weight)
        self._l, self._u = qp.l.copy(), qp.u.copy()
        self._solver = osqp.OSQP()
        self._solver.setup(qp.H, qp.q, qp.A, self._l.copy(), self._u.copy(), verbose=False,
                           eps_abs=self.eps_abs, eps_rel=self.eps_rel, polishing=self.polish,
                           warm_starting=True, max_iter=self.max_iter)
        self._precheck_maps(plant, Kw)
        self.Oz, self.Ow = road_offsets(self.rows, N, T)
        self._offsets_live = bool(np.any(self.Oz)) or (self.preview and bool(np.any(self.Ow)))
        self._warm_ok = False
        self.n_variables, self.n_constraints = qp.H.shape[0], qp.A.shape[0]

    def _precheck_maps(self, plant: tuple[np.ndarray, ...], Kw: np.ndarray) -> None:
        """Constraint values and forces of the unconstrained optimum, linear in (x0, w)."""
        N, n = self.N, self.n
        Tx, Tw, Ux, Uw = lq_rollout(plant, self.K, Kw, N)
        Cn = self.rows.C / self.rows.norm[:, None]  # normalised rows over the physical state
        Sel = np.kron(np.eye(N), Cn)
        self._Gx, self._Gw = Sel @ Tx[n:], Sel @ Tw[n:]
        self._glo = np.tile(self.rows.lower, N)
        self._ghi = np.tile(self.rows.upper, N)
        self._Fx, self._Fw = Ux, Uw
        self._umax_all = umax = np.tile(self.u_max, N)
        # Scaled warm start z = [x~, u~] from the rollout (slacks zero).
        iDx = np.kron(np.eye(N + 1), np.diag(1.0 / self._scale))
        self._Zx = np.vstack([iDx @ Tx, Ux / umax[:, None]])
        self._Zw = np.vstack([iDx @ Tw, Uw / umax[:, None]])

    def _preview_table(self, ctx) -> None:
        road_z = np.asarray(ctx.road_z, dtype=float)
        if road_z.ndim != 2 or road_z.shape[1] != self.nc:
            raise ParameterError(f"ctx.road_z must have shape (N_steps, {self.nc}), found "
                                 f"{road_z.shape}")
        w = road_velocities(road_z, self.control_every, self.control_dt, self.N + 1)
        speed = float(ctx.speed)
        if speed > 0:
            reach = preview_reach(self.corner_x, self.lookahead, True)
            n_prev = np.floor(reach / speed / self.control_dt + 1e-9).astype(int)
        else:
            n_prev = np.zeros(self.nc, dtype=int)
        self.n_preview = np.minimum(n_prev, self.N + 1)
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

    def _window(self) -> np.ndarray | None:
        """The previewed road velocities w_k .. w_{k+N} (masked per corner), or None."""
        if not self.preview:
            return None
        if self._w is None:
            raise SimulationError("MPC preview needs the road ahead: the loop must call "
                                  "prepare(ctx) before the run")
        k = self._k
        if k + self.N + 1 > self._w.shape[0]:
            raise SimulationError(f"MPC step {k} is past the run context's road "
                                  f"({self._w.shape[0] - self.N - 1} control steps)")
        return self._w[k:k + self.N + 1] * self._mask

    def _set_bounds(self, xs: np.ndarray, w: np.ndarray | None, z0: np.ndarray | None) -> None:
        """Write this step's initial state and road terms into the QP's bounds."""
        n, N, qp = self.n, self.N, self._qp
        lo, hi = self._l, self._u
        lo[:n] = xs
        hi[:n] = xs
        if w is not None:
            d = (w[:-1] @ self._Es.T).ravel()  # x_{j+1} - Phi x_j - Gamma u_j = E w_j
            lo[n:n * (N + 1)] = d
            hi[n:n * (N + 1)] = d
        o = self._offsets(w, z0)
        if o is not None:
            nl, nu_ = qp.low_rows.size, qp.up_rows.size
            lo[qp.low_at:qp.low_at + nl] = qp.l[qp.low_at:qp.low_at + nl] - o[qp.low_rows]
            hi[qp.up_at:qp.up_at + nu_] = qp.u[qp.up_at:qp.up_at + nu_] - o[qp.up_rows]

    def _offsets(self, w: np.ndarray | None, z0: np.ndarray | None) -> np.ndarray | None:
        """The road's share of the normalised constraint values (None when it is zero)."""
        if not self._offsets_live:
            return None
        o = np.zeros(self.Oz.shape[0])
        if z0 is not None:
            o += self.Oz @ z0
        if w is not None:
            o += self.Ow @ w.ravel()
        return o

    def _lq_move(self, x0: np.ndarray, wf: np.ndarray | None,
                 o: np.ndarray | None) -> np.ndarray | None:
        """The unconstrained optimum's first move if it satisfies every constraint, else None."""
        g = self._Gx @ x0
        uu = self._Fx @ x0
        if wf is not None:
            g += self._Gw @ wf
            uu += self._Fw @ wf
        if o is not None:
            g += o
        tol = 1e-9
        if (np.all(g >= self._glo - tol * np.abs(self._glo))
                and np.all(g <= self._ghi + tol * np.abs(self._ghi))
                and np.all(np.abs(uu) <= self._umax_all)):
            return np.array(uu[:self.nc])
        return None

    def _solve(self, obs: np.ndarray) -> np.ndarray:
        """One re-solve: the constrained plan's first move from this observation, N."""
        t0 = time.perf_counter()
        c0 = time.thread_time()
        x0 = np.asarray(obs[:self.n], dtype=float)
        z0 = None
        if self._road is not None:  # the full car: the deviation from the road equilibrium
            z0 = np.asarray(obs[self._road], dtype=float)
            x0 = x0 - self.E_eq @ z0
        w = self._window()
        wf = w[:-1].ravel() if w is not None else None
        if self.precheck:
            u = self._lq_move(x0, wf, self._offsets(w, z0))
            if u is not None:
                self._record(t0, c0, qp=False)
                self.skipped_steps += 1
                self._warm_ok = False
                self._k += 1
                return u
        self._set_bounds(x0 / self._scale, w, z0)
        self._solver.update(l=self._l, u=self._u)
        if not self._warm_ok:  # previous step skipped the QP: start from the LQ rollout
            z = self._Zx @ x0 + (self._Zw @ wf if wf is not None else 0.0)
            self._solver.warm_start(x=np.concatenate([z, np.zeros(self._qp.ns)]))
        res = self._solver.solve(raise_error=False)  # the status is checked below
        self._warm_ok = True
        self._record(t0, c0, qp=True)
        self.solve_times.append(float(res.info.solve_time))
        self.iterations.append(int(res.info.iter))
        self._check_status(res)
        nx, nu = self._qp.nx, self._qp.nu
        slack = res.x[nx + nu:]
        if slack.size:
            smax = float(slack.max())
            if smax > 1e-6:
                self.violation_steps += 1
                self.max_violation = max(self.max_violation, smax)
        self._k += 1
        return np.clip(self.u_max * res.x[nx:nx + self.nc], -self.u_max, self.u_max)

    def _record(self, t0: float, c0: float, qp: bool) -> None:
        self.step_times.append(time.perf_counter() - t0)
        self.step_cpu_times.append(time.thread_time() - c0)
        self.qp_used.append(qp)

    def _check_status(self, res) -> None:
        """Count an inaccurate solve; raise on a failed one."""
        status = res.info.status
        if status not in self._SOLVED:
            if status == "maximum iterations reached" and res.x is not None and np.all(
                    np.isfinite(res.x)):
                self.inaccurate_steps += 1
            else:
                raise SimulationError(f"MPC step {self._k}: OSQP returned {status!r}")
        elif status != "solved":
            self.inaccurate_steps += 1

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

