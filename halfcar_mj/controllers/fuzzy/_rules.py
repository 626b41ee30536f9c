"""Rule bases of the fuzzy controller: defaults, input checks and rule parsing.

The defaults of :class:`~halfcar_mj.controllers.fuzzy.FuzzyPD` (universe
sizes, the seed's 25 rules, the Gaussian width at which neighbours cross at
0.5), the checks of its options (one-line errors naming the option, the value
and what was expected) and the sampled tables its kernels read.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np

from halfcar_mj import _checks
from halfcar_mj.errors import ParameterError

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
    # The shared message form (halfcar_mj._checks.show), cut at 120 characters.
    return _checks.show(value, width=120)


def _positive(name: str, value: Any, unit: str = "") -> float:
    if not _checks.is_number(value) or not math.isfinite(float(value)) or float(value) <= 0.0:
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
    if _checks.is_number(value):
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
