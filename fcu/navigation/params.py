"""Navigation parameters (PX4 navigator: ``mission_params.c``, ``navigator_params.c``, ``rtl_params.c``).

MPC_* speeds belong to the multicopter position controller (``fcu/control/mc/params.py``) and
are read by name.
"""

from fcu.params import param_float, param_int

PARAMS = (
    param_float("MIS_TAKEOFF_ALT", 2.5, 0.0, None, "m", "Default take-off altitude"),
    param_float("NAV_ACC_RAD", 10.0, 0.05, 200.0, "m", "Acceptance Radius"),
    param_float("NAV_MC_ALT_RAD", 0.8, 0.05, 5.0, "m", "Acceptance Radius for multicopter altitude"),
    param_float("RTL_RETURN_ALT", 60.0, 0.0, None, "m", "Return mode return altitude"),
    param_float("RTL_DESCEND_ALT", 30.0, 0.0, None, "m", "Return mode loiter altitude"),
    param_float("RTL_LAND_DELAY", 0.0, -1.0, None, "s", "Return mode delay"),
    param_float(
        "RTL_MIN_DIST", 10.0, 0.5, None, "m", "Horizontal radius from return point for special rules"
    ),
    param_int(
        "RTL_TYPE",
        0,
        description="Return type",
        values=(
            (0, "Closest safe point, direct"),
            (1, "Mission landing or rally point"),
            (2, "Mission path"),
            (3, "Closest of home, mission landing, safe point"),
            (4, "Mission landing or reverse mission, closer"),
        ),
    ),
    param_int(
        "RTL_CONE_ANG",
        45,
        0,
        90,
        "deg",
        "Half-angle of the return mode altitude cone",
        values=(
            (0, "No cone"),
            (25, "25 deg"),
            (45, "45 deg"),
            (65, "65 deg"),
            (80, "80 deg"),
            (90, "Only climb to RTL_DESCEND_ALT"),
        ),
    ),
)
