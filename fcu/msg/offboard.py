"""Offboard and setpoint messages (PX4 ``msg/OffboardControlMode.msg`` and the setpoint msgs)."""

from __future__ import annotations

from dataclasses import dataclass

from fcu.msg._types import IDENTITY_Q, NAN, NAN3, ZERO3, Quat, Vec3


@dataclass(slots=True)
class OffboardControlMode:
    """The offboard "proof of life" (topic ``offboard_control_mode``).

    Published by an external interface (MAVLink receiver, ROS 2 bridge) each time it accepts a
    usable setpoint, in every mode. The first true flag in the order position > velocity >
    acceleration > attitude > body_rate > thrust_and_torque > direct_actuator decides which
    controllers run in Offboard.
    """

    timestamp_us: int
    position: bool = False
    velocity: bool = False
    acceleration: bool = False
    attitude: bool = False
    body_rate: bool = False
    thrust_and_torque: bool = False
    direct_actuator: bool = False

    def any_flag(self) -> bool:
        return (self.position or self.velocity or self.acceleration or self.attitude
                or self.body_rate or self.thrust_and_torque or self.direct_actuator)


@dataclass(slots=True)
class TrajectorySetpoint:
    """Local-frame trajectory setpoint (topic ``trajectory_setpoint``); NaN = not controlled.

    Attributes:
        position_ned: m, local NED relative to the local origin.
        velocity_ned: m/s, NED.
        acceleration_ned: m/s², NED.
        jerk_ned: m/s³, NED (logged only).
        yaw: rad, −π..π, heading of body x from north; NaN = hold current heading.
        yawspeed: rad/s about NED down.
    """

    timestamp_us: int
    position_ned: Vec3 = NAN3
    velocity_ned: Vec3 = NAN3
    acceleration_ned: Vec3 = NAN3
    jerk_ned: Vec3 = NAN3
    yaw: float = NAN
    yawspeed: float = NAN


@dataclass(slots=True)
class VehicleAttitudeSetpoint:
    """Attitude + collective thrust setpoint (topic ``vehicle_attitude_setpoint``).

    Attributes:
        q_d: desired attitude, rotation body FRD → NED (w, x, y, z).
        thrust_body: normalised thrust in body FRD, [-1, 1]; a multicopter uses (0, 0, -T).
        yaw_sp_move_rate: rad/s, yaw rate feed-forward commanded by the user.
    """

    timestamp_us: int
    q_d: Quat = IDENTITY_Q
    thrust_body: Vec3 = ZERO3
    yaw_sp_move_rate: float = 0.0


@dataclass(slots=True)
class VehicleRatesSetpoint:
    """Body-rate + thrust setpoint (topic ``vehicle_rates_setpoint``).

    Attributes:
        roll, pitch, yaw: rad/s about body FRD x, y, z; NaN = hold the measured rate.
        thrust_body: normalised thrust, body FRD.
        reset_integral: reset the rate-loop integrators.
    """

    timestamp_us: int
    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0
    thrust_body: Vec3 = ZERO3
    reset_integral: bool = False


@dataclass(slots=True)
class VehicleThrustSetpoint:
    """Normalised thrust [-1, 1] along body FRD x, y, z (topic ``vehicle_thrust_setpoint``)."""

    timestamp_us: int
    timestamp_sample_us: int = 0
    xyz: Vec3 = ZERO3


@dataclass(slots=True)
class VehicleTorqueSetpoint:
    """Normalised torque [-1, 1] about body FRD x, y, z (topic ``vehicle_torque_setpoint``)."""

    timestamp_us: int
    timestamp_sample_us: int = 0
    xyz: Vec3 = ZERO3


@dataclass(slots=True)
class VehicleLocalPositionSetpoint:
    """What the position controller is tracking (topic ``vehicle_local_position_setpoint``).

    x, y, z m NED; vx, vy, vz m/s NED; acceleration m/s² NED; thrust normalised NED; yaw rad;
    yawspeed rad/s. NaN where not controlled.
    """

    timestamp_us: int
    x: float = NAN
    y: float = NAN
    z: float = NAN
    vx: float = NAN
    vy: float = NAN
    vz: float = NAN
    acceleration: Vec3 = NAN3
    thrust: Vec3 = NAN3
    yaw: float = NAN
    yawspeed: float = NAN
