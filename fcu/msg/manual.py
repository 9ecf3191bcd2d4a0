"""Manual control (PX4 ``msg/ManualControlSetpoint.msg``)."""

from __future__ import annotations

from dataclasses import dataclass

SOURCE_UNKNOWN = 0
SOURCE_RC = 1
SOURCE_MAVLINK_0 = 2  # MAVLink instance n is SOURCE_MAVLINK_0 + n


@dataclass(slots=True)
class ManualControlSetpoint:
    """Pilot sticks (topic ``manual_control_setpoint``), each normalised to [-1, 1].

    roll/pitch/yaw: -1..1 (right/nose-down... as PX4: roll right +, pitch forward +, yaw right +);
    throttle: -1 (stick down) .. 1 (stick up); valid: the selected source is alive;
    sticks_moving: the pilot is moving the sticks (COM_RC_STICK_OV rate test).
    """

    timestamp_us: int
    timestamp_sample_us: int = 0
    valid: bool = False
    data_source: int = SOURCE_UNKNOWN
    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0
    throttle: float = -1.0
    flaps: float = 0.0
    aux1: float = 0.0
    aux2: float = 0.0
    aux3: float = 0.0
    aux4: float = 0.0
    aux5: float = 0.0
    aux6: float = 0.0
    sticks_moving: bool = False
    buttons: int = 0
