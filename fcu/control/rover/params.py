"""Rover parameters (PX4 v1.16): ``src/lib/rover_control`` (RO_*, shared by every rover module),
``rover_differential`` (RD_*), ``rover_ackermann`` (RA_*), ``rover_mecanum`` (RM_*) and
``src/lib/pure_pursuit`` (PP_*). Names, defaults, ranges and units as PX4's yaml files.

PX4's defaults leave a rover untuned (RO_SPEED_LIM −1, RO_MAX_THR_SPEED 0, RO_YAW_P 0, ...): the
airframe (10045/10048/10049) sets working values, and a controller whose parameters are not set
up fails its sanity check and stops the vehicle, as in PX4.
"""

from fcu.params import param_float

_RO = (
    param_float("RO_YAW_P", 0.0, 0.0, 100.0, "", "Proportional gain for closed loop yaw controller"),
    param_float("RO_YAW_STICK_DZ", 0.1, 0.0, 1.0, "", "Yaw stick deadzone"),
    param_float("RO_YAW_EXPO", 0.0, 0.0, 1.0, "", "Yaw rate expo factor"),
    param_float("RO_YAW_SUPEXPO", 0.0, 0.0, 0.95, "", "Yaw rate super expo factor"),
    param_float("RO_YAW_RATE_TH", 3.0, 0.0, 100.0, "deg/s", "Yaw rate measurement threshold"),
    param_float("RO_YAW_RATE_P", 0.0, 0.0, 100.0, "",
                "Proportional gain for closed loop yaw rate controller"),
    param_float("RO_YAW_RATE_I", 0.0, 0.0, 100.0, "", "Integral gain for closed loop yaw rate controller"),
    param_float("RO_YAW_RATE_LIM", 0.0, 0.0, 10000.0, "deg/s", "Yaw rate limit"),
    param_float("RO_YAW_ACCEL_LIM", -1.0, -1.0, 10000.0, "deg/s^2", "Yaw acceleration limit"),
    param_float("RO_YAW_DECEL_LIM", -1.0, -1.0, 10000.0, "deg/s^2", "Yaw deceleration limit"),
    param_float("RO_YAW_RATE_CORR", 1.0, 0.01, 10000.0, "", "Yaw rate correction factor"),
    param_float("RO_MAX_THR_SPEED", 0.0, 0.0, 100.0, "m/s", "Speed the rover drives at maximum throttle"),
    param_float("RO_SPEED_P", 0.0, 0.0, 100.0, "", "Proportional gain for ground speed controller"),
    param_float("RO_SPEED_I", 0.0, 0.0, 100.0, "", "Integral gain for ground speed controller"),
    param_float("RO_SPEED_LIM", -1.0, -1.0, 100.0, "m/s", "Speed limit"),
    param_float("RO_ACCEL_LIM", -1.0, -1.0, 100.0, "m/s^2", "Acceleration limit"),
    param_float("RO_DECEL_LIM", -1.0, -1.0, 100.0, "m/s^2", "Deceleration limit"),
    param_float("RO_JERK_LIM", -1.0, -1.0, 100.0, "m/s^3", "Jerk limit"),
    param_float("RO_SPEED_TH", 0.1, 0.0, 100.0, "m/s", "Speed measurement threshold"),
    param_float("RO_SPEED_RED", -1.0, -1.0, 100.0, "",
                "Tuning parameter for the speed reduction based on the course error"),
)

_RD = (
    param_float("RD_WHEEL_TRACK", 0.0, 0.0, 100.0, "m", "Wheel track"),
    param_float("RD_YAW_STK_GAIN", 1.0, 0.1, 1.0, "", "Yaw stick gain for Manual mode"),
    param_float("RD_TRANS_TRN_DRV", 0.0872665, 0.001, 3.14159, "rad",
                "Yaw error threshhold to switch from spot turning to driving"),
    param_float("RD_TRANS_DRV_TRN", 0.174533, 0.001, 3.14159, "rad",
                "Yaw error threshhold to switch from driving to spot turning"),
)

_RA = (
    param_float("RA_WHEEL_BASE", 0.0, 0.0, 100.0, "m", "Wheel base"),
    param_float("RA_MAX_STR_ANG", 0.0, 0.0, 1.5708, "rad", "Maximum steering angle"),
    param_float("RA_STR_RATE_LIM", -1.0, -1.0, 1000.0, "deg/s", "Steering rate limit"),
    param_float("RA_ACC_RAD_MAX", -1.0, -1.0, 100.0, "m", "Maximum acceptance radius for the waypoints"),
    param_float("RA_ACC_RAD_GAIN", 1.0, 1.0, 100.0, "", "Tuning parameter for corner cutting"),
)

_RM = (
    param_float("RM_WHEEL_TRACK", 0.0, 0.0, 100.0, "m", "Wheel track"),
    param_float("RM_YAW_STK_GAIN", 1.0, 0.1, 1.0, "", "Yaw stick gain for Manual mode"),
    param_float("RM_COURSE_CTL_TH", 0.17, 0.0, 3.14, "rad",
                "Threshold to update course control in manual position mode"),
)

_PP = (
    param_float("PP_LOOKAHD_GAIN", 1.0, 0.1, 100.0, "", "Tuning parameter for the pure pursuit controller"),
    param_float("PP_LOOKAHD_MAX", 10.0, 0.1, 100.0, "m", "Maximum lookahead distance for the pure pursuit"),
    param_float("PP_LOOKAHD_MIN", 1.0, 0.1, 100.0, "m", "Minimum lookahead distance for the pure pursuit"),
)

PARAMS = _RO + _RD + _RA + _RM + _PP
