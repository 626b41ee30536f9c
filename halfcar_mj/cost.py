r"""The cost that scores every controller: the cost vector, Bryson's weights and J.

One home for the weights: the LQR designs with them, every scenario scores
every controller with them (``J`` in :func:`halfcar_mj.metrics.summary`).

Cost vector
-----------
For a vehicle with ``n_c`` corners (= actuators) the cost vector is

``e = [travel, tire_deflection, corner_velocity, wheel_velocity]``

(:data:`COST_BLOCKS`, ``4 n_c`` entries, each block in corner order): the
suspension deflection ``z_s,i - z_u,i`` (m), the tire deflection
``z_u,i - z_r,i`` (m), the body-corner vertical velocity (m/s) and the wheel
vertical velocity (m/s) at every corner. For the quarter, pitch and roll cars
``e`` is the state ``x`` itself (seed Table 1 layout), so J of the pitch car is
what it always was; the full car's state is ``[q, q_dot]`` (14 entries) and its
``e`` has 16. A state-space design weights the state with
``Q = C_e' W C_e`` (:func:`state_weights`), ``C_e`` mapping the state to ``e``
with the road at zero.

Cost convention
---------------
``J = integral (e'We + u'Ru) dt`` (trapezoidal rule over the record). The
seed paper's eq. (16) has a factor 1/2 in front; this package follows the
project issue and drops it. The factor changes no LQR gain and no comparison
between controllers, only the printed number (the paper's J is half of ours).

Default bounds (Bryson's rule, seed eq. 17: ``W = diag(1 / e_max^2)``,
``R = diag(1 / u_max^2)``; the same bound at every corner):

===============  =====  =====  ===============================================
block            bound  unit   why
===============  =====  =====  ===============================================
travel           0.05   m      suspension travel of a passenger car, +-5 cm
tire_deflection  0.01   m      tire deflection, 1 cm keeps the load variation
corner_velocity  0.1    m/s    body-corner velocity: the comfort target
wheel_velocity   1.0    m/s    wheel velocity: only loosely penalised
u                3000   N      actuator force limit (= the ctrlrange)
===============  =====  =====  ===============================================
"""

from __future__ import annotations

from typing import Any

import numpy as np

from halfcar_mj import _checks
from halfcar_mj.errors import ParameterError

__all__ = [
    "BLOCK_UNITS",
    "COST_BLOCKS",
    "DEFAULT_BOUNDS",
    "DEFAULT_U_MAX",
    "DEFAULT_X_MAX",
    "bryson_weights",
    "cost",
    "cost_integrand",
    "cost_vector",
    "state_weights",
]

#: The blocks of the cost vector, in order (each block holds one entry per corner).
COST_BLOCKS: tuple[str, ...] = ("travel", "tire_deflection", "corner_velocity",
                                "wheel_velocity")
#: Unit of each block.
BLOCK_UNITS: dict[str, str] = {"travel": "m", "tire_deflection": "m",
                               "corner_velocity": "m/s", "wheel_velocity": "m/s"}
#: Bryson bound of each block (applied to every corner) and of the force ``u`` (N).
DEFAULT_BOUNDS: dict[str, float] = {"travel": 0.05, "tire_deflection": 0.01,
                                    "corner_velocity": 0.1, "wheel_velocity": 1.0,
                                    "u": 3000.0}
#: Default block bounds in :data:`COST_BLOCKS` order (m, m, m/s, m/s).
DEFAULT_X_MAX: tuple[float, ...] = tuple(DEFAULT_BOUNDS[b] for b in COST_BLOCKS)
#: Default force bound, N.
DEFAULT_U_MAX: float = DEFAULT_BOUNDS["u"]

_X_MAX_UNITS = "m, m, m/s, m/s per block"


def bryson_weights(n_corners: int, x_max: Any = DEFAULT_X_MAX,
                   u_max: Any = DEFAULT_U_MAX) -> tuple[np.ndarray, np.ndarray]:
    """Bryson's weights ``W = diag(1/e_max^2)`` (4 n_c square) and ``R = diag(1/u_max^2)``.

    Parameters
    ----------
    n_corners : int
        Number of corners (= actuators) ``n_c`` of the vehicle, >= 1.
    x_max : sequence of 4 or 4 n_c floats, optional
        Largest acceptable value of each cost-vector entry, > 0: 4 numbers
        (one per block of :data:`COST_BLOCKS`, in m, m, m/s, m/s, applied to
        every corner) or ``4 n_c`` numbers (block order, each block in corner
        order; for the pitch car exactly the Table 1 state order x1..x8).
        Default :data:`DEFAULT_X_MAX`.
    u_max : float or sequence of n_c floats, optional
        Largest acceptable force of each actuator, N, > 0 (one number for
        every actuator, or one per corner). Default 3000 N.

    Returns
    -------
    W : numpy.ndarray, shape (4 n_c, 4 n_c)
        Weight of the cost vector, diagonal.
    R : numpy.ndarray, shape (n_c, n_c)
        Weight of the forces, 1/N^2, diagonal.

    Raises
    ------
    ParameterError
        For a bound that is not finite and > 0, or a wrong number of bounds.
    """
    n_c = _checks.integer("n_corners", n_corners, low=1)
    xm = _checks.vector("x_max", x_max, None, _X_MAX_UNITS, low=0.0, strict=True)
    if xm.size == len(COST_BLOCKS):
        xm = np.repeat(xm, n_c)
    elif xm.size != len(COST_BLOCKS) * n_c:
        raise ParameterError(
            f"x_max must be {len(COST_BLOCKS)} or {len(COST_BLOCKS) * n_c} numbers "
            f"({_X_MAX_UNITS}) for {n_c} corners, got {xm.size}: {_checks.show(xm)}")
    um = _checks.vector("u_max", u_max, n_c, "N", low=0.0, strict=True, broadcast=True)
    return np.diag(1.0 / xm**2), np.diag(1.0 / um**2)


def state_weights(C_e: Any, W: Any) -> np.ndarray:
    """State weight ``Q = C_e' W C_e`` of a state-space design on the cost vector.

    Parameters
    ----------
    C_e : array_like, shape (4 n_c, n_states)
        Map from the state to the cost vector ``e`` with the road at zero
        (identity for the quarter, pitch and roll cars).
    W : array_like, shape (4 n_c, 4 n_c)
        Weight of the cost vector (:func:`bryson_weights`).

    Returns
    -------
    numpy.ndarray, shape (n_states, n_states)
        Symmetric positive semi-definite state weight.
    """
    c = np.asarray(C_e, dtype=float) if not isinstance(C_e, np.ndarray) else C_e
    if c.ndim != 2:
        raise ParameterError(f"C_e must be a 2-D array (4 n_c, n_states), found shape "
                             f"{c.shape}")
    c = _checks.matrix("C_e", c, c.shape)
    w = _checks.matrix("W", W, (c.shape[0], c.shape[0]))
    q = c.T @ w @ c
    return 0.5 * (q + q.T)


def _signal(name: str, value: Any, unit: str, rows: int | None) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be an array of numbers in {unit}, got "
                             f"{_checks.show(value)}") from None
    if arr.ndim != 2 or arr.shape[1] == 0 or (rows is not None and arr.shape[0] != rows):
        want = "N" if rows is None else str(rows)
        raise ParameterError(f"{name} must have shape ({want}, k) in {unit}, found "
                             f"{arr.shape}")
    if arr.shape[0] == 0:
        raise ParameterError(f"{name} must not be empty, found shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be finite, found a nan or inf value")
    return arr


def cost_integrand(e: Any, u: Any, W: Any, R: Any) -> np.ndarray:
    """The cost integrand ``e'We + u'Ru`` at every sample.

    Parameters
    ----------
    e : array_like, shape (N, m)
        Cost vector at every sample (:func:`cost_vector`; the Table 1 state for
        the pitch car), m and m/s.
    u : array_like, shape (N, n_u)
        Actuator forces, N.
    W : array_like, shape (m, m)
        Weight of ``e`` (units so that ``e'We`` matches ``u'Ru``).
    R : array_like, shape (n_u, n_u)
        Weight of ``u``, 1/N^2 per cost unit.

    Returns
    -------
    numpy.ndarray, shape (N,)
        Integrand in cost units per s (``J`` is its time integral).
    """
    ea = _signal("e", e, "m, m/s", None)
    ua = _signal("u", u, "N", ea.shape[0])
    w = _checks.matrix("W", W, (ea.shape[1], ea.shape[1]))
    r = _checks.matrix("R", R, (ua.shape[1], ua.shape[1]))
    # Two-operand products: the three-operand einsum is ~15x slower (no BLAS path).
    return np.einsum("ni,ni->n", ea @ w, ea) + np.einsum("ni,ni->n", ua @ r, ua)


def cost(t: Any, e: Any, u: Any, W: Any, R: Any) -> float:
    """``J = integral (e'We + u'Ru) dt`` by the trapezoidal rule, no 1/2 factor.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times in s, N >= 2, strictly increasing.
    e : array_like, shape (N, m)
        Cost vector (the Table 1 state for the pitch car), m and m/s.
    u : array_like, shape (N, n_u)
        Actuator forces, N.
    W : array_like, shape (m, m)
        Weight of ``e``.
    R : array_like, shape (n_u, n_u)
        Weight of ``u``.

    Returns
    -------
    float
        The cost over ``[t[0], t[-1]]`` in cost units (integrand units x s);
        the seed paper's eq. (16) value is half of this.
    """
    from scipy import integrate  # lazy: scipy.integrate costs ~0.5 s to import
    ta = times(t)
    ea = _signal("e", e, "m, m/s", ta.size)
    return float(integrate.trapezoid(cost_integrand(ea, u, W, R), ta))


def times(t: Any) -> np.ndarray:
    """``t`` checked as at least 2 finite, strictly increasing sample times (s).

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times in s.

    Returns
    -------
    numpy.ndarray, shape (N,)
        The times as float64.
    """
    try:
        ta = np.asarray(t, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"t must be an array of times in s, got {_checks.show(t)}") \
            from None
    if ta.ndim != 1:
        raise ParameterError(f"t must have shape (N,), found {ta.shape}")
    if ta.size < 2:
        raise ParameterError(f"t must hold at least 2 samples, found {ta.size}")
    if not np.all(np.isfinite(ta)):
        raise ParameterError("t must be finite, found a nan or inf value")
    if np.any(np.diff(ta) <= 0.0):
        raise ParameterError("t must be strictly increasing, found a non-increasing step")
    return ta


def cost_vector(result: Any) -> np.ndarray:
    """The cost vector ``e`` of a simulation result, shape (N, 4 n_c).

    Parameters
    ----------
    result : SimResult or any object with the attributes below
        ``travel``, ``tire_deflection``, ``corner_velocity`` and
        ``wheel_velocity``, each (N, n_c) in m, m, m/s, m/s, corners in
        ``result.layout.corners`` order. A pitch-car result from before the
        vehicle family (no ``travel`` attribute) is read from its Table 1 state
        ``x`` (N, 8), which is the pitch car's cost vector.

    Returns
    -------
    numpy.ndarray, shape (N, 4 n_c)
        ``[travel, tire_deflection, corner_velocity, wheel_velocity]``, each
        block in corner order.

    Raises
    ------
    ParameterError
        For a missing attribute or blocks of different shapes.
    """
    if not hasattr(result, "travel") and not hasattr(result, "layout"):
        x = getattr(result, "x", None)
        if x is None:
            raise ParameterError("result must have attribute 'travel', found none")
        x = _signal("result.x", x, "m, m/s", None)
        if x.shape[1] != 8:
            raise ParameterError(f"result.x of a result without 'travel' must be the pitch "
                                 f"car's Table 1 state, shape (N, 8), found {x.shape}")
        return x
    blocks: list[np.ndarray] = []
    for name in COST_BLOCKS:
        try:
            value = getattr(result, name)
        except AttributeError:
            raise ParameterError(f"result must have attribute {name!r}, found none") from None
        arr = _signal(f"result.{name}", value, BLOCK_UNITS[name],
                      blocks[0].shape[0] if blocks else None)
        if blocks and arr.shape != blocks[0].shape:
            raise ParameterError(f"result.{name} must have shape {blocks[0].shape} like "
                                 f"result.travel, found {arr.shape}")
        blocks.append(arr)
    return np.hstack(blocks)
