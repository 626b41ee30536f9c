"""Proof that the MuJoCo model and the analytic model are the same system.

:func:`validate` runs the checks below for one vehicle's parameters (any class
of :mod:`halfcar_mj.params`) and returns a
:class:`Validation` (a table of checks; ``ok`` only when every one passes).

1. Continuous A, B: central differences of ``qacc`` after ``mj_forward`` at the
   ``equilibrium`` keyframe, mapped into the vehicle's state, against
   :func:`halfcar_mj.analytic.matrices` (max |error| / max |entry|).
2. B1: finite differences of the road height (which must reproduce A's tire
   columns, A dx/dr) and of the road velocity (which must reproduce B1) under
   each wheel, mapped the same way.
3. Discrete: ``mjd_transitionFD`` against the analytic model discretised the
   way MuJoCo's Euler integrator steps it; and the distance of the MuJoCo map to
   expm(A dt) at two timesteps, whose ratio gives the integrator's order.
4. |qacc| at ``equilibrium``.
5. Time domain: a 1 cm bump (under the left track only, for the roll and full
   cars, so that roll is excited) simulated in MuJoCo (passive, 0.1 ms step) against
   the analytic model integrated by ``scipy.integrate.solve_ivp``; max error of
   every state relative to that state's peak. (At the default 1 ms step the
   Euler integrator's own O(dt) error reaches about 4 % in the tire deflection
   when the tires are damped, 7020 N s/m; check 3 measures that error.)
6. Read-back: masses, inertias, stiffness, damping, anti-roll bars and
   attachment positions in the compiled MjModel against the parameters.
7. Road: heights the loop reads from the heightfield against ``mj_ray`` cast
   onto it, on every track the vehicle uses.
8. Finite amplitude: a 5 cm bump (left track only for the roll and full cars)
   simulated in MuJoCo (passive, the default 1 ms step) against the exact
   Euler map of the analytic model (:func:`halfcar_mj.analytic.euler_map`)
   fed the same road, heights and velocities from the heightfield the loop
   reads; max |error| / peak of every joint coordinate and velocity. Checks
   1-5 are linearisations or small-signal; this one measures what the
   geometry does at a finite amplitude. Bounds (:data:`FINITE_BOUNDS`):
   1e-9 for the joint geometry of the quarter, pitch and roll cars (exactly
   linear: measured <= 1e-12); the full car's mass matrix depends on its roll
   angle (measured ~1e-5) and the spatial tendons turn with pitch and roll
   (measured up to ~1e-3), so those get stated looser bounds.

10. Contact tire (``contact=True``, :func:`contact_tire`; ``tire="contact"``,
   :mod:`halfcar_mj.tire`): the static deflection after a 2 cm drop onto a flat
   road against m g / k_t (2 %); RMS body acceleration on an ISO 8608 class C
   road at 20 m/s against the point tire (5 %); and lift-off over a step
   down: the tire load from MuJoCo's contact data is 0 in the air and never
   negative.

Every check runs on either suspension geometry (``geometry``, see
:class:`halfcar_mj.model.ModelOptions`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np
import scipy.integrate
import scipy.linalg

from halfcar_mj import _checks
from halfcar_mj import road as roads
from halfcar_mj.analytic import discretize, euler_map, matrices, output_matrices
from halfcar_mj.controllers import make
from halfcar_mj.model import GEOMETRIES, WHEEL_RADIUS, ModelOptions, Vehicle, build_model
from halfcar_mj.params import VehicleParams, check_params, params_or_default
from halfcar_mj.simulate import Drive, run
from halfcar_mj.suspension import Curve, Stop, Suspension
from halfcar_mj.vehicles import layout, suffixed


@dataclass(frozen=True)
class Check:
    """One validation check: a measured error against its bound.

    Parameters
    ----------
    number : int
        The check's number (1-7, as in the module docstring).
    name : str
        What is compared.
    error : float
        The measured error (relative unless the detail gives a unit).
    bound : float
        The largest error that passes.
    detail : str, optional
        Extra information (timestep, units, worst state).
    """

    number: int
    name: str
    error: float
    bound: float
    detail: str = ""

    @property
    def passed(self) -> bool:
        return bool(np.isfinite(self.error) and self.error <= self.bound)


@dataclass(frozen=True)
class Validation:
    """All checks for one parameter set.

    Parameters
    ----------
    params : vehicle parameters
        The parameters checked.
    checks : list of Check
        The checks, in order.
    """

    params: VehicleParams
    checks: list[Check] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return all(c.passed for c in self.checks)

    def table(self) -> str:
        """A readable fixed-width table."""
        rows = [f"{'#':<3}{'check':<46}{'error':>11}{'bound':>10}  result  detail"]
        for c in self.checks:
            rows.append(
                f"{c.number:<3}{c.name:<46}{c.error:>11.2e}{c.bound:>10.2g}  "
                f"{'PASS' if c.passed else 'FAIL':<6}  {c.detail}"
            )
        rows.append(f"all {len(self.checks)} checks {'pass' if self.ok else 'do NOT pass'}")
        return "\n".join(rows)

    def to_dict(self) -> dict:
        return {
            "ok": self.ok,
            "vehicle": self.params.vehicle,
            "params": self.params.to_dict(),
            "checks": [
                {"number": c.number, "name": c.name, "error": c.error, "bound": c.bound,
                 "passed": c.passed, "detail": c.detail}
                for c in self.checks
            ],
        }


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))


def _xdot(car: Vehicle) -> np.ndarray:
    """State rate from MuJoCo (road held still): [P qvel; V qacc]."""
    m, d = car.model, car.data
    mujoco.mj_forward(m, d)
    return np.concatenate([car.P @ d.qvel[car.dof_adr], car.V @ d.qacc[car.dof_adr]])


def continuous_fd(car: Vehicle, eps: float = 1e-6):
    """Continuous A, B, and the road-height and road-velocity columns, by central differences.

    Parameters
    ----------
    car : Vehicle
        The model; it is reset to ``equilibrium`` before and after.
    eps : float
        Perturbation of each state, input and road value (SI units).

    Returns
    -------
    A (n, n), B (n, n_c), Ar (n, n_c) = d xdot / d road height, Bw (n, n_c) = d xdot / d road
    velocity (n states, n_c corners)
    """
    m, d = car.model, car.data
    lay = car.layout
    n, nc = lay.n_states, lay.n_corners
    car.reset()
    r0 = car.road_heights()
    x_eq = car.state()
    A = np.zeros((n, n))
    for i in range(n):
        e = np.zeros(n)
        e[i] = eps
        car.set_state(x_eq + e, r0)
        fp = _xdot(car)
        car.set_state(x_eq - e, r0)
        fm = _xdot(car)
        A[:, i] = (fp - fm) / (2 * eps)
    car.set_state(x_eq, r0)
    B = np.zeros((n, nc))
    scale = 1.0 * np.max(np.abs(m.actuator_ctrlrange))
    for j in range(nc):
        for sign in (1, -1):
            d.ctrl[:] = 0
            d.ctrl[car.actuator_id[j]] = sign * eps * scale
            B[:, j] += sign * _xdot(car) / (2 * eps * scale)
    d.ctrl[:] = 0
    # Road height: move the road point with the joints fixed; x changes by dx/dr.
    Ar = np.zeros((n, nc))
    Bw = np.zeros((n, nc))
    q0 = d.qpos.copy()
    R = np.vstack([car.R, np.zeros_like(car.R)])
    for j in range(nc):
        for sign in (1, -1):
            r = r0.copy()
            r[j] += sign * eps
            car.place(0.0, r, np.zeros(nc))
            d.qpos[:] = q0
            Ar[:, j] += sign * _xdot(car) / (2 * eps)
        # Road velocity, through the same mechanism the loop uses (car.place).
        for sign in (1, -1):
            w = np.zeros(nc)
            w[j] = sign * eps
            car.place(0.0, r0, w)
            rate = _xdot(car) - R @ w  # relative states: the road velocity enters directly
            Bw[:, j] += sign * rate / (2 * eps)
    car.reset()
    return A, B, Ar, Bw


def validate(params=None, time_domain: bool = True, geometry: str = "spatial",
             finite: bool = False, timestep: float | None = None,
             nonlinear: bool = False, contact: bool = False) -> Validation:
    """Run every check for one parameter set (see the module docstring).

    Parameters
    ----------
    params : vehicle parameters, optional
        Any class of :mod:`halfcar_mj.params` (the seed's pitch car when omitted).
    time_domain : bool
        Run check 5 (a 4 s simulation at 0.1 ms plus solve_ivp), about 1 s.
    geometry : str
        Suspension geometry of the MuJoCo model checked: ``"spatial"``
        (default) or ``"joint"`` (:class:`halfcar_mj.model.ModelOptions`).
    finite : bool
        Also run check 8 (finite amplitude, a 3 s simulation at 1 ms); off by
        default so that the table keeps checks 1-7 until its callers expect 8.
    timestep : float, optional
        Physics timestep of check 5, s (default :data:`TIME_DOMAIN_DT`, 0.1 ms; a
        very stiff vehicle needs a smaller one).
    nonlinear : bool
        Also run check 9 (nonlinear suspension elements against solve_ivp of the
        same nonlinear ODE, :func:`nonlinear_elements`), about 5 s.
    contact : bool
        Also run checks 10 (the contact tire, :func:`contact_tire`), about 5-20 s.

    Returns
    -------
    Validation
    """
    p = check_params(params_or_default(params))
    geometry = _checks.choice("geometry", geometry, GEOMETRIES)
    lay = layout(p)
    nc = lay.n_corners
    checks: list[Check] = []
    A, B, B1 = matrices(p)
    model = build_model(p, options=ModelOptions(geometry=geometry))
    car = Vehicle(model, p)

    # 1. continuous A, B
    A_fd, B_fd, Ar_fd, Bw_fd = continuous_fd(car)
    checks.append(Check(1, "continuous A (qacc central differences)", _rel(A_fd, A), 1e-6))
    checks.append(Check(1, "continuous B", _rel(B_fd, B), 1e-6))
    # 2. road input. Relative states (quarter, pitch, roll): the height columns must
    # equal A dx/dr and the velocity columns B1. Full car: B1 = [height | velocity].
    if lay.relative_state:
        dx_dr = -np.vstack([car.R, np.zeros_like(car.R)])
        height_ref, vel_ref = A @ dx_dr, B1
        label = "road height: d xdot/d z_r = A dx/dz_r"
    else:
        height_ref, vel_ref = B1[:, :nc], B1[:, nc:]
        label = "road height: d xdot/d z_r = B1[:, :4]"
    checks.append(Check(2, label, _rel(Ar_fd, height_ref), 1e-6))
    checks.append(Check(2, "road velocity: B1" if lay.relative_state else
                        "road velocity: B1[:, 4:]", _rel(Bw_fd, vel_ref) if np.any(vel_ref)
                        else float(np.abs(Bw_fd).max()), 1e-6))

    # 3. discrete transition against the Euler discretisation; order against expm
    errors = {}
    for dt in (1e-3, 5e-4):
        m = build_model(p, options=ModelOptions(timestep=dt, geometry=geometry))
        c = Vehicle(m, p)
        Am = np.zeros((2 * m.nv, 2 * m.nv))
        Bm = np.zeros((2 * m.nv, m.nu))
        mujoco.mjd_transitionFD(m, c.data, 1e-6, True, Am, Bm, None, None)
        T = scipy.linalg.block_diag(c.P, c.V)
        Ax, Bx = T @ Am @ np.linalg.inv(T), T @ Bm[:, c.actuator_id]
        Ad, Bd = discretize(A, B, dt, "euler")
        if dt == 1e-3:
            checks.append(Check(3, "discrete A (mjd_transitionFD vs Euler)", _rel(Ax, Ad), 1e-6,
                                f"dt={dt:g} s"))
            checks.append(Check(3, "discrete B", _rel(Bx, Bd), 1e-6, f"dt={dt:g} s"))
        # Absolute: every entry's one-step error is O(dt^(p+1)) for an order-p method.
        errors[dt] = float(np.abs(Ax - scipy.linalg.expm(A * dt)).max())
    order = math.log(errors[1e-3] / errors[5e-4]) / math.log(2.0) - 1.0
    # Euler is first order: the one-step error falls ~4x when dt halves. For stiff
    # vehicles (omega dt ~ 0.1) the next-order term shifts the estimate by up to ~0.1,
    # so 0.25 separates order 1 from order 0 or 2 without false alarms.
    checks.append(Check(
        3, "integrator order from |Ad - expm(A dt)|", abs(order - 1.0), ORDER_TOLERANCE,
        f"err {errors[1e-3]:.2e} @1ms, {errors[5e-4]:.2e} @0.5ms -> order {order:.3f}",
    ))

    # 4. equilibrium
    car.reset()
    mujoco.mj_forward(model, car.data)
    checks.append(Check(4, "|qacc| at keyframe 'equilibrium'",
                        float(np.abs(car.data.qacc).max()), 1e-9, "m/s^2, rad/s^2"))

    # 5. time domain
    if time_domain:
        dt = TIME_DOMAIN_DT if timestep is None else _checks.number("timestep", timestep, "s",
                                                                       low=0.0, strict=True)
        err, detail = _time_domain(p, geometry, dt)
        checks.append(Check(5, "time domain: 1 cm bump, MuJoCo vs solve_ivp", err, 1e-2, detail))

    # 6. read-back
    checks.append(Check(6, "read-back of params from MjModel", _readback(model, p), 1e-12))
    # 7. road heights against mj_ray
    checks.append(Check(7, "road height: heightfield sampler vs mj_ray",
                        _ray_check(p, geometry), 1e-6, "m"))
    # 8. finite amplitude against the exact Euler map
    if _checks.boolean("finite", finite):
        err, detail = finite_amplitude(p, geometry)
        checks.append(Check(8, f"finite amplitude: {FINITE_BUMP * 100:g} cm bump vs Euler map",
                            err, finite_bound(p, geometry), detail))
    # 9. nonlinear suspension elements against solve_ivp of the nonlinear ODE
    if _checks.boolean("nonlinear", nonlinear):
        err, detail = nonlinear_elements(p)
        checks.append(Check(9, "nonlinear elements: damper/spring curves and stops vs "
                               "solve_ivp", err, NONLINEAR_BOUND, detail))
    # 10. the contact tire against m g / k_t, the point tire and lift-off
    if _checks.boolean("contact", contact):
        checks.extend(contact_tire(p))
    return Validation(p, checks)


#: Bounds of checks 10: static deflection and ISO C RMS body acceleration (relative).
CONTACT_STATIC_BOUND = 0.02
CONTACT_ISO_BOUND = 0.05
#: The ISO 8608 run of check 10: road class, seed, speed (m/s) and duration (s).
CONTACT_ISO_RUN = ("C", 1, 20.0, 10.0)


def contact_tire(params) -> list[Check]:
    """Checks 10: the contact tire (:mod:`halfcar_mj.tire`), for any vehicle.

    - Static deflection: the car dropped 2 cm onto a flat road, 5 s passive at 5 m/s;
      the deflection L0 - (z_wheel_centre - z_road) of each tire (L0 its unloaded
      radius), averaged over the last second, against static load / k_t.
    - ISO 8608 class C at 20 m/s, 10 s, passive: RMS body vertical acceleration
      with the contact tire against the point tire.
    - Lift-off: a step down deeper than twice the largest static deflection
      (plus 2 cm) at 20 m/s: the contact tire's load (MuJoCo's contact force,
      :func:`halfcar_mj.tire.contact_loads`) is 0 wherever a wheel is off the
      ground and never negative; a run in which no wheel lifts off fails.

    Parameters
    ----------
    params : vehicle parameters
        Any class of :mod:`halfcar_mj.params`.

    Returns
    -------
    list of Check
    """
    p = check_params(params)
    return [_contact_static(p), _contact_iso(p), _contact_liftoff(p)]


def _contact_static(p) -> Check:
    opts = ModelOptions(tire="contact")
    model = build_model(p, roads.flat(length=200.0), opts)
    car = Vehicle(model, p)
    lay = car.layout
    dq = np.zeros(lay.nq)
    dq[[0, *range(lay.n_body, lay.nq)]] = 0.02  # the whole car 2 cm up, treads in the air
    x0 = np.concatenate([car.P @ dq, np.zeros(lay.nq)])
    res = run(car, make("passive", p), Drive(5.0, 5.0, x0, 50.0), model_options=opts)
    last = res.t >= res.t[-1] - 1.0
    free = model.tendon_lengthspring[car.tire_tendon, 0]
    wheel = WHEEL_RADIUS + res.qpos[last][:, lay.n_body:]  # wheel centre heights, m
    defl = (free - (wheel - res.road[last])).mean(axis=0)
    expected = lay.static_tire_load / np.array([c.tire_stiffness for c in lay.corners])
    rel = np.abs(defl / expected - 1.0)
    return Check(10, "contact tire: static deflection vs m g / k_t", float(rel.max()),
                 CONTACT_STATIC_BOUND, "; ".join(f"{c.name or 'wheel'} {1e3 * x:.3f} mm vs "
                                                 f"{1e3 * e:.3f}" for c, x, e in
                                                 zip(lay.corners, defl, expected)))


def _contact_iso(p) -> Check:
    lay = layout(p)
    road_class, seed, speed, duration = CONTACT_ISO_RUN
    iso = roads.iso8608(road_class, seed, length=speed * duration + 30.0,
                        track_width=_track_width(lay))
    rms = {}
    for tire in ("point", "contact"):
        opts = ModelOptions(tire=tire)
        car = Vehicle(build_model(p, iso, opts), p)
        res = run(car, make("passive", p), Drive(speed, duration, np.zeros(lay.n_states), 5.0),
                  model_options=opts)
        rms[tire] = float(np.sqrt(np.mean(res.z_c_acc ** 2)))
    err = abs(rms["contact"] / rms["point"] - 1.0)
    return Check(10, f"contact tire: RMS body acc, ISO {road_class} {speed:g} m/s", err,
                 CONTACT_ISO_BOUND, f"{rms['contact']:.4f} vs point {rms['point']:.4f} m/s^2")


def _track_width(lay) -> float | None:
    """The track width of a two-track vehicle (its ISO road then has two tracks), else None."""
    if all(c.track == "left" for c in lay.corners):
        return None
    return float(np.ptp(lay.corner_y))


def _contact_liftoff(p) -> Check:
    lay = layout(p)
    k_t = np.array([c.tire_stiffness for c in lay.corners])
    depth = 2.0 * float((lay.static_tire_load / k_t).max()) + 0.02
    ds = 0.01
    s = np.arange(4501) * ds
    drop = roads.RoadProfile("step-down", np.where(s < 15.0, 0.0, -depth), ds)
    opts = ModelOptions(tire="contact")
    car = Vehicle(build_model(p, drop, opts), p)
    res = run(car, make("passive", p), Drive(20.0, 1.5, np.zeros(lay.n_states), 5.0),
              model_options=opts)
    off, load = res.wheel_off_ground, res.tire_load
    err = max(0.0, -float(load.min())) + (float(np.abs(load[off]).max()) if off.any() else 0.0)
    return Check(10, f"contact tire: lift-off, {100 * depth:.3g} cm step down",
                 err if off.any() else math.inf, 0.0,
                 f"N; 20 m/s; {int(off.sum())} wheel-steps off the ground, min load "
                 f"{float(load.min()):.3g} N" if off.any() else "no wheel lifted off")


#: Bound of check 9: max |error| / peak per state (the issue's 1 % at 0.1 ms).
NONLINEAR_BOUND = 1e-2
#: Bump of check 9 (m): large enough that every element's every branch acts.
NONLINEAR_BUMP = 0.08


def check_suspension(peak_travel: float, peak_rate: float) -> Suspension:
    """The elements of check 9, scaled to a vehicle's linear response on the bump.

    An asymmetric digressive damper (rebound twice bump, knees at 30 % of the
    peak rate), a progressive spring (stiffer past 40 % of the peak travel), and
    stops whose clearances are 50 % (bump) and 60 % (rebound) of the peak travel.

    Parameters
    ----------
    peak_travel : float
        Largest |travel| of the linear passive car on the bump, m.
    peak_rate : float
        Largest |travel rate|, m/s.
    """
    v1, d1 = 0.3 * peak_rate, 0.4 * peak_travel
    return Suspension(
        damper=Curve(rebound=((v1, 2400.0 * v1), (3 * v1, 2400.0 * v1 + 1200.0 * 2 * v1)),
                     bump=((v1, 1200.0 * v1), (3 * v1, 1200.0 * v1 + 600.0 * 2 * v1))),
        spring=Curve(rebound=((d1, 20000.0 * d1), (2 * d1, 20000.0 * d1 + 40000.0 * d1))),
        bump_stop=Stop(0.5 * peak_travel, 2e5, 1000.0),
        rebound_stop=Stop(0.6 * peak_travel, 2e5, 1000.0))


def _reference_force(s: Suspension, d: np.ndarray, v: np.ndarray, k: np.ndarray,
                     c: np.ndarray) -> np.ndarray:
    """Check 9's own evaluation of the elements (not the engine's): N per corner."""
    out = np.zeros_like(d)
    for i in range(d.size):
        f = 0.0
        for curve, x, lin in ((s.spring, d[i], k[i]), (s.damper, v[i], c[i])):
            if curve is None:
                continue
            xs, fs = curve.table()
            j = int(np.clip(np.searchsorted(xs, x) - 1, 0, xs.size - 2))
            f += fs[j] + (fs[j + 1] - fs[j]) * (x - xs[j]) / (xs[j + 1] - xs[j]) - lin * x
        if s.rebound_stop is not None and d[i] > s.rebound_stop.clearance:
            st = s.rebound_stop
            f += max(st.stiffness * (d[i] - st.clearance) + st.damping * v[i], 0.0)
        if s.bump_stop is not None and d[i] < -s.bump_stop.clearance:
            st = s.bump_stop
            f -= max(st.stiffness * (-d[i] - st.clearance) - st.damping * v[i], 0.0)
        out[i] = f
    return out


def nonlinear_elements(params, dt: float = 1e-4,
                       elements: Callable[[float, float], Suspension] = check_suspension,
                       ) -> tuple[float, str]:
    """Check 9: MuJoCo with nonlinear elements against solve_ivp of the nonlinear ODE.

    The MuJoCo model uses the ``joint`` geometry (its suspensions exactly linear in
    the joints, so the elements are the only nonlinearity) at ``dt``; the elements
    are :func:`check_suspension`, scaled to the vehicle. The reference is
    x' = A x + B1 w - B F(delta, v), with delta and v the travel and travel rate of
    the analytic outputs (:func:`halfcar_mj.analytic.output_matrices`) and F
    evaluated by :func:`_reference_force`, written apart from the engine's.

    Parameters
    ----------
    params : vehicle parameters
    dt : float
        Physics timestep, s.
    elements : callable, optional
        ``elements(peak_travel, peak_rate) -> Suspension``, the elements checked
        (:func:`check_suspension` by default), given the linear car's peaks on the bump.

    Returns
    -------
    error : float
        Largest over the states of max |error| / peak.
    detail : str
        The worst state and the share of time each element's branch acted.
    """
    p = check_params(params)
    lay = layout(p)
    speed, duration, s_start = 5.0, 3.0, 5.0
    bump = _bump_road(lay, NONLINEAR_BUMP, 2.0, 8.0, 40.0, ds=0.01)
    drive = Drive(speed, duration, np.zeros(lay.n_states), s_start)
    linear_car = Vehicle(build_model(p, bump, ModelOptions(timestep=dt, geometry="joint")), p)
    lin = run(linear_car, make("passive", p), drive)
    assert lin.travel is not None and lin.corner_velocity is not None
    assert lin.wheel_velocity is not None
    rate = lin.corner_velocity - lin.wheel_velocity
    s = elements(float(np.abs(lin.travel).max()), float(np.abs(rate).max()))
    opts = ModelOptions(timestep=dt, geometry="joint", suspension=s)
    car = Vehicle(build_model(p, bump, opts), p, suspension=s)
    res = run(car, make("passive", p), drive)
    A, B, B1 = matrices(p)
    C, _, _, names = output_matrices(p)
    rows = {n: i for i, n in enumerate(names)}
    Ct = C[[rows[suffixed("travel", c.name)] for c in lay.corners]]
    Cv = (C[[rows[suffixed("body_vel", c.name)] for c in lay.corners]]
          - C[[rows[suffixed("wheel_vel", c.name)] for c in lay.corners]])
    k = np.array([c.spring_stiffness for c in lay.corners])
    c_lin = np.array([c.damping for c in lay.corners])
    t = res.t

    def rhs(tt, x):
        s_axle = s_start + speed * tt + car.axle_x
        z, slope = car.road.under(s_axle, car.tracks)
        w = speed * slope if lay.relative_state else np.concatenate([z, speed * slope])
        return A @ x + B1 @ w - B @ _reference_force(s, Ct @ x, Cv @ x, k, c_lin)

    cell_time = float(car.road.s[1] - car.road.s[0]) / speed
    sol = scipy.integrate.solve_ivp(rhs, (t[0], t[-1]), np.zeros(lay.n_states), t_eval=t,
                                    method="LSODA", rtol=1e-8, atol=1e-12, max_step=cell_time)
    x_ref = sol.y.T
    peak = np.abs(x_ref).max(axis=0)
    moving = peak > 1e-9 * peak.max()
    rel = np.abs(res.x - x_ref).max(axis=0)[moving] / peak[moving]
    worst = int(np.flatnonzero(moving)[np.argmax(rel)])
    d_ref, v_ref = x_ref @ Ct.T, x_ref @ Cv.T
    assert s.damper is not None and s.spring is not None
    assert s.bump_stop is not None and s.rebound_stop is not None
    acted = {"damper knee": np.abs(v_ref) > s.damper.rebound[0][0],
             "spring knee": d_ref > s.spring.rebound[0][0],
             "bump stop": d_ref < -s.bump_stop.clearance,
             "rebound stop": d_ref > s.rebound_stop.clearance}
    share = ", ".join(f"{n} {100 * a.any(axis=1).mean():.1f} %" for n, a in acted.items())
    return float(rel.max()), (f"joint geometry, dt={res.dt:g} s; worst "
                              f"{lay.state_names[worst]}; time acting: {share}")


#: Height of check 8's bump (m).
FINITE_BUMP = 0.05
#: Bounds of check 8 by (vehicle, geometry). Measured on the shipped vehicles
#: (max |error| / peak over joint coordinates and velocities, 5 cm bump, main
#: 2026-12-17): joint geometry quarter 8e-15, pitch 2e-14, roll 1e-13 (exactly
#: linear), full 4.4e-5 (its mass matrix depends on the roll angle); spatial
#: quarter 9e-15 (a vertical tendon on a slide is linear), pitch 6.0e-4, roll
#: 4.1e-3 (worst: the right wheel, which the left-track bump barely moves), full
#: 6.5e-4 (the suspension tendons turn with pitch and roll).
FINITE_BOUNDS: dict[tuple[str, str], float] = {
    ("quarter", "joint"): 1e-9, ("pitch", "joint"): 1e-9, ("roll", "joint"): 1e-9,
    ("full", "joint"): 1e-3,
    ("quarter", "spatial"): 1e-9, ("pitch", "spatial"): 3e-2, ("roll", "spatial"): 3e-2,
    ("full", "spatial"): 3e-2,
}


def finite_bound(params, geometry: str) -> float:
    """Bound of check 8 for a vehicle and geometry (:data:`FINITE_BOUNDS`).

    Parameters
    ----------
    params : vehicle parameters
        Any class of :mod:`halfcar_mj.params`.
    geometry : str
        ``"spatial"`` or ``"joint"``.
    """
    return FINITE_BOUNDS[(layout(params).vehicle, geometry)]


def finite_amplitude(params, geometry: str = "spatial", amplitude: float = FINITE_BUMP,
                     duration: float = 3.0) -> tuple[float, str]:
    """Check 8: passive MuJoCo on a bump against the exact Euler map, max |error| / peak.

    MuJoCo runs :func:`halfcar_mj.simulate.run` (passive, the default 1 ms
    Euler step). The reference steps X = [q, v] with
    :func:`halfcar_mj.analytic.euler_map` from the same initial state, fed the
    road heights and velocities under the wheels that MuJoCo's loop places
    (the compiled heightfield) and the forces MuJoCo's actuators report.

    Parameters
    ----------
    params : vehicle parameters
        Any class of :mod:`halfcar_mj.params`.
    geometry : str
        Suspension geometry of the MuJoCo model.
    amplitude : float
        Bump height, m (2 m long, met at 5 m/s; under the left track only for
        the roll and full cars).
    duration : float
        Simulated time, s.

    Returns
    -------
    error : float
        Largest over the joint coordinates and velocities of max |error| / peak.
    detail : str
        The worst entry, every entry's figure and the geometry.
    """

    p = check_params(params)
    lay = layout(p)
    speed, s_start = 5.0, 5.0
    bump = _bump_road(lay, amplitude, 2.0, 8.0, 40.0, ds=0.01)
    opts = ModelOptions(geometry=geometry)
    model = build_model(p, bump, opts)
    car = Vehicle(model, p)
    res = run(car, make("passive", p), Drive(speed, duration, np.zeros(lay.n_states), s_start))
    Ad, Bc, Bz, Bv = euler_map(p, float(model.opt.timestep))
    nq = lay.nq
    X = np.concatenate([res.qpos[0], res.qvel[0]])
    ref = np.empty((len(res.t), 2 * nq))
    for k in range(len(res.t)):
        ref[k] = X
        X = Ad @ X + Bc @ res.u[k] + Bz @ res.road[k] + Bv @ res.road_velocity[k]
    got = np.hstack([res.qpos, res.qvel])
    peak = np.abs(ref).max(axis=0)
    moving = peak > 1e-9 * peak.max()  # entries the bump does not excite have no scale
    rel = np.zeros(2 * nq)
    rel[moving] = np.abs(got - ref).max(axis=0)[moving] / peak[moving]
    names = list(lay.joints) + [f"d{j}" for j in lay.joints]
    worst = int(np.argmax(rel))
    each = ", ".join(f"{n} {r:.1e}" for n, r, mv in zip(names, rel, moving) if mv)
    return float(rel.max()), f"{geometry}; worst {names[worst]}; {each}"


#: Allowed |estimated order - 1| in check 3.
ORDER_TOLERANCE = 0.25
#: Physics step of check 5 (s).
TIME_DOMAIN_DT = 1e-4


class _Road:
    """A two-track road for checks 5 and 7: one track bumped, the other as given."""

    def __init__(self, left, right) -> None:
        self.z_left, self.z_right = left.z, right.z
        self.z, self.ds, self.s0 = left.z, left.ds, left.s0


def _bump_road(lay, amplitude: float, bump_length: float, start: float, length: float,
               ds: float | None = None):
    """A bump under the left track; under both for one-track vehicles (quarter, pitch)."""

    kw: dict[str, Any] = {} if ds is None else {"ds": ds}
    bump = roads.speed_bump(amplitude=amplitude, bump_length=bump_length, start=start,
                            length=length, **kw)
    if all(c.track == "left" for c in lay.corners):
        return bump
    flat = roads.flat(length=length, **kw)
    return _Road(bump, flat)


def _time_domain(p, geometry: str = "spatial", dt: float = 1e-4) -> tuple[float, str]:

    lay = layout(p)
    speed, duration, s_start = 5.0, 4.0, 5.0
    bump = _bump_road(lay, 0.01, 2.0, 8.0, 40.0, ds=0.01)
    # A 0.1 ms step: the check is of the model, not of Euler's O(dt) error (check 3).
    model = build_model(p, bump, ModelOptions(timestep=dt, geometry=geometry))
    car = Vehicle(model, p)
    res = run(car, make("passive", p), Drive(speed, duration, np.zeros(lay.n_states), s_start))
    A, _, B1 = matrices(p)
    t = res.t

    # The loop holds the road points where they are at t_k over each step; feed the
    # analytic model the same road as a continuous-time input.
    def rhs(tt, x):
        s = s_start + speed * tt + car.axle_x
        z, slope = car.road.under(s, car.tracks)
        w = speed * slope if lay.relative_state else np.concatenate([z, speed * slope])
        return A @ x + B1 @ w

    # w is piecewise constant (one value per heightfield cell): cap the step at one cell.
    # LSODA switches to a stiff method where a stiff vehicle (a very hard tire) needs one.
    cell_time = float(car.road.s[1] - car.road.s[0]) / speed
    sol = scipy.integrate.solve_ivp(rhs, (t[0], t[-1]), np.zeros(lay.n_states), t_eval=t,
                                    method="LSODA", rtol=1e-8, atol=1e-12, max_step=cell_time)
    x_ref = sol.y.T
    peak = np.abs(x_ref).max(axis=0)
    moving = peak > 1e-9 * peak.max()  # states the bump does not excite have no scale
    rel = np.abs(res.x - x_ref).max(axis=0)[moving] / peak[moving]
    worst = int(np.flatnonzero(moving)[np.argmax(rel)])
    return float(rel.max()), f"worst {lay.state_names[worst]}; dt={res.dt:g} s"


def _readback(m: mujoco.MjModel, p) -> float:
    """Largest relative difference between the compiled model and the parameters."""
    lay = layout(p)
    chassis = m.body("chassis").id
    pairs = [(m.body_mass[chassis], lay.sprung_mass)]
    axis = {"pitch": 1, "roll": 0}
    for dof, inertia in zip(lay.body_dofs[1:], lay.body_inertia):
        pairs.append((m.body_inertia[chassis][axis[dof]], inertia))
    for c in lay.corners:
        wheel = m.body(c.element("wheel")).id
        susp = m.tendon(c.element("suspension")).id
        tire = m.tendon(c.element("tire")).id
        top = m.site(c.element("suspension_top")).id
        pairs += [
            (m.body_mass[wheel], c.unsprung_mass),
            (m.tendon_stiffness[susp], c.spring_stiffness),
            (m.tendon_damping[susp], c.damping),
            (m.tendon_stiffness[tire], c.tire_stiffness),
            (m.tendon_damping[tire], c.tire_damping),
            (m.site_pos[top][0], c.x), (m.site_pos[top][1], c.y),
            # Wheels sit under the suspension tops.
            (m.body_pos[wheel][0], c.x), (m.body_pos[wheel][1], c.y),
        ]
        adr, num = int(m.tendon_adr[susp]), int(m.tendon_num[susp])
        if m.wrap_type[adr] == mujoco.mjtWrap.mjWRAP_JOINT:  # joint geometry: d = S_i q
            row = dict(zip(lay.joints, lay.S[lay.corners.index(c)]))
            pairs.append((num, sum(1 for v in row.values() if v != 0.0)))
            pairs += [(m.wrap_prm[w], row[m.joint(int(m.wrap_objid[w])).name])
                      for w in range(adr, adr + num)]
            pairs.append((m.tendon_lengthspring[susp][0],
                          c.static_suspension_load / c.spring_stiffness))
    rates = {(a, b): k for a, b, k in lay.antiroll}
    names = [c.element("wheel_z") for c in lay.corners]
    for tid in range(m.ntendon):
        name = m.tendon(tid).name
        if name.endswith("antiroll"):
            left = names.index(name.replace("antiroll", "left_wheel_z"))
            right = names.index(name.replace("antiroll", "right_wheel_z"))
            adr = m.tendon_adr[tid]
            pairs += [(m.tendon_stiffness[tid], rates.get((left, right), 0.0)),
                      (m.wrap_prm[adr], lay.corners[left].y - lay.corners[right].y)]
    return float(max(abs(float(got) - want) / max(abs(want), 1.0) for got, want in pairs))


def _ray_check(p, geometry: str = "spatial") -> float:
    lay = layout(p)
    profile = _bump_road(lay, 0.1, 3.0, 10.0, 30.0)
    model = build_model(p, profile, ModelOptions(geometry=geometry))
    car = Vehicle(model, p)
    d = car.data
    mujoco.mj_forward(model, d)
    road_group = int(model.geom_group[model.geom("road").id])
    groups = np.zeros(6, dtype=np.uint8)
    groups[road_group] = 1
    gid = np.zeros(1, dtype=np.int32)
    xs = np.linspace(9.0, 14.0, 97)
    err = 0.0
    # Cast under each corner's track, off the grid lines between rows (a ray can slip
    # between two triangles there): one-track roads have identical rows.
    tracks = {c.track: (0.37 if c.track == "left" else -0.37) if car.road.track_inner_y == 0
              else float(np.sign(c.y) * max(abs(c.y), car.road.track_inner_y + 0.05))
              for c in lay.corners}
    truth = {"left": getattr(profile, "z_left", profile.z),
             "right": getattr(profile, "z_right", profile.z)}
    for track, y in tracks.items():
        for x in xs:
            dist = mujoco.mj_ray(model, d, np.array([x, y, 5.0]), np.array([0.0, 0.0, -1.0]),
                                 groups, 1, -1, gid)
            here = float(car.road.height(x, track))
            ref = float(np.interp(x, profile.s0 + profile.ds * np.arange(len(truth[track])),
                                  truth[track]))
            err = max(err, abs((5.0 - dist) - here), abs(here - ref))
    return err
