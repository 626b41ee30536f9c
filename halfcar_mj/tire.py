"""The contact tire: a wheel-shaped tread in MuJoCo contact with the road heightfield.

``ModelOptions(tire="contact")`` replaces the point-follower tire (a spring
from the wheel centre to a road point placed under it) by a *tread*: a light
body (mass m_c, gravity-compensated) on a vertical slide under each road
point, whose geom is a cylinder of the wheel's radius that collides with the
``road`` heightfield, frictionless (``condim=1``). The tire spring k_t and
damper c_t stay exact in the ``<corner>_tire`` tendon, which now runs from
the wheel centre to the tread's lowest point. The contact is hard: it keeps
the tread on the road's envelope (the circle's, so a cleat is met before the
wheel centre is over it) and lets it leave the road when the spring no
longer pushes (lift-off). The road points still define z_r of the state; they
carry the tread but exert no force of their own. The guide
(``docs/guide/tire.md``) has the measurements.

Why not a soft contact derived from k_t on the wheel itself
-----------------------------------------------------------
For one contact row on a body of inverse mass A = 1/m (each wheel's slide is
a child of the carrier, so its dof is decoupled in M: J M^-1 J' = n_z^2 / m),
MuJoCo solves a1 + d (b v + k r) = (1 - d) a0 with R = (1 - d) / d * A and,
for solref direct (-K, -B), k = K / dmax^2, b = B / dmax. So::

    f = d m (a_ref - a0),   a_ref = -b v - k d r
      = m (-K r - B v) - d m a0

With a constant small d this is a spring m K and a damper m B, and it also
takes (1 - d) off every other force on the wheel. But MuJoCo collides a
convex geom with a heightfield one prism at a time, one contact per prism
it penetrates, and the rows add: n rows of one wheel give
n d m (a_ref - a0) / (1 + (n - 1) d). Measured with a cylinder of radius
0.3 m in one row cell, a static load of 3532 N and per-contact parameters
derived for k_t = 190 kN/m: 7-8 contacts and a deflection of 0.095 x m g / k_t
at ds = 0.02 m; 4-5 contacts and 0.15-0.16 x at ds = 0.05 m. The force is a
sum of per-prism depths, so it depends on the grid and is not linear in the
deflection. The count drops out only when n d >> 1, the hard regime. There
the contact sets the wheel's acceleration and is not a spring at all. Hence
the hard contact on a light tread, with the spring in a tendon.

Derivation of the contact's parameters (:func:`contact_parameters`)
-------------------------------------------------------------------
- k_t and c_t are the tendon's stiffness and damping, exactly as for the
  point tire. The static deflection is m g / k_t plus the contact's
  penetration.
- Impedance d = dmin = dmax = 0.999 (hard), so any number of prism contacts
  carries the same total force. From d a_ref + (1 - d) a0 = 0 with one row
  the static penetration is (1 - d) W tau^2 / m_c (W the tire load). That is
  1.9e-5 m for the quarter car at dt = 1 ms (0.1 % of its 18.6 mm
  deflection), and less with several rows. It is deep enough that the
  stability check's finite differences (1e-6) keep the contact.
- solref = (tau, 1): time constant tau = 2 dt (the smallest MuJoCo accepts,
  ``refsafe``) and damping ratio 1.
- Tread mass m_c = max(4 k_t dt^2, 2 c_t dt): the smallest for which the
  tread's free oscillation on the tire spring stays accurate under the
  explicit step (omega dt <= 0.5 for k_t, c_t dt / m_c <= 0.5 for c_t; Euler
  treats only joint damping implicitly). More than 0.1 m_u is refused: use a
  smaller timestep. The tread is gravity-compensated (``gravcomp=1``) and the
  wheel keeps m_u, so the static tire load is the point tire's. Its inertia
  enters the contact force of every step (see :func:`contact_loads`).

Road velocity: the carrier and the road points move kinematically (mocap),
so MuJoCo sees no velocity from the car's travel. The tread is a child of the
road point, so the contact's velocity term sees the tread's velocity relative
to the road under the wheel centre. That is the true normal velocity where
the circle touches the road under its centre, and it misses V dz/ds where the
circle touches a feature ahead or behind (the cleat's edges). The tire damper
c_t gets the road velocity as the point tire does: c_t dz_r/dt applied to the
wheel. In the air the tread is still carried by the road point. It then
follows the road and not the wheel; only its small mass m_c sees this.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import mujoco
import numpy as np

from halfcar_mj.errors import ParameterError

#: Tire models of :class:`halfcar_mj.model.ModelOptions` (``tire``).
TIRES: tuple[str, ...] = ("point", "contact")
#: Impedance of the tread's contact: a hard contact (MuJoCo's largest is 0.9999).
CONTACT_IMPEDANCE = 0.999
#: The contact's time constant in physics steps (MuJoCo's smallest, refsafe).
TIMECONST_STEPS = 2.0
#: Smallest tread mass, kg (the tire spring and damper set it above this).
MIN_TREAD_MASS = 0.01
#: Window of the tire load's moving average, s (:func:`contact_loads`).
LOAD_WINDOW = 0.005
#: Largest tread mass as a fraction of the unsprung mass (else a smaller dt is needed).
TREAD_MASS_LIMIT = 0.1
#: Half width of the tread cylinder (m), as the visual tire.
TREAD_HALF_WIDTH = 0.12


@dataclass(frozen=True)
class ContactTire:
    """The MuJoCo parameters of one corner's contact tire.

    Attributes
    ----------
    tread_mass : float
        m_c, kg: the tread's share of the unsprung mass.
    solref : tuple of float
        (time constant s, damping ratio 1): MuJoCo's standard solref.
    solimp : tuple of float
        (dmin, dmax, width m, midpoint, power): constant impedance d.
    """

    tread_mass: float
    solref: tuple[float, float]
    solimp: tuple[float, float, float, float, float]

    def penetration(self, load: float) -> float:
        """Static penetration of the tread into the road under a load, m (>= 0).

        From d a_ref + (1 - d) a0 = 0 with a_ref = -k d r, k = 1 / (d tau)^2
        (damping ratio 1) and a0 = -load / m_c: r = (1 - d) load tau^2 / m_c.

        Parameters
        ----------
        load : float
            Tire load, N.
        """
        d, tau = self.solimp[1], self.solref[0]
        return max(0.0, (1.0 - d) * float(load) * tau ** 2 / self.tread_mass)


def contact_parameters(tire_stiffness: float, tire_damping: float, unsprung_mass: float,
                       timestep: float) -> ContactTire:
    """Tread mass, solref and solimp of a contact tire (derivation: module docstring).

    Parameters
    ----------
    tire_stiffness : float
        k_t, N/m (the tendon's stiffness).
    tire_damping : float
        c_t, N s/m (the tendon's damping).
    unsprung_mass : float
        m_u, kg (wheel plus tread).
    timestep : float
        Physics time step dt, s.

    Returns
    -------
    ContactTire

    Raises
    ------
    ParameterError
        If the tread would need more than :data:`TREAD_MASS_LIMIT` of m_u.
    """
    dt = float(timestep)
    m_c = max(4.0 * tire_stiffness * dt ** 2, 2.0 * tire_damping * dt, MIN_TREAD_MASS)
    if m_c > TREAD_MASS_LIMIT * unsprung_mass:
        raise ParameterError(
            f"timestep {dt:g} s is too coarse for the contact tire (k_t {tire_stiffness:g} "
            f"N/m, c_t {tire_damping:g} N s/m): its tread would weigh {m_c:.3g} kg, expected "
            f"<= {TREAD_MASS_LIMIT:g} x m_u = {TREAD_MASS_LIMIT * unsprung_mass:.3g} kg")
    d = CONTACT_IMPEDANCE
    return ContactTire(m_c, (TIMECONST_STEPS * dt, 1.0), (d, d, 0.001, 0.5, 2.0))


def add_treads(spec: mujoco.MjSpec, lay, timestep: float, radius: float) -> None:
    """Give every corner of a vehicle's spec a contact tire (``tire="contact"``).

    Adds under the carrier, per corner, the body ``<corner>_tread`` (slide
    ``<corner>_tread_z``, cylinder ``<corner>_tread_geom``, site
    ``<corner>_tread_point`` at its lowest point), reroutes the tendon
    ``<corner>_tire`` from the wheel centre to that site, takes the tread's
    mass out of the wheel's, adds the contact sensor ``<corner>_tire_contact``
    (found, net force) and enables contacts between the treads and the road
    only. The caller sets the tendons' stiffness, damping and lengths.

    Parameters
    ----------
    spec : mujoco.MjSpec
        A vehicle scene whose wheel bodies already carry their masses.
    lay : halfcar_mj.vehicles.Layout
    timestep : float
        Physics time step, s.
    radius : float
        Wheel radius, m (the wheel centre's height at equilibrium).
    """
    spec.option.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    road = spec.geom("road")
    road.conaffinity, road.contype, road.condim = 1, 0, 1
    for c in lay.corners:
        p = contact_parameters(c.tire_stiffness, c.tire_damping, c.unsprung_mass, timestep)
        # A child of the road point: its slide measures the tread from the road under the
        # wheel centre, and the road's motion carries it (no road velocity in the contact).
        tread = spec.body(c.element("road")).add_body(name=c.element("tread"),
                                                      pos=[0.0, 0.0, radius])
        tread.mass = p.tread_mass
        tread.inertia = [1.0, 1.0, 1.0]
        tread.explicitinertial = True
        tread.gravcomp = 1.0  # its weight is no part of the tire load
        tread.add_joint(name=c.element("tread_z"), type=mujoco.mjtJoint.mjJNT_SLIDE,
                        axis=[0.0, 0.0, 1.0])
        tread.add_geom(name=c.element("tread_geom"), type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                       size=[radius, TREAD_HALF_WIDTH, 0.0], zaxis=[0.0, 1.0, 0.0],
                       contype=1, conaffinity=0, condim=1, priority=1, group=3,
                       solref=list(p.solref), solimp=list(p.solimp), density=0.0)
        tread.add_site(name=c.element("tread_point"), pos=[0.0, 0.0, -radius])
        old = spec.tendon(c.element("tire"))
        width, rgba = old.width, list(old.rgba)
        spec.delete(old)
        tendon = spec.add_tendon(name=c.element("tire"), width=width, rgba=rgba)
        tendon.wrap_site(c.element("wheel_center"))
        tendon.wrap_site(c.element("tread_point"))
        spec.add_sensor(name=c.element("tire_contact"), type=mujoco.mjtSensor.mjSENS_CONTACT,
                        objtype=mujoco.mjtObj.mjOBJ_GEOM, objname=c.element("tread_geom"),
                        reftype=mujoco.mjtObj.mjOBJ_GEOM, refname="road", intprm=[3, 3, 1])
    key = spec.key("equilibrium")
    key.qpos = list(key.qpos) + [0.0] * lay.n_corners
    key.qvel = list(key.qvel) + [0.0] * lay.n_corners


def contact_loads(model: mujoco.MjModel, names, sensors: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Tire loads and lift-off from the recorded contact sensors of a contact-tire model.

    The raw force is the vertical component of MuJoCo's net contact force on
    each tread (the ``<corner>_tire_contact`` sensor: contact count and net
    force), 0 in a step without contact. It carries the tread's inertia
    m_c q'' of every step, which the hard contact makes impulsive (a step
    without contact, then one with twice the load: quarter car, ISO C at 20 m/s,
    RMS 1729 N against the point tire's 1019 N). The load returned is its
    centred moving average over :data:`LOAD_WINDOW` (5 ms; 0.4 % attenuation
    at 10 Hz, first zero at 200 Hz), which conserves the impulse: 988 N on that
    road. A wheel is off the ground where no step of the window had a contact,
    and its load there is exactly 0. The contact only pushes, so the load is
    never negative (not clipped: the validation's lift-off check tests it).

    Parameters
    ----------
    model : mujoco.MjModel
    names : sequence of str
        The corners' ``<corner>_tire_contact`` sensor names.
    sensors : numpy.ndarray, shape (N, nsensordata)
        MuJoCo's sensor data, one row per step.

    Returns
    -------
    load : numpy.ndarray, shape (N, n_c)
        Tire load, N (>= 0).
    off : numpy.ndarray of bool, shape (N, n_c)
        True where a tread had no contact with the road over the window.
    """
    n = len(sensors)
    w = max(1, int(round(LOAD_WINDOW / float(model.opt.timestep))))
    kernel = np.ones(w)
    count = np.convolve(np.ones(n), kernel, "same")
    load = np.empty((n, len(names)))
    off = np.empty((n, len(names)), dtype=bool)
    for j, name in enumerate(names):
        sid = model.sensor(name).id
        adr = int(model.sensor_adr[sid])
        found = sensors[:, adr] > 0
        # netforce: the force geom1 (the tread) exerts on geom2 (the road), world frame.
        raw = np.where(found, -sensors[:, adr + 3], 0.0)
        load[:, j] = np.convolve(raw, kernel, "same") / count
        off[:, j] = np.convolve(found.astype(float), kernel, "same") == 0.0
    load[off] = 0.0
    return load, off


def envelope(s: np.ndarray, z: np.ndarray, at: float, radius: float) -> float:
    """Lowest point's height of a wheel circle resting on a road polyline, m.

    The highest of the road under the centre and, for each grid point within
    ``radius``, its height minus the circle's rise there (the exact envelope
    touches a vertex or a segment's interior; on slopes g the difference is at
    most radius * g^2 / 2).

    Parameters
    ----------
    s, z : numpy.ndarray
        The track's distances and heights, m.
    at : float
        Distance of the wheel centre, m.
    radius : float
        Wheel radius, m.
    """
    near = np.abs(s - at) < radius
    rise = radius - np.sqrt(radius ** 2 - (s[near] - at) ** 2)
    under = float(np.interp(at, s, z))
    return max(under, float(np.max(z[near] - rise))) if near.any() else under


def road_key(model: mujoco.MjModel) -> tuple:
    """A fingerprint of the road a contact-tire model collides with; () for point tires.

    mujoco.batch has no per-car heightfield, so contact-tire cars share a Batch
    only when their keys are equal (the same road).

    Parameters
    ----------
    model : mujoco.MjModel
    """
    if model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT:
        return ()
    hid, gid = model.hfield("road").id, model.geom("road").id
    adr = int(model.hfield_adr[hid])
    n = int(model.hfield_nrow[hid] * model.hfield_ncol[hid])
    h = hashlib.sha256(np.ascontiguousarray(model.hfield_data[adr:adr + n]).tobytes())
    h.update(np.asarray(model.hfield_size[hid], dtype=float).tobytes())
    h.update(np.asarray(model.geom_pos[gid], dtype=float).tobytes())
    return ("road", h.hexdigest())
