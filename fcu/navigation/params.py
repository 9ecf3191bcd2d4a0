"""Navigation parameters (PX4 navigator: ``mission_params.c``, ``navigator_params.c``, ``rtl_params.c``).

MPC_* speeds belong to the multicopter position controller (``fcu/control/mc/params.py``) and
are read by name. The stick-shaping parameters of the manual modes (:data:`MANUAL_PARAMS`) are
PX4's ``mc_pos_control`` (MPC_*_EXPO, MPC_THR_CURVE) and ``mc_rate_control`` (MC_ACRO_*)
parameters; they are declared here because the manual modes are computed in
``fcu.navigation.tasks.manual``.
"""

from fcu.params import param_float, param_int

MANUAL_PARAMS = (
    param_float("MPC_XY_MAN_EXPO", 0.6, 0.0, 1.0, "", "Manual position control stick exponential curve"),
    param_float("MPC_Z_MAN_EXPO", 0.6, 0.0, 1.0, "", "Manual control stick vertical exponential curve"),
    param_float("MPC_YAW_EXPO", 0.6, 0.0, 1.0, "", "Manual control stick yaw rotation exponential curve"),
    param_int("MPC_THR_CURVE", 0, description="Thrust curve mapping in Stabilized Mode",
              values=((0, "Rescale to hover thrust"), (1, "No rescale"))),
    param_float("MC_ACRO_R_MAX", 720.0, 0.0, 1800.0, "deg/s", "Acro mode maximum roll rate"),
    param_float("MC_ACRO_P_MAX", 720.0, 0.0, 1800.0, "deg/s", "Acro mode maximum pitch rate"),
    param_float("MC_ACRO_Y_MAX", 540.0, 0.0, 1800.0, "deg/s", "Acro mode maximum yaw rate"),
    param_float("MC_ACRO_EXPO", 0.69, 0.0, 1.0, "", "Acro mode roll, pitch expo factor"),
    param_float("MC_ACRO_EXPO_Y", 0.69, 0.0, 1.0, "", "Acro mode yaw expo factor"),
    param_float("MC_ACRO_SUPEXPO", 0.7, 0.0, 0.95, "", "Acro mode roll, pitch super expo factor"),
    param_float("MC_ACRO_SUPEXPOY", 0.7, 0.0, 0.95, "", "Acro mode yaw super expo factor"),
)

MISSION_PARAMS = (
    param_int("MIS_TKO_LAND_REQ", 0, 0, 5, description="Mission takeoff/landing required",
              values=((0, "No requirements"), (1, "Require a takeoff"), (2, "Require a landing"),
                      (3, "Require a takeoff and a landing"),
                      (4, "Require both a takeoff and a landing, or neither"),
                      (5, "Same as previous when landed, in-air require landing only"))),
    param_float("MIS_DIST_1WP", 10000.0, -1.0, 100000.0, "m",
                "Maximal horizontal distance from Home to first waypoint"),
    param_float("MIS_YAW_TMT", 10.0, -1.0, 60.0, "s", "Waypoint heading timeout"),
    param_float("MIS_YAW_ERR", 12.0, 0.0, 90.0, "deg", "Max yaw error for waypoint heading acceptance"),
    param_float("MC_ORBIT_RAD_MAX", 1000.0, 1.0, 10000.0, "m", "Maximum radius of orbit"),
    param_int("MC_ORBIT_YAW_MOD", 0, 0, 4, description="Yaw behaviour during orbit flight",
              values=((0, "Front to Circle Center"), (1, "Hold Initial Heading"), (2, "Uncontrolled"),
                      (3, "Hold Front Tangent to Circle"), (4, "Manually (yaw stick) Controlled"))),
    param_int("GF_ACTION", 2, 0, 5, description="Geofence violation action",
              values=((0, "None"), (1, "Warning"), (2, "Hold mode"), (3, "Return mode"), (4, "Terminate"),
                      (5, "Land mode"))),
    param_int("GF_SOURCE", 0, 0, 1, description="Geofence source", values=((0, "GPOS"), (1, "GPS"))),
    param_float("GF_MAX_HOR_DIST", 0.0, 0.0, 10000.0, "m", "Max horizontal distance from Home"),
    param_float("GF_MAX_VER_DIST", 0.0, 0.0, 10000.0, "m", "Max vertical distance from Home"),
)
"""Navigator mission, orbit-task and geofence parameters (PX4 ``mission_params.yaml``,
``flight_task_orbit_params.yaml``, ``geofence_params.yaml``)."""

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
) + MANUAL_PARAMS + MISSION_PARAMS
