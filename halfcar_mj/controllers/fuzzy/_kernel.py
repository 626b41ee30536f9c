"""The compiled kernels of the fuzzy controller (numba, cached on disk).

One Mamdani inference (:func:`_infer`) exactly as scikit-fuzzy's
``ControlSystemSimulation.compute()`` does it (see :mod:`halfcar_mj.controllers.fuzzy`),
and the loops over it: one value, an array, one controller's forces and
:func:`controller_forces_many` (many cars sharing one rule base), which the
engine's compiled loop (:mod:`halfcar_mj.engine.compiled`) calls as a module
global so that numba's disk cache keeps working.

The pieces of :func:`_infer` are compiled with ``inline="always"``: called as
separate functions they cost about 25 % more per inference (2.7 against
2.2 us per call, ``FuzzyPD().evaluate`` on 20 000 points, thread CPU time).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from halfcar_mj.controllers.fuzzy._rules import _EPS, _frozen

# --------------------------------------------------------------------------------------
# numba kernels
#
# The tables travel as two flat arrays (few arguments keep numba's dispatch cheap):
#   ipack (int64):   [n_in, t_in, n_out, t_out, n_rules, rules (n_rules x 3, term
#                     indices e, de, u), peaks (t_out; index of the maximum of a
#                     unimodal sampled output term, -1 if not unimodal)]
#   fpack (float64): [input universe (n_in), input mf (t_in x n_in), output universe
#                     (n_out), output mf (t_out x n_out), output slopes (t_out x
#                     (n_out - 1)), output centres (t_out), output sigmas (t_out)]
# The kernels take 2-D views of fpack so that the hot loops vectorise.
# --------------------------------------------------------------------------------------

_IHEAD = 5


def pack(inputs: tuple[np.ndarray, np.ndarray], rule_idx: np.ndarray,
         outputs: tuple[np.ndarray, ...]) -> tuple[np.ndarray, np.ndarray]:
    """The tables of one rule base as the kernels' (fpack, ipack), both read-only.

    Parameters
    ----------
    inputs : (universe, mf)
        Input universe (n_in) and the input memberships sampled on it (t_in x n_in).
    rule_idx : numpy.ndarray of int, shape (n_rules, 3)
        Term indices (e, de, u) of each rule.
    outputs : (universe, mf, slopes, peaks, centers, sigmas)
        Output universe (n_out), memberships (t_out x n_out), their slopes
        (t_out x (n_out - 1)), the peak index of each unimodal term (-1 if not
        unimodal), the Gaussian centres and sigmas (t_out each).
    """
    uin, mfin = inputs
    uout, mfout, slopes, peaks, centers, sigmas = outputs
    ipack = np.concatenate(
        [
            np.array([uin.size, mfin.shape[0], uout.size, mfout.shape[0], rule_idx.shape[0]]),
            rule_idx.reshape(-1),
            peaks,
        ]
    ).astype(np.int64)
    fpack = np.concatenate(
        [uin, mfin.reshape(-1), uout, mfout.reshape(-1), slopes.reshape(-1), centers, sigmas]
    ).astype(np.float64)
    return _frozen(fpack), _frozen(ipack)


@numba.njit(cache=True, error_model="numpy")
def _work_size(ip):  # pragma: no cover - compiled
    t_in = ip[1]
    n_out = ip[2]
    t_out = ip[3]
    return 2 * t_in + 2 * t_out + n_out + t_out * (n_out - 1)


@numba.njit(cache=True, error_model="numpy")
def _segment(x1, y1, x2, y2):  # pragma: no cover - compiled
    # (6 * moment * area, 2 * area) of the linear piece from (x1, y1) to (x2, y2);
    # the same integral as skfuzzy's rectangle / triangle / trapezoid cases.
    dx = x2 - x1
    s = y1 + y2
    return dx * (dx * (2.0 * y2 + y1) + 3.0 * x1 * s), dx * s


@numba.njit(cache=True, error_model="numpy", fastmath={"reassoc", "contract"})
def _universe_sums(uni, agg):  # pragma: no cover - compiled
    # Sum of _segment over consecutive universe points (vectorised; only rounding
    # differs from a sequential sum).
    sm = 0.0
    sa = 0.0
    for k in range(uni.shape[0] - 1):
        x1 = uni[k]
        dx = uni[k + 1] - x1
        y1 = agg[k]
        y2 = agg[k + 1]
        s = y1 + y2
        sm += dx * (dx * (2.0 * y2 + y1) + 3.0 * x1 * s)
        sa += dx * s
    return sm, sa


@numba.njit(cache=True, error_model="numpy")
def _segment_index(x, uni, inv_h):  # pragma: no cover - compiled
    # j with uni[j] <= x < uni[j + 1] (j = n - 2 at the top), as numpy.interp finds it.
    n = uni.shape[0]
    j = int((x - uni[0]) * inv_h)
    if j < 0:
        j = 0
    elif j > n - 2:
        j = n - 2
    while j > 0 and uni[j] > x:
        j -= 1
    while j < n - 2 and uni[j + 1] <= x:
        j += 1
    return j


@numba.njit(cache=True, error_model="numpy")
def _fuzzify(x, uni, inv_h, mf, out):  # pragma: no cover - compiled
    # numpy.interp(x, uni, mf[t]) for every term t; x is already inside the universe.
    n = uni.shape[0]
    if x == uni[n - 1]:
        for t in range(mf.shape[0]):
            out[t] = mf[t, n - 1]
        return
    j = _segment_index(x, uni, inv_h)
    xj = uni[j]
    if xj == x:
        for t in range(mf.shape[0]):
            out[t] = mf[t, j]
        return
    dx = uni[j + 1] - xj
    for t in range(mf.shape[0]):
        y0 = mf[t, j]
        slope = (mf[t, j + 1] - y0) / dx
        out[t] = slope * (x - xj) + y0


@numba.njit(cache=True, error_model="numpy")
def _crossing(uni, row, k, c):  # pragma: no cover - compiled
    # skfuzzy's _interp_universe_fast on the segment k of one sampled term.
    return uni[k] + (c - row[k]) * (uni[k + 1] - uni[k]) / (row[k + 1] - row[k])


@numba.njit(cache=True, error_model="numpy")
def _above(m, c, strict):  # pragma: no cover - compiled
    return (m > c) if strict else (m >= c)


@numba.njit(cache=True, error_model="numpy", inline="always")
def _tables(fp, ip):  # pragma: no cover - compiled
    # 2-D views of fpack: input universe and mf, output universe, mf, slopes, centres, sigmas.
    n_in, t_in, n_out, t_out = ip[0], ip[1], ip[2], ip[3]
    o = 0
    uin = fp[o : o + n_in]
    o += n_in
    mfin = fp[o : o + t_in * n_in].reshape((t_in, n_in))
    o += t_in * n_in
    uout = fp[o : o + n_out]
    o += n_out
    mfout = fp[o : o + t_out * n_out].reshape((t_out, n_out))
    o += t_out * n_out
    slout = fp[o : o + t_out * (n_out - 1)].reshape((t_out, n_out - 1))
    o += t_out * (n_out - 1)
    ctr = fp[o : o + t_out]
    o += t_out
    return uin, mfin, uout, mfout, slout, ctr, fp[o : o + t_out]


@numba.njit(cache=True, error_model="numpy", inline="always")
def _fire(mu_e, mu_de, ip, cut, used):  # pragma: no cover - compiled
    # Rule firing (min AND) and max accumulation per output term.
    for t in range(cut.shape[0]):
        cut[t] = 0.0
        used[t] = 0.0
    for r in range(ip[4]):
        w = mu_e[ip[_IHEAD + 3 * r]]
        v = mu_de[ip[_IHEAD + 3 * r + 1]]
        if v < w:
            w = v
        t = ip[_IHEAD + 3 * r + 2]
        used[t] = 1.0
        if w > cut[t]:
            cut[t] = w


@numba.njit(cache=True, error_model="numpy", inline="always")
def _aggregate(mfout, cut, used, agg):  # pragma: no cover - compiled
    # The clipped memberships of the used terms, max-aggregated on the universe points.
    for k in range(agg.shape[0]):
        agg[k] = 0.0
    for t in range(mfout.shape[0]):
        if used[t] == 0.0:
            continue
        c = cut[t]
        row = mfout[t]
        for k in range(agg.shape[0]):
            m = row[k]
            m = c if m > c else m
            a = agg[k]
            agg[k] = m if m > a else a


@numba.njit(cache=True, error_model="numpy", inline="always")
def _unimodal_crossings(uout, row, c, pk, center, sigma, cross, n_cross):  # pragma: no cover
    # Unimodal samples: at most one crossing on each side of the peak. The inverse
    # Gaussian (center, sigma) gives a first guess that is corrected on the samples.
    strict = c == 0.0
    n_out = uout.shape[0]
    if not _above(row[pk], c, strict):
        return n_cross
    if strict:
        ga = 0.0
        gb = n_out - 1.0
    elif c >= 1.0:
        ga = float(pk)
        gb = float(pk)
    else:
        inv_h = (n_out - 1) / (uout[n_out - 1] - uout[0])
        half = sigma * math.sqrt(-2.0 * math.log(c))
        ga = math.ceil((center - half - uout[0]) * inv_h)
        gb = math.floor((center + half - uout[0]) * inv_h)
    a = int(min(max(ga, 0.0), float(pk)))
    while a > 0 and _above(row[a - 1], c, strict):
        a -= 1
    while a < pk and not _above(row[a], c, strict):
        a += 1
    if a > 0 and n_cross < cross.shape[0]:
        cross[n_cross] = _crossing(uout, row, a - 1, c)
        n_cross += 1
    b = int(min(max(gb, float(pk)), n_out - 1.0))
    while b < n_out - 1 and _above(row[b + 1], c, strict):
        b += 1
    while b > pk and not _above(row[b], c, strict):
        b -= 1
    if b < n_out - 1 and n_cross < cross.shape[0]:
        cross[n_cross] = _crossing(uout, row, b, c)
        n_cross += 1
    return n_cross


@numba.njit(cache=True, error_model="numpy", inline="always")
def _scan_crossings(uout, row, c, cross, n_cross):  # pragma: no cover - compiled
    # Any sampled shape: every sign change of (row - c) along the universe.
    strict = c == 0.0
    prev = _above(row[0], c, strict)
    for k in range(uout.shape[0] - 1):
        nxt = _above(row[k + 1], c, strict)
        if nxt != prev and n_cross < cross.shape[0]:
            cross[n_cross] = _crossing(uout, row, k, c)
            n_cross += 1
        prev = nxt
    return n_cross


@numba.njit(cache=True, error_model="numpy", inline="always")
def _sort(cross, n):  # pragma: no cover - compiled
    # Insertion sort of the first n crossing points (few: two per Gaussian at most).
    for a in range(1, n):
        key = cross[a]
        b = a - 1
        while b >= 0 and cross[b] > key:
            cross[b + 1] = cross[b]
            b -= 1
        cross[b + 1] = key


@numba.njit(cache=True, error_model="numpy", inline="always")
def _aggregate_at(x, j, xj, slout, mfout, cut, used):  # pragma: no cover - compiled
    # The aggregate at x inside universe segment j (starting at xj): max of clipped terms.
    d = x - xj
    y = 0.0
    for t in range(mfout.shape[0]):
        if used[t] == 0.0:
            continue
        m = slout[t, j] * d + mfout[t, j]
        m = cut[t] if m > cut[t] else m
        y = m if m > y else y
    return y


@numba.njit(cache=True, error_model="numpy", inline="always")
def _centroid(uout, agg, cross, n_cross, slout, mfout, cut, used):  # pragma: no cover
    # Centroid of the piecewise-linear aggregate on the union of the universe and the
    # (sorted) crossing points: first over the universe alone, then each universe
    # segment holding crossing points is replaced by its refined pieces.
    n_out = uout.shape[0]
    u_lo = uout[0]
    u_hi = uout[n_out - 1]
    inv_h = (n_out - 1) / (u_hi - u_lo)
    sm, sa = _universe_sums(uout, agg)
    q = 0
    while q < n_cross:
        x = cross[q]
        if not (u_lo < x < u_hi):
            q += 1  # on or (by round-off) just outside the ends: nothing to refine
            continue
        j = _segment_index(x, uout, inv_h)
        xa = uout[j]
        if x == xa:
            q += 1  # a universe point already
            continue
        x0 = xa
        xb = uout[j + 1]
        ya = agg[j]
        yb = agg[j + 1]
        dm, da = _segment(xa, ya, xb, yb)
        sm -= dm
        sa -= da
        while q < n_cross and cross[q] < xb:
            x = cross[q]
            q += 1
            if x == xa:
                continue  # exact duplicate
            y = _aggregate_at(x, j, x0, slout, mfout, cut, used)
            dm, da = _segment(xa, ya, x, y)
            sm += dm
            sa += da
            xa = x
            ya = y
        dm, da = _segment(xa, ya, xb, yb)
        sm += dm
        sa += da
    # skfuzzy divides by max(area, eps); sm and sa carry factors 6 and 2.
    return (sm / 6.0) / max(0.5 * sa, _EPS)


@numba.njit(cache=True, error_model="numpy")
def _infer(e, de, fp, ip, work):  # pragma: no cover - compiled
    # One Mamdani inference as skfuzzy's ControlSystemSimulation.compute() does it.
    if e != e or de != de:
        return np.nan
    uin, mfin, uout, mfout, slout, ctr, sig = _tables(fp, ip)
    n_in, t_in, n_out, t_out = ip[0], ip[1], ip[2], ip[3]
    o_peaks = _IHEAD + 3 * ip[4]
    mu_e = work[0:t_in]
    mu_de = work[t_in : 2 * t_in]
    cut = work[2 * t_in : 2 * t_in + t_out]
    used = work[2 * t_in + t_out : 2 * t_in + 2 * t_out]
    agg = work[2 * t_in + 2 * t_out : 2 * t_in + 2 * t_out + n_out]
    cross = work[2 * t_in + 2 * t_out + n_out :]
    # Clip to the universe (clip_to_bounds=True), then fuzzify by interpolation.
    lo = uin[0]
    hi = uin[n_in - 1]
    e = hi if e > hi else (lo if e < lo else e)
    de = hi if de > hi else (lo if de < lo else de)
    inv_h_in = (n_in - 1) / (hi - lo)
    _fuzzify(e, uin, inv_h_in, mfin, mu_e)
    _fuzzify(de, uin, inv_h_in, mfin, mu_de)
    _fire(mu_e, mu_de, ip, cut, used)
    _aggregate(mfout, cut, used, agg)
    # The points where each sampled output membership crosses its cut level (strict
    # test for a zero cut, as skfuzzy).
    n_cross = 0
    for t in range(t_out):
        if used[t] == 0.0:
            continue
        pk = ip[o_peaks + t]
        if pk >= 0:
            n_cross = _unimodal_crossings(uout, mfout[t], cut[t], pk, ctr[t], sig[t], cross,
                                          n_cross)
        else:
            n_cross = _scan_crossings(uout, mfout[t], cut[t], cross, n_cross)
    _sort(cross, n_cross)
    return _centroid(uout, agg, cross, n_cross, slout, mfout, cut, used)


@numba.njit(cache=True, error_model="numpy")
def _evaluate_scalar(e, de, fp, ip):  # pragma: no cover - compiled
    work = np.empty(_work_size(ip))
    return _infer(e, de, fp, ip, work)


@numba.njit(cache=True, error_model="numpy")
def _evaluate_array(e, de, out, fp, ip):  # pragma: no cover - compiled
    work = np.empty(_work_size(ip))
    for k in range(e.shape[0]):
        out[k] = _infer(e[k], de[k], fp, ip, work)


@numba.njit(cache=True, error_model="numpy")
def _controller_forces(obs, e_idx, de_idx, scales, fp, ip):  # pragma: no cover - compiled
    # One rule base per actuator a: e = obs[e_idx[a]] / e_scale, de = obs[de_idx[a]] /
    # de_scale; scales = [1/e_scale, 1/de_scale, force_scale].
    work = np.empty(_work_size(ip))
    n = e_idx.shape[0]
    forces = np.empty(n)
    for a in range(n):
        u = _infer(obs[e_idx[a]] * scales[0], obs[de_idx[a]] * scales[1], fp, ip, work)
        forces[a] = scales[2] * u
    return forces


@numba.njit(cache=True, error_model="numpy")
def controller_forces_many(obs, e_idx, de_idx, scales, fp, ip, out):  # pragma: no cover
    """The forces of many cars sharing one rule base (compiled; :class:`FuzzyBank`).

    Row c of ``obs``, ``e_idx``, ``de_idx``, ``scales`` is car c's; ``out[c, a]``
    receives its force on actuator a, N (the arithmetic of one controller's call).
    """
    work = np.empty(_work_size(ip))
    for c in range(obs.shape[0]):
        for a in range(e_idx.shape[1]):
            u = _infer(obs[c, e_idx[c, a]] * scales[c, 0], obs[c, de_idx[c, a]] * scales[c, 1],
                       fp, ip, work)
            out[c, a] = scales[c, 2] * u
