"""Mamdani fuzzy PD controller of the seed paper (section 3.1), one per axle.

Each axle has its own copy of the same two-input, one-output Mamdani system:

* inputs ``e`` (an error) and ``de`` (its rate), each divided by a gain so the
  working range is [-1, 1], each with five Gaussian membership functions
  labelled ``-2, -1, 0, +1, +2``;
* output ``u`` on [-1, 1] with nine Gaussian membership functions labelled
  ``-4 ... +4``; the actuator force is ``force_scale * u``;
* the 25-rule table ``(e is i) AND (de is j) -> (u is -(i + j))``;
* ``min`` for AND, ``min`` implication (clipping), ``max`` aggregation and
  centroid defuzzification.

:class:`FuzzyPD` is the inference system on normalised quantities. Its
:meth:`FuzzyPD.to_skfuzzy` builds the same system with scikit-fuzzy, and its
:meth:`FuzzyPD.evaluate` reproduces ``skfuzzy.control.ControlSystemSimulation``
``.compute()`` to round-off at a few microseconds per call (numba), which is
what the simulation loop uses. The details that are replicated from
scikit-fuzzy 0.5.0 are:

* memberships are sampled on a discrete universe and inputs are fuzzified by
  linear interpolation of the samples (``numpy.interp``), not by evaluating the
  Gaussian;
* inputs outside the universe are clipped to it (``clip_to_bounds=True``);
* output terms that no rule names are left out of the aggregation;
* before aggregation the output universe is refined with every point where a
  sampled output membership crosses its cut level (linear interpolation
  between samples; a strict ``>`` test for a zero cut), merged with the
  universe without exact duplicates (``numpy.union1d``); the clipped
  memberships are interpolated onto that grid and max-aggregated there;
* the centroid is the exact centroid of the piecewise-linear aggregate on that
  grid (trapezoid moments), divided by ``max(area, eps)``. Points where two
  clipped terms intersect are *not* added to the grid, so this is the centroid
  of skfuzzy's piecewise-linear approximation, and every crossing point
  matters however small its cut (dropping those of cuts below 1e-6 would
  shift the output by ~1e-5); all of them are kept.

:class:`FuzzyPDController` wraps one :class:`FuzzyPD` into the controller
protocol of :mod:`halfcar_mj.controllers.base`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numba
import numpy as np

from halfcar_mj._names import VEHICLES
from halfcar_mj.controllers.base import obs_layout
from halfcar_mj.errors import ParameterError

__all__ = [
    "DEFAULT_N_INPUT",
    "DEFAULT_N_OUTPUT",
    "ERROR_MODES",
    "SEED_RULES",
    "FuzzyPD",
    "FuzzyPDController",
    "crossing_sigma",
]

#: Default number of points of the discretised input universe on [-1, 1].
DEFAULT_N_INPUT: int = 201
#: Default number of points of the discretised output universe on [-1, 1].
DEFAULT_N_OUTPUT: int = 201

#: Ratio sigma / spacing at which neighbouring Gaussians cross at membership 0.5.
_HALF_CROSSING: float = 0.5 / math.sqrt(2.0 * math.log(2.0))

#: The seed paper's 25-rule table, rows ``(e_label, de_label, u_label)``.
SEED_RULES: tuple[tuple[int, int, int], ...] = tuple(
    (i, j, -(i + j)) for i in range(-2, 3) for j in range(-2, 3)
)

#: Allowed values of :class:`FuzzyPDController`'s ``error`` option.
ERROR_MODES: tuple[str, ...] = ("corner", "suspension")

_EPS = float(np.finfo(float).eps)
#: Narrowest Gaussian accepted (normalised units); narrower ones cannot be sampled.
_MIN_SIGMA = 1e-9


def crossing_sigma(spacing: float) -> float:
    """Return the Gaussian width at which neighbours ``spacing`` apart cross at 0.5.

    Parameters
    ----------
    spacing : float
        Distance between neighbouring centres, in normalised units.

    Returns
    -------
    float
        ``0.5 / sqrt(2 ln 2) * spacing``, in normalised units.
    """
    return _HALF_CROSSING * spacing


def _gaussmf(x: np.ndarray, mean: float, sigma: float) -> np.ndarray:
    # Same expression as skfuzzy.gaussmf, so the samples are bitwise identical.
    return np.exp(-((x - mean) ** 2.0) / (2 * sigma**2.0))


def _symmetric_linspace(n: int) -> np.ndarray:
    # linspace(-1, 1, n) made exactly odd-symmetric: u[n-1-k] == -u[k], u[mid] == 0.
    grid = np.linspace(-1.0, 1.0, n)
    return 0.5 * (grid - grid[::-1])


def _show(value: Any) -> str:
    # One-line, bounded representation of an offending value for error messages.
    if isinstance(value, np.ndarray):
        text = np.array2string(value, separator=", ", threshold=12, max_line_width=10**6)
    else:
        text = repr(value)
    text = " ".join(text.split())
    return text if len(text) <= 120 else text[:117] + "..."


def _is_real(value: Any) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(
        value, (bool, np.bool_)
    )


def _positive(name: str, value: Any, unit: str = "") -> float:
    if not _is_real(value) or not math.isfinite(float(value)) or float(value) <= 0.0:
        unit_text = f" (in {unit})" if unit else ""
        raise ParameterError(f"{name} must be a finite number > 0{unit_text}, got {_show(value)}")
    return float(value)


def _n_points(name: str, value: Any) -> int:
    if (
        not isinstance(value, (int, np.integer))
        or isinstance(value, (bool, np.bool_))
        or not 3 <= int(value) <= 1_000_001
    ):
        raise ParameterError(f"{name} must be an integer in [3, 1000001], got {_show(value)}")
    return int(value)


def _centers(name: str, value: Any) -> np.ndarray:
    expected = (
        f"{name} must be a strictly increasing 1-D sequence of an odd number (>= 3) "
        "of finite values in [-1, 1]"
    )
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError(f"{expected}, got {_show(value)}") from None
    if (
        arr.ndim != 1
        or arr.size < 3
        or arr.size % 2 == 0
        or not np.all(np.isfinite(arr))
        or np.any(np.abs(arr) > 1.0)
        or np.any(np.diff(arr) <= 0.0)
    ):
        raise ParameterError(f"{expected}, got {_show(value)}")
    return arr


def _sigmas(name: str, value: Any, centers: np.ndarray) -> np.ndarray:
    n = centers.size
    if value is None:
        spacing = (centers[-1] - centers[0]) / (n - 1)
        return np.full(n, crossing_sigma(spacing))
    expected = f"{name} must be a finite number >= {_MIN_SIGMA:g} or a sequence of {n} of them"
    if _is_real(value):
        arr = np.full(n, float(value))
    else:
        try:
            arr = np.array(value, dtype=np.float64)
        except (TypeError, ValueError):
            raise ParameterError(f"{expected}, got {_show(value)}") from None
        if arr.shape != (n,):
            raise ParameterError(f"{expected}, got {_show(value)}")
    if not np.all(np.isfinite(arr)) or np.any(arr < _MIN_SIGMA):
        raise ParameterError(f"{expected}, got {_show(value)}")
    return arr


def _label(text: str, value: Any, half: int) -> int:
    if not isinstance(value, (int, np.integer)) or isinstance(value, (bool, np.bool_)):
        raise ParameterError(
            f"{text} must be an integer label in [{-half}, {half}], got {_show(value)}"
        )
    if not -half <= int(value) <= half:
        raise ParameterError(
            f"{text} must be an integer label in [{-half}, {half}], got {_show(value)}"
        )
    return int(value)


def _rules(value: Any, half_in: int, half_out: int) -> tuple[tuple[int, int, int], ...]:
    if value is None:
        rows = [
            (i, j, -(i + j))
            for i in range(-half_in, half_in + 1)
            for j in range(-half_in, half_in + 1)
        ]
        if any(abs(k) > half_out for _, _, k in rows):
            raise ParameterError(
                f"rules must be given explicitly when the output has only {2 * half_out + 1} "
                f"terms, got None (the default table -(i + j) needs labels up to {2 * half_in})"
            )
        return tuple(rows)
    if isinstance(value, (str, bytes)) or not isinstance(value, Iterable):
        raise ParameterError(
            "rules must be a non-empty sequence of (e_label, de_label, u_label) integer "
            f"triples, got {_show(value)}"
        )
    rows = []
    seen: dict[tuple[int, int], int] = {}
    for r, row in enumerate(value):
        if isinstance(row, (str, bytes)) or not isinstance(row, Iterable):
            raise ParameterError(
                f"rules[{r}] must be an (e_label, de_label, u_label) triple, got {_show(row)}"
            )
        items = tuple(row)
        if len(items) != 3:
            raise ParameterError(
                f"rules[{r}] must be an (e_label, de_label, u_label) triple, got {_show(row)}"
            )
        i = _label(f"rules[{r}][0] (e_label)", items[0], half_in)
        j = _label(f"rules[{r}][1] (de_label)", items[1], half_in)
        k = _label(f"rules[{r}][2] (u_label)", items[2], half_out)
        if (i, j) in seen:
            raise ParameterError(
                f"rules[{r}] repeats the antecedent (e_label, de_label) = ({i}, {j}) of "
                f"rules[{seen[(i, j)]}]; each pair may appear once, got {_show(row)}"
            )
        seen[(i, j)] = r
        rows.append((i, j, k))
    if not rows:
        raise ParameterError(
            "rules must be a non-empty sequence of (e_label, de_label, u_label) integer "
            f"triples, got {_show(value)}"
        )
    return tuple(rows)


def _label_name(label: int) -> str:
    return f"{label:+d}" if label else "0"


def _unimodal_peaks(mf: np.ndarray) -> np.ndarray:
    # Index of each row's (first) maximum if the samples rise then fall, else -1.
    peaks = np.full(mf.shape[0], -1, dtype=np.int64)
    for t, row in enumerate(mf):
        p = int(np.argmax(row))
        if np.all(np.diff(row[: p + 1]) >= 0.0) and np.all(np.diff(row[p:]) <= 0.0):
            peaks[t] = p
    return peaks


def _frozen(arr: np.ndarray) -> np.ndarray:
    arr = np.ascontiguousarray(arr)
    arr.flags.writeable = False
    return arr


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


def _pack(
    uin, mfin, rule_idx, uout, mfout, slopes, peaks, centers, sigmas
) -> tuple[np.ndarray, np.ndarray]:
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


@numba.njit(cache=True, error_model="numpy")
def _infer(e, de, fp, ip, work):  # pragma: no cover - compiled
    # One Mamdani inference as skfuzzy's ControlSystemSimulation.compute() does it.
    if e != e or de != de:
        return np.nan
    n_in = ip[0]
    t_in = ip[1]
    n_out = ip[2]
    t_out = ip[3]
    n_rules = ip[4]
    o_peaks = _IHEAD + 3 * n_rules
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
    sig = fp[o : o + t_out]
    mu_e = work[0:t_in]
    mu_de = work[t_in : 2 * t_in]
    cut = work[2 * t_in : 2 * t_in + t_out]
    used = work[2 * t_in + t_out : 2 * t_in + 2 * t_out]
    agg = work[2 * t_in + 2 * t_out : 2 * t_in + 2 * t_out + n_out]
    cross = work[2 * t_in + 2 * t_out + n_out :]
    n_cross_max = cross.shape[0]
    u_lo = uout[0]
    u_hi = uout[n_out - 1]
    inv_h = (n_out - 1) / (u_hi - u_lo)

    # Clip to the universe (clip_to_bounds=True), then fuzzify by interpolation.
    lo = uin[0]
    hi = uin[n_in - 1]
    e = hi if e > hi else (lo if e < lo else e)
    de = hi if de > hi else (lo if de < lo else de)
    inv_h_in = (n_in - 1) / (hi - lo)
    _fuzzify(e, uin, inv_h_in, mfin, mu_e)
    _fuzzify(de, uin, inv_h_in, mfin, mu_de)

    # Rule firing (min AND) and max accumulation per output term.
    for t in range(t_out):
        cut[t] = 0.0
        used[t] = 0.0
    for r in range(n_rules):
        w = mu_e[ip[_IHEAD + 3 * r]]
        v = mu_de[ip[_IHEAD + 3 * r + 1]]
        if v < w:
            w = v
        t = ip[_IHEAD + 3 * r + 2]
        used[t] = 1.0
        if w > cut[t]:
            cut[t] = w

    # Clipped memberships max-aggregated on the universe points, and the points
    # where each sampled output membership crosses its cut level (strict test
    # for a zero cut, as skfuzzy).
    for k in range(n_out):
        agg[k] = 0.0
    n_cross = 0
    for t in range(t_out):
        if used[t] == 0.0:
            continue
        c = cut[t]
        row = mfout[t]
        for k in range(n_out):
            m = row[k]
            m = c if m > c else m
            a = agg[k]
            agg[k] = m if m > a else a
        strict = c == 0.0
        pk = ip[o_peaks + t]
        if pk >= 0:
            # Unimodal samples: at most one crossing on each side of the peak. The
            # inverse Gaussian gives a first guess that is corrected on the samples.
            if not _above(row[pk], c, strict):
                continue
            if strict:
                ga = 0.0
                gb = n_out - 1.0
            elif c >= 1.0:
                ga = float(pk)
                gb = float(pk)
            else:
                half = sig[t] * math.sqrt(-2.0 * math.log(c))
                ga = math.ceil((ctr[t] - half - u_lo) * inv_h)
                gb = math.floor((ctr[t] + half - u_lo) * inv_h)
            a = int(min(max(ga, 0.0), float(pk)))
            while a > 0 and _above(row[a - 1], c, strict):
                a -= 1
            while a < pk and not _above(row[a], c, strict):
                a += 1
            if a > 0 and n_cross < n_cross_max:
                cross[n_cross] = _crossing(uout, row, a - 1, c)
                n_cross += 1
            b = int(min(max(gb, float(pk)), n_out - 1.0))
            while b < n_out - 1 and _above(row[b + 1], c, strict):
                b += 1
            while b > pk and not _above(row[b], c, strict):
                b -= 1
            if b < n_out - 1 and n_cross < n_cross_max:
                cross[n_cross] = _crossing(uout, row, b, c)
                n_cross += 1
        else:
            prev = _above(row[0], c, strict)
            for k in range(n_out - 1):
                nxt = _above(row[k + 1], c, strict)
                if nxt != prev and n_cross < n_cross_max:
                    cross[n_cross] = _crossing(uout, row, k, c)
                    n_cross += 1
                prev = nxt

    # Sort the crossing points (few: two per Gaussian at most).
    for a in range(1, n_cross):
        key = cross[a]
        b = a - 1
        while b >= 0 and cross[b] > key:
            cross[b + 1] = cross[b]
            b -= 1
        cross[b + 1] = key

    # Centroid of the piecewise-linear aggregate on the union of the universe
    # and the crossing points: first over the universe alone, then each universe
    # segment holding crossing points is replaced by its refined pieces.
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
        xb = uout[j + 1]
        ya = agg[j]
        yb = agg[j + 1]
        dm, da = _segment(xa, ya, xb, yb)
        sm -= dm
        sa -= da
        x0 = xa
        while q < n_cross and cross[q] < xb:
            x = cross[q]
            q += 1
            if x == xa:
                continue  # exact duplicate
            d = x - x0
            y = 0.0
            for t in range(t_out):
                if used[t] == 0.0:
                    continue
                m = slout[t, j] * d + mfout[t, j]
                m = cut[t] if m > cut[t] else m
                y = m if m > y else y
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


# --------------------------------------------------------------------------------------
# public classes
# --------------------------------------------------------------------------------------


#: Argument types that take the scalar fast path of FuzzyPD.evaluate.
_SCALAR_TYPES = (float, int, np.float64)


class FuzzyPD:
    """Mamdani fuzzy PD inference on normalised inputs and output.

    Two inputs ``e`` and ``de`` and the output ``u`` live on [-1, 1]
    (dimensionless; the controller divides physical errors by its gains). Every
    term is a Gaussian ``exp(-(x - c)^2 / (2 sigma^2))`` sampled on a discrete
    universe; inference is min-AND, min-implication, max-aggregation and
    centroid defuzzification, computed exactly as scikit-fuzzy does (see the
    module docstring). ``FuzzyPD()`` is the seed paper's rule base.

    Parameters
    ----------
    input_centers : array_like of float, optional
        Centres of the input terms, shared by ``e`` and ``de``; an odd number
        ``2 m + 1 >= 3`` of strictly increasing values in [-1, 1]. Term ``k``
        (0-based) has label ``k - m``. Default ``linspace(-1, 1, 5)``, labels
        ``-2 ... +2``.
    input_sigma : float or array_like of float, optional
        Width(s) of the input Gaussians, >= 1e-9, one value for all terms or one per
        term. Default ``0.5 / sqrt(2 ln 2) * spacing`` (neighbours cross at
        0.5), with ``spacing`` the mean distance between centres: 0.2123305 for
        the default centres.
    output_centers : array_like of float, optional
        Centres of the output terms, same rules as ``input_centers``. Default
        ``linspace(-1, 1, 9)``, labels ``-4 ... +4``.
    output_sigma : float or array_like of float, optional
        Width(s) of the output Gaussians, default as for the inputs:
        0.1061652 for the default centres.
    n_input : int, optional
        Number of points of the discretised input universe on [-1, 1]
        (default :data:`DEFAULT_N_INPUT` = 201, a step of 0.01).
    n_output : int, optional
        Number of points of the discretised output universe on [-1, 1]
        (default :data:`DEFAULT_N_OUTPUT` = 201, a step of 0.01).
    rules : sequence of (int, int, int), optional
        Rows ``(e_label, de_label, u_label)``: "if e is e_label and de is
        de_label then u is u_label". Each antecedent pair may appear once;
        pairs may be missing. Default: ``u_label = -(e_label + de_label)`` for
        every pair, which for the default terms is the seed's table
        :data:`SEED_RULES`.

    Attributes
    ----------
    input_centers, output_centers : numpy.ndarray
        Term centres (read-only), normalised units.
    input_sigma, output_sigma : numpy.ndarray
        Per-term Gaussian widths (read-only), normalised units.
    input_universe, output_universe : numpy.ndarray
        The discretised universes on [-1, 1] the memberships are sampled on
        (read-only; exactly odd-symmetric versions of ``linspace(-1, 1, n)``).
    input_mf, output_mf : numpy.ndarray, shape (n_terms, n_points)
        The sampled membership functions (read-only).
    rules : tuple of (int, int, int)
        The rule rows ``(e_label, de_label, u_label)``.

    Raises
    ------
    ParameterError
        If an option is invalid.

    Notes
    -----
    :meth:`evaluate` is compiled with numba on first use (or loaded from
    numba's on-disk cache); the constructor triggers it so the first call in a
    simulation loop is already fast.
    """

    def __init__(
        self,
        *,
        input_centers: Any = None,
        input_sigma: Any = None,
        output_centers: Any = None,
        output_sigma: Any = None,
        n_input: int = DEFAULT_N_INPUT,
        n_output: int = DEFAULT_N_OUTPUT,
        rules: Any = None,
    ) -> None:
        if input_centers is None:
            in_c = _symmetric_linspace(5)
        else:
            in_c = _centers("input_centers", input_centers)
        if output_centers is None:
            out_c = _symmetric_linspace(9)
        else:
            out_c = _centers("output_centers", output_centers)
        in_s = _sigmas("input_sigma", input_sigma, in_c)
        out_s = _sigmas("output_sigma", output_sigma, out_c)
        n_in = _n_points("n_input", n_input)
        n_out = _n_points("n_output", n_output)
        half_in = in_c.size // 2
        half_out = out_c.size // 2
        self.rules: tuple[tuple[int, int, int], ...] = _rules(rules, half_in, half_out)

        self.input_centers = _frozen(in_c)
        self.input_sigma = _frozen(in_s)
        self.output_centers = _frozen(out_c)
        self.output_sigma = _frozen(out_s)
        self.input_universe = _frozen(_symmetric_linspace(n_in))
        self.output_universe = _frozen(_symmetric_linspace(n_out))
        self.input_mf = _frozen(
            np.array([_gaussmf(self.input_universe, c, s) for c, s in zip(in_c, in_s, strict=True)])
        )
        self.output_mf = _frozen(
            np.array(
                [_gaussmf(self.output_universe, c, s) for c, s in zip(out_c, out_s, strict=True)]
            )
        )
        # Same expression as numpy.interp's slope table.
        slopes = np.diff(self.output_mf, axis=1) / np.diff(self.output_universe)
        rule_idx = np.array(
            [(i + half_in, j + half_in, k + half_out) for i, j, k in self.rules], dtype=np.int64
        )
        self._half_in = half_in
        self._half_out = half_out
        self._fp, self._ip = _pack(
            self.input_universe,
            self.input_mf,
            rule_idx,
            self.output_universe,
            self.output_mf,
            slopes,
            _unimodal_peaks(self.output_mf),
            out_c,
            out_s,
        )
        # Compile (or load from numba's cache) now rather than inside a loop.
        _evaluate_scalar(0.0, 0.0, self._fp, self._ip)
        _evaluate_array(np.zeros(1), np.zeros(1), np.empty(1), self._fp, self._ip)

    # ------------------------------------------------------------------ labels
    @property
    def input_labels(self) -> tuple[int, ...]:
        """Integer labels of the input terms, in centre order."""
        return tuple(range(-self._half_in, self._half_in + 1))

    @property
    def output_labels(self) -> tuple[int, ...]:
        """Integer labels of the output terms, in centre order."""
        return tuple(range(-self._half_out, self._half_out + 1))

    # -------------------------------------------------------------- evaluation
    def evaluate(self, e: Any, de: Any) -> Any:
        """Infer the normalised output for normalised inputs (numba path).

        Parameters
        ----------
        e, de : float or array_like of float
            Normalised error and error rate (dimensionless); broadcast against
            each other. Values outside [-1, 1] are clipped to it, as
            scikit-fuzzy does. NaN gives NaN.

        Returns
        -------
        float or numpy.ndarray
            Normalised output in [-1, 1] (dimensionless): a ``float`` when the
            broadcast shape is ``()``, else an array of that shape. Where no
            rule fires at all the result is 0 (scikit-fuzzy raises instead).
        """
        if type(e) in _SCALAR_TYPES and type(de) in _SCALAR_TYPES:
            return _evaluate_scalar(float(e), float(de), self._fp, self._ip)
        ea = np.asarray(e, dtype=np.float64)
        da = np.asarray(de, dtype=np.float64)
        if (
            ea.ndim == 1
            and ea.shape == da.shape
            and ea.flags.c_contiguous
            and da.flags.c_contiguous
        ):
            out = np.empty(ea.shape[0])
            _evaluate_array(ea, da, out, self._fp, self._ip)
            return out
        if ea.shape != da.shape:
            ea, da = np.broadcast_arrays(ea, da)
        out = np.empty(ea.shape)
        _evaluate_array(
            np.ascontiguousarray(ea).reshape(-1),
            np.ascontiguousarray(da).reshape(-1),
            out.reshape(-1),
            self._fp,
            self._ip,
        )
        if out.ndim == 0:
            return float(out)
        return out

    __call__ = evaluate

    def evaluate_numpy(self, e: Any, de: Any) -> Any:
        """Infer the normalised output with a plain numpy reference implementation.

        Slow (tens of microseconds per point); it exists to cross-check
        :meth:`evaluate`. It follows scikit-fuzzy's steps literally with
        ``numpy.interp``, ``numpy.union1d`` and a vectorised centroid.

        Parameters
        ----------
        e, de : float or array_like of float
            Normalised error and error rate (dimensionless), broadcast.

        Returns
        -------
        float or numpy.ndarray
            Normalised output (dimensionless), as for :meth:`evaluate`.
        """
        ea, da = np.broadcast_arrays(
            np.asarray(e, dtype=np.float64), np.asarray(de, dtype=np.float64)
        )
        out = np.empty(ea.shape)
        flat = out.reshape(-1)
        for k, (x, y) in enumerate(zip(ea.reshape(-1), da.reshape(-1), strict=True)):
            flat[k] = self._infer_numpy(float(x), float(y))
        if out.ndim == 0:
            return float(out)
        return out

    def _infer_numpy(self, e: float, de: float) -> float:
        if math.isnan(e) or math.isnan(de):
            return math.nan
        uin, uout = self.input_universe, self.output_universe
        e = min(max(e, uin[0]), uin[-1])
        de = min(max(de, uin[0]), uin[-1])
        mu_e = np.array([np.interp(e, uin, mf, left=0.0, right=0.0) for mf in self.input_mf])
        mu_de = np.array([np.interp(de, uin, mf, left=0.0, right=0.0) for mf in self.input_mf])
        cuts: dict[int, float] = {}
        for i, j, k in self.rules:
            w = min(mu_e[i + self._half_in], mu_de[j + self._half_in])
            cuts[k + self._half_out] = max(cuts.get(k + self._half_out, 0.0), w)
        points = []
        for t, c in cuts.items():
            mf = self.output_mf[t]
            above = mf > c if c == 0.0 else mf >= c
            idx = np.nonzero(np.diff(above))[0]
            points.append(
                uout[idx] + (c - mf[idx]) * (uout[idx + 1] - uout[idx]) / (mf[idx + 1] - mf[idx])
            )
        grid = np.union1d(uout, np.concatenate(points))
        agg = np.zeros_like(grid)
        for t, c in cuts.items():
            np.maximum(
                agg,
                np.minimum(c, np.interp(grid, uout, self.output_mf[t], left=0.0, right=0.0)),
                out=agg,
            )
        x1, x2, y1, y2 = grid[:-1], grid[1:], agg[:-1], agg[1:]
        dx = x2 - x1
        keep = ~(((y1 == 0.0) & (y2 == 0.0)) | (dx == 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            moment = np.where(
                y1 == y2,
                0.5 * (x1 + x2),
                np.where(
                    y1 == 0.0,
                    2.0 / 3.0 * dx + x1,
                    np.where(
                        y2 == 0.0,
                        1.0 / 3.0 * dx + x1,
                        (2.0 / 3.0 * dx * (y2 + 0.5 * y1)) / (y1 + y2) + x1,
                    ),
                ),
            )
        area = 0.5 * dx * (y1 + y2)
        area = np.where(keep, area, 0.0)
        moment = np.where(keep, moment, 0.0)
        return float(np.sum(moment * area) / max(float(np.sum(area)), _EPS))

    # -------------------------------------------------------------- skfuzzy
    def to_skfuzzy(self) -> Any:
        """Build the same system with scikit-fuzzy.

        Returns
        -------
        skfuzzy.control.ControlSystem
            Antecedents ``'e'`` and ``'de'`` on :attr:`input_universe`,
            consequent ``'u'`` on :attr:`output_universe` (centroid), terms
            named ``'-2'``, ``'-1'``, ``'0'``, ``'+1'``, ... with
            ``skfuzzy.gaussmf`` memberships, and one rule per row of
            :attr:`rules`. Run it with
            ``skfuzzy.control.ControlSystemSimulation`` (default
            ``clip_to_bounds=True``) to get what :meth:`evaluate` returns.
        """
        import skfuzzy
        from skfuzzy import control

        e = control.Antecedent(np.array(self.input_universe), "e")
        de = control.Antecedent(np.array(self.input_universe), "de")
        u = control.Consequent(np.array(self.output_universe), "u", defuzzify_method="centroid")
        for label, c, s in zip(
            self.input_labels, self.input_centers, self.input_sigma, strict=True
        ):
            e[_label_name(label)] = skfuzzy.gaussmf(e.universe, c, s)
            de[_label_name(label)] = skfuzzy.gaussmf(de.universe, c, s)
        for label, c, s in zip(
            self.output_labels, self.output_centers, self.output_sigma, strict=True
        ):
            u[_label_name(label)] = skfuzzy.gaussmf(u.universe, c, s)
        rules = [
            control.Rule(
                e[_label_name(i)] & de[_label_name(j)],
                u[_label_name(k)],
                label=f"e{_label_name(i)}_de{_label_name(j)}",
            )
            for i, j, k in self.rules
        ]
        return control.ControlSystem(rules)

    # ---------------------------------------------------------------- misc
    def settings(self) -> dict:
        """Return the options as a JSON-serialisable dict (``FuzzyPD(**settings)`` rebuilds it).

        Returns
        -------
        dict
            Keys ``input_centers``, ``input_sigma``, ``output_centers``,
            ``output_sigma`` (lists of float), ``n_input``, ``n_output`` (int)
            and ``rules`` (list of ``[e_label, de_label, u_label]``).
        """
        return {
            "input_centers": [float(v) for v in self.input_centers],
            "input_sigma": [float(v) for v in self.input_sigma],
            "output_centers": [float(v) for v in self.output_centers],
            "output_sigma": [float(v) for v in self.output_sigma],
            "n_input": int(self.input_universe.size),
            "n_output": int(self.output_universe.size),
            "rules": [list(row) for row in self.rules],
        }

    def __repr__(self) -> str:
        return (
            f"FuzzyPD({self.input_centers.size} input terms, {self.output_centers.size} output "
            f"terms, {len(self.rules)} rules, n_input={self.input_universe.size}, "
            f"n_output={self.output_universe.size})"
        )


class FuzzyPDController:
    """The seed's fuzzy PD controller: one :class:`FuzzyPD` rule base per actuator.

    For actuator ``i`` (one per corner of any vehicle) the force is
    ``u_i = force_scale * fis.evaluate(e_i / e_scale, de_i / de_scale)``, with
    ``e_i`` and ``de_i`` picked from the observation by ``error``. A positive
    force pushes the body up; a body that is high and rising (positive
    ``e``, ``de``) gets a negative force.

    Parameters
    ----------
    error : {"corner", "suspension"}, optional
        What the error is. ``"corner"`` (default): ``e_i`` is the body-corner
        displacement from equilibrium (m; pitch car ``z_sf`` / ``z_sr``) and
        ``de_i`` the corner velocity (m/s; ``x5`` / ``x6``). ``"suspension"``:
        ``e_i`` is the suspension deflection (m; ``x1`` / ``x2``) and ``de_i``
        its rate (m/s; ``x5 - x7`` / ``x6 - x8``).
    e_scale : float, optional
        Error that maps to normalised input 1, in m (default 0.05).
    de_scale : float, optional
        Error rate that maps to normalised input 1, in m/s (default 0.5).
    force_scale : float, optional
        Force for normalised output 1, in N (default 3000.0).
    fis : FuzzyPD or None, optional
        The inference system; default ``FuzzyPD()`` (the seed's rule base).
    params : vehicle parameters, optional
        The vehicle (its corners); the seed's pitch car when omitted.

    Attributes
    ----------
    name : str
        ``"fuzzy"``.
    fis : FuzzyPD
        The inference system used for every actuator.

    Raises
    ------
    ParameterError
        If an option is invalid.
    """

    name = "fuzzy"
    #: Vehicles the controller is designed for (every one: sizes from the Layout).
    vehicles: tuple[str, ...] = VEHICLES

    def __init__(
        self,
        *,
        error: str = "corner",
        e_scale: float = 0.05,
        de_scale: float = 0.5,
        force_scale: float = 3000.0,
        fis: FuzzyPD | None = None,
        params: Any = None,
    ) -> None:
        if not isinstance(error, str) or error not in ERROR_MODES:
            raise ParameterError(f"error must be 'corner' or 'suspension', got {_show(error)}")
        self.error = error
        self.e_scale = _positive("e_scale", e_scale, "m")
        self.de_scale = _positive("de_scale", de_scale, "m/s")
        self.force_scale = _positive("force_scale", force_scale, "N")
        if fis is None:
            fis = FuzzyPD()
        elif not isinstance(fis, FuzzyPD):
            raise ParameterError(f"fis must be a FuzzyPD or None, got {_show(fis)}")
        self.fis = fis
        ol = obs_layout(params)
        index = np.arange(ol.size)
        e_sl, de_sl = (ol.corner_z, ol.corner_v) if error == "corner" else (
            ol.travel, ol.travel_rate)
        self._e_idx = _frozen(index[e_sl].astype(np.int64))
        self._de_idx = _frozen(index[de_sl].astype(np.int64))
        self._scales = _frozen(
            np.array([1.0 / self.e_scale, 1.0 / self.de_scale, self.force_scale]))
        self._fpack, self._ipack = fis._fp, fis._ip
        # Compile (or load from cache) for writable and read-only observations.
        obs = np.zeros(ol.size)
        self(obs)
        obs.flags.writeable = False
        self(obs)

    def reset(self) -> None:
        """Forget internal state before a new run (this controller has none)."""

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """Return the commanded forces in N, one per actuator.

        Parameters
        ----------
        obs : numpy.ndarray, shape (ObsLayout.size,)
            Observation as laid out in :mod:`halfcar_mj.controllers.base`
            (float64; not validated here).

        Returns
        -------
        numpy.ndarray, shape (n_c,)
            Force per actuator in N, a new array; positive pushes the body up.
        """
        return _controller_forces(obs, self._e_idx, self._de_idx, self._scales, self._fpack,
                                  self._ipack)

    def settings(self) -> dict:
        """Return the options as a JSON-serialisable dict.

        Returns
        -------
        dict
            ``error``, ``e_scale`` (m), ``de_scale`` (m/s), ``force_scale`` (N)
            and ``fis`` (:meth:`FuzzyPD.settings`).
        """
        return {
            "error": self.error,
            "e_scale": self.e_scale,
            "de_scale": self.de_scale,
            "force_scale": self.force_scale,
            "fis": self.fis.settings(),
        }


def batchable(ctrl: Any) -> bool:
    """True when ``ctrl`` is a plain :class:`FuzzyPDController` (not a subclass overriding
    its call), so that :class:`FuzzyBank` computes exactly what ``ctrl(obs)`` would.

    Parameters
    ----------
    ctrl : object
        A controller.
    """
    return isinstance(ctrl, FuzzyPDController) and (
        type(ctrl).__call__ is FuzzyPDController.__call__)


class FuzzyBank:
    """Many :class:`FuzzyPDController` that share one rule base, in one compiled call.

    Parameters
    ----------
    ctrls : sequence of FuzzyPDController
        Controllers with equal rule bases (:meth:`key`), one per car; their
        scales and error modes may differ.

    Raises
    ------
    ParameterError
        If the rule bases differ.
    """

    def __init__(self, ctrls) -> None:
        ctrls = list(ctrls)
        if not ctrls or len({self.key(c) for c in ctrls}) != 1:
            raise ParameterError("FuzzyBank needs >= 1 controllers with one rule base")
        self._e_idx = np.stack([c._e_idx for c in ctrls])
        self._de_idx = np.stack([c._de_idx for c in ctrls])
        self._scales = np.stack([c._scales for c in ctrls])
        self._fpack, self._ipack = ctrls[0]._fpack, ctrls[0]._ipack

    @staticmethod
    def key(ctrl: FuzzyPDController) -> tuple[bytes, bytes]:
        """The identity of a controller's rule base (controllers with equal keys batch).

        Parameters
        ----------
        ctrl : FuzzyPDController
        """
        return ctrl._fpack.tobytes(), ctrl._ipack.tobytes()

    def __call__(self, obs: np.ndarray, out: np.ndarray) -> None:
        """Write the forces (N) of every car into ``out``.

        Parameters
        ----------
        obs : numpy.ndarray, shape (n_cars, ObsLayout.size)
            One observation per car (float64).
        out : numpy.ndarray, shape (n_cars, n_c)
            Force per car and actuator, N (written).
        """
        controller_forces_many(obs, self._e_idx, self._de_idx, self._scales, self._fpack,
                                self._ipack, out)

    @property
    def kernel(self):
        """The compiled evaluation ``kernel(obs, *args, out)`` (numba; see :attr:`args`)."""
        return controller_forces_many

    @property
    def args(self) -> tuple[np.ndarray, ...]:
        """The arrays :attr:`kernel` takes between ``obs`` and ``out``."""
        return self._e_idx, self._de_idx, self._scales, self._fpack, self._ipack
