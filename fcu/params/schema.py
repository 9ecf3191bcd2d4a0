"""Parameter declarations: name, type, default, range, unit, as in PX4's module.yaml files."""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum


class ParamType(Enum):
    """PX4 parameter storage types; ``mav_type`` is the MAV_PARAM_TYPE on the wire."""

    INT32 = 6
    FLOAT = 9

    @property
    def mav_type(self) -> int:
        return self.value


@dataclass(frozen=True, slots=True)
class ParamDef:
    """One PX4 parameter.

    Attributes:
        name: PX4 name, at most 16 characters (MAVLink param_id).
        type: INT32 or FLOAT.
        default: PX4's default.
        min, max: inclusive range, None = unbounded (PX4 yaml "min"/"max").
        unit: PX4 unit string ("s", "m", "%", "" ...).
        description: short text (≤ 70 characters).
        values: for enums, the allowed values and their meaning.
        reboot_required: takes effect only after restart.
        boolean: declared as boolean in PX4's yaml (stored as INT32 0/1).
    """

    name: str
    type: ParamType
    default: float | int
    min: float | int | None = None
    max: float | int | None = None
    unit: str = ""
    description: str = ""
    values: tuple[tuple[int, str], ...] = ()
    reboot_required: bool = False
    boolean: bool = False

    def __post_init__(self) -> None:
        if not 0 < len(self.name) <= 16:
            raise ValueError(f"parameter name {self.name!r} must be 1..16 characters")
        self.validate(self.default)

    def validate(self, value: float | int) -> float | int:
        """Return ``value`` converted to this parameter's type, or raise ValueError."""
        if self.type is ParamType.INT32:
            if isinstance(value, float):
                if not value.is_integer():
                    raise ValueError(f"{self.name} is INT32; {value!r} is not an integer")
                value = int(value)
            if not -(2**31) <= value < 2**31:
                raise ValueError(f"{self.name}: {value} does not fit INT32")
            if self.boolean and value not in (0, 1):
                raise ValueError(f"{self.name} is boolean: 0 or 1, not {value}")
        else:
            value = float(value)
            if math.isnan(value) or math.isinf(value):
                raise ValueError(f"{self.name}: {value} is not a finite number")
        if self.min is not None and value < self.min:
            raise ValueError(f"{self.name}: {value} is below the minimum {self.min}")
        if self.max is not None and value > self.max:
            raise ValueError(f"{self.name}: {value} is above the maximum {self.max}")
        return value


def param_float(name: str, default: float, min: float | None = None, max: float | None = None,
                unit: str = "", description: str = "", **kw) -> ParamDef:
    """Shorthand for a FLOAT ParamDef."""
    return ParamDef(name, ParamType.FLOAT, float(default), min, max, unit, description, **kw)


def param_int(name: str, default: int, min: int | None = None, max: int | None = None,
              unit: str = "", description: str = "", **kw) -> ParamDef:
    """Shorthand for an INT32 ParamDef."""
    return ParamDef(name, ParamType.INT32, int(default), min, max, unit, description, **kw)


def param_bool(name: str, default: bool, description: str = "", **kw) -> ParamDef:
    """Shorthand for a boolean (INT32 0/1) ParamDef."""
    return ParamDef(name, ParamType.INT32, int(default), 0, 1, "", description, boolean=True, **kw)
