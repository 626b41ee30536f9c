r"""The vehicle family as one mechanism: a rigid body on n suspended corners.

:func:`layout` turns any parameter object of :mod:`halfcar_mj.params` into a
:class:`Layout`: the body's degrees of freedom, the corners (position, masses,
springs, dampers, tires), the anti-roll bars, the names of every MuJoCo
element, and the map between joint coordinates and the vehicle's state. The
analytic model (:mod:`halfcar_mj.analytic`), the MuJoCo builder
(:mod:`halfcar_mj.model`) and the loop all read the same Layout.

Conventions (ISO 8855)
----------------------
x forward, y left, z up. Displacements are measured from static equilibrium.
Pitch theta is positive nose down: a corner at x_i moves by -x_i theta. Roll
phi is positive left side up: a corner at y_i moves by +y_i phi. Wheel order
is front-left, front-right, rear-left, rear-right.

Mechanics
---------
With joint coordinates q = [q_b, z_u] (body dofs, then one slide per wheel),
the body corner heights are z_s = G q_b with G_i = [1, -x_i, y_i] (the columns
the vehicle has). Suspension deflection d = S q, S = [G, -I]; tire deflection
z_u - z_r. With a suspension stiffness matrix K_s = diag(k) + sum over bars of
k_bar (e_l - e_r)(e_l - e_r)' and damping C_s = diag(c):

.. math::
    M \ddot q = -S^T (K_s S q + C_s S \dot q - u)
                - W^T (K_t (W q - z_r) + C_t (W \dot q - \dot z_r)),

where W = [0, I] picks the wheels and M = diag(m_s, I_pitch, I_roll, m_u).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from halfcar_mj.params import (
    AnyParams,
    FullCarParams,
    QuarterCarParams,
    RollCarParams,
    VehicleParams,
    check_params,
)

#: Body degrees of freedom and their MuJoCo joints.
BODY_JOINTS: dict[str, str] = {"z": "body_z", "pitch": "body_pitch", "roll": "body_roll"}


@dataclass(frozen=True)
class Corner:
    """One suspended corner: where it is and what holds it.

    Attributes
    ----------
    name : str
        ``""`` (quarter car), ``"front"``, ``"left"``, ``"front_left"``, ...
    x, y : float
        Position from the CG, m (x forward, y left).
    unsprung_mass : float
        kg.
    spring_stiffness, damping : float
        Suspension, N/m and N s/m.
    tire_stiffness, tire_damping : float
        Tire, N/m and N s/m.
    static_suspension_load : float
        Spring force carrying the body at equilibrium, N.
    track : str
        Road track under the wheel: ``"left"`` or ``"right"``.
    """

    name: str
    x: float
    y: float
    unsprung_mass: float
    spring_stiffness: float
    damping: float
    tire_stiffness: float
    tire_damping: float
    static_suspension_load: float
    track: str

    def element(self, suffix: str) -> str:
        """MuJoCo name of one of this corner's elements: ``front_`` + ``wheel`` etc."""
        return f"{self.name}_{suffix}" if self.name else suffix

    @property
    def actuator(self) -> str:
        """Name of the corner's actuator (``u``, ``u_front``, ``u_front_left``)."""
        return f"u_{self.name}" if self.name else "u"


@dataclass(frozen=True)
class Layout:
    """Everything about a vehicle's structure that the model, analysis and loop share.

    Attributes
    ----------
    vehicle : str
        ``"quarter"``, ``"pitch"``, ``"roll"`` or ``"full"``.
    params : object
        The parameter object the layout was made from.
    body_dofs : tuple of str
        Subset of ``("z", "pitch", "roll")``.
    sprung_mass : float
        kg.
    body_inertia : tuple of float
        Inertia of each rotational body dof about the CG, kg m^2.
    corners : tuple of Corner
    antiroll : tuple of (int, int, float)
        Anti-roll bars: (left corner index, right corner index, N/m on d_l - d_r).
    relative_state : bool
        True: the state is the deflection basis [d, z_u - z_r, z_s', z_u']
        (quarter, pitch, roll cars: as many body dofs as corners). False: the
        state is [q, q'] (full car) and the road enters as [z_r, z_r'].
    model_file : str
        MJCF file of the vehicle in ``models/``.
    """

    vehicle: str
    params: AnyParams
    body_dofs: tuple[str, ...]
    sprung_mass: float
    body_inertia: tuple[float, ...]
    corners: tuple[Corner, ...]
    antiroll: tuple[tuple[int, int, float], ...]
    relative_state: bool
    model_file: str

    # ------------------------------------------------------------ sizes, names
    @property
    def n_corners(self) -> int:
        """Number of corners (= actuators = road points)."""
        return len(self.corners)

    @property
    def n_body(self) -> int:
        """Number of body degrees of freedom."""
        return len(self.body_dofs)

    @property
    def nq(self) -> int:
        """Number of joint coordinates (body dofs + one per wheel)."""
        return self.n_body + self.n_corners

    @property
    def n_states(self) -> int:
        """Length of the state vector (2 nq)."""
        return 2 * self.nq

    @property
    def corner_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.corners)

    @property
    def joints(self) -> tuple[str, ...]:
        """MuJoCo joints in q order: body dofs, then the wheel slides."""
        return tuple(BODY_JOINTS[b] for b in self.body_dofs) + tuple(
            c.element("wheel_z") for c in self.corners)

    @property
    def actuator_names(self) -> tuple[str, ...]:
        return tuple(c.actuator for c in self.corners)

    @property
    def corner_x(self) -> np.ndarray:
        return np.array([c.x for c in self.corners])

    @property
    def corner_y(self) -> np.ndarray:
        return np.array([c.y for c in self.corners])

    @property
    def corner_tracks(self) -> tuple[str, ...]:
        return tuple(c.track for c in self.corners)

    @property
    def static_tire_load(self) -> np.ndarray:
        """Static tire normal load per corner, N."""
        return np.asarray(self.params.static_tire_load, dtype=float)

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the state entries (with the corner in each)."""
        if self.relative_state:
            if self.vehicle == "pitch":
                return tuple(f"x{i + 1}" for i in range(8))
            blocks = ("travel", "tire_deflection", "corner_velocity", "wheel_velocity")
            return tuple(suffixed(b, c.name) for b in blocks for c in self.corners)
        q = [{"z": "z_c", "pitch": "pitch", "roll": "roll"}[b] for b in self.body_dofs]
        q += [suffixed("z_u", c.name) for c in self.corners]
        return tuple(q) + tuple(f"d{n}" for n in q)

    @property
    def has_pitch(self) -> bool:
        return "pitch" in self.body_dofs

    @property
    def has_roll(self) -> bool:
        return "roll" in self.body_dofs

    # ------------------------------------------------------------ mechanics
    @functools.cached_property
    def G(self) -> np.ndarray:
        """Body corner heights from the body dofs, z_s = G q_b (n_c x n_body)."""
        cols = {"z": np.ones(self.n_corners), "pitch": -self.corner_x, "roll": self.corner_y}
        return _read_only(np.column_stack([cols[b] for b in self.body_dofs]))

    @functools.cached_property
    def S(self) -> np.ndarray:
        """Suspension deflections from q, d = S q (n_c x nq)."""
        return _read_only(np.hstack([self.G, -np.eye(self.n_corners)]))

    @functools.cached_property
    def W(self) -> np.ndarray:
        """Wheel heights from q, z_u = W q (n_c x nq)."""
        return _read_only(np.hstack([np.zeros((self.n_corners, self.n_body)),
                                     np.eye(self.n_corners)]))

    def mass_matrix(self) -> np.ndarray:
        """Joint-space mass matrix M (nq x nq), kg and kg m^2."""
        return np.diag([self.sprung_mass, *self.body_inertia,
                        *(c.unsprung_mass for c in self.corners)])

    def suspension_stiffness(self) -> np.ndarray:
        """K_s (n_c x n_c): springs on the diagonal plus the anti-roll bars, N/m."""
        k = np.diag([c.spring_stiffness for c in self.corners])
        for left, right, rate in self.antiroll:
            e = np.zeros(self.n_corners)
            e[left], e[right] = 1.0, -1.0
            k += rate * np.outer(e, e)
        return k

    def stiffness_damping(self) -> tuple[np.ndarray, np.ndarray]:
        """Joint-space stiffness K and damping C (nq x nq) of the linear model."""
        S, W = self.S, self.W
        kt = np.diag([c.tire_stiffness for c in self.corners])
        ct = np.diag([c.tire_damping for c in self.corners])
        cs = np.diag([c.damping for c in self.corners])
        K = S.T @ self.suspension_stiffness() @ S + W.T @ kt @ W
        C = S.T @ cs @ S + W.T @ ct @ W
        return K, C

    def state_maps(self) -> tuple[np.ndarray, np.ndarray]:
        """P, V with x[:nq] = P q - R z_r and x[nq:] = V q' (see :meth:`road_map`)."""
        if not self.relative_state:
            return np.eye(self.nq), np.eye(self.nq)
        n, nb = self.n_corners, self.n_body
        P = np.zeros((self.nq, self.nq))
        P[:n] = self.S
        P[n:, nb:] = np.eye(n)
        V = np.zeros((self.nq, self.nq))
        V[:n, :nb] = self.G
        V[n:, nb:] = np.eye(n)
        return P, V

    def road_map(self) -> np.ndarray:
        """R (nq x n_c): the road heights subtracted from P q in the position states."""
        R = np.zeros((self.nq, self.n_corners))
        if self.relative_state:
            R[self.n_corners:] = np.eye(self.n_corners)
        return R


def _read_only(a: np.ndarray) -> np.ndarray:
    """``a``, made read-only (a cached map is shared by every caller)."""
    a.flags.writeable = False
    return a


def suffixed(base: str, corner: str) -> str:
    """``base_corner``, or ``base`` for the quarter car's unnamed corner.

    Parameters
    ----------
    base : str
        Element or quantity name.
    corner : str
        Corner name (may be empty).
    """
    return f"{base}_{corner}" if corner else base


def layout(params) -> Layout:
    """The :class:`Layout` of any vehicle parameter object.

    Parameters
    ----------
    params : QuarterCarParams, VehicleParams, RollCarParams or FullCarParams

    Raises
    ------
    ParameterError
        If ``params`` is not a vehicle parameter object.
    """
    return _layout(check_params(params))


@functools.lru_cache(maxsize=256)
def _layout(p) -> Layout:
    """The Layout of checked parameters (cached: parameters are frozen, layouts too)."""
    if isinstance(p, QuarterCarParams):
        c = Corner("", 0.0, 0.0, p.unsprung_mass, p.spring_stiffness, p.damping,
                   p.tire_stiffness, p.tire_damping, p.static_suspension_load[0], "left")
        return Layout("quarter", p, ("z",), p.sprung_mass, (), (c,), (), True, "quarter_car.xml")
    if isinstance(p, VehicleParams):
        loads = p.static_suspension_load
        corners = tuple(
            Corner(side, x, 0.0, getattr(p, f"{side}_unsprung_mass"),
                   getattr(p, f"{side}_spring_stiffness"), getattr(p, f"{side}_damping"),
                   getattr(p, f"{side}_tire_stiffness"), getattr(p, f"{side}_tire_damping"),
                   load, "left")
            for side, x, load in (("front", p.cg_to_front, loads[0]),
                                  ("rear", -p.cg_to_rear, loads[1])))
        return Layout("pitch", p, ("z", "pitch"), p.sprung_mass, (p.pitch_inertia,), corners, (),
                      True, "halfcar.xml")
    if isinstance(p, RollCarParams):
        half = p.track_width / 2.0
        loads = p.static_suspension_load
        corners = tuple(
            Corner(side, 0.0, y, p.unsprung_mass, p.spring_stiffness, p.damping,
                   p.tire_stiffness, p.tire_damping, load, side)
            for side, y, load in (("left", half, loads[0]), ("right", -half, loads[1])))
        bars: tuple[tuple[int, int, float], ...] = (
            ((0, 1, p.antiroll_stiffness),) if p.antiroll_stiffness > 0 else ())
        return Layout("roll", p, ("z", "roll"), p.sprung_mass, (p.roll_inertia,), corners, bars,
                      True, "roll_car.xml")
    if isinstance(p, FullCarParams):
        loads4 = p.static_suspension_load
        corner_list: list[Corner] = []
        for i, (axle, side) in enumerate((("front", "left"), ("front", "right"),
                                          ("rear", "left"), ("rear", "right"))):
            x = p.cg_to_front if axle == "front" else -p.cg_to_rear
            half = getattr(p, f"{axle}_track") / 2.0
            corner_list.append(Corner(
                f"{axle}_{side}", x, half if side == "left" else -half,
                getattr(p, f"{axle}_unsprung_mass"), getattr(p, f"{axle}_spring_stiffness"),
                getattr(p, f"{axle}_damping"), getattr(p, f"{axle}_tire_stiffness"),
                getattr(p, f"{axle}_tire_damping"), loads4[i], side))
        full_bars = tuple((left, right, rate) for left, right, rate in (
            (0, 1, p.front_antiroll_stiffness), (2, 3, p.rear_antiroll_stiffness)) if rate > 0)
        return Layout("full", p, ("z", "pitch", "roll"), p.sprung_mass,
                      (p.pitch_inertia, p.roll_inertia), tuple(corner_list), full_bars, False,
                      "full_car.xml")
    raise AssertionError("unreachable")  # pragma: no cover (check_params refused it)
