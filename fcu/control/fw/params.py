"""Fixed-wing rate, attitude, TECS and manual-mode parameters (PX4 ``fw_rate_control``,
``fw_att_control``, ``fw_pos_control``'s TECS group and the airspeed limits of the performance
model: names, defaults, ranges and units as in PX4 main)."""

from fcu.params import param_float
from fcu.params.schema import ParamDef

_AIRSPEED = (
    param_float("FW_AIRSPD_MIN", 10.0, 0.5, 40.0, "m/s", "Minimum Airspeed (CAS)"),
    param_float("FW_AIRSPD_MAX", 20.0, 0.5, 40.0, "m/s", "Maximum Airspeed (CAS)"),
    param_float("FW_AIRSPD_TRIM", 15.0, 0.5, 40.0, "m/s", "Trim (Cruise) Airspeed"),
    param_float("FW_AIRSPD_STALL", 7.0, 0.5, 40.0, "m/s", "Stall Airspeed (CAS)"),
)

_TECS = (
    param_float("FW_THR_TRIM", 0.6, 0.0, 1.0, "norm", "Trim throttle"),
    param_float("FW_THR_SLEW_MAX", 0.0, 0.0, 1.0, "", "Throttle max slew rate"),
    param_float("FW_P_LIM_MIN", -30.0, -60.0, 0.0, "deg", "Minimum pitch angle"),
    param_float("FW_P_LIM_MAX", 30.0, 0.0, 60.0, "deg", "Maximum pitch angle"),
    param_float("FW_THR_MAX", 1.0, 0.0, 1.0, "norm", "Throttle limit max"),
    param_float("FW_THR_MIN", 0.0, 0.0, 1.0, "norm", "Throttle limit min"),
    param_float("FW_THR_IDLE", 0.0, 0.0, 0.4, "norm", "Idle throttle"),
    param_float("FW_T_CLMB_MAX", 5.0, 1.0, 15.0, "m/s", "Maximum climb rate"),
    param_float("FW_T_SINK_MIN", 2.0, 1.0, 5.0, "m/s", "Minimum descent rate"),
    param_float("FW_T_SINK_MAX", 5.0, 1.0, 15.0, "m/s", "Maximum descent rate"),
    param_float("FW_T_THR_DAMP", 0.1, 0.0, 2.0, "", "Throttle damping factor"),
    param_float("FW_T_I_GAIN_THR", 0.05, 0.0, 2.0, "", "Integrator gain throttle"),
    param_float("FW_T_I_GAIN_PIT", 0.1, 0.0, 2.0, "", "Integrator gain pitch"),
    param_float("FW_T_VERT_ACC", 7.0, 1.0, 10.0, "m/s^2", "Maximum vertical acceleration"),
    param_float("FW_T_SPD_STD", 0.2, 0.01, 10.0, "m/s",
                "Airspeed measurement standard deviation for airspeed filter"),
    param_float("FW_T_SPD_DEV_STD", 0.2, 0.01, 10.0, "m/s^2",
                "Airspeed rate measurement standard deviation for airspeed filter"),
    param_float("FW_T_SPD_PRC_STD", 0.2, 0.01, 10.0, "m/s^2",
                "Process noise standard deviation for the airspeed rate in the airspeed filter"),
    param_float("FW_T_RLL2THR", 15.0, 0.0, 20.0, "", "Roll -> Throttle feedforward"),
    param_float("FW_T_SPDWEIGHT", 1.0, 0.0, 2.0, "", "Speed <--> Altitude priority"),
    param_float("FW_T_PTCH_DAMP", 0.1, 0.0, 2.0, "", "Pitch damping factor"),
    param_float("FW_T_ALT_TC", 5.0, 2.0, None, "", "Altitude error time constant"),
    param_float("FW_T_HRATE_FF", 0.3, 0.0, 1.0, "", "Height rate feed forward"),
    param_float("FW_T_TAS_TC", 5.0, 2.0, None, "", "True airspeed error time constant"),
    param_float("FW_T_STE_R_TC", 0.4, 0.0, 2.0, "",
                "Specific total energy rate first order filter time constant"),
    param_float("FW_T_SEB_R_FF", 1.0, 0.5, 3.0, "", "Specific total energy balance rate feedforward gain"),
    param_float("FW_T_CLMB_R_SP", 3.0, 0.5, 15.0, "m/s", "Default target climbrate"),
    param_float("FW_T_SINK_R_SP", 2.0, 0.5, 15.0, "m/s", "Default target sinkrate"),
    param_float("FW_THR_ASPD_MIN", 0.0, 0.0, 1.0, "", "Throttle at min airspeed"),
    param_float("FW_THR_ASPD_MAX", 0.0, 0.0, 1.0, "", "Throttle at max airspeed"),
)

PARAMS: tuple[ParamDef, ...] = _AIRSPEED + _TECS

