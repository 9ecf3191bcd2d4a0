"""Rover setpoint messages (PX4 v1.16 ``msg/RoverPositionSetpoint.msg``, ``RoverSpeedSetpoint.msg``,
``RoverAttitudeSetpoint.msg``, ``RoverRateSetpoint.msg``, ``RoverThrottleSetpoint.msg``,
``RoverSteeringSetpoint.msg``).

They form the rover modules' setpoint hierarchy (see :mod:`fcu.control.rover`)::

    position  ->  speed  ->  throttle       (the "left" side: how fast)
              ->  attitude -> rate -> steering   (the "right" side: where to point)

A stage that receives a setpoint generates the ones below it, overriding whatever was there; a
NaN setpoint disables its stage (so a user's lower setpoint is not overwritten). Every field
NaN = not set. Python code or the DDS bridge publishes these topics directly.
"""

from __future__ import annotations

from dataclasses import dataclass

from fcu.msg._types import NAN

NAN2: tuple[float, float] = (NAN, NAN)


@dataclass(slots=True)
class RoverPositionSetpoint:
    """Drive to a point (topic ``rover_position_setpoint``).

    Attributes:
        position_ned: (north, east) m, local frame: the target.
        start_ned: (north, east) m: start of the line to track to the target (NaN = the
            position when the setpoint arrives).
        cruising_speed: m/s (NaN = RO_SPEED_LIM).
        arrival_speed: m/s at the target (NaN = 0, stop there).
        yaw: rad NED, mecanum only (NaN = keep the heading at the time of the setpoint).
    """

    timestamp_us: int
    position_ned: tuple[float, float] = NAN2
    start_ned: tuple[float, float] = NAN2
    cruising_speed: float = NAN
    arrival_speed: float = NAN
    yaw: float = NAN


@dataclass(slots=True)
class RoverSpeedSetpoint:
    """Ground speed in body axes (topic ``rover_speed_setpoint``).

    Attributes:
        speed_body_x: m/s forward (negative = backwards).
        speed_body_y: m/s right, mecanum only (NaN for the other types).
    """

    timestamp_us: int
    speed_body_x: float = NAN
    speed_body_y: float = NAN


@dataclass(slots=True)
class RoverAttitudeSetpoint:
    """Heading (topic ``rover_attitude_setpoint``): ``yaw_setpoint`` rad NED, −π..π."""

    timestamp_us: int
    yaw_setpoint: float = NAN


@dataclass(slots=True)
class RoverRateSetpoint:
    """Yaw rate (topic ``rover_rate_setpoint``): ``yaw_rate_setpoint`` rad/s about NED down."""

    timestamp_us: int
    yaw_rate_setpoint: float = NAN


@dataclass(slots=True)
class RoverThrottleSetpoint:
    """Normalised throttle (topic ``rover_throttle_setpoint``).

    Attributes:
        throttle_body_x: [−1 backwards, 1 forwards].
        throttle_body_y: [−1 left, 1 right], mecanum only (the other types ignore it; their
            modules publish 0). The mecanum actuator stage needs it finite.
    """

    timestamp_us: int
    throttle_body_x: float = NAN
    throttle_body_y: float = NAN


@dataclass(slots=True)
class RoverSteeringSetpoint:
    """Normalised steering (topic ``rover_steering_setpoint``).

    ``normalized_steering_setpoint`` in [−1 left, 1 right]: the steering angle as a fraction of
    RA_MAX_STR_ANG (Ackermann), the normalised right/left wheel speed difference (differential,
    mecanum).
    """

    timestamp_us: int
    normalized_steering_setpoint: float = NAN
