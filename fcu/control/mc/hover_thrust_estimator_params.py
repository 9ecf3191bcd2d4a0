"""Hover-thrust estimator parameters (PX4
``src/modules/mc_hover_thrust_estimator/hover_thrust_estimator_params.yaml``: names, defaults,
ranges and units as PX4). MPC_USE_HTE belongs to mc_pos_control (``fcu.control.mc.params``)."""

from fcu.params import param_float

PARAMS = (
    param_float("HTE_HT_NOISE", 0.0036, 0.0001, 1.0, "normalized_thrust/s", "Hover thrust process noise"),
    param_float("HTE_ACC_GATE", 3.0, 1.0, 10.0, "SD", "Gate size for acceleration fusion"),
    param_float("HTE_HT_ERR_INIT", 0.1, 0.0, 1.0, "normalized_thrust",
                "1-sigma initial hover thrust uncertainty"),
    param_float("HTE_VXY_THR", 10.0, 1.0, 20.0, "m/s",
                "Horizontal velocity threshold for sensitivity reduction"),
    param_float("HTE_VZ_THR", 2.0, 1.0, 10.0, "m/s", "Vertical velocity threshold for sensitivity reduction"),
    param_float("HTE_THR_RANGE", 0.2, 0.01, 0.4, "normalized_thrust", "Max deviation from MPC_THR_HOVER"),
)
