"""Parameters of this module (PX4 names, defaults, ranges and units)."""

from fcu.params.schema import ParamDef

PARAMS: tuple[ParamDef, ...] = ()
