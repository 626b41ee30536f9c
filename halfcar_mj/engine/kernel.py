"""The stepping kernel: the only place where time advances.

Every run path steps through this module: :func:`halfcar_mj.simulate.simulate`
(:func:`run_one`, one :class:`mujoco.MjData`), :func:`halfcar_mj.batch.simulate_many`
(:func:`run_many`, one :class:`mujoco.batch.Batch` per chunk of cars) and the
Gymnasium environments (:class:`Fleet`). One step is always the same: write the
road (mocap positions and the tire-damping force), record the state row
(:data:`~halfcar_mj.engine.plan.STATE_SPEC`), at control instants compute the
command (:class:`Controls`: a linear gain as one product, the fuzzy rule bases
as one compiled call, any other controller called with its observation), step
MuJoCo, record the sensors. Every :data:`~halfcar_mj.engine.checks.CHECK_EVERY`
steps the cars are checked (MuJoCo's warnings, non-finite values, physical
bounds).

A single car steps on MjData because a one-car Batch costs about 2.5x an
``mj_step`` per step; the per-step work of both loops is the same, and
:func:`run_many` gives results bit-identical to :func:`run_one` (tested).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, cast

import mujoco
import mujoco.batch
import numpy as np

from halfcar_mj.engine.checks import (
    CHECK_EVERY,
    Bounds,
    check_diverged,
    counted_warnings,
    diverged,
)
from halfcar_mj.engine.plan import STATE_SPEC, Plan, check_command
from halfcar_mj.errors import ParameterError, SimulationError

if TYPE_CHECKING:
    from halfcar_mj.controllers.fuzzy import FuzzyPDController

#: MuJoCo's state components in the order of a state row (mjtState's bit order).
STATE_FIELDS: tuple[tuple[str, int], ...] = tuple(
    (name.removeprefix("mjSTATE_").lower(), int(bit))
    for name, bit in mujoco.mjtState.__members__.items()
    if int(bit) & (int(bit) - 1) == 0 and name != "mjNSTATE")
#: The full integration state (what a Batch's ``state`` rows hold).
INTEGRATION = mujoco.mjtState.mjSTATE_INTEGRATION
#: Components of a recorded row (STATE_SPEC), in row order.
ROW_FIELDS = ("qpos", "qvel", "act", "ctrl", "mocap_pos")


def offsets(m: mujoco.MjModel, spec: int) -> dict[str, int]:
    """Column where each state component starts in a row of ``spec`` (MuJoCo's order).

    Parameters
    ----------
    m : mujoco.MjModel
    spec : int
        A combination of :class:`mujoco.mjtState` bits.
    """
    out, col = {}, 0
    for name, bit in STATE_FIELDS:
        if spec & bit:
            out[name] = col
            col += mujoco.mj_stateSize(m, bit)
    return out


def row_columns(m: mujoco.MjModel) -> np.ndarray:
    """Columns of an INTEGRATION state row that make a recorded (STATE_SPEC) row.

    Parameters
    ----------
    m : mujoco.MjModel
    """
    offs = offsets(m, INTEGRATION)
    bits = dict(STATE_FIELDS)
    return np.concatenate([offs[f] + np.arange(mujoco.mj_stateSize(m, bits[f]))
                           for f in ROW_FIELDS])


# ---------------------------------------------------------------------------- one car
def run_one(p: Plan) -> tuple[np.ndarray, np.ndarray]:
    """Step one planned car on its MjData; return its rows and sensors.

    A linear controller (a ``state_gain``), a plain fuzzy PD controller and a
    linear law with state (H-infinity, preview) run in the compiled loops of
    :mod:`halfcar_mj.engine.compiled`, with the car's nonlinear suspension elements
    if it has any; any other controller is called from a Python loop with its
    observation (the elements then through
    :meth:`~halfcar_mj.model.Vehicle.add_element_forces`).

    Parameters
    ----------
    p : Plan
        From :func:`halfcar_mj.engine.plan.plan` (the car's data at the initial state).

    Returns
    -------
    states : numpy.ndarray, shape (n + 1, ns)
        Row k is the STATE_SPEC row before step k (row n after the last step).
    sensors : numpy.ndarray, shape (n, nsensordata)
        MuJoCo's sensors after step k.

    Raises
    ------
    ParameterError
        If the controller's first command is not one finite force per actuator.
    SimulationError
        If MuJoCo reports bad values, the state becomes non-finite, or the motion
        leaves the vehicle's physical bounds (with the time and state).
    """
    # Lazy: the fuzzy kernels and the compiled loops import numba (kept out of the
    # import of halfcar_mj.simulate for start-up time).
    from halfcar_mj.controllers.fuzzy import FuzzyBank, batchable
    from halfcar_mj.engine import compiled

    car, ctrl = p.car, p.ctrl
    m, d = car.model, car.data
    n, t, every = p.n, p.t, p.control_every
    states = np.zeros((n + 1, p.ns))
    sensors = np.zeros((n, m.nsensordata))
    mocap = np.ascontiguousarray(p.mocap.reshape(n, -1))
    qfrc, damped = road_forces(p.qfrc, car.elements is not None, n, m.nv)
    data = (states, sensors, d.qpos, d.qvel, d.act, d.ctrl, d.mocap_pos.reshape(-1),
            d.qfrc_applied, d.sensordata, car.element_arrays())
    if p.state_gain is not None:
        gain = np.ascontiguousarray(p.state_gain)

        def chunk(k0, k1):
            compiled.steps_linear(m._address, d._address, k0, k1, every, mocap, qfrc, damped,
                                  gain, *data)
    elif batchable(ctrl):
        bank = FuzzyBank([ctrl])
        obs2, u2 = np.zeros((1, p.obs.size)), np.zeros((1, m.nu))
        obs_map = np.ascontiguousarray(p.obs_map)

        def chunk(k0, k1):
            compiled.steps_fuzzy(m._address, d._address, k0, k1, every, mocap, qfrc, damped,
                                 obs_map, obs2, u2, *bank.args, *data)
    elif (law := statespace_law(p)) is not None:
        z, znew = np.zeros(law[1].shape[1]), np.zeros(law[1].shape[1])

        def chunk(k0, k1):
            compiled.steps_statespace(m._address, d._address, k0, k1, every, mocap, qfrc,
                                      damped, *law, z, znew, *data)
    else:
        chunk = _python_chunk(p, states, sensors, elements=car.elements is not None)
    bounds = Bounds(car)
    with counted_warnings():
        for k0 in range(0, n, CHECK_EVERY):
            k1 = min(k0 + CHECK_EVERY, n)
            chunk(k0, k1)
            check_diverged(d, states[k0:k1], t)
            bounds.check(states, k0, k1, t)
        mujoco.mj_getState(m, d, states[n], STATE_SPEC)
    check_diverged(d, states, t)
    return states, sensors


def road_forces(qfrc: np.ndarray | None, elements: bool, n: int,
                nv: int) -> tuple[np.ndarray, bool]:
    """The applied-force rows the compiled loops write before each step, and whether to.

    The loops add the nonlinear elements' forces to ``qfrc_applied``, so a car with
    elements has its row written every step (zeros for undamped tires), as
    :func:`_python_chunk` does; a car without them and undamped tires writes none.

    Parameters
    ----------
    qfrc : numpy.ndarray, shape (n, nv), or None
        Tire-damping forces per step (None: undamped tires).
    elements : bool
        The car has nonlinear suspension elements.
    n, nv : int
        Steps and MuJoCo dofs.

    Returns
    -------
    rows : numpy.ndarray, shape (n, nv) or (1, nv)
    damped : bool
        The loops write row k before step k.
    """
    if qfrc is not None:
        return qfrc, True
    if elements:
        return np.zeros((n, nv)), True
    return np.zeros((1, nv)), False


def statespace_law(p: Plan) -> tuple[np.ndarray, ...] | None:
    """A prepared controller's law on the recorded row, when it is linear with state.

    H-infinity (:meth:`~halfcar_mj.controllers.hinf.HInf.loop_realisation`) and
    road preview (:meth:`~halfcar_mj.controllers.preview.PreviewLQR.feedforward`)
    become u = G row + C z + f[call], z <- A z + B row; any other controller
    (or a subclass that overrides ``__call__``) gives None.

    Parameters
    ----------
    p : Plan
        The run's plan (its controller prepared).

    Returns
    -------
    tuple or None
        ``(G, C, A, B, f)``: (nu, ns), (nu, nz), (nz, nz), (nz, ns) and
        (n_calls, nu) arrays, C-contiguous.
    """
    # Lazy: both controllers' modules import python-control and scipy.signal.
    from halfcar_mj.controllers.hinf import HInf
    from halfcar_mj.controllers.preview import PreviewLQR

    ctrl, obs_map = p.ctrl, p.obs_map
    nu = p.car.model.nu
    n_calls = -(-p.n // p.control_every)
    if isinstance(ctrl, HInf) and type(ctrl).__call__ is HInf.__call__:
        Ak, Bk, Ck, Dk = (np.asarray(m, dtype=np.float64) for m in ctrl.loop_realisation())
        n = Dk.shape[1]  # the observation's first n entries are the state
        law = (Dk @ obs_map[:n], Ck, Ak, Bk @ obs_map[:n], np.zeros((n_calls, nu)))
    elif isinstance(ctrl, PreviewLQR) and type(ctrl).__call__ is PreviewLQR.__call__:
        K = np.asarray(ctrl.K, dtype=np.float64)
        ff = -np.asarray(ctrl.feedforward(), dtype=np.float64)[:n_calls]
        if ff.shape != (n_calls, nu):
            return None
        empty = np.zeros((0, obs_map.shape[1]))
        law = (-K @ obs_map[: K.shape[1]], np.zeros((nu, 0)), np.zeros((0, 0)), empty, ff)
    else:
        return None
    return tuple(np.ascontiguousarray(m) for m in law)


def _python_chunk(p: Plan, states: np.ndarray, sensors: np.ndarray, elements: bool = False):
    """The loop of :func:`run_one` in Python (a Python controller, or nonlinear elements).

    With ``elements`` each step is ``mj_step1``, the elements' forces
    (:meth:`~halfcar_mj.model.Vehicle.add_element_forces`) on top of the step's
    tire-damping row in ``qfrc_applied``, then ``mj_step2``: the forces of the state
    MuJoCo integrates, as ``mj_step`` would compute its own.
    """
    car, ctrl = p.car, p.ctrl
    m, d = car.model, car.data
    every, mocap, qfrc = p.control_every, p.mocap, p.qfrc
    mocap_pos, qfrc_applied, ctrl_buf = d.mocap_pos, d.qfrc_applied, d.ctrl
    sensordata = d.sensordata
    step, get_state, spec = mujoco.mj_step, mujoco.mj_getState, STATE_SPEC
    obs_dot, obs, n_c = p.obs_map.dot, p.obs, car.layout.n_corners

    step1, step2, add = mujoco.mj_step1, mujoco.mj_step2, car.add_element_forces

    def chunk(k0: int, k1: int) -> None:
        for k in range(k0, k1):
            mocap_pos[:] = mocap[k]
            if qfrc is not None:
                qfrc_applied[:] = qfrc[k]
            elif elements:
                qfrc_applied[:] = 0.0
            row = states[k]
            get_state(m, d, row, spec)
            if k % every == 0:
                obs_dot(row, obs)
                ctrl_buf[:] = check_command(ctrl, ctrl(obs), n_c) if k == 0 else ctrl(obs)
            if elements:
                step1(m, d)
                add(qfrc_applied)
                step2(m, d)
            else:
                step(m, d)
            sensors[k] = sensordata

    return chunk


# -------------------------------------------------------------------------- controls
class Controls:
    """The commands of many cars at a control instant, written into Batch state rows.

    Linear controllers (a ``state_gain``) are one compiled product for all of
    them (the same sums as :func:`run_one`'s compiled loop); plain
    fuzzy PD controllers one compiled call per rule base; any other controller
    is called per car with its own observation (its first command checked).

    Parameters
    ----------
    plans : sequence of Plan
        One per car, in Batch order.
    ctrl_cols : numpy.ndarray of int
        Columns of ``ctrl`` in a Batch state row.
    """

    def __init__(self, plans: Sequence[Plan], ctrl_cols: np.ndarray) -> None:
        # Lazy, as in run_one: numba.
        from halfcar_mj.controllers.fuzzy import FuzzyBank, batchable
        from halfcar_mj.engine.compiled import matvec_many, statespace_many

        self.matvec_many = matvec_many
        self.statespace_many = statespace_many
        nc = len(plans)
        nu = ctrl_cols.size
        self.plans = plans
        self.ctrl_cols = ctrl_cols
        lin = np.array([c for c, p in enumerate(plans) if p.state_gain is not None], dtype=int)
        self.gains = np.stack([plans[c].state_gain for c in lin]) if lin.size else None
        self.lin_rows = slice(None) if lin.size == nc else lin[:, None]
        self.lin_sel = slice(None) if lin.size == nc else lin
        self.u_lin = np.empty((lin.size, nu))
        fuzzy: dict[tuple, list[int]] = {}
        self.others: list[int] = []
        laws: dict[int, tuple] = {}
        for c, p in enumerate(plans):
            if p.state_gain is not None:
                continue
            if batchable(p.ctrl):
                fuzzy.setdefault(FuzzyBank.key(cast("FuzzyPDController", p.ctrl)), []).append(c)
            elif (law := statespace_law(p)) is not None:
                laws[c] = law
            else:
                self.others.append(c)
        self.statespace = _stacked_laws(laws) if laws else None
        self.call = 0
        self.fuzzy = []
        for members in fuzzy.values():
            ids = np.array(members)
            self.fuzzy.append((ids, np.stack([plans[c].obs_map for c in ids]),
                               FuzzyBank([plans[c].ctrl for c in ids]),
                               np.empty((ids.size, nu)),
                               np.empty((ids.size, plans[ids[0]].obs.size))))

    def drop(self, c: int) -> None:
        """Stop calling car c's Python controller (it failed).

        Parameters
        ----------
        c : int
            Car index.
        """
        if c in self.others:
            self.others.remove(c)

    def apply(self, rows: np.ndarray, state: np.ndarray, first: bool) -> dict[int, str]:
        """Write every car's command into ``state`` from its recorded row.

        Parameters
        ----------
        rows : numpy.ndarray, shape (n_cars, ns)
            The cars' STATE_SPEC rows at this instant.
        state : numpy.ndarray, shape (n_cars, n_state)
            The Batch's live state rows (ctrl columns written).
        first : bool
            The run's first command (Python controllers' commands are checked).

        Returns
        -------
        dict
            Car index to the message of a bad first command.
        """
        bad: dict[int, str] = {}
        cols = self.ctrl_cols
        if self.gains is not None:  # the sums of run_one's compiled loop
            self.matvec_many(self.gains, np.ascontiguousarray(rows[self.lin_sel]), self.u_lin)
            state[self.lin_rows, cols] = self.u_lin
        for ids, maps, bank, out, obs in self.fuzzy:
            self.matvec_many(maps, rows[ids], obs)
            bank(obs, out)
            state[ids[:, None], cols[None, :]] = out
        if self.statespace is not None:
            ids, law, Z, Znew, out = self.statespace
            self.statespace_many(*law, self.call, Z, Znew, np.ascontiguousarray(rows[ids]), out)
            state[ids[:, None], cols[None, :]] = out
        self.call += 1
        for c in list(self.others):
            p = self.plans[c]
            p.obs_map.dot(rows[c], p.obs)
            if first:
                try:
                    state[c, cols] = check_command(p.ctrl, p.ctrl(p.obs), cols.size)
                except ParameterError as exc:
                    bad[c] = str(exc)
            else:
                state[c, cols] = p.ctrl(p.obs)
        return bad


def _stacked_laws(laws: dict[int, tuple]) -> tuple[np.ndarray, tuple, np.ndarray, np.ndarray,
                                                   np.ndarray]:
    """Cars' state-space laws stacked car-first, zero-padded to the largest state."""
    ids = np.array(sorted(laws))
    nz = max(laws[c][1].shape[1] for c in ids)
    stacked = []
    for part in range(5):
        mats = [laws[c][part] for c in ids]
        rows = nz if part in (2, 3) else max(m.shape[0] for m in mats)
        cols = nz if part in (1, 2) else max(m.shape[1] for m in mats)
        out = np.zeros((len(ids), rows, cols))
        for i, m in enumerate(mats):
            out[i, : m.shape[0], : m.shape[1]] = m
        stacked.append(out)
    n, nu = len(ids), laws[ids[0]][0].shape[0]
    return ids, tuple(stacked), np.zeros((n, nz)), np.zeros((n, nz)), np.zeros((n, nu))


# ------------------------------------------------------------------------- many cars
MODEL_FIELDS = tuple(sorted(mujoco.batch.MODEL_FIELDS))


def _field(m: mujoco.MjModel, name: str) -> np.ndarray:
    return np.asarray(getattr(m.opt, name[4:]) if name.startswith("opt.") else getattr(m, name))


def model_shape(m: mujoco.MjModel) -> tuple:
    """The shapes of every batch model field (models with equal shapes share a Batch).

    Parameters
    ----------
    m : mujoco.MjModel
    """
    return tuple(_field(m, name).shape for name in MODEL_FIELDS)


def expand_models(batch, base: mujoco.MjModel, models: Sequence[mujoco.MjModel],
                  ids: Sequence[int]) -> None:
    """Give simulations ``ids`` every model field in which ``models`` differ from ``base``.

    The models are compiled from one spec, so the fields have one shape; copying
    every differing field (derived constants included) makes simulation i step
    exactly as on models[i]. Per-car fields on one shared model cost no more
    than the shared model itself, where ``Batch.set_models`` with one model per car
    measured 2.3x slower (each step reads its own ~90 kB model).
    The heightfield data is not a batch field: the dynamics never read it.

    Parameters
    ----------
    batch : mujoco.batch.Batch
    base : mujoco.MjModel
        The Batch's model.
    models : sequence of mujoco.MjModel
        The cars' models.
    ids : sequence of int
        The cars' simulation indices.
    """
    for name in MODEL_FIELDS:
        ref = _field(base, name)
        if ref.size == 0:
            continue
        ref_bytes = ref.tobytes()
        values = [ref if m is base else _field(m, name) for m in models]
        same = [v is ref or (v.shape == ref.shape and v.tobytes() == ref_bytes) for v in values]
        if all(same) and batch.expanded(name) is None:
            continue
        for i, v in zip(ids, values):
            if v.shape != ref.shape:
                raise RuntimeError(f"model field {name} has shape {v.shape} in run {i} "
                                   f"but {ref.shape} in the batch's model")
        per_car = batch.expand(name)
        for i, v in zip(ids, values):
            per_car[i] = v


def _varying(cols: np.ndarray, per_car: list[np.ndarray], state: np.ndarray,
             rows) -> tuple[np.ndarray, np.ndarray]:
    """Write step 0 of per-car (n, len(cols)) values into state[rows, cols]; return the
    columns that change later and their values (n, cars, changing)."""
    vals = np.stack(per_car, axis=1)
    state[rows, cols] = vals[0]
    changing = np.flatnonzero((vals != vals[:1]).any(axis=(0, 1)))
    return cols[changing], np.ascontiguousarray(vals[:, :, changing])


def run_many(plans: Sequence[Plan], nthread: int
             ) -> list[tuple[np.ndarray, np.ndarray] | str]:
    """Step planned cars together on one Batch (same model structure, length, period).

    Parameters
    ----------
    plans : sequence of Plan
        Each car's plan (its data at the initial state).
    nthread : int
        Batch worker threads (0: all CPUs); results do not depend on it.

    Returns
    -------
    list
        Per car, ``(states, sensors)`` as :func:`run_one` returns them, or the
        message of the error :func:`run_one` would raise for it (divergence,
        physical bounds, a bad first command).
    """
    run = _BatchRun(plans, nthread)
    with counted_warnings():
        for k0 in range(0, run.n, CHECK_EVERY):
            k1 = run.steps(k0, min(k0 + CHECK_EVERY, run.n))
            run.check(k0, k1)
            if not run.alive.any():
                break
        np.take(run.state, run.sel, axis=1, out=run.rows[run.n])
    return run.results()


class _BatchRun:
    """The cars of :func:`run_many` on their Batch: state rows, road writes, failures."""

    def __init__(self, plans: Sequence[Plan], nthread: int) -> None:
        m0 = plans[0].car.model
        nc, n = len(plans), plans[0].n
        self.plans, self.n, self.every = plans, n, plans[0].control_every
        self.batch = batch = mujoco.batch.Batch(m0, nc, nthread)
        expand_models(batch, m0, [p.car.model for p in plans], range(nc))
        self.state = state = batch.state
        init = np.empty(mujoco.mj_stateSize(m0, INTEGRATION))
        if state.shape[1] != init.size:
            raise RuntimeError(f"mujoco.batch state rows have {state.shape[1]} numbers, "
                               f"mj_stateSize(INTEGRATION) is {init.size}")
        for c, p in enumerate(plans):  # each plan left its car at the initial state
            mujoco.mj_getState(p.car.model, p.car.data, init, INTEGRATION)
            state[c] = init
        self.sensordata = batch.bind("sensordata")
        offs = offsets(m0, INTEGRATION)
        self.sel = row_columns(m0)
        # Road writes per step: run_one writes every mocap (and applied-force) column;
        # step k = 0 does so here, later steps only the columns that change (mj_step
        # keeps them).
        self.mocap_cols, self.mocap_vals = _varying(
            offs["mocap_pos"] + np.arange(3 * m0.nmocap), [p.mocap.reshape(n, -1) for p in plans],
            state, slice(None))
        qfrc_ids = np.array([c for c, p in enumerate(plans) if p.qfrc is not None], dtype=int)
        self.qfrc_rows = slice(None) if qfrc_ids.size == nc else qfrc_ids[:, None]
        self.qfrc_cols: np.ndarray | None
        self.qfrc_vals: np.ndarray | None
        self.qfrc_cols, self.qfrc_vals = (
            _varying(offs["qfrc_applied"] + np.arange(m0.nv), [plans[c].qfrc for c in qfrc_ids],
                     state, self.qfrc_rows) if qfrc_ids.size else (None, None))
        self.controls = Controls(plans, offs["ctrl"] + np.arange(m0.nu))
        self.rows = np.zeros((n + 1, nc, self.sel.size))
        self.sensors = np.zeros((n, nc, m0.nsensordata))
        self.alive = np.ones(nc, dtype=bool)
        self.errors: dict[int, str] = {}
        self.bounds = [Bounds(p.car) for p in plans]
        self.ids: np.ndarray | None = None  # cars still stepped (None: all)

    def fail(self, c: int, message: str) -> None:
        """Car c failed with ``message``: it is no longer stepped or controlled."""
        self.errors[c] = message
        self.alive[c] = False
        self.ids = np.flatnonzero(self.alive)
        self.controls.drop(c)

    def steps(self, k0: int, k1: int) -> int:
        """Steps k0..k1 (fewer when every car has failed); returns the end step."""
        state, rows, every, batch = self.state, self.rows, self.every, self.batch
        k = k0
        for k in range(k0, k1):
            state[:, self.mocap_cols] = self.mocap_vals[k]
            if self.qfrc_vals is not None:
                state[self.qfrc_rows, self.qfrc_cols] = self.qfrc_vals[k]
            row = rows[k]
            np.take(state, self.sel, axis=1, out=row)
            if k % every == 0:
                for c, message in self.controls.apply(row, state, k == 0).items():
                    self.fail(c, message)
            if self.ids is not None and self.ids.size == 0:
                break
            try:
                batch.step(self.ids)
            except mujoco.batch.SimulationError as exc:
                for c in exc.ids:
                    self.fail(int(c), "the simulation diverged: MuJoCo error "
                              f"{batch.error(int(c))}")
            self.sensors[k] = self.sensordata
        return int(k) + 1

    def check(self, k0: int, k1: int) -> None:
        """MuJoCo's warnings, then the physical bounds, of rows k0..k1 of every live car."""
        warning = self.batch.warning
        t = self.plans[0].t
        for c in np.flatnonzero(self.alive).tolist():
            message = diverged(warning[c], self.rows[k0:k1, c])
            if not message:
                try:
                    self.bounds[c].check(self.rows[:, c], k0, k1, t)
                except SimulationError as exc:
                    message = str(exc)
            if message:
                self.fail(int(c), message)

    def results(self) -> list[tuple[np.ndarray, np.ndarray] | str]:
        """Per car, its rows and sensors, or the message of its failure."""
        warning = self.batch.warning
        out: list[tuple[np.ndarray, np.ndarray] | str] = []
        for c in range(len(self.plans)):
            message = self.errors.get(c) or diverged(warning[c], self.rows[:, c])
            out.append(message or (np.ascontiguousarray(self.rows[:, c]),
                                   self.sensors[:, c].copy()))
        return out


# ---------------------------------------------------------------------- environments
def _ignore(message: str) -> None:
    """MuJoCo warning handler: the data's warning counters keep the record."""


class CarStepper:
    """One car on its MjData, advanced one control period at a time (the single env).

    The compiled :func:`~halfcar_mj.engine.compiled.open_steps`, with the car's
    nonlinear suspension elements (mj_step1, their forces, mj_step2) when it has any.

    Parameters
    ----------
    car : halfcar_mj.model.Vehicle
        The car, its data at the episode's initial state (its ``elements`` applied).
    mocap : numpy.ndarray, shape (n + 1, 3 nmocap)
        Mocap positions before each physics step of the episode.
    qfrc : numpy.ndarray, shape (n + 1, nv), or None
        Tire-damping forces before each step (None: undamped tires).
    """

    def __init__(self, car, mocap: np.ndarray, qfrc: np.ndarray | None) -> None:
        from halfcar_mj.engine import compiled  # numba: loaded on the first episode

        m, d = car.model, car.data
        self.car, self.k = car, 0
        self._open_steps = compiled.open_steps
        self._args = (m._address, d._address)
        rows, damped = road_forces(qfrc, car.elements is not None, mocap.shape[0], m.nv)
        self._road = (np.ascontiguousarray(mocap), np.ascontiguousarray(rows), damped)
        self._data = (d.mocap_pos.reshape(-1), d.qfrc_applied, d.sensordata,
                      int(m.sensor_adr[m.sensor("body_acc").id]) + 2, float(m.opt.gravity[2]),
                      car.element_arrays())
        self.row = np.empty(mujoco.mj_stateSize(m, STATE_SPEC))

    def advance(self, u: np.ndarray, steps: int) -> float:
        """Hold forces ``u`` (N, already clipped) for ``steps`` physics steps.

        Parameters
        ----------
        u : numpy.ndarray, shape (n_c,)
        steps : int

        Returns
        -------
        float
            Sum over the steps of the squared vertical body acceleration, m^2/s^4.
        """
        d = self.car.data
        d.ctrl[:] = u
        previous = mujoco.get_mju_user_warning()  # counted_warnings, without contextlib's cost
        mujoco.set_mju_user_warning(_ignore)
        try:
            comfort = self._open_steps(*self._args, self.k, self.k + steps, *self._road,
                                       *self._data)
        finally:
            mujoco.set_mju_user_warning(previous)
        self.k += steps
        return comfort

    def state_row(self) -> np.ndarray:
        """The current STATE_SPEC row (a work array, overwritten by the next call)."""
        mujoco.mj_getState(self.car.model, self.car.data, self.row, STATE_SPEC)
        return self.row


class FleetStepper:
    """Many cars on one mujoco.batch.Batch, advanced one control period at a time.

    With nonlinear suspension elements (``elements``) each car steps instead on its
    own MjData through the :class:`CarStepper` given to :meth:`attach`, and its state,
    sensors and warning counters are copied into the Batch's rows after each period
    (``state``, ``sensordata`` and ``batch.warning`` read as in the Batch path).
    ``mujoco.batch`` steps whole ``mj_step`` calls, with no ``mj_step1``/``mj_step2``
    split. A persistent Batch's ``forward(stage=mjSTAGE_VEL)``, the forces, then
    ``step`` is exact too (bit-identical to mj_step1/mj_step2 where measured), but
    its forward and step alone took 12 µs per car-step on one thread (64 pitch
    cars), against 13 µs for a whole compiled single-car run with the elements.

    Parameters
    ----------
    model : mujoco.MjModel
        The Batch's model (per-car fields through :func:`expand_models`).
    n : int
        Cars.
    threads : int
        Batch threads.
    elements : bool, optional
        The cars have nonlinear suspension elements (default False).
    """

    def __init__(self, model: mujoco.MjModel, n: int, threads: int,
                 elements: bool = False) -> None:
        self.batch = mujoco.batch.Batch(model, n, threads)
        self.state = self.batch.state
        #: Per car, its own stepper (elements), else None.
        self.cars: list[CarStepper | None] = [None] * n if elements else []
        self.sensordata = (np.zeros((n, model.nsensordata)) if elements
                           else self.batch.bind("sensordata"))
        self._row = np.empty(mujoco.mj_stateSize(model, INTEGRATION))
        offs = offsets(model, INTEGRATION)
        self.sel = row_columns(model)
        self.ctrl_cols = offs["ctrl"] + np.arange(model.nu)
        self.mocap_cols = offs["mocap_pos"] + np.arange(3 * model.nmocap)
        self.qfrc_cols = offs["qfrc_applied"] + np.arange(model.nv)
        self.acc_adr = int(model.sensor_adr[model.sensor("body_acc").id]) + 2
        self.gravity_z = float(model.opt.gravity[2])

    def advance(self, u: np.ndarray, ids: np.ndarray | None, k: np.ndarray, steps: int,
                road: tuple[np.ndarray, np.ndarray | None]) -> np.ndarray:
        """Hold forces ``u`` on cars ``ids`` (None: all) for ``steps`` physics steps.

        Parameters
        ----------
        u : numpy.ndarray, shape (len(ids), n_c)
            Forces, N (already clipped).
        ids : numpy.ndarray of int or None
        k : numpy.ndarray of int
            Each selected car's physics step index (advanced in place).
        steps : int
        road : (mocap, qfrc)
            Per car (n_cars, n + 1, 3 nmocap) mocap positions and (n_cars, n + 1, nv)
            tire-damping forces (None: undamped).

        Returns
        -------
        numpy.ndarray
            Per selected car, the sum of squared vertical body accelerations, m^2/s^4.
        """
        mocap, qfrc = road
        sel = np.arange(self.state.shape[0]) if ids is None else ids
        if self.cars:
            comfort = np.array([self.car(int(i)).advance(u[j], steps)
                                for j, i in enumerate(sel.tolist())])
            k[sel] += steps
            for i in sel.tolist():
                self._copy(i)
            return comfort
        rows = slice(None) if ids is None else ids[:, None]
        self.state[rows, self.ctrl_cols] = u
        comfort = np.zeros(sel.size)
        with counted_warnings():
            for _ in range(steps):
                kk = k[sel]
                self.state[rows, self.mocap_cols] = mocap[sel, kk]
                if qfrc is not None:
                    self.state[rows, self.qfrc_cols] = qfrc[sel, kk]
                self.batch.step(ids)
                acc = self.sensordata[sel, self.acc_adr] + self.gravity_z
                comfort += acc * acc
                k[sel] += 1
        self.state[rows, self.mocap_cols] = mocap[sel, k[sel]]
        return comfort

    def attach(self, i: int, car: CarStepper) -> None:
        """Step car i on its own data from now on (a new episode; ``elements`` only).

        Parameters
        ----------
        i : int
            The car.
        car : CarStepper
            Its episode's stepper, its data at the initial state (after ``mj_forward``).
        """
        if not self.cars:
            raise RuntimeError("FleetStepper.attach needs a stepper made with elements=True")
        self.cars[i] = car
        self._copy(i)

    def car(self, i: int) -> CarStepper:
        """Car i's own stepper (``elements``; after :meth:`attach`)."""
        car = self.cars[i] if self.cars else None
        if car is None:
            raise RuntimeError(f"car {i} has no stepper of its own: attach one first")
        return car

    def _copy(self, i: int) -> None:
        # Car i's state, sensors and warning counters into the Batch's rows.
        car = self.car(i).car
        mujoco.mj_getState(car.model, car.data, self._row, INTEGRATION)
        self.state[i] = self._row
        self.sensordata[i] = car.data.sensordata
        self.batch.warning[i, :, 1] = [w.number for w in car.data.warning]
