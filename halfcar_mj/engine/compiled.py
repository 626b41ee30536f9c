"""The single-car loop compiled: numba steps MuJoCo through its C API.

A Python loop around ``mujoco.mj_step`` pays the bindings' call overhead on
every step (about 1.5 µs here, against 5–9 µs for the step itself), and every
numpy write and read of the loop adds as much again. This module runs the
whole step (road write, record, linear or fuzzy command, ``mj_step``,
sensors) in one compiled loop that calls ``mj_step`` in ``libmujoco`` directly
by name, on the model and data of the Python objects
(``MjModel._address``, ``MjData._address``). MuJoCo's warnings still reach
the Python handler and the data's counters, exactly as from the bindings.

A car with nonlinear suspension elements (:mod:`halfcar_mj.suspension`) steps
in the same loops as ``mj_step1``, the elements' forces into ``qfrc_applied``
(:func:`add_element_forces`, on the arrays
:meth:`halfcar_mj.model.Vehicle.element_arrays` packs once per car), then
``mj_step2``: the Python reference's arithmetic (:func:`element_force` equals
:func:`halfcar_mj.suspension.element_force` bit for bit, tested), at the cost of
a linear car's step.

The linear command is a plain sum in column order (:func:`matvec`);
:func:`matvec_many` computes the same sums for many cars, so the batch path
stays bit-identical to this one.

numba is imported with this module, which :mod:`halfcar_mj.engine.kernel`
loads on the first run (not at ``import halfcar_mj``); the compiled code is
cached on disk (``cache=True``).
"""

from __future__ import annotations

import glob
import os

import llvmlite.binding as llvm
import mujoco
import numba
import numpy as np
from numba.core import types

# A compiled function reached as a global (not passed as an argument) keeps the cache valid.
from halfcar_mj.controllers.fuzzy import controller_forces_many


def _libmujoco() -> str:
    """Path of the MuJoCo C library the Python bindings are linked against."""
    here = os.path.dirname(mujoco.__file__)
    names = ("libmujoco.so*", "libmujoco*.dylib", "mujoco.dll")
    paths = sorted(p for name in names for p in glob.glob(os.path.join(here, name)))
    if not paths:
        raise ImportError(f"libmujoco not found beside {mujoco.__file__}")
    return paths[0]


# The symbol is resolved by name in the loaded library (so the compiled code caches);
# the pointers travel as integers (MjModel._address, MjData._address).
llvm.load_library_permanently(_libmujoco())
_mj_step = types.ExternalFunction("mj_step", types.void(types.intp, types.intp))
_mj_step1 = types.ExternalFunction("mj_step1", types.void(types.intp, types.intp))
_mj_step2 = types.ExternalFunction("mj_step2", types.void(types.intp, types.intp))


@numba.njit(cache=True)
def _pwl(x, xs, fs, n):  # pragma: no cover - compiled
    # suspension._pwl on the first n breakpoints, with numpy.interp's arithmetic inside
    # them (its slope, and exact values at the knots) and the end segments' beyond.
    last = n - 1
    if x < xs[0]:
        return fs[0] + (x - xs[0]) * (fs[1] - fs[0]) / (xs[1] - xs[0])
    if x > xs[last]:
        return fs[last] + (x - xs[last]) * (fs[last] - fs[last - 1]) / (xs[last] - xs[last - 1])
    if x == xs[last]:
        return fs[last]
    lo, hi = 0, last  # xs[lo] <= x < xs[hi]
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if xs[mid] <= x:
            lo = mid
        else:
            hi = mid
    if x == xs[lo]:
        return fs[lo]
    slope = (fs[lo + 1] - fs[lo]) / (xs[lo + 1] - xs[lo])
    return slope * (x - xs[lo]) + fs[lo]


@numba.njit(cache=True)
def element_force(el, i, delta, v):  # pragma: no cover - compiled
    """:func:`halfcar_mj.suspension.element_force` of corner i of ``el``, N.

    ``el`` is an :class:`~halfcar_mj.suspension.ElementArrays`; ``delta`` the
    travel from static equilibrium (m) and ``v`` its rate (m/s), + extension.
    The terms are summed in the order of the Python function.
    """
    f = 0.0
    n = el.n_knots[i, 0]
    if n:
        f += _pwl(delta, el.knots[i, 0, 0], el.knots[i, 0, 1], n) - el.k[i] * delta
    n = el.n_knots[i, 1]
    if n:
        f += _pwl(v, el.knots[i, 1, 0], el.knots[i, 1, 1], n) - el.c[i] * v
    stop = el.stops[i, 1]  # rebound: clearance NO_STOP (inf) when absent
    p = delta - stop[0]
    if p > 0.0:
        f += max(stop[1] * p + stop[2] * v, 0.0)
    stop = el.stops[i, 0]  # bump
    p = -delta - stop[0]
    if p > 0.0:
        f -= max(stop[1] * p - stop[2] * v, 0.0)
    return f


@numba.njit(cache=True)
def add_element_forces(el):  # pragma: no cover - compiled
    """:meth:`halfcar_mj.model.Vehicle.add_element_forces` on ``el``'s data (after mj_step1).

    Each corner's force enters ``qfrc_applied`` as -J f through its tendon's
    sparse Jacobian row.
    """
    for i in range(el.tendon.size):
        t = el.tendon[i]
        f = element_force(el, i, el.ten_length[t] - el.eq[i], el.ten_velocity[t])
        a = el.jac[i, 0]
        for j in range(a, a + el.jac[i, 1]):
            el.qfrc_applied[el.colind[j]] -= el.ten_J[j] * f


@numba.njit(cache=True)
def _physics_step(mptr, dptr, el):  # pragma: no cover - compiled
    # One MuJoCo step: mj_step, or with elements mj_step1, their forces, mj_step2.
    if el.tendon.size:
        _mj_step1(mptr, dptr)
        add_element_forces(el)
        _mj_step2(mptr, dptr)
    else:
        _mj_step(mptr, dptr)


@numba.njit(cache=True)
def matvec(G, x, out):  # pragma: no cover - compiled
    """out = G @ x, each sum in column order (G: (nu, ns), x: (ns,), out: (nu,))."""
    for i in range(G.shape[0]):
        s = 0.0
        for j in range(G.shape[1]):
            s += G[i, j] * x[j]
        out[i] = s


@numba.njit(cache=True)
def matvec_many(G, X, out):  # pragma: no cover - compiled
    """out[c] = G[c] @ X[c] for every car c, the sums of :func:`matvec`."""
    for c in range(G.shape[0]):
        for i in range(G.shape[1]):
            s = 0.0
            for j in range(G.shape[2]):
                s += G[c, i, j] * X[c, j]
            out[c, i] = s


@numba.njit(cache=True)
def _record(row, qpos, qvel, act, ctrl, mocap):  # pragma: no cover - compiled
    # The STATE_SPEC row, as mj_getState writes it: qpos, qvel, act, ctrl, mocap_pos.
    k = 0
    for v in (qpos, qvel, act, ctrl):
        for i in range(v.size):
            row[k] = v[i]
            k += 1
    for i in range(mocap.size):
        row[k] = mocap[i]
        k += 1


@numba.njit(cache=True)
def _before(k, mocap, qfrc, damped, mocap_pos, qfrc_applied, row, qpos, qvel, act,
            ctrl):  # pragma: no cover - compiled
    # Write the road of step k (mocap rows, tire-damping force), then record the row.
    _road(k, mocap, qfrc, damped, mocap_pos, qfrc_applied)
    _record(row, qpos, qvel, act, ctrl, mocap_pos)


@numba.njit(cache=True)
def _road(k, mocap, qfrc, damped, mocap_pos, qfrc_applied):  # pragma: no cover - compiled
    # The road of step k: mocap row k and (damped tires) the tire-damping force row k.
    mrow = mocap[k]
    for i in range(mocap_pos.size):
        mocap_pos[i] = mrow[i]
    if damped:
        frow = qfrc[k]
        for i in range(qfrc_applied.size):
            qfrc_applied[i] = frow[i]


@numba.njit(cache=True)
def _step(mptr, dptr, el, srow, sensordata):  # pragma: no cover - compiled
    _physics_step(mptr, dptr, el)
    for i in range(sensordata.size):
        srow[i] = sensordata[i]


@numba.njit(cache=True)
def steps_linear(mptr, dptr, k0, k1, every, mocap, qfrc, damped, G, states, sensors, qpos,
                 qvel, act, ctrl, mocap_pos, qfrc_applied, sensordata,
                 el):  # pragma: no cover - compiled
    """Steps k0..k1 of one car under ctrl = G @ row every ``every`` steps.

    ``mocap`` (n, 3 nmocap) and ``qfrc`` (n, nv) are the road writes before each
    step (``qfrc`` read only when ``damped``); ``mocap_pos`` is the data's flat view;
    ``states`` (n + 1, ns) and ``sensors`` (n, nsensordata) are written. ``el``
    (:class:`~halfcar_mj.suspension.ElementArrays`) holds the nonlinear suspension
    elements: with any, each step is mj_step1, their forces, mj_step2 (the road's
    ``qfrc`` row then must be written every step: ``damped``, zeros if undamped).
    """
    for k in range(k0, k1):
        row = states[k]
        _before(k, mocap, qfrc, damped, mocap_pos, qfrc_applied, row, qpos, qvel, act, ctrl)
        if k % every == 0:
            matvec(G, row, ctrl)
        _step(mptr, dptr, el, sensors[k], sensordata)


@numba.njit(cache=True)
def steps_fuzzy(mptr, dptr, k0, k1, every, mocap, qfrc, damped, obs_map, obs, u,
                e_idx, de_idx, scales, fp, ip, states, sensors, qpos, qvel, act, ctrl,
                mocap_pos, qfrc_applied, sensordata, el):  # pragma: no cover - compiled
    """:func:`steps_linear` with ctrl = fuzzy(obs_map @ row) (a FuzzyBank of one car)."""
    for k in range(k0, k1):
        row = states[k]
        _before(k, mocap, qfrc, damped, mocap_pos, qfrc_applied, row, qpos, qvel, act, ctrl)
        if k % every == 0:
            matvec(obs_map, row, obs[0])
            controller_forces_many(obs, e_idx, de_idx, scales, fp, ip, u)
            for i in range(ctrl.size):
                ctrl[i] = u[0, i]
        _step(mptr, dptr, el, sensors[k], sensordata)


@numba.njit(cache=True)
def open_steps(mptr, dptr, k0, k1, mocap, qfrc, damped, mocap_pos, qfrc_applied, sensordata,
               acc_adr, gravity_z, el):  # pragma: no cover - compiled
    """Steps k0..k1 of one car with its ctrl held; returns the sum of (a_z + g_z)^2.

    The environments' physics between two actions: the road of each step written
    as :func:`steps_linear` writes it, the body's vertical acceleration (sensor
    ``sensordata[acc_adr]``, gravity removed) squared and summed; then the road
    of step k1 is written (the state the next observation sees). ``el``: the
    nonlinear elements, as in :func:`steps_linear`.
    """
    comfort = 0.0
    for k in range(k0, k1):
        _road(k, mocap, qfrc, damped, mocap_pos, qfrc_applied)
        _physics_step(mptr, dptr, el)
        acc = sensordata[acc_adr] + gravity_z
        comfort += acc * acc
    mrow = mocap[k1]
    for i in range(mocap_pos.size):
        mocap_pos[i] = mrow[i]
    return comfort


@numba.njit(cache=True)
def _two_sums(M, x, N, y, i):  # pragma: no cover - compiled
    # (M x)[i] + (N y)[i], summed in this order (the laws' results depend on it).
    s = 0.0
    for c in range(M.shape[1]):
        s += M[i, c] * x[c]
    for c in range(N.shape[1]):
        s += N[i, c] * y[c]
    return s


@numba.njit(cache=True)
def _ss_command(G, C, A, B, f, j, z, znew, row, ctrl):  # pragma: no cover - compiled
    # u = G row + C z + f[j]; then z <- A z + B row (a linear law with its own state).
    for i in range(ctrl.size):
        ctrl[i] = _two_sums(G, row, C, z, i) + f[j, i]
    for i in range(z.size):
        znew[i] = _two_sums(A, z, B, row, i)
    for i in range(z.size):
        z[i] = znew[i]


@numba.njit(cache=True)
def steps_statespace(mptr, dptr, k0, k1, every, mocap, qfrc, damped, G, C, A, B, f, z, znew,
                     states, sensors, qpos, qvel, act, ctrl, mocap_pos, qfrc_applied,
                     sensordata, el):  # pragma: no cover - compiled
    """:func:`steps_linear` with a linear law with state: u = G row + C z + f[k // every],
    z <- A z + B row at every control instant (H-infinity, road preview)."""
    for k in range(k0, k1):
        row = states[k]
        _before(k, mocap, qfrc, damped, mocap_pos, qfrc_applied, row, qpos, qvel, act, ctrl)
        if k % every == 0:
            _ss_command(G, C, A, B, f, k // every, z, znew, row, ctrl)
        _step(mptr, dptr, el, sensors[k], sensordata)


@numba.njit(cache=True)
def statespace_many(G, C, A, B, f, j, Z, Znew, rows, out):  # pragma: no cover - compiled
    """:func:`steps_statespace`'s command for many cars at control instant j (car first)."""
    for c in range(G.shape[0]):
        _ss_command(G[c], C[c], A[c], B[c], f[c], j, Z[c], Znew[c], rows[c], out[c])


@numba.njit(cache=True)
def linear_steps(k0, k1, every, nq, nc, road_z, road_zdot, X, F, Dw, Ak, Bw, Ck, ff, has_ff,
                 u_max, lagged, tau, gfac, act, zk, cmd, alive, Q, Vr, U, C, Acc,
                 h):  # pragma: no cover - compiled
    """Steps k0..k1 of the linear engine, car by car (see :mod:`halfcar_mj.engine.linear`).

    Cars are the last axis of every array. X = [q, v, z_r, z_r', f] per car; at a
    control instant cmd = Dw w + Ck z (+ ff), z <- Ak z + Bw w (w = X[:2nq + nc]);
    the force is cmd clipped to +-u_max, through MuJoCo's ``filterexact`` lag
    where ``lagged``; the accelerations a = F X; then v += h a, q += h v.
    Dead cars (``alive`` False) are skipped.
    """
    nw = 2 * nq + nc
    nk = zk.shape[0]
    znew = np.empty(nk)
    for car in range(X.shape[1]):
        if not alive[car]:
            continue
        for k in range(k0, k1):
            for j in range(nc):
                X[2 * nq + j, car] = road_z[k, j, car]
                X[nw + j, car] = road_zdot[k, j, car]
            if k % every == 0:
                for i in range(nc):
                    s = 0.0
                    for j in range(nw):
                        s += Dw[i, j, car] * X[j, car]
                    cmd[i, car] = s
                if nk:
                    for i in range(nc):
                        s = 0.0
                        for j in range(nk):
                            s += Ck[i, j, car] * zk[j, car]
                        cmd[i, car] += s
                    for i in range(nk):
                        s = 0.0
                        for j in range(nk):
                            s += Ak[i, j, car] * zk[j, car]
                        s2 = 0.0
                        for j in range(nw):
                            s2 += Bw[i, j, car] * X[j, car]
                        znew[i] = s + s2
                    for i in range(nk):
                        zk[i, car] = znew[i]
                if has_ff:
                    for i in range(nc):
                        cmd[i, car] += ff[k // every, i, car]
            for i in range(nc):
                c = min(max(cmd[i, car], -u_max[i, car]), u_max[i, car])
                if lagged[car]:
                    X[nw + nc + i, car] = act[i, car]
                    act[i, car] = act[i, car] + (c - act[i, car]) / tau[car] * tau[car] * gfac[car]
                else:
                    X[nw + nc + i, car] = c
                U[k, i, car] = X[nw + nc + i, car]
                C[k, i, car] = cmd[i, car]
            for i in range(nq):
                s = 0.0
                for j in range(X.shape[0]):
                    s += F[i, j, car] * X[j, car]
                Acc[k, i, car] = s
                Q[k, i, car] = X[i, car]
                Vr[k, i, car] = X[nq + i, car]
            for i in range(nq):
                X[nq + i, car] += h[car] * Acc[k, i, car]
            for i in range(nq):
                X[i, car] += h[car] * X[nq + i, car]
