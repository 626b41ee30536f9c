r"""RMS response of any vehicle to an ISO 8608 road, from the road's PSD (the oracle).

The linear model of a vehicle (:func:`halfcar_mj.analytic.matrices`,
:func:`~halfcar_mj.analytic.output_matrices`) under a state feedback
``u = -K (x - E z_r)`` (:class:`~halfcar_mj.controllers.lqr.LQR`; ``E`` is
:func:`~halfcar_mj.analytic.equilibrium_map`, zero except for the full car;
``K = None`` is the passive car) driven at ``speed`` over a road whose tracks
have the ISO 8608 one-sided displacement PSD ``Gd(n)``
(:func:`halfcar_mj.road.iso8608_psd`, m^3, n in cycles/m) has the output variance

.. math::
    \sigma_y^2 = \int_{n_{min}}^{n_{max}} h(n)^T S(n)\, \overline{h(n)}\; dn,
    \qquad h_i(n) = G_i(j\omega)\, e^{j 2\pi n x_i}, \quad \omega = 2\pi v n,

where ``G_i`` is the response per unit road **displacement** under corner
``i`` alone (``j w`` times the road-velocity response for the quarter, pitch
and roll cars, whose disturbance is the road velocity; ``G_z + j w G_v`` for
the full car, whose road input is ``[z_r, z_r']``), ``x_i`` the corner's
position ahead of the CG (a corner at ``x_i`` sees the road ``x_i / v``
earlier: the rear wheels follow the front ones by the wheelbase delay
``e^{-j w L / v}``), and ``S(n)`` the road input PSD matrix between the corners:
``Gd(n)`` for two corners on the same track and ``rho(n) Gd(n)`` between the
left and right track, ``rho = sqrt(gamma2)`` with ``gamma2`` the isotropic
coherence :func:`halfcar_mj.road.iso8608_coherence` (real and non-negative:
the isotropic cross-spectrum has no phase). This is exactly how
:func:`halfcar_mj.road.iso8608` mixes the right track. Each corner's track is
:attr:`halfcar_mj.vehicles.Corner.track`; the quarter and pitch cars drive on
the left track only. ``track_width=None`` is a one-track road (both tracks
equal, ``rho = 1``).

The integral runs over the generator's band ``n_min .. n_max`` (its defaults:
0.011 cycles/m to ``1 / (4 ds)``, 12.5 cycles/m at ds = 2 cm) on a log-spaced
grid (Simpson's rule in ``ln n``), refined until two successive grids agree to
:data:`QUAD_RTOL`; a resonance the grid cannot resolve raises an error.

Euler discretisation
--------------------
With ``dt`` the response is that of MuJoCo's semi-implicit Euler step instead
of the continuous model: ``v+ = v + dt (A_v x + B_v u + B1_v w)``,
``p+ = p + dt (A_pv v+ + B1_p w)``, the road displacement sampled at every
step and its velocity the forward difference ``(z[k+1] - z[k]) / dt`` (the
loop's mocap road points and ``speed * slope`` on a grid of ``ds = speed dt``),
evaluated at ``z = e^{j w dt}``; the output at step k is the acceleration
MuJoCo computes at the start of that step. At ``dt = 1`` ms the difference
from the continuous integral is reported by the validation tests
(``tests/validation/test_iso_rms_family.py``).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.integrate

from halfcar_mj import _checks, analytic, road
from halfcar_mj.errors import ParameterError
from halfcar_mj.params import params_or_default
from halfcar_mj.vehicles import layout

#: Relative agreement of two successive quadrature grids that ends the refinement.
QUAD_RTOL: float = 1e-7
#: Points of the first quadrature grid, and the most a refinement may use.
QUAD_POINTS: int = 2001
QUAD_MAX_POINTS: int = 128_001
#: Default spatial band of :func:`rms_from_road_psd`, cycles/m: the defaults of
#: :func:`halfcar_mj.road.iso8608` at its default ds = 0.02 m.
DEFAULT_BAND: tuple[float, float] = (0.011, 0.25 / road.DEFAULT_DS)


def _loop(params, K):
    """Closed-loop state-space with road displacement and road velocity inputs.

    Returns A_cl, Bz, Bv, C (all outputs), Dz, Dv, names; the road enters as
    dx/dt = A_cl x + Bz z_r + Bv z_r', y = C x + Dz z_r + Dv z_r'.
    """
    lay = layout(params)
    n, nc = lay.n_states, lay.n_corners
    A, B, B1 = analytic.matrices(lay.params)
    C, D, D1, names = analytic.output_matrices(lay.params)
    if K is None:
        K = np.zeros((nc, n))
    K = _checks.matrix("K", K, (nc, n))
    E = analytic.equilibrium_map(lay.params)
    if lay.relative_state:  # w = z_r' only
        Bz, Bv, Dz, Dv = np.zeros((n, nc)), B1, np.zeros((C.shape[0], nc)), D1
    else:  # w = [z_r, z_r']
        Bz, Bv, Dz, Dv = B1[:, :nc], B1[:, nc:], D1[:, :nc], D1[:, nc:]
    # u = -K (x - E z_r)
    return (A - B @ K, Bz + B @ K @ E, Bv, C - D @ K, Dz + D @ K @ E, Dv, names, lay)


def _freqs(n) -> np.ndarray:
    """Spatial frequencies as a 1-D float array, all finite and > 0 (cycles/m)."""
    try:
        arr = np.asarray(n, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"n must be spatial frequencies in cycles/m, got {_checks.show(n)}"
                             ) from None
    if arr.ndim != 1 or arr.size == 0 or not np.all(np.isfinite(arr)) or np.any(arr <= 0.0):
        raise ParameterError(f"n must be a non-empty 1-D array of finite spatial frequencies "
                             f"> 0 cycles/m, got {_checks.show(n)}")
    return arr


def _euler(A: np.ndarray, Bin: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo's semi-implicit Euler map of dx/dt = A x + Bin w, inputs held over the step.

    :func:`halfcar_mj.analytic.discretize` gives the map of the velocity-row
    inputs; an input that enters the position rates directly (the road velocity
    in the tire deflections) adds ``dt * Bin[:h]``.
    """
    Ad, Bd = analytic.discretize(A, Bin, dt, "euler")
    h = A.shape[0] // 2
    Bd = Bd.copy()
    Bd[:h] += dt * Bin[:h]
    return Ad, Bd


def road_response(params=None, K=None, n=None, speed: float = 20.0, output: str = "body_acc",
                  dt: float | None = None) -> np.ndarray:
    """Complex response of one output per unit road displacement under each corner.

    Parameters
    ----------
    params : vehicle parameters, optional
        Any class of :mod:`halfcar_mj.params` (the seed's pitch car when omitted).
    K : array (n_c, n), optional
        State feedback, ``u = -K (x - E z_r)`` in N (as
        :attr:`halfcar_mj.controllers.lqr.LQR.K`); None: passive.
    n : array_like, shape (F,)
        Spatial frequencies in cycles/m, > 0.
    speed : float
        Forward speed in m/s, > 0 (temporal frequency ``f = speed n`` Hz).
    output : str
        An output of :func:`halfcar_mj.analytic.output_names` (default
        ``"body_acc"``, the CG vertical acceleration in m/s^2).
    dt : float, optional
        Euler time step in s (see the module notes); None: the continuous model.

    Returns
    -------
    numpy.ndarray, shape (F, n_c), complex
        ``G_i(j w)``, output units per m of road height under corner ``i`` (no
        delay: the corner's own road).
    """
    speed = _checks.number("speed", speed, "m/s", low=0.0, strict=True)
    n = _freqs(n)
    A, Bz, Bv, C, Dz, Dv, names, lay = _loop(params_or_default(params), K)
    if output not in names:
        raise ParameterError(f"output must be one of {', '.join(names)}, got {output!r}")
    row = names.index(output)
    C, Dz, Dv = C[row:row + 1], Dz[row:row + 1], Dv[row:row + 1]
    nc = lay.n_corners
    Bin = np.hstack([Bz, Bv])
    Din = np.hstack([Dz, Dv])
    omega = 2.0 * np.pi * speed * n
    if dt is None:
        G = analytic.frequency_response(A, Bin, C, Din, omega / (2.0 * np.pi))[:, 0, :]
        return G[:, :nc] + 1j * omega[:, None] * G[:, nc:]
    dt = _checks.number("dt", dt, "s", low=0.0, strict=True)
    Ad, Bd = _euler(A, Bin, dt)
    z = np.exp(1j * omega * dt)
    ns = A.shape[0]
    lhs = z[:, None, None] * np.eye(ns)[None] - Ad[None]
    G = C[None] @ np.linalg.solve(lhs, np.broadcast_to(Bd, (z.size, *Bd.shape))) + Din[None]
    G = G[:, 0, :]
    return G[:, :nc] + ((z - 1.0) / dt)[:, None] * G[:, nc:]


def input_psd(params=None, n=None, road_class: str = "B", track_width: float | None = None
              ) -> np.ndarray:
    """Road displacement PSD matrix between the corners' tracks, without the delays.

    Parameters
    ----------
    params : vehicle parameters, optional
        The vehicle (its corners' tracks, :attr:`halfcar_mj.vehicles.Corner.track`).
    n : array_like, shape (F,)
        Spatial frequencies in cycles/m, > 0.
    road_class : str
        ISO 8608 class ``"A"`` .. ``"H"``.
    track_width : float, optional
        Distance between the road's left and right tracks in m (the
        ``track_width`` of :func:`halfcar_mj.road.iso8608`); None: a one-track
        road, both tracks equal.

    Returns
    -------
    numpy.ndarray, shape (F, n_c, n_c)
        One-sided (cross-)PSD in m^3: ``Gd(n)`` on the same track,
        ``sqrt(gamma2(n)) Gd(n)`` between the left and right track.
    """
    lay = layout(params_or_default(params))
    n = _freqs(n)
    gd = road.iso8608_psd(n, road_class)
    if track_width is None:
        rho = np.ones_like(n)
    else:
        rho = np.sqrt(road.iso8608_coherence(n, track_width))
    tracks = np.array([c.track == "right" for c in lay.corners])
    same = tracks[:, None] == tracks[None, :]
    return gd[:, None, None] * np.where(same[None], 1.0, rho[:, None, None])


def output_psd(params=None, K=None, n=None, road_class: str = "B", speed: float = 20.0,
               track_width: float | None = None, output: str = "body_acc",
               dt: float | None = None) -> np.ndarray:
    """One-sided PSD of an output over spatial frequency (see the module formula).

    Parameters
    ----------
    params : vehicle parameters, optional
        The seed's pitch car when omitted.
    K : array (n_c, n), optional
        State feedback (:func:`road_response`); None: passive.
    n : array_like, shape (F,)
        Spatial frequencies in cycles/m, > 0.
    road_class : str
        ISO 8608 class ``"A"`` .. ``"H"``.
    speed : float
        Forward speed in m/s, > 0.
    track_width : float, optional
        Distance between the road's tracks in m; None: one-track road.
    output : str
        An output name of :func:`halfcar_mj.analytic.output_names`.
    dt : float, optional
        Euler time step in s; None: the continuous model.

    Returns
    -------
    numpy.ndarray, shape (F,)
        ``h^T S conj(h)`` in (output unit)^2 per cycle/m; its integral over n is
        the output variance.
    """
    return _psd(params, K, n, road_class, speed, track_width, output, dt)[0]


def _psd(params, K, n, road_class, speed, track_width, output, dt):
    """(output PSD, sum_i |h_i|^2 S_ii: its size without cancellation between corners)."""
    p = params_or_default(params)
    n = _freqs(n)
    G = road_response(p, K, n, speed, output, dt)
    x = np.array([c.x for c in layout(p).corners])
    h = G * np.exp(2j * np.pi * n[:, None] * x[None, :])
    S = input_psd(p, n, road_class, track_width)
    psd = np.einsum("fi,fij,fj->f", h, S, h.conj()).real
    size = np.einsum("fi,fii->f", np.abs(h) ** 2, S)
    return psd, size


def rms_from_road_psd(params=None, K=None, road_class: str = "B", speed: float = 20.0,
                      n_band: tuple[float, float] = DEFAULT_BAND,
                      track_width: float | None = None, *, output: str = "body_acc",
                      dt: float | None = None) -> float:
    """RMS of an output on an ISO 8608 road, by the frequency-domain integral.

    Parameters
    ----------
    params : vehicle parameters, optional
        Any class of :mod:`halfcar_mj.params` (the seed's pitch car when omitted).
    K : array (n_c, n), optional
        State feedback ``u = -K (x - E z_r)`` (N per state unit, e.g.
        ``LQR(params).K``); None: the passive car. The closed loop must be stable.
    road_class : str
        ISO 8608 class ``"A"`` .. ``"H"``.
    speed : float
        Forward speed in m/s, > 0.
    n_band : (float, float)
        Spatial band ``(n_min, n_max)`` of the road in cycles/m, 0 < n_min <
        n_max (default: :func:`halfcar_mj.road.iso8608`'s at ds = 0.02 m).
    track_width : float, optional
        Distance between the road's left and right tracks in m (the generator's
        ``track_width``); None: a one-track road (both tracks equal).
    output : str
        Output name (:func:`halfcar_mj.analytic.output_names`); default the CG
        vertical acceleration ``"body_acc"`` (m/s^2).
    dt : float, optional
        Euler time step in s for MuJoCo's discrete response; None: continuous.

    Returns
    -------
    float
        RMS of the output, in its unit (m/s^2 for ``"body_acc"``).

    Raises
    ------
    ParameterError
        For bad input, an unstable closed loop, or an integrand the quadrature
        cannot resolve within :data:`QUAD_MAX_POINTS` points.
    """
    p = params_or_default(params)
    band = _checks.vector("n_band", n_band, 2, "cycles/m", low=0.0, strict=True)
    lo, hi = float(band[0]), float(band[1])
    if not lo < hi:
        raise ParameterError(f"n_band must be (n_min, n_max) with n_min < n_max, got "
                             f"{_checks.show(band)}")
    A_cl = _loop(p, K)[0]
    if dt is None:
        unstable = np.linalg.eigvals(A_cl).real.max() >= 0.0
    else:
        dt = _checks.number("dt", dt, "s", low=0.0, strict=True)
        Ad = analytic.discretize(A_cl, np.zeros((A_cl.shape[0], 1)), dt, "euler")[0]
        unstable = np.abs(np.linalg.eigvals(Ad)).max() >= 1.0
    if unstable:
        raise ParameterError("the closed loop is not stable (continuous poles or Euler map): "
                             "no stationary RMS")

    def integral(points: int) -> tuple[float, float]:
        u = np.linspace(math.log(lo), math.log(hi), points)
        n = np.exp(u)
        g, size = _psd(p, K, n, road_class, speed, track_width, output, dt)
        return (float(scipy.integrate.simpson(g * n, x=u)),
                float(scipy.integrate.simpson(size * n, x=u)))

    points = QUAD_POINTS
    last, _ = integral(points)
    while True:
        points = 2 * points - 1
        if points > QUAD_MAX_POINTS:
            raise ParameterError(
                f"the RMS integral did not converge to {QUAD_RTOL:g} within "
                f"{QUAD_MAX_POINTS} points on n = {lo:g}..{hi:g} cycles/m")
        value, size = integral(points)
        # An output the corners cancel in (roll on equal tracks) is converged at the
        # rounding floor of the uncancelled size.
        if abs(value - last) <= max(QUAD_RTOL * abs(value), 1e-12 * size):
            return math.sqrt(max(value, 0.0))
        last = value
