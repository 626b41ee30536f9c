"""Vehicle parameters: the one source of truth for the model and the analytic matrices.

Defaults are the seed paper's Table 2 (Sheykhi Kish Khale & Tourajzadeh, 2025).
The paper lists one unsprung mass, one spring, one damper and one tire for both
axles; here front and rear are separate fields so that asymmetric cars and
Monte-Carlo draws are possible.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from pathlib import Path

from halfcar_mj.errors import ParameterError

#: Standard gravity used by the model and the static loads (m/s^2).
GRAVITY = 9.81

_POSITIVE = (
    "body_mass",
    "pitch_inertia",
    "front_unsprung_mass",
    "rear_unsprung_mass",
    "front_spring_stiffness",
    "rear_spring_stiffness",
    "front_tire_stiffness",
    "rear_tire_stiffness",
    "cg_to_front",
    "cg_to_rear",
)
_NON_NEGATIVE = ("front_damping", "rear_damping", "front_tire_damping", "rear_tire_damping")

#: Unit of every field, for docs, reports and error messages.
UNITS: dict[str, str] = {
    "body_mass": "kg",
    "pitch_inertia": "kg m^2",
    "front_unsprung_mass": "kg",
    "rear_unsprung_mass": "kg",
    "front_spring_stiffness": "N/m",
    "rear_spring_stiffness": "N/m",
    "front_damping": "N s/m",
    "rear_damping": "N s/m",
    "front_tire_stiffness": "N/m",
    "rear_tire_stiffness": "N/m",
    "front_tire_damping": "N s/m",
    "rear_tire_damping": "N s/m",
    "cg_to_front": "m",
    "cg_to_rear": "m",
}


@dataclass(frozen=True)
class VehicleParams:
    """Half-car parameters in SI units (defaults: the seed's Table 2).

    ======================  ===========  ========  ===========================================
    field                   seed symbol  default   unit / meaning
    ======================  ===========  ========  ===========================================
    body_mass               M1, m_s      1300      kg, sprung mass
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

    Raises
    ------
    ParameterError
        If a value is not a finite number, a mass, inertia, stiffness or
        length is not > 0, or a damping is < 0.
    """

    body_mass: float = 1300.0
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

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ParameterError(
                    f"{f.name} must be a number in {UNITS[f.name]}, got {value!r}"
                )
            if not math.isfinite(value):
                raise ParameterError(f"{f.name} must be finite, got {value!r}")
            object.__setattr__(self, f.name, float(value))
        for name in _POSITIVE:
            if getattr(self, name) <= 0.0:
                raise ParameterError(
                    f"{name} must be > 0 {UNITS[name]}, got {getattr(self, name)!r}"
                )
        for name in _NON_NEGATIVE:
            if getattr(self, name) < 0.0:
                raise ParameterError(
                    f"{name} must be >= 0 {UNITS[name]}, got {getattr(self, name)!r}"
                )

    # ------------------------------------------------------------------ derived
    @property
    def wheelbase(self) -> float:
        """Distance between the axles, l1 + l2 (m)."""
        return self.cg_to_front + self.cg_to_rear

    @property
    def static_suspension_load(self) -> tuple[float, float]:
        """Static spring force carrying the body at each axle, (front, rear) in N."""
        w = self.body_mass * GRAVITY
        return (w * self.cg_to_rear / self.wheelbase, w * self.cg_to_front / self.wheelbase)

    @property
    def static_tire_load(self) -> tuple[float, float]:
        """Static tire normal load at each axle, (front, rear) in N."""
        sf, sr = self.static_suspension_load
        return (
            sf + self.front_unsprung_mass * GRAVITY,
            sr + self.rear_unsprung_mass * GRAVITY,
        )

    def to_dict(self) -> dict[str, float]:
        """Return the fields as a plain dict (JSON-serialisable)."""
        return dataclasses.asdict(self)

    def replace(self, **changes: float) -> VehicleParams:
        """Return a copy with some fields changed (validated like the constructor)."""
        unknown = sorted(set(changes) - set(UNITS))
        if unknown:
            raise ParameterError(
                f"unknown VehicleParams field {unknown[0]!r}; expected one of {sorted(UNITS)}"
            )
        return dataclasses.replace(self, **changes)

    @classmethod
    def from_dict(cls, data: dict, source: str = "parameters") -> VehicleParams:
        """Build from a mapping, refusing unknown keys.

        Parameters
        ----------
        data : dict
            Field names to values in SI units; missing fields keep their defaults.
        source : str
            Where the data came from, for error messages.
        """
        if not isinstance(data, dict):
            raise ParameterError(f"{source}: expected a table of fields, got {type(data).__name__}")
        unknown = sorted(set(data) - set(UNITS))
        if unknown:
            raise ParameterError(
                f"{source}: unknown field {unknown[0]!r}; expected one of {sorted(UNITS)}"
            )
        try:
            return cls(**data)
        except ParameterError as exc:
            raise ParameterError(f"{source}: {exc}") from None

    @classmethod
    def from_file(cls, path: str | Path) -> VehicleParams:
        """Read parameters from a TOML or JSON file (a flat table of fields).

        A TOML file may also hold them under a ``[vehicle]`` table.
        """
        path = Path(path)
        try:
            text = path.read_text()
        except OSError as exc:
            raise ParameterError(f"{path}: cannot read parameter file ({exc.strerror})") from None
        try:
            if path.suffix.lower() == ".json":
                data = json.loads(text)
            else:
                import tomllib

                data = tomllib.loads(text)
        except (ValueError, json.JSONDecodeError) as exc:
            msg = str(exc).splitlines()[0]
            kind = "JSON" if path.suffix.lower() == ".json" else "TOML"
            raise ParameterError(f"{path}: not valid {kind}: {msg}") from None
        if isinstance(data, dict) and set(data) == {"vehicle"}:
            data = data["vehicle"]
        return cls.from_dict(data, source=str(path))
