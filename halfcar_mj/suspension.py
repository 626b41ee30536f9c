"""Nonlinear suspension elements: damper and spring curves, bump and rebound stops.

Every element acts along a corner's suspension (its MuJoCo tendon), on

* the **travel** delta = L - L_eq, m: the suspension's length from its static
  equilibrium (L_eq, where the spring carries the static load), positive in
  extension (rebound);
* the **travel rate** v = dL/dt, m/s, positive in extension.

Each gives the force F (N) that resists extension: positive for delta > 0 or
v > 0 (a damper curve is positive for positive velocity). Off by default, so every
default model stays linear and every linear proof stands.

* :class:`Curve` ``damper``: the damper's force against v, replacing the linear
  damping c v. Bump (v < 0) and rebound (v > 0) branches as damper
  dynamometers report them: points (|v|, |F|), piecewise linear through (0, 0),
  extended with the last segment's slope.
* :class:`Curve` ``spring``: the spring's force against delta, about the static
  load, replacing the linear k delta (bump: compression).
* :class:`Stop` ``bump_stop`` / ``rebound_stop``: where the travel passes its
  clearance (compression beyond ``clearance`` for the bump stop, extension for
  the rebound stop), a spring-damper k p + c dp/dt on the penetration p that
  only pushes (never below 0 N).

How MuJoCo applies them (exact): MuJoCo's tendon spring and damper keep the
linear k and c (and the static preload); the engine adds the difference
``F(delta, v) - k delta - c v`` as a tendon force, through the tendon's Jacobian
into ``qfrc_applied``, between ``mj_step1`` (which computes the tendon length,
velocity and Jacobian of the current state) and ``mj_step2`` (accelerations and
the integration). MuJoCo's own tendon polynomials are not used: its
``stiffnesspoly`` acts about the unloaded length, so a progressive term would
move the static equilibrium, and its damping polynomial term is v|v|, which no
piecewise damper is; tendon limits are soft constraints whose force is not
k p + c dp/dt.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from halfcar_mj import _checks
from halfcar_mj.errors import ParameterError

__all__ = ["NO_STOP", "Curve", "ElementArrays", "Stop", "Suspension", "element_force",
           "from_table", "no_elements", "per_corner", "tables"]


def _branch(name: str, points: Any) -> tuple[tuple[float, float], ...]:
    try:
        pts = [(float(x), float(f)) for x, f in points]
    except (TypeError, ValueError):
        raise ParameterError(
            f"{name} must be (x, force) pairs, got {_checks.show(points)}") from None
    if not pts:
        raise ParameterError(f"{name} must have at least one (x, force) pair, got none")
    xs = np.array([p[0] for p in pts])
    fs = np.array([p[1] for p in pts])
    if not (np.all(np.isfinite(xs)) and np.all(np.isfinite(fs))):
        raise ParameterError(f"{name} must be finite, got {_checks.show(points)}")
    if xs[0] <= 0.0 or np.any(np.diff(xs) <= 0.0):
        raise ParameterError(f"{name}: x must be > 0 and increasing, got {xs.tolist()}")
    if np.any(fs < 0.0) or np.any(np.diff(np.concatenate([[0.0], fs])) < 0.0):
        raise ParameterError(f"{name}: forces must be >= 0 and not decreasing (a curve "
                             f"resists its motion), got {fs.tolist()}")
    return tuple(pts)


@dataclass(frozen=True)
class Curve:
    """A piecewise-linear force curve through (0, 0), with bump and rebound branches.

    Parameters
    ----------
    rebound : sequence of (x, F)
        Extension branch: x > 0 increasing (m for a spring, m/s for a damper),
        F >= 0 not decreasing (N).
    bump : sequence of (x, F), optional
        Compression branch as magnitudes (|x|, |F|); the rebound branch mirrored
        when omitted (a symmetric curve).
    """

    rebound: tuple[tuple[float, float], ...]
    bump: tuple[tuple[float, float], ...] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "rebound", _branch("rebound", self.rebound))
        bump = self.rebound if self.bump is None else _branch("bump", self.bump)
        object.__setattr__(self, "bump", bump)

    def table(self) -> tuple[np.ndarray, np.ndarray]:
        """The curve as increasing signed breakpoints ``x`` and forces ``F`` (through 0)."""
        bump = self.bump or self.rebound
        xs = [-x for x, _ in reversed(bump)] + [0.0] + [x for x, _ in self.rebound]
        fs = [-f for _, f in reversed(bump)] + [0.0] + [f for _, f in self.rebound]
        return np.array(xs), np.array(fs)

    def __call__(self, x: Any) -> np.ndarray:
        """F(x), N: linear between breakpoints, the end segments' slopes beyond them."""
        xs, fs = self.table()
        return _pwl(np.asarray(x, dtype=float), xs, fs)


def _pwl(x: np.ndarray, xs: np.ndarray, fs: np.ndarray) -> np.ndarray:
    y = np.interp(x, xs, fs)
    lo, hi = x < xs[0], x > xs[-1]
    y = np.where(lo, fs[0] + (x - xs[0]) * (fs[1] - fs[0]) / (xs[1] - xs[0]), y)
    return np.where(hi, fs[-1] + (x - xs[-1]) * (fs[-1] - fs[-2]) / (xs[-1] - xs[-2]), y)


@dataclass(frozen=True)
class Stop:
    """A bump or rebound stop: k p + c dp/dt beyond ``clearance``, pushing only.

    Parameters
    ----------
    clearance : float
        Travel from static equilibrium at which the stop engages, m (> 0).
    stiffness : float
        N/m (> 0).
    damping : float
        N s/m (>= 0).
    """

    clearance: float
    stiffness: float
    damping: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "clearance", _checks.number(
            "clearance", self.clearance, "m", low=0.0, strict=True))
        object.__setattr__(self, "stiffness", _checks.number(
            "stiffness", self.stiffness, "N/m", low=0.0, strict=True))
        object.__setattr__(self, "damping", _checks.number(
            "damping", self.damping, "N s/m", low=0.0))


@dataclass(frozen=True)
class Suspension:
    """The nonlinear elements of one corner's suspension (all optional).

    Parameters
    ----------
    damper : Curve, optional
        Force against travel rate (m/s), replacing the linear damper.
    spring : Curve, optional
        Force against travel from static equilibrium (m), replacing the linear
        spring (the static load is kept).
    bump_stop, rebound_stop : Stop, optional
        Stops in compression and extension.
    """

    damper: Curve | None = None
    spring: Curve | None = None
    bump_stop: Stop | None = None
    rebound_stop: Stop | None = None

    def __post_init__(self) -> None:
        for name, kind in (("damper", Curve), ("spring", Curve), ("bump_stop", Stop),
                           ("rebound_stop", Stop)):
            value = getattr(self, name)
            if value is not None and not isinstance(value, kind):
                raise ParameterError(f"{name} must be a {kind.__name__} or None, got "
                                     f"{type(value).__name__}")

    @property
    def linear(self) -> bool:
        """True when no element is set (the corner is the linear suspension)."""
        return all(getattr(self, n) is None
                   for n in ("damper", "spring", "bump_stop", "rebound_stop"))

    def names(self) -> list[str]:
        """The elements that are set."""
        return [n for n in ("damper", "spring", "bump_stop", "rebound_stop")
                if getattr(self, n) is not None]


def per_corner(suspension: Any, n_corners: int) -> tuple[Suspension, ...] | None:
    """One :class:`Suspension` per corner from one (for every corner) or a sequence.

    Parameters
    ----------
    suspension : Suspension, sequence of Suspension, or None
    n_corners : int

    Returns
    -------
    tuple of Suspension, or None when every corner is linear.

    Raises
    ------
    ParameterError
        A sequence of the wrong length, or an entry that is not a Suspension.
    """
    if suspension is None:
        return None
    items = [suspension] * n_corners if isinstance(suspension, Suspension) else suspension
    if not isinstance(items, Sequence) or len(items) != n_corners:
        raise ParameterError(f"suspension must be one Suspension or {n_corners} (one per "
                             f"corner), got {_checks.show(suspension)}")
    for i, s in enumerate(items):
        if not isinstance(s, Suspension):
            raise ParameterError(f"suspension[{i}] must be a Suspension, got "
                                 f"{type(s).__name__}")
    out = tuple(items)
    return None if all(s.linear for s in out) else out


def element_force(s: Suspension, delta: Any, v: Any, k: float, c: float) -> np.ndarray:
    """The force the engine adds on top of the linear k delta + c v, N (resists extension).

    Parameters
    ----------
    s : Suspension
    delta : array_like
        Travel from static equilibrium, m (+ extension).
    v : array_like
        Travel rate, m/s (+ extension).
    k, c : float
        The linear spring rate (N/m) and damping (N s/m) MuJoCo's tendon keeps.
    """
    delta = np.asarray(delta, dtype=float)
    v = np.asarray(v, dtype=float)
    f = np.zeros(np.broadcast(delta, v).shape)
    if s.spring is not None:
        f += s.spring(delta) - k * delta
    if s.damper is not None:
        f += s.damper(v) - c * v
    if s.rebound_stop is not None:
        st = s.rebound_stop
        p = delta - st.clearance
        f += np.where(p > 0.0, np.maximum(st.stiffness * p + st.damping * v, 0.0), 0.0)
    if s.bump_stop is not None:
        st = s.bump_stop
        p = -delta - st.clearance
        f -= np.where(p > 0.0, np.maximum(st.stiffness * p - st.damping * v, 0.0), 0.0)
    return f


#: The clearance of an absent stop in :func:`tables` (m): the travel never passes it.
NO_STOP = np.inf


def tables(elements: Sequence[Suspension]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The elements of some corners as flat arrays (what the compiled loop reads).

    Parameters
    ----------
    elements : sequence of Suspension
        One per corner that has elements.

    Returns
    -------
    stops : numpy.ndarray, shape (n, 2, 3)
        Per corner, the bump then the rebound stop: clearance (m; :data:`NO_STOP`
        when the stop is absent), stiffness (N/m), damping (N s/m).
    n_knots : numpy.ndarray of int64, shape (n, 2)
        Per corner, the breakpoints of the spring then the damper curve
        (:meth:`Curve.table`; 0 when the curve is absent).
    knots : numpy.ndarray, shape (n, 2, 2, m)
        Per corner and curve (spring, damper), the breakpoints x (m or m/s) then
        the forces F (N) of :meth:`Curve.table`, padded with zeros to the longest.
    """
    n = len(elements)
    stops = np.zeros((n, 2, 3))
    stops[:, :, 0] = NO_STOP
    curves = [[s.spring, s.damper] for s in elements]
    longest = max([c.table()[0].size for row in curves for c in row if c is not None] + [0])
    n_knots = np.zeros((n, 2), dtype=np.int64)
    knots = np.zeros((n, 2, 2, longest))
    for i, s in enumerate(elements):
        for j, stop in enumerate((s.bump_stop, s.rebound_stop)):
            if stop is not None:
                stops[i, j] = (stop.clearance, stop.stiffness, stop.damping)
        for j, curve in enumerate(curves[i]):
            if curve is not None:
                xs, fs = curve.table()
                n_knots[i, j] = xs.size
                knots[i, j, 0, : xs.size] = xs
                knots[i, j, 1, : xs.size] = fs
    return stops, n_knots, knots


class ElementArrays(NamedTuple):
    """One car's nonlinear elements as the compiled loop reads them (numba takes a tuple).

    Built once per car (:meth:`halfcar_mj.model.Vehicle.element_arrays`); the last
    four fields are live views of the car's MjData. Per-corner arrays hold only
    the corners with elements (``n`` of them; 0: the linear suspension).

    Attributes
    ----------
    tendon : numpy.ndarray of int64, shape (n,)
        The corner's suspension tendon id.
    eq, k, c : numpy.ndarray, shape (n,)
        Tendon length at static equilibrium (m), and the linear spring rate (N/m)
        and damping (N s/m) MuJoCo's tendon keeps.
    stops, n_knots, knots : numpy.ndarray
        The curves and stops, as :func:`tables` returns them.
    jac : numpy.ndarray of int64, shape (n, 2)
        The tendon's row in ``data.ten_J``: its first entry and its number of entries.
    colind : numpy.ndarray of int64, shape (nJten,)
        The model's ``ten_J_colind`` (the dof of each ``ten_J`` entry).
    ten_length, ten_velocity, ten_J, qfrc_applied : numpy.ndarray
        The data's fields (m, m/s, the sparse Jacobian, N or N m).
    """

    tendon: np.ndarray
    eq: np.ndarray
    k: np.ndarray
    c: np.ndarray
    stops: np.ndarray
    n_knots: np.ndarray
    knots: np.ndarray
    jac: np.ndarray
    colind: np.ndarray
    ten_length: np.ndarray
    ten_velocity: np.ndarray
    ten_J: np.ndarray
    qfrc_applied: np.ndarray


def no_elements() -> ElementArrays:
    """The :class:`ElementArrays` of a linear suspension (no corner; the loop calls mj_step)."""
    ints, floats = np.zeros(0, dtype=np.int64), np.zeros(0)
    return ElementArrays(ints, floats, floats, floats, np.zeros((0, 2, 3)),
                         np.zeros((0, 2), dtype=np.int64), np.zeros((0, 2, 2, 0)),
                         np.zeros((0, 2), dtype=np.int64), ints, floats, floats, floats,
                         np.zeros(0))


_CURVE_KEYS = ("rebound", "bump")
_STOP_KEYS = ("clearance", "stiffness", "damping")
_ELEMENT_KEYS = ("damper", "spring", "bump_stop", "rebound_stop")


def _one(name: str, table: Any) -> Suspension:
    _checks.table(name, table)
    _checks.keys(name, table, _ELEMENT_KEYS)
    table = {k: v for k, v in table.items() if v is not None}  # to_dict's absent elements
    kw: dict[str, Any] = {}
    for key in ("damper", "spring"):
        if key in table:
            sub = _checks.table(f"{name}.{key}", table[key])
            _checks.keys(f"{name}.{key}", sub, _CURVE_KEYS)
            sub = {k: v for k, v in sub.items() if v is not None}
            if "rebound" not in sub:
                raise ParameterError(f"{name}.{key} needs rebound = [[x, force], ...]")
            try:
                kw[key] = Curve(**sub)
            except ParameterError as exc:
                raise ParameterError(f"{name}.{key}.{exc}") from None
    for key in ("bump_stop", "rebound_stop"):
        if key in table:
            sub = _checks.table(f"{name}.{key}", table[key])
            _checks.keys(f"{name}.{key}", sub, _STOP_KEYS)
            missing = [k for k in ("clearance", "stiffness") if k not in sub]
            if missing:
                raise ParameterError(f"{name}.{key} needs {' and '.join(missing)}")
            try:
                kw[key] = Stop(**sub)
            except ParameterError as exc:
                raise ParameterError(f"{name}.{key}: {exc}") from None
    return Suspension(**kw)


def from_table(value: Any, n_corners: int, name: str = "suspension"):
    """A scenario's ``[model.suspension]``: one table for every corner, or one per corner.

    ``damper`` and ``spring`` are tables ``{rebound = [[x, F], ...], bump = [...]}``
    (see :class:`Curve`); ``bump_stop`` and ``rebound_stop`` are tables
    ``{clearance, stiffness, damping}`` (see :class:`Stop`).

    Parameters
    ----------
    value : dict or list of dict
        The parsed TOML: a table, or an array of ``n_corners`` tables
        (``[[model.suspension]]``, in the vehicle's corner order).
    n_corners : int
    name : str
        Field name for messages.

    Returns
    -------
    Suspension or tuple of Suspension
    """
    if isinstance(value, list | tuple):
        if len(value) != n_corners:
            raise ParameterError(f"{name} must be one table or {n_corners} (one per corner), "
                                 f"got {len(value)}")
        return tuple(_one(f"{name}[{i}]", v) for i, v in enumerate(value))
    return _one(name, value)
