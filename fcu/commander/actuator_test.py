"""MAV_CMD_ACTUATOR_TEST (310) and MAV_CMD_DO_MOTOR_TEST (209) → ``actuator_test``, decided as
PX4's commander does (``Commander::handle_command_actuator_test`` / ``handle_command_motor_test``).

Pure functions: a command in, ``(MAV_RESULT, ActuatorTest | None)`` out; the caller publishes
the message and sends the ACK (the MAVLink receiver does, see :mod:`fcu.mavlink.receiver`).

Rules shared by both (PX4): DENIED while armed (no safety button is emulated) or when
``COM_MOT_TEST_EN`` ≠ 1; the timeout is capped at 3000 ms and 0 means 3000 ms.

ACTUATOR_TEST: param1 value in [−1, 1] (NaN = stop the output: disarmed value), param2 timeout
in s (≤ 0: release the output), param5 output function: 1..12 = Motor1..12 (MAVLink
ACTUATOR_OUTPUT_FUNCTION_MOTORn), 33..40 = Servo1..8, ≥ 1000 = PX4 function + 1000 (what QGC's
actuator page sends); anything else UNSUPPORTED.

DO_MOTOR_TEST: param1 motor instance (1-based), param2 throttle type (only 0 = percent, else
UNSUPPORTED), param3 throttle in %, clamped to 0..100 (0 = stop), param4 timeout in s,
param5 motor count (> 1 UNSUPPORTED). PX4 v1.15 publishes its ``test_motor`` topic, which only
the legacy mixer consumed; here the command is mapped onto the equivalent ``actuator_test`` of
Motor(param1) with value = throttle (the motor test scale: 0 = minimum thrust, 1 = full;
0 % → NaN = stop), so the motor really turns on a bench rig.
"""

from __future__ import annotations

import math

from fcu.msg.commands import VehicleCmdResult, VehicleCommand
from fcu.msg.outputs import ACTUATOR_TEST_DO_CONTROL, ACTUATOR_TEST_RELEASE_CONTROL, ActuatorTest

CMD_DO_MOTOR_TEST = 209
CMD_ACTUATOR_TEST = 310

FUNCTION_MOTOR1 = 101
FUNCTION_SERVO1 = 201
MAX_NUM_MOTORS = 12
MAX_NUM_SERVOS = 8
MAVLINK_FIRST_MOTOR_FUNCTION = 1
MAVLINK_FIRST_SERVO_FUNCTION = 33
TIMEOUT_MAX_MS = 3000
FLT_EPSILON = 1.1920929e-07


def _c_int_round(x: float) -> int:
    """``(int)(x + 0.5f)`` (truncation toward zero); NaN/inf → 0 as our C-cast convention."""
    if not math.isfinite(x):
        return 0
    return int(x + 0.5)


def _timeout_ms(seconds: float) -> int:
    return _c_int_round(seconds * 1000.0)


def actuator_test_command(cmd: VehicleCommand, now_us: int, armed: bool,
                          mot_test_en: int) -> tuple[int, ActuatorTest | None]:
    """MAV_CMD_ACTUATOR_TEST → (result, actuator_test message or None)."""
    if armed or int(mot_test_en) != 1:
        return VehicleCmdResult.DENIED, None
    function = _c_int_round(cmd.param5)
    if function < 1000:
        if MAVLINK_FIRST_MOTOR_FUNCTION <= function < MAVLINK_FIRST_MOTOR_FUNCTION + MAX_NUM_MOTORS:
            function = function - MAVLINK_FIRST_MOTOR_FUNCTION + FUNCTION_MOTOR1
        elif MAVLINK_FIRST_SERVO_FUNCTION <= function < MAVLINK_FIRST_SERVO_FUNCTION + MAX_NUM_SERVOS:
            function = function - MAVLINK_FIRST_SERVO_FUNCTION + FUNCTION_SERVO1
        else:
            return VehicleCmdResult.UNSUPPORTED, None
    else:
        function -= 1000
    timeout = _timeout_ms(cmd.param2)
    action = ACTUATOR_TEST_DO_CONTROL
    if timeout <= 0:
        action = ACTUATOR_TEST_RELEASE_CONTROL
        timeout = 0
    if timeout == 0 or timeout > TIMEOUT_MAX_MS:
        timeout = TIMEOUT_MAX_MS
    return VehicleCmdResult.ACCEPTED, ActuatorTest(now_us, action, function, float(cmd.param1), timeout)


def motor_test_command(cmd: VehicleCommand, now_us: int, armed: bool,
                       mot_test_en: int) -> tuple[int, ActuatorTest | None]:
    """MAV_CMD_DO_MOTOR_TEST → (result, actuator_test message or None)."""
    if armed or int(mot_test_en) != 1:
        return VehicleCmdResult.DENIED, None
    motor_index = _c_int_round(cmd.param1) - 1
    if _c_int_round(cmd.param2) != 0:
        return VehicleCmdResult.UNSUPPORTED, None
    if _c_int_round(cmd.param5) > 1:
        return VehicleCmdResult.UNSUPPORTED, None
    throttle = cmd.param3 / 100.0 if math.isfinite(cmd.param3) else 0.0
    throttle = 0.0 if throttle < 0.0 else 1.0 if throttle > 1.0 else throttle
    timeout = _timeout_ms(cmd.param4)
    if timeout == 0 or timeout > TIMEOUT_MAX_MS:
        timeout = TIMEOUT_MAX_MS
    if not 0 <= motor_index < MAX_NUM_MOTORS:
        return VehicleCmdResult.ACCEPTED, None  # PX4 accepts; no output has that motor
    value = math.nan if throttle < FLT_EPSILON else throttle
    return VehicleCmdResult.ACCEPTED, ActuatorTest(now_us, ACTUATOR_TEST_DO_CONTROL,
                                                   FUNCTION_MOTOR1 + motor_index, value, timeout)


HANDLERS = {CMD_ACTUATOR_TEST: actuator_test_command, CMD_DO_MOTOR_TEST: motor_test_command}
"""command id → decision function ``(cmd, now_us, armed, mot_test_en) -> (result, msg)``."""
