"""Estimator emulation parameters (EMU_*: the emulator's own, not PX4's EKF2_*).

The estimator passes the simulator's truth through; these set the Gaussian noise it adds (0 =
exact truth) and the accuracies it reports.
"""

from fcu.params import param_float

PARAMS = (
    param_float("EMU_EKF_POS_STD", 0.0, 0.0, 100.0, "m", "Horizontal position noise (1 sigma)"),
    param_float("EMU_EKF_HGT_STD", 0.0, 0.0, 100.0, "m", "Vertical position noise (1 sigma)"),
    param_float("EMU_EKF_VEL_STD", 0.0, 0.0, 10.0, "m/s", "Velocity noise (1 sigma, per axis)"),
    param_float("EMU_EKF_ATT_STD", 0.0, 0.0, 0.5, "rad", "Attitude noise (1 sigma, per axis)"),
    param_float("EMU_EKF_GYR_STD", 0.0, 0.0, 1.0, "rad/s", "Angular velocity noise (1 sigma, per axis)"),
    param_float("EMU_EKF_EPH", 0.5, 0.0, 1000.0, "m", "Reported horizontal accuracy (eph)"),
    param_float("EMU_EKF_EPV", 0.5, 0.0, 1000.0, "m", "Reported vertical accuracy (epv)"),
)
