"""Build the MuJoCo model of any vehicle from its parameters and a road, and reach it by name.

Each vehicle has its MJCF file in ``models/`` (``quarter_car.xml``,
``halfcar.xml`` for the pitch car, ``roll_car.xml``, ``full_car.xml``) and a
``<file>_scene.xml`` that includes it with the shared ``scene.xml`` (road,
light, sky); all ship inside the package. :func:`build_spec` edits the
vehicle's scene through :class:`mujoco.MjSpec` so that every physical number
comes from one parameter object (no copied XML); the element names come from
:class:`halfcar_mj.vehicles.Layout`.

Geometry (fixed, visual only): CG 0.8 m above the road at equilibrium, wheel
centres 0.3 m above it, suspension tendons vertical between the body at CG
height and the wheel centre, tire tendons from the wheel centre to the road
point under it.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from halfcar_mj import _checks
from halfcar_mj.analytic import equilibrium_map
from halfcar_mj.errors import ParameterError

# ROAD_HALF_WIDTH, Heightfield, road_tracks and write_heightfield are re-exported: they
# were this module's before halfcar_mj.heightfield held them.
from halfcar_mj.heightfield import (  # noqa: F401
    ROAD_HALF_WIDTH,
    TWO_TRACK_ROWS,
    Heightfield,
    RoadSampler,
    heightfield,
    road_tracks,
    set_heightfield,
    write_heightfield,
)
from halfcar_mj.params import GRAVITY, params_or_default
from halfcar_mj.suspension import (
    ElementArrays,
    Suspension,
    element_force,
    no_elements,
    per_corner,
    tables,
)
from halfcar_mj.tire import TIRES, TREAD_HALF_WIDTH, add_treads, contact_parameters, envelope
from halfcar_mj.vehicles import Layout, layout

#: Height of the CG above the road at static equilibrium (m, visual choice).
CG_HEIGHT = 0.8
#: Height of the wheel centres above the road at static equilibrium (m), = wheel radius.
WHEEL_RADIUS = 0.3
#: Upper end of the tire spring's dead band when tires are unilateral (m).
_LIFTOFF_LENGTH = 1.0e3

#: The pitch car's element names (every vehicle's come from its Layout).
JOINTS = ("body_z", "body_pitch", "front_wheel_z", "rear_wheel_z")
TENDONS = ("front_suspension", "rear_suspension", "front_tire", "rear_tire")
ACTUATORS = ("u_front", "u_rear")
ROAD_BODIES = ("front_road", "rear_road")


def model_dir() -> Path:
    """Folder holding ``halfcar.xml`` and ``scene.xml``.

    The wheel ships the repository's top-level ``models/`` as ``halfcar_mj/models``;
    an editable install falls back to the repository folder.
    """
    packaged = Path(str(resources.files("halfcar_mj"))) / "models"
    if (packaged / "scene.xml").is_file():
        return packaged
    return Path(__file__).resolve().parent.parent / "models"


@dataclass(frozen=True)
class ModelOptions:
    """Options of the MuJoCo model that are not vehicle parameters.

    Attributes
    ----------
    u_max : float or tuple of float
        Actuator force limit in N (one number for every actuator, or one per
        actuator in the vehicle's corner order); they become ``ctrlrange``.
    actuator_lag : float
        First-order actuator time constant in s (MuJoCo ``dyntype="filter"``);
        0 means the force follows the command at once.
    unilateral_tires : bool
        If True the tire spring only pushes (a dead band on ``springlength``) so
        a wheel can lift off. Tire damping, if any, is not gated (documented
        limitation).
    timestep : float
        Physics time step in s.
    integrator : str
        MuJoCo integrator: ``"Euler"`` (default; semi-implicit, and the one
        whose step the analytic discretisation reproduces to 1e-10),
        ``"implicitfast"``, ``"implicit"`` or ``"RK4"``.
    geometry : str
        Suspension geometry: ``"spatial"`` (default) draws each suspension as a
        spatial tendon between a site on the hinged chassis and the wheel
        centre, so the step is slightly nonlinear in pitch and roll;
        ``"joint"`` makes each suspension a ``fixed`` tendon in joint
        coordinates, length S_i q (the layout's suspension-deflection row), so
        that the quarter, pitch and roll cars are exactly linear (the full
        car's mass matrix still depends on its roll angle). Same element
        names, sensors and actuator meaning; the ``*_travel`` sensors then
        read the deflection from equilibrium (m) instead of the tendon length.
    suspension : Suspension, tuple of Suspension, or None
        Nonlinear suspension elements (:mod:`halfcar_mj.suspension`): damper and
        spring curves, bump and rebound stops; one for every corner, or one per
        corner in the vehicle's corner order. None (default): the linear
        suspension. The engine applies them exactly (between ``mj_step1`` and
        ``mj_step2``); controllers are still designed on the linear model, and
        the linear engine refuses them.
    tire : str
        Tire model: ``"point"`` (default) is a linear spring (and damper) from
        the wheel centre to a road point placed under it; ``"contact"`` is a
        wheel-shaped tread in MuJoCo contact with the road heightfield, under
        the same spring (:mod:`halfcar_mj.tire`; it lifts off by itself, so
        ``unilateral_tires`` must stay False). Tire loads then come from
        MuJoCo's contact data; the linear engine refuses it.
    """

    u_max: float | tuple[float, ...] = 3000.0
    actuator_lag: float = 0.0
    unilateral_tires: bool = False
    timestep: float = 0.001
    integrator: str = "Euler"
    geometry: str = "spatial"
    suspension: Any = None
    tire: str = "point"

    def __post_init__(self) -> None:
        u = _checks.vector("u_max", self.u_max, None, "N", low=0.0, strict=True, broadcast=True)
        if u.size == 0:
            raise ParameterError("u_max must be one number or one per actuator (N), got []")
        object.__setattr__(self, "u_max", tuple(float(v) for v in u))
        _checks.number("actuator_lag", self.actuator_lag, "s", low=0.0)
        object.__setattr__(self, "actuator_lag", float(self.actuator_lag))
        _checks.boolean("unilateral_tires", self.unilateral_tires)
        _checks.number("timestep", self.timestep, "s", low=0.0, strict=True)
        object.__setattr__(self, "timestep", float(self.timestep))
        _checks.choice("integrator", self.integrator, tuple(_INTEGRATORS))
        _checks.choice("geometry", self.geometry, GEOMETRIES)
        _checks.choice("tire", self.tire, TIRES)
        if self.tire == "contact" and self.unilateral_tires:
            raise ParameterError("unilateral_tires must be False with tire 'contact' (a "
                                 "contact tire lifts off by itself), got True")
        if self.suspension is not None:
            if not isinstance(self.suspension, Suspension):
                object.__setattr__(self, "suspension", tuple(self.suspension))
            per_corner(self.suspension, 1 if isinstance(self.suspension, Suspension)
                       else len(self.suspension))  # the entries' types
            if self.integrator == "RK4" and not self.linear_suspension:
                raise ParameterError("suspension elements need a one-stage integrator "
                                     "(Euler, implicitfast or implicit: mj_step1/mj_step2), "
                                     "got integrator 'RK4'")

    @property
    def linear_suspension(self) -> bool:
        """True when no nonlinear suspension element is set."""
        s = self.suspension
        items = [] if s is None else [s] if isinstance(s, Suspension) else list(s)
        return all(x.linear for x in items)

    def forces(self, n: int) -> tuple[float, ...]:
        """u_max for ``n`` actuators (one number, or equal numbers, serve any count).

        Parameters
        ----------
        n : int
            Number of actuators of the vehicle.
        """
        # __post_init__ stores a tuple; the field's type also admits the number given.
        u_max = self.u_max if isinstance(self.u_max, tuple) else (float(self.u_max),)
        if len(set(u_max)) == 1:
            return (u_max[0],) * n
        if len(u_max) != n:
            raise ParameterError(
                f"u_max must be one number or {n} (one per actuator), got {len(u_max)}: "
                f"{list(u_max)}"
            )
        return u_max


#: Suspension geometries of :class:`ModelOptions` (``geometry``).
GEOMETRIES: tuple[str, ...] = ("spatial", "joint")

_INTEGRATORS = {
    "Euler": mujoco.mjtIntegrator.mjINT_EULER,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "RK4": mujoco.mjtIntegrator.mjINT_RK4,
}


def physics_spec(params=None, road=None, options: ModelOptions | None = None) -> mujoco.MjSpec:
    """:func:`build_spec` without the display textures (sky, asphalt).

    The textures take most of a compile and no part of the dynamics reads them:
    every run that does not render compiles this.

    Parameters
    ----------
    params, road, options : see :func:`build_spec`
    """
    spec = build_spec(params, road, options)
    for material in spec.materials:
        material.textures = [""] * len(material.textures)
    for texture in list(spec.textures):
        spec.delete(texture)
    return spec


def _body_inertia(lay: Layout) -> list[float]:
    """Diagonal inertia of the chassis (x, y, z), kg m^2; unused axes get valid values."""
    inertia = dict(zip(lay.body_dofs[1:], lay.body_inertia))
    if "pitch" in inertia and "roll" in inertia:
        return [inertia["roll"], inertia["pitch"], inertia["roll"] + inertia["pitch"]]
    if "pitch" in inertia:
        return [0.25 * inertia["pitch"], inertia["pitch"], inertia["pitch"]]
    if "roll" in inertia:
        return [inertia["roll"]] * 3
    return [1.0, 1.0, 1.0]


def _bodies(spec: mujoco.MjSpec, lay: Layout) -> None:
    """Place each corner's suspension top, wheel (with its mass) and road point."""
    for c in lay.corners:
        spec.site(c.element("suspension_top")).pos = [c.x, c.y, 0.0]
        wheel = spec.body(c.element("wheel"))
        wheel.pos = [c.x, c.y, WHEEL_RADIUS]
        wheel.mass = c.unsprung_mass
        wheel.inertia = [1.0, 1.0, 1.0]
        wheel.explicitinertial = True
        spec.body(c.element("road")).pos = [c.x, c.y, 0.0]


def build_spec(params=None, road=None, options: ModelOptions | None = None) -> mujoco.MjSpec:
    """Return a vehicle's scene as an :class:`mujoco.MjSpec` with params, road and options applied.

    Parameters
    ----------
    params : vehicle parameters, optional
        Any class of :mod:`halfcar_mj.params` (the seed's pitch car when omitted).
    road : RoadProfile, optional
        Road profile (``z`` or ``z_left``/``z_right``, ``ds``, ``s0``); flat when omitted.
    options : ModelOptions, optional
    """
    lay = layout(params_or_default(params))
    o = ModelOptions() if options is None else options
    u_max = o.forces(lay.n_corners)
    stem = lay.model_file.removesuffix(".xml")
    spec = mujoco.MjSpec.from_file(str(model_dir() / f"{stem}_scene.xml"))
    spec.option.timestep = o.timestep
    spec.option.integrator = _INTEGRATORS[o.integrator]
    spec.option.gravity = [0.0, 0.0, -GRAVITY]

    chassis = spec.body("chassis")
    chassis.mass = lay.sprung_mass
    chassis.inertia = _body_inertia(lay)
    chassis.explicitinertial = True
    travel = CG_HEIGHT - WHEEL_RADIUS
    _bodies(spec, lay)
    if o.tire == "contact":
        add_treads(spec, lay, o.timestep, WHEEL_RADIUS)
    for c in lay.corners:
        tire_load = c.static_suspension_load + c.unsprung_mass * GRAVITY
        springs = ((c.element("suspension"), c.spring_stiffness, c.damping,
                    c.static_suspension_load, travel, False),
                   (c.element("tire"), c.tire_stiffness, c.tire_damping, tire_load,
                    WHEEL_RADIUS, o.unilateral_tires))
        for name, k, damping, load, length, liftoff in springs:
            tendon = spec.tendon(name)
            tendon.stiffness = [k, 0.0, 0.0]
            tendon.damping = [damping, 0.0, 0.0]
            # Unloaded length: the spring carries the static load at the equilibrium length.
            free = length + load / k
            tendon.springlength = [free, _LIFTOFF_LENGTH if liftoff else free]
    if o.geometry == "joint":
        _joint_suspensions(spec, lay)
    _antiroll_bars(spec, lay)

    for name, umax in zip(lay.actuator_names, u_max):
        act = spec.actuator(name)
        act.ctrlrange = [-umax, umax]
        act.ctrllimited = True
        if o.actuator_lag > 0:
            act.dyntype = mujoco.mjtDyn.mjDYN_FILTEREXACT
            act.dynprm = [o.actuator_lag] + [0.0] * 9
            act.actlimited = False

    key = spec.key("equilibrium")
    key.mpos = [0.0, 0.0, 0.0] + [v for c in lay.corners for v in (c.x, c.y, 0.0)]
    set_heightfield(spec, lay, road)
    if o.tire == "contact":
        _check_tread_rows(lay, road)
    return spec


def _check_tread_rows(lay: Layout, road) -> None:
    """Refuse treads that would reach the rows where a two-track road blends its tracks."""
    h = heightfield(lay, road)
    if h.nrow != TWO_TRACK_ROWS:
        return
    inner = h.size[1] / (h.nrow - 1)
    narrow = float(np.abs(lay.corner_y).min())
    if narrow - TREAD_HALF_WIDTH <= inner:
        raise ParameterError(
            f"track width {2 * narrow:g} m is too narrow for contact tires on a two-track "
            f"road: each tread ({TREAD_HALF_WIDTH:g} m half width) must sit beyond "
            f"|y| = {inner:g} m")


def _joint_suspensions(spec: mujoco.MjSpec, lay: Layout) -> None:
    """Rewrite each suspension as a ``fixed`` tendon of length d_i = S_i q (joint geometry).

    The coefficients are row i of the layout's deflection map S = [G, -I]
    (``body_z`` 1, ``body_pitch`` -x_i, ``body_roll`` +y_i, the wheel -1), so
    the length is the deflection from equilibrium and its moment arms are
    S_i: the spring, the damper and the actuator (force along the tendon,
    + lengthens it: body up, wheel down) enter M q'' exactly as S' (..) in
    :func:`halfcar_mj.analytic.joint_model`. The rest length is load / k, so
    the spring carries the static load at d = 0 (equilibrium unchanged). The
    tendon keeps its name, stiffness and damping, and so its actuator and
    ``tendonpos`` sensor (which then reads d, m). A fixed tendon has no path
    in space, so MuJoCo draws no line for it (the sites stay in place).
    """
    S = lay.S
    for i, c in enumerate(lay.corners):
        name = c.element("suspension")
        old = spec.tendon(name)
        stiffness, damping = list(old.stiffness), list(old.damping)
        free = c.static_suspension_load / c.spring_stiffness
        spec.delete(old)
        tendon = spec.add_tendon(name=name)
        for j, joint in enumerate(lay.joints):
            if S[i, j] != 0.0:
                tendon.wrap_joint(joint, float(S[i, j]))
        tendon.stiffness = stiffness
        tendon.damping = damping
        tendon.springlength = [free, free]
        tendon.group = 3


def _antiroll_bars(spec: mujoco.MjSpec, lay: Layout) -> None:
    """Rewrite each ``*antiroll`` fixed tendon: coefficients (track, -1, +1), rate.

    The tendon's length is d_left - d_right = track * roll - z_ul + z_ur (the
    pitch terms of one axle cancel), so a spring on it with the bar's rate is
    exactly the linear anti-roll bar; its rest length is 0 at equilibrium.
    """
    wheels = [c.element("wheel_z") for c in lay.corners]
    rates = {(left, right): rate for left, right, rate in lay.antiroll}
    for name in [t.name for t in spec.tendons if t.name.endswith("antiroll")]:
        spec.delete(spec.tendon(name))
        left = wheels.index(name.replace("antiroll", "left_wheel_z"))
        right = wheels.index(name.replace("antiroll", "right_wheel_z"))
        tendon = spec.add_tendon(name=name)
        tendon.wrap_joint("body_roll", lay.corners[left].y - lay.corners[right].y)
        tendon.wrap_joint(wheels[left], -1.0)
        tendon.wrap_joint(wheels[right], 1.0)
        tendon.stiffness = [rates.get((left, right), 0.0), 0.0, 0.0]
        tendon.springlength = [0.0, 0.0]
        tendon.group = 3


def build_model(
    params=None, road=None, options: ModelOptions | None = None, **kw
) -> mujoco.MjModel:
    """Compile a vehicle's scene for its parameters and a road.

    Parameters
    ----------
    params : vehicle parameters, optional
        Any class of :mod:`halfcar_mj.params`; the seed's pitch car when omitted.
    road : RoadProfile, optional
        Road profile; flat when omitted.
    options : ModelOptions, optional
        Model options; keyword arguments of :class:`ModelOptions` may be given
        directly instead (``build_model(p, u_max=2000.0)``).

    Returns
    -------
    mujoco.MjModel
    """
    if kw:
        if options is not None:
            raise ParameterError("give either options=ModelOptions(...) or keywords, not both")
        valid = sorted(ModelOptions.__dataclass_fields__)
        unknown = sorted(set(kw) - set(valid))
        if unknown:
            raise ParameterError(f"unknown model option {unknown[0]!r}; expected one of {valid}")
        options = ModelOptions(**kw)
    return build_spec(params, road, options).compile()


class Vehicle:
    """Named read-outs and writes on a compiled vehicle (the dm_control "Physics").

    Parameters
    ----------
    model : mujoco.MjModel
        A model from :func:`build_model`.
    params : vehicle parameters
        The parameters it was built from (for the state maps).
    suspension : Suspension or sequence of Suspension, optional
        Nonlinear suspension elements (:mod:`halfcar_mj.suspension`; the model's
        ``ModelOptions.suspension``), applied by the engine's loop.

    Attributes
    ----------
    layout : Layout
        Corners, names and maps of the vehicle.
    qpos_adr, dof_adr : numpy.ndarray of int
        Addresses of the joints of :attr:`Layout.joints` (body dofs, then wheels).
    P, V, R : numpy.ndarray
        State maps: x[:nq] = P q - R z_r, x[nq:] = V q'.
    axle_x, corner_y : numpy.ndarray
        Corner positions from the CG (m).
    """

    def __init__(self, model: mujoco.MjModel, params, suspension=None) -> None:
        lay = layout(params)
        self.model = model
        self.params = params
        self.layout = lay
        self.data = mujoco.MjData(model)
        self.qpos_adr = np.array([model.joint(j).qposadr[0] for j in lay.joints])
        self.dof_adr = np.array([model.joint(j).dofadr[0] for j in lay.joints])
        self.wheel_dof = self.dof_adr[lay.n_body:]
        self.actuator_id = np.array([model.actuator(a).id for a in lay.actuator_names])
        if not np.array_equal(self.actuator_id, np.arange(model.nu)):
            raise ParameterError(  # the loop writes d.ctrl in corner order
                f"the actuators must be declared in corner order {lay.actuator_names}, found "
                f"ids {self.actuator_id.tolist()}")
        self.carrier_mocap = int(model.body_mocapid[model.body("carrier").id])
        self.road_mocap = np.array(
            [model.body_mocapid[model.body(c.element("road")).id] for c in lay.corners])
        self.tire_tendon = np.array([model.tendon(c.element("tire")).id for c in lay.corners])
        self.susp_tendon = np.array(
            [model.tendon(c.element("suspension")).id for c in lay.corners])
        #: True when the model has contact tires (:mod:`halfcar_mj.tire`).
        self.contact_tire = model.sensor_type.tolist().count(
            int(mujoco.mjtSensor.mjSENS_CONTACT)) > 0
        treads = [c.element("tread_z") for c in lay.corners] if self.contact_tire else []
        dt = float(model.opt.timestep)
        #: Static sinking of each tread into the road, m (``ContactTire.penetration``).
        self.tread_sink = np.array([contact_parameters(
            c.tire_stiffness, c.tire_damping, c.unsprung_mass, dt).penetration(
            c.static_suspension_load + c.unsprung_mass * GRAVITY) for c in lay.corners
            if self.contact_tire])
        self.tread_adr = np.array([model.joint(j).qposadr[0] for j in treads], dtype=int)
        self.tread_dof = np.array([model.joint(j).dofadr[0] for j in treads], dtype=int)
        self.tire_damping = np.array([c.tire_damping for c in lay.corners], dtype=float)
        #: Nonlinear suspension elements per corner (None: the linear suspension).
        self.elements = per_corner(suspension, lay.n_corners)
        ids = self.susp_tendon
        self.susp_k = model.tendon_stiffness[ids].copy()
        self.susp_c = model.tendon_damping[ids].copy()
        loads = np.array([c.static_suspension_load for c in lay.corners], dtype=float)
        #: Suspension tendon lengths at static equilibrium, m (the spring carries the load).
        self.susp_eq = model.tendon_lengthspring[ids, 0] - loads / self.susp_k
        # Each suspension tendon's Jacobian row in data.ten_J and its columns (the
        # sparsity is the model's: fixed for the run).
        self._susp_jac = [(slice(a, a + n), model.ten_J_colind[a:a + n].copy())
                          for a, n in zip(model.ten_J_rowadr[ids], model.ten_J_rownnz[ids])]
        self.P, self.V = lay.state_maps()
        self.R = lay.road_map()
        self.P_inv = np.linalg.inv(self.P)
        self.V_inv = np.linalg.inv(self.V)
        self.road = RoadSampler(model)
        self.axle_x = lay.corner_x
        self.corner_y = lay.corner_y
        self.tracks = lay.corner_tracks
        self.reset()

    def add_element_forces(self, qfrc: np.ndarray) -> np.ndarray:
        """Add the nonlinear suspension elements' generalized forces to ``qfrc`` (N, N m).

        Reads the suspension tendons' length, velocity and Jacobian of the current
        state, so call it after ``mj_step1`` (or ``mj_forward``). The force of each
        element minus the linear spring and damper MuJoCo's tendon applies
        (:func:`halfcar_mj.suspension.element_force`) enters as a tendon force
        through the tendon's Jacobian.

        Parameters
        ----------
        qfrc : numpy.ndarray, shape (nv,)
            Added to in place (``data.qfrc_applied``).

        Returns
        -------
        numpy.ndarray, shape (n_c,)
            The added force per corner, N (resisting extension).
        """
        d, ids = self.data, self.susp_tendon
        forces = np.zeros(len(ids))
        if self.elements is None:
            return forces
        delta = d.ten_length[ids] - self.susp_eq
        v = d.ten_velocity[ids]
        for c, s in enumerate(self.elements):
            if s.linear:
                continue
            f = float(element_force(s, delta[c], v[c], self.susp_k[c], self.susp_c[c]))
            rows, cols = self._susp_jac[c]
            qfrc[cols] -= d.ten_J[rows] * f
            forces[c] = f
        return forces

    def element_arrays(self) -> ElementArrays:
        """The elements packed for the compiled loop (:mod:`halfcar_mj.engine.compiled`).

        What :meth:`add_element_forces` reads, as flat arrays built once per car:
        the corners with elements, their curves and stops
        (:func:`halfcar_mj.suspension.tables`), their tendons' equilibrium length
        and linear k and c, their rows of the sparse tendon Jacobian, and views of
        this car's data. No corner (the linear suspension) when there are none.
        """
        if self.elements is None:
            return no_elements()
        active = [c for c, s in enumerate(self.elements) if not s.linear]
        ids = self.susp_tendon[active]
        m, d = self.model, self.data
        stops, n_knots, knots = tables([self.elements[c] for c in active])
        jac = np.stack([m.ten_J_rowadr[ids], m.ten_J_rownnz[ids]], axis=1).astype(np.int64)
        return ElementArrays(ids.astype(np.int64), self.susp_eq[active].copy(),
                             self.susp_k[active].copy(), self.susp_c[active].copy(), stops,
                             n_knots, knots, jac, m.ten_J_colind.astype(np.int64),
                             d.ten_length, d.ten_velocity, d.ten_J, d.qfrc_applied)

    # --------------------------------------------------------------- writes
    def reset(self, s_cg: float | None = None) -> None:
        """Static equilibrium on the road (keyframe ``equilibrium``), CG at distance s_cg (m).

        s_cg defaults to 0 for point tires and to the middle of the heightfield for
        contact tires (a tread off the heightfield has no road under it). Contact
        tires also put the joints at the equilibrium on the road there (the point
        tires' joints stay at the keyframe: their linear springs do not care).
        """
        if s_cg is None:
            s_cg = float(np.mean(self.road.s[[0, -1]])) if self.contact_tire else 0.0
        mujoco.mj_resetDataKeyframe(self.model, self.data, self.model.key("equilibrium").id)
        z, _ = self.road.under(s_cg + self.axle_x, self.tracks)
        self.place(s_cg, z, np.zeros(self.layout.n_corners))
        if self.contact_tire:  # on the road: a tread under a wheel held above it would not touch
            self.set_state(equilibrium_map(self.params) @ z, z)
            self.seat_treads(s_cg, np.zeros(self.layout.n_corners))
        mujoco.mj_forward(self.model, self.data)

    def seat_treads(self, s_cg: float, road_zdot: np.ndarray) -> None:
        """Put each contact tire's tread on the road's envelope under its wheel (no-op otherwise).

        A wheel held higher than its tire's unloaded radius above that envelope
        gets its tread hanging at that radius under it, in the air (the joints
        must be set first).

        Parameters
        ----------
        s_cg : float
            Distance of the CG along the road, m.
        road_zdot : numpy.ndarray
            Road velocity under each wheel, m/s (the treads' vertical velocity).
        """
        if not self.contact_tire:
            return
        free = self.model.tendon_lengthspring[self.tire_tendon, 0]
        wheel = WHEEL_RADIUS + self.data.qpos[self.qpos_adr[self.layout.n_body:]]
        for j, (x, track) in enumerate(zip(self.axle_x, self.tracks)):
            s = s_cg + float(x)
            ground = envelope(self.road.s, self.road.tracks[track], s, WHEEL_RADIUS)
            self.data.qpos[self.tread_adr[j]] = (
                max(ground - self.tread_sink[j], float(wheel[j] - free[j]))
                - float(self.road.height(s, track)))
        self.data.qvel[self.tread_dof] = 0.0

    def place(self, s_cg: float, road_z: np.ndarray, road_zdot: np.ndarray) -> None:
        """Move the carrier to s_cg (m) and the road points to heights road_z (m).

        road_zdot (m/s) enters through the tire damping: mocap bodies carry no
        velocity, so the c_t * dz_r/dt force is applied as ``qfrc_applied`` on
        the wheel joints.
        """
        d = self.data
        d.mocap_pos[self.carrier_mocap, 0] = s_cg
        d.mocap_pos[self.road_mocap, 0] = s_cg + self.axle_x
        d.mocap_pos[self.road_mocap, 2] = road_z
        d.qfrc_applied[self.wheel_dof] = self.tire_damping * road_zdot
        if self.contact_tire:  # the tendon's other end, on the tread (see plan's road arrays)
            d.qfrc_applied[self.tread_dof] = -self.tire_damping * road_zdot

    def set_state(self, x: np.ndarray, road_z: np.ndarray) -> None:
        """Set joint positions and velocities from a state x and the road heights."""
        nq = self.layout.nq
        xp = np.asarray(x[:nq], dtype=float) + self.R @ np.asarray(road_z, dtype=float)
        self.data.qpos[self.qpos_adr] = self.P_inv @ xp
        self.data.qvel[self.dof_adr] = self.V_inv @ np.asarray(x[nq:], dtype=float)

    def start(self, s_cg: float, road_z: np.ndarray, road_zdot: np.ndarray,
              x0: np.ndarray | None = None) -> None:
        """Put the car at rest in its static equilibrium on the road, plus an error x0.

        Parameters
        ----------
        s_cg : float
            Distance of the CG along the road, m.
        road_z, road_zdot : numpy.ndarray
            Road height (m) and velocity (m/s) under each wheel.
        x0 : numpy.ndarray, optional
            Error from that equilibrium (the vehicle's state; zero when omitted). The
            full car's state is absolute, so its equilibrium pose on the road is
            added (:func:`halfcar_mj.analytic.equilibrium_map`; zero for the others).
        """

        x = np.zeros(self.layout.n_states) if x0 is None else np.asarray(x0, dtype=float)
        self.reset(s_cg)
        self.place(s_cg, road_z, road_zdot)
        self.set_state(x + equilibrium_map(self.params) @ np.asarray(road_z, dtype=float),
                       road_z)
        self.seat_treads(s_cg, np.asarray(road_zdot, dtype=float))
        mujoco.mj_forward(self.model, self.data)

    # ---------------------------------------------------------------- reads
    def road_heights(self) -> np.ndarray:
        """Heights of the road points (m), one per corner."""
        return self.data.mocap_pos[self.road_mocap, 2].copy()

    def state(self) -> np.ndarray:
        """The state x from the joints and the road points."""
        nq = self.layout.nq
        x = np.empty(2 * nq)
        x[:nq] = self.P @ self.data.qpos[self.qpos_adr] - self.R @ self.road_heights()
        x[nq:] = self.V @ self.data.qvel[self.dof_adr]
        return x


#: The pitch car's physics class under its first name.
HalfCar = Vehicle
