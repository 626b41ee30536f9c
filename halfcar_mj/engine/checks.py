"""Health checks of a run in progress: MuJoCo's bad-value warnings and physical bounds.

Both loops of :mod:`halfcar_mj.engine.kernel` (one MjData, or a
:class:`mujoco.batch.Batch`) check every :data:`CHECK_EVERY` steps; a car that
fails is reported with the time and the state, never returned as a result.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass

import mujoco
import numpy as np

from halfcar_mj.errors import SimulationError
from halfcar_mj.vehicles import Layout

#: Sanity bounds of a run, as multiples of the vehicle's static deflections: a
#: suspension beyond this many static deflections, or a tire compressed (or, for
#: bilateral tires, stretched) beyond this many, means the run went numerically
#: wrong (or the vehicle left the regime the model describes).
TRAVEL_LIMIT_STATIC: float = 5.0
TIRE_LIMIT_STATIC: float = 10.0
#: Largest body pitch or roll angle, rad: the linear model's small-angle regime.
ANGLE_LIMIT: float = 0.5
#: Physics steps between two sanity checks in the loop.
CHECK_EVERY: int = 1000

#: MuJoCo warnings that mean the state went bad (MuJoCo resets the data and goes on).
DIVERGENCE_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADCTRL,
)


def _count_only(message: str) -> None:
    """MuJoCo warning handler for the loop: MjData's warning counters keep the record."""


@contextlib.contextmanager
def counted_warnings():
    """Within the block MuJoCo's warnings are only counted (in ``data.warning``).

    MuJoCo's default handler prints and writes ``MUJOCO_LOG.TXT`` into the
    working directory; the loops turn the counters into a SimulationError.
    """
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(_count_only)
    try:
        yield
    finally:
        mujoco.set_mju_user_warning(previous)


def diverged(warning: np.ndarray, states: np.ndarray) -> str:
    """The divergence message of one car, or '' when it is healthy.

    Parameters
    ----------
    warning : numpy.ndarray, shape (mjNWARNING, 2)
        The car's warning counters as rows (lastinfo, number).
    states : numpy.ndarray
        Its recorded rows (checked for non-finite values).

    Returns
    -------
    str
    """
    for w in DIVERGENCE_WARNINGS:
        lastinfo, number = int(warning[int(w), 0]), int(warning[int(w), 1])
        if number > 0:
            return (f"the simulation diverged: MuJoCo warning {w.name} ({number}x, "
                    f"last info {lastinfo}); check the parameters and the timestep")
    if not np.all(np.isfinite(states)):
        return "the simulation diverged (non-finite state)"
    return ""


def warning_rows(d: mujoco.MjData) -> np.ndarray:
    """An MjData's warning counters as a (mjNWARNING, 2) array (lastinfo, number).

    Parameters
    ----------
    d : mujoco.MjData
    """
    return np.array([[w.lastinfo, w.number] for w in d.warning], dtype=np.int64)


def check_diverged(d: mujoco.MjData, states: np.ndarray, t: np.ndarray) -> None:
    """Raise SimulationError if MuJoCo flagged bad values or the state is not finite.

    On a bad acceleration MuJoCo resets the data and carries on, so a finite state
    alone does not prove a healthy run: its warning counters do.

    Parameters
    ----------
    d : mujoco.MjData
    states : numpy.ndarray, shape (k, ns)
        Rows recorded so far.
    t : numpy.ndarray
        Times of the rows, s.

    Raises
    ------
    SimulationError
    """
    for w in DIVERGENCE_WARNINGS:
        info = d.warning[w]
        if info.number > 0:
            raise SimulationError(
                f"the simulation diverged: MuJoCo warning {w.name} ({info.number}x, "
                f"last info {info.lastinfo}) by t = {d.time:.4g} s; check the parameters and "
                "the timestep"
            )
    bad = ~np.isfinite(states).all(axis=1)
    if bad.any():
        k = int(np.argmax(bad))
        when = f" at t = {t[k]:.4g} s" if k < len(t) else ""
        raise SimulationError(f"the simulation diverged (non-finite state){when}")


@dataclass(frozen=True)
class Limits:
    """The physical sanity bounds of one vehicle, from its static deflections.

    Attributes
    ----------
    layout : Layout
    travel : numpy.ndarray, shape (n_c,)
        Largest |suspension travel| per corner, m (:data:`TRAVEL_LIMIT_STATIC` x static).
    tire : numpy.ndarray, shape (n_c,)
        Largest tire deflection per corner, m (:data:`TIRE_LIMIT_STATIC` x static).
    angle_cols : tuple of int
        Body joints that are angles (checked against :data:`ANGLE_LIMIT`).
    """

    layout: Layout
    travel: np.ndarray
    tire: np.ndarray
    angle_cols: tuple[int, ...]

    @classmethod
    def of(cls, lay: Layout) -> Limits:
        """The limits of a vehicle structure.

        Parameters
        ----------
        lay : Layout
        """
        static_travel = np.array([c.static_suspension_load / c.spring_stiffness
                                  for c in lay.corners])
        static_tire = lay.static_tire_load / np.array([c.tire_stiffness for c in lay.corners])
        return cls(lay, TRAVEL_LIMIT_STATIC * static_travel, TIRE_LIMIT_STATIC * static_tire,
                   tuple(i for i, b in enumerate(lay.body_dofs) if b != "z"))

    def message(self, q: np.ndarray, travel: np.ndarray, tire: np.ndarray,
                when: float) -> str:
        """What left the bounds in one row, as a SimulationError message.

        Parameters
        ----------
        q : numpy.ndarray, shape (nq,)
            The joints, m or rad.
        travel, tire : numpy.ndarray, shape (n_c,)
            Suspension travel and tire deflection, m (the tire's sign as checked:
            compression positive for unilateral tires).
        when : float
            Time of the row, s.
        """
        corners = self.layout.corner_names
        what = []
        for j in np.flatnonzero(np.abs(travel) > self.travel):
            what.append(f"travel {corners[j] or 'suspension'} {travel[j]:.3g} m (limit "
                        f"{self.travel[j]:.3g} m = {TRAVEL_LIMIT_STATIC:g} x static)")
        for j in np.flatnonzero(tire > self.tire):
            what.append(f"tire deflection {corners[j] or 'tire'} {tire[j]:.3g} m (limit "
                        f"{self.tire[j]:.3g} m = {TIRE_LIMIT_STATIC:g} x static)")
        for col in self.angle_cols:
            if abs(q[col]) > ANGLE_LIMIT:
                what.append(f"{self.layout.body_dofs[col]} {q[col]:.3g} rad (limit "
                            f"{ANGLE_LIMIT:g})")
        return (f"the run left the vehicle's physical bounds at t = {when:.4g} s: "
                f"{'; '.join(what)}; joints q = {np.array2string(q, precision=4)}; check the "
                "parameters, the timestep and the controller")


class Bounds:
    """Physical sanity bounds of a MuJoCo run, checked on its recorded rows.

    Parameters
    ----------
    car : halfcar_mj.model.Vehicle
        The compiled vehicle of the run.
    """

    def __init__(self, car) -> None:
        m = car.model
        self.limits = Limits.of(car.layout)
        self.qcols = car.qpos_adr
        mocap_col = m.nq + m.nv + m.na + m.nu
        self.road_cols = mocap_col + 3 * car.road_mocap + 2
        free = m.tendon_lengthspring[car.tire_tendon]
        self.unilateral = free[:, 1] > free[:, 0]

    def check(self, states: np.ndarray, k0: int, k1: int, t: np.ndarray) -> None:
        """Raise SimulationError if rows k0..k1 of ``states`` leave the bounds.

        Parameters
        ----------
        states : numpy.ndarray, shape (n + 1, ns)
            Recorded rows (STATE_SPEC).
        k0, k1 : int
            Rows to check, [k0, k1).
        t : numpy.ndarray
            Times of the rows, s.

        Raises
        ------
        SimulationError
            Naming the time, the quantity, its limit and the joints.
        """
        lim = self.limits
        q = states[k0:k1, self.qcols]
        travel = q @ lim.layout.S.T
        tire = q @ lim.layout.W.T - states[k0:k1, self.road_cols]
        tire = np.where(self.unilateral, -tire, np.abs(tire))
        rows = (np.abs(travel) > lim.travel).any(axis=1) | (tire > lim.tire).any(axis=1)
        if lim.angle_cols:
            rows |= (np.abs(q[:, list(lim.angle_cols)]) > ANGLE_LIMIT).any(axis=1)
        if rows.any():
            i = int(np.argmax(rows))
            raise SimulationError(lim.message(q[i], travel[i], tire[i], float(t[k0 + i])))
