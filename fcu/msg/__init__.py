"""One dataclass per PX4 uORB message; topics are in :mod:`fcu.msg.topics`."""

from fcu.msg._types import IDENTITY_Q, NAN, NAN3, ZERO3, Quat, Vec3
from fcu.msg.actuators import ActuatorMotors, ActuatorServos
from fcu.msg.commands import MavlinkLog, Severity, VehicleCmdResult, VehicleCommand, VehicleCommandAck
from fcu.msg.estimate import (
    BatteryStatus,
    VehicleAngularVelocity,
    VehicleAttitude,
    VehicleGlobalPosition,
    VehicleLocalPosition,
)
from fcu.msg.manual import ManualControlSetpoint
from fcu.msg.offboard import (
    OffboardControlMode,
    TrajectorySetpoint,
    VehicleAttitudeSetpoint,
    VehicleLocalPositionSetpoint,
    VehicleRatesSetpoint,
    VehicleThrustSetpoint,
    VehicleTorqueSetpoint,
)
from fcu.msg.status import (
    ArmDisarmReason,
    ArmingState,
    HomePosition,
    NavState,
    VehicleControlMode,
    VehicleLandDetected,
    VehicleStatus,
)

__all__ = [
    "IDENTITY_Q", "NAN", "NAN3", "ZERO3", "Quat", "Vec3",
    "ActuatorMotors", "ActuatorServos",
    "MavlinkLog", "Severity", "VehicleCmdResult", "VehicleCommand", "VehicleCommandAck",
    "BatteryStatus", "VehicleAngularVelocity", "VehicleAttitude", "VehicleGlobalPosition",
    "VehicleLocalPosition", "ManualControlSetpoint",
    "OffboardControlMode", "TrajectorySetpoint", "VehicleAttitudeSetpoint",
    "VehicleLocalPositionSetpoint", "VehicleRatesSetpoint", "VehicleThrustSetpoint",
    "VehicleTorqueSetpoint",
    "ArmDisarmReason", "ArmingState", "HomePosition", "NavState", "VehicleControlMode",
    "VehicleLandDetected", "VehicleStatus",
]
