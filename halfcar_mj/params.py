"""Vehicle parameters: the one source of truth for every model and analytic matrix.

One frozen dataclass per vehicle, all in SI units and validated alike:

=================  ===========  =======================================================
class              vehicle      defaults
=================  ===========  =======================================================
QuarterCarParams   ``quarter``  MathWorks, "Robust Control of an Active Suspension"
VehicleParams      ``pitch``    the seed paper's Table 2 (Sheykhi Kish Khale &
                                Tourajzadeh, 2025): the pitch-plane half car
RollCarParams      ``roll``     the seed car seen in the roll plane (each side lumps
                                its front and rear corners; roll data assumed)
FullCarParams      ``full``     the seed car on four corners (each axle's seed values
                                split over its two wheels; roll data assumed)
=================  ===========  =======================================================

The roll and full cars reuse the seed's numbers so that the family is one car:
with the same road under both tracks the full car's bounce and pitch equal the
seed half car's (a test checks it). The seed gives no roll data; the roll
inertia (470 kg m^2, a radius of gyration of 0.6 m for 1300 kg) and the track
(1.5 m) are assumed typical passenger-car values, stated as such.

Every class calls the mass its suspensions carry ``sprung_mass`` (kg). The
pitch, roll and full cars called it ``body_mass`` before: that name is still
accepted, with a DeprecationWarning, by the constructors, :meth:`replace`,
:meth:`from_dict` (so a scenario's ``[vehicle]`` table and a parameter file)
and as a read-only property.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, TypeVar

from halfcar_mj import _checks, _names
from halfcar_mj.errors import ParameterError

#: Standard gravity used by the models and the static loads (m/s^2).
GRAVITY = 9.81


class _Params:
    """Shared behaviour of the vehicle parameter classes (validation, I/O, static loads)."""

    #: Vehicle name (``"quarter"``, ``"pitch"``, ``"roll"``, ``"full"``).
    vehicle: ClassVar[str]
    #: Unit of every field.
    UNITS: ClassVar[dict[str, str]]
    #: Fields that must be > 0 (the others must be >= 0).
    POSITIVE: ClassVar[tuple[str, ...]]
    #: Old field names still accepted (with a DeprecationWarning), to their new names.
    RENAMED: ClassVar[dict[str, str]] = {}
    #: Set by ``@dataclass`` on every subclass (declared so the type checker sees one).
    __dataclass_fields__: ClassVar[dict[str, dataclasses.Field[Any]]]
    #: Mass carried by the suspensions (kg): a field of every subclass.
    sprung_mass: float

    def __post_init__(self) -> None:
        for name in _field_names(type(self)):
            value = getattr(self, name)
            strict = name in self.POSITIVE
            v = _checks.real(name, value, self.UNITS[name], low=0.0, strict=strict)
            object.__setattr__(self, name, v)

    def to_dict(self) -> dict[str, float]:
        """Return the fields as a plain dict (JSON-serialisable), in field order."""
        return {name: getattr(self, name) for name in _field_names(type(self))}

    def replace(self, **changes: float) -> Any:
        """Return a copy with some fields changed (validated like the constructor)."""
        changes = current_names(type(self), changes, f"{type(self).__name__}.replace")
        _check_fields(type(self), changes, "", f"{type(self).__name__} field")
        return type(self)(**{**self.to_dict(), **changes})

    @classmethod
    def from_dict(cls, data: dict, source: str = "parameters") -> Any:
        """Build from a mapping, refusing unknown keys.

        An old field name (:attr:`RENAMED`, e.g. ``body_mass``) is read as its
        new name with a DeprecationWarning.

        Parameters
        ----------
        data : dict
            Field names to values in SI units; missing fields keep their defaults.
        source : str
            Where the data came from, for error messages.
        """
        if not isinstance(data, dict):
            raise ParameterError(f"{source}: expected a table of fields, got {type(data).__name__}")
        data = current_names(cls, data, source)
        _check_fields(cls, data, source if source.endswith("]") else f"{source}:",
                      f"{cls.__name__} field")
        try:
            return cls(**data)
        except ParameterError as exc:
            raise ParameterError(f"{source}: {exc}") from None

    @classmethod
    def from_file(cls, path: str | Path) -> Any:
        """Read parameters from a TOML or JSON file (a flat table of fields).

        A TOML file may also hold them under a ``[vehicle]`` table.
        """
        data = read_table(path)
        return cls.from_dict(data, source=str(path))

    # Static loads: one formula for every vehicle, from each corner's share of the body.
    def _body_split(self) -> tuple[tuple[float, float], ...]:
        """Per corner ``(a, b)``: the corner carries ``a / b`` of the body's weight."""
        raise NotImplementedError

    def _corner_unsprung(self) -> tuple[float, ...]:
        """Unsprung mass of each corner (kg), in corner order."""
        raise NotImplementedError

    @property
    def static_suspension_load(self) -> tuple[float, ...]:
        """Static spring force carrying the body at each corner, in corner order (N)."""
        w = self.sprung_mass * GRAVITY
        return tuple(w * a / b for a, b in self._body_split())

    @property
    def static_tire_load(self) -> tuple[float, ...]:
        """Static tire normal load at each corner, in corner order (N)."""
        return tuple(s + m * GRAVITY
                     for s, m in zip(self.static_suspension_load, self._corner_unsprung()))


class _TwoAxles:
    """The wheelbase of the vehicles with a front and a rear axle (pitch and full cars)."""

    cg_to_front: float
    cg_to_rear: float

    @property
    def wheelbase(self) -> float:
        """Distance between the axles, l1 + l2 (m)."""
        return self.cg_to_front + self.cg_to_rear


class _BodyMassName:
    """The deprecated name ``body_mass`` of ``sprung_mass`` (pitch, roll and full cars)."""

    sprung_mass: float
    RENAMED: ClassVar[dict[str, str]] = {"body_mass": "sprung_mass"}

    @property
    def body_mass(self) -> float:
        """Deprecated name of :attr:`sprung_mass` (kg)."""
        warnings.warn("body_mass is deprecated; use sprung_mass", DeprecationWarning,
                      stacklevel=2)
        return self.sprung_mass


def _field_names(cls: type[_Params]) -> tuple[str, ...]:
    """The dataclass fields of a parameter class, in order."""
    return tuple(f.name for f in dataclasses.fields(cls))


_T = TypeVar("_T")


def current_names(cls: type[_Params], data: dict[str, _T], source: str) -> dict[str, _T]:
    """``data`` with old field names (``cls.RENAMED``) replaced by the new ones.

    Each old name found gives a DeprecationWarning naming ``source``; an old and
    a new name given together are refused.

    Parameters
    ----------
    cls : type
        A vehicle parameter class.
    data : dict
        Field names to values.
    source : str
        Where the names came from, for the messages.
    """
    renamed = cls.RENAMED
    if not any(old in data for old in renamed):
        return data
    out = dict(data)
    for old, new in renamed.items():
        if old not in out:
            continue
        if new in out:
            raise ParameterError(f"{source}: {old} and {new} are the same field; give {new} "
                                 "only")
        warnings.warn(f"{source}: {old} is deprecated; write {new}", DeprecationWarning,
                      stacklevel=3)
        out[new] = out.pop(old)
    return out


_C = TypeVar("_C", bound=type[_Params])


def _old_names_accepted(cls: _C) -> _C:
    """Let the constructor take the old names of :attr:`_Params.RENAMED` (deprecated)."""
    init: Callable[..., None] = vars(cls)["__init__"]

    @functools.wraps(init)
    def __init__(self: Any, *args: Any, **kwargs: Any) -> None:
        init(self, *args, **current_names(cls, kwargs, cls.__name__))

    type.__setattr__(cls, "__init__", __init__)
    return cls


def _check_fields(cls: type[_Params], data: dict, where: str, what: str) -> None:
    units = cls.UNITS

    def owner(key: str) -> str:
        owners = [n for n, c in PARAMS.items() if key in c.UNITS]
        return f" (a field of the {owners[0]} vehicle)" if owners else ""

    _checks.keys(where, data, units, what=what, hint=owner)


def read_table(path: str | Path) -> dict:
    """Read a flat TOML or JSON table of fields (or a TOML ``[vehicle]`` table).

    TOML goes through :func:`halfcar_mj._checks.read_toml` (its one wording of a
    read or syntax error); JSON errors are worded alike.

    Parameters
    ----------
    path : str or Path
        A ``.json`` file, otherwise TOML.
    """
    path = Path(path)
    what = "a parameter file (a table of vehicle fields)"
    if path.suffix.lower() != ".json":
        data: Any = _checks.read_toml(path, what)
    else:
        try:
            data = json.loads(path.read_text())
        except (OSError, UnicodeDecodeError) as exc:
            reason = getattr(exc, "strerror", None) or str(exc)
            raise ParameterError(f"{path}: cannot read ({reason}); expected {what}") from None
        except json.JSONDecodeError as exc:
            raise ParameterError(f"{path}: not valid JSON at line {exc.lineno}, column "
                                 f"{exc.colno} ({exc.msg}); expected {what}") from None
    if isinstance(data, dict) and "vehicle" in data and isinstance(data["vehicle"], dict):
        data = data["vehicle"]
    if not isinstance(data, dict):
        raise ParameterError(f"{path}: expected {what}, got {type(data).__name__}")
    return data


# ------------------------------------------------------------------ quarter car
#: Named quarter-car parameter sets (see :meth:`QuarterCarParams.preset`).
QUARTER_PRESETS: dict[str, dict[str, float]] = {
    # MathWorks, Robust Control Toolbox example "Robust Control of an Active
    # Suspension": mb = 300 kg, mw = 60 kg, bs = 1000 N s/m, ks = 16000 N/m, kt = 190000 N/m.
    "mathworks": dict(sprung_mass=300.0, unsprung_mass=60.0, spring_stiffness=16000.0,
                      damping=1000.0, tire_stiffness=190000.0, tire_damping=0.0),
    # CTMS (Control Tutorials for MATLAB and Simulink), "Suspension: System
    # Modeling" (bus): M1 = 2500 kg, M2 = 320 kg, K1 = 80000 N/m, K2 = 500000 N/m,
    # b1 = 350 N s/m, b2 = 15020 N s/m.
    "ctms-bus": dict(sprung_mass=2500.0, unsprung_mass=320.0, spring_stiffness=80000.0,
                     damping=350.0, tire_stiffness=500000.0, tire_damping=15020.0),
    # One corner of the seed car (Table 2): the sprung mass is the front axle's
    # static share m_s l2 / (l1 + l2) = 1300 * 1.5 / 2.5 = 780 kg; the front
    # unsprung mass, spring, damper and tire are the seed's (150 kg, 20000 N/m,
    # 1500 N s/m, 150000 N/m, tire damping 0 as in its equations).
    "seed-front": dict(sprung_mass=780.0, unsprung_mass=150.0, spring_stiffness=20000.0,
                       damping=1500.0, tire_stiffness=150000.0, tire_damping=0.0),
}


@dataclass(frozen=True)
class QuarterCarParams(_Params):
    """Quarter-car parameters in SI units (defaults: the MathWorks H-infinity example).

    ================  =======  ========  =====================================
    field             default  unit      meaning
    ================  =======  ========  =====================================
    sprung_mass       300      kg        body mass carried by the corner
    unsprung_mass     60       kg        wheel, hub and axle share
    spring_stiffness  16000    N/m       suspension spring
    damping           1000     N s/m     suspension damper
    tire_stiffness    190000   N/m       tire vertical stiffness
    tire_damping      0        N s/m     tire damping
    ================  =======  ========  =====================================

    Source of the defaults: MathWorks, "Robust Control of an Active Suspension"
    (Robust Control Toolbox example). :meth:`preset` gives the other named sets
    (:data:`QUARTER_PRESETS`): ``"mathworks"``, ``"ctms-bus"`` (CTMS bus
    suspension), ``"seed-front"`` (the seed car's front corner).

    Raises
    ------
    ParameterError
        If a value is not a finite number, a mass or stiffness is not > 0, or a
        damping is < 0.
    """

    vehicle: ClassVar[str] = "quarter"
    UNITS: ClassVar[dict[str, str]] = {
        "sprung_mass": "kg", "unsprung_mass": "kg", "spring_stiffness": "N/m",
        "damping": "N s/m", "tire_stiffness": "N/m", "tire_damping": "N s/m",
    }
    POSITIVE: ClassVar[tuple[str, ...]] = (
        "sprung_mass", "unsprung_mass", "spring_stiffness", "tire_stiffness")

    sprung_mass: float = 300.0
    unsprung_mass: float = 60.0
    spring_stiffness: float = 16000.0
    damping: float = 1000.0
    tire_stiffness: float = 190000.0
    tire_damping: float = 0.0

    @classmethod
    def preset(cls, name: str) -> QuarterCarParams:
        """A named parameter set of :data:`QUARTER_PRESETS`."""
        _checks.choice("quarter-car preset", name, tuple(QUARTER_PRESETS))
        return cls(**QUARTER_PRESETS[name])

    def _body_split(self) -> tuple[tuple[float, float], ...]:
        return ((1.0, 1.0),)

    def _corner_unsprung(self) -> tuple[float, ...]:
        return (self.unsprung_mass,)


# ------------------------------------------------------------------ pitch car
@_old_names_accepted
@dataclass(frozen=True)
class VehicleParams(_BodyMassName, _TwoAxles, _Params):
    """Pitch-plane half-car parameters in SI units (defaults: the seed's Table 2).

    ======================  ===========  ========  ===========================================
    field                   seed symbol  default   unit / meaning
    ======================  ===========  ========  ===========================================
    sprung_mass             M1, m_s      1300      kg, sprung mass
    pitch_inertia           J, I_phi     2000      kg m^2, sprung-mass pitch inertia about CG
    front_unsprung_mass     M2, m_uf     150       kg
    rear_unsprung_mass      M2, m_ur     150       kg
    front_spring_stiffness  k1, k_sf     20000     N/m
    rear_spring_stiffness   k1, k_sr     20000     N/m
    front_damping           b1, c_sf     1500      N s/m
    rear_damping            b1, c_sr     1500      N s/m
    front_tire_stiffness    k2, k_tf     150000    N/m
    rear_tire_stiffness     k2, k_tr     150000    N/m
    front_tire_damping      b2, c_tf     0         N s/m (Table 2 lists 7020; eqs. 2-5 omit it)
    rear_tire_damping       b2, c_tr     0         N s/m
    cg_to_front             l1           1.0       m, CG to front axle
    cg_to_rear              l2           1.5       m, CG to rear axle
    ======================  ===========  ========  ===========================================

    The paper lists one unsprung mass, spring, damper and tire for both axles;
    here front and rear are separate fields so that asymmetric cars and
    Monte-Carlo draws are possible.

    Raises
    ------
    ParameterError
        If a value is not a finite number, a mass, inertia, stiffness or
        length is not > 0, or a damping is < 0.
    """

    vehicle: ClassVar[str] = "pitch"
    UNITS: ClassVar[dict[str, str]] = {
        "sprung_mass": "kg", "pitch_inertia": "kg m^2",
        "front_unsprung_mass": "kg", "rear_unsprung_mass": "kg",
        "front_spring_stiffness": "N/m", "rear_spring_stiffness": "N/m",
        "front_damping": "N s/m", "rear_damping": "N s/m",
        "front_tire_stiffness": "N/m", "rear_tire_stiffness": "N/m",
        "front_tire_damping": "N s/m", "rear_tire_damping": "N s/m",
        "cg_to_front": "m", "cg_to_rear": "m",
    }
    POSITIVE: ClassVar[tuple[str, ...]] = (
        "sprung_mass", "pitch_inertia", "front_unsprung_mass", "rear_unsprung_mass",
        "front_spring_stiffness", "rear_spring_stiffness", "front_tire_stiffness",
        "rear_tire_stiffness", "cg_to_front", "cg_to_rear")

    sprung_mass: float = 1300.0
    pitch_inertia: float = 2000.0
    front_unsprung_mass: float = 150.0
    rear_unsprung_mass: float = 150.0
    front_spring_stiffness: float = 20000.0
    rear_spring_stiffness: float = 20000.0
    front_damping: float = 1500.0
    rear_damping: float = 1500.0
    front_tire_stiffness: float = 150000.0
    rear_tire_stiffness: float = 150000.0
    front_tire_damping: float = 0.0
    rear_tire_damping: float = 0.0
    cg_to_front: float = 1.0
    cg_to_rear: float = 1.5

    def _body_split(self) -> tuple[tuple[float, float], ...]:
        return ((self.cg_to_rear, self.wheelbase), (self.cg_to_front, self.wheelbase))

    def _corner_unsprung(self) -> tuple[float, ...]:
        return (self.front_unsprung_mass, self.rear_unsprung_mass)


#: Alias: the pitch-plane half car's parameters.
PitchCarParams = VehicleParams


# ------------------------------------------------------------------ roll car
@_old_names_accepted
@dataclass(frozen=True)
class RollCarParams(_BodyMassName, _Params):
    """Roll-plane half-car parameters in SI units (left and right symmetric).

    ==================  =======  ========  =================================================
    field               default  unit      meaning
    ==================  =======  ========  =================================================
    sprung_mass         1300     kg        sprung mass (seed Table 2)
    roll_inertia        470      kg m^2    roll inertia about the CG (assumed: 0.6 m gyration)
    track_width         1.5      m         distance between the left and right wheels (assumed)
    unsprung_mass       150      kg        per side (the seed's front + rear corner, 75 + 75)
    spring_stiffness    20000    N/m       per side (2 x 10000)
    damping             1500     N s/m     per side
    tire_stiffness      150000   N/m       per side
    tire_damping        0        N s/m     per side
    antiroll_stiffness  0        N/m       anti-roll bar: a spring on x_left - x_right
    ==================  =======  ========  =================================================

    Source: the seed car (Table 2) seen in the roll plane; each side lumps the
    front and rear corners of :class:`FullCarParams`'s defaults. The seed gives
    no roll inertia or track: those two are assumed typical values.
    """

    vehicle: ClassVar[str] = "roll"
    UNITS: ClassVar[dict[str, str]] = {
        "sprung_mass": "kg", "roll_inertia": "kg m^2", "track_width": "m",
        "unsprung_mass": "kg", "spring_stiffness": "N/m", "damping": "N s/m",
        "tire_stiffness": "N/m", "tire_damping": "N s/m", "antiroll_stiffness": "N/m",
    }
    POSITIVE: ClassVar[tuple[str, ...]] = (
        "sprung_mass", "roll_inertia", "track_width", "unsprung_mass", "spring_stiffness",
        "tire_stiffness")

    sprung_mass: float = 1300.0
    roll_inertia: float = 470.0
    track_width: float = 1.5
    unsprung_mass: float = 150.0
    spring_stiffness: float = 20000.0
    damping: float = 1500.0
    tire_stiffness: float = 150000.0
    tire_damping: float = 0.0
    antiroll_stiffness: float = 0.0

    def _body_split(self) -> tuple[tuple[float, float], ...]:
        return ((1.0, 2.0), (1.0, 2.0))

    def _corner_unsprung(self) -> tuple[float, ...]:
        return (self.unsprung_mass, self.unsprung_mass)


# ------------------------------------------------------------------ full car
@_old_names_accepted
@dataclass(frozen=True)
class FullCarParams(_BodyMassName, _TwoAxles, _Params):
    """Seven-DOF full-car parameters in SI units; per axle, left and right symmetric.

    ========================  =======  ======  ==================================================
    field                     default  unit    meaning
    ========================  =======  ======  ==================================================
    sprung_mass               1300     kg      sprung mass (seed Table 2)
    pitch_inertia             2000     kg m^2  seed Table 2
    roll_inertia              470      kg m^2  assumed (0.6 m radius of gyration)
    cg_to_front               1.0      m       seed Table 2, l1
    cg_to_rear                1.5      m       seed Table 2, l2
    front_track, rear_track   1.5      m       assumed
    front_unsprung_mass       75       kg      per wheel: the seed's axle value / 2
    rear_unsprung_mass        75       kg      per wheel
    front_spring_stiffness    10000    N/m     per wheel: the seed's axle value / 2
    rear_spring_stiffness     10000    N/m     per wheel
    front_damping             750      N s/m   per wheel
    rear_damping              750      N s/m   per wheel
    front_tire_stiffness      75000    N/m     per wheel
    rear_tire_stiffness       75000    N/m     per wheel
    front_tire_damping        0        N s/m   per wheel
    rear_tire_damping         0        N s/m   per wheel
    front_antiroll_stiffness  0        N/m     anti-roll bar of the front axle: a spring on
                                               the difference of the left and right
                                               suspension deflections
    rear_antiroll_stiffness   0        N/m     the rear axle's bar
    ========================  =======  ======  ==================================================

    Source: the seed car on four corners: each axle's Table 2 values are split
    over its two wheels, so a road that is the same under both tracks moves
    the full car exactly as the seed half car. Roll inertia and tracks are
    assumed (the seed gives none).
    """

    vehicle: ClassVar[str] = "full"
    UNITS: ClassVar[dict[str, str]] = {
        "sprung_mass": "kg", "pitch_inertia": "kg m^2", "roll_inertia": "kg m^2",
        "cg_to_front": "m", "cg_to_rear": "m", "front_track": "m", "rear_track": "m",
        "front_unsprung_mass": "kg", "rear_unsprung_mass": "kg",
        "front_spring_stiffness": "N/m", "rear_spring_stiffness": "N/m",
        "front_damping": "N s/m", "rear_damping": "N s/m",
        "front_tire_stiffness": "N/m", "rear_tire_stiffness": "N/m",
        "front_tire_damping": "N s/m", "rear_tire_damping": "N s/m",
        "front_antiroll_stiffness": "N/m", "rear_antiroll_stiffness": "N/m",
    }
    POSITIVE: ClassVar[tuple[str, ...]] = (
        "sprung_mass", "pitch_inertia", "roll_inertia", "cg_to_front", "cg_to_rear",
        "front_track", "rear_track", "front_unsprung_mass", "rear_unsprung_mass",
        "front_spring_stiffness", "rear_spring_stiffness", "front_tire_stiffness",
        "rear_tire_stiffness")

    sprung_mass: float = 1300.0
    pitch_inertia: float = 2000.0
    roll_inertia: float = 470.0
    cg_to_front: float = 1.0
    cg_to_rear: float = 1.5
    front_track: float = 1.5
    rear_track: float = 1.5
    front_unsprung_mass: float = 75.0
    rear_unsprung_mass: float = 75.0
    front_spring_stiffness: float = 10000.0
    rear_spring_stiffness: float = 10000.0
    front_damping: float = 750.0
    rear_damping: float = 750.0
    front_tire_stiffness: float = 75000.0
    rear_tire_stiffness: float = 75000.0
    front_tire_damping: float = 0.0
    rear_tire_damping: float = 0.0
    front_antiroll_stiffness: float = 0.0
    rear_antiroll_stiffness: float = 0.0

    def _body_split(self) -> tuple[tuple[float, float], ...]:
        front, rear = (self.cg_to_rear, 2.0 * self.wheelbase), (self.cg_to_front,
                                                                2.0 * self.wheelbase)
        return (front, front, rear, rear)

    def _corner_unsprung(self) -> tuple[float, ...]:
        return (self.front_unsprung_mass, self.front_unsprung_mass, self.rear_unsprung_mass,
                self.rear_unsprung_mass)


#: Parameter class of each vehicle, by name.
PARAMS: dict[str, type[_Params]] = {
    "quarter": QuarterCarParams,
    "pitch": VehicleParams,
    "roll": RollCarParams,
    "full": FullCarParams,
}
#: Vehicle names, in order of size (one list with the command line's, in
#: :mod:`halfcar_mj._names`, which imports nothing).
VEHICLES: tuple[str, ...] = _names.VEHICLES
if tuple(PARAMS) != VEHICLES:  # pragma: no cover (a programming error, caught at import)
    raise ImportError(f"params.PARAMS {tuple(PARAMS)} and _names.VEHICLES {VEHICLES} differ")
#: Any vehicle's parameters.
AnyParams = QuarterCarParams | VehicleParams | RollCarParams | FullCarParams


def params_class(vehicle: str) -> type[_Params]:
    """The parameter class of a vehicle name (quarter, pitch, roll, full)."""
    _checks.choice("vehicle", vehicle, VEHICLES)
    return PARAMS[vehicle]


def default_params(vehicle: str) -> Any:
    """The default parameters of a vehicle name."""
    return params_class(vehicle)()


_P = TypeVar("_P")


def params_or_default(params: _P | None) -> _P | VehicleParams:
    """``params``, or the seed car's :class:`VehicleParams` when None.

    The one place a function's ``params=None`` becomes the default vehicle.

    Parameters
    ----------
    params : vehicle parameters or None
        Any vehicle's parameters (returned as given), or None.
    """
    return VehicleParams() if params is None else params


def check_params(params: Any, name: str = "params") -> Any:
    """Return ``params`` if it is one of the vehicle parameter classes, else raise.

    Parameters
    ----------
    params : object
        The value to check.
    name : str
        Its name in the error message.
    """
    if not isinstance(params, tuple(PARAMS.values())):
        raise ParameterError(
            f"{name} must be one of {', '.join(c.__name__ for c in PARAMS.values())}, "
            f"got {type(params).__name__}"
        )
    return params

#: Units of the pitch car's fields (kept for code written before the vehicle family).
UNITS: dict[str, str] = VehicleParams.UNITS
