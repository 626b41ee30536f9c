"""The pieces of the MPC's quadratic program, for any vehicle (:mod:`halfcar_mj.controllers.mpc`).

- :func:`stage_rows`: the soft constraints of one stage (travel per corner,
  no lift-off per wheel) over the deviation state, the road heights and velocities;
- :func:`build_qp`: the sparse QP over the horizon, in scaled variables;
- :func:`lq_rollout`: the rollout of the unconstrained optimum, linear in (x0, w)
  (the pre-check);
- :func:`road_offsets`: the road's share of the constraint values over the horizon.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from halfcar_mj.analytic import cost_matrix
from halfcar_mj.vehicles import Layout


# ------------------------------------------------------------------ constraint rows
@dataclass(frozen=True)
class StageRows:
    """The soft constraints of one stage: ``lower <= (C x + Cz z_r + Dw w) / norm <= upper``.

    x is the deviation state (:func:`~halfcar_mj.controllers.preview.road_velocity_model`),
    z_r the road heights (m) and w the road velocities (m/s) under the wheels.
    Each row is normalised by its limit, so a slack is a violation as a
    fraction of the travel limit or of the static tire load.

    Attributes
    ----------
    C : numpy.ndarray, shape (r, n)
    Cz, Dw : numpy.ndarray, shape (r, n_c)
    lower, upper : numpy.ndarray, shape (r,)
        Normalised bounds (infinite where a side is free).
    norm : numpy.ndarray, shape (r,)
        The limit of each row, m (travel) or N (static tire load).
    names : tuple of str
        ``"travel"`` or ``"tire"`` per row.
    """

    C: np.ndarray
    Cz: np.ndarray
    Dw: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    norm: np.ndarray
    names: tuple[str, ...]

    @property
    def size(self) -> int:
        """Rows per stage, r."""
        return self.C.shape[0]


def stage_rows(lay: Layout, E_eq: np.ndarray, travel_limit: np.ndarray | None,
               lift_off: bool, lift_margin: float) -> StageRows:
    """Travel rows per corner and no-lift-off rows per wheel, for any vehicle.

    Built from the cost vector e = C_e x (:func:`~halfcar_mj.analytic.cost_matrix`:
    travel, tire deflection with the road at zero, corner and wheel
    velocities): travel = e_travel, dynamic tire load = -k_t (z_u - z_r)
    - c_t (z_u' - w). The full car's e holds z_u (its tire block) and x = x~ +
    E z_r, which gives the road-height columns Cz; the relative states have Cz = 0.

    Parameters
    ----------
    lay : Layout
        The vehicle.
    E_eq : numpy.ndarray, shape (n, n_c)
        Equilibrium map (zero for relative states).
    travel_limit : numpy.ndarray of n_c floats or None
        Travel limit per corner, m (None: no travel rows).
    lift_off : bool
        Add the no-lift-off rows.
    lift_margin : float
        Fraction of the static tire load kept as margin.
    """
    nc, n = lay.n_corners, lay.n_states
    Ce = cost_matrix(lay.params)
    travel, tire, _, wheel_v = (Ce[b * nc:(b + 1) * nc] for b in range(4))
    road = np.zeros((nc, nc)) if lay.relative_state else np.eye(nc)  # z_r in the tire block
    parts = []
    if travel_limit is not None:
        parts.append((travel, travel @ E_eq, np.zeros((nc, nc)), -1.0, 1.0, travel_limit,
                      "travel"))
    if lift_off:
        kt = np.array([c.tire_stiffness for c in lay.corners])[:, None]
        ct = np.array([c.tire_damping for c in lay.corners])[:, None]
        parts.append((-kt * tire - ct * wheel_v, -kt * (tire @ E_eq - road) - ct * (wheel_v @ E_eq),
                      np.diag(ct[:, 0]), -(1.0 - lift_margin), np.inf, lay.static_tire_load,
                      "tire"))
    if not parts:
        empty = np.zeros((0, nc))
        return StageRows(np.zeros((0, n)), empty, empty, np.zeros(0), np.zeros(0), np.zeros(0),
                         ())
    return StageRows(
        np.vstack([p[0] for p in parts]), np.vstack([p[1] for p in parts]),
        np.vstack([p[2] for p in parts]),
        np.concatenate([np.full(nc, p[3]) for p in parts]),
        np.concatenate([np.full(nc, p[4]) for p in parts]),
        np.concatenate([np.broadcast_to(np.asarray(p[5], dtype=float), (nc,)) for p in parts]),
        tuple(p[6] for p in parts for _ in range(nc)))


# ------------------------------------------------------------------ the QP
@dataclass(frozen=True)
class ScaledPlant:
    """Discrete plant and weights in the QP's variables x = Dx x~, u = Du u~.

    Attributes
    ----------
    Phi, Gamma, E : numpy.ndarray
        x~+ = Phi x~ + Gamma u~ + E w.
    Q, R, P : numpy.ndarray
        Stage, force and terminal weights on x~ and u~.
    """

    Phi: np.ndarray
    Gamma: np.ndarray
    E: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    P: np.ndarray

    @classmethod
    def of(cls, plant: tuple[np.ndarray, ...], weights: tuple[np.ndarray, ...],
           x_scale: np.ndarray, u_scale: np.ndarray) -> ScaledPlant:
        """Scale ``plant`` = (Phi, Gamma, E) and ``weights`` = (Q, R, P) by Dx, Du."""
        Phi, Gam, E = plant
        Q, R, P = weights
        Dx, Du, iDx = np.diag(x_scale), np.diag(u_scale), np.diag(1.0 / x_scale)
        return cls(iDx @ Phi @ Dx, iDx @ Gam @ Du, iDx @ E, Dx @ Q @ Dx, Du @ R @ Du,
                   Dx @ P @ Dx)


@dataclass(frozen=True)
class QP:
    """The sparse QP ``min 1/2 z'Hz + q'z, l <= A z <= u`` over z = [x~, u~, s].

    Attributes
    ----------
    H, A : scipy.sparse.csc_matrix or csc_array
    q, l, u : numpy.ndarray
        ``l`` and ``u`` are the base bounds (initial state and road terms zero).
    nx, nu, ns : int
        Sizes of the state, force and slack blocks of z.
    low_at, up_at : int
        First row of the lower-bounded and of the upper-bounded constraint blocks.
    low_rows, up_rows : numpy.ndarray of int
        Their rows in the stage-major list of constraint values (stage k, row i:
        k r + i), to shift the bounds by the road terms.
    """

    H: sp.csc_matrix | sp.csc_array
    q: np.ndarray
    A: sp.csc_matrix | sp.csc_array
    l: np.ndarray  # noqa: E741 (OSQP's name)
    u: np.ndarray
    nx: int
    nu: int
    ns: int
    low_at: int
    up_at: int
    low_rows: np.ndarray
    up_rows: np.ndarray


def build_qp(plant: ScaledPlant, rows: StageRows, x_scale: np.ndarray, N: int,
             soft_weight: float) -> QP:
    """The MPC's QP over N stages (module docstring), in scaled variables.

    Parameters
    ----------
    plant : ScaledPlant
    rows : StageRows
        Physical rows; scaled here by ``x_scale``.
    x_scale : numpy.ndarray, shape (n,)
        Dx.
    N : int
        Stages.
    soft_weight : float
        rho (linear slack penalty; the quadratic one is rho / 10).
    """
    n, m = plant.Gamma.shape
    r = rows.size
    nx, nu, ns = n * (N + 1), m * N, r * N
    eye_n = sp.eye(N)
    H = sp.block_diag([sp.kron(eye_n, plant.Q), plant.P, sp.kron(eye_n, plant.R),
                       sp.eye(ns) * (soft_weight / 10.0)], format="csc") * 2.0
    q = np.zeros(nx + nu + ns)
    q[nx + nu:] = soft_weight
    # Equalities: x_0 = x_init; x_{k+1} - Phi x_k - Gamma u_k = E w_k.
    Ax = (sp.kron(sp.eye(N + 1), -sp.eye(n))
          + sp.kron(sp.csc_matrix(sp.eye(N + 1, k=-1)), sp.csc_matrix(plant.Phi)))
    Bu = sp.kron(sp.csc_matrix(sp.vstack([sp.csc_matrix((1, N)), eye_n])),
                 sp.csc_matrix(plant.Gamma))
    blocks = [sp.hstack([-Ax, -Bu, sp.csc_matrix((nx, ns))]),
              sp.hstack([sp.csc_matrix((nu, nx)), sp.eye(nu), sp.csc_matrix((nu, ns))])]
    lo = [np.zeros(nx), -np.ones(nu)]  # force bounds on the scaled u: |u~| <= 1
    hi = [np.zeros(nx), np.ones(nu)]
    Cs = (rows.C / rows.norm[:, None]) * x_scale[None, :]
    sel = sp.csc_matrix(sp.hstack([sp.csc_matrix((N, 1)), eye_n]))  # picks stages 1..N
    slack = sp.eye(ns, format="csr")
    at, picked = [], []
    for side, bound in ((1.0, rows.lower), (-1.0, rows.upper)):  # C x + s >= l, C x - s <= u
        idx = np.flatnonzero(np.isfinite(bound))
        stage_major = (np.arange(N)[:, None] * r + idx[None, :]).ravel()
        at.append(sum(len(v) for v in lo))
        picked.append(stage_major)
        blocks.append(sp.hstack([sp.kron(sel, sp.csc_matrix(Cs[idx])),
                                 sp.csc_matrix((stage_major.size, nu)), side * slack[stage_major]]))
        b = np.tile(bound[idx], N)
        free = np.full(b.size, np.inf)
        lo.append(b if side > 0 else -free)
        hi.append(free if side > 0 else b)
    blocks.append(sp.hstack([sp.csc_matrix((ns, nx + nu)), sp.eye(ns)]))  # s >= 0
    lo.append(np.zeros(ns))
    hi.append(np.full(ns, np.inf))
    return QP(H, q, sp.vstack(blocks, format="csc"), np.concatenate(lo), np.concatenate(hi),
              nx, nu, ns, at[0], at[1], picked[0], picked[1])


# ------------------------------------------------------------------ rollout maps
def lq_rollout(plant: tuple[np.ndarray, ...], K: np.ndarray, Kw: np.ndarray,
               N: int) -> tuple[np.ndarray, ...]:
    """Rollout of the unconstrained optimum: X = Tx x0 + Tw w, U = Ux x0 + Uw w.

    u_k = -K x_k - sum_{j>=k} K_{j-k} w_j (terminal P, w = 0 beyond the horizon).

    Parameters
    ----------
    plant : (Phi, Gamma, E)
        The physical discrete plant.
    K, Kw : numpy.ndarray
        :func:`~halfcar_mj.controllers.preview.preview_gains`' gains (N windows).
    N : int
        Stages.

    Returns
    -------
    Tx, Tw, Ux, Uw : numpy.ndarray
        Shapes (n (N+1), n), (n (N+1), n_w N), (m N, n), (m N, n_w N); w is
        stage-major (w_0 .. w_{N-1}).
    """
    Phi, Gam, E = plant
    n, m = Gam.shape
    nw = E.shape[1]
    Tx = np.zeros((n * (N + 1), n))
    Tw = np.zeros((n * (N + 1), nw * N))
    Ux = np.zeros((m * N, n))
    Uw = np.zeros((m * N, nw * N))
    Tx[:n] = np.eye(n)
    Ac = Phi - Gam @ K
    for k in range(N):
        ff = np.zeros((m, nw * N))
        for j in range(k, N):
            ff[:, nw * j:nw * (j + 1)] = Kw[j - k]
        xk, wk = Tx[k * n:(k + 1) * n], Tw[k * n:(k + 1) * n]
        Ux[k * m:(k + 1) * m] = -K @ xk
        Uw[k * m:(k + 1) * m] = -K @ wk - ff
        Tx[(k + 1) * n:(k + 2) * n] = Ac @ xk
        Tw[(k + 1) * n:(k + 2) * n] = Ac @ wk - Gam @ ff
        Tw[(k + 1) * n:(k + 2) * n, nw * k:nw * (k + 1)] += E
    return Tx, Tw, Ux, Uw


def road_offsets(rows: StageRows, N: int, T: float) -> tuple[np.ndarray, np.ndarray]:
    """The road's share of the normalised constraint values at stages 1..N: Oz z0 + Ow w.

    Over the horizon z_r,j = z0 + T sum_{i<j} w_i; row i of stage j gets
    (Cz z_r,j + Dw w_j) / norm.

    Parameters
    ----------
    rows : StageRows
    N : int
        Stages.
    T : float
        Control period, s.

    Returns
    -------
    Oz : numpy.ndarray, shape (N r, n_c)
        Over the current road heights z0, m.
    Ow : numpy.ndarray, shape (N r, n_c (N + 1))
        Over w_0 .. w_N (stage-major), m/s.
    """
    r, nc = rows.Cz.shape
    Czn, Dwn = rows.Cz / rows.norm[:, None], rows.Dw / rows.norm[:, None]
    Oz = np.tile(Czn, (N, 1))
    Ow = np.zeros((N * r, nc * (N + 1)))
    for j in range(1, N + 1):
        block = Ow[(j - 1) * r:j * r]
        block[:, nc * j:nc * (j + 1)] = Dwn
        for i in range(j):
            block[:, nc * i:nc * (i + 1)] += T * Czn
    return Oz, Ow
