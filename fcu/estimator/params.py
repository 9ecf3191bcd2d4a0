"""Estimator parameters: the emulator's own EMU_EKF_* and the PX4 EKF2_* it honours.

EMU_EKF_SRC picks the estimator's input (see :mod:`fcu.estimator.module`); the EMU_EKF_*_STD
noise and EMU_EKF_EPH/EPV apply to the ground-truth input only. EKF2_HGT_REF is PX4's height
reference for the sensor fusion (0 baro, 1 GNSS; PX4's 2 range finder and 3 vision are not
supported and act as 1).
"""

from fcu.params import param_float, param_int

EKF_SRC_AUTO, EKF_SRC_GROUNDTRUTH, EKF_SRC_SENSORS = 0, 1, 2

PARAMS = (
    param_int("EMU_EKF_SRC", EKF_SRC_AUTO, 0, 2, description="Estimator input: 0 auto (sensor_* "
              "topics once they arrive, per output group, else *_groundtruth), 1 ground truth, "
              "2 sensors only", values=((0, "Auto"), (1, "Ground truth"), (2, "Sensors"))),
    param_int("EKF2_HGT_REF", 1, 0, 3, description="Height reference (sensor fusion)",
              values=((0, "Barometric pressure"), (1, "GPS"), (2, "Range sensor"), (3, "Vision"))),
    param_float("EMU_EKF_POS_STD", 0.0, 0.0, 100.0, "m", "Horizontal position noise (1 sigma)"),
    param_float("EMU_EKF_HGT_STD", 0.0, 0.0, 100.0, "m", "Vertical position noise (1 sigma)"),
    param_float("EMU_EKF_VEL_STD", 0.0, 0.0, 10.0, "m/s", "Velocity noise (1 sigma, per axis)"),
    param_float("EMU_EKF_ATT_STD", 0.0, 0.0, 0.5, "rad", "Attitude noise (1 sigma, per axis)"),
    param_float("EMU_EKF_GYR_STD", 0.0, 0.0, 1.0, "rad/s", "Angular velocity noise (1 sigma, per axis)"),
    param_float("EMU_EKF_EPH", 0.5, 0.0, 1000.0, "m", "Reported horizontal accuracy (eph)"),
    param_float("EMU_EKF_EPV", 0.5, 0.0, 1000.0, "m", "Reported vertical accuracy (epv)"),
)
