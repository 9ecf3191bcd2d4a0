"""Parameters of the fixed-wing / rover navigator (PX4 ``navigator_params.c``: the loiter radius
and the fixed-wing altitude acceptance radii; ``rtl_params.c``: the Return loiter radius; PX4
names, defaults, ranges and units).

MIS_TAKEOFF_ALT, NAV_ACC_RAD and the RTL_* parameters the navigator also reads are declared in
:mod:`fcu.navigation.params` (shared with the multicopter flight tasks).
"""

from fcu.params import param_float
from fcu.params.schema import ParamDef

PARAMS: tuple[ParamDef, ...] = (
    param_float("NAV_LOITER_RAD", 80.0, 25.0, 1000.0, "m", "Loiter radius (FW only)"),
    param_float("NAV_FW_ALT_RAD", 10.0, 0.05, 200.0, "m", "FW Altitude Acceptance Radius"),
    param_float("NAV_FW_ALTL_RAD", 5.0, 0.05, 200.0, "m", "FW Altitude Acceptance Radius before a landing"),
    param_float("RTL_LOITER_RAD", 80.0, 25.0, 1000.0, "m", "Loiter radius for rtl descend"),
)
