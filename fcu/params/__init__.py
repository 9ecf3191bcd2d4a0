"""Parameters: declarations next to each module, one store, PX4 names and defaults."""

from fcu.params.schema import ParamDef, ParamType, param_bool, param_float, param_int
from fcu.params.store import Parameters, UnknownParameter

__all__ = [
    "ParamDef", "ParamType", "Parameters", "UnknownParameter", "param_bool", "param_float", "param_int",
]
