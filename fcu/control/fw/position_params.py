"""Parameters of fw_pos_control (PX4 v1.15 ``fw_path_navigation_params.c``,
``runway_takeoff_params.c``, ``launchdetection_params.c``): path navigation, NPFG, takeoff,
launch detection and landing. The TECS / airspeed / throttle-limit FW_* parameters
fw_pos_control also reads are declared with TECS in :mod:`fcu.control.fw.params`."""

from fcu.params import param_bool, param_float, param_int

_PATH = (
    param_float("FW_PN_R_SLEW_MAX", 90.0, 0.0, None, "deg/s", "Path navigation roll slew rate limit"),
    param_float("FW_R_LIM", 50.0, 35.0, 65.0, "deg", "Maximum roll angle"),
    param_float("FW_GND_SPD_MIN", 5.0, 0.0, 40.0, "m/s", "Minimum groundspeed"),
    param_int("FW_POS_STK_CONF", 2, 0, 3, "", "RC stick configuration fixed-wing"),
    param_float("FW_WIND_ARSP_SC", 0.0, 0.0, None, "", "Wind-based airspeed scaling factor"),
    param_float("FW_WING_SPAN", 3.0, 0.1, None, "m", "The aircraft's wing span (length from tip to tip)"),
    param_float("FW_WING_HEIGHT", 0.5, 0.0, None, "m",
                "Height (AGL) of the wings when the aircraft is on the ground"),
    param_int("FW_GPSF_LT", 30, 0, 3600, "s", "GPS failure loiter time"),
    param_float("FW_GPSF_R", 15.0, 0.0, 30.0, "deg", "GPS failure fixed roll angle"),
    param_float("FW_FLAPS_TO_SCL", 0.0, 0.0, 1.0, "norm", "Flaps setting during take-off"),
    param_float("FW_FLAPS_LND_SCL", 1.0, 0.0, 1.0, "norm", "Flaps setting during landing"),
    param_float("FW_SPOILERS_LND", 0.0, 0.0, 1.0, "norm", "Spoiler landing setting"),
    param_float("FW_SPOILERS_DESC", 0.0, 0.0, 1.0, "norm", "Spoiler descend setting"),
)

_NPFG = (
    param_float("NPFG_PERIOD", 10.0, 1.0, 100.0, "s", "NPFG period"),
    param_float("NPFG_DAMPING", 0.7, 0.1, 1.0, "", "NPFG damping ratio"),
    param_bool("NPFG_LB_PERIOD", True, "Enable automatic lower bound on the NPFG period"),
    param_bool("NPFG_UB_PERIOD", True, "Enable automatic upper bound on the NPFG period"),
    param_bool("NPFG_TRACK_KEEP", True, "Enable track keeping excess wind handling logic."),
    param_bool("NPFG_EN_MIN_GSP", True,
               "Enable minimum forward ground speed maintaining excess wind handling logic"),
    param_bool("NPFG_WIND_REG", True, "Enable wind excess regulation."),
    param_float("NPFG_GSP_MAX_TK", 5.0, 0.0, 10.0, "m/s",
                "Maximum, minimum forward ground speed for track keeping in excess wind"),
    param_float("NPFG_ROLL_TC", 0.5, 0.0, 2.0, "s", "Roll time constant"),
    param_float("NPFG_SW_DST_MLT", 0.32, 0.1, 1.0, "", "NPFG switch distance multiplier"),
    param_float("NPFG_PERIOD_SF", 1.5, 1.0, 10.0, "", "Period safety factor"),
)

_TAKEOFF = (
    param_float("FW_TKO_PITCH_MIN", 10.0, -5.0, 30.0, "deg", "Minimum pitch during takeoff."),
    param_float("FW_TKO_AIRSPD", -1.0, -1.0, None, "m/s", "Takeoff Airspeed"),
    param_bool("FW_LAUN_DETCN_ON", False, "Fixed-wing launch detection"),
    param_float("FW_LAUN_AC_THLD", 30.0, 0.0, None, "m/s^2", "Trigger acceleration threshold"),
    param_float("FW_LAUN_AC_T", 0.05, 0.0, 5.0, "s", "Trigger time"),
    param_float("FW_LAUN_MOT_DEL", 0.0, 0.0, 10.0, "s", "Motor delay"),
    param_bool("RWTO_TKOFF", False, "Runway takeoff with landing gear"),
    param_float("RWTO_MAX_THR", 1.0, 0.0, 1.0, "norm", "Max throttle during runway takeoff."),
    param_float("RWTO_PSP", 0.0, -10.0, 20.0, "deg",
                "Pitch setpoint during taxi / before takeoff rotation airspeed is reached."),
    param_float("RWTO_RAMP_TIME", 2.0, 1.0, 15.0, "s", "Throttle ramp up time for runway takeoff"),
    param_float("RWTO_NPFG_PERIOD", 5.0, 1.0, 100.0, "s", "NPFG period while steering on runway"),
    param_bool("RWTO_NUDGE", True, "Enable use of yaw stick for nudging the wheel during runway ground roll"),
    param_float("RWTO_ROT_AIRSPD", -1.0, -1.0, None, "m/s", "Takeoff rotation airspeed"),
    param_float("RWTO_ROT_TIME", 1.0, 0.1, None, "s", "Takeoff rotation time"),
)

_LANDING = (
    param_float("FW_LND_ANG", 5.0, 1.0, 15.0, "deg", "Maximum landing slope angle"),
    param_float("FW_LND_FLALT", 0.5, 0.0, None, "m", "Landing flare altitude (relative to landing altitude)"),
    param_int("FW_LND_USETER", 1, 0, 2, "", "Use terrain estimation during landing."),
    param_bool("FW_LND_EARLYCFG", False, "Early landing configuration deployment"),
    param_float("FW_LND_FL_PMIN", 2.5, -5.0, 15.0, "deg", "Flare, minimum pitch"),
    param_float("FW_LND_FL_PMAX", 15.0, 0.0, 45.0, "deg", "Flare, maximum pitch"),
    param_float("FW_LND_AIRSPD", -1.0, -1.0, None, "m/s", "Landing airspeed"),
    param_float("FW_LND_THRTC_SC", 1.0, 0.2, 1.0, "", "Altitude time constant factor for landing"),
    param_float("FW_LND_FL_TIME", 1.0, 0.1, 5.0, "s", "Landing flare time"),
    param_float("FW_LND_TD_TIME", -1.0, -1.0, 5.0, "s", "Landing touchdown time (since flare start)"),
    param_float("FW_LND_FL_SINK", 0.25, 0.0, 2.0, "m/s", "Landing flare sink rate"),
    param_float("FW_LND_TD_OFF", 3.0, 0.0, 10.0, "m",
                "Maximum lateral position offset for the touchdown point"),
    param_int("FW_LND_NUDGE", 2, 0, 2, "", "Landing touchdown nudging option."),
    param_int("FW_LND_ABORT", 3, 0, 3, "", "Bit mask to set the automatic landing abort conditions."),
)

PARAMS = _PATH + _NPFG + _TAKEOFF + _LANDING
