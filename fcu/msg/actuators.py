"""Actuator messages (PX4 ``msg/versioned/ActuatorMotors.msg``, ``ActuatorServos.msg``)."""

from __future__ import annotations

from dataclasses import dataclass

NUM_MOTORS = 12
NUM_SERVOS = 15
ACTUATOR_FUNCTION_MOTOR1 = 101
ACTUATOR_FUNCTION_SERVO1 = 201

_NAN = float("nan")
MOTORS_DISARMED: tuple[float, ...] = (_NAN,) * NUM_MOTORS
SERVOS_DISARMED: tuple[float, ...] = (_NAN,) * NUM_SERVOS


@dataclass(slots=True)
class ActuatorMotors:
    """Normalised motor commands (topic ``actuator_motors``).

    Attributes:
        control: NUM_MOTORS floats in [-1, 1] (motors not reversible: [0, 1]); **NaN = disarmed,
            stop the motor**. A negative value on a non-reversible motor is treated as NaN.
        reversible_flags: bit i set = motor i is reversible (CA_R_REV).
        timestamp_sample_us: sample time of the data the command is based on.
    """

    timestamp_us: int
    timestamp_sample_us: int = 0
    reversible_flags: int = 0
    control: tuple[float, ...] = MOTORS_DISARMED


@dataclass(slots=True)
class ActuatorServos:
    """Normalised servo commands (topic ``actuator_servos``): NUM_SERVOS floats in [-1, 1];
    NaN = the servo's disarmed value."""

    timestamp_us: int
    timestamp_sample_us: int = 0
    control: tuple[float, ...] = SERVOS_DISARMED


@dataclass(slots=True)
class ControlAllocatorStatus:
    """What the allocator could not deliver (topic ``control_allocator_status``).

    Attributes:
        unallocated_torque / unallocated_thrust: setpoint − allocated, normalised, body FRD.
        torque_setpoint_achieved / thrust_setpoint_achieved: ‖unallocated‖² < 1e-6.
        actuator_saturation: per motor 0 none, 1 upper (ACTUATOR_SATURATION_UPPER), 2 lower.
    """

    timestamp_us: int
    torque_setpoint_achieved: bool = True
    unallocated_torque: tuple[float, float, float] = (0.0, 0.0, 0.0)
    thrust_setpoint_achieved: bool = True
    unallocated_thrust: tuple[float, float, float] = (0.0, 0.0, 0.0)
    actuator_saturation: tuple[int, ...] = (0,) * NUM_MOTORS
