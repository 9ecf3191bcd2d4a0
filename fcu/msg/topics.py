"""Every topic of the emulator, by PX4 uORB name.

Import the topic you publish or subscribe from here, e.g.
``from fcu.msg.topics import vehicle_status``.
"""

from __future__ import annotations

from fcu.bus import Topic
from fcu.msg.actuators import ActuatorMotors, ActuatorServos, ControlAllocatorStatus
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

# Output side (fcu/output and drivers/output).
from fcu.msg.outputs import ActuatorArmed, ActuatorOutputs, EscStatus  # noqa: E402

actuator_armed = Topic("actuator_armed", ActuatorArmed)
actuator_outputs = Topic("actuator_outputs", ActuatorOutputs, queue_len=4)
esc_status = Topic("esc_status", EscStatus)

# Failure detector (fcu/commander/failure_detector).
from fcu.msg.failure_detector import FailureDetectorStatus  # noqa: E402

failure_detector_status = Topic("failure_detector_status", FailureDetectorStatus)

# RC input (fcu/rc, drivers/rc).
from fcu.msg.rc import InputRc, ManualControlSwitches, RcChannels  # noqa: E402

input_rc = Topic("input_rc", InputRc, queue_len=8)
rc_channels = Topic("rc_channels", RcChannels)
manual_control_switches = Topic("manual_control_switches", ManualControlSwitches)
# Every manual-control source (rc_update: SOURCE_RC; MAVLink MANUAL_CONTROL: SOURCE_MAVLINK_0 + n)
# publishes here; manual_control picks one (PX4's multi-instance manual_control_input).
manual_control_input = Topic("manual_control_input", ManualControlSetpoint, queue_len=8)

control_allocator_status = Topic("control_allocator_status", ControlAllocatorStatus)

# Navigation progress (takeoff finished), read by the commander. Appended by the commander piece.
from fcu.msg.mission import MissionResult  # noqa: E402

mission_result = Topic("mission_result", MissionResult)

# Actuator/motor test (commander → fcu/output). Appended by the output piece.
from fcu.msg.outputs import ActuatorTest, OutputPrearmStatus  # noqa: E402

actuator_test = Topic("actuator_test", ActuatorTest, queue_len=12)
output_prearm_status = Topic("output_prearm_status", OutputPrearmStatus)

# MAVLink link status, one message per link (mavlink_tx → commander GCS-loss). Appended by the
# MAVLink piece.
from fcu.msg.telemetry import TelemetryStatus  # noqa: E402

telemetry_status = Topic("telemetry_status", TelemetryStatus, queue_len=8)

# Stored plan (fcu/mission via fcu/mavlink/mission_protocol).
from fcu.msg.mission import Mission  # noqa: E402

mission = Topic("mission", Mission)

# Navigator outputs (fcu/navigation): orbit telemetry, geofence breaches.
from fcu.msg.mission import GeofenceResult, OrbitStatus  # noqa: E402

orbit_status = Topic("orbit_status", OrbitStatus)
geofence_result = Topic("geofence_result", GeofenceResult)

# Raw sensors: published by hil/sensors (built-in world) or hil/bridge (external simulator),
# read by the estimator and the sensor telemetry streams.
from fcu.msg.sensors import (  # noqa: E402
    DifferentialPressure,
    DistanceSensor,
    SensorAccel,
    SensorBaro,
    SensorGps,
    SensorGyro,
    SensorMag,
    SensorOpticalFlow,
)

sensor_accel = Topic("sensor_accel", SensorAccel)
sensor_gyro = Topic("sensor_gyro", SensorGyro)
sensor_mag = Topic("sensor_mag", SensorMag)
sensor_baro = Topic("sensor_baro", SensorBaro)
sensor_gps = Topic("sensor_gps", SensorGps)
differential_pressure = Topic("differential_pressure", DifferentialPressure)
distance_sensor = Topic("distance_sensor", DistanceSensor)
sensor_optical_flow = Topic("sensor_optical_flow", SensorOpticalFlow)

# Hover-thrust estimator (fcu/control/mc/hover_thrust_estimator.py) → mc_pos_control.
from fcu.msg.hover_thrust import HoverThrustEstimate  # noqa: E402

hover_thrust_estimate = Topic("hover_thrust_estimate", HoverThrustEstimate)

# Navigator → fixed-wing / rover position controllers (fcu/navigation/navigator.py).
from fcu.msg.position_setpoint import PositionSetpointTriplet  # noqa: E402

position_setpoint_triplet = Topic("position_setpoint_triplet", PositionSetpointTriplet)

# Airspeed selector → fixed-wing controllers.
from fcu.msg.airspeed import AirspeedValidated  # noqa: E402

airspeed_validated = Topic("airspeed_validated", AirspeedValidated)

# Rover setpoint hierarchy (fcu/control/rover; published also by Python users / the DDS bridge).
from fcu.msg.rover import (  # noqa: E402
    RoverAttitudeSetpoint,
    RoverPositionSetpoint,
    RoverRateSetpoint,
    RoverSpeedSetpoint,
    RoverSteeringSetpoint,
    RoverThrottleSetpoint,
)

rover_position_setpoint = Topic("rover_position_setpoint", RoverPositionSetpoint)
rover_speed_setpoint = Topic("rover_speed_setpoint", RoverSpeedSetpoint)
rover_attitude_setpoint = Topic("rover_attitude_setpoint", RoverAttitudeSetpoint)
rover_rate_setpoint = Topic("rover_rate_setpoint", RoverRateSetpoint)
rover_throttle_setpoint = Topic("rover_throttle_setpoint", RoverThrottleSetpoint)
rover_steering_setpoint = Topic("rover_steering_setpoint", RoverSteeringSetpoint)
