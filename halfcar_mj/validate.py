"""Proof that the MuJoCo model and the analytic model are the same system.

:func:`validate` runs the checks below for one VehicleParams and returns a
:class:`Validation` (a table of checks; ``ok`` only when every one passes).

1. Continuous A, B: central differences of ``qacc`` after ``mj_forward`` at the
   ``equilibrium`` keyframe, mapped into Table 1 coordinates, against
   :func:`halfcar_mj.analytic.matrices` (max |error| / max |entry|).
2. B1: finite differences of the road height (which must reproduce A's tire
   columns, A dx/dr) and of the road velocity (which must reproduce B1) under
   each wheel, mapped the same way.
3. Discrete: ``mjd_transitionFD`` against the analytic model discretised the
   way MuJoCo's Euler integrator steps it; and the distance of the MuJoCo map to
   expm(A dt) at two timesteps, whose ratio gives the integrator's order.
4. |qacc| at ``equilibrium``.
5. Time domain: a 1 cm bump simulated in MuJoCo (passive, 0.1 ms step) against
   the analytic model integrated by ``scipy.integrate.solve_ivp``; max error of
   every state relative to that state's peak. (At the default 1 ms step the
   Euler integrator's own O(dt) error reaches about 4 % in the tire deflection
   when the tires are damped, 7020 N s/m; check 3 measures that error.)
6. Read-back: masses, inertia, stiffness, damping and attachment positions in
   the compiled MjModel against the VehicleParams.
7. Road: heights the loop reads from the heightfield against ``mj_ray`` cast
   onto it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np
import scipy.integrate
import scipy.linalg

from halfcar_mj.analytic import discretize, matrices
from halfcar_mj.model import HalfCar, ModelOptions, build_model
from halfcar_mj.params import VehicleParams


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
    params : VehicleParams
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
            "params": self.params.to_dict(),
            "checks": [
                {"number": c.number, "name": c.name, "error": c.error, "bound": c.bound,
                 "passed": c.passed, "detail": c.detail}
                for c in self.checks
            ],
        }


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))


def _xdot(car: HalfCar) -> np.ndarray:
    """Table 1 state rate from MuJoCo (road held still): [P qvel; V qacc]."""
    m, d = car.model, car.data
    mujoco.mj_forward(m, d)
    out = np.empty(8)
    out[:4] = car.P @ d.qvel[car.dof_adr]
    out[4:] = car.V @ d.qacc[car.dof_adr]
    return out


def continuous_fd(car: HalfCar, eps: float = 1e-6):
    """Continuous A, B, and the road-height and road-velocity columns, by central differences.

    Parameters
    ----------
    car : HalfCar
        The model; it is reset to ``equilibrium`` before and after.
    eps : float
        Perturbation of each state, input and road value (SI units).

    Returns
    -------
    A (8, 8), B (8, 2), Ar (8, 2) = d xdot / d road height, Bw (8, 2) = d xdot / d road velocity
    """
    m, d = car.model, car.data
    car.reset()
    r0 = car.road_heights()
    x_eq = car.state()
    A = np.zeros((8, 8))
    for i in range(8):
        e = np.zeros(8)
        e[i] = eps
        car.set_state(x_eq + e, r0)
        fp = _xdot(car)
        car.set_state(x_eq - e, r0)
        fm = _xdot(car)
        A[:, i] = (fp - fm) / (2 * eps)
    car.set_state(x_eq, r0)
    B = np.zeros((8, 2))
    scale = 1.0 * np.max(np.abs(m.actuator_ctrlrange))
    for j in range(2):
        for sign in (1, -1):
            d.ctrl[:] = 0
            d.ctrl[j] = sign * eps * scale
            B[:, j] += sign * _xdot(car) / (2 * eps * scale)
    d.ctrl[:] = 0
    # Road height: move the road point with the joints fixed; x changes by dx/dr.
    Ar = np.zeros((8, 2))
    Bw = np.zeros((8, 2))
    q0 = d.qpos.copy()
    for j in range(2):
        for sign in (1, -1):
            r = r0.copy()
            r[j] += sign * eps
            car.place(0.0, r, np.zeros(2))
            d.qpos[:] = q0
            Ar[:, j] += sign * _xdot(car) / (2 * eps)
        # Road velocity, through the same mechanism the loop uses (car.place).
        for sign in (1, -1):
            w = np.zeros(2)
            w[j] = sign * eps
            car.place(0.0, r0, w)
            rate = _xdot(car)
            rate[2 + j] -= w[j]  # x3 = z_uf - z_rf: the road velocity enters its rate directly
            Bw[:, j] += sign * rate / (2 * eps)
    car.reset()
    return A, B, Ar, Bw


def validate(params: VehicleParams | None = None, time_domain: bool = True) -> Validation:
    """Run every check for one parameter set (see the module docstring).

    Parameters
    ----------
    params : VehicleParams, optional
        The vehicle (seed Table 2 when omitted).
    time_domain : bool
        Run check 5 (a 4 s simulation at 0.1 ms plus solve_ivp), about 1 s.

    Returns
    -------
    Validation
    """
    p = VehicleParams() if params is None else params
    checks: list[Check] = []
    A, B, B1 = matrices(p)
    model = build_model(p)
    car = HalfCar(model, p)

    # 1. continuous A, B
    A_fd, B_fd, Ar_fd, Bw_fd = continuous_fd(car)
    checks.append(Check(1, "continuous A (qacc central differences)", _rel(A_fd, A), 1e-6))
    checks.append(Check(1, "continuous B", _rel(B_fd, B), 1e-6))
    # 2. road input: height columns must equal A dx/dr, velocity columns B1
    dx_dr = np.zeros((8, 2))
    dx_dr[2, 0] = dx_dr[3, 1] = -1.0
    checks.append(Check(2, "road height: d xdot/d z_r = A dx/dz_r", _rel(Ar_fd, A @ dx_dr), 1e-6))
    checks.append(Check(2, "road velocity: B1", _rel(Bw_fd, B1), 1e-6))

    # 3. discrete transition against the Euler discretisation; order against expm
    errors = {}
    for dt in (1e-3, 5e-4):
        m = build_model(p, options=ModelOptions(timestep=dt))
        c = HalfCar(m, p)
        Am = np.zeros((2 * m.nv, 2 * m.nv))
        Bm = np.zeros((2 * m.nv, m.nu))
        mujoco.mjd_transitionFD(m, c.data, 1e-6, True, Am, Bm, None, None)
        T = scipy.linalg.block_diag(c.P, c.V)
        Ax, Bx = T @ Am @ np.linalg.inv(T), T @ Bm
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
        err, detail = _time_domain(p)
        checks.append(Check(5, "time domain: 1 cm bump, MuJoCo vs solve_ivp", err, 1e-2, detail))

    # 6. read-back
    checks.append(Check(6, "read-back of params from MjModel", _readback(model, p), 1e-12))
    # 7. road heights against mj_ray
    checks.append(Check(7, "road height: heightfield sampler vs mj_ray", _ray_check(p), 1e-6, "m"))
    return Validation(p, checks)


#: Allowed |estimated order - 1| in check 3.
ORDER_TOLERANCE = 0.25
#: Physics step of check 5 (s).
TIME_DOMAIN_DT = 1e-4


def _time_domain(p: VehicleParams) -> tuple[float, str]:
    from halfcar_mj import road as roads
    from halfcar_mj.controllers import make
    from halfcar_mj.simulate import run

    speed, duration, s_start = 5.0, 4.0, 5.0
    bump = roads.speed_bump(amplitude=0.01, bump_length=2.0, start=8.0, length=40.0, ds=0.01)
    # A 0.1 ms step: the check is of the model, not of Euler's O(dt) error (check 3).
    model = build_model(p, bump, ModelOptions(timestep=TIME_DOMAIN_DT))
    car = HalfCar(model, p)
    res = run(car, make("passive", p), speed, duration, np.zeros(8), s_start, 1)
    A, _, B1 = matrices(p)
    t = res.t
    # The loop holds the road points where they are at t_k over each step; feed the
    # analytic model the same road as a continuous-time input.
    def rhs(tt, x):
        s = s_start + speed * tt + car.axle_x
        w = speed * car.road.slope(s)
        return A @ x + B1 @ w

    # w is piecewise constant (one value per heightfield cell): cap the step at one cell.
    cell_time = float(car.road.s[1] - car.road.s[0]) / speed
    sol = scipy.integrate.solve_ivp(rhs, (t[0], t[-1]), np.zeros(8), t_eval=t, method="RK45",
                                    rtol=1e-8, atol=1e-12, max_step=cell_time)
    x_ref = sol.y.T
    peak = np.abs(x_ref).max(axis=0)
    rel = np.abs(res.x - x_ref).max(axis=0) / peak
    worst = int(np.argmax(rel))
    return float(rel.max()), f"worst x{worst + 1}; dt={res.dt:g} s"


def _readback(m: mujoco.MjModel, p: VehicleParams) -> float:
    chassis = m.body("chassis").id
    got = {
        "body_mass": m.body_mass[chassis],
        "pitch_inertia": m.body_inertia[chassis][1],
        "front_unsprung_mass": m.body_mass[m.body("front_wheel").id],
        "rear_unsprung_mass": m.body_mass[m.body("rear_wheel").id],
        "front_spring_stiffness": m.tendon_stiffness[m.tendon("front_suspension").id],
        "rear_spring_stiffness": m.tendon_stiffness[m.tendon("rear_suspension").id],
        "front_damping": m.tendon_damping[m.tendon("front_suspension").id],
        "rear_damping": m.tendon_damping[m.tendon("rear_suspension").id],
        "front_tire_stiffness": m.tendon_stiffness[m.tendon("front_tire").id],
        "rear_tire_stiffness": m.tendon_stiffness[m.tendon("rear_tire").id],
        "front_tire_damping": m.tendon_damping[m.tendon("front_tire").id],
        "rear_tire_damping": m.tendon_damping[m.tendon("rear_tire").id],
        "cg_to_front": m.site_pos[m.site("front_suspension_top").id][0],
        "cg_to_rear": -m.site_pos[m.site("rear_suspension_top").id][0],
    }
    # Wheels sit under the suspension tops.
    extra = [
        abs(m.body_pos[m.body("front_wheel").id][0] - p.cg_to_front),
        abs(m.body_pos[m.body("rear_wheel").id][0] + p.cg_to_rear),
    ]
    errs = [abs(float(v) - getattr(p, k)) / max(abs(getattr(p, k)), 1.0) for k, v in got.items()]
    return float(max(errs + extra))


def _ray_check(p: VehicleParams) -> float:
    from halfcar_mj import road as roads

    profile = roads.speed_bump(amplitude=0.1, bump_length=3.0, start=10.0, length=30.0)
    model = build_model(p, profile)
    car = HalfCar(model, p)
    d = car.data
    mujoco.mj_forward(model, d)
    road_group = int(model.geom_group[model.geom("road").id])
    groups = np.zeros(6, dtype=np.uint8)
    groups[road_group] = 1
    gid = np.zeros(1, dtype=np.int32)
    xs = np.linspace(9.0, 14.0, 97)
    err = 0.0
    # The rows are identical, so the height does not depend on y; cast off the
    # centre grid line (y = 0), where a ray can slip between two triangles.
    for x in xs:
        dist = mujoco.mj_ray(model, d, np.array([x, 0.37, 5.0]), np.array([0.0, 0.0, -1.0]),
                             groups, 1, -1, gid)
        err = max(err, abs((5.0 - dist) - float(car.road.height(x))),
                  abs(float(car.road.height(x)) - float(profile.height(x))))
    return err
