"""Commander parameters (PX4 ``src/modules/commander/commander_params.yaml``).

Names, types, defaults, ranges and units as PX4. Parameters owned by other modules that the
commander reads (MAV_TYPE, MAV_SYS_ID, RC_MAP_FLTMODE, EMU_DOC_STRICT) are read by name with a
fallback, never redeclared here.
"""

from fcu.params import param_bool, param_float, param_int

PARAMS = (
    param_float("COM_OF_LOSS_T", 1.0, 0.0, 60.0, "s", "Time-out for detecting offboard loss"),
    param_int(
        "COM_OBL_RC_ACT",
        0,
        description="Mode fallback on offboard loss",
        values=(
            (0, "Position mode"),
            (1, "Altitude mode"),
            (2, "Stabilized"),
            (3, "Return mode"),
            (4, "Land mode"),
            (5, "Hold mode"),
            (6, "Terminate"),
            (7, "Disarm"),
        ),
    ),
    param_int(
        "COM_RC_IN_MODE",
        3,
        0,
        8,
        description="Manual control input source configuration",
        values=(
            (0, "RC only"),
            (1, "MAVLink only"),
            (2, "RC or MAVLink with fallback"),
            (3, "RC or MAVLink keep first"),
            (4, "Disable manual control"),
            (5, "Prio: RC > MAVL 1 > MAVL 2"),
            (6, "Prio: MAVL 1 > MAVL 2 > RC"),
            (7, "Prio: RC > MAVL 2 > MAVL 1"),
            (8, "Prio: MAVL 2 > MAVL 1 > RC"),
        ),
    ),
    param_int("COM_RC_OVERRIDE", 1, 0, 3, description="Enable RC stick override of auto and/or offboard"),
    param_float("COM_RC_STICK_OV", 30.0, 5.0, 80.0, "%", "RC stick override threshold"),
    param_int("COM_RCL_EXCEPT", 0, 0, 31, description="Manual control loss exceptions (bitmask)"),
    param_float("COM_RC_LOSS_T", 0.5, 0.0, 35.0, "s", "Manual control loss timeout"),
    param_int(
        "NAV_RCL_ACT",
        2,
        1,
        6,
        description="Manual control loss failsafe mode",
        values=((1, "Hold mode"), (2, "Return mode"), (3, "Land mode"), (5, "Terminate"), (6, "Disarm")),
    ),
    param_int(
        "NAV_DLL_ACT",
        0,
        0,
        6,
        description="Set GCS connection loss failsafe mode",
        values=(
            (0, "Disabled"),
            (1, "Hold mode"),
            (2, "Return mode"),
            (3, "Land mode"),
            (5, "Terminate"),
            (6, "Disarm"),
        ),
    ),
    param_int("COM_DL_LOSS_T", 10, 5, 300, "s", "GCS connection loss time threshold"),
    param_float("COM_FAIL_ACT_T", 5.0, 0.0, 25.0, "s", "Delay between failsafe condition and action"),
    param_float("COM_DISARM_LAND", 2.0, unit="s", description="Time-out for auto disarm after landing"),
    param_float("COM_DISARM_PRFLT", 10.0, unit="s", description="Time-out for auto disarm if not taking off"),
    param_bool("COM_DISARM_MAN", True, "Allow disarming via switch/stick/button on multicopters in manual"),
    param_int("COM_DLL_EXCEPT", 0, 0, 31, description="GCS connection loss exceptions (bitmask)"),
    param_int(
        "COM_LOW_BAT_ACT",
        0,
        description="Battery failsafe mode",
        values=((0, "Warning"), (2, "Land mode"), (3, "Return at critical level, land at emergency")),
    ),
    param_int(
        "COM_ARMABLE", 1, description="Allow arming", values=((0, "Disallow arming"), (1, "Allow arming"))
    ),
    param_bool("COM_HOME_EN", True, "Allows setting the home position after takeoff"),
    param_bool("COM_HOME_IN_AIR", False, "Allows setting the home position in air"),
    param_float(
        "COM_SPOOLUP_TIME", 1.0, 0.0, 30.0, "s", "Enforced delay between arming and further navigation"
    ),
    param_int(
        "COM_POSCTL_NAVL",
        0,
        description="Position mode navigation loss response",
        values=((0, "Altitude/Manual"), (1, "Land/Terminate")),
    ),
    param_float(
        "COM_KILL_DISARM", 5.0, 0.0, 30.0, "s", "Timeout value for disarming when kill switch is engaged"
    ),
    param_int("COM_RC_ARM_HYST", 1000, 100, 1500, "ms", "RC input arm/disarm command duration"),
    param_bool("COM_ARM_SWISBTN", False, "Arm switch is a momentary button"),
    param_int(
        "COM_TAKEOFF_ACT",
        0,
        description="Action after TAKEOFF has been accepted",
        values=((0, "Hold"), (1, "Mission (if valid)")),
    ),
)
