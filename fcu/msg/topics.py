"""Every topic of the emulator, by PX4 uORB name.

Import the topic you publish or subscribe from here, e.g.
``from fcu.msg.topics import vehicle_status``.
"""

from __future__ import annotations

from fcu.bus import Topic
from fcu.msg.actuators import ActuatorMotors, ActuatorServos
from fcu.msg.commands import MavlinkLog, VehicleCommand, VehicleCommandAck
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
from fcu.msg.status import HomePosition, VehicleControlMode, VehicleLandDetected, VehicleStatus

offboard_control_mode = Topic("offboard_control_mode", OffboardControlMode)
trajectory_setpoint = Topic("trajectory_setpoint", TrajectorySetpoint)
vehicle_attitude_setpoint = Topic("vehicle_attitude_setpoint", VehicleAttitudeSetpoint)
vehicle_rates_setpoint = Topic("vehicle_rates_setpoint", VehicleRatesSetpoint)
vehicle_thrust_setpoint = Topic("vehicle_thrust_setpoint", VehicleThrustSetpoint)
vehicle_torque_setpoint = Topic("vehicle_torque_setpoint", VehicleTorqueSetpoint)
vehicle_local_position_setpoint = Topic("vehicle_local_position_setpoint", VehicleLocalPositionSetpoint)
actuator_motors = Topic("actuator_motors", ActuatorMotors)
actuator_servos = Topic("actuator_servos", ActuatorServos)

vehicle_status = Topic("vehicle_status", VehicleStatus)
vehicle_control_mode = Topic("vehicle_control_mode", VehicleControlMode)
vehicle_command = Topic("vehicle_command", VehicleCommand, queue_len=16)
vehicle_command_ack = Topic("vehicle_command_ack", VehicleCommandAck, queue_len=16)
mavlink_log = Topic("mavlink_log", MavlinkLog, queue_len=32)
home_position = Topic("home_position", HomePosition)
vehicle_land_detected = Topic("vehicle_land_detected", VehicleLandDetected)
manual_control_setpoint = Topic("manual_control_setpoint", ManualControlSetpoint)

vehicle_local_position = Topic("vehicle_local_position", VehicleLocalPosition)
vehicle_global_position = Topic("vehicle_global_position", VehicleGlobalPosition)
vehicle_attitude = Topic("vehicle_attitude", VehicleAttitude)
vehicle_angular_velocity = Topic("vehicle_angular_velocity", VehicleAngularVelocity)
battery_status = Topic("battery_status", BatteryStatus)

# The simulator's truth, published by hil/ and read only by fcu/estimator.
vehicle_local_position_groundtruth = Topic("vehicle_local_position_groundtruth", VehicleLocalPosition)
vehicle_global_position_groundtruth = Topic("vehicle_global_position_groundtruth", VehicleGlobalPosition)
vehicle_attitude_groundtruth = Topic("vehicle_attitude_groundtruth", VehicleAttitude)
vehicle_angular_velocity_groundtruth = Topic("vehicle_angular_velocity_groundtruth", VehicleAngularVelocity)
