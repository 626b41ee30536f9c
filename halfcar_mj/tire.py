"""The contact tire: a wheel-shaped tread in MuJoCo contact with the road heightfield.

``ModelOptions(tire="contact")`` replaces the point-follower tire (a spring
from the wheel centre to a road point placed under it) by a *tread*: a body of
small mass m_c on its own vertical slide under the carrier, whose geom is a
cylinder of the wheel's radius that collides with the ``road`` heightfield.
The tire spring k_t and damper c_t stay exact in the ``<corner>_tire`` tendon,
which now runs from the wheel centre to the tread's lowest point; the contact
is a hard, frictionless (``condim=1``) constraint that keeps the tread on the
road's envelope and lets it leave the road (lift-off) when the spring no longer
pushes. The road points stay where they are and define z_r of the state, but
exert no force.

Why not a soft contact derived from k_t on the wheel itself
-----------------------------------------------------------
MuJoCo's soft constraint for one contact row on a body of inverse mass A = 1/m
(the wheel's slide is a child of the carrier, so its dof is decoupled in M and
J M^-1 J' = n_z^2 / m) gives, with impedance d, solref direct (-K, -B) and
MuJoCo's scaling k = K / dmax^2, b = B / dmax, R = (1 - d) / d * A::

    f = d m (a_ref - a0),   a_ref = -b v - k d r
      = m (-K r - B v) - d m a0

so a constant small d is a spring m K and damper m B plus a reduction of every
other force on the wheel by (1 - d). But MuJoCo collides a convex geom with a
heightfield prism by prism, one contact per prism it penetrates, and the rows
add: n rows of one wheel give n d m (a_ref - a0) / (1 + (n - 1) d). Measured
(cylinder of radius 0.3 m, one row cell, static load 3532 N, per-contact
parameters derived for k_t = 190 kN/m): 7-8 contacts and a deflection of
0.095 x m g / k_t at ds = 0.02 m, 4-5 contacts and 0.15-0.16 x at ds = 0.05
m. The force is a sum of per-prism depths, so it depends on the grid and is
not linear in the deflection. The count drops out only for n d >> 1, the hard
regime, where the contact sets the wheel's acceleration and is no spring at
all. Hence the hard contact on a light tread, and the spring in a tendon.

Derivation of the contact's parameters (:func:`contact_parameters`)
-------------------------------------------------------------------
- Impedance d = dmin = dmax = 0.999: the contact is hard, so any number of
  prism contacts gives the same total force. From d a_ref + (1 - d) a0 = 0
  the static penetration is (1 - d) W tau^2 / m_c (W the tire load, tau
  below): about 2e-5 m (0.1 % of the tire's deflection) at dt = 1 ms, deep
  enough that the finite differences of the stability check (1e-6) keep the
  contact, and shallow enough to leave the deflection m g / k_t.
- solref = (tau, 1): time constant tau = 2 dt (the smallest MuJoCo accepts,
  ``refsafe``) and damping ratio 1. The tread follows the road's envelope
  through a critically damped second-order filter, omega_n = 1 / tau
  (500 rad/s = 80 Hz at dt = 1 ms): |H| = 1 / (1 + (omega tau)^2), 0.985 at the
  10 Hz wheel hop.
- Tread mass m_c = max(0.01 m_u, 4 k_t dt^2, 2 c_t dt), taken out of the
  wheel's mass (the unsprung mass stays m_u and the static tire load is the
  point tire's). The bounds keep the tread's free oscillation on the tire
  spring stable and accurate under the explicit step (omega dt <= 0.5 for k_t,
  c_t dt / m_c <= 0.5 for c_t; MuJoCo's Euler treats only joint damping
  implicitly). Larger than 0.1 m_u is refused (a smaller timestep is needed).
- k_t and c_t: the tendon's stiffness and damping, exactly as the point tire's.

Road velocity: the carrier moves the car kinematically (mocap), so the
contact's velocity term sees the tread's vertical velocity only, not the
road's V dz/ds under it. It makes the tread lag the envelope by the filter
above (a steady climb of slope g at speed V sinks the tread by 2 tau V g;
5 mm on a 6 % ramp at 20 m/s) but it does not touch the tire damping: c_t acts
in the tendon on (wheel - tread) velocity, and the tread moves with the road.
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
#: Smallest tread mass as a fraction of the unsprung mass.
TREAD_MASS_FRACTION = 0.01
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
    m_c = max(TREAD_MASS_FRACTION * unsprung_mass, 4.0 * tire_stiffness * dt ** 2,
              2.0 * tire_damping * dt)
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
    carrier = spec.body("carrier")
    for c in lay.corners:
        p = contact_parameters(c.tire_stiffness, c.tire_damping, c.unsprung_mass, timestep)
        spec.body(c.element("wheel")).mass = c.unsprung_mass - p.tread_mass
        tread = carrier.add_body(name=c.element("tread"), pos=[c.x, c.y, radius])
        tread.mass = p.tread_mass
        tread.inertia = [1.0, 1.0, 1.0]
        tread.explicitinertial = True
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
        The road's upward force on each tread, N: the net contact force's
        vertical component, 0 where there is no contact (never negative: a
        contact only pushes).
    off : numpy.ndarray of bool, shape (N, n_c)
        True where a tread has no contact with the road.
    """
    load = np.empty((len(sensors), len(names)))
    off = np.empty((len(sensors), len(names)), dtype=bool)
    for j, name in enumerate(names):
        sid = model.sensor(name).id
        adr = int(model.sensor_adr[sid])
        found = sensors[:, adr]
        # netforce is the force geom1 (the tread) exerts on geom2 (the road), world frame.
        load[:, j] = np.where(found > 0, -sensors[:, adr + 3], 0.0)
        off[:, j] = found == 0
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
