"""Health checks of a run in progress: MuJoCo's bad-value warnings and physical bounds.

Both loops of :mod:`halfcar_mj.engine.kernel` (one MjData, or a
:class:`mujoco.batch.Batch`) check every :data:`CHECK_EVERY` steps; a car that
fails is reported with the time and the state, never returned as a result.
"""

from __future__ import annotations

import contextlib

import mujoco
import numpy as np

from halfcar_mj.errors import SimulationError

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


class Bounds:
    """Physical sanity bounds of a run, derived from the vehicle's static deflections.

    Parameters
    ----------
    car : halfcar_mj.model.Vehicle
        The compiled vehicle of the run.
    """

    def __init__(self, car) -> None:
        m = car.model
        lay = car.layout
        self.lay = lay
        self.qcols = car.qpos_adr
        mocap_col = m.nq + m.nv + m.na + m.nu
        self.road_cols = mocap_col + 3 * car.road_mocap + 2
        static_travel = np.array([c.static_suspension_load / c.spring_stiffness
                                  for c in lay.corners])
        static_tire = lay.static_tire_load / np.array([c.tire_stiffness for c in lay.corners])
        self.travel_limit = TRAVEL_LIMIT_STATIC * static_travel
        self.tire_limit = TIRE_LIMIT_STATIC * static_tire
        free = m.tendon_lengthspring[car.tire_tendon]
        self.unilateral = free[:, 1] > free[:, 0]
        self.angle_cols = [i for i, b in enumerate(lay.body_dofs) if b != "z"]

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
        q = states[k0:k1, self.qcols]
        travel = q @ self.lay.S.T
        tire = q @ self.lay.W.T - states[k0:k1, self.road_cols]
        bad = np.abs(travel) > self.travel_limit
        over = np.where(self.unilateral, -tire, np.abs(tire)) > self.tire_limit
        angles = np.abs(q[:, self.angle_cols]) > ANGLE_LIMIT if self.angle_cols else None
        rows = bad.any(axis=1) | over.any(axis=1)
        if angles is not None:
            rows |= angles.any(axis=1)
        if not rows.any():
            return
        i = int(np.argmax(rows))
        k = k0 + i
        corners = self.lay.corner_names
        what = []
        for j in np.flatnonzero(bad[i]):
            what.append(f"travel {corners[j] or 'suspension'} {travel[i, j]:.3g} m (limit "
                        f"{self.travel_limit[j]:.3g} m = {TRAVEL_LIMIT_STATIC:g} x static)")
        for j in np.flatnonzero(over[i]):
            what.append(f"tire deflection {corners[j] or 'tire'} {tire[i, j]:.3g} m (limit "
                        f"{self.tire_limit[j]:.3g} m = {TIRE_LIMIT_STATIC:g} x static)")
        if angles is not None:
            for j in np.flatnonzero(angles[i]):
                dof = self.lay.body_dofs[self.angle_cols[j]]
                what.append(f"{dof} {q[i, self.angle_cols[j]]:.3g} rad (limit {ANGLE_LIMIT:g})")
        raise SimulationError(
            f"the run left the vehicle's physical bounds at t = {t[k]:.4g} s: "
            f"{'; '.join(what)}; joints q = {np.array2string(q[i], precision=4)}; check the "
            "parameters, the timestep and the controller")
