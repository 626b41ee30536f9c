r"""H-infinity mixed-sensitivity output feedback (the MathWorks active-suspension design).

The design follows MathWorks' "Robust Control of an Active Suspension"
example, generalised to one actuator per corner:

* actuator ``Act = 1/(s/omega_a + 1)`` (omega_a = 60 rad/s) between the
  controller's command u_c and the suspension force (in units of
  ``force_scale`` N, kN by default as in the example);
* road input d1 weighted by ``Wroad = 0.07`` (road height, m, per wheel);
* control weight ``Wact = 0.8 (s + 50)/(s + 500)`` on each command;
* measurement noise ``0.01`` (travel, m) and ``0.5`` (acceleration, m/s^2);
* handling ``Wsd = beta / HandlingTarget`` on each suspension travel and
  comfort ``Wab = (1 - beta) / ComfortTarget`` on each body(-corner)
  acceleration, with ``HandlingTarget = 0.04 (s/8 + 1)/(s/80 + 1)`` and
  ``ComfortTarget = 0.4 (s/0.45 + 1)/(s/150 + 1)``.

The generalised plant P has inputs [d1 road, d2 travel noise, d3 acc noise,
u_c] and outputs [e1 = Wact u_c, e2 = Wab acc, e3 = Wsd travel, y]
with y = [travel + 0.01 d2; acc + 0.5 d3].

Synthesis
---------
python-control 0.10.2's ``hinfsyn`` reports a gamma that its controller does
not achieve (see FACTS). Here SLICOT ``sb10ad`` is called with ``job=4``
(sub-optimal controller at a given gamma); each controller's closed loop
``P.lft(K)`` is checked for stability and its H-infinity norm measured with
:func:`control.linfnorm`. A gamma counts as reached only when that verified
norm is <= gamma; gamma is bisected on this verified test and the reported
gamma is the measured norm of the returned controller. Every problem has a
control weight (D12 of full column rank) and noise on every measurement (D21
of full row rank); a rank-deficient problem is refused before SLICOT runs.

In the loop
-----------
:class:`HInf` discretises the controller (zero-order hold at ``control_dt``)
and steps its state at every control instant. It measures only suspension
travel and body-corner acceleration, computed from the observed state with
the analytic output map ``y = C x + D u_prev`` (u_prev: the force this
controller commanded at the previous instant, which the car applies when the
actuators neither saturate nor lag). With ``model_actuator=True`` (default)
the design's actuator filter is stepped inside the controller, so the force
sent to MuJoCo is the actuator force the design assumed (use ``False`` when
the MuJoCo model itself has ``actuator_lag = 1/omega_a``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Any, ClassVar

import control
import numpy as np

from halfcar_mj import analytic
from halfcar_mj._checks import boolean, number
from halfcar_mj._names import VEHICLES
from halfcar_mj.analytic import discretize
from halfcar_mj.errors import ParameterError
from halfcar_mj.params import VehicleParams, params_or_default
from halfcar_mj.vehicles import layout

#: The MathWorks example's weights: (gain, zero, pole) of k (s/z + 1)/(s/p + 1).
HANDLING_TARGET = (0.04, 8.0, 80.0)
COMFORT_TARGET = (0.4, 0.45, 150.0)
ACT_WEIGHT = (0.08, 50.0, 500.0)  # = 0.8 (s + 50)/(s + 500)
#: gamma values MathWorks' example prints for beta = 0.01, 0.5, 0.99.
MATHWORKS_GAMMA = {0.01: 0.94, 0.5: 0.67, 0.99: 0.89}


@dataclass(frozen=True)
class HInfDesign:
    """Result of :func:`mixed_sensitivity`.

    Attributes
    ----------
    P : control.StateSpace
        Generalised plant (command in units of ``force_scale`` N).
    K_scaled : control.StateSpace
        Controller from SLICOT: measurements [travel (m), acc (m/s^2)] to the
        command in units of ``force_scale`` N; ``P.lft(K_scaled)`` is the
        closed loop whose norm is ``gamma``.
    K : control.StateSpace
        The same controller with its output in N.
    gamma : float
        Verified closed-loop H-infinity norm, :func:`control.linfnorm` of
        ``P.lft(K_scaled)``.
    gamma_bound : float
        The gamma given to ``sb10ad`` for the returned controller (>= gamma).
    beta : float
        Handling/comfort trade-off.
    iterations : int
        sb10ad calls made.
    weights : dict
        The weights used (JSON-serialisable).
    """

    P: control.StateSpace
    K_scaled: control.StateSpace
    K: control.StateSpace
    gamma: float
    gamma_bound: float
    beta: float
    iterations: int
    weights: dict = field(default_factory=dict)


def _lead_lag(gains, zero: float, pole: float):
    """Diagonal bank of k_i (s/z + 1)/(s/p + 1): (a, b, c, d) per channel."""
    k = np.asarray(gains, dtype=float)
    d = k * pole / zero
    c = d * (zero - pole)
    return -pole, c, d


def road_height_plant(A, B, B1, C, D, D1=None) -> tuple[np.ndarray, ...]:
    """Re-express a plant driven by road velocity as one driven by road height.

    With x' = A x + B u + B1 dr/dt and y = C x + D u (+ D1 dr/dt), the state
    x~ = x - B1 r gives x~' = A x~ + (A B1) r + B u and y = C x~ + (C B1) r + D u.

    Parameters
    ----------
    A, B, B1 : numpy.ndarray
        State, input and road-velocity matrices.
    C, D : numpy.ndarray
        Output and input feed-through matrices of the outputs kept.
    D1 : numpy.ndarray, optional
        Road-velocity feed-through of those outputs; must be zero (an output
        that depends on dr/dt cannot be driven by r through a proper system).

    Returns
    -------
    A, Br, B, C, Dr, D : numpy.ndarray
        The same A, B, C, D and the road-height matrices Br = A B1, Dr = C B1.
    """
    if D1 is not None and np.any(np.asarray(D1) != 0.0):
        raise ParameterError("D1 must be zero: an output with road-velocity feed-through "
                             "cannot be driven by the road height")
    return A, A @ B1, B, C, C @ B1, D


@dataclass(frozen=True)
class HInfOptions:
    """Weights, actuator and synthesis options of :func:`mixed_sensitivity`.

    Attributes
    ----------
    force_scale : float
        N per unit of the designed command (1000: kN as in the example).
    actuator_bandwidth : float
        omega_a of the actuator 1/(s/omega_a + 1), rad/s.
    road_weight : float
        Wroad, m of road per unit disturbance.
    noise_travel, noise_acc : float
        Measurement noise weights (m, m/s^2), > 0.
    gamma_tol : float
        Relative width at which the bisection on gamma stops.
    max_seconds : float
        Wall-clock budget of the synthesis (checked between SLICOT calls), s.

    Raises
    ------
    ParameterError
        For a value that is not finite and > 0 (the message names the field).
    """

    force_scale: float = 1000.0
    actuator_bandwidth: float = 60.0
    road_weight: float = 0.07
    noise_travel: float = 0.01
    noise_acc: float = 0.5
    gamma_tol: float = 1e-3
    max_seconds: float = 60.0

    _UNITS: ClassVar[dict[str, str]] = {
        "force_scale": "N", "actuator_bandwidth": "rad/s", "road_weight": "m",
        "noise_travel": "m", "noise_acc": "m/s^2", "gamma_tol": "", "max_seconds": "s"}

    def __post_init__(self) -> None:
        for name, unit in self._UNITS.items():
            object.__setattr__(self, name, number(name, getattr(self, name), unit, low=0.0,
                                                  strict=True))

    @classmethod
    def of(cls, options: HInfOptions | None, keywords: dict) -> HInfOptions:
        """``options`` (or the defaults) with the named fields replaced by ``keywords``."""
        unknown = sorted(set(keywords) - set(cls._UNITS))
        if unknown:
            raise ParameterError(f"unknown H-infinity option {unknown[0]!r}; expected one of "
                                 f"{list(cls._UNITS)}")
        return replace(options or cls(), **keywords)


@dataclass(frozen=True)
class _PlantBlocks:
    """The plant's state-space matrices split by road / force inputs, travel / acc outputs."""

    A: np.ndarray
    Br: np.ndarray
    Bf: np.ndarray
    Ct: np.ndarray
    Drt: np.ndarray
    Dft: np.ndarray
    Ca: np.ndarray
    Dra: np.ndarray
    Dfa: np.ndarray

    @classmethod
    def split(cls, plant: control.StateSpace, n_road: int, n_travel: int) -> _PlantBlocks:
        A, B, C, D = (np.asarray(M, dtype=float) for M in (plant.A, plant.B, plant.C, plant.D))
        n_in, n_out = B.shape[1], C.shape[0]
        if not 0 < n_road < n_in or not 0 < n_travel < n_out:
            raise ParameterError(f"n_road must be in 1..{n_in - 1} and n_travel in "
                                 f"1..{n_out - 1}, got {n_road} and {n_travel}")
        r, t = n_road, n_travel
        return cls(A, B[:, :r], B[:, r:], C[:t], D[:t, :r], D[:t, r:], C[t:], D[t:, :r],
                   D[t:, r:])


def _generalised_plant(blocks: _PlantBlocks, beta: float, opts: HInfOptions):
    A, Br, Ct, Drt, Ca, Dra = blocks.A, blocks.Br, blocks.Ct, blocks.Drt, blocks.Ca, blocks.Dra
    omega_a, road_weight = opts.actuator_bandwidth, opts.road_weight
    noise_travel, noise_acc = opts.noise_travel, opts.noise_acc
    n, n_w = A.shape[0], Br.shape[1]
    n_u, n_t, n_a = blocks.Bf.shape[1], Ct.shape[0], Ca.shape[0]
    Bf = blocks.Bf * opts.force_scale
    Dft, Dfa = blocks.Dft * opts.force_scale, blocks.Dfa * opts.force_scale
    # z = [x, a]: plant plus actuator a' = -omega a + omega u_c, force = a.
    nz = n + n_u
    Az = np.zeros((nz, nz))
    Az[:n, :n], Az[:n, n:] = A, Bf
    Az[n:, n:] = -omega_a * np.eye(n_u)
    n_d = n_w + n_t + n_a
    n_in = n_d + n_u
    Bz = np.zeros((nz, n_in))
    Bz[:n, :n_w] = Br * road_weight
    Bz[n:, n_d:] = omega_a * np.eye(n_u)
    # Signals over [z | inputs].
    travel_C = np.hstack([Ct, Dft])
    travel_D = np.zeros((n_t, n_in))
    travel_D[:, :n_w] = Drt * road_weight
    acc_C = np.hstack([Ca, Dfa])
    acc_D = np.zeros((n_a, n_in))
    acc_D[:, :n_w] = Dra * road_weight
    uc_C = np.zeros((n_u, nz))
    uc_D = np.zeros((n_u, n_in))
    uc_D[:, n_d:] = np.eye(n_u)
    hk, hz, hp = HANDLING_TARGET
    ck, cz, cp = COMFORT_TARGET
    banks = [  # (signal C, signal D, gains, zero, pole) for e1, e2, e3
        (uc_C, uc_D, np.full(n_u, ACT_WEIGHT[0]), ACT_WEIGHT[1], ACT_WEIGHT[2]),
        (acc_C, acc_D, np.full(n_a, (1.0 - beta) / ck), cp, cz),  # inverse target
        (travel_C, travel_D, np.full(n_t, beta / hk), hp, hz),
    ]
    nf = sum(b[0].shape[0] for b in banks)
    N = nz + nf
    Af = np.zeros((N, N))
    Bfull = np.zeros((N, n_in))
    Af[:nz, :nz], Bfull[:nz] = Az, Bz
    Ce, De = [], []
    row = nz
    for sc, sd, k, zero, pole in banks:
        m = sc.shape[0]
        a, c, d = _lead_lag(k, zero, pole)
        Af[row:row + m, :nz] = sc
        Af[row:row + m, row:row + m] = a * np.eye(m)
        Bfull[row:row + m] = sd
        ce = np.zeros((m, N))
        ce[:, :nz] = d[:, None] * sc
        ce[:, row:row + m] = np.diag(c)
        Ce.append(ce)
        De.append(d[:, None] * sd)
        row += m
    Cy = np.zeros((n_t + n_a, N))
    Cy[:n_t, :nz], Cy[n_t:, :nz] = travel_C, acc_C
    Dy = np.vstack([travel_D, acc_D])
    Dy[:n_t, n_w:n_w + n_t] = noise_travel * np.eye(n_t)
    Dy[n_t:, n_w + n_t:n_d] = noise_acc * np.eye(n_a)
    C = np.vstack(Ce + [Cy])
    D = np.vstack(De + [Dy])
    return control.ss(Af, Bfull, C, D), n_u, n_t + n_a


def _verified(P, ncon, nmeas, gamma):
    """sb10ad(job=4) at gamma; return (controller, verified norm) or None."""
    # lazy: slycot (SLICOT's Fortran) is heavy and only an H-infinity synthesis needs it
    from slycot import sb10ad
    from slycot.exceptions import SlycotError

    n, m = P.A.shape[0], P.B.shape[1]
    p = P.C.shape[0]
    try:
        out = sb10ad(n, m, p, ncon, nmeas, gamma, P.A, P.B, P.C, P.D, job=4)
    except (SlycotError, ValueError, ArithmeticError):
        return None
    Ak, Bk, Ck, Dk = out[1:5]
    K = control.ss(Ak, Bk, Ck, Dk)
    cl = P.lft(K, ncon, nmeas)
    if cl.nstates and np.max(np.linalg.eigvals(cl.A).real) >= 0.0:
        return None
    norm = float(control.linfnorm(cl)[0])
    if not np.isfinite(norm):
        return None
    return K, norm


def mixed_sensitivity(plant: control.StateSpace, beta: float, *, n_road: int, n_travel: int,
                      options: HInfOptions | None = None, **keywords: float) -> HInfDesign:
    """Design the MathWorks mixed-sensitivity H-infinity controller for a plant.

    Parameters
    ----------
    plant : control.StateSpace
        Continuous plant with inputs [road heights (n_road, m), forces (N)]
        and outputs [suspension travels (n_travel, m), accelerations (m/s^2)].
        The number of forces is the number of controls.
    beta : float
        Trade-off, 0 < beta < 1: weight on handling (travel), 1 - beta on
        comfort (acceleration).
    n_road : int
        Number of road inputs (first inputs of ``plant``).
    n_travel : int
        Number of travel outputs (first outputs of ``plant``).
    options : HInfOptions, optional
        Weights, actuator and synthesis options (the defaults when omitted).
    **keywords : float
        Fields of :class:`HInfOptions` to replace in ``options``
        (``force_scale=500.0``, ``max_seconds=10.0``, ...).

    Returns
    -------
    HInfDesign

    Raises
    ------
    ParameterError
        Bad options, a rank-deficient problem, no stabilising controller for
        any gamma up to 1e6, or the time budget exceeded.
    """
    beta = number("beta", beta, low=0.0, strict=True)
    if beta >= 1.0:
        raise ParameterError(f"beta must be < 1 (0 < beta < 1), got {beta!r}")
    opts = HInfOptions.of(options, keywords)
    force_scale, tol, budget = opts.force_scale, opts.gamma_tol, opts.max_seconds
    wr, nt_, na_, omega = opts.road_weight, opts.noise_travel, opts.noise_acc, \
        opts.actuator_bandwidth
    P, ncon, nmeas = _generalised_plant(_PlantBlocks.split(plant, n_road, n_travel), beta, opts)
    n_e = P.C.shape[0] - nmeas
    D12 = P.D[:n_e, -ncon:]
    D21 = P.D[n_e:, :-ncon]
    if np.linalg.matrix_rank(D12) < ncon or np.linalg.matrix_rank(D21) < nmeas:
        raise ParameterError("the H-infinity problem is rank-deficient (D12 or D21); "
                             "every control needs a weight and every measurement noise")
    t0 = time.perf_counter()
    calls = 0

    def attempt(g):
        nonlocal calls
        if time.perf_counter() - t0 > budget:
            raise ParameterError(f"H-infinity synthesis exceeded max_seconds = {budget:g} s "
                                 f"after {calls} sb10ad calls")
        calls += 1
        res = _verified(P, ncon, nmeas, g)
        return res if res is not None and res[1] <= g else None

    hi, best = 1.0, None
    while best is None:
        best = attempt(hi)
        if best is None:
            hi *= 4.0
            if hi > 1e6:
                raise ParameterError("no stabilising H-infinity controller found for gamma <= 1e6")
    lo, bound = 0.0, hi
    hi = best[1]  # the verified norm is itself reachable (up to sb10ad's conditioning)
    while hi - lo > tol * hi:
        mid = 0.5 * (lo + hi)
        res = attempt(mid)
        if res is None:
            lo = mid
        else:
            hi, bound = res[1], mid
            if res[1] <= best[1]:
                best = res
    K_scaled, gamma = best
    K = control.ss(K_scaled.A, K_scaled.B, K_scaled.C * force_scale, K_scaled.D * force_scale)
    weights = {
        "road_weight": wr, "act_weight": "0.8 (s + 50)/(s + 500)",
        "handling_target": "0.04 (s/8 + 1)/(s/80 + 1)",
        "comfort_target": "0.4 (s/0.45 + 1)/(s/150 + 1)",
        "noise_travel": nt_, "noise_acc": na_, "actuator": f"1/(s/{omega:g} + 1)",
        "force_scale": force_scale,
    }
    return HInfDesign(P, K_scaled, K, float(gamma), float(bound), beta, calls, weights)


def mathworks_quarter_car(qcar: control.StateSpace, betas=(0.01, 0.5, 0.99), **options):
    """Reproduce the MathWorks example's three designs and their bump responses.

    Parameters
    ----------
    qcar : control.StateSpace
        Quarter car with inputs [road height r (m), force f_s (N)] and outputs
        [body travel x_b (m), suspension deflection x_b - x_w (m), body
        acceleration (m/s^2)], the example's ``qcar`` (force in N here).
    betas : sequence of float
        Trade-offs to design for (the example's 0.01, 0.5, 0.99).
    **options
        Passed to :func:`mixed_sensitivity`.

    Returns
    -------
    dict
        ``"designs"``: the :class:`HInfDesign` per beta; ``"bump"``: per
        ``"passive"`` and ``"beta=<b>"`` the peak |body travel| (m), peak
        |body acceleration| (m/s^2), peak |suspension deflection| (m) and
        the RMS body acceleration over the window (m/s^2), with
        the time series under ``"t"`` and ``"<name>_y"``.
    """
    designs = [mixed_sensitivity(qcar[1:3, :], b, n_road=1, n_travel=1, **options)
               for b in betas]
    return {"designs": designs, "bump": bump_response(qcar, designs, options.get(
        "actuator_bandwidth", 60.0))}


def bump_response(qcar: control.StateSpace, designs, actuator_bandwidth: float = 60.0,
                  dt: float = 0.0025, duration: float = 1.0) -> dict:
    """Linear response to the example's bump 0.025 (1 - cos 8 pi t) m, 0 <= t <= 0.25 s.

    Parameters
    ----------
    qcar : control.StateSpace
        The quarter car of :func:`mathworks_quarter_car`.
    designs : sequence of HInfDesign
        Controllers to close the loop with (through the actuator).
    actuator_bandwidth : float
        omega_a of the actuator 1/(s/omega_a + 1), rad/s.
    dt, duration : float
        Time grid of :func:`control.forced_response` (s).

    Returns
    -------
    dict
        See :func:`mathworks_quarter_car`.
    """
    t = np.arange(0.0, duration + dt / 2, dt)
    road = np.where(t <= 0.25 + 1e-12, 0.025 * (1.0 - np.cos(8.0 * np.pi * t)), 0.0)
    act = control.ss([[-actuator_bandwidth]], [[actuator_bandwidth]], [[1.0]], [[0.0]])
    out: dict[str, Any] = {"t": t.tolist()}

    def record(name, sys):
        y = np.asarray(control.forced_response(sys, t, road).outputs)
        out[name] = {"body_travel_peak": float(np.abs(y[0]).max()),
                     "body_acc_peak": float(np.abs(y[2]).max()),
                     "deflection_peak": float(np.abs(y[1]).max()),
                     "body_acc_rms": float(np.sqrt(np.mean(y[2] ** 2)))}
        out[f"{name}_y"] = y.tolist()

    record("passive", qcar[:, 0])
    for des in designs:
        # Controller K (y -> command, N) then actuator (command -> force), in feedback.
        ctrl = act * des.K  # inputs [sd, ab], output force (N)
        # Closed loop: x' from r and f; f = ctrl(y_meas) with y_meas = qcar[1:3].
        cl = _close(qcar, ctrl)
        record(f"beta={des.beta:g}", cl)
    return out


def _close(qcar: control.StateSpace, ctrl: control.StateSpace) -> control.StateSpace:
    """Closed loop r -> [x_b, sd, ab] with f = ctrl([sd, ab]) (positive feedback, no noise)."""
    A, B, C, D = qcar.A, qcar.B, qcar.C, qcar.D
    Ak, Bk, Ck, Dk = ctrl.A, ctrl.B, ctrl.C, ctrl.D
    if np.any(Dk):
        raise ParameterError("the controller with actuator must be strictly proper")
    Bu, Br = B[:, 1:2], B[:, 0:1]
    Cm, Dmu, Dmr = C[1:3], D[1:3, 1:2], D[1:3, 0:1]
    n, nk = A.shape[0], Ak.shape[0]
    Acl = np.zeros((n + nk, n + nk))
    Acl[:n, :n], Acl[:n, n:] = A, Bu @ Ck
    Acl[n:, :n], Acl[n:, n:] = Bk @ Cm, Ak + Bk @ Dmu @ Ck
    Bcl = np.vstack([Br, Bk @ Dmr])
    Ccl = np.hstack([C, D[:, 1:2] @ Ck])
    return control.ss(Acl, Bcl, Ccl, D[:, 0:1])


def vehicle_plant(params=None) -> tuple[control.StateSpace, int, np.ndarray, np.ndarray]:
    """The H-infinity design plant of a vehicle and its measurement map.

    Parameters
    ----------
    params : vehicle parameters, optional
        The vehicle (the seed's pitch car when omitted).

    Returns
    -------
    plant : control.StateSpace
        Inputs [road height under each wheel (m), force per actuator (N)];
        outputs [suspension travel per corner (m), body-corner vertical
        acceleration per corner (m/s^2)].
    n_corners : int
        Number of corners (road inputs, actuators, travels, accelerations).
    Cm, Dm : numpy.ndarray
        Measurement map over the analytic state x and the force u:
        y = Cm x + Dm u, shapes (2 n_corners, n_states) and (2 n_corners, n_corners).

    Notes
    -----
    The pitch car (today's :class:`~halfcar_mj.params.VehicleParams`): travel
    is x1, x2 and the corner accelerations are rows 5, 6 of dx/dt = A x + B u
    (no road term there). Other vehicles use ``analytic.output_matrices``'s
    ``travel_<corner>`` and ``body_vel_<corner>`` rows (acceleration =
    C_v (A x + B u)).
    """
    p = params_or_default(params)
    A, B, B1 = analytic.matrices(p)
    n_c = B.shape[1]
    if isinstance(p, VehicleParams) and A.shape[0] == 8 and B1.shape[1] == 2:
        Ct = np.eye(8)[[0, 1]]
        Cv = np.eye(8)[[4, 5]]
    else:  # the vehicle family: named outputs
        C, _D, _D1, names = analytic.output_matrices(p)
        corners = layout(p).corner_names

        def rows(prefix):
            try:
                return np.vstack([C[list(names).index(f"{prefix}_{c}" if c else prefix)]
                                  for c in corners])
            except ValueError:
                raise ParameterError(f"analytic.output_matrices has no {prefix}_<corner> "
                                     "output; H-infinity needs it") from None

        Ct, Cv = rows("travel"), rows("body_vel")
    Ca, Da = Cv @ A, Cv @ B
    Cm = np.vstack([Ct, Ca])
    Dm = np.vstack([np.zeros((n_c, n_c)), Da])
    if B1.shape[1] == 2 * n_c:  # w = [z_r, dz_r/dt]: x~ = x - B1v r
        Bh, Bv = B1[:, :n_c], B1[:, n_c:]
    elif B1.shape[1] == n_c:  # w = dz_r/dt
        Bh, Bv = np.zeros_like(B1), B1
    else:
        raise ParameterError(f"B1 has {B1.shape[1]} columns; expected {n_c} or {2 * n_c}")
    if np.any(Cv @ Bv != 0.0) or np.any(Cv @ Bh != 0.0):
        # The measured acceleration C_v (A x + B u) would miss a road term.
        raise ParameterError("the body-corner velocity rows are driven by the road directly; "
                             "the acceleration measurement needs C_v B1 = 0")
    _, Br, _, _, Dr, _ = road_height_plant(A, B, Bv, Cm, Dm)
    plant = control.ss(A, np.hstack([Br + Bh, B]), Cm, np.hstack([Dr, Dm]))
    return plant, n_c, Cm, Dm


class HInf:
    """Discretised H-infinity output feedback stepped at the control rate.

    The keyword options mirror a scenario's ``[controllers.hinf]`` table
    (every key of that table is one of them, checked against this signature).

    Parameters
    ----------
    params : vehicle parameters, optional
        Plant the controller is designed for (the seed's pitch car when omitted).
    beta : float
        Handling/comfort trade-off, 0 < beta < 1 (default 0.5).
    control_dt : float
        Control period in s the controller is discretised for (default 0.001,
        the physics step); :meth:`prepare` re-discretises for the loop's
        ``control_dt`` when they differ.
    model_actuator : bool
        Step the design's actuator 1/(s/omega_a + 1) inside the controller
        (default True; see the module docstring).
    force_scale : float
        N per unit of the designed command (1000: kN, as in the example).
    actuator_bandwidth : float
        omega_a in rad/s (default 60).
    road_weight : float
        Wroad in m (default 0.07).
    noise_travel, noise_acc : float
        Measurement noise weights in m and m/s^2 (0.01, 0.5).
    gamma_tol : float
        Relative tolerance of the gamma bisection (1e-3).
    max_seconds : float
        Time budget of the synthesis in s (60).

    Attributes
    ----------
    design : HInfDesign
        The synthesis result (generalised plant, controller, verified gamma).
    Cm, Dm : numpy.ndarray
        Measurement map y = Cm x + Dm u_prev (travel m, acceleration m/s^2).
    """

    name = "hinf"
    #: Vehicles the controller is designed for (every one: sizes from the Layout).
    vehicles: tuple[str, ...] = VEHICLES

    def __init__(self, params=None, beta: float = 0.5, control_dt: float = 0.001,  # noqa: PLR0913
                 model_actuator: bool = True, force_scale: float = 1000.0,
                 actuator_bandwidth: float = 60.0, road_weight: float = 0.07,
                 noise_travel: float = 0.01, noise_acc: float = 0.5, gamma_tol: float = 1e-3,
                 max_seconds: float = 60.0) -> None:
        plant, n_c, self.Cm, self.Dm = vehicle_plant(params)
        self._A, self._B, _ = analytic.matrices(params)
        self.n_u = n_c
        self.n_states = self.Cm.shape[1]
        self.model_actuator = boolean("model_actuator", model_actuator)
        self.options = HInfOptions(force_scale, actuator_bandwidth, road_weight, noise_travel,
                                   noise_acc, gamma_tol, max_seconds)
        self.design = mixed_sensitivity(plant, beta, n_road=n_c, n_travel=n_c,
                                        options=self.options)
        self.actuator_bandwidth = float(actuator_bandwidth)
        K = self.design.K
        if self.model_actuator:
            w = self.actuator_bandwidth
            act = control.ss(-w * np.eye(n_c), w * np.eye(n_c), np.eye(n_c), np.zeros((n_c, n_c)))
            K = act * K
        self.K_loop = K
        self._discretise(number("control_dt", control_dt, "s", low=0.0, strict=True))
        self.reset()

    def _discretise(self, control_dt: float) -> None:
        Kd = control.c2d(self.K_loop, control_dt, method="zoh")
        self.control_dt = float(control_dt)
        self.Ad, self.Bd = np.asarray(Kd.A), np.asarray(Kd.B)
        self.Cd, self.Dd = np.asarray(Kd.C), np.asarray(Kd.D)
        rho = sampled_loop_radius(self, self._A, self._B)
        if not rho < 1.0:
            raise ParameterError(f"the H-infinity loop sampled at control_dt = {control_dt:g} s "
                                 f"is unstable on the analytic plant (spectral radius {rho:.6g})")
        self.loop_radius = float(rho)

    def prepare(self, ctx) -> None:
        """Re-discretise for the loop's control period if it differs.

        Parameters
        ----------
        ctx : RunContext
            The loop's run context (``ctx.control_dt`` in s).
        """
        dt = float(ctx.control_dt)
        if abs(dt - self.control_dt) > 1e-12 * dt:
            self._discretise(dt)

    def reset(self) -> None:
        """Zero the controller state and the remembered force."""
        self._xi = np.zeros(self.Ad.shape[0])
        self._u_prev = np.zeros(self.n_u)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """Force in N from the measurements at this control instant.

        Parameters
        ----------
        obs : numpy.ndarray
            The observation; only its first ``n_states`` entries (the state) are
            read, through y = Cm x + Dm u_prev.
        """
        y = self.Cm @ obs[: self.n_states] + self.Dm @ self._u_prev
        u = self.Cd @ self._xi + self.Dd @ y
        self._xi = self.Ad @ self._xi + self.Bd @ y
        self._u_prev = u
        return u

    def loop_realisation(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The controller exactly as :meth:`__call__` steps it, as a discrete state space.

        With the loop state z = [xi, u_prev] and the observed state x (the
        observation's first ``n_states`` entries), each control instant computes
        u_k = Ck z_k + Dk x_k and z_{k+1} = Ak z_k + Bk x_k (z_0 = 0 after
        :meth:`reset`). Valid for the control period of the last discretisation
        (call it after :meth:`prepare`).

        Returns
        -------
        Ak, Bk, Ck, Dk : numpy.ndarray
            Shapes (nk + n_u, nk + n_u), (nk + n_u, n_states), (n_u, nk + n_u) and
            (n_u, n_states); u in N, x in m and m/s.
        """
        Gu = self.Dd @ self.Dm
        Ak = np.block([[self.Ad, self.Bd @ self.Dm], [self.Cd, Gu]])
        Bk = np.vstack([self.Bd @ self.Cm, self.Dd @ self.Cm])
        Ck = np.hstack([self.Cd, Gu])
        return Ak, Bk, Ck, self.Dd @ self.Cm

    def settings(self) -> dict:
        """gamma (verified), beta, weights, controller order and rate."""
        d = self.design
        return {"beta": d.beta, "gamma": d.gamma, "gamma_bound": d.gamma_bound,
                "sb10ad_calls": d.iterations, "order": int(d.K.nstates),
                "loop_order": int(self.Ad.shape[0]), "control_dt": self.control_dt,
                "model_actuator": self.model_actuator, "loop_radius": self.loop_radius,
                "weights": dict(d.weights)}


def sampled_loop_radius(ctrl: HInf, A: np.ndarray, B: np.ndarray, Ad=None, Bd=None) -> float:
    """Spectral radius of the sampled loop of an :class:`HInf` on a linear plant.

    The plant x' = A x + B u is discretised by zero-order hold at
    ``ctrl.control_dt`` unless its discrete (Ad, Bd) are given; the loop state
    is [x, controller state, u_prev] with u = Cd xi + Dd (Cm x + Dm u_prev).

    Parameters
    ----------
    ctrl : HInf
        The controller.
    A, B : numpy.ndarray
        Continuous plant (used when Ad, Bd are not given).
    Ad, Bd : numpy.ndarray, optional
        Discrete plant x[k+1] = Ad x[k] + Bd u[k] (e.g. MuJoCo's mjd_transitionFD).
    """
    if Ad is None:
        Ad, Bd = discretize(A, B, ctrl.control_dt, "zoh")
    n, nk, nu = Ad.shape[0], ctrl.Ad.shape[0], ctrl.n_u
    Cm, Dm = ctrl.Cm, ctrl.Dm
    # u = Gx x + Gxi xi + Gu u_prev
    Gx, Gxi, Gu = ctrl.Dd @ Cm, ctrl.Cd, ctrl.Dd @ Dm
    M = np.zeros((n + nk + nu, n + nk + nu))
    M[:n, :n] = Ad + Bd @ Gx
    M[:n, n:n + nk] = Bd @ Gxi
    M[:n, n + nk:] = Bd @ Gu
    M[n:n + nk, :n] = ctrl.Bd @ Cm
    M[n:n + nk, n:n + nk] = ctrl.Ad
    M[n:n + nk, n + nk:] = ctrl.Bd @ Dm
    M[n + nk:, :n], M[n + nk:, n:n + nk], M[n + nk:, n + nk:] = Gx, Gxi, Gu
    return float(np.abs(np.linalg.eigvals(M)).max())
