"""Offboard: OffboardControlMode priority → vehicle_control_mode (PX4 ``ModeUtil/control_mode.cpp``)."""

from fcu.offboard.control_mode import OFFBOARD_PRIORITY, apply_offboard_control_mode, first_offboard_flag

__all__ = ["OFFBOARD_PRIORITY", "apply_offboard_control_mode", "first_offboard_flag"]
