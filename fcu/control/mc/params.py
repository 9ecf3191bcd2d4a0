"""Multicopter controller parameters (PX4 ``mc_rate_control``, ``mc_att_control``,
``mc_pos_control`` yaml files: names, defaults, ranges and units as in PX4 main)."""

from fcu.params import param_bool, param_float

_RATE = (
    param_float("MC_ROLLRATE_P", 0.15, 0.01, 0.5, "", "Roll rate P gain"),
    param_float("MC_ROLLRATE_I", 0.2, 0.0, None, "", "Roll rate I gain"),
    param_float("MC_RR_INT_LIM", 0.3, 0.0, None, "", "Roll rate integrator limit"),
    param_float("MC_ROLLRATE_D", 0.003, 0.0, 0.01, "", "Roll rate D gain"),
    param_float("MC_ROLLRATE_FF", 0.0, 0.0, None, "", "Roll rate feedforward"),
    param_float("MC_ROLLRATE_K", 1.0, 0.01, 5.0, "", "Roll rate controller gain"),
    param_float("MC_PITCHRATE_P", 0.15, 0.01, 0.6, "", "Pitch rate P gain"),
    param_float("MC_PITCHRATE_I", 0.2, 0.0, None, "", "Pitch rate I gain"),
    param_float("MC_PR_INT_LIM", 0.3, 0.0, None, "", "Pitch rate integrator limit"),
    param_float("MC_PITCHRATE_D", 0.003, 0.0, None, "", "Pitch rate D gain"),
    param_float("MC_PITCHRATE_FF", 0.0, 0.0, None, "", "Pitch rate feedforward"),
    param_float("MC_PITCHRATE_K", 1.0, 0.01, 5.0, "", "Pitch rate controller gain"),
    param_float("MC_YAWRATE_P", 0.2, 0.0, 0.6, "", "Yaw rate P gain"),
    param_float("MC_YAWRATE_I", 0.1, 0.0, None, "", "Yaw rate I gain"),
    param_float("MC_YR_INT_LIM", 0.3, 0.0, None, "", "Yaw rate integrator limit"),
    param_float("MC_YAWRATE_D", 0.0, 0.0, None, "", "Yaw rate D gain"),
    param_float("MC_YAWRATE_FF", 0.0, 0.0, None, "", "Yaw rate feedforward"),
    param_float("MC_YAWRATE_K", 1.0, 0.01, 5.0, "", "Yaw rate controller gain"),
    param_float("MC_YAW_TQ_CUTOFF", 2.0, 0.0, 10.0, "Hz",
                "Low pass filter cutoff frequency for yaw torque setpoint"),
)

_ATTITUDE = (
    # PX4 main mc_att_control_params.yaml: 4.0 (the older .c file had 6.5).
    param_float("MC_ROLL_P", 4.0, 0.0, 12.0, "", "Roll P gain"),
    param_float("MC_PITCH_P", 4.0, 0.0, 12.0, "", "Pitch P gain"),
    param_float("MC_YAW_P", 2.8, 0.0, 5.0, "", "Yaw P gain"),
    param_float("MC_YAW_WEIGHT", 0.4, 0.0, 1.0, "", "Yaw weight"),
    param_float("MC_ROLLRATE_MAX", 220.0, 0.0, 1800.0, "deg/s", "Max roll rate"),
    param_float("MC_PITCHRATE_MAX", 220.0, 0.0, 1800.0, "deg/s", "Max pitch rate"),
    param_float("MC_YAWRATE_MAX", 200.0, 0.0, 1800.0, "deg/s", "Max yaw rate"),
)

_POSITION = (
    param_float("MPC_XY_P", 0.95, 0.0, 2.0, "", "Proportional gain for horizontal position error"),
    param_float("MPC_Z_P", 1.0, 0.1, 1.5, "", "Proportional gain for vertical position error"),
    param_float("MPC_XY_VEL_P_ACC", 1.8, 1.2, 5.0, "", "Proportional gain for horizontal velocity error"),
    param_float("MPC_XY_VEL_I_ACC", 0.4, 0.0, 60.0, "", "Integral gain for horizontal velocity error"),
    param_float("MPC_XY_VEL_D_ACC", 0.2, 0.1, 2.0, "", "Differential gain for horizontal velocity error"),
    param_float("MPC_Z_VEL_P_ACC", 4.0, 2.0, 15.0, "", "Proportional gain for vertical velocity error"),
    param_float("MPC_Z_VEL_I_ACC", 2.0, 0.2, 3.0, "", "Integral gain for vertical velocity error"),
    param_float("MPC_Z_VEL_D_ACC", 0.0, 0.0, 2.0, "", "Differential gain for vertical velocity error"),
    param_float("MPC_THR_HOVER", 0.5, 0.1, 0.8, "norm", "Vertical thrust required to hover"),
    param_bool("MPC_USE_HTE", True, "Hover thrust source selector (1: hover thrust estimator)"),
    param_float("MPC_THR_XY_MARG", 0.3, 0.0, 0.5, "norm", "Horizontal thrust margin"),
    param_float("MPC_THR_MIN", 0.12, 0.05, 0.5, "norm",
                "Minimum collective thrust in climb rate controlled modes"),
    param_float("MPC_THR_MAX", 1.0, 0.0, 1.0, "norm",
                "Maximum collective thrust in climb rate controlled modes"),
    param_bool("MPC_ACC_DECOUPLE", True, "Acceleration to tilt coupling"),
    param_float("MPC_XY_VEL_MAX", 12.0, 0.0, 20.0, "m/s", "Maximum horizontal velocity"),
    param_float("MPC_Z_VEL_MAX_UP", 3.0, 0.5, 8.0, "m/s", "Maximum ascent velocity"),
    param_float("MPC_Z_VEL_MAX_DN", 1.5, 0.5, 4.0, "m/s", "Maximum descent velocity"),
    param_float("MPC_TILTMAX_AIR", 45.0, 20.0, 89.0, "deg", "Maximum tilt angle in air"),
    param_float("MPC_TILTMAX_LND", 12.0, 5.0, 89.0, "deg", "Maximum tilt during inital takeoff ramp"),
    param_float("MPC_VELD_LP", 5.0, 0.0, 50.0, "Hz", "Velocity derivative low pass cutoff frequency"),
    param_float("MPC_TKO_RAMP_T", 3.0, 0.0, 5.0, "s", "Smooth takeoff ramp time constant"),
    param_float("MPC_TKO_SPEED", 1.5, 1.0, 5.0, "m/s", "Takeoff climb rate"),
    param_float("MPC_LAND_SPEED", 0.7, 0.6, None, "m/s", "Landing descend rate"),
    param_float("MPC_LAND_CRWL", 0.3, 0.1, None, "m/s", "Land crawl descend rate"),
    param_float("MPC_LAND_ALT1", 10.0, 0.0, 122.0, "m", "Altitude for 1. step of slow landing (descend)"),
    param_float("MPC_LAND_ALT2", 5.0, 0.0, 122.0, "m", "Altitude for 2. step of slow landing (landing)"),
    param_float("MPC_LAND_ALT3", 1.0, 0.0, 122.0, "m", "Altitude for 3. step of slow landing"),
    # Autonomous-mode speeds, declared here (PX4's mc_pos_control owns them) for fcu.navigation.
    param_float("MPC_XY_CRUISE", 5.0, 3.0, 20.0, "m/s", "Default horizontal velocity in autonomous modes"),
    param_float("MPC_Z_V_AUTO_UP", 3.0, 0.5, 8.0, "m/s", "Ascent velocity in autonomous modes"),
    param_float("MPC_Z_V_AUTO_DN", 1.5, 0.5, 4.0, "m/s", "Descent velocity in autonomous modes"),
    param_float("MPC_ACC_HOR", 3.0, 2.0, 15.0, "m/s^2", "Acceleration for autonomous and for manual modes"),
    param_float("MPC_JERK_AUTO", 4.0, 1.0, 80.0, "m/s^3", "Jerk limit in autonomous modes"),
    param_float("MPC_YAWRAUTO_MAX", 60.0, 5.0, 360.0, "deg/s", "Maximum yaw rate in autonomous modes"),
    # Manual-mode limits (read by fcu.navigation / fcu.land_detector; not used by the controllers).
    param_float("MPC_VEL_MANUAL", 10.0, 3.0, 20.0, "m/s",
                "Maximum horizontal velocity setpoint in Position mode"),
    param_float("MPC_HOLD_DZ", 0.1, 0.0, 1.0, "", "Deadzone for sticks in manual piloted modes"),
    param_float("MPC_MAN_Y_MAX", 150.0, 0.0, 400.0, "deg/s", "Max manual yaw rate"),
    param_float("MPC_MAN_TILT_MAX", 35.0, 1.0, 70.0, "deg",
                "Maximal tilt angle in Stabilized or Altitude mode"),
    param_float("MPC_MANTHR_MIN", 0.08, 0.0, 1.0, "norm", "Minimum collective thrust in Stabilized mode"),
)

PARAMS = _RATE + _ATTITUDE + _POSITION
